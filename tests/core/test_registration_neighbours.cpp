#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <random>
#include <thread>

#include "core/config/slam_config.hpp"
#include "core/registration/covariance.hpp"
#include "core/registration/kdtree.hpp"
#include "core/registration/prepared_cloud.hpp"
#include "core/registration/voxel_map.hpp"

using namespace artslam;

namespace {

std::vector<Eigen::Vector3f> random_points(std::size_t n, unsigned seed, float extent = 10.f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent, extent);
  std::vector<Eigen::Vector3f> points(n);
  for (auto& p : points) p = Eigen::Vector3f(u(rng), u(rng), u(rng));
  return points;
}

}  // namespace

TEST(Registration, KdTreeKnnMatchesBruteForce) {
  const auto points = random_points(3000, 1);
  const KdTree tree(points);
  ASSERT_EQ(tree.size(), points.size());
  std::vector<std::uint32_t> indices;
  std::vector<float> sq;
  for (const auto& query : random_points(200, 2, 12.f)) {
    std::vector<std::pair<float, std::uint32_t>> all;
    for (std::uint32_t i = 0; i < points.size(); ++i) all.emplace_back((points[i] - query).squaredNorm(), i);
    std::sort(all.begin(), all.end());
    ASSERT_EQ(tree.knn(query, 20, indices, sq), 20u);
    for (std::size_t k = 0; k < 20; ++k) {
      EXPECT_EQ(indices[k], all[k].second);
      EXPECT_FLOAT_EQ(sq[k], all[k].first);
    }
  }
  // More neighbours asked for than points exist: all of them.
  const std::vector<Eigen::Vector3f> few(points.begin(), points.begin() + 5);
  const KdTree small(few);
  EXPECT_EQ(small.knn(Eigen::Vector3f::Zero(), 20, indices, sq), 5u);
  EXPECT_EQ(indices.size(), 5u);
}

TEST(Registration, KdTreeNearestWithinRadiusMatchesBruteForce) {
  const auto points = random_points(3000, 3);
  const KdTree tree(points);
  int found = 0, missing = 0;
  for (const auto& query : random_points(500, 4, 14.f)) {
    float best = std::numeric_limits<float>::max();
    std::uint32_t best_i = 0;
    for (std::uint32_t i = 0; i < points.size(); ++i)
      if ((points[i] - query).squaredNorm() < best) best = (points[i] - query).squaredNorm(), best_i = i;
    std::uint32_t index;
    float sq;
    const bool hit = tree.nearest(query, 1.0f, index, sq);
    EXPECT_EQ(hit, best < 1.0f);
    // Seeded with any candidate (near, far, invalid), the answer is the same.
    for (std::uint32_t candidate : {best_i, std::uint32_t(found % 3000), std::uint32_t(7), std::uint32_t(1u << 31)}) {
      std::uint32_t index2 = 0;
      float sq2 = 0.f;
      EXPECT_EQ(tree.nearest(query, 1.0f, candidate, index2, sq2), hit);
      if (hit) {
        EXPECT_EQ(index2, best_i);
        EXPECT_FLOAT_EQ(sq2, best);
      }
    }
    if (hit) {
      EXPECT_EQ(index, best_i);
      EXPECT_FLOAT_EQ(sq, best);
      ++found;
    } else {
      ++missing;
    }
  }
  EXPECT_GT(found, 50);  // both branches exercised
  EXPECT_GT(missing, 50);
}

TEST(Registration, KdTreeOnEmptyCloudFindsNothing) {
  const std::vector<Eigen::Vector3f> none;
  const KdTree tree(none);
  std::vector<std::uint32_t> indices;
  std::vector<float> sq;
  EXPECT_EQ(tree.knn(Eigen::Vector3f::Zero(), 5, indices, sq), 0u);
  std::uint32_t i;
  float d;
  EXPECT_FALSE(tree.nearest(Eigen::Vector3f::Zero(), 100.f, i, d));
}

