#include "core/tracking/keyframe_rules.hpp"

#include "core/util/geometry.hpp"

namespace artslam {

bool keyframe_due(const TrackerConfig& config, const Eigen::Isometry3d& delta, double dt) {
  return delta.translation().norm() >= config.keyframe_delta_trans ||
         rotation_angle(delta.linear()) >= config.keyframe_delta_angle || dt >= config.keyframe_delta_time;
}

}  // namespace artslam
