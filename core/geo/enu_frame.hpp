#pragma once
#include <Eigen/Core>
#include <memory>

namespace artslam {

struct GeoPoint {
  double latitude = 0.0;   // degrees, WGS84
  double longitude = 0.0;  // degrees, WGS84
  double altitude = 0.0;   // metres above the WGS84 ellipsoid
};

// The local East-North-Up frame at a geodetic origin (DESIGN §5): a map's frame. Wraps
// GeographicLib::LocalCartesian so that GeographicLib stays out of the rest of the code.
class EnuFrame {
 public:
  explicit EnuFrame(const GeoPoint& origin);
  ~EnuFrame();
  EnuFrame(const EnuFrame& other);
  EnuFrame& operator=(const EnuFrame& other);

  const GeoPoint& origin() const { return origin_; }
  Eigen::Vector3d to_enu(const GeoPoint& p) const;
  GeoPoint to_geodetic(const Eigen::Vector3d& enu) const;

 private:
  struct Impl;
  GeoPoint origin_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace artslam