TEST(Registration, CovarianceOfPlanePointsHasPlaneNormal) {
  // Points on the tilted plane n·x = 2, spread over 4 m × 4 m.
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.3, 0.9).normalized();
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> s(-2.0, 2.0);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 2000; ++i) points.push_back((2.0 * n + s(rng) * u + s(rng) * v).cast<float>());
  const KdTree tree(points);
  const auto covs = estimate_covariances(points, tree, 20, 2);
  ASSERT_EQ(covs.size(), points.size());
  for (std::size_t i = 0; i < covs.size(); i += 97) {
    EXPECT_GT(std::abs(covariance_normal(covs[i]).dot(n)), 0.999) << i;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covs[i]);
    EXPECT_NEAR(eig.eigenvalues()(0), kCovarianceEpsilon, 1e-9);  // regularised to (ε, 1, 1)
    EXPECT_NEAR(eig.eigenvalues()(1), 1.0, 1e-9);
    EXPECT_NEAR(eig.eigenvalues()(2), 1.0, 1e-9);
  }
  // The raw covariance has the same smallest axis.
  std::vector<std::uint32_t> idx;
  std::vector<float> sq;
  tree.knn(points[0], 20, idx, sq);
  EXPECT_GT(std::abs(covariance_normal(sample_covariance(points, idx)).dot(n)), 0.999);
}

TEST(Registration, CovarianceOfRepeatedPointsStaysFinite) {
  const std::vector<Eigen::Vector3f> points(50, Eigen::Vector3f(1, 2, 3));
  const KdTree tree(points);
  for (const auto& c : estimate_covariances(points, tree, 20, 1)) {
    EXPECT_TRUE(c.allFinite());
    EXPECT_TRUE(c.inverse().allFinite());
  }
}

TEST(Registration, VoxelMapsHoldMeansAndCovariances) {
  // Two clusters in two 1 m voxels: [0,1)³ and [2,3)×[0,1)².
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Matrix3d> covs;
  for (int i = 0; i < 10; ++i) {
    points.emplace_back(0.5f + 0.01f * static_cast<float>(i), 0.5f, 0.5f);
    covs.push_back(Eigen::Matrix3d::Identity() * (i < 5 ? 1.0 : 3.0));
    points.emplace_back(2.5f, 0.5f + 0.02f * static_cast<float>(i), 0.5f + 0.03f * static_cast<float>(i % 3));
    covs.push_back(Eigen::Matrix3d::Identity());
  }
  const auto vgicp = build_vgicp_voxels(points, covs, 1.0);
  ASSERT_EQ(vgicp.size(), 2u);
  const GaussianVoxel* a = vgicp.find(vgicp.key(Eigen::Vector3d(0.1, 0.1, 0.1)));
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->count, 10u);
  EXPECT_NEAR((a->mean - Eigen::Vector3d(0.545, 0.5, 0.5)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((a->covariance - 2.0 * Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);  // mean of covariances
  EXPECT_EQ(vgicp.find(vgicp.key(Eigen::Vector3d(1.5, 0.5, 0.5))), nullptr);
  EXPECT_EQ(vgicp.key(Eigen::Vector3d(-0.1, 0.0, 2.0)), Eigen::Vector3i(-1, 0, 2));  // floor, not truncation

  const auto ndt = build_ndt_voxels(points, 1.0, 6);
  ASSERT_EQ(ndt.size(), 2u);
  for (const auto& voxel : ndt.voxels()) {
    EXPECT_TRUE((voxel.covariance * voxel.information - Eigen::Matrix3d::Identity()).norm() < 1e-9);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(voxel.covariance);
    EXPECT_GE(eig.eigenvalues()(0), 0.01 * eig.eigenvalues()(2) * (1 - 1e-9));  // flat cells inflated
  }
  EXPECT_EQ(build_ndt_voxels(points, 1.0, 11).size(), 0u);  // too few points per cell
}

TEST(Registration, PreparedCloudComputesOnceFromManyThreads) {
  auto cloud = std::make_shared<PointCloud>();
  cloud->points = random_points(5000, 9);
  RegistrationConfig config;
  const PreparedCloud prepared(cloud, config);
  std::vector<const std::vector<Eigen::Matrix3d>*> seen(8);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < seen.size(); ++t)
    threads.emplace_back([&, t] {
      seen[t] = &prepared.covariances();
      prepared.vgicp_voxels(1.0);
      prepared.ndt_voxels(2.0);
    });
  for (auto& t : threads) t.join();
  for (const auto* s : seen) EXPECT_EQ(s, seen.front());
  EXPECT_EQ(seen.front()->size(), 5000u);
  EXPECT_EQ(&prepared.vgicp_voxels(1.0), &prepared.vgicp_voxels(1.0));
  EXPECT_NE(&prepared.vgicp_voxels(1.0), &prepared.vgicp_voxels(0.5));
  const PreparedCloud empty(nullptr, config);
  EXPECT_EQ(empty.size(), 0u);
  EXPECT_TRUE(empty.covariances().empty());
}
