#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <random>
#include <thread>

#include "core/registration/registration.hpp"
#include "core/registration/vgicp.hpp"
#include "registration_helpers.hpp"

using namespace artslam;
using namespace artslam::test;

namespace {

// Tests run the solvers to convergence (1e-4); Table I's 0.1 stops GICP after ~2 iterations and
// ICP/NDT before they converge (see DefaultEpsilon* below).
RegistrationConfig config_for(RegistrationMethod method) {
  RegistrationConfig config;
  config.method = method;
  config.threads = 2;
  config.transformation_epsilon = 1e-4;
  return config;
}

const std::vector<RegistrationMethod>& all_methods() {
  static const std::vector<RegistrationMethod> methods{
      RegistrationMethod::kGicp,    RegistrationMethod::kVgicp,  RegistrationMethod::kIcp,   RegistrationMethod::kNdt,
      RegistrationMethod::kPclGicp, RegistrationMethod::kPclIcp, RegistrationMethod::kPclNdt};
  return methods;
}
const std::vector<RegistrationMethod>& our_methods() {
  static const std::vector<RegistrationMethod> methods{RegistrationMethod::kGicp, RegistrationMethod::kVgicp,
                                                       RegistrationMethod::kIcp, RegistrationMethod::kNdt};
  return methods;
}
std::string name_of(RegistrationMethod method) { return std::string(enum_names(method)[static_cast<int>(method)]); }

bool all_finite(const RegistrationResult& r) {
  return r.transform.matrix().allFinite() && r.information.allFinite() && !std::isnan(r.fitness);
}

// A target from the real HDL-32E scan and sources that are the same scene seen through other
// samples: a different random half of the raw points, voxelised (so no source point is a target
// point), moved by a known T⁻¹ and given 1 cm noise.
struct KnownTransformCase {
  PointCloudConstPtr source;
  Eigen::Isometry3d truth;  // T_target_source
};

const PointCloudConstPtr& known_target() {
  static const PointCloudConstPtr target = voxel_downsample(*random_subset(hdl32_target(), 0.5, 100), 0.3);
  return target;
}

// Seeds from 100 on use the full 10° and 1 m.
KnownTransformCase known_case(unsigned seed) {
  const auto truth = random_transform(seed, 10.0 * std::numbers::pi / 180.0, 1.0, seed >= 100);
  const auto sample = voxel_downsample(*random_subset(hdl32_target(), 0.5, 200 + seed), 0.3);
  return {transformed(*sample, truth.inverse(), 0.01, 300 + seed), truth};
}

struct Bounds {
  double trans;  // m
  double rot;    // deg
};

void expect_recovers_known_transforms(RegistrationMethod method, int trials, Bounds bounds,
                                      RegistrationConfig config, bool extreme_last = true) {
  config.method = method;
  const auto registration = make_registration(config);
  const auto target = prepare_cloud(known_target(), config);
  for (int s = 0; s < trials; ++s) {
    // The last trial is the extreme one: 10° about a random axis and 1 m at once.
    const auto c = known_case(extreme_last && s + 1 == trials ? 100u + static_cast<unsigned>(s)
                                                              : static_cast<unsigned>(s + 1));
    const auto source = prepare_cloud(c.source, config);
    const auto r = registration->align(*target, *source, Eigen::Isometry3d::Identity());
    const double te = translation_error(r.transform, c.truth), re = rotation_error_deg(r.transform, c.truth);
    std::printf("  %-8s seed %d: |t| %.3f m, angle %.2f deg -> error %.4f m %.3f deg, %d it, fitness %.4f\n",
                name_of(method).c_str(), s + 1, c.truth.translation().norm(),
                rotation_error_deg(Eigen::Isometry3d::Identity(), c.truth), te, re, r.iterations, r.fitness);
    EXPECT_TRUE(r.converged) << "seed " << s + 1;
    EXPECT_LT(te, bounds.trans) << "seed " << s + 1;
    EXPECT_LT(re, bounds.rot) << "seed " << s + 1;
    EXPECT_TRUE(all_finite(r));
  }
}

}  // namespace

// --- Known transforms, every method (errors printed for the record) ------------------------------

