#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/types/keyframe.hpp"
#include "storage/records.hpp"
#include "storage/sqlite.hpp"

namespace artslam::test {

// `n` points uniformly in a box of half-size `extent` around `centre`, intensity in [0, 1), seeded.
inline PointCloudPtr random_cloud(std::size_t n, std::uint64_t seed, double extent = 50.0,
                                  const Eigen::Vector3f& centre = Eigen::Vector3f::Zero(), bool intensity = true) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f), i01(0.f, 1.f);
  auto cloud = std::make_shared<PointCloud>();
  for (std::size_t i = 0; i < n; ++i) {
    cloud->points.push_back(centre + static_cast<float>(extent) * Eigen::Vector3f(u(rng), u(rng), 0.2f * u(rng)));
    if (intensity) cloud->intensity.push_back(i01(rng));
  }
  return cloud;
}

inline Eigen::Isometry3d pose_xyz_yaw(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// A keyframe at `pose` (odometry = optimised) holding `cloud`.
inline storage::KeyframeRecord keyframe_record(std::uint64_t id, const Eigen::Isometry3d& pose, PointCloudConstPtr cloud) {
  auto kf = std::make_shared<Keyframe>();
  kf->id = id;
  kf->scan_seq = 10 * id;
  kf->stamp = 0.1 * static_cast<double>(10 * id);
  kf->accum_distance = 5.0 * static_cast<double>(id);
  kf->odom = pose;
  kf->cloud = std::move(cloud);
  storage::KeyframeRecord r;
  r.keyframe = kf;
  r.optimized = pose;
  return r;
}

inline std::vector<char> file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::filesystem::path& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline storage::SessionSpec session_named(std::string name) {
  storage::SessionSpec spec;
  spec.name = std::move(name);
  return spec;
}

struct Failure {
  bool thrown = false;
  storage::StoreErrc code = storage::StoreErrc::kSqlite;
  std::string message;
};

// What StoreError `f` throws, if any.
inline Failure failure_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const storage::StoreError& e) {
    return {true, e.code(), e.what()};
  }
  return {};
}

}  // namespace artslam::test
