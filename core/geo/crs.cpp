#include "core/geo/crs.hpp"

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace artslam {

Crs enu_crs() {
  return {CrsKind::kEnu, 0, 0, true, "local ENU at the map origin (WGS 84 ellipsoid)", "east north up"};
}

Crs ecef_crs() { return {CrsKind::kEcef, 4978, 0, true, "WGS 84 (geocentric, ECEF)", "X Y Z"}; }

Crs utm_crs(const GeoPoint& origin) {
  if (!(std::abs(origin.latitude) <= 90.0) || !std::isfinite(origin.longitude))
    throw std::invalid_argument("map origin latitude/longitude out of range");
  const int zone = GeographicLib::UTMUPS::StandardZone(origin.latitude, origin.longitude);
  if (zone == GeographicLib::UTMUPS::UPS)
    throw std::invalid_argument("map origin at latitude " + std::to_string(origin.latitude) +
                                " is in a polar cap where UTM is not defined (beyond 84N/80S)");
  return utm_zone_crs(zone, origin.latitude >= 0);
}

Crs utm_zone_crs(int zone, bool northp) {
  if (zone < 1 || zone > 60) throw std::invalid_argument("UTM zone " + std::to_string(zone) + " is not 1..60");
  return {CrsKind::kUtm, (northp ? 32600 : 32700) + zone, zone, northp,
          "WGS 84 / UTM zone " + std::to_string(zone) + (northp ? "N" : "S"), "easting northing height"};
}

Crs crs_for(CrsKind kind, const GeoPoint& origin) {
  switch (kind) {
    case CrsKind::kUtm: return utm_crs(origin);
    case CrsKind::kEcef: return ecef_crs();
    case CrsKind::kEnu: break;
  }
  return enu_crs();
}

Eigen::Vector3d geodetic_to_crs(const GeoPoint& p, const Crs& crs) {
  Eigen::Vector3d out;
  switch (crs.kind) {
    case CrsKind::kUtm:
      try {
        int zone = 0;
        bool northp = true;
        double x = 0, y = 0;
        GeographicLib::UTMUPS::Forward(p.latitude, p.longitude, zone, northp, x, y, crs.zone);
        // Forward picks the hemisphere from the latitude; carry the northing over to the map's.
        if (northp != crs.northp)
          GeographicLib::UTMUPS::Transfer(zone, northp, x, y, crs.zone, crs.northp, x, y, zone);
        out << x, y, p.altitude;
      } catch (const GeographicLib::GeographicErr& e) {
        throw std::invalid_argument(crs.name + ": " + e.what());
      }
      return out;
    case CrsKind::kEcef:
      GeographicLib::Geocentric::WGS84().Forward(p.latitude, p.longitude, p.altitude, out.x(), out.y(), out.z());
      return out;
    case CrsKind::kEnu: break;
  }
  throw std::invalid_argument("geodetic_to_crs: ENU needs a frame (use CrsTransform)");
}

GeoPoint crs_to_geodetic(const Eigen::Vector3d& p, const Crs& crs) {
  GeoPoint g;
  switch (crs.kind) {
    case CrsKind::kUtm:
      try {
        GeographicLib::UTMUPS::Reverse(crs.zone, crs.northp, p.x(), p.y(), g.latitude, g.longitude);
      } catch (const GeographicLib::GeographicErr& e) {
        throw std::invalid_argument(crs.name + ": " + e.what());
      }
      g.altitude = p.z();
      return g;
    case CrsKind::kEcef:
      GeographicLib::Geocentric::WGS84().Reverse(p.x(), p.y(), p.z(), g.latitude, g.longitude, g.altitude);
      return g;
    case CrsKind::kEnu: break;
  }
  throw std::invalid_argument("crs_to_geodetic: ENU needs a frame (use CrsTransform)");
}

CrsTransform::CrsTransform(const EnuFrame& frame, const Crs& crs) : frame_(frame), crs_(crs) {
  if (crs.kind == CrsKind::kEcef) {
    std::vector<double> m(9);  // row-major, ecef = m * enu (GeographicLib's convention)
    const GeoPoint& o = frame.origin();
    GeographicLib::Geocentric::WGS84().Forward(o.latitude, o.longitude, o.altitude, ecef_origin_.x(),
                                               ecef_origin_.y(), ecef_origin_.z(), m);
    for (int i = 0; i < 9; ++i) ecef_from_enu_(i / 3, i % 3) = m[static_cast<std::size_t>(i)];
  }
}

Eigen::Vector3d CrsTransform::from_enu(const Eigen::Vector3d& enu) const {
  switch (crs_.kind) {
    case CrsKind::kEnu: return enu;
    case CrsKind::kEcef: return ecef_origin_ + ecef_from_enu_ * enu;
    case CrsKind::kUtm: break;
  }
  return geodetic_to_crs(frame_.to_geodetic(enu), crs_);
}

Eigen::Vector3d CrsTransform::to_enu(const Eigen::Vector3d& p) const {
  switch (crs_.kind) {
    case CrsKind::kEnu: return p;
    case CrsKind::kEcef: return ecef_from_enu_.transpose() * (p - ecef_origin_);
    case CrsKind::kUtm: break;
  }
  return frame_.to_enu(crs_to_geodetic(p, crs_));
}

}  // namespace artslam
