#include "tools/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace artslam::sim {

float reflectance(Material m) {
  switch (m) {
    case Material::kAsphalt: return 0.12f;
    case Material::kConcrete: return 0.32f;
    case Material::kFacade: return 0.40f;
    case Material::kGlass: return 0.06f;
    case Material::kVegetation: return 0.45f;
    case Material::kBark: return 0.28f;
    case Material::kMetal: return 0.70f;
    case Material::kCarPaint: return 0.55f;
    case Material::kGrass: return 0.38f;
  }
  return 0.2f;
}

World::World(Terrain terrain, double cell_size) : terrain_(std::move(terrain)), cell_(cell_size) {}

void World::add(const Box& b) {
  boxes_.push_back(b);
  boxes_.back().cos_yaw = std::cos(b.yaw);
  boxes_.back().sin_yaw = std::sin(b.yaw);
}
void World::add(const Cylinder& c) { cylinders_.push_back(c); }
void World::add(const Ellipsoid& e) { ellipsoids_.push_back(e); }

void World::add_street(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double half_width) {
  const double len = (b - a).norm();
  if (len > 0) streets_.push_back({a, (b - a) / len, len, half_width});
}

Material World::ground_material(const Eigen::Vector2d& xy) const {
  for (const auto& s : streets_) {
    const Eigen::Vector2d d = xy - s.a;
    const double along = d.dot(s.dir);
    if (along < -s.half_width || along > s.length + s.half_width) continue;
    if (std::abs(d.x() * s.dir.y() - d.y() * s.dir.x()) <= s.half_width) return Material::kAsphalt;
  }
  return Material::kGrass;
}

void World::bounds_of(const Ref& r, Eigen::Vector2d& lo, Eigen::Vector2d& hi) const {
  if (r.kind == 0) {
    const Box& b = boxes_[r.index];
    const double c = std::abs(std::cos(b.yaw)), s = std::abs(std::sin(b.yaw));
    const Eigen::Vector2d ext(c * b.half_size.x() + s * b.half_size.y(), s * b.half_size.x() + c * b.half_size.y());
    lo = b.center - ext, hi = b.center + ext;
  } else if (r.kind == 1) {
    const Cylinder& c = cylinders_[r.index];
    lo = c.center.array() - c.radius, hi = c.center.array() + c.radius;
  } else {
    const Ellipsoid& e = ellipsoids_[r.index];
    lo = e.center.head<2>() - e.radii.head<2>(), hi = e.center.head<2>() + e.radii.head<2>();
  }
}

void World::finalize() {
  std::vector<Ref> all;
  for (std::uint32_t i = 0; i < boxes_.size(); ++i)
    all.push_back({0, i, static_cast<float>(boxes_[i].z_min), static_cast<float>(boxes_[i].z_max)});
  for (std::uint32_t i = 0; i < cylinders_.size(); ++i)
    all.push_back({1, i, static_cast<float>(cylinders_[i].z_min), static_cast<float>(cylinders_[i].z_max)});
  for (std::uint32_t i = 0; i < ellipsoids_.size(); ++i) {
    const auto& e = ellipsoids_[i];
    all.push_back({2, i, static_cast<float>(e.center.z() - e.radii.z()), static_cast<float>(e.center.z() + e.radii.z())});
  }
  for (const auto& r : all) {
    Eigen::Vector2d lo, hi;
    bounds_of(r, lo, hi);
    min_xy_ = min_xy_.cwiseMin(lo), max_xy_ = max_xy_.cwiseMax(hi);
  }
  if (all.empty()) min_xy_ = max_xy_ = Eigen::Vector2d::Zero();
  grid_origin_ = min_xy_.array() - cell_;
  nx_ = static_cast<int>(std::ceil((max_xy_.x() - grid_origin_.x()) / cell_)) + 2;
  ny_ = static_cast<int>(std::ceil((max_xy_.y() - grid_origin_.y()) / cell_)) + 2;
  std::vector<std::uint32_t> counts(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) + 1, 0);
  auto cells_of = [&](const Ref& r, auto&& fn) {
    Eigen::Vector2d lo, hi;
    bounds_of(r, lo, hi);
    const int x0 = static_cast<int>((lo.x() - grid_origin_.x()) / cell_), x1 = static_cast<int>((hi.x() - grid_origin_.x()) / cell_);
    const int y0 = static_cast<int>((lo.y() - grid_origin_.y()) / cell_), y1 = static_cast<int>((hi.y() - grid_origin_.y()) / cell_);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) fn(static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(x));
  };
  for (const auto& r : all) cells_of(r, [&](std::size_t k) { ++counts[k + 1]; });
  for (std::size_t k = 1; k < counts.size(); ++k) counts[k] += counts[k - 1];
  start_ = counts;
  refs_.resize(all.size() ? start_.back() : 0);
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (const auto& r : all) cells_of(r, [&](std::size_t k) { refs_[fill[k]++] = r; });
  cell_z_hi_.assign(counts.size() - 1, -1e30f);
  for (std::size_t k = 0; k + 1 < start_.size(); ++k)
    for (std::uint32_t i = start_[k]; i < start_[k + 1]; ++i) cell_z_hi_[k] = std::max(cell_z_hi_[k], refs_[i].z_hi);
}

