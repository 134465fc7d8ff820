#include "core/io/trajectory_io.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/io/io_error.hpp"
#include "core/io/text_parse.hpp"

namespace artslam {

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) *= -1;
    r = u * svd.matrixV().transpose();
  }
  return r;
}

namespace {

bool all_finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

void check_rotation(const std::filesystem::path& file, std::size_t line, const Eigen::Matrix3d& r) {
  // KITTI files print 10 significant digits; anything far from orthonormal is not a rotation.
  if ((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || r.determinant() < 0)
    throw IoError(file, line, "the 3x3 part is not a rotation matrix");
}

std::ofstream open_for_writing(const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::trunc);
  if (!out) throw IoError(file, "cannot create file");
  out << std::setprecision(12);
  return out;
}

}  // namespace

namespace {

Trajectory parse_kitti_lines(const std::vector<std::string>& lines, const std::filesystem::path& source) {
  Trajectory trajectory;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (is_blank(lines[i])) continue;
    const auto values = parse_numbers(lines[i]);
    if (!values) throw IoError(source, i + 1, "not a line of numbers");
    if (values->size() != 12)
      throw IoError(source, i + 1, "expected 12 numbers (3x4 pose), found " + std::to_string(values->size()));
    if (!all_finite(*values)) throw IoError(source, i + 1, "pose holds NaN or Inf");
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) pose.matrix()(r, c) = (*values)[static_cast<std::size_t>(4 * r + c)];
    check_rotation(source, i + 1, pose.linear());
    pose.linear() = nearest_rotation(pose.linear());
    trajectory.poses.push_back(pose);
  }
  return trajectory;
}

}  // namespace

Trajectory parse_kitti_trajectory(std::string_view text, const std::filesystem::path& source) {
  return parse_kitti_lines(split_lines(text), source);
}

Trajectory read_kitti_trajectory(const std::filesystem::path& file) { return parse_kitti_lines(read_lines(file), file); }

std::string kitti_trajectory_text(const Trajectory& trajectory) {
  std::ostringstream out;
  out << std::setprecision(12);
  for (const auto& pose : trajectory.poses) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) out << pose.matrix()(r, c) << (r == 2 && c == 3 ? '\n' : ' ');
  }
  return out.str();
}

void write_kitti_trajectory(const std::filesystem::path& file, const Trajectory& trajectory) {
  auto out = open_for_writing(file);
  out << kitti_trajectory_text(trajectory);
  if (!out) throw IoError(file, "write failed");
}

Trajectory read_tum_trajectory(const std::filesystem::path& file) {
  Trajectory trajectory;
  const auto lines = read_lines(file);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (is_blank(lines[i]) || lines[i].find_first_not_of(" \t") == lines[i].find('#')) continue;
    const auto values = parse_numbers(lines[i]);
    if (!values) throw IoError(file, i + 1, "not a line of numbers");
    if (values->size() != 8)
      throw IoError(file, i + 1, "expected 8 numbers (t tx ty tz qx qy qz qw), found " +
                                     std::to_string(values->size()));
    if (!all_finite(*values)) throw IoError(file, i + 1, "pose holds NaN or Inf");
    const auto& v = *values;
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) throw IoError(file, i + 1, "quaternion is not of unit length");
    if (!trajectory.stamps.empty() && v[0] < trajectory.stamps.back())
      throw IoError(file, i + 1, "timestamp goes backwards");
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = q.normalized().toRotationMatrix();
    pose.translation() << v[1], v[2], v[3];
    trajectory.stamps.push_back(v[0]);
    trajectory.poses.push_back(pose);
  }
  return trajectory;
}

void write_tum_trajectory(const std::filesystem::path& file, const Trajectory& trajectory) {
  if (trajectory.stamps.size() != trajectory.poses.size())
    throw IoError(file, "TUM output needs one timestamp per pose");
  auto out = open_for_writing(file);
  out << std::fixed;
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const auto& pose = trajectory.poses[i];
    const Eigen::Quaterniond q(pose.linear());
    const Eigen::Vector3d t = pose.translation();
    out << std::setprecision(6) << trajectory.stamps[i] << std::setprecision(9) << ' ' << t.x() << ' ' << t.y()
        << ' ' << t.z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
  }
  if (!out) throw IoError(file, "write failed");
}

Trajectory camera_to_lidar(const Trajectory& camera_poses, const Eigen::Isometry3d& Tr) {
  Trajectory lidar;
  lidar.stamps = camera_poses.stamps;
  const Eigen::Isometry3d Tr_inv = Tr.inverse();
  for (const auto& P : camera_poses.poses) lidar.poses.push_back(Tr_inv * P * Tr);
  return lidar;
}

void make_relative_to_first(Trajectory& trajectory) {
  if (trajectory.poses.empty()) return;
  const Eigen::Isometry3d first_inv = trajectory.poses.front().inverse();
  for (auto& pose : trajectory.poses) pose = first_inv * pose;
}

}  // namespace artslam
