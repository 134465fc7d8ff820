#include "core/pipeline/frontend.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/filter/deskew.hpp"
#include "core/filter/prefilter.hpp"
#include "core/filter/vertical_correction.hpp"
#include "core/floor/floor_detector.hpp"
#include "core/util/geometry.hpp"

namespace artslam {

namespace {
// Input queues hold a few scans: enough to keep every module busy, bounded so that a fast reader
// cannot fill memory with raw clouds.
constexpr std::size_t kInputQueue = 8;
}  // namespace

FrontEnd::FrontEnd(const SlamConfig& config, Executor& executor, const Eigen::Isometry3d& T_lidar_imu)
    : config_(config),
      executor_(executor),
      tracker_(config.tracker, config.registration),
      pretracker_(config.pretracker, config.prefilter, config.registration),
      T_lidar_imu_(T_lidar_imu),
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
                       const Filtered& f = in->filtered;
                       auto out = f.deskew ? track_deskewed(*in)
                                           : tracker_.track(*f.scan, in->motion, trusted_guess(), f.prepared);
                       frames.notify(std::make_shared<const FramePose>(std::move(out.frame)));
                       if (out.keyframe) {
                         if (config_.floor.enabled) floor_stage_.push(out.keyframe);
                         else keyframes.notify(out.keyframe);
                       }
                     }),
      prefilter_stage_(executor_, "prefilter", 2,
                       [this](const std::shared_ptr<const Scan>& raw) { on_filtered(filter(*raw)); },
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

FrontEnd::Filtered FrontEnd::filter(const Scan& raw) const {
  auto filtered = std::make_shared<Scan>();
  filtered->seq = raw.seq;
  filtered->stamp = raw.stamp;
  filtered->cloud = raw.cloud ? prefilter(*raw.cloud, config_.prefilter) : std::make_shared<const PointCloud>();
  Filtered out{filtered, nullptr, wants_deskew(*filtered->cloud, config_.prefilter.deskew)};
  // Covariances and KD-tree are the tracker's heaviest step: build them here, on the parallel workers, whenever
  // the tracker will match every scan (a deskewed scan keeps the covariances, turned: prepare_moved).
  if (match_every_scan()) out.prepared = prepare_cloud(filtered->cloud, config_.registration);
  return out;
}

// Deskew, then track (paper §II-D). Registering a deskewed scan gives its pose at the stamp, off by the velocity
// error of the deskew times the mean point time; the pose at the sweep's middle (that pose moved along the same
// motion to the mean time) is not, to first order. So velocities are measured between the middles of consecutive
// sweeps, and their change between consecutive measurements (constant acceleration). The points move to the
// stamp first along the velocity the last middles predict (else the tracker's guess, from skewed scans or the
// past), the match of that gives this sweep's middle, the velocity measured up to it moves them once more, and the
// tracker takes them. The gyro, when it covers the sweep, gives the rotation throughout.
Tracker::Output FrontEnd::track_deskewed(const Joined& in) {
  const auto begin = std::chrono::steady_clock::now();
  const Scan& raw = *in.filtered.scan;
  const auto [t0, t1] = time_span(*raw.cloud);
  const double middle = 0.5 * (t0 + t1);
  const PreparedCloudConstPtr& skewed = in.filtered.prepared;
  PreparedCloudConstPtr prepared;
  auto moved = [&](const SweepMotion& sweep) {
    std::vector<Eigen::Matrix3d> rotations;
    auto out = std::make_shared<Scan>(raw);
    out->cloud = std::make_shared<const PointCloud>(deskew(*raw.cloud, sweep, skewed ? &rotations : nullptr));
    prepared = skewed ? prepare_moved(*skewed, out->cloud, rotations, config_.registration) : nullptr;
    return out;
  };
  // Middles of the scans just before this one only: a gap breaks the chain.
  while (!middles_.empty() && middles_.back().seq + 1 != raw.seq) middles_.clear();
  const std::size_t known = middles_.size();
  std::optional<Eigen::Isometry3d> motion = in.motion;
  // The first keyframe: its motion from the deferred first scan, both deskewed along the guess, matched.
  std::optional<FirstPair> pair;  // the first keyframe, placed by that match
  if (deferred_ && deferred_->scan->seq + 1 == raw.seq) pair = first_pair(*deferred_->scan, raw, in);
  if (pair) motion = pair->motion;
  deferred_.reset();
  // The sweep's motion measured from middle b to c: the IMU's inertial motion when it has an accelerometer and
  // orientations, else the twist between them (core/filter/deskew.hpp).
  // t0, t1 copied in: clang 14 does not capture structured bindings.
  const auto through = [&, t0 = t0, t1 = t1](const Middle* a, const Middle& b, const Middle& c) {
    if (auto inertial = inertial_sweep(b.pose, b.time, c.pose, c.time, in.imu, raw.stamp, t0, t1, T_lidar_imu_))
      return *inertial;
    return sweep_motion(twist_through(a, b, c, raw.stamp, in.imu), in.imu, raw.stamp, t0, t1, T_lidar_imu_.linear());
  };
  SweepMotion sweep =
      known >= 2 ? through(known >= 3 ? &middles_[known - 3] : nullptr, middles_[known - 2], middles_[known - 1])
      : pair     ? pair->second
                 : sweep_motion(constant_twist(tracker_.motion_guess(motion), in.dt), in.imu, raw.stamp, t0, t1,
                                T_lidar_imu_.linear());
  ScanConstPtr scan = moved(sweep);
  if (known >= 1 && raw.stamp + middle > middles_.back().time) {
    if (const auto pose = tracker_.matched_pose(prepared ? *prepared : *prepare_cloud(scan->cloud, config_.registration), motion)) {
      const Middle now{raw.seq, *pose * pose_at(sweep, middle), raw.stamp + middle};
      sweep = through(known >= 2 ? &middles_[known - 2] : nullptr, middles_.back(), now);
      scan = moved(sweep);
    }
  }
  deskew_ms_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count());
  // A first scan deskewed without a motion stays skewed: the pre-tracker's first motion comes with the second
  // scan, which becomes the first keyframe instead, placed by matching the two.
  const bool may_start = !(in.first && !in.motion && config_.pretracker.enabled);
  if (!may_start) deferred_ = in.filtered;
  Tracker::Output out = tracker_.track(*scan, motion, trusted_guess(), prepared, may_start);
  if (out.frame.degraded || !(out.frame.matched || pair)) {
    middles_.clear();
  } else {
    middles_.push_back({raw.seq, out.frame.pose * pose_at(sweep, middle), raw.stamp + middle});
    if (middles_.size() > 3) middles_.pop_front();
  }
  return out;
}

