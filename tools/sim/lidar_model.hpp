#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/types/point_cloud.hpp"
#include "tools/sim/sim_config.hpp"
#include "tools/sim/world.hpp"

namespace artslam::sim {

// A spinning multi-beam LiDAR: beam elevations, azimuth steps per revolution, range.
struct LidarSpec {
  std::vector<double> elevations_rad;
  int azimuth_steps = 2000;
  double max_range = 120.0;
};

// HDL-64E: 64 beams from +2° to -24.9° (upper block 1/3° apart down to -8.33°, lower block below),
// 2000 steps; VLP-16: ±15° every 2°, 1800 steps, 100 m; 128 beams: +22.5° to -22.5°, 2048 steps.
LidarSpec lidar_spec(LidarModel model, double max_range);

// One sweep from the sensor poses given per azimuth column (all equal without motion distortion),
// returned in the frame of `frame_pose`, or with config.rolling_sweep each point in the sensor frame at its
// column's time, as a real sensor reports it. Seeded per frame, so frames can be made in any order. With
// `column_time`, each point carries its column's time (PointCloud::time, s from the frame's stamp).
PointCloudPtr scan(const World& world, const LidarSpec& spec, const SimConfig& config,
                   const std::function<Eigen::Isometry3d(int column)>& column_pose,
                   const Eigen::Isometry3d& frame_pose, std::uint64_t frame_seed,
                   const std::function<double(int column)>& column_time = {});

}  // namespace artslam::sim
