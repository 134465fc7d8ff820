// Relocalisation in a stored map (core/loop/relocalizer.hpp) with known answers: the map is one simulated
// drive's keyframes at their true poses, the queries scans of other drives through the same town (other routes,
// parked cars moved) or through another town.
#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <cstdio>

#include "core/filter/prefilter.hpp"
#include "core/loop/relocalizer.hpp"
#include "core/loop/session_links.hpp"
#include "core/util/geometry.hpp"
#include "tools/sim/lidar_model.hpp"
#include "tools/sim/simulate.hpp"

using namespace artslam;

namespace {

sim::SimConfig town_drive(std::uint64_t town, int variant, std::uint64_t scene) {
  sim::SimConfig c;
  c.town_seed = town;
  c.town_block_m = 40.0;
  c.route_variant = variant;
  c.scene_seed = scene;
  c.seed = 70 + static_cast<std::uint64_t>(variant);
  c.frames = 300;
  c.length_m = 300.0;
  return c;
}

struct Sampled {
  std::vector<Eigen::Isometry3d> poses;  // ENU truth
  std::vector<KeyframeConstPtr> keyframes;
};

// Keyframes every `step` frames of a drive, clouds pre-filtered as the pipeline would.
Sampled sample(const sim::SimConfig& sc, std::size_t step, const SlamConfig& config) {
  const auto plan = sim::plan_drive(sc);
  const auto spec = sim::lidar_spec(sc.lidar, sc.max_range);
  std::vector<std::size_t> ids;
  for (std::size_t i = 0; i < sc.frames; i += step) ids.push_back(i);
  Sampled out;
  out.keyframes.resize(ids.size());
  tbb::parallel_for(std::size_t{0}, ids.size(), [&](std::size_t k) {
    const auto& pose = plan.poses[ids[k]];
    const auto raw = sim::scan(*plan.town.world, spec, sc, [&](int) { return pose; }, pose, sc.seed * 1000 + ids[k]);
    auto kf = std::make_shared<Keyframe>();
    kf->id = k;
    kf->scan_seq = ids[k];
    kf->cloud = prefilter(*raw, config.prefilter);
    out.keyframes[k] = kf;
  });
  for (const std::size_t i : ids) out.poses.push_back(plan.poses[i]);
  return out;
}

struct MapFixture {
  SlamConfig config;
  Sampled drive;
  std::unique_ptr<Relocalizer> relocalizer;
};

MapFixture& map_of_town() {
  static MapFixture* f = [] {
    auto* m = new MapFixture;
    m->drive = sample(town_drive(9, 0, 0), 10, m->config);
    auto map = std::make_shared<PriorMap>();
    std::vector<ScanContext> contexts;
    for (std::size_t i = 0; i < m->drive.keyframes.size(); ++i) {
      map->keyframes.push_back(MapKeyframe{1, i, 0.0, m->drive.poses[i], m->drive.keyframes[i]->cloud});
      contexts.push_back(make_scan_context(*m->drive.keyframes[i]->cloud, m->config.loop.scan_context,
                                           m->config.floor.sensor_height));
    }
    m->relocalizer = std::make_unique<Relocalizer>(m->config.loop, m->config.registration, m->config.floor.sensor_height,
                                                   map, std::move(contexts), m->config.prefilter.downsample_resolution);
    return m;
  }();
  return *f;
}

double distance_to_map(const MapFixture& m, const Eigen::Isometry3d& pose) {
  double best = 1e9;
  for (const auto& p : m.drive.poses) best = std::min(best, (p.translation() - pose.translation()).norm());
  return best;
}

}  // namespace

