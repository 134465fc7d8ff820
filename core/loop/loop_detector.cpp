#include "core/loop/loop_detector.hpp"

#include <algorithm>

#include "core/util/geometry.hpp"

namespace artslam {

LoopDetector::LoopDetector(const LoopConfig& loop, const RegistrationConfig& registration, double height_offset)
    : config_(loop), registration_config_(registration), height_offset_(height_offset) {
  // A loop is matched from a guess metres off (drift): correspondences must reach that far at first.
  registration_config_.max_correspondence_distance = std::max(registration.max_correspondence_distance, 2.0);
  registration_ = make_registration(registration_config_);
}

const PreparedCloud& LoopDetector::prepared(const Entry& e) const {
  if (!e.prepared) e.prepared = prepare_cloud(e.keyframe->cloud, registration_config_);
  return *e.prepared;
}

void LoopDetector::update_poses(const std::function<Eigen::Isometry3d(std::uint64_t)>& pose_of) {
  for (auto& e : entries_) e.pose = pose_of(e.keyframe->id);
}

std::optional<LoopClosure> LoopDetector::add(const KeyframeConstPtr& kf, const Eigen::Isometry3d& pose) {
  entries_.push_back({kf, pose, make_scan_context(*kf->cloud, config_.scan_context, height_offset_), nullptr});
  stats_ = {};
  const Entry& query = entries_.back();
  if (!config_.enabled || kf->accum_distance - last_search_distance_ < config_.min_interval) return std::nullopt;

  // Phase 1: far along the trajectory, near in space.
  std::vector<const Entry*> candidates;
  for (std::size_t i = 0; i + 1 < entries_.size(); ++i) {
    const Entry& e = entries_[i];
    if (kf->accum_distance - e.keyframe->accum_distance < config_.min_accum_distance) continue;
    if ((e.pose.translation() - pose.translation()).norm() > config_.search_radius) continue;
    candidates.push_back(&e);
  }
  stats_.phase1 = candidates.size();
  if (candidates.empty()) return std::nullopt;

  // Phase 2: Scan Context, the most similar few (ring keys first: cheap, and rotation invariant).
  const std::size_t k = static_cast<std::size_t>(config_.scan_context.top_k);
  std::sort(candidates.begin(), candidates.end(), [&](const Entry* a, const Entry* b) {
    return (a->context.ring_key - query.context.ring_key).squaredNorm() <
           (b->context.ring_key - query.context.ring_key).squaredNorm();
  });
  if (candidates.size() > 3 * k) candidates.resize(3 * k);
  std::vector<std::pair<const Entry*, ScanContextMatch>> survivors;
  for (const Entry* e : candidates) {
    const ScanContextMatch m = compare(query.context, e->context);
    if (m.distance <= config_.scan_context.distance_threshold) survivors.emplace_back(e, m);
  }
  std::sort(survivors.begin(), survivors.end(),
            [](const auto& a, const auto& b) { return a.second.distance < b.second.distance; });
  if (survivors.size() > k) survivors.resize(k);
  stats_.phase2 = survivors.size();
  if (survivors.empty()) return std::nullopt;
  last_search_distance_ = kf->accum_distance;

  // Phase 3: register each survivor; the descriptor's yaw replaces the drifted odometry heading.
  const auto source = prepare_cloud(kf->cloud, registration_config_);
  std::optional<LoopClosure> best;
  const double max_disagreement = config_.max_heading_disagreement_deg * M_PI / 180.0;
  for (const auto& [e, m] : survivors) {
    const Eigen::Isometry3d odometry = e->pose.inverse() * pose;  // query in the candidate's frame
    Eigen::Isometry3d guess = odometry;
    guess.linear() = Eigen::AngleAxisd(-m.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const RegistrationResult r = registration_->align(prepared(*e), *source, guess);
    ++stats_.registered;
    if (!r.converged || !is_finite(r.transform) || !(r.fitness < config_.fitness_threshold)) continue;
    if (rotation_angle(odometry.linear().transpose() * r.transform.linear()) > max_disagreement) continue;
    if (best && best->fitness <= r.fitness) continue;
    LoopClosure loop;
    loop.from = e->keyframe->id;
    loop.to = kf->id;
    loop.relative = r.transform;
    loop.information = r.information;
    loop.fitness = r.fitness;
    loop.yaw_guess = m.yaw;
    best = loop;
  }
  return best;
}

}  // namespace artslam
