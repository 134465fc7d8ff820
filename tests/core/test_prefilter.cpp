#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "core/filter/outlier_removal.hpp"
#include "core/filter/prefilter.hpp"
#include "core/filter/range_crop.hpp"
#include "core/filter/voxel_grid.hpp"
#include "core/io/cloud_io.hpp"

using namespace artslam;

namespace {

PointCloud random_cloud(std::size_t n, float extent, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-extent, extent), ui(0.f, 1.f);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.points.emplace_back(u(rng), u(rng), u(rng));
    c.intensity.push_back(ui(rng));
  }
  return c;
}

std::vector<std::uint8_t> brute_radius(const PointCloud& c, double radius, int min_neighbors) {
  const float r2 = static_cast<float>(radius * radius);
  std::vector<std::uint8_t> keep(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    int n = 0;
    for (std::size_t j = 0; j < c.size(); ++j) n += j != i && (c.points[j] - c.points[i]).squaredNorm() <= r2;
    keep[i] = n >= min_neighbors;
  }
  return keep;
}

std::vector<std::uint8_t> brute_statistical(const PointCloud& c, int k, double mul) {
  std::vector<double> mean(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    std::vector<double> d;
    for (std::size_t j = 0; j < c.size(); ++j)
      if (j != i) d.push_back((c.points[j] - c.points[i]).cast<double>().norm());
    std::sort(d.begin(), d.end());
    double s = 0;
    for (int j = 0; j < k; ++j) s += d[static_cast<std::size_t>(j)];
    mean[i] = s / k;
  }
  double m = 0, v = 0;
  for (double x : mean) m += x;
  m /= static_cast<double>(mean.size());
  for (double x : mean) v += (x - m) * (x - m);
  const double thr = m + mul * std::sqrt(v / static_cast<double>(mean.size() - 1));
  std::vector<std::uint8_t> keep(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) keep[i] = mean[i] <= thr;
  return keep;
}

std::size_t count(const std::vector<std::uint8_t>& flags) { return static_cast<std::size_t>(std::count(flags.begin(), flags.end(), 1)); }

using PointTuple = std::tuple<float, float, float, float>;
std::multiset<PointTuple> as_multiset(const PointCloud& c) {
  std::multiset<PointTuple> s;
  for (std::size_t i = 0; i < c.size(); ++i)
    s.emplace(c.points[i].x(), c.points[i].y(), c.points[i].z(), c.has_intensity() ? c.intensity[i] : 0.f);
  return s;
}

}  // namespace

TEST(Prefilter, CropKeepsExactlyTheInRangePoints) {
  PointCloud c = random_cloud(5000, 120.f, 1);
  c.time.assign(c.size(), 0.f);
  for (std::size_t i = 0; i < c.size(); ++i) c.time[i] = 0.0001f * static_cast<float>(i);
  // On the bounds (kept) and just outside them (dropped), and a NaN (dropped).
  for (const Eigen::Vector3f& p : {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0, 0, -100), Eigen::Vector3f(0.99f, 0, 0),
                                  Eigen::Vector3f(0, 100.01f, 0),
                                  Eigen::Vector3f(std::numeric_limits<float>::quiet_NaN(), 0, 0)}) {
    c.points.push_back(p);
    c.intensity.push_back(0.5f);
    c.time.push_back(0.7f);
  }
  const PointCloud out = range_crop(c, 1.0, 100.0);
  PointCloud expected;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double r = c.points[i].cast<double>().norm();
    if (r >= 1.0 && r <= 100.0) {
      expected.points.push_back(c.points[i]);
      expected.intensity.push_back(c.intensity[i]);
      expected.time.push_back(c.time[i]);
    }
  }
  ASSERT_GT(expected.size(), 1000u);
  ASSERT_LT(expected.size(), c.size() - 1000);
  EXPECT_EQ(out.points, expected.points);  // same points, same order
  EXPECT_EQ(out.intensity, expected.intensity);
  EXPECT_EQ(out.time, expected.time);
  EXPECT_TRUE(std::find(out.points.begin(), out.points.end(), Eigen::Vector3f(1, 0, 0)) != out.points.end());
  EXPECT_TRUE(std::find(out.points.begin(), out.points.end(), Eigen::Vector3f(0, 0, -100)) != out.points.end());
}