TEST(Relocalizer, PlacesScansOfAnotherDriveThroughTheTownAtTheirTruePoses) {
  MapFixture& m = map_of_town();
  // Another route (mirrored and reversed), another day (cars moved, new objects).
  const Sampled other = sample(town_drive(9, 5, 31), 15, m.config);
  std::size_t placed = 0, near_map = 0;
  for (std::size_t k = 0; k < other.keyframes.size(); ++k) {
    const bool covered = distance_to_map(m, other.poses[k]) < 4.0;
    near_map += covered;
    const auto p = m.relocalizer->search(*other.keyframes[k], std::nullopt);
    if (!p) continue;
    ++placed;
    const Eigen::Isometry3d error = other.poses[k].inverse() * p->pose;
    // Every placement is right: within decimetres and a degree of the truth, and only where the map has been.
    EXPECT_LT(error.translation().norm(), 0.1) << "keyframe " << k;
    EXPECT_LT(rotation_angle(error.linear()), 0.5 * M_PI / 180) << "keyframe " << k;
    EXPECT_GE(p->overlap, m.config.loop.relocalization.min_overlap);
    EXPECT_GT(p->information.diagonal().minCoeff(), 0.0);
  }
  std::printf("placed %zu of %zu keyframes where the map has been (%zu keyframes in all)\n", placed, near_map,
              other.keyframes.size());
  ASSERT_GT(near_map, 3u);
  EXPECT_GE(placed, near_map / 3) << "of " << near_map << " keyframes where the map has been";
}

TEST(Relocalizer, ATownItHasNeverSeenIsNeverPlaced) {
  MapFixture& m = map_of_town();
  const Sampled elsewhere = sample(town_drive(10, 0, 0), 20, m.config);
  for (std::size_t k = 0; k < elsewhere.keyframes.size(); ++k)
    EXPECT_FALSE(m.relocalizer->search(*elsewhere.keyframes[k], std::nullopt)) << "keyframe " << k;
}

TEST(Relocalizer, ConfirmsAPredictionNearTheTruthAndRefusesOneMetresOff) {
  MapFixture& m = map_of_town();
  const Sampled other = sample(town_drive(9, 0, 32), 40, m.config);  // the map's route, another day
  std::size_t confirmed = 0, tried = 0;
  for (std::size_t k = 1; k < other.keyframes.size(); ++k) {
    const Eigen::Isometry3d truth = other.poses[k];
    Eigen::Isometry3d near = truth;
    near.translation() += truth.linear() * Eigen::Vector3d(0.3, -0.2, 0.05);  // a prediction off by drift
    ++tried;
    if (const auto p = m.relocalizer->confirm(*other.keyframes[k], near)) {
      ++confirmed;
      EXPECT_LT((truth.inverse() * p->pose).translation().norm(), 0.1) << k;
    }
    // Three metres along the street (a proposal slid to where it looks alike): refused.
    Eigen::Isometry3d slid = truth;
    slid.translation() += truth.linear() * Eigen::Vector3d(3.0, 0.0, 0.0);
    EXPECT_FALSE(m.relocalizer->confirm(*other.keyframes[k], slid)) << k;
  }
  EXPECT_GE(confirmed, tried - 1);
}

TEST(Relocalizer, AGpsEstimateFarFromTheMapFindsNothing) {
  MapFixture& m = map_of_town();
  Eigen::Isometry3d far = m.drive.poses[3];
  far.translation() += Eigen::Vector3d(500.0, 0.0, 0.0);
  EXPECT_FALSE(m.relocalizer->search(*m.drive.keyframes[3], far));
  // Near the truth it finds the keyframe's own place.
  const auto p = m.relocalizer->search(*m.drive.keyframes[3], m.drive.poses[3]);
  ASSERT_TRUE(p);
  EXPECT_LT((m.drive.poses[3].inverse() * p->pose).translation().norm(), 0.05);
}

