// Several drives through one town (issue 17): the town is the town seed's, the route and the scene changes the
// drive's, and every drive's truth is in the town's one ENU frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/io/dataset.hpp"
#include "core/registration/kdtree.hpp"
#include "core/temp_dir.hpp"
#include "tools/sim/lidar_model.hpp"
#include "tools/sim/simulate.hpp"

using namespace artslam;
using namespace artslam::sim;
using artslam::test::TempDir;

namespace {

SimConfig town_drive(int variant, std::uint64_t scene_seed = 0) {
  SimConfig c;
  c.town_seed = 21;
  c.town_block_m = 40.0;
  c.route_variant = variant;
  c.scene_seed = scene_seed;
  c.seed = 100 + static_cast<std::uint64_t>(variant);  // the drive's own noise
  c.frames = 200;
  c.length_m = 200.0;
  return c;
}

bool is_car_part(const Box& b) { return b.material == Material::kCarPaint || b.material == Material::kGlass; }

std::vector<Box> static_boxes(const World& w) {
  std::vector<Box> out;
  for (const Box& b : w.boxes())
    if (!is_car_part(b)) out.push_back(b);
  return out;
}

bool same_box(const Box& a, const Box& b) {
  return a.center == b.center && a.half_size == b.half_size && a.yaw == b.yaw && a.z_min == b.z_min &&
         a.z_max == b.z_max && a.material == b.material;
}

}  // namespace

TEST(SharedTown, RoutesDifferTheTownDoesNot) {
  const DrivePlan a = plan_drive(town_drive(0)), b = plan_drive(town_drive(5)), c = plan_drive(town_drive(3));
  ASSERT_EQ(a.town.world->boxes().size(), b.town.world->boxes().size());
  ASSERT_EQ(a.town.world->cylinders().size(), c.town.world->cylinders().size());
  for (std::size_t i = 0; i < a.town.world->boxes().size(); ++i)
    ASSERT_TRUE(same_box(a.town.world->boxes()[i], b.town.world->boxes()[i])) << i;
  EXPECT_EQ(a.town.world->terrain().height(30.0, -20.0), c.town.world->terrain().height(30.0, -20.0));
  // Different starts or directions: the first poses are apart, or head apart.
  for (const DrivePlan* other : {&b, &c}) {
    const Eigen::Isometry3d rel = a.poses[0].inverse() * other->poses[0];
    const double turn = std::abs(std::atan2(rel.linear()(1, 0), rel.linear()(0, 0)));
    EXPECT_TRUE(rel.translation().norm() > 20.0 || turn > M_PI / 4) << rel.translation().norm() << " m, " << turn;
  }
  // A drive of the legacy kind keeps its town (the route and the town are one seed).
  SimConfig legacy;
  legacy.frames = 50;
  EXPECT_EQ(plan_drive(legacy).poses[0].translation().head<2>().norm() < 5.0, true);
  SimConfig bad = town_drive(0);
  bad.scenario = Scenario::kHills;
  EXPECT_THROW(plan_drive(bad), std::invalid_argument);
  bad = town_drive(8);
  EXPECT_THROW(plan_drive(bad), std::invalid_argument);
}

TEST(SharedTown, SceneChangesMoveCarsAndAddObjectsButNotBuildings) {
  const DrivePlan a = plan_drive(town_drive(0)), changed = plan_drive(town_drive(0, 99));
  const auto fixed_a = static_boxes(*a.town.world), fixed_b = static_boxes(*changed.town.world);
  // Every building, curb and wall is still there; the new objects are the only additions.
  std::size_t kept = 0;
  for (const Box& x : fixed_a)
    kept += std::any_of(fixed_b.begin(), fixed_b.end(), [&](const Box& y) { return same_box(x, y); });
  EXPECT_EQ(kept, fixed_a.size());
  EXPECT_GT(fixed_b.size(), fixed_a.size());  // new skips
  std::size_t cars_a = 0, cars_b = 0, unmoved = 0;
  for (const Box& x : a.town.world->boxes()) {
    if (x.material != Material::kCarPaint) continue;
    ++cars_a;
    for (const Box& y : changed.town.world->boxes())
      if (same_box(x, y)) ++unmoved;
  }
  for (const Box& y : changed.town.world->boxes()) cars_b += y.material == Material::kCarPaint;
  ASSERT_GT(cars_a, 20u);
  // About 60 % stay, 20 % go, 20 % move (the new vans add car paint, so count the unmoved ones).
  EXPECT_GT(unmoved, cars_a / 2);
  EXPECT_LT(unmoved, cars_a * 3 / 4);
  EXPECT_GT(cars_b, 0u);
  // The same scene seed gives the same changes.
  const DrivePlan again = plan_drive(town_drive(0, 99));
  ASSERT_EQ(again.town.world->boxes().size(), changed.town.world->boxes().size());
}

TEST(SharedTown, TruthOfDifferentDrivesIsOneFrame) {
  // Where two drives pass the same place, their scans moved by their truths lie on each other.
  const SimConfig ca = town_drive(0), cb = town_drive(5);
  const DrivePlan a = plan_drive(ca), b = plan_drive(cb);
  std::size_t best_i = 0, best_j = 0;
  double best = 1e9;
  for (std::size_t i = 0; i < a.poses.size(); i += 2)
    for (std::size_t j = 0; j < b.poses.size(); j += 2) {
      const double d = (a.poses[i].translation() - b.poses[j].translation()).norm();
      if (d < best) best = d, best_i = i, best_j = j;
    }
  ASSERT_LT(best, 4.0);  // the routes share a street
  const LidarSpec spec = lidar_spec(ca.lidar, ca.max_range);
  const auto scan_at = [&](const DrivePlan& plan, const SimConfig& config, std::size_t i) {
    return scan(*plan.town.world, spec, config, [&](int) { return plan.poses[i]; }, plan.poses[i], config.seed * 7 + i);
  };
  const auto target = scan_at(a, ca, best_i), source = scan_at(b, cb, best_j);
  const KdTree tree(target->points);
  const Eigen::Isometry3d T = a.poses[best_i].inverse() * b.poses[best_j];
  std::vector<double> dist;
  for (std::size_t k = 0; k < source->size(); k += 5) {
    if (source->points[k].z() < -1.0) continue;  // structures, not the ground rings
    const Eigen::Vector3f p = (T * source->points[k].cast<double>()).cast<float>();
    if (p.norm() > 30) continue;
    std::uint32_t index = 0;
    float sq = 0.f;
    dist.push_back(tree.nearest(p, 1.0f, index, sq) ? std::sqrt(static_cast<double>(sq)) : 1.0);
  }
  ASSERT_GT(dist.size(), 1000u);
  std::nth_element(dist.begin(), dist.begin() + static_cast<long>(dist.size() / 2), dist.end());
  EXPECT_LT(dist[dist.size() / 2], 0.08);
}

TEST(SharedTown, ADriveWithoutGpsHasNoFixButKeepsItsAttitude) {
  TempDir dir;
  SimConfig c = town_drive(3);
  c.frames = 5;
  c.length_m = 4.0;
  c.gps = false;
  simulate_drive(c, dir.path());
  const Dataset d = open_dataset(dir.path());
  ASSERT_EQ(d.gps.size(), 5u);
  for (const GpsFix& f : d.gps) EXPECT_EQ(f.status, GpsStatus::kNoFix);
  for (const ImuSample& s : d.imu) EXPECT_TRUE(s.orientation.has_value());
}