TEST(Prefilter, VoxelGridGivesTheCentroidOfEachVoxel) {
  PointCloud c;
  auto add = [&](float x, float y, float z, float i) {
    c.points.emplace_back(x, y, z);
    c.intensity.push_back(i);
  };
  add(1.2f, 0.1f, 0.1f, 0.1f);   // voxel (1, 0, 0)
  add(0.1f, 0.2f, 0.3f, 0.2f);   // voxel (0, 0, 0)
  add(1.4f, 0.3f, 0.1f, 0.3f);   // voxel (1, 0, 0)
  add(-0.5f, 0.5f, 0.5f, 0.4f);  // voxel (-1, 0, 0)
  add(0.5f, 0.6f, 0.7f, 0.6f);   // voxel (0, 0, 0)
  add(1.9f, 0.8f, 0.4f, 0.8f);   // voxel (1, 0, 0)
  const PointCloud out = voxel_grid(c, 1.0, DownsampleMethod::kVoxelGrid);
  ASSERT_EQ(out.size(), 3u);
  ASSERT_EQ(out.intensity.size(), 3u);
  // Sorted by voxel key: (-1,0,0), (0,0,0), (1,0,0).
  EXPECT_LT((out.points[0] - Eigen::Vector3f(-0.5f, 0.5f, 0.5f)).norm(), 1e-6f);
  EXPECT_LT((out.points[1] - Eigen::Vector3f(0.3f, 0.4f, 0.5f)).norm(), 1e-6f);
  EXPECT_LT((out.points[2] - Eigen::Vector3f(1.5f, 0.4f, 0.2f)).norm(), 1e-6f);
  EXPECT_NEAR(out.intensity[0], 0.4f, 1e-6f);
  EXPECT_NEAR(out.intensity[1], 0.4f, 1e-6f);
  EXPECT_NEAR(out.intensity[2], 0.4f, 1e-6f);

  const PointCloud approx = voxel_grid(c, 1.0, DownsampleMethod::kApproxVoxelGrid);
  ASSERT_EQ(approx.size(), 3u);  // first point of each voxel, in key order
  EXPECT_EQ(approx.points[0], Eigen::Vector3f(-0.5f, 0.5f, 0.5f));
  EXPECT_EQ(approx.points[1], Eigen::Vector3f(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(approx.points[2], Eigen::Vector3f(1.2f, 0.1f, 0.1f));
  EXPECT_EQ(approx.intensity[2], 0.1f);

  EXPECT_EQ(voxel_grid(c, 1.0, DownsampleMethod::kNone).points, c.points);
}

TEST(Prefilter, VoxelGridDoesNotOverflowFarFromTheOrigin) {
  // ±1e5 m at 0.25 m is 8e5 cells an axis (a flattened 32-bit index, as PCL's, overflows; our packed
  // 64-bit sort key still fits); at 0.05 m it is 4e6 (69 bits: the comparison-sort fallback).
  // Reference: std::map on 64-bit cell indices, whose order is the expected output order.
  for (const double res : {0.25, 0.05}) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1e5, 1e5), du(-0.3, 0.3);
    PointCloud c;
    for (int cluster = 0; cluster < 300; ++cluster) {
      const Eigen::Vector3d centre(u(rng), u(rng), u(rng));
      for (int k = 0; k < 10; ++k) {
        c.points.push_back((centre + Eigen::Vector3d(du(rng), du(rng), du(rng))).cast<float>());
        c.intensity.push_back(static_cast<float>(k));
      }
    }
    c.points.emplace_back(1e5f, -1e5f, 1e5f);
    c.intensity.push_back(1.f);
    std::map<std::tuple<std::int64_t, std::int64_t, std::int64_t>, std::pair<Eigen::Vector3d, int>> ref;
    for (const auto& p : c.points) {
      const auto key = std::make_tuple(static_cast<std::int64_t>(std::floor(p.x() / res)),
                                       static_cast<std::int64_t>(std::floor(p.y() / res)),
                                       static_cast<std::int64_t>(std::floor(p.z() / res)));
      auto& [sum, n] = ref[key];
      if (n == 0) sum.setZero();
      sum += p.cast<double>();
      ++n;
    }
    const PointCloud out = voxel_grid(c, res);
    ASSERT_EQ(out.size(), ref.size()) << res;
    ASSERT_LT(ref.size(), c.size()) << res;  // voxels do merge points
    std::size_t i = 0;
    for (const auto& [key, acc] : ref) {
      const Eigen::Vector3d expected = acc.first / acc.second;
      EXPECT_LT((out.points[i].cast<double>() - expected).norm(), 0.02) << res << " " << i;  // float ulp: 0.008
      ++i;
    }
  }
}

