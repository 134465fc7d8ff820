#pragma once
#include <string>
#include <string_view>

#include "core/types/point_cloud.hpp"

// The compact scan body (application/x-artslam-scan, docs/api.md): coordinates quantised to `quantum`
// (1 mm unless the client says otherwise) and sent as the varint gaps between successive points in the scan's
// own order, intensity and per-point time as their float32 bytes, all in one zstd frame. A KITTI scan is
// ~22 % of its .bin. The order is kept (a session processes the points as the sensor gave them), so it is
// written by hand: the packaged point codecs reorder points (Morton or k-d tree order).

namespace artslam::api {

inline constexpr const char* kCompactScanType = "application/x-artslam-scan";

struct CompactScanOptions {
  double quantum = 0.001;  // m; each coordinate is within quantum / 2 of the original
  int zstd_level = 3;
};

// Throws std::invalid_argument for a non-finite coordinate, a quantum outside [1e-6, 0.1] m, or a
// coordinate beyond ±1e6 quanta·2^31.
std::string encode_compact_scan(const PointCloud& cloud, const CompactScanOptions& options = {});

// Throws IoError naming `name` for a damaged or truncated body.
PointCloudPtr decode_compact_scan(std::string_view body, const std::string& name);

}  // namespace artslam::api
