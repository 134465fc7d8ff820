#include "core/pipeline/frontend.hpp"

#include <stdexcept>
#include <string>

#include "core/filter/prefilter.hpp"
#include "core/filter/vertical_correction.hpp"
#include "core/floor/floor_detector.hpp"

namespace artslam {

namespace {
// Input queues hold a few scans: enough to keep every module busy, bounded so that a fast reader
// cannot fill memory with raw clouds.
constexpr std::size_t kInputQueue = 8;
}  // namespace

FrontEnd::FrontEnd(const SlamConfig& config, Executor& executor)
    : config_(config),
      executor_(executor),
      tracker_(config.tracker, config.registration),
      pretracker_(config.pretracker, config.prefilter, config.registration),
      floor_stage_(executor_, "floor", 1,
                   [this](const std::shared_ptr<const Keyframe>& kf) {
                     // One worker: keyframes leave in the order they came, each with its floor.
                     auto floor = detect_floor(*kf->cloud, config_.floor, kf->stamp, kf->scan_seq);
                     if (!floor) return keyframes.notify(kf);
                     auto with_floor = std::make_shared<Keyframe>(*kf);
                     with_floor->floor = *floor;
                     keyframes.notify(std::move(with_floor));
                   }),
      tracker_stage_(executor_, "tracker", 1,
                     [this](const std::shared_ptr<const Joined>& in) {
                       auto out =
                           tracker_.track(*in->filtered.scan, in->motion, trusted_guess(), in->filtered.prepared);
                       frames.notify(std::make_shared<const FramePose>(std::move(out.frame)));
                       if (out.keyframe) {
                         if (config_.floor.enabled) floor_stage_.push(out.keyframe);
                         else keyframes.notify(out.keyframe);
                       }
                     }),
      prefilter_stage_(executor_, "prefilter", 2,
                       [this](const std::shared_ptr<const Scan>& raw) {
                         auto filtered = std::make_shared<Scan>();
                         filtered->seq = raw->seq;
                         filtered->stamp = raw->stamp;
                         filtered->cloud = raw->cloud ? prefilter(*raw->cloud, config_.prefilter)
                                                      : std::make_shared<const PointCloud>();
                         // Covariances and KD-tree are the tracker's heaviest step: build them here, on the
                         // parallel workers, whenever the tracker will match every scan.
                         PreparedCloudConstPtr prepared;
                         if (match_every_scan()) prepared = prepare_cloud(filtered->cloud, config_.registration);
                         on_filtered({filtered, std::move(prepared)});
                       },
                       kInputQueue),
      pretracker_stage_(executor_, "pretracker", 1,
                        [this](const std::shared_ptr<const Scan>& raw) {
                          on_motion(raw->seq, pretracker_.track(*raw));
                        },
                        kInputQueue) {}

FrontEnd::~FrontEnd() {
  try {
    executor_.drain();
  } catch (...) {
    // Errors were reported by finish(); a destructor must not throw.
  }
}

void FrontEnd::push(ScanConstPtr scan) {
  {
    std::lock_guard lock(join_mutex_);
    if (!next_push_) next_push_ = next_release_ = scan->seq;
    if (scan->seq != *next_push_)
      throw std::invalid_argument("scan " + std::to_string(scan->seq) + " pushed where scan " +
                                  std::to_string(*next_push_) + " was expected");
    ++*next_push_;
  }
  scan = corrected(std::move(scan));
  if (config_.pretracker.enabled) pretracker_stage_.push(scan);
  prefilter_stage_.push(std::move(scan));
}

ScanConstPtr FrontEnd::corrected(ScanConstPtr scan) const {
  if (config_.prefilter.vertical_angle_correction_deg == 0.0 || !scan->cloud) return scan;
  auto out = std::make_shared<Scan>(*scan);
  out->cloud = correct_vertical_angle(*scan->cloud, config_.prefilter.vertical_angle_correction_deg);
  return out;
}

FrontEnd::State FrontEnd::state() const {
  std::lock_guard lock(join_mutex_);
  return State{tracker_.state(), pretracker_.state(), next_push_};
}

void FrontEnd::restore(const State& state, const Scan* previous_raw) {
  std::lock_guard lock(join_mutex_);
  if (next_push_) throw std::logic_error("front end: restore after the first push");
  tracker_.restore(state.tracker);
  const ScanConstPtr previous = previous_raw ? corrected(std::make_shared<const Scan>(*previous_raw)) : nullptr;
  pretracker_.restore(state.pretracker, previous.get());
  next_push_ = state.next_seq;
  if (next_push_) next_release_ = *next_push_;
}

bool FrontEnd::trusted_guess() const {
  return config_.pretracker.enabled && config_.tracker.guess != TrackerGuess::kConstantMotion;
}

bool FrontEnd::match_every_scan() const { return !(trusted_guess() && config_.tracker.skip_non_keyframes); }

void FrontEnd::on_filtered(Filtered filtered) {
  std::lock_guard lock(join_mutex_);
  const std::uint64_t seq = filtered.scan->seq;
  filtered_.emplace(seq, std::move(filtered));
  release_in_order();
}

void FrontEnd::on_motion(std::uint64_t seq, std::optional<Eigen::Isometry3d> motion) {
  std::lock_guard lock(join_mutex_);
  motions_.emplace(seq, motion);
  release_in_order();
}

void FrontEnd::release_in_order() {
  // The pre-filter runs on several threads and finishes out of order; the tracker needs scan order.
  while (true) {
    const auto f = filtered_.find(next_release_);
    if (f == filtered_.end()) return;
    auto joined = std::make_shared<Joined>();
    joined->filtered = f->second;
    if (config_.pretracker.enabled) {
      const auto m = motions_.find(next_release_);
      if (m == motions_.end()) return;
      joined->motion = m->second;
      motions_.erase(m);
    }
    filtered_.erase(f);
    tracker_stage_.push(std::move(joined));
    ++next_release_;
  }
}

}  // namespace artslam