// Two sessions mapped at the same time (core/loop/session_links.hpp): another route through the town, placed in the
// map frame a few decimetres off (as a placement among common earlier sessions leaves it), is linked to the map's
// keyframes where they overlap, each link at the true relative pose; placed metres off, it is linked nowhere.
TEST(SessionLinks, LinksSessionsMappedAtTheSameTimeWhereTheyOverlap) {
  MapFixture& m = map_of_town();
  const Sampled other = sample(town_drive(9, 6, 33), 10, m.config);
  auto map = std::make_shared<PriorMap>();
  for (std::size_t i = 0; i < m.drive.keyframes.size(); ++i)
    map->keyframes.push_back(MapKeyframe{1, i, 0.0, m.drive.poses[i], m.drive.keyframes[i]->cloud});
  const auto session_at = [&](const Eigen::Vector3d& off, double yaw) {
    std::vector<MapKeyframe> s;
    for (std::size_t i = 0; i < other.keyframes.size(); ++i) {
      Eigen::Isometry3d pose = other.poses[i];
      pose.translation() += off;
      pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * pose.linear();
      s.push_back(MapKeyframe{2, i, 0.1 * static_cast<double>(i), pose, other.keyframes[i]->cloud});
    }
    return s;
  };
  const auto links = link_sessions(session_at({0.3, -0.2, 0.05}, 0.5 * M_PI / 180), map, m.config);
  std::printf("%zu links between the two sessions\n", links.size());
  ASSERT_GE(links.size(), 3u);
  for (const auto& l : links) {
    const Eigen::Isometry3d truth = m.drive.poses[l.map_keyframe].inverse() * other.poses[l.query];
    const Eigen::Isometry3d error = truth.inverse() * l.relative;
    EXPECT_LT(error.translation().norm(), 0.1) << "keyframe " << l.query;
    EXPECT_LT(rotation_angle(error.linear()), 0.5 * M_PI / 180) << "keyframe " << l.query;
  }
  EXPECT_TRUE(link_sessions(session_at({4.0, 3.0, 0.0}, 0.0), map, m.config).empty());
  SlamConfig off = m.config;
  off.loop.relocalization.enabled = false;
  EXPECT_TRUE(link_sessions(session_at({0.3, -0.2, 0.05}, 0.0), map, off).empty());
}

// A session that had nothing to be placed in while it ran, in its own frame (50 m and 30° from the map's), placed
// after the fact: the proposal and its confirmation give the transform into the map frame.
TEST(SessionLinks, PlacesASessionInItsOwnFrameAfterTheFact) {
  MapFixture& m = map_of_town();
  const Sampled other = sample(town_drive(9, 6, 34), 10, m.config);
  auto map = std::make_shared<PriorMap>();
  for (std::size_t i = 0; i < m.drive.keyframes.size(); ++i)
    map->keyframes.push_back(MapKeyframe{1, i, 0.0, m.drive.poses[i], m.drive.keyframes[i]->cloud});
  Eigen::Isometry3d own = Eigen::Isometry3d::Identity();  // the map frame in the session's
  own.linear() = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  own.translation() = Eigen::Vector3d(50, -20, 1);
  std::vector<MapKeyframe> session;
  for (std::size_t i = 0; i < other.keyframes.size(); ++i)
    session.push_back(MapKeyframe{2, i, 0.1 * static_cast<double>(i), own * other.poses[i], other.keyframes[i]->cloud});
  const auto placed = place_session(session, map, m.config);
  ASSERT_TRUE(placed);
  const Eigen::Isometry3d T = placed->proposed.pose * session[placed->proposed.query].pose.inverse();
  const Eigen::Isometry3d error = own * T;  // identity when T undoes `own`
  std::printf("placed after %zu searches at keyframe %llu, confirmed at %llu: %.3f m, %.3f deg from the truth\n",
              placed->searches, static_cast<unsigned long long>(placed->proposed.query),
              static_cast<unsigned long long>(placed->confirmed.query), error.translation().norm(),
              rotation_angle(error.linear()) * 180 / M_PI);
  EXPECT_LT(error.translation().norm(), 0.1);
  EXPECT_LT(rotation_angle(error.linear()), 0.5 * M_PI / 180);
  EXPECT_GT(placed->confirmed.query, placed->proposed.query);
  // A town the map has never seen is not placed.
  const Sampled elsewhere = sample(town_drive(10, 0, 0), 20, m.config);
  std::vector<MapKeyframe> lost;
  for (std::size_t i = 0; i < elsewhere.keyframes.size(); ++i)
    lost.push_back(MapKeyframe{3, i, 0.0, elsewhere.poses[i], elsewhere.keyframes[i]->cloud});
  EXPECT_FALSE(place_session(lost, map, m.config));
}
