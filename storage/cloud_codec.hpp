#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "core/types/point_cloud.hpp"

namespace artslam::storage {

struct CloudCodecOptions {
  double quantum = 0.001;  // m; coordinates are rounded to this grid (anchored at the cloud's minimum)
  int intensity_bits = 8;  // 8 or 16: intensity quantised over the cloud's [min, max]
};

// The compact cloud blob (docs/storage.md): points quantised to `quantum` relative to the cloud's bounds,
// sorted by their Morton code over per-axis bit widths, and stored as the varint gaps between successive
// codes; intensity quantised to 8 or 16 bits over its range, time (when present) to 16 bits, both in the
// points' new order. Written by hand: no compression library is a dependency.
//
// decode_cloud(encode_cloud(c)) has c's points in Morton order, each coordinate within quantum / 2 of the
// original (plus float32 rounding of the result); a cloud too large for 63 code bits at `quantum` is coded
// at the next power-of-two multiple of it (recorded in the blob; blob_quantum() tells).
// Throws StoreError(kInvalid) for a non-finite coordinate or mismatched intensity/time sizes.
std::vector<std::uint8_t> encode_cloud(const PointCloud& cloud, const CloudCodecOptions& options = {});

// The same cloud bit for bit, in its own order: float32 coordinates, intensity and time as they are. What the
// scan inbox keeps, so that a session processes exactly what was uploaded (the same trajectory as a run on the
// files); ~16 bytes a point against the compact blob's ~3–4. Throws StoreError(kInvalid) as encode_cloud does.
std::vector<std::uint8_t> encode_cloud_exact(const PointCloud& cloud);

// Either kind of blob. Throws StoreError(kBadFile) naming `what` for a damaged blob.
PointCloud decode_cloud(std::span<const std::uint8_t> blob, const char* what = "cloud blob");

// The number of points and the quantum a blob was written with, from its header alone.
struct CloudBlobInfo {
  std::size_t points = 0;
  double quantum = 0;  // 0: an exact blob
  bool intensity = false, time = false;
};
CloudBlobInfo cloud_blob_info(std::span<const std::uint8_t> blob, const char* what = "cloud blob");

}  // namespace artslam::storage