namespace {

bool intersect_box(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, Hit& hit) {
  const double c = b.cos_yaw, s = b.sin_yaw;
  // Ray in the box's frame (rotate by -yaw about its centre).
  const double ox = c * (o.x() - b.center.x()) + s * (o.y() - b.center.y());
  const double oy = -s * (o.x() - b.center.x()) + c * (o.y() - b.center.y());
  const double dx = c * d.x() + s * d.y(), dy = -s * d.x() + c * d.y();
  const double lo[3] = {-b.half_size.x(), -b.half_size.y(), b.z_min};
  const double hi[3] = {b.half_size.x(), b.half_size.y(), b.z_max};
  const double oo[3] = {ox, oy, o.z()}, dd[3] = {dx, dy, d.z()};
  double t0 = 0.0, t1 = t_max;
  int axis = -1;
  double sign = 0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(dd[k]) < 1e-12) {
      if (oo[k] < lo[k] || oo[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - oo[k]) / dd[k], tb = (hi[k] - oo[k]) / dd[k];
    double sg = -1;
    if (ta > tb) std::swap(ta, tb), sg = 1;
    if (ta > t0) t0 = ta, axis = k, sign = sg;
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (axis < 0) return false;  // origin inside the box
  hit.range = t0;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[axis] = sign;
  hit.normal = Eigen::Vector3d(c * n.x() - s * n.y(), s * n.x() + c * n.y(), n.z());
  hit.material = b.material;
  return true;
}

bool intersect_cylinder(const Cylinder& cy, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, Hit& hit) {
  const Eigen::Vector2d p = o.head<2>() - cy.center, v = d.head<2>();
  const double a = v.squaredNorm();
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d normal;
  if (a > 1e-12) {
    const double b = p.dot(v), cc = p.squaredNorm() - cy.radius * cy.radius;
    const double disc = b * b - a * cc;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double z = o.z() + t * d.z();
      if (t > 0 && t < t_max && z >= cy.z_min && z <= cy.z_max) {
        best = t;
        const Eigen::Vector2d q = p + t * v;
        normal = Eigen::Vector3d(q.x(), q.y(), 0).normalized();
      }
    }
  }
  if (d.z() < -1e-12) {  // the top disc, seen from above
    const double t = (cy.z_max - o.z()) / d.z();
    if (t > 0 && t < std::min(best, t_max) && (p + t * v).squaredNorm() <= cy.radius * cy.radius)
      best = t, normal = Eigen::Vector3d::UnitZ();
  }
  if (!std::isfinite(best)) return false;
  hit = {best, normal, cy.material};
  return true;
}

bool intersect_ellipsoid(const Ellipsoid& e, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, Hit& hit) {
  const Eigen::Vector3d p = (o - e.center).cwiseQuotient(e.radii), v = d.cwiseQuotient(e.radii);
  const double a = v.squaredNorm(), b = p.dot(v), c = p.squaredNorm() - 1.0;
  const double disc = b * b - a * c;
  if (disc < 0) return false;
  const double t = (-b - std::sqrt(disc)) / a;
  if (t <= 0 || t >= t_max) return false;
  const Eigen::Vector3d q = p + t * v;
  hit = {t, q.cwiseQuotient(e.radii).normalized(), e.material};
  return true;
}

}  // namespace

