#include "core/geo/enu_frame.hpp"

#include <GeographicLib/LocalCartesian.hpp>

namespace artslam {

struct EnuFrame::Impl {
  GeographicLib::LocalCartesian local;
};

EnuFrame::EnuFrame(const GeoPoint& origin)
    : origin_(origin),
      impl_(std::make_unique<Impl>(
          Impl{GeographicLib::LocalCartesian(origin.latitude, origin.longitude, origin.altitude)})) {}

EnuFrame::~EnuFrame() = default;
EnuFrame::EnuFrame(const EnuFrame& other) : origin_(other.origin_), impl_(std::make_unique<Impl>(*other.impl_)) {}
EnuFrame& EnuFrame::operator=(const EnuFrame& other) {
  if (this != &other) {
    origin_ = other.origin_;
    impl_ = std::make_unique<Impl>(*other.impl_);
  }
  return *this;
}

Eigen::Vector3d EnuFrame::to_enu(const GeoPoint& p) const {
  Eigen::Vector3d enu;
  impl_->local.Forward(p.latitude, p.longitude, p.altitude, enu.x(), enu.y(), enu.z());
  return enu;
}

GeoPoint EnuFrame::to_geodetic(const Eigen::Vector3d& enu) const {
  GeoPoint p;
  impl_->local.Reverse(enu.x(), enu.y(), enu.z(), p.latitude, p.longitude, p.altitude);
  return p;
}

}  // namespace artslam
