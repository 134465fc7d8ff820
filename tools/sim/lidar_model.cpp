#include "tools/sim/lidar_model.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace artslam::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;
}

LidarSpec lidar_spec(LidarModel model, double max_range) {
  LidarSpec spec;
  switch (model) {
    case LidarModel::kHdl64:
      for (int k = 0; k < 32; ++k) spec.elevations_rad.push_back((2.0 - k / 3.0) * kDeg);
      for (int k = 0; k < 32; ++k) spec.elevations_rad.push_back((-8.83 - k * (24.9 - 8.83) / 31.0) * kDeg);
      spec.azimuth_steps = 2000;
      spec.max_range = std::min(max_range, 120.0);
      break;
    case LidarModel::kVlp16:
      for (int k = 0; k < 16; ++k) spec.elevations_rad.push_back((-15.0 + 2.0 * k) * kDeg);
      spec.azimuth_steps = 1800;
      spec.max_range = std::min(max_range, 100.0);
      break;
    case LidarModel::kOs128:
      for (int k = 0; k < 128; ++k) spec.elevations_rad.push_back((22.5 - 45.0 * k / 127.0) * kDeg);
      spec.azimuth_steps = 2048;
      spec.max_range = std::min(max_range, 120.0);
      break;
  }
  return spec;
}

PointCloudPtr scan(const World& world, const LidarSpec& spec, const SimConfig& config,
                   const std::function<Eigen::Isometry3d(int column)>& column_pose,
                   const Eigen::Isometry3d& frame_pose, std::uint64_t frame_seed,
                   const std::function<double(int column)>& column_time) {
  std::mt19937_64 rng(frame_seed);
  std::normal_distribution<double> noise(0.0, config.range_noise);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> intensity_noise(0.0, 0.02);

  auto cloud = std::make_shared<PointCloud>();
  cloud->reserve(spec.elevations_rad.size() * static_cast<std::size_t>(spec.azimuth_steps));
  const Eigen::Isometry3d frame_inv = frame_pose.inverse();
  std::vector<double> cos_e, sin_e;
  for (double e : spec.elevations_rad) cos_e.push_back(std::cos(e)), sin_e.push_back(std::sin(e));

  for (int j = 0; j < spec.azimuth_steps; ++j) {
    // The head spins clockwise seen from above, facing backwards at the start of the sweep.
    const double az = M_PI - 2.0 * M_PI * j / spec.azimuth_steps;
    const Eigen::Isometry3d pose = column_pose(j);
    const float time = column_time ? static_cast<float>(column_time(j)) : 0.f;
    const Eigen::Vector3d origin = pose.translation();
    for (std::size_t k = 0; k < spec.elevations_rad.size(); ++k) {
      const Eigen::Vector3d local(cos_e[k] * std::cos(az), cos_e[k] * std::sin(az), sin_e[k]);
      const Eigen::Vector3d dir = pose.linear() * local;
      const auto hit = world.cast(origin, dir, spec.max_range);
      if (!hit) continue;
      const double r = hit->range + noise(rng);
      if (r < config.min_range || r > spec.max_range) continue;
      const double cos_inc = std::abs(hit->normal.dot(dir));
      double refl = reflectance(hit->material) * (0.35 + 0.65 * cos_inc);
      // Weak echoes get lost: far, dark, grazing or glass surfaces drop more often.
      double p_drop = config.dropout + (1 - config.dropout) * std::pow(r / spec.max_range, 3) * (1 - refl);
      if (hit->material == Material::kGlass) p_drop += 0.4;
      if (cos_inc < 0.05) p_drop += 0.5;
      if (uni(rng) < p_drop) continue;
      refl = std::clamp(refl + intensity_noise(rng), 0.0, 1.0);
      // A rolling sweep reports each point as the sensor measures it, in its frame at that moment (r along the
      // beam); otherwise every point is expressed in the frame at the stamp.
      const Eigen::Vector3d point = config.rolling_sweep ? Eigen::Vector3d(r * local) : frame_inv * (origin + r * dir);
      cloud->points.push_back(point.cast<float>());
      cloud->intensity.push_back(static_cast<float>(refl));
      if (column_time) cloud->time.push_back(time);
    }
  }
  return cloud;
}

}  // namespace artslam::sim
