#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace artslam {

// LAS 1.4 (ASPRS R15), point data record format 6, written by hand: no Debian 12 package writes LAS (no PDAL, no
// LASzip; LAZ waits for one). Streaming: points go to the file as they come, the header's counts and extents are
// written when the file is closed, so a map is never held whole. Coordinates are integers at `scale` around
// `offset` (1 mm and a round offset near the data keep every coordinate within 0.5 mm); the CRS is an OGC WKT VLR
// (global encoding bit 4). One return per point; GPS time is the scan's stamp, point source id the session.
struct LasOptions {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  double scale = 0.001;  // m per unit, every axis
  std::string wkt;       // the coordinate system (core/geo/crs_wkt.hpp); empty: no CRS VLR
  std::string software = "artslam";
  std::uint16_t file_source_id = 0;
};

struct LasPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // in the CRS, absolute
  float intensity = 0.f;                               // 0..1, stored as 0..65535
  double gps_time = 0.0;                               // s
  std::uint16_t point_source_id = 0;
  std::uint8_t classification = 0;  // ASPRS class; 0 = never classified
  std::uint8_t user_data = 0;
};

class LasWriter {
 public:
  // Throws IoError naming the file when it cannot be created.
  LasWriter(const std::filesystem::path& file, const LasOptions& options);
  ~LasWriter();  // closes if close() was not called (errors then are swallowed: call close())
  LasWriter(const LasWriter&) = delete;
  LasWriter& operator=(const LasWriter&) = delete;

  // IoError when a coordinate does not fit the 32-bit integers at this scale and offset.
  void add(const LasPoint& p);
  // Writes the header's counts and extents and closes the file; IoError when the disk refuses.
  void close();

  std::uint64_t points() const { return count_; }
  // The largest distance a coordinate moved by its rounding to the integer grid, m.
  double max_rounding() const { return max_rounding_; }

 private:
  void write_header();
  void flush();
  std::filesystem::path file_;
  LasOptions options_;
  std::ofstream out_;
  std::vector<unsigned char> buffer_;  // records not yet written
  std::uint32_t point_offset_ = 0;
  std::uint64_t count_ = 0;
  Eigen::Vector3d min_ = Eigen::Vector3d::Constant(1e300), max_ = Eigen::Vector3d::Constant(-1e300);
  double max_rounding_ = 0.0;
  bool closed_ = false;
};

}  // namespace artslam
