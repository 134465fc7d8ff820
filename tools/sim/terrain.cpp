#include "tools/sim/terrain.hpp"

#include <algorithm>
#include <cmath>

namespace artslam::sim {

namespace {

double ramp_total(const Ramp& r) { return r.grade * (r.length - r.knee); }

// Rise along the ramp and its derivative, for u metres past the start.
void ramp_profile(const Ramp& r, double u, double& rise, double& slope) {
  const double k = r.knee, L = r.length, g = r.grade;
  if (u <= 0) {
    rise = 0, slope = 0;
  } else if (u < k) {
    rise = g * u * u / (2 * k), slope = g * u / k;
  } else if (u <= L - k) {
    rise = g * k / 2 + g * (u - k), slope = g;
  } else if (u < L) {
    rise = ramp_total(r) - g * (L - u) * (L - u) / (2 * k), slope = g * (L - u) / k;
  } else {
    rise = ramp_total(r), slope = 0;
  }
}

}  // namespace

Terrain::Terrain(std::vector<Hill> hills, std::vector<Ramp> ramps) : hills_(std::move(hills)), ramps_(std::move(ramps)) {
  for (auto& r : ramps_) r.direction.normalize();
  for (const auto& h : hills_) {
    max_slope_ += std::abs(h.height) / h.sigma * 0.6066;  // max |d/dr| of a Gaussian is H/σ·e^{-1/2}
    (h.height > 0 ? max_h_ : min_h_) += h.height;
  }
  for (const auto& r : ramps_) {
    max_slope_ += r.grade;
    max_h_ += ramp_total(r);
  }
  max_slope_ = std::max(max_slope_, 1e-3);
}

double Terrain::height(double x, double y) const {
  double z = 0;
  for (const auto& h : hills_) {
    const double dx = x - h.center.x(), dy = y - h.center.y();
    z += h.height * std::exp(-(dx * dx + dy * dy) / (2 * h.sigma * h.sigma));
  }
  for (const auto& r : ramps_) {
    double rise, slope;
    ramp_profile(r, (Eigen::Vector2d(x, y) - r.start).dot(r.direction), rise, slope);
    z += rise;
  }
  return z;
}

Eigen::Vector2d Terrain::gradient(double x, double y) const {
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  for (const auto& h : hills_) {
    const Eigen::Vector2d d(x - h.center.x(), y - h.center.y());
    const double s2 = h.sigma * h.sigma;
    g += -h.height * std::exp(-d.squaredNorm() / (2 * s2)) / s2 * d;
  }
  for (const auto& r : ramps_) {
    double rise, slope;
    ramp_profile(r, (Eigen::Vector2d(x, y) - r.start).dot(r.direction), rise, slope);
    g += slope * r.direction;
  }
  return g;
}

Eigen::Vector3d Terrain::normal(double x, double y) const {
  const Eigen::Vector2d g = gradient(x, y);
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

void Terrain::build_cache(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double resolution) {
  cache_res_ = resolution;
  cache_lo_ = lo;
  cache_nx_ = static_cast<int>(std::ceil((hi.x() - lo.x()) / resolution)) + 2;
  cache_ny_ = static_cast<int>(std::ceil((hi.y() - lo.y()) / resolution)) + 2;
  cache_.assign(static_cast<std::size_t>(cache_nx_) * static_cast<std::size_t>(cache_ny_), 0.f);
  for (int j = 0; j < cache_ny_; ++j)
    for (int i = 0; i < cache_nx_; ++i)
      cache_[static_cast<std::size_t>(j) * static_cast<std::size_t>(cache_nx_) + static_cast<std::size_t>(i)] =
          static_cast<float>(height(lo.x() + i * resolution, lo.y() + j * resolution));
}

double Terrain::cached_height(double x, double y) const {
  const double fx = (x - cache_lo_.x()) / cache_res_, fy = (y - cache_lo_.y()) / cache_res_;
  if (cache_.empty() || fx < 0 || fy < 0 || fx >= cache_nx_ - 1 || fy >= cache_ny_ - 1) return height(x, y);
  const int i = static_cast<int>(fx), j = static_cast<int>(fy);
  const double u = fx - i, v = fy - j;
  const float* row = &cache_[static_cast<std::size_t>(j) * static_cast<std::size_t>(cache_nx_) + static_cast<std::size_t>(i)];
  const double h00 = row[0], h10 = row[1], h01 = row[cache_nx_], h11 = row[cache_nx_ + 1];
  return (1 - v) * ((1 - u) * h00 + u * h10) + v * ((1 - u) * h01 + u * h11);
}

bool Terrain::intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range, double& t) const {
  // Sphere tracing on a height field: f(t) = z(t) - h(xy(t)) changes at most K per metre,
  // so stepping f/K never jumps through the ground.
  const double K = std::abs(d.z()) + max_slope_ * std::hypot(d.x(), d.y());
  double s = 0.0;
  double f = o.z() - cached_height(o.x(), o.y());
  if (f <= 0) return false;  // starts below ground: no return
  double prev = 0.0;
  for (int iter = 0; iter < 400 && s < max_range; ++iter) {
    const Eigen::Vector3d p = o + s * d;
    if (d.z() >= 0 && p.z() > max_h_) return false;
    f = p.z() - cached_height(p.x(), p.y());
    if (f < 0) {
      // Crossed between prev and s (only possible through the minimum step): bisect.
      double lo = prev, hi = s;
      for (int k = 0; k < 12; ++k) {  // 0.02 m / 4096: far below the range noise
        const double mid = 0.5 * (lo + hi);
        const Eigen::Vector3d q = o + mid * d;
        (q.z() - cached_height(q.x(), q.y()) > 0 ? lo : hi) = mid;
      }
      t = 0.5 * (lo + hi);
      return t <= max_range;
    }
    if (f < 1e-3) {
      t = s;
      return true;
    }
    prev = s;
    s += std::max(f / K, 0.02);
  }
  return false;
}

}  // namespace artslam::sim
