#include "core/geo/crs_json.hpp"

#include <stdexcept>

namespace artslam {

nlohmann::json crs_json(const Crs& crs) {
  nlohmann::json j = {{"kind", std::string(to_string(crs.kind))}, {"name", crs.name}, {"axes", crs.axes}};
  if (crs.epsg != 0) j["epsg"] = crs.epsg;
  if (crs.kind == CrsKind::kUtm) {
    j["zone"] = crs.zone;
    j["hemisphere"] = crs.northp ? "N" : "S";
  }
  return j;
}

nlohmann::json origin_json(const GeoPoint& origin) {
  return {{"latitude", origin.latitude}, {"longitude", origin.longitude}, {"height", origin.altitude},
          {"datum", kDatum}, {"units", "degrees, degrees, metres above the ellipsoid"}};
}

namespace {

template <class T>
T field(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw std::invalid_argument(where + ": missing field '" + key + "'");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw std::invalid_argument(where + ": field '" + key + "' has the wrong type");
  }
}

}  // namespace

Crs crs_from_json(const nlohmann::json& j, const std::string& where) {
  const auto kind = enum_from_string<CrsKind>(field<std::string>(j, "kind", where));
  if (!kind) throw std::invalid_argument(where + ": crs kind must be one of " + allowed_names<CrsKind>());
  Crs crs;
  switch (*kind) {
    case CrsKind::kEnu: crs = enu_crs(); break;
    case CrsKind::kEcef: crs = ecef_crs(); break;
    case CrsKind::kUtm: {
      const int zone = field<int>(j, "zone", where);
      const auto hemisphere = field<std::string>(j, "hemisphere", where);
      if (hemisphere != "N" && hemisphere != "S") throw std::invalid_argument(where + ": hemisphere must be N or S");
      try {
        crs = utm_zone_crs(zone, hemisphere == "N");
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(where + ": " + e.what());
      }
      break;
    }
  }
  return crs;
}

GeoPoint origin_from_json(const nlohmann::json& j, const std::string& where) {
  return {field<double>(j, "latitude", where), field<double>(j, "longitude", where),
          field<double>(j, "height", where)};
}

}  // namespace artslam
