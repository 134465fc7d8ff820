#include <gtest/gtest.h>

#include "eval_helpers.hpp"

#include <cmath>

#include "core/graph/edge_information.hpp"
#include "core/graph/map_graph.hpp"

using namespace artslam;
using artslam::test::pose_xyz_yaw;

namespace {

// A straight drive along x, `n` keyframes 2 m apart, `lane` m to the left.
std::vector<Eigen::Isometry3d> straight(int n, double lane) {
  std::vector<Eigen::Isometry3d> t;
  for (int i = 0; i < n; ++i) t.push_back(pose_xyz_yaw(2.0 * i, lane, 0, 0));
  return t;
}

// A session whose odometry turns `drift` rad too much per keyframe; its stored poses are that odometry chained
// from the truth's first pose (what its back end left with nothing to correct it). With `gps`, a GPS prior at the
// truth on every keyframe (and the poses at the truth, as GPS would have put them).
MapGraphSession session(std::int64_t id, const std::vector<Eigen::Isometry3d>& truth, double drift, double rot_sigma,
                        double trans_sigma, std::optional<double> gps_sigma = {}) {
  MapGraphSession s;
  s.id = id;
  Eigen::Isometry3d pose = truth.front();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (i > 0) {
      const Eigen::Isometry3d measured = truth[i - 1].inverse() * truth[i] * pose_xyz_yaw(0, 0, 0, drift);
      pose = pose * measured;
      s.edges.push_back(relative_edge(EdgeKind::kOdometry, i - 1, i, measured,
                                      diagonal_information(rot_sigma, trans_sigma)));
    }
    s.keyframes.push_back(MapGraphKeyframe{i, static_cast<double>(i), gps_sigma ? truth[i] : pose});
    if (gps_sigma) {
      const Eigen::Vector3d p = truth[i].translation();
      const double w = 1 / (*gps_sigma * *gps_sigma);
      s.edges.push_back(GraphEdge{EdgeKind::kGps, i, std::nullopt, {p.x(), p.y(), p.z(), 0, 0, 0},
                                  Eigen::MatrixXd(Eigen::Matrix3d::Identity() * w), std::nullopt});
    }
  }
  return s;
}

// Loops from keyframes of `s` to those of `m` with the same index, every `every`, at their true relative pose.
std::vector<MapGraphLink> links(std::int64_t s, const std::vector<Eigen::Isometry3d>& ts, std::int64_t m,
                                const std::vector<Eigen::Isometry3d>& tm, std::size_t every, std::size_t count) {
  std::vector<MapGraphLink> out;
  for (std::size_t i = 0; i < count; i += every)
    out.push_back(MapGraphLink{s, i, m, i, tm[i].inverse() * ts[i], diagonal_information(0.002, 0.02)});
  return out;
}

double position_error(const MapGraphResult& r, std::int64_t session, const std::vector<Eigen::Isometry3d>& truth) {
  double worst = 0;
  for (const auto& p : r.poses)
    if (p.session == session) worst = std::max(worst, (p.pose.translation() - truth[p.keyframe].translation()).norm());
  return worst;
}

double stored_error(const MapGraphSession& s, const std::vector<Eigen::Isometry3d>& truth) {
  double worst = 0;
  for (const auto& k : s.keyframes) worst = std::max(worst, (k.pose.translation() - truth[k.id].translation()).norm());
  return worst;
}

SlamConfig no_kernels() {
  SlamConfig c;
  c.loop.robust_kernel = RobustKernel::kNone;
  return c;
}

}  // namespace

// An earlier session bent by its odometry (0.2° per keyframe, no GPS) is pulled onto the truth by a later session
// that drove beside it with GPS and closed loops to it: the map-level graph refines the earlier session.
TEST(MapGraph, ALaterSessionWithGpsStraightensAnEarlierOne) {
  const auto ta = straight(30, 0.0), tb = straight(30, 3.5);
  std::vector<MapGraphSession> sessions{session(1, ta, 0.2 * M_PI / 180, 0.005, 0.05),
                                        session(2, tb, 0.0, 1e-4, 0.005, 0.05)};
  for (auto& s : sessions) s.config = no_kernels();
  const double before = stored_error(sessions[0], ta);
  ASSERT_GT(before, 2.0);  // 29 steps of 0.2°: the end is metres off
  const MapGraphResult r = optimize_map_graph(sessions, links(2, tb, 1, ta, 3, 30), 2, MapGraphConfig{}, 50);
  EXPECT_EQ(r.sessions, 2u);
  EXPECT_EQ(r.free_keyframes, 60u);
  EXPECT_EQ(r.fixed_keyframes, 0u);
  EXPECT_GT(r.max_shift, 2.0);
  EXPECT_LT(position_error(r, 1, ta), 0.1) << "before " << before;
  EXPECT_LT(position_error(r, 2, tb), 0.05);
}

