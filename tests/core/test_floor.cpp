#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "core/floor/floor_detector.hpp"
#include "core/floor/plane_fit.hpp"
#include "core/floor/ransac.hpp"

using namespace artslam;

namespace {

constexpr double kDeg = M_PI / 180.0;

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

// A scene in the sensor frame, generated with a fixed seed.
struct Scene {
  std::mt19937_64 rng{42};
  PointCloud cloud;

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  double gauss(double sigma) { return std::normal_distribution<double>(0.0, sigma)(rng); }
  void add(const Eigen::Vector3d& p) {
    cloud.points.push_back(p.cast<float>());
    cloud.intensity.push_back(0.3f);
  }
  // Ground n·p + d = 0 seen around the sensor, denser near it as a spinning LiDAR sees it:
  // radius r = r0 + (r1 - r0)·u^power.
  void ground(int n, const Eigen::Vector3d& normal, double d, double r1 = 25.0, double power = 1.0,
              double noise = 0.02, double bump = 0.0, double bump_wavelength = 6.0) {
    const Eigen::Vector3d nn = normal.normalized();
    for (int i = 0; i < n; ++i) {
      const double r = 1.5 + (r1 - 1.5) * std::pow(uniform(0, 1), power), t = uniform(-M_PI, M_PI);
      const double x = r * std::cos(t), y = r * std::sin(t);
      // Solve nn·(x, y, z) + d = 0 for z, then roughen it.
      double z = -(nn.x() * x + nn.y() * y + d) / nn.z();
      const double k = 2 * M_PI / bump_wavelength;
      z += bump * std::sin(k * x) * std::sin(k * y) + gauss(noise);
      add({x, y, z});
    }
  }
  // A vertical wall segment from a to b (xy), between heights z0 and z1.
  void wall(int n, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double z0, double z1) {
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d xy = a + uniform(0, 1) * (b - a);
      add({xy.x() + gauss(0.02), xy.y() + gauss(0.02), uniform(z0, z1)});
    }
  }
  // The faces of an axis-aligned box (a parked car, a crate).
  void box(int n, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d p(uniform(lo.x(), hi.x()), uniform(lo.y(), hi.y()), uniform(lo.z(), hi.z()));
      const int face = static_cast<int>(uniform(0, 5));  // top and four sides
      if (face == 0) p.z() = hi.z();
      if (face == 1) p.x() = lo.x();
      if (face == 2) p.x() = hi.x();
      if (face == 3) p.y() = lo.y();
      if (face == 4) p.y() = hi.y();
      add(p);
    }
  }
  void noise(int n) {
    for (int i = 0; i < n; ++i) add({uniform(-20, 20), uniform(-20, 20), uniform(-3.0, 2.0)});
  }
};

// The plane 'normal' (any length) through (0, 0, -height): unit normal up and d.
Eigen::Vector4d plane_through(const Eigen::Vector3d& normal, double height) {
  const Eigen::Vector3d n = normal.normalized();
  return {n.x(), n.y(), n.z(), n.z() * height};
}

void expect_plane(const std::optional<FloorCoeffs>& found, const Eigen::Vector4d& truth, double max_deg,
                  double max_d) {
  ASSERT_TRUE(found.has_value());
  const Eigen::Vector4d c = found->coeffs;
  EXPECT_NEAR(c.head<3>().norm(), 1.0, 1e-9);
  EXPECT_GT(c.z(), 0.0);
  EXPECT_LT(angle_deg(c.head<3>(), truth.head<3>()), max_deg) << c.transpose();
  EXPECT_NEAR(c.w(), truth.w(), max_d) << c.transpose();
}

}  // namespace

