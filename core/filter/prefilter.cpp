#include "core/filter/prefilter.hpp"

#include <tbb/parallel_for.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>

#include "core/filter/outlier_removal.hpp"
#include "core/filter/range_crop.hpp"
#include "core/filter/voxel_grid.hpp"

namespace artslam {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// Angle-like value in [0, 4) growing with atan2(y, x) from the -x axis, without trigonometry: it is
// exact on the axes (0, 1, 2, 3 at -x, -y, +x, +y), which is all that octant splits need.
double pseudo_angle(double x, double y) {
  const double p = y / (std::abs(x) + std::abs(y));  // [-1, 1]
  return x < 0 ? (y < 0 ? -p : 4 - p) : 2 + p;
}

// Downsamples the parts of `cloud` concurrently and merges them in voxel-key order.
PointCloud split_downsample(const PointCloud& cloud, const PrefilterConfig& config) {
  const int parts = std::clamp(config.parallel_parts, 1, 64);  // the config's range; part ids fit a byte
  const double inv = 1.0 / config.downsample_resolution;
  // Point indices of each part, in cloud order (a stable split: "first point of the voxel" is the
  // same point as without the split).
  std::vector<std::uint8_t> part(cloud.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.size(), 4096), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i)
      part[i] = static_cast<std::uint8_t>(part_of(voxel_key(cloud.points[i], inv), parts));
  });
  std::vector<std::vector<std::uint32_t>> members(static_cast<std::size_t>(parts));
  for (auto& m : members) m.reserve(2 * cloud.size() / static_cast<std::size_t>(parts));
  for (std::size_t i = 0; i < cloud.size(); ++i) members[part[i]].push_back(static_cast<std::uint32_t>(i));

  std::vector<std::vector<VoxelSample>> voxels(static_cast<std::size_t>(parts));
  tbb::parallel_for(0, parts, [&](int p) {
    voxels[p] = sample_voxels(cloud, members[p], config.downsample_resolution, config.downsample_method);
  });
  return voxels_to_cloud(std::move(voxels), cloud.has_intensity(), cloud.has_time());
}

PointCloud remove_outliers(const PointCloud& cloud, const PrefilterConfig& config) {
  switch (config.outlier_removal_method) {
    case OutlierRemovalMethod::kRadius:
      return radius_outlier_removal(cloud, config.radius_search, config.radius_min_neighbors);
    case OutlierRemovalMethod::kStatistical:
      return statistical_outlier_removal(cloud, config.statistical_mean_k, config.statistical_stddev);
    case OutlierRemovalMethod::kNone:
      break;
  }
  return cloud;
}

}  // namespace

int part_of(const VoxelKey& voxel, int parts) {
  if (parts <= 1) return 0;
  const int halves = parts % 2 == 0 ? 2 : 1;
  const int sectors = parts / halves;
  // The voxel centre is never on an axis, so the sector boundaries at the axes are unambiguous.
  const double a = pseudo_angle(voxel.x + 0.5, voxel.y + 0.5);
  const int sector = std::min(sectors - 1, static_cast<int>(a * sectors / 4.0));
  return halves == 2 && voxel.z < 0 ? sectors + sector : sector;
}

PointCloudPtr prefilter(const PointCloud& raw, const PrefilterConfig& config, PrefilterStats* stats) {
  PrefilterStats s;
  const auto start = Clock::now();
  s.points_in = raw.size();
  // More threads than cores only adds switching (and TBB caps its workers there anyway).
  const int cores = tbb::info::default_concurrency();
  tbb::task_arena arena(config.threads > 0 ? std::min(config.threads, cores) : cores);
  auto out = std::make_shared<PointCloud>();
  arena.execute([&] {
    auto t = Clock::now();
    PointCloud cropped = range_crop(raw, config.min_range, config.max_range);
    s.after_crop = cropped.size();
    s.crop_ms = ms_since(t);

    t = Clock::now();
    PointCloud downsampled = config.downsample_method == DownsampleMethod::kNone
                                 ? std::move(cropped)
                                 : split_downsample(cropped, config);
    s.after_downsample = downsampled.size();
    s.downsample_ms = ms_since(t);

    t = Clock::now();
    *out = remove_outliers(downsampled, config);
    s.after_outlier_removal = out->size();
    s.outlier_ms = ms_since(t);
  });
  s.total_ms = ms_since(start);
  if (stats) *stats = s;
  return out;
}

}  // namespace artslam
