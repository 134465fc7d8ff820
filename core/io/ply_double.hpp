#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "core/types/map_cloud.hpp"

namespace artslam {

// PLY with double coordinates, which PCL's PLY writer cannot produce (its fields are float): binary
// little-endian, `property double x/y/z` then `property float intensity`, 28 bytes a vertex. Each comment
// becomes a `comment` header line (CRS, origin: PLY has no other place for them).
void write_ply_double(const std::filesystem::path& file, const MapCloud& cloud,
                      const std::vector<std::string>& comments = {});

struct PlyDouble {
  MapCloud cloud;
  std::vector<std::string> comments;
};

// Reads a binary little-endian PLY whose first element is `vertex` with scalar properties x, y, z (any
// numeric type) and optionally `intensity`; other vertex properties and later elements are skipped.
// Throws IoError naming the file for anything else (ascii, list properties, a truncated body, ...).
PlyDouble read_ply_double(const std::filesystem::path& file);

}  // namespace artslam
