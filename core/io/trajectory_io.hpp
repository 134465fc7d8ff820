#pragma once
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace artslam {

// A sequence of poses; `stamps` is empty for formats that carry none (KITTI).
struct Trajectory {
  std::vector<double> stamps;  // seconds
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> poses;
  std::size_t size() const { return poses.size(); }
};

// Re-expresses every pose in the frame of the first one (frame 0 = identity), the convention of KITTI
// trajectories and of every trajectory this project writes. An empty trajectory stays empty.
void make_relative_to_first(Trajectory& trajectory);

// KITTI: one pose a line, the 12 numbers of the row-major 3x4 [R|t]; blank lines are skipped.
// Errors are IoError naming `source` (the file, or what the text is) and the line.
Trajectory parse_kitti_trajectory(std::string_view text, const std::filesystem::path& source);
Trajectory read_kitti_trajectory(const std::filesystem::path& file);
std::string kitti_trajectory_text(const Trajectory& trajectory);
void write_kitti_trajectory(const std::filesystem::path& file, const Trajectory& trajectory);

// TUM: "timestamp tx ty tz qx qy qz qw" a line; lines starting with '#' are comments.
Trajectory read_tum_trajectory(const std::filesystem::path& file);
void write_tum_trajectory(const std::filesystem::path& file, const Trajectory& trajectory);

// KITTI odometry truth is the left camera's pose; in the LiDAR frame it is
// T_velo0_veloi = Tr⁻¹ · P_i · Tr, with Tr mapping Velodyne points into cam0 (X_cam = Tr · X_velo).
Trajectory camera_to_lidar(const Trajectory& camera_poses, const Eigen::Isometry3d& Tr);

// The nearest rotation to a 3x3 matrix (calibration files round their matrices).
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m);

}  // namespace artslam
