#include "core/filter/voxel_grid.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>

#include "core/util/voxel_sort.hpp"

namespace artslam {

namespace {
constexpr std::size_t kAhead = 16;  // prefetch distance, in points
}  // namespace

std::vector<VoxelSample> sample_voxels(const PointCloud& cloud, std::span<const std::uint32_t> indices,
                                       double resolution, DownsampleMethod method) {
  const double inv = 1.0 / resolution;
  std::vector<VoxelKey> keys(indices.size());
  for (std::size_t i = 0; i < indices.size(); ++i) keys[i] = voxel_key(cloud.points[indices[i]], inv);
  // Items carry their cloud index; stable grouping keeps a voxel's points in cloud order.
  const VoxelSort sorted = sort_by_voxel(keys, indices);
  const std::vector<KeyIndex>& items = sorted.items;

  const bool with_i = cloud.has_intensity(), with_t = cloud.has_time();
  std::vector<VoxelSample> out;
  out.reserve(indices.size() / 3);
  for (std::size_t begin = 0, end = 0; begin < items.size(); begin = end) {
    end = begin + 1;
    while (end < items.size() && items[end].key == items[begin].key) ++end;
    const VoxelKey key = sorted.voxel(items[begin]);
    if (method == DownsampleMethod::kApproxVoxelGrid) {
      const std::uint32_t i = items[begin].index;  // the voxel's first point
      out.push_back({key, cloud.points[i], with_i ? cloud.intensity[i] : 0.f, with_t ? cloud.time[i] : 0.f});
      continue;
    }
    // Sums in double and in cloud order: centroids of coordinates ~1e5 m stay exact to float
    // precision, and are bit-identical however the cloud was split.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double sum_i = 0, sum_t = 0;
    for (std::size_t j = begin; j < end; ++j) {
      const std::uint32_t i = items[j].index;
      // The reads jump around the cloud (it is walked in voxel order): ask for them in advance.
      if (j + kAhead < items.size()) {
        __builtin_prefetch(&cloud.points[items[j + kAhead].index]);
        if (with_i) __builtin_prefetch(&cloud.intensity[items[j + kAhead].index]);
      }
      sum += cloud.points[i].cast<double>();
      if (with_i) sum_i += cloud.intensity[i];
      if (with_t) sum_t += cloud.time[i];
    }
    const double n = static_cast<double>(end - begin);
    out.push_back({key, (sum / n).cast<float>(), static_cast<float>(sum_i / n), static_cast<float>(sum_t / n)});
  }
  return out;
}

PointCloud voxels_to_cloud(std::vector<std::vector<VoxelSample>> parts, bool with_intensity, bool with_time) {
  // Pairwise merges of the sorted lists, the pairs of a round in parallel.
  auto by_key = [](const VoxelSample& a, const VoxelSample& b) { return a.key < b.key; };
  while (parts.size() > 1) {
    std::vector<std::vector<VoxelSample>> merged((parts.size() + 1) / 2);
    tbb::parallel_for(std::size_t{0}, merged.size(), [&](std::size_t m) {
      if (2 * m + 1 == parts.size()) {
        merged[m] = std::move(parts[2 * m]);
        return;
      }
      const auto &a = parts[2 * m], &b = parts[2 * m + 1];
      merged[m].resize(a.size() + b.size());
      std::merge(a.begin(), a.end(), b.begin(), b.end(), merged[m].begin(), by_key);
    });
    parts = std::move(merged);
  }
  PointCloud out;
  if (parts.empty()) return out;
  const std::vector<VoxelSample>& voxels = parts[0];
  out.points.resize(voxels.size());
  if (with_intensity) out.intensity.resize(voxels.size());
  if (with_time) out.time.resize(voxels.size());
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    out.points[i] = voxels[i].point;
    if (with_intensity) out.intensity[i] = voxels[i].intensity;
    if (with_time) out.time[i] = voxels[i].time;
  }
  return out;
}

PointCloud voxel_grid(const PointCloud& cloud, double resolution, DownsampleMethod method) {
  if (method == DownsampleMethod::kNone) return cloud;
  std::vector<std::uint32_t> all(cloud.size());
  std::iota(all.begin(), all.end(), 0u);
  std::vector<std::vector<VoxelSample>> parts;
  parts.push_back(sample_voxels(cloud, all, resolution, method));
  return voxels_to_cloud(std::move(parts), cloud.has_intensity(), cloud.has_time());
}

}  // namespace artslam
