#pragma once
#include <Eigen/Geometry>
#include <filesystem>

namespace artslam {

// T_lidar_imu (X_lidar = T · X_imu: where the GPS/IMU unit sits on the LiDAR) from a YAML file, for drives
// whose recording does not say (a bag without /tf_static) or says it wrong:
//   T_lidar_imu:
//     translation: [x, y, z]            # m
//     rotation: [qx, qy, qz, qw]        # or rpy_deg: [roll, pitch, yaw] (R = Rz Ry Rx), or neither: identity
// or `T_lidar_imu: {matrix: [16 numbers, row-major 4x4]}`. Throws IoError naming the file and the key.
Eigen::Isometry3d read_extrinsics_yaml(const std::filesystem::path& file);

}  // namespace artslam