// Four random cases (up to 10°, 1 m) and one with exactly 10° and 1 m, from identity.
// Bounds are ~3x the worst error seen over 10 seeds at epsilon 1e-4 (gicp 0.004 m / 0.04°,
// vgicp 0.005 m / 0.11° (1 m voxels), icp 0.006 m / 0.05°, ndt 0.007 m / 0.04°, PCL <= 0.006 m / 0.04°).
TEST(Registration, GicpRecoversKnownTransforms) {
  expect_recovers_known_transforms(RegistrationMethod::kGicp, 5, {0.01, 0.1}, config_for(RegistrationMethod::kGicp));
}
TEST(Registration, VgicpRecoversKnownTransforms) {
  expect_recovers_known_transforms(RegistrationMethod::kVgicp, 5, {0.015, 0.25}, config_for(RegistrationMethod::kVgicp));
}
TEST(Registration, IcpRecoversKnownTransforms) {
  expect_recovers_known_transforms(RegistrationMethod::kIcp, 5, {0.02, 0.2}, config_for(RegistrationMethod::kIcp));
}
TEST(Registration, NdtRecoversKnownTransforms) {
  expect_recovers_known_transforms(RegistrationMethod::kNdt, 5, {0.02, 0.2}, config_for(RegistrationMethod::kNdt));
}
TEST(Registration, PclGicpRecoversKnownTransforms) {
  expect_recovers_known_transforms(RegistrationMethod::kPclGicp, 3, {0.02, 0.2}, config_for(RegistrationMethod::kPclGicp));
}
TEST(Registration, PclIcpRecoversKnownTransforms) {
  expect_recovers_known_transforms(RegistrationMethod::kPclIcp, 3, {0.02, 0.2}, config_for(RegistrationMethod::kPclIcp));
}
// Not the extreme case: there PCL's NDT (step 0.1, resolution 2 m) stops after 3 iterations,
// "converged", 1.16 m and 7.3° off (measured); ours recovers it (NdtRecoversKnownTransforms).
TEST(Registration, PclNdtRecoversKnownTransforms) {
  expect_recovers_known_transforms(RegistrationMethod::kPclNdt, 2, {0.02, 0.2}, config_for(RegistrationMethod::kPclNdt),
                                   false);
}

TEST(Registration, VgicpWithFaceNeighboursRecoversKnownTransforms) {
  const auto config = config_for(RegistrationMethod::kVgicp);
  const auto target = prepare_cloud(known_target(), config);
  for (unsigned seed : {1u, 2u}) {
    const auto c = known_case(seed);
    const auto r = align_vgicp(*target, *prepare_cloud(c.source, config), Eigen::Isometry3d::Identity(), config,
                               VoxelNeighbourhood::kFaces);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(translation_error(r.transform, c.truth), 0.015);
    EXPECT_LT(rotation_error_deg(r.transform, c.truth), 0.25);
  }
}

TEST(Registration, RobustKernelsRejectOutliers) {
  // 20 % of the source replaced by points scattered through the scene.
  const auto c = known_case(2);
  auto noisy = std::make_shared<PointCloud>(*c.source);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-30.f, 30.f), h(-2.f, 5.f);
  for (std::size_t i = 0; i < noisy->size(); i += 5) noisy->points[i] = Eigen::Vector3f(u(rng), u(rng), h(rng));
  for (auto kernel : {RobustKernel::kHuber, RobustKernel::kCauchy}) {
    auto config = config_for(RegistrationMethod::kGicp);
    config.robust_kernel = kernel;
    config.robust_kernel_width = 0.3;
    const auto r = make_registration(config)->align(*prepare_cloud(known_target(), config),
                                                    *prepare_cloud(noisy, config), Eigen::Isometry3d::Identity());
    EXPECT_TRUE(r.converged);
    EXPECT_LT(translation_error(r.transform, c.truth), 0.02) << static_cast<int>(kernel);
    EXPECT_LT(rotation_error_deg(r.transform, c.truth), 0.2) << static_cast<int>(kernel);
  }
}

// Table I's epsilon (0.1) as shipped: GICP stops after two updates; still usable, but several
// times coarser than converged, and ICP/NDT stop before converging (measured: 2.6° and 6.8° worst).
TEST(Registration, DefaultEpsilonStopsGicpEarlyButClose) {
  RegistrationConfig config;  // defaults: Table I
  config.threads = 2;
  ASSERT_EQ(config.transformation_epsilon, 0.1);
  const auto target = prepare_cloud(known_target(), config);
  double worst = 0.0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const auto c = known_case(seed);
    const auto r = make_registration(config)->align(*target, *prepare_cloud(c.source, config), Eigen::Isometry3d::Identity());
    EXPECT_LE(r.iterations, 3);
    EXPECT_LT(translation_error(r.transform, c.truth), 0.02);
    worst = std::max(worst, rotation_error_deg(r.transform, c.truth));
  }
  EXPECT_LT(worst, 0.5);
  std::printf("  gicp at epsilon 0.1: worst rotation error %.3f deg\n", worst);
}

