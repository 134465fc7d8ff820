#include "storage/bbox.hpp"

#include <cmath>
#include <string>

#include "storage/sqlite.hpp"

namespace artslam::storage {

namespace {
[[noreturn]] void invalid(const std::string& why) { throw StoreError("invalid box: " + why, StoreErrc::kInvalid); }
}  // namespace

BBox BBox::xy(double xmin, double ymin, double xmax, double ymax) {
  BBox b;
  b.min.head<2>() = Eigen::Vector2d(xmin, ymin);
  b.max.head<2>() = Eigen::Vector2d(xmax, ymax);
  return b;
}

BBox BBox::xyz(double xmin, double ymin, double zmin, double xmax, double ymax, double zmax) {
  return BBox{Eigen::Vector3d(xmin, ymin, zmin), Eigen::Vector3d(xmax, ymax, zmax)};
}

void validate(const BBox& box) {
  static const char* axis[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    if (std::isnan(box.min[a]) || std::isnan(box.max[a])) invalid(std::string(axis[a]) + " is not a number");
    if (box.min[a] > box.max[a])
      invalid(std::string(axis[a]) + "min " + std::to_string(box.min[a]) + " > " + axis[a] + "max " +
              std::to_string(box.max[a]));
  }
}

void validate(const BBoxWgs84& b) {
  for (double v : {b.west, b.south, b.east, b.north})
    if (!std::isfinite(v)) invalid("a WGS84 bound is not a finite number");
  if (b.south < -90 || b.north > 90) invalid("latitudes must be within [-90, 90]");
  if (b.west < -180 || b.east > 180) invalid("longitudes must be within [-180, 180]");
  if (b.south > b.north) invalid("south " + std::to_string(b.south) + " > north " + std::to_string(b.north));
  if (b.west > b.east)
    invalid("west " + std::to_string(b.west) + " > east " + std::to_string(b.east) +
            " (boxes across the antimeridian are not supported)");
}

BBox cloud_bounds(const PointCloud& cloud) {
  BBox b{Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
         Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity())};
  for (const auto& p : cloud.points) {
    b.min = b.min.cwiseMin(p.cast<double>());
    b.max = b.max.cwiseMax(p.cast<double>());
  }
  return b;
}

BBox transformed_bounds(const BBox& local, const Eigen::Isometry3d& pose) {
  if ((local.min.array() > local.max.array()).any()) {  // empty: a point at the pose
    const Eigen::Vector3d t = pose.translation();
    return BBox{t, t};
  }
  BBox b{Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
         Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity())};
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d c((corner & 1) ? local.max.x() : local.min.x(), (corner & 2) ? local.max.y() : local.min.y(),
                            (corner & 4) ? local.max.z() : local.min.z());
    const Eigen::Vector3d p = pose * c;
    b.min = b.min.cwiseMin(p);
    b.max = b.max.cwiseMax(p);
  }
  return b;
}

BBox enu_bounds(const BBoxWgs84& box, const EnuFrame& frame) {
  constexpr int kSamples = 64;  // per edge: parallels curve in ENU, so the corners alone are not enough
  BBox b{Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
         Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity())};
  const double h = frame.origin().altitude;
  auto add = [&](double lat, double lon) {
    const Eigen::Vector3d p = frame.to_enu(GeoPoint{lat, lon, h});
    b.min.head<2>() = b.min.head<2>().cwiseMin(p.head<2>());
    b.max.head<2>() = b.max.head<2>().cwiseMax(p.head<2>());
  };
  for (int i = 0; i <= kSamples; ++i) {
    const double f = static_cast<double>(i) / kSamples;
    const double lat = box.south + f * (box.north - box.south), lon = box.west + f * (box.east - box.west);
    add(box.south, lon), add(box.north, lon), add(lat, box.west), add(lat, box.east);
  }
  b.min.z() = -std::numeric_limits<double>::infinity();
  b.max.z() = std::numeric_limits<double>::infinity();
  return b;
}

}  // namespace artslam::storage
