#pragma once
// JSON forms of the CRS and the map origin, shared by the export sidecars and georef.json. Internal to
// core's .cpp files (nlohmann-json is a private dependency of artslam_core).
#include <nlohmann/json.hpp>
#include <string>

#include "core/geo/crs.hpp"

namespace artslam {

inline constexpr const char* kDatum = "WGS84 ellipsoid";

nlohmann::json crs_json(const Crs& crs);
nlohmann::json origin_json(const GeoPoint& origin);
// The inverse of crs_json / origin_json; `where` (the JSON key) starts the std::invalid_argument message.
Crs crs_from_json(const nlohmann::json& j, const std::string& where);
GeoPoint origin_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace artslam