// --- The real pair against fast_gicp's expected result -------------------------------------------
// relative.txt is fast_gicp's estimate, not surveyed truth, and roll is weakly constrained in this
// scene: at 0.25 m voxels, k = 20, 1 m pairs, our GICP and PCL's both converge 0.47–0.51° from it
// (mostly roll) while agreeing with each other to 0.04°; varying k or the pair distance moves that
// between 0.18° and 0.51°. So GICP is held to fast_gicp's own test bound (0.05 m / 1°) plus
// agreement with PCL's GICP; VGICP (0.16° here) to the 0.1 m / 0.5° asked for.

namespace {

const PreparedCloudConstPtr& real_pair_cloud(bool target, const RegistrationConfig& config) {
  // One preparation per role for all tests (covariances/voxels at the default parameters).
  static const PreparedCloudConstPtr t = prepare_cloud(voxel_downsample(hdl32_target(), 0.25), config);
  static const PreparedCloudConstPtr s = prepare_cloud(voxel_downsample(hdl32_source(), 0.25), config);
  return target ? t : s;
}

RegistrationResult align_real_pair(RegistrationMethod method, Bounds bounds) {
  const auto config = config_for(method);
  const auto r = make_registration(config)->align(*real_pair_cloud(true, config), *real_pair_cloud(false, config),
                                                  Eigen::Isometry3d::Identity());
  const auto expected = hdl32_relative();
  const double te = translation_error(r.transform, expected), re = rotation_error_deg(r.transform, expected);
  std::printf("  %-8s real pair: error %.4f m %.3f deg, %d iterations, fitness %.4f, %zu pairs\n",
              name_of(method).c_str(), te, re, r.iterations, r.fitness, r.correspondences);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(te, bounds.trans);
  EXPECT_LT(re, bounds.rot);
  return r;
}

}  // namespace

TEST(Registration, GicpAlignsTheRealPair) { align_real_pair(RegistrationMethod::kGicp, {0.05, 1.0}); }
TEST(Registration, VgicpAlignsTheRealPair) { align_real_pair(RegistrationMethod::kVgicp, {0.05, 0.5}); }
TEST(Registration, PclGicpAlignsTheRealPair) { align_real_pair(RegistrationMethod::kPclGicp, {0.05, 1.0}); }

TEST(Registration, GicpAgreesWithPclGicpOnTheRealPair) {
  const auto ours = align_real_pair(RegistrationMethod::kGicp, {0.05, 1.0});
  const auto pcl = align_real_pair(RegistrationMethod::kPclGicp, {0.05, 1.0});
  EXPECT_LT(translation_error(ours.transform, pcl.transform), 0.005);
  // Roll is flat here: runs to convergence along different paths end up to ~0.05° apart.
  EXPECT_LT(rotation_error_deg(ours.transform, pcl.transform), 0.1);
  EXPECT_LE(ours.fitness, pcl.fitness * 1.02);
}

TEST(Registration, ReassociationCyclesDoNotRunToMaxIterations) {
  // These settings made plain Gauss-Newton alternate between two sets of pairs (cost 29705 <->
  // 29892, updates stuck at 6e-4) for all 64 iterations; backtracking ends it.
  auto config = config_for(RegistrationMethod::kGicp);
  config.max_correspondence_distance = 5.0;
  config.num_neighbors = 10;
  const auto target = prepare_cloud(voxel_downsample(hdl32_target(), 0.2), config);
  const auto source = prepare_cloud(voxel_downsample(hdl32_source(), 0.2), config);
  const auto r = make_registration(config)->align(*target, *source, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, 20);
  EXPECT_LT(translation_error(r.transform, hdl32_relative()), 0.05);
}

// --- Degenerate input ------------------------------------------------------------------------------

namespace {

PointCloudPtr cloud_of(std::vector<Eigen::Vector3f> points) {
  auto cloud = std::make_shared<PointCloud>();
  cloud->points = std::move(points);
  return cloud;
}

void expect_failed_cleanly(const RegistrationResult& r, const Eigen::Isometry3d& guess, const std::string& what) {
  EXPECT_FALSE(r.converged) << what;
  EXPECT_TRUE(r.transform.isApprox(guess)) << what;
  EXPECT_TRUE(all_finite(r)) << what;
  EXPECT_FALSE(std::isfinite(r.fitness) && r.fitness < 1.0) << what;
}

}  // namespace

