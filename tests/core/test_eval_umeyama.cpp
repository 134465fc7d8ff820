#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "core/eval/umeyama.hpp"

using namespace artslam;

namespace {
Eigen::Matrix3Xd random_points(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  Eigen::Matrix3Xd p(3, n);
  for (int i = 0; i < n; ++i) p.col(i) << u(rng), u(rng), u(rng);
  return p;
}

Eigen::Matrix3d known_rotation() {
  return (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(1.9, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}
}  // namespace

TEST(Eval, UmeyamaRecoversKnownRigidMotion) {
  const auto src = random_points(50, 1);
  const Eigen::Matrix3d R = known_rotation();
  const Eigen::Vector3d t(4.0, -2.5, 7.25);
  const Eigen::Matrix3Xd dst = (R * src).colwise() + t;
  const auto T = artslam::umeyama(src, dst, false);
  EXPECT_TRUE(T.rotation.isApprox(R, 1e-12));
  EXPECT_TRUE(T.translation.isApprox(t, 1e-12));
  EXPECT_EQ(T.scale, 1.0);
}

TEST(Eval, UmeyamaRecoversKnownSimilarityUnderNoise) {
  const auto src = random_points(400, 2);
  const Eigen::Matrix3d R = known_rotation();
  const Eigen::Vector3d t(-1.0, 30.0, 0.5);
  const double s = 2.5;
  Eigen::Matrix3Xd dst = (s * R * src).colwise() + t;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (Eigen::Index i = 0; i < dst.cols(); ++i)
    dst.col(i) += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  const auto T = artslam::umeyama(src, dst, true);
  EXPECT_NEAR(T.scale, s, 1e-4);
  EXPECT_LT(Eigen::AngleAxisd(T.rotation.transpose() * R).angle(), 1e-4);
  EXPECT_LT((T.translation - t).norm(), 5e-3);
  // Agrees with Eigen's own implementation of the same paper.
  const Eigen::Matrix4d eigen = Eigen::umeyama(src, dst, true);
  EXPECT_NEAR((eigen.topLeftCorner<3, 3>().norm() / std::sqrt(3.0)), T.scale, 1e-9);
  EXPECT_TRUE((eigen.topRightCorner<3, 1>().isApprox(T.translation, 1e-9)));
}

TEST(Eval, UmeyamaReturnsARotationForMirroredPoints) {
  // The best orthogonal map onto a mirror image is the reflection; Umeyama's correction must refuse it.
  const auto src = random_points(30, 4);
  Eigen::Matrix3Xd dst = src;
  dst.row(2) *= -1;
  const auto T = artslam::umeyama(src, dst, false);
  EXPECT_NEAR(T.rotation.determinant(), 1.0, 1e-12);
  EXPECT_TRUE((T.rotation * T.rotation.transpose()).isIdentity(1e-12));
}

TEST(Eval, UmeyamaRejectsDegenerateInput) {
  EXPECT_THROW(artslam::umeyama(Eigen::Matrix3Xd::Zero(3, 1), Eigen::Matrix3Xd::Zero(3, 1), false),
               std::invalid_argument);
  EXPECT_THROW(artslam::umeyama(Eigen::Matrix3Xd::Zero(3, 2), Eigen::Matrix3Xd::Zero(3, 3), false),
               std::invalid_argument);
  EXPECT_THROW(artslam::umeyama(Eigen::Matrix3Xd::Ones(3, 5), random_points(5, 5), true),
               std::invalid_argument);
}