TEST(Prefilter, RadiusRemovalDropsIsolatedPointsAndKeepsStructure) {
  PointCloud c;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) c.points.emplace_back(0.1f * static_cast<float>(i), 0.1f * static_cast<float>(j), -1.7f);
  const std::size_t structure = c.size();
  const std::vector<Eigen::Vector3f> outliers = {{10, 10, 10}, {-5, 3, 0}, {2, 2, 3}, {20, -20, 1}};
  for (const auto& p : outliers) c.points.push_back(p);
  c.points.emplace_back(-8.f, -8.f, 0.f);  // an isolated pair: each point has ONE other neighbour
  c.points.emplace_back(-8.1f, -8.f, 0.f);
  const auto keep = radius_inliers(c, 0.4, 2);
  for (std::size_t i = 0; i < structure; ++i) ASSERT_TRUE(keep[i]) << i;
  for (std::size_t i = structure; i < c.size(); ++i) EXPECT_FALSE(keep[i]) << i;
  // PCL's semantics count other points only: with one required neighbour, the pair survives.
  const auto keep1 = radius_inliers(c, 0.4, 1);
  EXPECT_TRUE(keep1[c.size() - 1] && keep1[c.size() - 2]);
  EXPECT_EQ(count(keep1), structure + 2);
  EXPECT_EQ(radius_outlier_removal(c, 0.4, 2).size(), structure);
}

TEST(Prefilter, RadiusRemovalMatchesBruteForce) {
  const PointCloud c = random_cloud(3000, 3.f, 4);
  for (const auto& [radius, min_n] : {std::pair{0.3, 1}, std::pair{0.3, 3}, std::pair{0.5, 8}, std::pair{0.17, 2}}) {
    const auto fast = radius_inliers(c, radius, min_n), slow = brute_radius(c, radius, min_n);
    EXPECT_EQ(fast, slow) << radius << " " << min_n;
    EXPECT_GT(count(slow), 0u);
    EXPECT_LT(count(slow), c.size());  // both verdicts occur: the comparison means something
  }
}

TEST(Prefilter, StatisticalRemovalMatchesBruteForceAndDropsIsolatedPoints) {
  PointCloud c = random_cloud(1500, 2.f, 5);
  for (const Eigen::Vector3f& p : {Eigen::Vector3f(6, 0, 0), Eigen::Vector3f(0, -7, 1), Eigen::Vector3f(4, 4, 4)})
    c.points.push_back(p), c.intensity.push_back(0.f);
  for (const auto& [k, mul] : {std::pair{30, 1.2}, std::pair{8, 0.5}, std::pair{1, 2.0}}) {
    const auto fast = statistical_inliers(c, k, mul), slow = brute_statistical(c, k, mul);
    EXPECT_EQ(fast, slow) << k << " " << mul;
    EXPECT_LT(count(slow), c.size());
    for (std::size_t i = c.size() - 3; i < c.size(); ++i) EXPECT_FALSE(fast[i]) << k << " " << i;
  }
  EXPECT_EQ(statistical_outlier_removal(c, 30, 1.2).size(), count(brute_statistical(c, 30, 1.2)));
}