TEST(Registration, DegenerateInputFailsCleanlyForEveryMethod) {
  Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
  guess.translation() = Eigen::Vector3d(0.3, -0.2, 0.1);
  const auto real = voxel_downsample(hdl32_target(), 0.5);
  const std::vector<std::pair<std::string, std::pair<PointCloudPtr, PointCloudPtr>>> cases{
      {"both empty", {cloud_of({}), cloud_of({})}},
      {"empty target", {cloud_of({}), real}},
      {"empty source", {real, cloud_of({})}},
      {"null clouds", {nullptr, nullptr}},
      {"five points", {cloud_of({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}}), real}},
      {"identical points", {cloud_of(std::vector<Eigen::Vector3f>(300, Eigen::Vector3f(2, 1, 0))),
                            cloud_of(std::vector<Eigen::Vector3f>(300, Eigen::Vector3f(2.1f, 1, 0)))}},
  };
  for (const auto method : all_methods()) {
    const auto config = config_for(method);
    const auto registration = make_registration(config);
    for (const auto& [what, clouds] : cases) {
      const auto target = prepare_cloud(clouds.first, config);
      const auto source = prepare_cloud(clouds.second, config);
      expect_failed_cleanly(registration->align(*target, *source, guess), guess, name_of(method) + ": " + what);
    }
  }
}

TEST(Registration, PointsOnALineDoNotProduceNaN) {
  // Rotation about the line and translation along it are unobserved.
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 400; ++i) line.emplace_back(0.05f * static_cast<float>(i), 1.f, 0.5f);
  for (const auto method : all_methods()) {
    const auto config = config_for(method);
    const auto target = prepare_cloud(cloud_of(line), config);
    const auto source = prepare_cloud(transformed(*cloud_of(line), random_transform(3, 0.02, 0.1), 0.0, 1), config);
    const auto r = make_registration(config)->align(*target, *source, Eigen::Isometry3d::Identity());
    EXPECT_TRUE(all_finite(r)) << name_of(method);
    if (!r.converged) {
      EXPECT_TRUE(r.transform.isApprox(Eigen::Isometry3d::Identity())) << name_of(method);
    }
  }
}

TEST(Registration, GuessFiftyMetresOffIsNotReportedAsAGoodMatch) {
  const auto c = known_case(1);
  for (const auto method : all_methods()) {
    const auto config = config_for(method);
    const auto target = prepare_cloud(known_target(), config);
    const auto source = prepare_cloud(c.source, config);
    const auto registration = make_registration(config);
    const auto good = registration->align(*target, *source, Eigen::Isometry3d::Identity());
    for (const Eigen::Vector3d& offset : {Eigen::Vector3d(50, 0, 0), Eigen::Vector3d(0, 0, 50),
                                         Eigen::Vector3d(-35, 35, 2), Eigen::Vector3d(8, 0, 0)}) {
      Eigen::Isometry3d guess = c.truth;
      guess.pretranslate(offset);
      const auto r = registration->align(*target, *source, guess);
      std::printf("  %-8s guess %+.0f %+.0f %+.0f m off: converged %d, error %.2f m, fitness %.3f (good %.4f), %zu/%zu pairs\n",
                  name_of(method).c_str(), offset.x(), offset.y(), offset.z(), r.converged,
                  translation_error(r.transform, c.truth), r.fitness, good.fitness, r.correspondences, source->size());
      EXPECT_TRUE(all_finite(r)) << name_of(method);
      const bool flagged = !r.converged || r.fitness > 5.0 * good.fitness ||
                           r.correspondences < source->size() / 2;
      const bool recovered = translation_error(r.transform, c.truth) < 0.05;
      EXPECT_TRUE(flagged || recovered) << name_of(method) << " offset " << offset.transpose();
    }
  }
}

// --- Fitness, information, threads -------------------------------------------------------------------

TEST(Registration, FitnessOfAPerfectAlignmentIsTheNoiseLevel) {
  const double sigma = 0.01;
  const auto source_cloud = transformed(*known_target(), Eigen::Isometry3d::Identity(), sigma, 5);
  for (const auto method : our_methods()) {
    const auto config = config_for(method);
    const auto r = make_registration(config)->align(*prepare_cloud(known_target(), config),
                                                    *prepare_cloud(source_cloud, config), Eigen::Isometry3d::Identity());
    // Each pair is a point and its own noisy copy: E|n|² = 3σ².
    EXPECT_NEAR(r.fitness, 3 * sigma * sigma, 0.5 * 3 * sigma * sigma) << name_of(method);
    EXPECT_GT(r.correspondences, known_target()->size() * 99 / 100) << name_of(method);
  }
}