TEST(Floor, FindsATiltedPlaneAmongThirtyPercentOutliers) {
  Scene s;
  // z = -1.73 tilted 1° (about an axis between x and y), 7000 ground points and 3000 outliers.
  const Eigen::Vector3d normal = Eigen::AngleAxisd(1.0 * kDeg, Eigen::Vector3d(1, 1, 0).normalized()) * Eigen::Vector3d::UnitZ();
  const Eigen::Vector4d truth = plane_through(normal, 1.73);
  s.ground(7000, normal, truth.w());
  s.wall(900, {8, -10}, {8, 10}, -1.7, 3.0);     // a building front
  s.wall(600, {-15, -6}, {5, -6}, -1.7, 2.0);    // a wall along the road
  s.box(700, {3, 2, -1.73}, {7.5, 3.8, -0.3});   // a parked car
  s.box(300, {-6, 3, -1.73}, {-5, 4, -1.2});     // a crate
  s.noise(500);
  FloorConfig config;
  FloorStats stats;
  const auto floor = detect_floor(s.cloud, config, 12.5, 77, &stats);
  expect_plane(floor, truth, 0.5, 0.02);
  EXPECT_EQ(floor->stamp, 12.5);
  EXPECT_EQ(floor->scan_seq, 77u);
  EXPECT_FALSE(stats.rough_terrain);
  EXPECT_EQ(stats.points_in, 10000u);
  EXPECT_LT(stats.after_clip, stats.points_in);
  EXPECT_LT(stats.after_normal_filter, stats.after_clip);  // walls and car sides went
  EXPECT_GE(stats.inliers, 6000u);
  EXPECT_NEAR(stats.tilt_deg, 1.0, 0.2);
}

TEST(Floor, FindsTheSixPercentRampAsATiltedPlane) {
  Scene s;
  const Eigen::Vector3d normal(-0.06, 0.0, 1.0);  // climbing 6 % along +x (3.43°)
  const Eigen::Vector4d truth = plane_through(normal, 1.73);
  s.ground(6000, normal, truth.w());
  s.wall(800, {-20, 7}, {20, 7}, -3.0, 3.0);
  s.box(500, {5, -4, -1.5}, {9, -2.2, 0.0});
  s.noise(400);
  FloorConfig config;
  FloorStats stats;
  expect_plane(detect_floor(s.cloud, config, 0, 0, &stats), truth, 0.5, 0.02);
  EXPECT_NEAR(stats.tilt_deg, std::atan(0.06) / kDeg, 0.3);
  // A floor steeper than the allowed tilt is no floor (RANSAC and the fallback both refuse it).
  config.max_floor_tilt_deg = 3.0;
  EXPECT_FALSE(detect_floor(s.cloud, config, 0, 0).has_value());
}

TEST(Floor, UndoesTheSensorTiltAndAnswersInTheSensorFrame) {
  Scene s;
  // Level ground 1.73 m below a sensor pitched by 6° on its mount: p_sensor = R_y(tilt)ᵀ p_level.
  s.ground(6000, Eigen::Vector3d::UnitZ(), 1.73);
  s.wall(800, {10, -10}, {10, 10}, -1.73, 3.0);
  const double tilt = 6.0;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(tilt * kDeg, Eigen::Vector3d::UnitY()).matrix();
  for (auto& p : s.cloud.points) p = (R.transpose() * p.cast<double>()).cast<float>();
  FloorConfig config;
  config.tilt_deg = tilt;
  FloorStats stats;
  const auto floor = detect_floor(s.cloud, config, 0, 0, &stats);
  expect_plane(floor, Eigen::Vector4d((R.transpose() * Eigen::Vector3d::UnitZ()).x(), 0,
                                      (R.transpose() * Eigen::Vector3d::UnitZ()).z(), 1.73),
               0.3, 0.02);
  EXPECT_LT(stats.tilt_deg, 0.3);  // level once the tilt is undone
  // Without the tilt the ground leaves the height slab away from the sensor: fewer candidates.
  FloorStats untilted;
  config.tilt_deg = 0.0;
  detect_floor(s.cloud, config, 0, 0, &untilted);
  EXPECT_LT(untilted.after_clip, stats.after_clip * 9 / 10);
}

TEST(Floor, OnlyWallsGiveNoFloor) {
  Scene s;
  s.wall(2000, {4, -12}, {4, 12}, -3.5, 3.0);
  s.wall(2000, {-12, -3}, {12, -3}, -3.5, 3.0);
  s.wall(1500, {-6, -12}, {-6, 12}, -3.5, 3.0);
  s.box(800, {-3, 5, -3.0}, {3, 7, 2.0});  // vertical faces and a roof far above the expected ground
  FloorConfig config;
  FloorStats stats;
  EXPECT_FALSE(detect_floor(s.cloud, config, 0, 0, &stats).has_value());
  EXPECT_GT(stats.after_clip, 1000u);  // there were points at ground height: the walls' feet
}