bool World::intersect(const Ref& r, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, Hit& hit) const {
  switch (r.kind) {
    case 0: return intersect_box(boxes_[r.index], o, d, t_max, hit);
    case 1: return intersect_cylinder(cylinders_[r.index], o, d, t_max, hit);
    default: return intersect_ellipsoid(ellipsoids_[r.index], o, d, t_max, hit);
  }
}

std::optional<Hit> World::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range) const {
  Hit best;
  best.range = max_range;
  bool found = false;
  double t_ground = 0;
  if (terrain_.intersect(o, d, max_range, t_ground)) {
    const Eigen::Vector3d p = o + t_ground * d;
    best = {t_ground, terrain_.normal(p.x(), p.y()), ground_material(p.head<2>())};
    found = true;
  }
  if (nx_ == 0) return found ? std::optional<Hit>(best) : std::nullopt;

  // 2-D DDA through the grid cells the ray's footprint crosses, nearest first.
  const double gx = (o.x() - grid_origin_.x()) / cell_, gy = (o.y() - grid_origin_.y()) / cell_;
  const double dx = d.x(), dy = d.y();
  // Clip the ray to the grid rectangle.
  double t_enter = 0, t_exit = best.range;
  const double w = nx_ * cell_, h = ny_ * cell_;
  const double ox = o.x() - grid_origin_.x(), oy = o.y() - grid_origin_.y();
  for (int k = 0; k < 2; ++k) {
    const double oc = k == 0 ? ox : oy, dc = k == 0 ? dx : dy, ext = k == 0 ? w : h;
    if (std::abs(dc) < 1e-12) {
      if (oc < 0 || oc >= ext) return found ? std::optional<Hit>(best) : std::nullopt;
    } else {
      double ta = (0 - oc) / dc, tb = (ext - oc) / dc;
      if (ta > tb) std::swap(ta, tb);
      t_enter = std::max(t_enter, ta), t_exit = std::min(t_exit, tb);
    }
  }
  if (t_enter > t_exit) return found ? std::optional<Hit>(best) : std::nullopt;
  const double sx = gx + t_enter * dx / cell_, sy = gy + t_enter * dy / cell_;
  int ix = std::clamp(static_cast<int>(sx), 0, nx_ - 1), iy = std::clamp(static_cast<int>(sy), 0, ny_ - 1);
  const int step_x = dx > 0 ? 1 : -1, step_y = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double tdx = std::abs(dx) > 1e-12 ? cell_ / std::abs(dx) : inf;
  const double tdy = std::abs(dy) > 1e-12 ? cell_ / std::abs(dy) : inf;
  double tmx = std::abs(dx) > 1e-12 ? ((ix + (dx > 0 ? 1 : 0)) * cell_ - ox) / dx : inf;
  double tmy = std::abs(dy) > 1e-12 ? ((iy + (dy > 0 ? 1 : 0)) * cell_ - oy) / dy : inf;
  double t_cell = t_enter;
  while (true) {
    const std::size_t k = static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(ix);
    const double t_next = std::min(tmx, tmy);
    // The ray's height range inside this cell: most rays pass over the low clutter of most cells.
    const double za = o.z() + t_cell * d.z(), zb = o.z() + std::min(t_next, best.range) * d.z();
    const float ray_lo = static_cast<float>(std::min(za, zb)), ray_hi = static_cast<float>(std::max(za, zb));
    if (ray_lo <= cell_z_hi_[k]) {
      for (std::uint32_t i = start_[k]; i < start_[k + 1]; ++i) {
        const Ref& r = refs_[i];
        if (ray_lo > r.z_hi || ray_hi < r.z_lo) continue;
        Hit h;
        if (intersect(r, o, d, best.range, h) && h.range < best.range) best = h, found = true;
      }
    }
    t_cell = t_next;
    if (best.range <= t_next || t_next > t_exit) break;
    if (tmx < tmy) {
      ix += step_x, tmx += tdx;
      if (ix < 0 || ix >= nx_) break;
    } else {
      iy += step_y, tmy += tdy;
      if (iy < 0 || iy >= ny_) break;
    }
  }
  return found ? std::optional<Hit>(best) : std::nullopt;
}

}  // namespace artslam::sim
