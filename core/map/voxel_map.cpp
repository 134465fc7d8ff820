#include "core/map/voxel_map.hpp"

#include <stdexcept>
#include <string>

namespace artslam {

VoxelMap::VoxelMap(double resolution) : resolution_(resolution), inv_resolution_(1.0 / resolution), index_(1 << 16) {
  if (!(resolution > 0)) throw std::invalid_argument("voxel map resolution must be positive");
}

void VoxelMap::add(const PointCloud& cloud, const Eigen::Isometry3d& pose) {
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = pose * cloud.points[i].cast<double>();
    if (!p.allFinite()) continue;
    // A cell index beyond int32 would be clamped and merge everything far away into one cell: refuse instead.
    if (p.cwiseAbs().maxCoeff() * inv_resolution_ >= 2147483647.0)
      throw std::invalid_argument("voxel map: a point " + std::to_string(p.cwiseAbs().maxCoeff()) +
                                  " m from the origin is beyond the reach of a " + std::to_string(resolution_) +
                                  " m grid (2^31 cells per axis); use a larger voxel");
    const std::uint32_t id = index_.insert(voxel_key(p, inv_resolution_));  // double keys: far from the origin too
    if (id >= sums_.size()) sums_.resize(id + 1);
    Sum& s = sums_[id];
    s.xyz += p;
    s.intensity += cloud.has_intensity() ? cloud.intensity[i] : 0.0;
    ++s.count;
  }
}

PointCloudPtr VoxelMap::cloud() const {
  auto out = std::make_shared<PointCloud>();
  out->reserve(sums_.size());
  for (const Sum& s : sums_) {
    out->points.push_back((s.xyz / s.count).cast<float>());
    out->intensity.push_back(static_cast<float>(s.intensity / s.count));
  }
  return out;
}

MapCloud VoxelMap::centroids() const {
  MapCloud out;
  out.points.reserve(sums_.size());
  out.intensity.reserve(sums_.size());
  for (const Sum& s : sums_) {
    out.points.push_back(s.xyz / s.count);
    out.intensity.push_back(static_cast<float>(s.intensity / s.count));
  }
  return out;
}

}  // namespace artslam
