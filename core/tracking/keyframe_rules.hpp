#pragma once
#include <Eigen/Geometry>

#include "core/config/slam_config.hpp"

namespace artslam {

// Paper §II-D: a scan becomes a keyframe once it moved Δtrans, turned Δangle or aged Δtime since the
// last keyframe, whichever comes first. `delta` is the pose relative to the last keyframe; the angle is
// the true rotation angle (not acos(q.w), which is half of it).
bool keyframe_due(const TrackerConfig& config, const Eigen::Isometry3d& delta, double dt);

}  // namespace artslam
