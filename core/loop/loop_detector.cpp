#include "core/loop/loop_detector.hpp"

#include <algorithm>

#include "core/registration/result.hpp"
#include "core/util/geometry.hpp"

namespace artslam {

namespace {

struct Survivor {
  std::size_t entry;
  ScanContextMatch match;
};

}  // namespace

LoopDetector::LoopDetector(const LoopConfig& loop, const RegistrationConfig& registration, double height_offset)
    : config_(loop), registration_config_(registration), pairing_distance_(registration.max_correspondence_distance),
      height_offset_(height_offset),
      ring_keys_(loop.scan_context.rings) {
  // A loop is matched from a guess metres off (drift): correspondences must reach that far at first.
  registration_config_.max_correspondence_distance = std::max(registration.max_correspondence_distance, 2.0);
  registration_ = make_registration(registration_config_);
}

const PreparedCloud& LoopDetector::prepared(const Entry& e) const {
  if (!e.prepared) e.prepared = prepare_cloud(e.keyframe->cloud, registration_config_);
  return *e.prepared;
}

void LoopDetector::update_poses(const std::function<Eigen::Isometry3d(std::uint64_t)>& pose_of) {
  for (auto& e : entries_)
    if (!e.map) e.pose = pose_of(e.keyframe->id);
}

void LoopDetector::add_map_keyframe(const KeyframeConstPtr& kf, const Eigen::Isometry3d& pose, ScanContext context) {
  ring_keys_.add(context.ring_key);
  entries_.push_back({kf, pose, std::move(context), nullptr, true});
}

std::optional<LoopClosure> LoopDetector::add(const KeyframeConstPtr& kf, const Eigen::Isometry3d& pose) {
  entries_.push_back({kf, pose, make_scan_context(*kf->cloud, config_.scan_context, height_offset_), nullptr, false});
  ring_keys_.add(entries_.back().context.ring_key);
  stats_ = {};
  if (!config_.enabled || kf->accum_distance - last_search_distance_ < config_.min_interval) return std::nullopt;

  // Phase 1: far along the trajectory, near in space.
  std::vector<char> eligible(entries_.size(), 0);
  for (std::size_t i = 0; i + 1 < entries_.size(); ++i) {
    const Entry& e = entries_[i];
    // Far along the route also means the route went away: min_accum_distance counts the detour beyond the
    // straight line, so a keyframe 30 m back up the same street (no revisit) is not a candidate.
    const double apart = (e.pose.translation() - pose.translation()).norm();
    if (e.map ? !map_search_ : kf->accum_distance - e.keyframe->accum_distance - apart < config_.min_accum_distance)
      continue;
    if (apart > config_.search_radius) continue;
    eligible[i] = 1;
    ++stats_.phase1;
  }
  if (stats_.phase1 == 0) return std::nullopt;

  // Phase 2: for each query descriptor, the nearest ring keys (cheap, rotation invariant), then the full
  // column-shift distance on those; each candidate keeps its best match over the query descriptors.
  const auto& sc = config_.scan_context;
  std::vector<ScanContext> queries = {entries_.back().context};
  if (sc.lateral_shift > 0)
    for (const float side : {1.f, -1.f})
      queries.push_back(make_scan_context(*kf->cloud, sc, height_offset_,
                                          Eigen::Vector2f(0.f, side * static_cast<float>(sc.lateral_shift))));
  const std::size_t k = static_cast<std::size_t>(sc.top_k);
  std::vector<Survivor> survivors;
  for (const ScanContext& query : queries) {
    bool tree = false;
    const auto nearest = ring_keys_.nearest_eligible(query.ring_key, 3 * k, eligible, stats_.phase1, &tree);
    stats_.ring_key_tree = stats_.ring_key_tree || tree;
    for (const std::size_t i : nearest) {
      const ScanContextMatch m = compare(query, entries_[i].context);
      if (!(m.distance <= sc.distance_threshold)) continue;
      const auto same = std::find_if(survivors.begin(), survivors.end(), [&](const Survivor& s) { return s.entry == i; });
      if (same == survivors.end()) survivors.push_back({i, m});
      else if (m.distance < same->match.distance) same->match = m;
    }
  }
  std::sort(survivors.begin(), survivors.end(),
            [](const Survivor& a, const Survivor& b) { return a.match.distance < b.match.distance; });
  if (survivors.size() > k) survivors.resize(k);
  stats_.phase2 = survivors.size();
  if (survivors.empty()) return std::nullopt;
  last_search_distance_ = kf->accum_distance;

  // Phase 3: register each survivor; the descriptor's yaw replaces the drifted odometry heading.
  const auto source = prepare_cloud(kf->cloud, registration_config_);
  std::optional<LoopClosure> best;
  const double max_disagreement = config_.max_heading_disagreement_deg * M_PI / 180.0;
  for (const auto& [index, m] : survivors) {
    const Entry& e = entries_[index];
    const Eigen::Isometry3d odometry = e.pose.inverse() * pose;  // query in the candidate's frame
    Eigen::Isometry3d guess = odometry;
    guess.linear() = Eigen::AngleAxisd(-m.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const RegistrationResult r = registration_->align(prepared(e), *source, guess);
    ++stats_.registered;
    if (!r.converged || !is_finite(r.transform) || !(r.fitness < config_.fitness_threshold)) continue;
    // Relative headings: a revisit driven the other way has odometry and registration both near 180°.
    if (rotation_angle(odometry.linear().transpose() * r.transform.linear()) > max_disagreement) continue;
    if (best && best->fitness <= r.fitness) continue;
    const auto paired = score_alignment(prepared(e), *source, r.transform, pairing_distance_).correspondences;
    if (static_cast<double>(paired) < config_.min_overlap * static_cast<double>(source->size())) continue;
    LoopClosure loop;
    loop.from = e.keyframe->id;
    loop.to = kf->id;
    loop.relative = r.transform;
    loop.information = metric_information(r).value_or(Matrix6d::Zero());
    loop.fitness = r.fitness;
    loop.yaw_guess = -m.yaw;
    loop.scan_context_distance = m.distance;
    loop.overlap = static_cast<double>(paired) / static_cast<double>(std::max<std::size_t>(source->size(), 1));
    best = loop;
  }
  return best;
}

}  // namespace artslam
