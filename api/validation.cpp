#include "api/validation.hpp"

#include <cctype>
#include <cmath>
#include <sstream>
#include <vector>

#include "api/errors.hpp"

namespace artslam::api {

void validate_name(const std::string& name, const char* what) {
  const std::string w(what);
  if (name.empty() || name.size() > 64) throw bad_request(w + " name must have 1 to 64 characters");
  if (!std::isalnum(static_cast<unsigned char>(name[0])))
    throw bad_request(w + " name '" + printable(name) + "' must start with a letter or a digit");
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-')
      throw bad_request(w + " name '" + printable(name) + "' may hold only letters, digits, '.', '_' and '-'");
  if (is_id_reference(name)) throw bad_request(w + " name '" + printable(name) + "' must not be all digits (that is an id)");
}

bool is_id_reference(std::string_view ref) {
  if (ref.empty() || ref.size() > 18) return false;
  for (char c : ref)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

bool is_utf8(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    int extra = 0;
    std::uint32_t cp = 0;
    if (c < 0x80) { ++i; continue; }
    if ((c & 0xE0) == 0xC0) extra = 1, cp = c & 0x1F;
    else if ((c & 0xF0) == 0xE0) extra = 2, cp = c & 0x0F;
    else if ((c & 0xF8) == 0xF0) extra = 3, cp = c & 0x07;
    else return false;
    if (i + static_cast<std::size_t>(extra) >= text.size()) return false;  // truncated
    for (int k = 1; k <= extra; ++k) {
      const auto n = static_cast<unsigned char>(text[i + static_cast<std::size_t>(k)]);
      if ((n & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (n & 0x3F);
    }
    static constexpr std::uint32_t kLeast[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kLeast[extra] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += static_cast<std::size_t>(extra) + 1;
  }
  return true;
}

std::string printable(std::string_view text) {
  static constexpr std::size_t kMax = 64;
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7F) {
      out += static_cast<char>(c);
    } else {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (text.size() > kMax) out += "...";
  return out;
}

double parse_number(const std::string& text, const char* param) {
  std::size_t pos = 0;
  double v = 0;
  // Decimal only: std::stod would take "0x10", "inf" and "nan" too.
  const bool decimal = text.find_first_not_of("0123456789+-.eE") == std::string::npos;
  try {
    if (!decimal) throw std::invalid_argument(text);
    v = std::stod(text, &pos);
  } catch (...) {
    pos = 0;
  }
  if (text.empty() || pos != text.size() || !std::isfinite(v))
    throw bad_request(std::string("parameter '") + param + "': '" + text + "' is not a finite number");
  return v;
}

double parse_voxel(const std::string& text) {
  const double v = parse_number(text, "voxel");
  if (v != 0 && !(v >= kMinVoxel && v <= kMaxVoxel))
    throw bad_request("parameter 'voxel': " + text + " is not 0 (every point) nor within [0.01, 1000] m");
  return v;
}

std::uint64_t parse_count(const std::string& text, const char* param) {
  if (text.empty() || text.size() > 19)
    throw bad_request(std::string("parameter '") + param + "': '" + text + "' is not a non-negative integer");
  for (char c : text)
    if (!std::isdigit(static_cast<unsigned char>(c)))
      throw bad_request(std::string("parameter '") + param + "': '" + text + "' is not a non-negative integer");
  return std::stoull(text);
}

namespace {
std::vector<double> number_list(const std::string& text, const char* param) {
  std::vector<double> values;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) values.push_back(parse_number(item, param));
  return values;
}
}  // namespace

EnuBox parse_enu_box(const std::string& text, const char* param) {
  const auto v = number_list(text, param);
  EnuBox box;
  if (v.size() == 4) {
    box.min.head<2>() << v[0], v[1];
    box.max.head<2>() << v[2], v[3];
  } else if (v.size() == 6) {
    box.min << v[0], v[1], v[2];
    box.max << v[3], v[4], v[5];
  } else {
    throw bad_request(std::string("parameter '") + param +
                      "' must be xmin,ymin,xmax,ymax or xmin,ymin,zmin,xmax,ymax,zmax (metres)");
  }
  for (int k = 0; k < 3; ++k)
    if (box.min[k] > box.max[k])
      throw bad_request(std::string("parameter '") + param + "': min > max on axis " + "xyz"[k]);
  return box;
}

Wgs84Box parse_wgs84_box(const std::string& text, const char* param) {
  const auto v = number_list(text, param);
  if (v.size() != 4)
    throw bad_request(std::string("parameter '") + param + "' must be west,south,east,north (degrees)");
  const Wgs84Box box{v[0], v[1], v[2], v[3]};
  const std::string p = std::string("parameter '") + param + "': ";
  if (std::abs(box.west) > 180 || std::abs(box.east) > 180) throw bad_request(p + "longitudes must be within ±180");
  if (std::abs(box.south) > 90 || std::abs(box.north) > 90) throw bad_request(p + "latitudes must be within ±90");
  if (box.west > box.east) throw bad_request(p + "west > east (boxes across the antimeridian are not supported)");
  if (box.south > box.north) throw bad_request(p + "south > north");
  return box;
}

TrajectoryFormat parse_trajectory_format(const std::string& text) {
  if (text == "kitti") return TrajectoryFormat::kKitti;
  if (text == "tum") return TrajectoryFormat::kTum;
  if (text == "geojson") return TrajectoryFormat::kGeoJson;
  throw bad_request("parameter 'format': '" + text + "' is not kitti, tum or geojson");
}

std::string_view to_string(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kKitti: return "kitti";
    case TrajectoryFormat::kTum: return "tum";
    case TrajectoryFormat::kGeoJson: return "geojson";
  }
  return "kitti";
}

CloudFormat parse_cloud_format(const std::string& text) {
  if (text == "bin" || text == "kitti" || text == "kitti_bin") return CloudFormat::kKittiBin;
  if (text == "pcd") return CloudFormat::kPcd;
  if (text == "compact") return CloudFormat::kCompact;
  throw unsupported_media_type("scan format '" + text + "' is not bin (KITTI .bin), pcd or compact");
}

}  // namespace artslam::api
