// Floor-plane edges in the pose graph and the back end's slope segments (paper §II-F).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/graph/pose_graph.hpp"
#include "core/pipeline/backend.hpp"
#include "core/util/geometry.hpp"

using namespace artslam;

namespace {

constexpr double kHeight = 1.73;  // sensor over the ground

Eigen::Isometry3d pose_x_z_pitch(double x, double z, double pitch) {  // pitch > 0: nose up
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
  p.translation() << x, 0, z;
  return p;
}

double pitch_of(const Eigen::Isometry3d& p) { return std::asin(std::clamp(p.linear()(2, 0), -1.0, 1.0)); }

Matrix6d odometry_information() {  // the back end's: 0.005 rad, 0.05 m
  Matrix6d info = Matrix6d::Zero();
  info.diagonal() << 4e4, 4e4, 4e4, 400, 400, 400;
  return info;
}

// The ground under every node, in its own frame: level, kHeight below (the vehicle sits on its road).
const Eigen::Vector4d kLevelFloor(0, 0, 1, kHeight);

// n nodes 5 m apart along flat ground, and odometry whose every step pitches up by `bias` too much.
struct TiltedChain {
  std::vector<Eigen::Isometry3d> truth, odometry, steps;
};
TiltedChain tilted_chain(int n, double bias) {
  TiltedChain c;
  const Eigen::Isometry3d step = pose_x_z_pitch(5.0, 0, 0), biased = step * pose_x_z_pitch(0, 0, bias);
  c.truth = {Eigen::Isometry3d::Identity()};
  c.odometry = c.truth;
  for (int i = 1; i < n; ++i) {
    c.truth.push_back(c.truth.back() * step);
    c.odometry.push_back(c.odometry.back() * biased);
    c.steps.push_back(biased);
  }
  return c;
}

}  // namespace

TEST(FloorGraph, FloorEdgesLevelATiltedChain) {
  const int n = 40;
  const TiltedChain chain = tilted_chain(n, 0.1 * M_PI / 180);  // 4° of pitch and ~7 m of height by the end
  PoseGraph graph;
  for (int i = 0; i < n; ++i) graph.add_node(static_cast<std::uint64_t>(i), chain.odometry[static_cast<std::size_t>(i)]);
  graph.set_fixed(0);
  for (int i = 1; i < n; ++i)
    graph.add_relative(static_cast<std::uint64_t>(i - 1), static_cast<std::uint64_t>(i),
                       chain.steps[static_cast<std::size_t>(i - 1)], odometry_information());
  const auto plane = graph.add_plane(Eigen::Vector4d(0, 0, 1, kHeight));  // as the first node sees it
  for (int i = 0; i < n; ++i) graph.add_floor(static_cast<std::uint64_t>(i), plane, kLevelFloor, 0.05, 0.1);
  const double end_before = std::abs(graph.pose(n - 1).translation().z());
  graph.optimize(100);
  double worst_pitch = 0, worst_z = 0;
  for (int i = 0; i < n; ++i) {
    const auto p = graph.pose(static_cast<std::uint64_t>(i));
    worst_pitch = std::max(worst_pitch, std::abs(pitch_of(p)));
    worst_z = std::max(worst_z, std::abs(p.translation().z()));
  }
  // The optimum of these weights, not zero: a floor normal (0.05 rad) weighs 1/100 of an odometry step
  // (0.005 rad), so the bias is undone over ~10 steps and a little of it stays.
  EXPECT_GT(end_before, 5.0);
  EXPECT_LT(worst_pitch, 0.75 * M_PI / 180) << worst_pitch * 180 / M_PI << " deg";  // 4° without
  EXPECT_LT(worst_z, 0.15 * end_before) << worst_z;
  const Eigen::Vector4d found = graph.plane(plane);
  EXPECT_NEAR(found.z(), 1.0, 1e-4);
  EXPECT_NEAR(found.w(), kHeight, 0.05);
}

TEST(FloorGraph, PlaneNodeTakesTheTiltOfTheFloorItsNodesSee) {
  // Nodes held still on a 4° ramp, each seeing its floor level beneath it: the free plane tilts to the ramp.
  PoseGraph graph;
  const double grade = 4 * M_PI / 180;
  for (int i = 0; i < 5; ++i) {
    graph.add_node(static_cast<std::uint64_t>(i), pose_x_z_pitch(5.0 * i * std::cos(grade), 5.0 * i * std::sin(grade), grade));
    graph.set_fixed(static_cast<std::uint64_t>(i));
  }
  const auto plane = graph.add_plane(Eigen::Vector4d(0, 0, 1, kHeight));
  for (int i = 0; i < 5; ++i) graph.add_floor(static_cast<std::uint64_t>(i), plane, kLevelFloor, 0.05, 0.1);
  graph.optimize(100);
  const Eigen::Vector4d p = graph.plane(plane);
  EXPECT_NEAR(std::acos(p.z()), grade, 1e-4);
  EXPECT_NEAR(p.w(), kHeight, 1e-3);  // the first node, at the origin, is kHeight above it
  EXPECT_THROW(graph.add_floor(0, 7, kLevelFloor, 0.05, 0.1), std::invalid_argument);
  EXPECT_THROW(graph.add_plane(Eigen::Vector4d::Zero()), std::invalid_argument);
}