// The motion from the first scan to the second, both deskewed along the tracker's guess for the second (constant
// velocity, or the IMU's inertial motion), by registering the second onto the first; twice, the first match's
// motion deskewing the pair better than the guess did (once a run, so cheap). nullopt when the match fails or
// jumps away from the guess.
std::optional<FrontEnd::FirstPair> FrontEnd::first_pair(const Scan& first, const Scan& second, const Joined& in) const {
  const Eigen::Isometry3d guess = tracker_.motion_guess(in.motion);
  const auto sweep_of = [&](const Scan& scan, const Eigen::Isometry3d& motion) {
    const auto [t0, t1] = time_span(*scan.cloud);
    if (auto inertial = inertial_sweep(Eigen::Isometry3d::Identity(), first.stamp, motion, second.stamp, in.imu,
                                       scan.stamp, t0, t1, T_lidar_imu_))
      return *inertial;
    return sweep_motion(constant_twist(motion, in.dt), in.imu, scan.stamp, t0, t1, T_lidar_imu_.linear());
  };
  const auto matcher = make_registration(config_.registration);
  std::optional<Eigen::Isometry3d> motion;
  for (int pass = 0; pass < 2; ++pass) {
    const Eigen::Isometry3d along = motion.value_or(guess);
    auto prepared = [&](const Scan& scan) {
      return prepare_cloud(std::make_shared<const PointCloud>(deskew(*scan.cloud, sweep_of(scan, along))),
                           config_.registration);
    };
    const RegistrationResult r = matcher->align(*prepared(first), *prepared(second), along);
    if (!r.converged || !is_finite(r.transform) || !(r.fitness <= config_.tracker.max_fitness)) break;
    const Eigen::Isometry3d jump = guess.inverse() * r.transform;
    if (jump.translation().norm() > config_.tracker.max_jump_trans ||
        rotation_angle(jump.linear()) > config_.tracker.max_jump_angle)
      break;
    motion = r.transform;
  }
  if (!motion) return std::nullopt;
  return FirstPair{*motion, sweep_of(second, *motion)};
}

