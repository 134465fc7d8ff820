#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

// A session's dataset description: the JSON object an uploader gives when it creates the session, stored as
// given. Free-form (kind, name, frames, ... describe the drive to people) apart from the fields the pipeline
// reads, which are checked when the session is created so that a bad one is that request's 400 and not a
// failure later on a worker:
//   T_lidar_imu   16 finite numbers, row-major, a rigid transform (X_lidar = T · X_imu); identity if absent
//   gps_fixes     how many GPS fixes the upload sends (the pipeline stops waiting for more once stored)
//   imu_samples   the same for IMU samples

namespace artslam::storage {

inline constexpr std::uint64_t kMaxDeclaredSamples = 1'000'000'000;

struct SessionDataset {
  Eigen::Isometry3d T_lidar_imu = Eigen::Isometry3d::Identity();
  std::optional<std::uint64_t> gps_fixes, imu_samples;
};

// std::invalid_argument naming `what` and the field. An empty text is an empty description.
SessionDataset parse_session_dataset(std::string_view json, const std::string& what);

}  // namespace artslam::storage
