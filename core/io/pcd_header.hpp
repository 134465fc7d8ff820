#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <string>
#include <vector>

namespace artslam {

// A PCD header, parsed and checked by us before PCL sees the file: PCL's reader crashes on some
// malformed files (a header without FIELDS, a binary_compressed body cut short), and uploads are
// untrusted input.
struct PcdHeader {
  std::vector<std::string> fields;
  std::vector<int> sizes;
  std::vector<char> types;
  std::vector<int> counts;
  std::size_t width = 0, height = 1, points = 0;
  std::string data;          // ascii | binary | binary_compressed
  std::size_t data_offset = 0;  // byte offset of the body
  std::size_t point_bytes() const;
};

// A PCD field's type letter (F, U, I) and size as a sensor_msgs/PointField datatype code, as PCL's reader maps
// it (INT8 1, UINT8 2, INT16 3, UINT16 4, INT32 5, UINT32 6, FLOAT32 7, FLOAT64 8); 0 for a pair with no code.
std::uint8_t pcd_field_datatype(char type, int size);

// Parses and validates the header and, for binary encodings, that the body is as long as declared.
// Throws IoError naming the file (and the header line) on anything malformed.
PcdHeader check_pcd_file(const std::filesystem::path& file);
// The same on a stream positioned at the header's start, holding `total_bytes` from there on (a PCD in
// memory, e.g. an upload); `name` is what errors name.
PcdHeader check_pcd_stream(std::istream& in, std::uint64_t total_bytes, const std::filesystem::path& name);

}  // namespace artslam
