#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>

#include "core/types/point_cloud.hpp"
#include "core/types/sensors.hpp"

namespace artslam {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Ground plane a*x + b*y + c*z + d = 0 in the sensor frame of the scan it was found in (paper §II-F).
struct FloorCoeffs {
  double stamp = 0.0;
  std::uint64_t scan_seq = 0;
  Eigen::Vector4d coeffs = Eigen::Vector4d(0, 0, 1, 0);
};

// A selected scan that becomes a pose-graph node (paper §II-D).
struct Keyframe {
  std::uint64_t id = 0;        // keyframe index in its session, 0-based
  std::uint64_t scan_seq = 0;  // the scan it was made from
  double stamp = 0.0;
  double accum_distance = 0.0;  // metres travelled since the first scan (odometry)
  Eigen::Isometry3d odom = Eigen::Isometry3d::Identity();  // tracker estimate, odometry frame
  // The metric information ([rotation, translation], rad⁻², m⁻²) of the registration that placed it against
  // the previous keyframe (core/registration/result.hpp metric_information): the raw weight of its odometry
  // edge. Empty for the first keyframe and when no usable match placed it (its pose is the motion guess).
  std::optional<Matrix6d> odom_information;
  PointCloudConstPtr cloud;                                 // filtered cloud, sensor frame
  std::optional<FloorCoeffs> floor;
  std::optional<ImuSample> imu;
};

// A constraint between two keyframes found by the loop detector (paper §II-G).
struct LoopClosure {
  std::uint64_t from = 0;  // older keyframe id
  std::uint64_t to = 0;    // newer keyframe id
  Eigen::Isometry3d relative = Eigen::Isometry3d::Identity();  // pose of `to` in the frame of `from`
  // The registration's metric information (core/registration/result.hpp metric_information), before the back
  // end's noise model (core/graph/edge_information.hpp); zero when the registration gave none.
  Matrix6d information = Matrix6d::Zero();
  double fitness = 0.0;  // mean squared correspondence distance, m²
  double yaw_guess = 0.0;  // rad: heading of `to` in the frame of `from` that registration started from (Scan Context)
  double scan_context_distance = 1.0;  // of the matched descriptors (0 same place, 1 unrelated)
  double overlap = 0.0;  // share of the newer keyframe's points paired under `relative`
};

using KeyframeConstPtr = std::shared_ptr<const Keyframe>;
using LoopClosureConstPtr = std::shared_ptr<const LoopClosure>;
using FloorCoeffsConstPtr = std::shared_ptr<const FloorCoeffs>;

}  // namespace artslam
