#include "core/filter/outlier_removal.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <climits>
#include <cmath>
#include <numeric>

#include "core/util/kd_tree.hpp"
#include "core/util/voxel_hash.hpp"
#include "core/util/voxel_sort.hpp"

namespace artslam {

namespace {

// The cloud's points bucketed by cell (edge = search radius): cell id c (ids in voxel-key order)
// holds points[begin[c] .. begin[c + 1]), copied in cell order so that a cell's points are read
// sequentially, with their indices in the cloud in index[].
struct CellGrid {
  CellGrid(const std::vector<Eigen::Vector3f>& cloud, double edge) : inv_edge(1.0 / edge) {
    std::vector<VoxelKey> keys(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) keys[i] = voxel_key(cloud[i], inv_edge);
    std::vector<std::uint32_t> all(cloud.size());
    std::iota(all.begin(), all.end(), 0u);
    const VoxelSort sorted = sort_by_voxel(keys, all);
    std::size_t n_cells = 0;
    for (std::size_t j = 0; j < sorted.items.size(); ++j)
      n_cells += j == 0 || sorted.items[j].key != sorted.items[j - 1].key;
    cells = VoxelIndex(n_cells);
    begin.reserve(n_cells + 1);
    points.resize(cloud.size());
    index.resize(cloud.size());
    for (std::size_t j = 0; j < sorted.items.size(); ++j) {
      const KeyIndex& item = sorted.items[j];
      if (j == 0 || item.key != sorted.items[j - 1].key) {
        cells.insert(sorted.voxel(item));
        begin.push_back(static_cast<std::uint32_t>(j));
      }
      points[j] = cloud[item.index];
      index[j] = item.index;
    }
    begin.push_back(static_cast<std::uint32_t>(cloud.size()));
  }
  // Id of the cell offset by (dx, dy, dz) from k, or kNone (also past the int32 edge of the grid).
  std::uint32_t find(const VoxelKey& k, int dx, int dy, int dz) const {
    const std::int64_t x = std::int64_t{k.x} + dx, y = std::int64_t{k.y} + dy, z = std::int64_t{k.z} + dz;
    constexpr std::int64_t lo = INT32_MIN, hi = INT32_MAX;
    if (x < lo || x > hi || y < lo || y > hi || z < lo || z > hi) return VoxelIndex::kNone;
    return cells.find({static_cast<std::int32_t>(x), static_cast<std::int32_t>(y), static_cast<std::int32_t>(z)});
  }
  double inv_edge;
  VoxelIndex cells;
  std::vector<std::uint32_t> begin, index;
  std::vector<Eigen::Vector3f> points;
};

// The 27 cells around a cell, nearest first (own cell, faces, edges, corners): the near ones hold
// most neighbours, so counting usually stops early.
constexpr std::array<std::array<int, 3>, 27> kCellsAround = [] {
  std::array<std::array<int, 3>, 27> cells{};
  int n = 0;
  for (int nonzero = 0; nonzero <= 3; ++nonzero)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          if ((dx != 0) + (dy != 0) + (dz != 0) == nonzero) cells[n++] = {dx, dy, dz};
  return cells;
}();

}  // namespace

std::vector<std::uint8_t> radius_inliers(const PointCloud& cloud, double radius, int min_neighbors) {
  const CellGrid grid(cloud.points, radius);
  const float r2 = static_cast<float>(radius * radius);
  std::vector<std::uint8_t> keep(cloud.size(), 0);
  // Cell by cell: the points of a cell share their neighbour cells, which are looked up once (and
  // only when needed), and consecutive queries read the same memory.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, grid.cells.size(), 64), [&](const auto& range) {
    constexpr std::uint32_t kUnknown = VoxelIndex::kNone - 1;
    for (std::size_t c = range.begin(); c != range.end(); ++c) {
      const VoxelKey k = grid.cells.keys()[c];
      std::array<std::uint32_t, 27> around;
      around.fill(kUnknown);
      for (std::uint32_t j = grid.begin[c]; j < grid.begin[c + 1]; ++j) {
        const Eigen::Vector3f& p = grid.points[j];
        // Squared gap from p to the neighbouring cells below, at and above it along each axis, in
        // cell edges (= radii): a cell farther than one radius cannot hold a neighbour.
        const auto gaps = [&](float v, std::int32_t cell) {
          const double f = static_cast<double>(v) * grid.inv_edge - cell;  // position in the cell, [0, 1)
          return std::array<double, 3>{f * f, 0.0, (1 - f) * (1 - f)};
        };
        const auto gx = gaps(p.x(), k.x), gy = gaps(p.y(), k.y), gz = gaps(p.z(), k.z);
        int found = 0;
        for (std::size_t n = 0; n < kCellsAround.size() && found < min_neighbors; ++n) {
          const auto& [dx, dy, dz] = kCellsAround[n];
          if (gx[dx + 1] + gy[dy + 1] + gz[dz + 1] > 1.0 + 1e-6) continue;  // slack: never skip a neighbour
          if (around[n] == kUnknown) around[n] = grid.find(k, dx, dy, dz);
          const std::uint32_t other = around[n];
          if (other == VoxelIndex::kNone) continue;
          for (std::uint32_t q = grid.begin[other]; q < grid.begin[other + 1] && found < min_neighbors; ++q)
            found += q != j && (grid.points[q] - p).squaredNorm() <= r2;
        }
        keep[grid.index[j]] = found >= min_neighbors;
      }
    }
  });
  return keep;
}

std::vector<std::uint8_t> statistical_inliers(const PointCloud& cloud, int mean_k, double stddev_mul) {
  const std::size_t n = cloud.size();
  if (n < 2) return std::vector<std::uint8_t>(n, 1);
  const NanoflannTree tree(cloud.points);
  const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(mean_k) + 1, n);  // + the point itself
  std::vector<double> mean_dist(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 128), [&](const auto& range) {
    std::vector<std::uint32_t> idx(k);
    std::vector<float> d2(k);
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const std::size_t found = tree.knn(cloud.points[i], k, idx.data(), d2.data());
      // Result 0 is the point itself (or a duplicate of it: distance 0 either way), so it is skipped.
      double sum = 0;
      for (std::size_t j = 1; j < found; ++j) sum += std::sqrt(static_cast<double>(d2[j]));
      mean_dist[i] = sum / static_cast<double>(found - 1);
    }
  });
  // Mean and sample deviation in one thread, in cloud order: the threshold is then bit-identical
  // whatever the thread count (a parallel sum would round differently).
  double mean = 0;
  for (const double d : mean_dist) mean += d;
  mean /= static_cast<double>(n);
  double var = 0;
  for (const double d : mean_dist) var += (d - mean) * (d - mean);
  var /= static_cast<double>(n - 1);
  const double threshold = mean + stddev_mul * std::sqrt(var);
  std::vector<std::uint8_t> keep(n);
  for (std::size_t i = 0; i < n; ++i) keep[i] = mean_dist[i] <= threshold;
  return keep;
}

PointCloud select(const PointCloud& cloud, const std::vector<std::uint8_t>& keep) {
  PointCloud out;
  out.reserve(cloud.size(), cloud.has_intensity());
  if (cloud.has_time()) out.time.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!keep[i]) continue;
    out.points.push_back(cloud.points[i]);
    if (cloud.has_intensity()) out.intensity.push_back(cloud.intensity[i]);
    if (cloud.has_time()) out.time.push_back(cloud.time[i]);
  }
  return out;
}

}  // namespace artslam
