#pragma once
#include <Eigen/Geometry>
#include <filesystem>

namespace artslam {

// KITTI raw calibration file with "R: 9 numbers" and "T: 3 numbers" lines (calib_imu_to_velo.txt,
// calib_velo_to_cam.txt). Returns the transform the file describes: X_to = R · X_from + T.
Eigen::Isometry3d read_kitti_rt_calib(const std::filesystem::path& file);

// KITTI odometry calib.txt: the "Tr:" line (12 numbers, Velodyne -> cam0).
Eigen::Isometry3d read_kitti_odometry_tr(const std::filesystem::path& file);

}  // namespace artslam
