#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "api/types.hpp"

// Checks of the values that arrive in paths and query strings. Each throws ApiError bad_request naming the
// parameter and what is wrong with it.

namespace artslam::api {

// Map and session names: 1-64 characters of [A-Za-z0-9._-], starting with a letter or digit, not all
// digits (an all-digit reference is an id).
void validate_name(const std::string& name, const char* what);
bool is_id_reference(std::string_view ref);  // all digits: an id, else a name

bool is_utf8(std::string_view text);  // well-formed UTF-8 (no overlong forms, surrogates or code points > U+10FFFF)
// `text` fit to quote in an error: at most 64 characters, bytes that are not printable ASCII as \xNN (so a NUL
// or a stray byte neither cuts the message nor breaks its JSON).
std::string printable(std::string_view text);

double parse_number(const std::string& text, const char* param);         // finite
// A voxel edge, metres: 0 (every point) or from kMinVoxel to kMaxVoxel.
inline constexpr double kMinVoxel = 0.01, kMaxVoxel = 1000.0;
double parse_voxel(const std::string& text);
std::uint64_t parse_count(const std::string& text, const char* param);   // non-negative integer
// "xmin,ymin,xmax,ymax" or "xmin,ymin,zmin,xmax,ymax,zmax" (metres, map frame), min <= max.
EnuBox parse_enu_box(const std::string& text, const char* param);
// "west,south,east,north" (degrees; no antimeridian crossing), inside ±180 / ±90.
Wgs84Box parse_wgs84_box(const std::string& text, const char* param);

TrajectoryFormat parse_trajectory_format(const std::string& text);  // kitti | tum | geojson
std::string_view to_string(TrajectoryFormat format);
CloudFormat parse_cloud_format(const std::string& text);  // bin | kitti | pcd | compact

}  // namespace artslam::api
