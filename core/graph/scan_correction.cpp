#include "core/graph/scan_correction.hpp"

#include <algorithm>

namespace artslam {

namespace {

Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double alpha) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(a.linear()).slerp(alpha, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  out.translation() = (1 - alpha) * a.translation() + alpha * b.translation();
  return out;
}

// Below this the keyframes are taken as not apart in space: interpolate by time.
constexpr double kMinDistance = 1e-3;  // m

}  // namespace

std::vector<FramePose> corrected_scan_poses(std::vector<FramePose> frames, const std::vector<KeyframeAnchor>& keyframes) {
  if (keyframes.empty() || frames.empty()) return frames;
  std::vector<Eigen::Isometry3d> correction;
  correction.reserve(keyframes.size());
  for (const auto& k : keyframes) correction.push_back(k.optimized * k.odom.inverse());
  // Odometry distance travelled up to each frame.
  std::vector<double> distance(frames.size(), 0.0);
  for (std::size_t i = 1; i < frames.size(); ++i)
    distance[i] = distance[i - 1] + (frames[i].pose.translation() - frames[i - 1].pose.translation()).norm();

  // Each keyframe's scan among the frames (frames are in seq order; a keyframe's scan is one of them).
  std::vector<std::size_t> at(keyframes.size());
  for (std::size_t j = 0; j < keyframes.size(); ++j) {
    const auto it = std::lower_bound(frames.begin(), frames.end(), keyframes[j].scan_seq,
                                     [](const FramePose& f, std::uint64_t seq) { return f.seq < seq; });
    at[j] = std::min<std::size_t>(static_cast<std::size_t>(it - frames.begin()), frames.size() - 1);
  }
  std::size_t k = 0;  // keyframes[k] is the last at or before the frame
  for (std::size_t i = 0; i < frames.size(); ++i) {
    FramePose& f = frames[i];
    while (k + 1 < keyframes.size() && keyframes[k + 1].scan_seq <= f.seq) ++k;
    if (f.seq < keyframes.front().scan_seq || k + 1 == keyframes.size()) {
      f.pose = correction[f.seq < keyframes.front().scan_seq ? 0 : k] * f.pose;
      continue;
    }
    const std::size_t a = at[k], b = at[k + 1];
    double alpha = 0;
    if (distance[b] - distance[a] > kMinDistance) alpha = (distance[i] - distance[a]) / (distance[b] - distance[a]);
    else if (frames[b].stamp > frames[a].stamp) alpha = (f.stamp - frames[a].stamp) / (frames[b].stamp - frames[a].stamp);
    f.pose = interpolate(correction[k], correction[k + 1], std::clamp(alpha, 0.0, 1.0)) * f.pose;
  }
  return frames;
}

}  // namespace artslam
