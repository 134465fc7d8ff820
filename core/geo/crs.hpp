#pragma once
#include <Eigen/Core>
#include <array>
#include <span>
#include <string>
#include <string_view>

#include "core/config/named_enum.hpp"
#include "core/geo/enu_frame.hpp"

namespace artslam {

// The coordinate reference systems a map is exported in (DESIGN §5). All share the WGS84 ellipsoid and
// keep heights ellipsoidal (no geoid model): UTM z is the height above the ellipsoid, not above sea level.
enum class CrsKind { kEnu, kUtm, kEcef };
inline std::span<const std::string_view> enum_names(CrsKind) {
  static constexpr std::array<std::string_view, 3> names{"enu", "utm", "ecef"};
  return names;
}

struct Crs {
  CrsKind kind = CrsKind::kEnu;
  int epsg = 0;        // 326zz / 327zz for UTM, 4978 for ECEF, 0 for ENU (a local frame has no code)
  int zone = 0;        // UTM zone 1..60; 0 otherwise
  bool northp = true;  // UTM hemisphere (false: false northing 10 000 km)
  std::string name;    // "WGS 84 / UTM zone 32N", EPSG's name where there is one
  std::string axes;    // "easting northing height", ...
};

Crs enu_crs();
Crs ecef_crs();
// The UTM zone and hemisphere of `origin` (standard rules, including the Norway/Svalbard exceptions).
// Throws std::invalid_argument in the polar caps (beyond 84°N / 80°S), where UTM is not defined.
Crs utm_crs(const GeoPoint& origin);
// A given UTM zone (1..60; std::invalid_argument otherwise) and hemisphere.
Crs utm_zone_crs(int zone, bool northp);
// One of the three, for a map anchored at `origin`.
Crs crs_for(CrsKind kind, const GeoPoint& origin);

// Geodetic to and from a CRS. UTM uses crs.zone and crs.northp for every point, even one beyond the zone's
// border or across the equator (northings continue: negative, or above 10 000 km), so a map stays in one
// zone. UTM throws std::invalid_argument for points more than ~1000 km outside the zone; ENU is not
// accepted here (it needs a frame: use CrsTransform).
Eigen::Vector3d geodetic_to_crs(const GeoPoint& p, const Crs& crs);
GeoPoint crs_to_geodetic(const Eigen::Vector3d& p, const Crs& crs);

// Map-frame (ENU) points to a CRS and back, for one map. ECEF is the exact rigid transform of the local
// frame (origin's ECEF + its ENU-to-ECEF rotation, GeographicLib::Geocentric); UTM goes through geodetic
// coordinates. Thread-safe (no mutable state), so callers may convert in parallel.
class CrsTransform {
 public:
  CrsTransform(const EnuFrame& frame, const Crs& crs);
  CrsTransform(const EnuFrame& frame, CrsKind kind) : CrsTransform(frame, crs_for(kind, frame.origin())) {}

  const Crs& crs() const { return crs_; }
  const EnuFrame& frame() const { return frame_; }
  Eigen::Vector3d from_enu(const Eigen::Vector3d& enu) const;
  Eigen::Vector3d to_enu(const Eigen::Vector3d& p) const;

 private:
  EnuFrame frame_;
  Crs crs_;
  Eigen::Vector3d ecef_origin_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ecef_from_enu_ = Eigen::Matrix3d::Identity();
};

}  // namespace artslam