// Only a window moves: keyframes of the earlier session farther than window_radius from the joining one stay out
// of the problem (not returned, so untouched), those joined to the window by an edge are held as its border, and
// max_free_keyframes caps the window, nearest first.
TEST(MapGraph, OnlyTheWindowAroundTheJoiningSessionMoves) {
  const auto ta = straight(60, 0.0), tb = straight(10, 3.5);  // B beside A's first 18 m only
  std::vector<MapGraphSession> sessions{session(1, ta, 0.2 * M_PI / 180, 0.005, 0.05),
                                        session(2, tb, 0.0, 1e-4, 0.005, 0.05)};
  for (auto& s : sessions) s.config = no_kernels();
  MapGraphConfig config;
  config.window_radius = 20.0;
  MapGraphResult r = optimize_map_graph(sessions, links(2, tb, 1, ta, 3, 10), 2, config, 50);
  std::size_t a_free = 0;
  for (const auto& p : r.poses)
    if (p.session == 1) {
      ++a_free;
      EXPECT_LE(ta[p.keyframe].translation().x(), 18.0 + 20.0 + 1.0);  // within the radius of B's last keyframe
    }
  EXPECT_GE(a_free, 15u);
  EXPECT_LE(a_free, 21u);
  EXPECT_EQ(r.fixed_keyframes, 1u);  // the odometry edge out of the window
  EXPECT_EQ(r.free_keyframes, a_free + 10);

  config.max_free_keyframes = 5;
  r = optimize_map_graph(sessions, links(2, tb, 1, ta, 3, 10), 2, config, 50);
  a_free = 0;
  for (const auto& p : r.poses) a_free += p.session == 1;
  EXPECT_EQ(a_free, 5u);
  for (const auto& p : r.poses) {
    if (p.session != 1) continue;
    EXPECT_LT(p.keyframe, 10u);  // beside B, 3.5 m from it; the rest is 2 m farther on
  }
}

// Without GPS and without a border, the map's earliest session holds the gauge at its first keyframe: the map
// frame does not move when a session joins.
TEST(MapGraph, WithoutGpsTheEarliestSessionHoldsTheFrame) {
  const auto ta = straight(20, 0.0), tb = straight(20, 3.5);
  std::vector<MapGraphSession> sessions{session(4, ta, 0.1 * M_PI / 180, 0.005, 0.05),
                                        session(9, tb, -0.1 * M_PI / 180, 0.005, 0.05)};
  for (auto& s : sessions) s.config = no_kernels();
  const MapGraphResult r = optimize_map_graph(sessions, links(9, tb, 4, ta, 2, 20), 9, MapGraphConfig{}, 50);
  ASSERT_FALSE(r.poses.empty());
  EXPECT_EQ(r.poses.front().session, 4);
  EXPECT_EQ(r.poses.front().keyframe, 0u);
  EXPECT_TRUE(r.poses.front().pose.isApprox(sessions[0].keyframes[0].pose, 1e-12));
  // Opposite drifts, tied together keyframe by keyframe: each ends straighter than it was.
  EXPECT_LT(position_error(r, 4, ta), 0.5 * stored_error(sessions[0], ta));
  EXPECT_LT(position_error(r, 9, tb), 0.5 * stored_error(sessions[1], tb));
}

// A GPS bias chain is rebuilt per session with the variance multipliers the session's estimate stored.
TEST(MapGraph, RebuildsEachSessionsGpsBiasChain) {
  const auto ta = straight(20, 0.0);
  MapGraphSession a = session(1, ta, 0.0, 1e-3, 0.01, 0.5);
  a.config = no_kernels();
  a.config.graph.gps_bias_stddev = 0.5;
  for (auto& e : a.edges)
    if (e.kind == EdgeKind::kGps) e.measurement.insert(e.measurement.end(), {2.0, 2.0, 4.0});
  const MapGraphResult r = optimize_map_graph({a}, {}, 1, MapGraphConfig{}, 20);
  EXPECT_EQ(r.free_keyframes, 20u);
  EXPECT_LT(position_error(r, 1, ta), 1e-3);  // consistent edges: nothing to move
  // 19 odometry + 20 GPS + 20 bias (a stationary prior, then 19 links)
  EXPECT_EQ(r.edges, 59u);
}

TEST(MapGraph, AJoiningSessionNotInTheMapIsAnError) {
  EXPECT_THROW(optimize_map_graph({}, {}, 3, MapGraphConfig{}, 10), std::invalid_argument);
}