TEST(Registration, InformationIsSymmetricPositiveDefinite) {
  for (const auto method : all_methods()) {
    const auto config = config_for(method);
    const auto r = make_registration(config)->align(*real_pair_cloud(true, config), *real_pair_cloud(false, config),
                                                    Eigen::Isometry3d::Identity());
    const Matrix6d& I = r.information;
    ASSERT_TRUE(I.allFinite()) << name_of(method);
    EXPECT_EQ(I, I.transpose()) << name_of(method);
    const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(I);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-9 * eig.eigenvalues().maxCoeff()) << name_of(method);  // well observed scene
  }
}

TEST(Registration, InformationIsInTheSourceFrame) {
  // Expressing the same problem with both clouds moved rigidly leaves the right-perturbation
  // (source-frame) information unchanged when only the target frame moves.
  const auto config = config_for(RegistrationMethod::kGicp);
  const auto c = known_case(3);
  const auto source = prepare_cloud(c.source, config);
  Eigen::Isometry3d M = random_transform(9, 0.5, 5.0);
  const auto moved_target = prepare_cloud(transformed(*known_target(), M, 0.0, 1), config);
  const auto a = make_registration(config)->align(*prepare_cloud(known_target(), config), *source, Eigen::Isometry3d::Identity());
  const auto b = make_registration(config)->align(*moved_target, *source, M);
  EXPECT_LT(translation_error(M * a.transform, b.transform), 1e-3);
  EXPECT_LT((a.information - b.information).norm(), 1e-3 * a.information.norm());
}

TEST(Registration, ThreadCountDoesNotChangeTheResult) {
  const auto c = known_case(4);
  for (const auto method : our_methods()) {
    std::vector<RegistrationResult> results;
    for (int threads : {1, 2, 4}) {
      auto config = config_for(method);
      config.threads = threads;
      results.push_back(make_registration(config)->align(*prepare_cloud(known_target(), config),
                                                         *prepare_cloud(c.source, config), Eigen::Isometry3d::Identity()));
    }
    for (const auto& r : results) {
      EXPECT_LT((r.transform.matrix() - results.front().transform.matrix()).cwiseAbs().maxCoeff(), 1e-6) << name_of(method);
      EXPECT_NEAR(r.fitness, results.front().fitness, 1e-9) << name_of(method);
      EXPECT_EQ(r.iterations, results.front().iterations) << name_of(method);
    }
  }
}

TEST(Registration, OneRegistrationServesManyThreadsOnSharedLazyClouds) {
  for (const auto method : our_methods()) {
    const auto config = config_for(method);
    // Not prepared up front: the threads race to build trees, covariances and voxels.
    const auto target = std::make_shared<const PreparedCloud>(known_target(), config);
    const auto source = std::make_shared<const PreparedCloud>(known_case(2).source, config);
    const auto registration = make_registration(config);
    std::vector<RegistrationResult> results(4);
    std::vector<std::thread> threads;
    for (auto& r : results)
      threads.emplace_back([&] { r = registration->align(*target, *source, Eigen::Isometry3d::Identity()); });
    for (auto& t : threads) t.join();
    for (const auto& r : results) {
      EXPECT_TRUE(r.converged) << name_of(method);
      EXPECT_EQ(r.transform.matrix(), results.front().transform.matrix()) << name_of(method);
    }
  }
}

// A deskew moves each neighbourhood as one block: the covariances turned with it are those estimated again on the
// moved cloud (here all points turned and shifted alike, so exactly), and the moved cloud aligns as well.
TEST(PreparedCloud, MovedCloudKeepsItsTurnedCovariances) {
  const RegistrationConfig config = config_for(RegistrationMethod::kGicp);
  const PointCloudConstPtr cloud = voxel_downsample(hdl32_source(), 0.3);
  const auto before = prepare_cloud(cloud, config);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).toRotationMatrix();
  T.translation() << 1.0, -0.5, 0.1;
  auto moved = std::make_shared<PointCloud>(*cloud);
  for (auto& p : moved->points) p = (T * p.cast<double>()).cast<float>();
  const std::vector<Eigen::Matrix3d> rotations(cloud->size(), T.linear());
  const auto turned = prepare_moved(*before, moved, rotations, config);
  const auto fresh = prepare_cloud(moved, config);
  ASSERT_EQ(turned->size(), fresh->size());
  for (std::size_t i = 0; i < fresh->size(); i += 7)
    EXPECT_LT((turned->covariances()[i] - fresh->covariances()[i]).norm(), 1e-4 * (1 + fresh->covariances()[i].norm())) << i;  // float points
  EXPECT_EQ(turned->kdtree().size(), moved->size());
  EXPECT_THROW(prepare_moved(*before, moved, {}, config), std::invalid_argument);
}
