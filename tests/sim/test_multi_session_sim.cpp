// Many drives, one map (issue 17), end to end on simulated drives of one town: the first with GPS builds the
// map, the second and third, without GPS, other routes, other starts, and with parked cars moved, are placed
// in it and close loops across sessions.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/config/config.hpp"
#include "core/eval/ate.hpp"
#include "core/eval/map_consistency.hpp"
#include "core/io/dataset.hpp"
#include "core/io/trajectory_io.hpp"
#include "core/pipeline/offline_run.hpp"
#include "core/temp_dir.hpp"
#include "core/util/geometry.hpp"
#include "tools/sim/simulate.hpp"

using namespace artslam;
using artslam::test::TempDir;

namespace {

struct Drive {
  sim::SimConfig sim;
  std::filesystem::path dir;
  Trajectory truth;  // ENU, the town's frame
  OfflineRun run;
};

sim::SimConfig town_drive(int variant, bool gps, std::uint64_t scene) {
  sim::SimConfig c;
  c.town_seed = 5;
  c.town_block_m = 40.0;
  c.route_variant = variant;
  c.scene_seed = scene;
  c.gps = gps;
  c.seed = 40 + static_cast<std::uint64_t>(variant);
  c.frames = 170;
  c.length_m = 170.0;
  return c;
}

PointCloud map_cloud(const OfflineRun& run, const Similarity3& T = {}) {
  PointCloud out;
  for (std::size_t i = 0; i < run.keyframes.size(); ++i) {
    Eigen::Isometry3d pose = run.keyframe_poses[i];
    pose.linear() = T.rotation * pose.linear();
    pose.translation() = T * run.keyframe_poses[i].translation();
    const Eigen::Isometry3f Tf = pose.cast<float>();
    for (const auto& p : run.keyframes[i]->cloud->points) out.points.push_back(Tf * p);
  }
  return out;
}

class MultiSessionSim : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    config_ = new SlamConfig(load_config_layers({std::string(ARTSLAM_SOURCE_DIR) + "/configs/default.yaml",
                                                 std::string(ARTSLAM_SOURCE_DIR) + "/configs/sim.yaml"}));
    drives_ = new std::vector<Drive>;
    const sim::SimConfig configs[] = {town_drive(0, true, 0), town_drive(5, false, 11), town_drive(3, false, 12)};
    PriorMap map;
    OfflineMap joined;
    for (std::size_t s = 0; s < 3; ++s) {
      Drive d;
      d.sim = configs[s];
      d.dir = dir_->path() / ("drive" + std::to_string(s));
      sim::simulate_drive(d.sim, d.dir);
      d.truth = read_kitti_trajectory(d.dir / "groundtruth/poses_lidar_enu_kitti.txt");
      const Dataset dataset = open_dataset(d.dir);
      d.run = run_offline(dataset, *config_, {}, joined);
      add_to_map(map, d.run, static_cast<std::int64_t>(s + 1));
      if (!joined.origin && d.run.enu) joined.origin = d.run.enu->origin();
      joined.prior = std::make_shared<const PriorMap>(map);
      drives_->push_back(std::move(d));
    }
  }
  static void TearDownTestSuite() {
    delete drives_;
    delete config_;
    delete dir_;
  }
  static TempDir* dir_;
  static SlamConfig* config_;
  static std::vector<Drive>* drives_;
};
TempDir* MultiSessionSim::dir_ = nullptr;
SlamConfig* MultiSessionSim::config_ = nullptr;
std::vector<Drive>* MultiSessionSim::drives_ = nullptr;

}  // namespace

TEST_F(MultiSessionSim, EverySessionIsPlacedInTheMapFrameAndAgreesWithTheFirst) {
  const auto& d = *drives_;
  ASSERT_EQ(d.size(), 3u);
  ASSERT_TRUE(d[0].run.enu);  // the first drive's GPS anchored the map
  // The map frame against the truth's, once, from the first session: then every session in that one frame.
  const Similarity3 T = compute_ate(d[0].truth, d[0].run.map_trajectory(), Alignment::se3).transform;
  const PointCloud first = map_cloud(d[0].run, T);
  for (std::size_t s = 0; s < d.size(); ++s) {
    const OfflineRun& run = d[s].run;
    EXPECT_TRUE(run.placed) << "session " << s;
    const AteResult ate = compute_ate(d[s].truth, transform_trajectory(run.map_trajectory(), T), Alignment::none);
    std::size_t cross = 0;
    for (const auto& loop : run.loops) cross += is_map_node(loop.from);
    std::printf("session %zu: placed %d (searches %zu, map keyframe %zu, fitness %.3f), ATE in the map frame rmse "
                "%.3f max %.3f m, %zu cross-session loops\n",
                s, run.placed, run.placement ? run.placement->searches : 0,
                run.placement ? run.placement->proposed.map_keyframe : 0, run.placement ? run.placement->proposed.fitness : 0.0,
                ate.stats.rmse, ate.stats.max, cross);
    EXPECT_LT(ate.stats.rmse, 0.3) << "session " << s;
    if (s == 0) continue;
    EXPECT_TRUE(run.placement);
    EXPECT_GE(cross, 2u);
    const ConsistencyResult c = point_to_plane_consistency(map_cloud(run, T), first, 0.5, 10, 3);
    std::printf("session %zu against session 0: %zu samples, point-to-plane median %.4f m, mean %.4f m\n", s,
                c.samples, c.distance.median, c.distance.mean);
    EXPECT_GT(c.samples, 1000u);
    EXPECT_LT(c.distance.median, 0.05) << "session " << s;
  }
}
