#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "core/graph/edge_information.hpp"
#include "core/registration/registration.hpp"
#include "core/registration/result.hpp"
#include "registration_helpers.hpp"

using namespace artslam;
using namespace artslam::test;

namespace {
Matrix6d covariance_of(const Matrix6d& information) { return information.inverse(); }
}  // namespace

TEST(EdgeInformation, ScalesTheCovarianceAndAddsTheFloorInQuadrature) {
  Matrix6d metric = Matrix6d::Zero();
  metric.diagonal() << 1e8, 4e8, 1e8, 1e6, 1e6, 4e6;  // σ 1e-4 / 5e-5 rad, 1e-3 / 5e-4 m
  const Matrix6d c = covariance_of(edge_information(metric, EdgeNoise{9.0, 0.0, 0.0}));
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(c(i, i), 9.0 / metric(i, i), 1e-6 * 9.0 / metric(i, i)) << i;
  const Matrix6d f = covariance_of(edge_information(metric, EdgeNoise{1.0, 1e-3, 0.02}));
  EXPECT_NEAR(f(0, 0), 1e-8 + 1e-6, 1e-12);
  EXPECT_NEAR(f(5, 5), 0.25e-6 + 4e-4, 1e-9);
  EXPECT_NEAR(f(0, 1), 0.0, 1e-15);
}

TEST(EdgeInformation, AnUnobservedDirectionStaysUnobserved) {
  // A corridor: translation along a rotated axis d barely observed; the floor must not make it look measured.
  const Eigen::Vector3d d = Eigen::Vector3d(1, 1, 0).normalized();
  Matrix6d metric = Matrix6d::Identity() * 1e6;
  metric.block<3, 3>(3, 3) = 1e6 * (Eigen::Matrix3d::Identity() - d * d.transpose()) + 1e-2 * d * d.transpose();
  const Matrix6d info = edge_information(metric, EdgeNoise{10.0, 1e-4, 0.005});
  const double along = d.dot(info.block<3, 3>(3, 3) * d);
  const Eigen::Vector3d across = Eigen::Vector3d(1, -1, 0).normalized();
  EXPECT_LT(along, 1e-2);                                             // σ ≥ 10 m along the corridor
  EXPECT_NEAR(across.dot(info.block<3, 3>(3, 3) * across), 1.0 / (1e-5 + 0.005 * 0.005), 1.0);  // floored across
  EXPECT_TRUE(info.isApprox(info.transpose(), 1e-9));
}

TEST(EdgeInformation, DiagonalInformationIsTheInverseVariances) {
  const Matrix6d info = diagonal_information(0.01, 0.1);
  EXPECT_DOUBLE_EQ(info(2, 2), 1e4);
  EXPECT_DOUBLE_EQ(info(3, 3), 100.0);
  EXPECT_DOUBLE_EQ(info(0, 3), 0.0);
}

// Registration's metric information follows the noise of the points: three times the noise, about a ninth of
// the information; a failed registration has none.
TEST(EdgeInformation, MetricInformationFollowsThePointNoise) {
  const auto target = voxel_downsample(hdl32_target(), 0.3);
  RegistrationConfig config;
  config.method = RegistrationMethod::kGicp;
  config.transformation_epsilon = 1e-6;
  const auto reg = make_registration(config);
  const auto prepared_target = prepare_cloud(target, config);
  const Eigen::Isometry3d T = random_transform(3, 0.05, 0.5);
  const auto trace = [&](double sigma) {
    const auto source = transformed(*target, T.inverse(), sigma, 11);
    const auto r = reg->align(*prepared_target, *prepare_cloud(source, config), Eigen::Isometry3d::Identity());
    EXPECT_TRUE(r.converged);
    EXPECT_GT(r.residual_variance, 0.0);
    const auto info = metric_information(r);
    EXPECT_TRUE(info.has_value());
    return info ? info->block<3, 3>(3, 3).trace() : 0.0;
  };
  const double low = trace(0.01), high = trace(0.03);
  EXPECT_GT(low / high, 4.0);
  EXPECT_LT(low / high, 20.0);
  EXPECT_FALSE(metric_information(failed_registration(Eigen::Isometry3d::Identity())).has_value());
}
