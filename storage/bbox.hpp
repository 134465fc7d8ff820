#pragma once
#include <Eigen/Geometry>
#include <limits>

#include "core/geo/enu_frame.hpp"
#include "core/types/point_cloud.hpp"

namespace artslam::storage {

// An axis-aligned box in a map's ENU frame, metres (the CLI's --bbox xmin,ymin,xmax,ymax[,zmin,zmax]);
// z is unbounded unless given. Bounds are inclusive.
struct BBox {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());

  static BBox xy(double xmin, double ymin, double xmax, double ymax);
  static BBox xyz(double xmin, double ymin, double zmin, double xmax, double ymax, double zmax);

  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  bool intersects(const BBox& o) const {
    return (min.array() <= o.max.array()).all() && (o.min.array() <= max.array()).all();
  }
};

// A longitude/latitude box on WGS84, degrees, longitude first as in GeoJSON (the CLI's --bbox-wgs84
// west,south,east,north); any height.
struct BBoxWgs84 {
  double west = 0, south = 0, east = 0, north = 0;
  bool contains(const GeoPoint& p) const {
    return p.longitude >= west && p.longitude <= east && p.latitude >= south && p.latitude <= north;
  }
};

// Throws StoreError(kInvalid) naming the field: min > max, NaN; west > east (boxes across the
// antimeridian are not supported), latitudes outside ±90, longitudes outside ±180.
void validate(const BBox& box);
void validate(const BBoxWgs84& box);

// The bounds of `cloud` (in its own frame); an empty cloud gives an empty box (min > max).
BBox cloud_bounds(const PointCloud& cloud);
// The axis-aligned box holding `local` moved by `pose`: the box of its eight moved corners. This is the
// map-frame extent a keyframe is indexed by (storage/schema.cpp keyframe_bounds).
BBox transformed_bounds(const BBox& local, const Eigen::Isometry3d& pose);
// The ENU box spanned by the WGS84 box's edges (sampled densely, at the origin's height) in `frame`; z
// unbounded. Keyframe searches use it; point crops test each point's own longitude and latitude.
BBox enu_bounds(const BBoxWgs84& box, const EnuFrame& frame);

}  // namespace artslam::storage
