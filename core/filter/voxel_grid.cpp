#include "core/filter/voxel_grid.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <numeric>

#include "core/util/radix_sort.hpp"

namespace artslam {

namespace {

// The points (positions in `indices`) grouped by voxel: sorted by key, each voxel's points in cloud
// order. Keys are packed into 64 bits relative to the subset's lowest cell (x in the high bits, so
// the packed order is the lexicographic order of VoxelKey) and radix-sorted; a subset too large for
// 64 bits (e.g. ±1e5 m at 5 cm) falls back to a comparison sort on (key, position).
std::vector<KeyIndex> group_by_voxel(const std::vector<VoxelKey>& keys, bool& packed) {
  std::vector<KeyIndex> order(keys.size());
  packed = true;
  if (keys.empty()) return order;
  VoxelKey lo = keys[0], hi = keys[0];
  for (const VoxelKey& k : keys) {
    lo = {std::min(lo.x, k.x), std::min(lo.y, k.y), std::min(lo.z, k.z)};
    hi = {std::max(hi.x, k.x), std::max(hi.y, k.y), std::max(hi.z, k.z)};
  }
  auto span = [](std::int32_t a, std::int32_t b) { return static_cast<std::uint64_t>(std::int64_t{b} - a); };
  const int by = std::bit_width(span(lo.y, hi.y)), bz = std::bit_width(span(lo.z, hi.z));
  const int bits = std::bit_width(span(lo.x, hi.x)) + by + bz;
  if (bits <= 64) {
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const VoxelKey& k = keys[i];
      // Shifts by 64 would be undefined; with bits <= 64 a zero-width field is simply not shifted in.
      std::uint64_t code = by + bz < 64 ? span(lo.x, k.x) << (by + bz) : 0;
      code |= bz < 64 ? span(lo.y, k.y) << bz : 0;
      code |= span(lo.z, k.z);
      order[i] = {code, static_cast<std::uint32_t>(i)};
    }
    radix_sort(order, bits);
  } else {
    packed = false;
    for (std::size_t i = 0; i < keys.size(); ++i) order[i] = {0, static_cast<std::uint32_t>(i)};
    std::sort(order.begin(), order.end(), [&](const KeyIndex& a, const KeyIndex& b) {
      return keys[a.index] != keys[b.index] ? keys[a.index] < keys[b.index] : a.index < b.index;
    });
  }
  return order;
}

}  // namespace

std::vector<VoxelSample> sample_voxels(const PointCloud& cloud, std::span<const std::uint32_t> indices,
                                       double resolution, DownsampleMethod method) {
  const double inv = 1.0 / resolution;
  std::vector<VoxelKey> keys(indices.size());
  for (std::size_t i = 0; i < indices.size(); ++i) keys[i] = voxel_key(cloud.points[indices[i]], inv);
  bool packed = true;
  const std::vector<KeyIndex> order = group_by_voxel(keys, packed);

  const bool with_i = cloud.has_intensity(), with_t = cloud.has_time();
  std::vector<VoxelSample> out;
  out.reserve(indices.size() / 3);
  for (std::size_t begin = 0, end = 0; begin < order.size(); begin = end) {
    const VoxelKey key = keys[order[begin].index];
    end = begin + 1;
    // Packed keys are compared in the sorted array itself (sequential reads); the fallback has
    // all-zero packed keys and compares the voxel keys.
    if (packed)
      while (end < order.size() && order[end].key == order[begin].key) ++end;
    else
      while (end < order.size() && keys[order[end].index] == key) ++end;
    if (method == DownsampleMethod::kApproxVoxelGrid) {
      const std::uint32_t i = indices[order[begin].index];  // the voxel's first point (stable grouping)
      out.push_back({key, cloud.points[i], with_i ? cloud.intensity[i] : 0.f, with_t ? cloud.time[i] : 0.f});
      continue;
    }
    // Sums in double and in cloud order: centroids of coordinates ~1e5 m stay exact to float
    // precision, and are bit-identical however the cloud was split.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double sum_i = 0, sum_t = 0;
    for (std::size_t j = begin; j < end; ++j) {
      const std::uint32_t i = indices[order[j].index];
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