TEST(Prefilter, PartsAreOctantsOrPairsOfThem) {
  // Octant (sign pattern) of a voxel → part. 8 parts: one octant each. 4 parts: two octants each.
  std::map<int, std::set<int>> octants_of_part8, octants_of_part4;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1})
        for (int m : {0, 3, 1000}) {
          const VoxelKey k{sx < 0 ? -1 - m : m, sy < 0 ? -1 - 2 * m : 2 * m, sz < 0 ? -1 - m : m};
          const int octant = (sx < 0) + 2 * (sy < 0) + 4 * (sz < 0);
          octants_of_part8[part_of(k, 8)].insert(octant);
          octants_of_part4[part_of(k, 4)].insert(octant);
        }
  ASSERT_EQ(octants_of_part8.size(), 8u);
  for (const auto& [part, octants] : octants_of_part8) EXPECT_EQ(octants.size(), 1u) << part;
  ASSERT_EQ(octants_of_part4.size(), 4u);
  for (const auto& [part, octants] : octants_of_part4) EXPECT_EQ(octants.size(), 2u) << part;
  // Any count: every part is used on a ring of voxels, and ids stay in range.
  for (int parts = 1; parts <= 64; ++parts) {
    std::set<int> used;
    for (int a = 0; a < 3600; ++a) {
      const double t = a * M_PI / 1800;
      for (int z : {-3, 2}) {
        const int p = part_of({static_cast<int>(std::floor(400 * std::cos(t))), static_cast<int>(std::floor(400 * std::sin(t))), z}, parts);
        ASSERT_GE(p, 0);
        ASSERT_LT(p, parts);
        used.insert(p);
      }
    }
    EXPECT_EQ(used.size(), static_cast<std::size_t>(parts));
  }
}

TEST(Prefilter, ParallelSplitIsIdenticalToSingleThread) {
  const auto raw = read_pcd(std::string(ARTSLAM_FIXTURES_DIR) + "/hdl32_pair/251370668.pcd");
  ASSERT_GT(raw->size(), 60000u);
  struct Case {
    DownsampleMethod down;
    OutlierRemovalMethod outlier;
    double resolution;
  };
  for (const Case& cs : {Case{DownsampleMethod::kVoxelGrid, OutlierRemovalMethod::kRadius, 0.25},
                         Case{DownsampleMethod::kApproxVoxelGrid, OutlierRemovalMethod::kStatistical, 0.2},
                         Case{DownsampleMethod::kVoxelGrid, OutlierRemovalMethod::kStatistical, 0.5},
                         Case{DownsampleMethod::kNone, OutlierRemovalMethod::kRadius, 0.25}}) {
    PrefilterConfig config;
    config.downsample_method = cs.down;
    config.outlier_removal_method = cs.outlier;
    config.downsample_resolution = cs.resolution;
    config.threads = 1;
    config.parallel_parts = 1;
    PrefilterStats ref_stats;
    const auto reference = prefilter(*raw, config, &ref_stats);
    ASSERT_GT(reference->size(), 1000u);
    ASSERT_LT(ref_stats.after_outlier_removal, ref_stats.after_downsample);  // something was removed
    const auto reference_set = as_multiset(*reference);
    for (int threads : {1, 2, 4})
      for (int parts : {1, 2, 3, 8, 64}) {
        config.threads = threads;
        config.parallel_parts = parts;
        const auto out = prefilter(*raw, config);
        const std::string what = "method " + std::to_string(static_cast<int>(cs.down)) + "/" +
                                 std::to_string(static_cast<int>(cs.outlier)) + " threads " +
                                 std::to_string(threads) + " parts " + std::to_string(parts);
        EXPECT_EQ(as_multiset(*out), reference_set) << what;  // no point lost, duplicated or moved
        EXPECT_EQ(out->points, reference->points) << what;    // and even the order is the same
        EXPECT_EQ(out->intensity, reference->intensity) << what;
      }
  }
}

TEST(Prefilter, StatsCountEveryStep) {
  const auto raw = read_pcd(std::string(ARTSLAM_FIXTURES_DIR) + "/hdl32_pair/251370668.pcd");
  PrefilterConfig config;
  config.max_range = 30.0;
  PrefilterStats s;
  const auto out = prefilter(*raw, config, &s);
  EXPECT_EQ(s.points_in, raw->size());
  EXPECT_EQ(s.after_crop, range_crop(*raw, config.min_range, config.max_range).size());
  EXPECT_LT(s.after_crop, s.points_in);
  EXPECT_LT(s.after_downsample, s.after_crop / 2);
  EXPECT_LT(s.after_outlier_removal, s.after_downsample);
  EXPECT_EQ(s.after_outlier_removal, out->size());
  EXPECT_TRUE(out->has_intensity());
  EXPECT_GE(s.total_ms, s.crop_ms + s.downsample_ms + s.outlier_ms - 1e-6);
  for (const auto& p : out->points) {
    ASSERT_LE(p.norm(), 30.0f + 0.25f);
  }
}
