#include "core/tracking/tracker.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/registration/result.hpp"
#include "core/tracking/keyframe_rules.hpp"
#include "core/util/geometry.hpp"

namespace artslam {

namespace {
// Fewer points than this cannot constrain six degrees of freedom reliably.
constexpr std::size_t kMinPoints = 50;
// A translation direction whose information is this small next to the best-constrained one is not
// observed by the scan (a corridor, an open field): registration there only echoes the guess and noise.
constexpr double kDegenerateRatio = 0.01;

// The unit translation direction the match leaves unconstrained, if any (information is
// [rotation, translation] for a perturbation in the source frame).
std::optional<Eigen::Vector3d> unobserved_direction(const Matrix6d& information) {
  const Eigen::Matrix3d H = information.block<3, 3>(3, 3);
  if (!H.allFinite()) return std::nullopt;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(H);
  const Eigen::Vector3d values = eig.eigenvalues();  // ascending
  if (values(2) <= 0 || values(0) > kDegenerateRatio * values(2)) return std::nullopt;
  return Eigen::Vector3d(eig.eigenvectors().col(0));
}
}  // namespace

Tracker::Tracker(const TrackerConfig& tracker, const RegistrationConfig& registration)
    : config_(tracker), registration_config_(registration), registration_(make_registration(registration)) {}

KeyframeConstPtr Tracker::make_keyframe(const Scan& scan, const Eigen::Isometry3d& pose,
                                        PreparedCloudConstPtr prepared, std::optional<Matrix6d> odom_information) {
  auto kf = std::make_shared<Keyframe>();
  kf->id = next_keyframe_id_++;
  kf->scan_seq = scan.seq;
  kf->stamp = scan.stamp;
  kf->accum_distance = accum_distance_;
  kf->odom = pose;
  if (keyframe_) kf->odom_information = odom_information;
  kf->cloud = scan.cloud;
  keyframe_ = kf;
  keyframe_target_ = std::move(prepared);
  return kf;
}

Tracker::State Tracker::state() const {
  return State{started_, last_pose_, last_motion_, accum_distance_, next_keyframe_id_, keyframe_};
}

void Tracker::restore(const State& state) {
  started_ = state.started;
  last_pose_ = state.last_pose;
  last_motion_ = state.last_motion;
  accum_distance_ = state.accum_distance;
  next_keyframe_id_ = state.next_keyframe_id;
  keyframe_ = state.keyframe;
  keyframe_target_ = keyframe_ ? prepare_cloud(keyframe_->cloud, registration_config_) : nullptr;
}

Tracker::Output Tracker::degrade(FramePose frame, const Eigen::Isometry3d& predicted, const std::string& why) {
  frame.pose = predicted;
  frame.degraded = true;
  frame.degraded_reason = why;
  return {frame, nullptr};
}

// Motion guess: the pre-tracker's (or external odometry's) when given and plausible, else constant motion. An
// implausible guess is ignored: a degraded scan falls back to the guess, and must not jump.
bool Tracker::plausible(const std::optional<Eigen::Isometry3d>& motion) const {
  return motion && is_finite(*motion) && motion->translation().norm() <= config_.max_jump_trans &&
         rotation_angle(motion->linear()) <= config_.max_jump_angle;
}

Eigen::Isometry3d Tracker::motion_guess(const std::optional<Eigen::Isometry3d>& motion) const {
  return plausible(motion) ? *motion : last_motion_;
}

std::optional<Eigen::Isometry3d> Tracker::matched_pose(const PreparedCloud& scan,
                                                      const std::optional<Eigen::Isometry3d>& motion) const {
  if (!keyframe_ || scan.size() < kMinPoints) return std::nullopt;
  const Eigen::Isometry3d predicted = last_pose_ * motion_guess(motion);
  const RegistrationResult r = registration_->align(*keyframe_target_, scan, keyframe_->odom.inverse() * predicted);
  if (!r.converged || !is_finite(r.transform) || !(r.fitness <= config_.max_fitness)) return std::nullopt;
  const Eigen::Isometry3d pose = keyframe_->odom * r.transform;
  const Eigen::Isometry3d jump = predicted.inverse() * pose;
  if (jump.translation().norm() > config_.max_jump_trans || rotation_angle(jump.linear()) > config_.max_jump_angle)
    return std::nullopt;
  return pose;
}

Tracker::Output Tracker::track(const Scan& filtered, const std::optional<Eigen::Isometry3d>& motion, bool trusted,
                               PreparedCloudConstPtr prepared, bool may_start) {
  FramePose frame;
  frame.seq = filtered.seq;
  frame.stamp = filtered.stamp;
  const bool usable = filtered.cloud && filtered.cloud->size() >= kMinPoints;

  const Eigen::Isometry3d step = motion_guess(motion);
  if (!plausible(motion)) trusted = false;
  const Eigen::Isometry3d predicted = started_ ? last_pose_ * step : Eigen::Isometry3d::Identity();

  Output out;
  PreparedCloudConstPtr new_target;  // set when this scan becomes the next keyframe
  std::optional<Matrix6d> match_information;  // of a usable match against the current keyframe
  if (!keyframe_) {
    // No keyframe yet (first scan, or every scan so far unusable): this one becomes the first if it can.
    frame.pose = predicted;
    out.frame = frame;
    if (!usable) out = degrade(frame, predicted, "too few points for a first keyframe");
    else if (may_start) new_target = prepared ? prepared : prepare_cloud(filtered.cloud, registration_config_);
  } else if (!usable) {
    frame.keyframe_id = keyframe_->id;
    out = degrade(frame, predicted,
                  "too few points (" + std::to_string(filtered.cloud ? filtered.cloud->size() : 0) + ")");
  } else {
    frame.keyframe_id = keyframe_->id;
    const Eigen::Isometry3d guess = keyframe_->odom.inverse() * predicted;
    const double dt = filtered.stamp - keyframe_->stamp;
    if (trusted && config_.skip_non_keyframes && !keyframe_due(config_, guess, dt)) {
      // Paper §II-D: a good guess says this scan cannot become a keyframe, so it is not matched; its
      // pose is the guess.
      frame.pose = predicted;
      out.frame = frame;
    } else {
      auto source = prepared ? prepared : prepare_cloud(filtered.cloud, registration_config_);
      const RegistrationResult r = registration_->align(*keyframe_target_, *source, guess);
      frame.matched = true;
      frame.fitness = r.fitness;
      const Eigen::Isometry3d pose = keyframe_->odom * r.transform;
      const Eigen::Isometry3d jump = predicted.inverse() * pose;
      if (!r.converged || !is_finite(r.transform)) {
        out = degrade(frame, predicted, "registration did not converge");
      } else if (!(r.fitness <= config_.max_fitness)) {
        out = degrade(frame, predicted, "fitness " + std::to_string(r.fitness) + " m² above max_fitness");
      } else if (jump.translation().norm() > config_.max_jump_trans ||
                 rotation_angle(jump.linear()) > config_.max_jump_angle) {
        out = degrade(frame, predicted, "registration jumped away from the motion guess");
      } else if (const auto weak = unobserved_direction(r.information)) {
        // Along the unobserved direction keep the motion guess; elsewhere the match is good.
        const Eigen::Vector3d d = keyframe_->odom.linear() * r.transform.linear() * *weak;  // odometry frame
        Eigen::Isometry3d fused = pose;
        fused.translation() += d * d.dot(predicted.translation() - pose.translation());
        out = degrade(frame, fused, "degenerate geometry: one direction unobserved");
        match_information = metric_information(r);  // says how little the weak direction is known
      } else {
        frame.pose = pose;
        out.frame = frame;
        match_information = metric_information(r);
      }
      // A keyframe is due by the pose we settled on. Degraded scans may become keyframes too: the tracker
      // must not keep matching against an ever farther keyframe while the geometry is poor.
      if (keyframe_due(config_, keyframe_->odom.inverse() * out.frame.pose, dt)) new_target = std::move(source);
    }
  }

  // Every path above ends with a finite pose: the match, the guess, or identity.
  if (started_) {
    accum_distance_ += (out.frame.pose.translation() - last_pose_.translation()).norm();
    last_motion_ = last_pose_.inverse() * out.frame.pose;
  }
  last_pose_ = out.frame.pose;
  started_ = true;
  if (new_target) {
    out.frame.keyframe = true;
    out.frame.keyframe_id = next_keyframe_id_;
    out.keyframe = make_keyframe(filtered, out.frame.pose, std::move(new_target), match_information);
  }
  return out;
}

}  // namespace artslam