// The twist measured from middle b to c (the mean over that interval); with the gyro, its velocity changing at the
// rate it changed since the interval a to b, when there is one (constant acceleration); at the stamp.
SweepTwist FrontEnd::twist_through(const Middle* a, const Middle& b, const Middle& c, double stamp,
                                   const std::vector<ImuSample>& imu) const {
  const auto between = [&](const Middle& from, const Middle& to) {
    return interval_twist(from.pose, from.time, to.pose, to.time, imu, T_lidar_imu_.linear());
  };
  const Vector6d xi = between(b, c);
  const double centre = 0.5 * (b.time + c.time);
  SweepTwist twist;
  // The speed's change only with the gyro's rotation: without it the twist measured between middles jumps where a
  // turn begins or ends, and going on at that rate overshoots (measured: 2x the frame error of constant velocity).
  if (a && b.time > a->time && imu_covers(imu, a->time, c.time)) {
    twist.change.tail<3>() = (xi - between(*a, b)).tail<3>() / (centre - 0.5 * (a->time + b.time));
  }
  twist.at_stamp = xi + (stamp - centre) * twist.change;
  return twist;
}

void FrontEnd::add_imu(const std::vector<ImuSample>& samples) {
  if (config_.prefilter.deskew == DeskewMode::kOff || !config_.prefilter.deskew_imu) return;
  std::lock_guard lock(join_mutex_);
  for (const ImuSample& s : samples) {
    if (s.stamp < imu_until_) continue;  // out of stamp order: dropped, as the pipeline drops it
    imu_.push_back(s);
    imu_until_ = s.stamp;
  }
}

namespace {
// The last sample at or before t (or the first sample, when none is).
std::deque<ImuSample>::iterator last_until(std::deque<ImuSample>& imu, double t) {
  auto it = std::upper_bound(imu.begin(), imu.end(), t, [](double x, const ImuSample& s) { return x < s.stamp; });
  return it == imu.begin() ? it : it - 1;
}
}  // namespace

std::vector<ImuSample> FrontEnd::imu_around(const Scan& scan) {
  const auto [t0, t1] = time_span(*scan.cloud);
  // From the last sample at or before three sweep lengths ahead of the first point (velocities are measured
  // between the last three sweeps' middles) to the first at or after its last.
  const auto first = last_until(imu_, scan.stamp + t0 - 3 * (t1 - t0));
  auto last = std::lower_bound(first, imu_.end(), scan.stamp + t1,
                               [](const ImuSample& s, double x) { return s.stamp < x; });
  if (last != imu_.end()) ++last;
  std::vector<ImuSample> out(first, last);
  imu_.erase(imu_.begin(), first);  // later sweeps start later
  return out;
}

void FrontEnd::drop_imu_before(double t) { imu_.erase(imu_.begin(), last_until(imu_, t)); }

std::vector<double> FrontEnd::deskew_ms() const {
  std::lock_guard lock(join_mutex_);
  return deskew_ms_;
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
  if (previous) last_released_stamp_ = previous->stamp;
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
    const Scan& scan = *joined->filtered.scan;
    joined->first = !last_released_stamp_;
    joined->dt = last_released_stamp_ ? scan.stamp - *last_released_stamp_ : 0.0;
    if (joined->filtered.deskew) joined->imu = imu_around(scan);
    else if (last_released_stamp_) drop_imu_before(*last_released_stamp_);
    last_released_stamp_ = scan.stamp;
    filtered_.erase(f);
    tracker_stage_.push(std::move(joined));
    ++next_release_;
  }
}

}  // namespace artslam
