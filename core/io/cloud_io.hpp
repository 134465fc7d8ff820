#pragma once
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "core/types/point_cloud.hpp"

namespace artslam {

// What a reader dropped on the way in. Non-finite points are never passed on (they break
// registration and voxel grids); they are counted so that the caller can warn.
struct CloudReadReport {
  std::size_t points_in_file = 0;
  std::size_t dropped_nonfinite = 0;
  // Set when the file's point times are absolute and it has no stamp to make them relative to (a PCD of a Hesai
  // scan): the cloud's times count from this absolute time; anchor_point_times (point_times.hpp) moves them to
  // the scan's stamp.
  std::optional<double> time_origin;
};

// KITTI Velodyne .bin: little-endian float32 x, y, z, reflectance; 16 bytes a point, no header.
PointCloudPtr read_kitti_bin(const std::filesystem::path& file, CloudReadReport* report = nullptr);
void write_kitti_bin(const std::filesystem::path& file, const PointCloud& cloud);
// Per-point times in KITTI layout (the simulator's rolling sweep, issue 15): .bin has no room for them, so a
// sidecar beside it (velodyne_points/point_times/NNNNNNNNNN.bin for velodyne_points/data/NNNNNNNNNN.bin) holds
// one little-endian float32 a record, in record order: seconds from the scan's stamp (timestamps.txt).
void write_point_times(const std::filesystem::path& file, const PointCloud& cloud);  // 0 where the cloud has none
PointCloudPtr read_kitti_bin(const std::filesystem::path& file, const std::filesystem::path& times,
                             CloudReadReport* report = nullptr);
// The same bytes in memory (an upload's body).
std::string kitti_bin_bytes(const PointCloud& cloud);

// PCD (ascii, binary, binary_compressed) and PLY (ascii, binary), through PCL. Fields x, y, z are
// required (float32 or float64); intensity is taken from `intensity`, `reflectance` or `i` if present, per-point
// times from the drivers' fields (point_times.hpp: Velodyne `time`, Ouster `t`, Hesai `timestamp`, Livox
// `offset_time`). write_pcd writes x y z intensity, and a float32 `time` when the cloud has times.
PointCloudPtr read_pcd(const std::filesystem::path& file, CloudReadReport* report = nullptr);
PointCloudPtr read_ply(const std::filesystem::path& file, CloudReadReport* report = nullptr);

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };
void write_pcd(const std::filesystem::path& file, const PointCloud& cloud,
               PcdEncoding encoding = PcdEncoding::kBinaryCompressed);
void write_ply(const std::filesystem::path& file, const PointCloud& cloud, bool binary = true);

// The same readers on bytes in memory (uploads), validating exactly as the file readers do; `name` is what
// errors name (e.g. "scan 12"). PCD: any encoding.
PointCloudPtr parse_kitti_bin(std::string_view bytes, const std::string& name, CloudReadReport* report = nullptr);
PointCloudPtr parse_pcd(std::string_view bytes, const std::string& name, CloudReadReport* report = nullptr);

// Picks the reader from the extension (.bin, .pcd, .ply). Throws IoError for anything else.
PointCloudPtr read_cloud(const std::filesystem::path& file, CloudReadReport* report = nullptr);

// Number of points a file declares, read from its size or header only (fast; used by `artslam info`).
std::size_t count_points(const std::filesystem::path& file);

}  // namespace artslam