TEST(Floor, RoughTerrainFallsBackToALeastSquaresPlane) {
  Scene s;
  // Hummocky ground (±0.4 m over 6 m) on a 2° slope: no plane holds min_points within 0.1 m, but the
  // dense ground around the vehicle gives its mean plane (the hummocks are point-symmetric about the
  // sensor, so they do not bias the least-squares fit).
  const Eigen::Vector3d normal = Eigen::AngleAxisd(2.0 * kDeg, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ();
  const Eigen::Vector4d truth = plane_through(normal, 1.73);
  s.ground(10000, normal, truth.w(), 20.0, 2.0, 0.02, 0.4, 6.0);
  FloorConfig config;
  config.min_points = 3500;          // the best plane holds ~2700 points,
  config.rough_terrain_radius = 8.0;  // ~4400 lie within 8 m
  FloorStats stats;
  const auto floor = detect_floor(s.cloud, config, 0, 0, &stats);
  EXPECT_TRUE(stats.rough_terrain) << stats.after_clip << " " << stats.after_normal_filter << " " << stats.inliers;
  EXPECT_LT(stats.inliers, 10000u);
  expect_plane(floor, truth, 1.0, 0.05);
  // The same ground, flat: RANSAC finds it and the fallback is not used.
  Scene flat;
  flat.ground(10000, normal, truth.w(), 20.0, 2.0);
  const auto plain = detect_floor(flat.cloud, config, 0, 0, &stats);
  EXPECT_FALSE(stats.rough_terrain);
  expect_plane(plain, truth, 0.5, 0.02);
}

TEST(Floor, TooFewPointsOrDisabledGiveNoFloor) {
  Scene s;
  s.ground(400, Eigen::Vector3d::UnitZ(), 1.73);
  FloorConfig config;  // min_points 512
  EXPECT_FALSE(detect_floor(s.cloud, config, 0, 0).has_value());
  config.min_points = 200;
  EXPECT_TRUE(detect_floor(s.cloud, config, 0, 0).has_value());
  config.enabled = false;
  EXPECT_FALSE(detect_floor(s.cloud, config, 0, 0).has_value());
}

TEST(Floor, SameScanSameCoefficients) {
  Scene s;
  s.ground(5000, Eigen::Vector3d(0.01, -0.02, 1), 1.6);
  s.noise(2000);
  FloorConfig config;
  const auto a = detect_floor(s.cloud, config, 0, 0), b = detect_floor(s.cloud, config, 0, 0);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->coeffs, b->coeffs);  // bit for bit: fixed RANSAC seed, order-independent normals
}

TEST(Floor, PlaneFitsRecoverExactPlanes) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = -5; i <= 5; ++i)
    for (int j = -5; j <= 5; ++j) pts.emplace_back(i, j, 0.1f * i - 0.05f * j - 2.f);  // z = 0.1x - 0.05y - 2
  const Eigen::Vector3d n = Eigen::Vector3d(-0.1, 0.05, 1).normalized();
  for (const auto& fit : {fit_plane(pts), fit_height_plane(pts)}) {
    ASSERT_TRUE(fit);
    EXPECT_LT(angle_deg(fit->normal, n), 1e-4);
    EXPECT_NEAR(fit->d, 2.0 * n.z(), 1e-5);
  }
  // Collinear points define no plane.
  std::vector<Eigen::Vector3f> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  EXPECT_FALSE(fit_plane(line));
  EXPECT_FALSE(fit_height_plane(line));
  // RANSAC on the plane plus gross outliers finds every plane point as an inlier.
  auto noisy = pts;
  for (int i = 0; i < 60; ++i) noisy.emplace_back(0.3f * i - 9, 0.7f * i - 20, 5.f + 0.1f * i);
  RansacParams params;
  const auto r = ransac_plane(noisy, params);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->inliers, pts.size());
  EXPECT_LT(angle_deg(r->plane.normal, n), 1e-3);
}