namespace {

// Keyframes over flat ground, up a 5° ramp and flat again, with exact odometry; each sees its floor level.
std::vector<KeyframeConstPtr> ramp_drive(std::vector<Eigen::Isometry3d>& truth) {
  std::vector<double> pitch;
  for (int i = 0; i < 36; ++i) pitch.push_back(i <= 10 || i > 24 ? 0.0 : 5 * M_PI / 180);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::vector<KeyframeConstPtr> keyframes;
  for (std::size_t i = 0; i < pitch.size(); ++i) {
    truth.push_back(pose_x_z_pitch(p.x(), p.z(), pitch[i]));
    auto kf = std::make_shared<Keyframe>();
    kf->id = i;
    kf->scan_seq = 10 * i;
    kf->accum_distance = 5.0 * static_cast<double>(i);
    kf->odom = truth.back();
    kf->cloud = std::make_shared<const PointCloud>();
    kf->floor = FloorCoeffs{static_cast<double>(i), kf->scan_seq, kLevelFloor};
    keyframes.push_back(kf);
    p += 5.0 * Eigen::Vector3d(std::cos(pitch[i]), 0, std::sin(pitch[i]));
  }
  return keyframes;
}

}  // namespace

TEST(FloorGraph, TheBackEndGivesARampItsOwnPlaneAndDoesNotFlattenIt) {
  std::vector<Eigen::Isometry3d> truth;
  const auto keyframes = ramp_drive(truth);
  SlamConfig config;
  config.loop.enabled = false;
  config.graph.use_floor = true;
  BackEnd backend(config);
  for (const auto& kf : keyframes) backend.add(kf);
  backend.finish();
  EXPECT_EQ(backend.floor_edges(), keyframes.size());
  EXPECT_EQ(backend.floor_planes(), 3u);  // street, ramp, street above
  for (std::size_t i = 0; i < keyframes.size(); ++i) {
    const auto p = backend.pose(keyframes[i]->id);
    EXPECT_LT((p.translation() - truth[i].translation()).norm(), 0.05) << i;
    EXPECT_NEAR(pitch_of(p), pitch_of(truth[i]), 0.2 * M_PI / 180) << i;
  }

  // One plane forced on all of it (no slope changes) bends the ramp down: the segments are what keep it.
  config.floor.slope_change_deg = 89;
  config.floor.height_change = 100;
  BackEnd flat(config);
  for (const auto& kf : keyframes) flat.add(kf);
  flat.finish();
  EXPECT_EQ(flat.floor_planes(), 1u);
  EXPECT_LT(pitch_of(flat.pose(18)), 4 * M_PI / 180);
}

namespace {

struct Worst {
  double z = 0, pitch = 0;
  std::size_t planes = 0, edges = 0;
};

Worst run_chain(const TiltedChain& chain, const SlamConfig& config) {
  BackEnd backend(config);
  for (std::size_t i = 0; i < chain.odometry.size(); ++i) {
    auto kf = std::make_shared<Keyframe>();
    kf->id = i;
    kf->accum_distance = 5.0 * static_cast<double>(i);
    kf->odom = chain.odometry[i];
    kf->cloud = std::make_shared<const PointCloud>();
    kf->floor = FloorCoeffs{static_cast<double>(i), i, kLevelFloor};
    backend.add(kf);
  }
  backend.finish();
  Worst w{0, 0, backend.floor_planes(), backend.floor_edges()};
  for (std::size_t i = 0; i < chain.odometry.size(); ++i) {
    w.z = std::max(w.z, std::abs(backend.pose(i).translation().z()));
    w.pitch = std::max(w.pitch, std::abs(pitch_of(backend.pose(i))));
  }
  return w;
}

}  // namespace

TEST(FloorGraph, TheBackEndLevelsOdometryThatTiltsSlowly) {
  const TiltedChain chain = tilted_chain(60, 0.01 * M_PI / 180);  // 0.2°/100 m: 0.6° and ~1.5 m by the end
  SlamConfig config;
  config.loop.enabled = false;
  config.graph.use_floor = true;
  const Worst on = run_chain(chain, config);
  config.graph.use_floor = false;
  const Worst off = run_chain(chain, config);
  // Heights drift ~5 cm (floor.height_change) between optimisations now and then: a few planes, not one.
  EXPECT_LT(on.planes, 8u);
  EXPECT_EQ(on.edges, chain.odometry.size());
  EXPECT_EQ(off.edges, 0u);
  std::printf("worst z: floor %.3f m, none %.3f m; pitch %.3f deg, %.3f deg; %zu planes\n", on.z, off.z,
              on.pitch * 180 / M_PI, off.pitch * 180 / M_PI, on.planes);
  EXPECT_GT(off.z, 1.0);
  EXPECT_LT(on.z, 0.5 * off.z) << on.z;
  EXPECT_LT(on.pitch, 0.6 * off.pitch) << on.pitch * 180 / M_PI << " deg";
}
