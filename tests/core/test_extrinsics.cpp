// The extrinsics file (issue 15): T_lidar_imu from a translation and a quaternion, roll-pitch-yaw or a 4x4
// matrix, each a known transform; a wrong key, a non-unit quaternion or a non-rigid matrix an error naming them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "core/io/extrinsics.hpp"
#include "core/io/io_error.hpp"
#include "temp_dir.hpp"

using namespace artslam;
using artslam::test::error_of;
using artslam::test::TempDir;
using ::testing::HasSubstr;

namespace {

Eigen::Isometry3d from(const TempDir& dir, const std::string& text) {
  std::ofstream(dir / "x.yaml") << text;
  return read_extrinsics_yaml(dir / "x.yaml");
}

}  // namespace

TEST(Extrinsics, EachFormGivesTheTransformItWrites) {
  TempDir dir;
  const Eigen::Vector3d x(1, 0, 0);
  // A quarter turn about z, then 0.5 m along x: the IMU's x axis is the LiDAR's y axis.
  const auto q = from(dir, "T_lidar_imu:\n  translation: [0.5, 0, 0]\n  rotation: [0, 0, 0.7071067811865476, 0.7071067811865476]\n");
  EXPECT_TRUE((q * x).isApprox(Eigen::Vector3d(0.5, 1, 0), 1e-12));
  const auto r = from(dir, "T_lidar_imu:\n  translation: [0.5, 0, 0]\n  rpy_deg: [0, 0, 90]\n");
  EXPECT_TRUE(r.isApprox(q, 1e-12));
  const auto m = from(dir, "T_lidar_imu:\n  matrix: [0, -1, 0, 0.5,  1, 0, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]\n");
  EXPECT_TRUE(m.isApprox(q, 1e-12));
  EXPECT_TRUE(from(dir, "T_lidar_imu:\n  translation: [1, 2, 3]\n").linear().isIdentity());
  // Roll then pitch then yaw, R = Rz Ry Rx: a 90° roll takes y to z.
  const auto roll = from(dir, "T_lidar_imu:\n  rpy_deg: [90, 0, 0]\n");
  EXPECT_TRUE((roll.linear() * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
}

TEST(Extrinsics, MistakesAreErrorsNamingTheFileAndKey) {
  TempDir dir;
  const auto err = [&](const std::string& text) { return error_of([&] { from(dir, text); }); };
  EXPECT_THAT(err("lever: 1\n"), HasSubstr("x.yaml: no T_lidar_imu map"));
  EXPECT_THAT(err("T_lidar_imu:\n  translaton: [1, 2, 3]\n"), HasSubstr("T_lidar_imu.translaton: unknown key"));
  EXPECT_THAT(err("T_lidar_imu:\n  translation: [1, 2]\n"), HasSubstr("T_lidar_imu.translation: expected a list of 3"));
  EXPECT_THAT(err("T_lidar_imu:\n  translation: [1, a, 2]\n"), HasSubstr("'a' is not a number"));
  EXPECT_THAT(err("T_lidar_imu:\n  rotation: [0, 0, 1, 1]\n"), HasSubstr("not a unit quaternion"));
  EXPECT_THAT(err("T_lidar_imu:\n  rotation: [0, 0, 0, 1]\n  rpy_deg: [0, 0, 0]\n"), HasSubstr("not both"));
  EXPECT_THAT(err("T_lidar_imu:\n  matrix: [2, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]\n"), HasSubstr("not a rigid transform"));
  EXPECT_THAT(error_of([&] { read_extrinsics_yaml(dir / "none.yaml"); }), HasSubstr("none.yaml: cannot read"));
}
