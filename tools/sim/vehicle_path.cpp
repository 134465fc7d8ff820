#include "tools/sim/vehicle_path.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace artslam::sim {

namespace {
constexpr double kLateralAccel = 2.5;  // m/s², comfortable cornering
constexpr double kAccel = 1.5;         // m/s², braking and speeding up
}  // namespace

VehiclePath::VehiclePath(const std::vector<Eigen::Vector2d>& c, double length, double duration, const Terrain& terrain,
                         double sensor_height, double corner_radius)
    : terrain_(terrain), sensor_height_(sensor_height), length_(length) {
  if (c.size() < 2) throw std::invalid_argument("a route needs two points");
  // Rounded corners: each corner is replaced by an arc tangent to both streets.
  Eigen::Vector2d cursor = c[0];
  double s = 0;
  for (std::size_t i = 1; i < c.size(); ++i) {
    const Eigen::Vector2d d0 = (c[i] - c[i - 1]).normalized();
    Eigen::Vector2d end = c[i];
    if (i + 1 < c.size()) {
      const Eigen::Vector2d d1 = (c[i + 1] - c[i]).normalized();
      const double turn = std::atan2(d0.x() * d1.y() - d0.y() * d1.x(), d0.dot(d1));
      if (std::abs(turn) > 1e-3) {
        const double max_tangent = 0.45 * std::min((c[i] - c[i - 1]).norm(), (c[i + 1] - c[i]).norm());
        const double r = std::min(corner_radius, max_tangent / std::tan(std::abs(turn) / 2));
        const double tangent = r * std::tan(std::abs(turn) / 2);
        end = c[i] - tangent * d0;
        pieces_.push_back({false, cursor, end, {}, 0, 0, 0, s, (end - cursor).norm()});
        s += pieces_.back().len;
        const Eigen::Vector2d left(-d0.y(), d0.x());
        const Eigen::Vector2d center = end + (turn > 0 ? 1.0 : -1.0) * r * left;
        const double a0 = std::atan2(end.y() - center.y(), end.x() - center.x());
        pieces_.push_back({true, {}, {}, center, r, a0, turn, s, r * std::abs(turn)});
        s += pieces_.back().len;
        cursor = c[i] + tangent * d1;
        continue;
      }
    }
    pieces_.push_back({false, cursor, end, {}, 0, 0, 0, s, (end - cursor).norm()});
    s += pieces_.back().len;
    cursor = end;
  }
  if (s < length - 1e-6) throw std::invalid_argument("route is shorter than the drive");

  // Speed limit along the path from the curvature, then acceleration limits both ways.
  const std::size_t n = static_cast<std::size_t>(std::ceil(length / ds_)) + 1;
  std::vector<double> limit(n, 1e9);
  for (std::size_t k = 0; k < n; ++k) {
    const double sk = std::min(length, static_cast<double>(k) * ds_);
    for (const auto& p : pieces_)
      if (p.arc && sk >= p.s0 - 1e-9 && sk <= p.s0 + p.len + 1e-9) limit[k] = std::sqrt(kLateralAccel * p.radius);
  }
  auto total_time = [&](double cruise, std::vector<double>* times) {
    std::vector<double> v(n);
    for (std::size_t k = 0; k < n; ++k) v[k] = std::min(cruise, limit[k]);
    for (std::size_t k = 1; k < n; ++k) v[k] = std::min(v[k], std::sqrt(v[k - 1] * v[k - 1] + 2 * kAccel * ds_));
    for (std::size_t k = n - 1; k-- > 0;) v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2 * kAccel * ds_));
    double t = 0;
    if (times) times->assign(n, 0.0);
    for (std::size_t k = 1; k < n; ++k) {
      t += 2 * ds_ / (v[k - 1] + v[k]);
      if (times) (*times)[k] = t;
    }
    return t;
  };
  double lo = 0.2, hi = 60.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (total_time(mid, nullptr) > duration ? lo : hi) = mid;
  }
  cruise_ = hi;
  total_time(cruise_, &time_of_s_);
  // Scale so the drive takes exactly `duration` (the bisection leaves a tiny remainder).
  const double scale = duration > 0 ? duration / time_of_s_.back() : 1.0;
  for (auto& t : time_of_s_) t *= scale;
}

double VehiclePath::distance_at(double t, bool extended) const {
  const std::size_t n = time_of_s_.size();
  if (extended && t < 0 && n >= 2) return t * ds_ / (time_of_s_[1] - time_of_s_[0]);
  if (extended && t > time_of_s_.back() && n >= 3)
    return length_ + (t - time_of_s_.back()) * ds_ / (time_of_s_[n - 2] - time_of_s_[n - 3]);
  if (t <= 0) return 0;
  if (t >= time_of_s_.back()) return length_;
  const auto it = std::upper_bound(time_of_s_.begin(), time_of_s_.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - time_of_s_.begin());
  const double t0 = time_of_s_[k - 1], t1 = time_of_s_[k];
  return std::min(length_, ds_ * (static_cast<double>(k - 1) + (t - t0) / (t1 - t0)));
}

void VehiclePath::point_at(double s, Eigen::Vector2d& p, double& heading) const {
  const Piece* piece = &pieces_.back();
  for (const auto& q : pieces_)
    if (s <= q.s0 + q.len) {
      piece = &q;
      break;
    }
  // Before the first street and past the last one the route goes straight on (extended poses only).
  const bool first = piece == &pieces_.front(), last = piece == &pieces_.back();
  const double u = piece->arc ? std::clamp(s - piece->s0, 0.0, piece->len)
                              : std::clamp(s - piece->s0, first ? -1e9 : 0.0, last ? 1e9 : piece->len);
  if (!piece->arc) {
    const Eigen::Vector2d d = (piece->b - piece->a).normalized();
    p = piece->a + u * d;
    heading = std::atan2(d.y(), d.x());
  } else {
    const double dir = piece->sweep > 0 ? 1.0 : -1.0;
    const double a = piece->angle0 + dir * u / piece->radius;
    p = piece->center + piece->radius * Eigen::Vector2d(std::cos(a), std::sin(a));
    heading = a + dir * M_PI / 2;
  }
}

Eigen::Isometry3d VehiclePath::lidar_pose(double t, bool extended) const {
  Eigen::Vector2d xy;
  double heading;
  point_at(distance_at(t, extended), xy, heading);
  // Body axes: up = ground normal, forward = heading projected onto the ground plane.
  const Eigen::Vector3d up = terrain_.normal(xy.x(), xy.y());
  const Eigen::Vector3d h(std::cos(heading), std::sin(heading), 0);
  const Eigen::Vector3d forward = (h - h.dot(up) * up).normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = forward;
  pose.linear().col(1) = up.cross(forward);
  pose.linear().col(2) = up;
  pose.translation() = Eigen::Vector3d(xy.x(), xy.y(), terrain_.height(xy.x(), xy.y())) + sensor_height_ * up;
  return pose;
}

}  // namespace artslam::sim
