#pragma once
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace artslam::bench {

// Keyframe poses of a synthetic map for the store and server benchmarks: a random walk on a street grid
// (streets every 100 m over [0, side]²), a keyframe every 5 m heading along the street.
inline std::vector<Eigen::Isometry3d> street_walk(std::size_t n, double side, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const int blocks = static_cast<int>(side / 100.0);
  Eigen::Vector2i node(blocks / 2, blocks / 2), dir(1, 0);
  std::vector<Eigen::Isometry3d> poses;
  while (poses.size() < n) {
    std::vector<Eigen::Vector2i> options;
    for (const Eigen::Vector2i& d : {Eigen::Vector2i(1, 0), Eigen::Vector2i(-1, 0), Eigen::Vector2i(0, 1), Eigen::Vector2i(0, -1)}) {
      const Eigen::Vector2i next = node + d;
      if (d != -dir && next.minCoeff() >= 0 && next.maxCoeff() <= blocks) options.push_back(d);
    }
    dir = options[rng() % options.size()];
    for (int s = 0; s < 20 && poses.size() < n; ++s) {
      const Eigen::Vector2d p = 100.0 * node.cast<double>() + 5.0 * s * dir.cast<double>();
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::AngleAxisd(std::atan2(dir.y(), dir.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      T.translation() = Eigen::Vector3d(p.x(), p.y(), 0);
      poses.push_back(T);
    }
    node += dir;
  }
  return poses;
}

}  // namespace artslam::bench
