#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "core/registration/lie.hpp"

using namespace artslam;

namespace {

Vector6d random_twist(std::mt19937& rng, double angle) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vector6d xi;
  xi.head<3>() = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized() * angle;
  xi.tail<3>() = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 5.0;
  return xi;
}

void expect_same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol) {
  EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), tol) << a.matrix() << "\nvs\n" << b.matrix();
}

}  // namespace

TEST(Registration, LieExpLogRoundTripOverAllAngles) {
  std::mt19937 rng(1);
  for (double angle : {0.0, 1e-9, 1e-6, 1e-4, 0.01, 0.5, 1.0, 2.0, 3.0, 3.1}) {
    const Vector6d xi = random_twist(rng, angle);
    const Eigen::Isometry3d T = se3_exp(xi);
    EXPECT_NEAR((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_LT((se3_log(T) - xi).norm(), 1e-9 * (1.0 + xi.norm())) << "angle " << angle;
    expect_same_pose(se3_exp(se3_log(T)), T, 1e-12);
  }
}

TEST(Registration, LieSmallAngleMatchesFirstOrder) {
  const Eigen::Vector3d omega(1e-7, -2e-7, 3e-7);
  const Eigen::Matrix3d R = so3_exp(omega);
  EXPECT_LT((R - (Eigen::Matrix3d::Identity() + skew(omega))).norm(), 1e-13);
  EXPECT_LT((so3_log(R) - omega).norm(), 1e-15);
  EXPECT_EQ(so3_log(Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero());
}

TEST(Registration, LieNearPiKeepsTheAxis) {
  for (double eps : {0.0, 1e-12, 1e-8, 1e-5}) {
    const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(std::numbers::pi - eps, axis).toRotationMatrix();
    const Eigen::Vector3d omega = so3_log(R);
    EXPECT_NEAR(omega.norm(), std::numbers::pi - eps, 1e-7) << eps;
    EXPECT_LT((so3_exp(omega) - R).norm(), 1e-9) << eps;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = Eigen::Vector3d(1.0, -2.0, 3.0);
    expect_same_pose(se3_exp(se3_log(T)), T, 1e-9);
  }
}

TEST(Registration, LieAgreesWithEigenAngleAxis) {
  const Eigen::Vector3d omega(0.2, -0.7, 1.1);
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
  EXPECT_LT((so3_exp(omega) - expected).norm(), 1e-14);
  EXPECT_EQ(skew(Eigen::Vector3d(1, 2, 3)) * Eigen::Vector3d(4, 5, 6), Eigen::Vector3d(1, 2, 3).cross(Eigen::Vector3d(4, 5, 6)));
}

TEST(Registration, LieAdjointMovesPerturbationsAcross) {
  std::mt19937 rng(7);
  const Eigen::Isometry3d T = se3_exp(random_twist(rng, 1.2));
  const Vector6d xi = random_twist(rng, 0.3) * 0.01;
  expect_same_pose(T * se3_exp(xi), se3_exp(se3_adjoint(T) * xi) * T, 1e-12);
}
