#include "core/loop/relocalizer.hpp"

#include <algorithm>
#include <cmath>

#include "core/filter/voxel_grid.hpp"
#include "core/registration/result.hpp"
#include "core/util/geometry.hpp"

namespace artslam {

namespace {

// Submaps kept prepared: a session that keeps failing to place searches every few metres all drive long.
constexpr std::size_t kMaxSubmaps = 16;
// A descriptor's translation is known to a ring (max_range / rings, 4 m by default): the first registration
// pairs points this far apart, the second refines at the loop detector's reach.
constexpr double kCoarseReach = 5.0;  // m

struct Survivor {
  std::size_t index;
  ScanContextMatch match;
  Eigen::Vector2f centre;  // where in the query the descriptor that matched was rooted
};

}  // namespace

Relocalizer::Relocalizer(const LoopConfig& loop, const RegistrationConfig& registration, double height_offset,
                         PriorMapConstPtr map, std::vector<ScanContext> contexts, double submap_resolution)
    : config_(loop),
      registration_config_(registration),
      pairing_distance_(registration.max_correspondence_distance),
      height_offset_(height_offset),
      submap_resolution_(submap_resolution),
      map_(std::move(map)),
      contexts_(std::move(contexts)),
      ring_keys_(loop.scan_context.rings) {
  registration_config_.max_correspondence_distance = std::max(registration.max_correspondence_distance, 2.0);
  registration_ = make_registration(registration_config_);
  RegistrationConfig coarse = registration_config_;
  coarse.max_correspondence_distance = std::max(kCoarseReach, registration_config_.max_correspondence_distance);
  coarse_ = make_registration(coarse);
  for (const ScanContext& c : contexts_) ring_keys_.add(c.ring_key);
}

const PreparedCloud& Relocalizer::submap(std::size_t root) const {
  if (const auto it = submaps_.find(root); it != submaps_.end()) return *it->second;
  if (submaps_.size() >= kMaxSubmaps) submaps_.clear();
  const auto& kfs = map_->keyframes;
  const Eigen::Isometry3d root_inv = kfs[root].pose.inverse();
  std::vector<std::pair<double, std::size_t>> near;
  for (std::size_t i = 0; i < kfs.size(); ++i) {
    const double d = (kfs[i].pose.translation() - kfs[root].pose.translation()).norm();
    if (d <= config_.relocalization.submap_radius) near.emplace_back(d, i);
  }
  std::sort(near.begin(), near.end());
  if (near.size() > static_cast<std::size_t>(config_.relocalization.submap_keyframes))
    near.resize(static_cast<std::size_t>(config_.relocalization.submap_keyframes));
  PointCloud merged;
  for (const auto& [d, i] : near) {
    const PointCloud& c = *kfs[i].cloud;
    const Eigen::Isometry3f T = (root_inv * kfs[i].pose).cast<float>();
    for (std::size_t k = 0; k < c.size(); ++k) {
      merged.points.push_back(T * c.points[k]);
      if (c.has_intensity()) merged.intensity.push_back(c.intensity[k]);
    }
    if (!c.has_intensity()) merged.intensity.clear();
  }
  auto cloud = std::make_shared<const PointCloud>(voxel_grid(merged, submap_resolution_));
  return *submaps_.emplace(root, prepare_cloud(cloud, registration_config_)).first->second;
}

std::optional<Placement> Relocalizer::register_at(const Keyframe& kf, const PreparedCloud& source, std::size_t root,
                                                  const Eigen::Isometry3d& guess, bool coarse_first) const {
  const PreparedCloud& target = submap(root);
  Eigen::Isometry3d start = guess;
  if (coarse_first) {
    const RegistrationResult c = coarse_->align(target, source, guess);
    if (!is_finite(c.transform)) return std::nullopt;
    start = c.transform;
  }
  const RegistrationResult r = registration_->align(target, source, start);
  if (!r.converged || !is_finite(r.transform) || !(r.fitness < config_.fitness_threshold)) return std::nullopt;
  const auto paired = score_alignment(target, source, r.transform, pairing_distance_).correspondences;
  const double overlap = static_cast<double>(paired) / static_cast<double>(std::max<std::size_t>(source.size(), 1));
  if (overlap < config_.relocalization.min_overlap) return std::nullopt;
  Placement p;
  p.query = kf.id;
  p.map_keyframe = root;
  p.relative = r.transform;
  p.pose = map_->keyframes[root].pose * r.transform;
  p.information = metric_information(r).value_or(Matrix6d::Zero());
  p.fitness = r.fitness;
  p.overlap = overlap;
  return p;
}

std::optional<Placement> Relocalizer::search(const Keyframe& kf, const std::optional<Eigen::Isometry3d>& estimate) const {
  ++searches_;
  const auto& kfs = map_->keyframes;
  if (kfs.empty() || !kf.cloud || kf.cloud->empty()) return std::nullopt;
  std::vector<char> eligible(kfs.size(), 1);
  std::size_t count = kfs.size();
  if (estimate) {
    count = 0;
    for (std::size_t i = 0; i < kfs.size(); ++i) {
      eligible[i] = (kfs[i].pose.translation() - estimate->translation()).norm() <= config_.search_radius;
      count += eligible[i];
    }
    if (count == 0) return std::nullopt;
  }

  // Phase 2: descriptors, from the query's own root and from either side.
  const auto& sc = config_.scan_context;
  std::vector<std::pair<ScanContext, Eigen::Vector2f>> queries;
  queries.emplace_back(make_scan_context(*kf.cloud, sc, height_offset_), Eigen::Vector2f::Zero());
  if (sc.lateral_shift > 0)
    for (const float side : {1.f, -1.f}) {
      const Eigen::Vector2f centre(0.f, side * static_cast<float>(sc.lateral_shift));
      queries.emplace_back(make_scan_context(*kf.cloud, sc, height_offset_, centre), centre);
    }
  const std::size_t k = static_cast<std::size_t>(sc.top_k);
  std::vector<Survivor> survivors;
  for (const auto& [query, centre] : queries) {
    const auto nearest = ring_keys_.nearest_eligible(query.ring_key, 3 * k, eligible, count);
    for (const std::size_t i : nearest) {
      const ScanContextMatch m = compare(query, contexts_[i]);
      if (!(m.distance <= sc.distance_threshold)) continue;
      const auto same = std::find_if(survivors.begin(), survivors.end(), [&](const Survivor& s) { return s.index == i; });
      if (same == survivors.end()) survivors.push_back({i, m, centre});
      else if (m.distance < same->match.distance) same->match = m, same->centre = centre;
    }
  }
  std::sort(survivors.begin(), survivors.end(),
            [](const Survivor& a, const Survivor& b) { return a.match.distance < b.match.distance; });
  if (survivors.size() > k) survivors.resize(k);
  if (survivors.empty()) return std::nullopt;

  // Phase 3: the submap around each survivor. The descriptor gives the heading, its root the position: the
  // candidate stands where the matching root lies in the query.
  const auto source = prepare_cloud(kf.cloud, registration_config_);
  std::optional<Placement> best;
  for (const Survivor& s : survivors) {
    Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();  // the query in the candidate's frame
    guess.linear() = Eigen::AngleAxisd(-s.match.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    guess.translation() = -(guess.linear() * Eigen::Vector3d(s.centre.x(), s.centre.y(), 0.0));
    if (estimate) {  // a position from GPS beats the ring's
      guess.translation() = (kfs[s.index].pose.inverse() * *estimate).translation();
    }
    auto p = register_at(kf, *source, s.index, guess, true);
    if (!p || (best && best->fitness <= p->fitness)) continue;
    p->scan_context_distance = s.match.distance;
    best = p;
  }
  return best;
}

std::optional<Placement> Relocalizer::confirm(const Keyframe& kf, const Eigen::Isometry3d& predicted) const {
  const auto& kfs = map_->keyframes;
  if (kfs.empty() || !kf.cloud || kf.cloud->empty()) return std::nullopt;
  std::size_t root = 0;
  double nearest = 1e300;
  for (std::size_t i = 0; i < kfs.size(); ++i) {
    const double d = (kfs[i].pose.translation() - predicted.translation()).norm();
    if (d < nearest) nearest = d, root = i;
  }
  if (nearest > config_.search_radius) return std::nullopt;
  const auto source = prepare_cloud(kf.cloud, registration_config_);
  auto p = register_at(kf, *source, root, kfs[root].pose.inverse() * predicted, false);
  if (!p) return std::nullopt;
  const Eigen::Isometry3d off = predicted.inverse() * p->pose;
  if (off.translation().norm() > config_.relocalization.max_disagreement ||
      rotation_angle(off.linear()) > config_.relocalization.max_disagreement_deg * M_PI / 180.0)
    return std::nullopt;
  return p;
}

std::optional<std::pair<Placement, Placement>> PlacementSearch::add(
    const Keyframe& kf, double accum_distance, const std::function<Eigen::Isometry3d(std::uint64_t)>& pose,
    const std::optional<Eigen::Isometry3d>& estimate) {
  if (accum_distance - last_ < min_interval_) return std::nullopt;
  last_ = accum_distance;
  if (candidate_) {
    // Where the proposal and the session's motion since put this keyframe in the map.
    const Eigen::Isometry3d predicted = candidate_->pose * pose(candidate_->query).inverse() * pose(kf.id);
    if (const auto confirmed = relocalizer_.confirm(kf, predicted)) {
      auto placed = std::make_pair(*candidate_, *confirmed);
      candidate_.reset();
      return placed;
    }
    candidate_.reset();  // contradicted (or not seen again): a fresh search from here
  }
  candidate_ = relocalizer_.search(kf, estimate);
  return std::nullopt;
}

}  // namespace artslam
