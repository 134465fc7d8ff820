#include "core/loop/scan_context.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace artslam {

ScanContext make_scan_context(const PointCloud& cloud, const ScanContextConfig& config, double height_offset,
                              const Eigen::Vector2f& centre) {
  ScanContext sc;
  sc.rings = config.rings;
  sc.sectors = config.sectors;
  sc.bins = Eigen::MatrixXf::Zero(sc.rings, sc.sectors);
  const double ring_width = config.max_range / sc.rings;
  const double sector_width = 2.0 * M_PI / sc.sectors;
  for (const auto& point : cloud.points) {
    const Eigen::Vector3f p(point.x() - centre.x(), point.y() - centre.y(), point.z());
    const double range = std::hypot(p.x(), p.y());
    if (!(range < config.max_range) || !std::isfinite(p.z())) continue;
    const int ring = std::min(sc.rings - 1, static_cast<int>(range / ring_width));
    const double azimuth = std::atan2(p.y(), p.x()) + M_PI;  // [0, 2π]
    const int sector = std::min(sc.sectors - 1, static_cast<int>(azimuth / sector_width));
    // Heights below the ground are clamped to zero: an empty bin and the ground look alike.
    const float h = static_cast<float>(std::max(0.0, p.z() + height_offset));
    sc.bins(ring, sector) = std::max(sc.bins(ring, sector), h);
  }
  sc.ring_key.resize(sc.rings);
  for (int r = 0; r < sc.rings; ++r)
    sc.ring_key(r) = static_cast<float>((sc.bins.row(r).array() > 0).count()) / static_cast<float>(sc.sectors);
  return sc;
}

ScanContextMatch compare(const ScanContext& query, const ScanContext& candidate) {
  if (query.rings != candidate.rings || query.sectors != candidate.sectors)
    throw std::invalid_argument("Scan Context descriptors of different shapes");
  const int n = query.sectors;
  // Column norms once; a column of zeros is empty.
  Eigen::VectorXf qn = query.bins.colwise().norm().transpose(), cn = candidate.bins.colwise().norm().transpose();
  ScanContextMatch best;
  for (int shift = 0; shift < n; ++shift) {
    double sum = 0.0;
    int used = 0;
    for (int j = 0; j < n; ++j) {
      const int k = (j - shift + n) % n;  // candidate column that lands on query column j
      if (qn(j) <= 0.f || cn(k) <= 0.f) continue;
      const double cosine = query.bins.col(j).dot(candidate.bins.col(k)) / (static_cast<double>(qn(j)) * cn(k));
      sum += 1.0 - cosine;
      ++used;
    }
    if (used < n / 4) continue;
    const double distance = sum / used;
    if (distance < best.distance) best = {distance, shift, 0.0};
  }
  // Query column j holds what the candidate saw at column j - shift: the query is turned by shift sectors.
  double yaw = best.shift * 2.0 * M_PI / n;
  if (yaw > M_PI) yaw -= 2.0 * M_PI;
  best.yaw = yaw;
  return best;
}

}  // namespace artslam
