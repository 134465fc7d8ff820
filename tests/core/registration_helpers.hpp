#pragma once
#include "core/filter/voxel_grid.hpp"
// Test data for the registration suites: the shipped HDL-32E pair, downsampling, known transforms.
#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <tuple>

#include "core/io/cloud_io.hpp"
#include "core/registration/lie.hpp"
#include "core/types/point_cloud.hpp"

namespace artslam::test {

inline std::string hdl32_file(const std::string& name) { return std::string(ARTSLAM_FIXTURES_DIR) + "/hdl32_pair/" + name; }

// The two scans, loaded once per test program.
inline const PointCloud& hdl32_target() {
  static const PointCloudConstPtr cloud = read_pcd(hdl32_file("251370668.pcd"));
  return *cloud;
}
inline const PointCloud& hdl32_source() {
  static const PointCloudConstPtr cloud = read_pcd(hdl32_file("251371071.pcd"));
  return *cloud;
}

// fast_gicp's expected T_target_source of the pair.
inline Eigen::Isometry3d hdl32_relative() {
  std::ifstream in(hdl32_file("relative.txt"));
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) in >> m(r, c);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = m.block<3, 1>(0, 3);
  T.linear() = Eigen::Quaterniond(m.block<3, 3>(0, 0)).normalized().toRotationMatrix();
  return T;
}

// Centroid voxel grid (the prefilter's job in the pipeline; a local copy keeps the tests standalone).
// The project's own voxel grid (centroids), as a shared cloud.
inline PointCloudPtr voxel_downsample(const PointCloud& cloud, double resolution) {
  return std::make_shared<PointCloud>(voxel_grid(cloud, resolution));
}

// Each point kept with probability `fraction`.
inline PointCloudPtr random_subset(const PointCloud& cloud, double fraction, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto out = std::make_shared<PointCloud>();
  for (const auto& p : cloud.points)
    if (u(rng) < fraction) out->points.push_back(p);
  return out;
}

// Three draws as a vector, z first, one statement each: a constructor's argument order is the compiler's choice
// (gcc, for which these cases were written, goes right to left; clang left to right), and the test data must be
// the same whichever builds it.
template <class Dist, class Rng>
Eigen::Vector3d draw3(Dist& d, Rng& rng) {
  const double z = d(rng);
  const double y = d(rng);
  const double x = d(rng);
  return {x, y, z};
}

// T * p plus isotropic Gaussian noise of `sigma` metres per axis.
inline PointCloudPtr transformed(const PointCloud& cloud, const Eigen::Isometry3d& T, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  auto out = std::make_shared<PointCloud>();
  for (const auto& p : cloud.points) {
    const Eigen::Vector3d q = T * p.cast<double>() + (sigma > 0 ? draw3(n, rng) : Eigen::Vector3d::Zero());
    out->points.push_back(q.cast<float>());
  }
  return out;
}

// A rotation of up to max_angle (rad) about a random axis and a translation of up to max_trans (m);
// exactly those magnitudes when `extreme`.
inline Eigen::Isometry3d random_transform(unsigned seed, double max_angle, double max_trans, bool extreme = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Eigen::Vector3d axis = draw3(u, rng).normalized();
  const Eigen::Vector3d dir = draw3(u, rng).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const double a = u01(rng), t = u01(rng);
  T.linear() = Eigen::AngleAxisd(max_angle * (extreme ? 1.0 : a), axis).toRotationMatrix();
  T.translation() = max_trans * (extreme ? 1.0 : t) * dir;
  return T;
}

inline double translation_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.inverse() * b).translation().norm();
}
inline double rotation_error_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return so3_log((a.inverse() * b).linear()).norm() * 180.0 / std::numbers::pi;
}

}  // namespace artslam::test
