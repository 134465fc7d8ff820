#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "core/geo/enu_frame.hpp"
#include "core/io/dataset.hpp"
#include "core/io/text_parse.hpp"
#include "core/temp_dir.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/trajectory_io.hpp"
#include "core/filter/deskew.hpp"
#include "tools/sim/lidar_model.hpp"
#include "tools/sim/simulate.hpp"

using namespace artslam;
using namespace artslam::sim;
using artslam::test::TempDir;
namespace fs = std::filesystem;

namespace {

SimConfig small(Scenario scenario, std::size_t frames, std::uint64_t seed = 7) {
  SimConfig c;
  c.scenario = scenario;
  c.frames = frames;
  c.seed = seed;
  return c;
}

double heading(const Eigen::Isometry3d& p) { return std::atan2(p.linear()(1, 0), p.linear()(0, 0)); }

double angle_between(double a, double b) {
  double d = std::fmod(std::abs(a - b), 2 * M_PI);
  return d > M_PI ? 2 * M_PI - d : d;
}

std::vector<double> travelled(const std::vector<Eigen::Isometry3d>& poses) {
  std::vector<double> s(poses.size(), 0.0);
  for (std::size_t i = 1; i < poses.size(); ++i)
    s[i] = s[i - 1] + (poses[i].translation() - poses[i - 1].translation()).norm();
  return s;
}

// Nearest-neighbour distances by a voxel hash (exact within `radius`).
class NearestNeighbours {
 public:
  NearestNeighbours(const PointCloud& cloud, double cell) : cell_(cell), cloud_(cloud) {
    for (std::size_t i = 0; i < cloud.size(); ++i) grid_[key(cloud.points[i].cast<double>())].push_back(i);
  }
  double distance(const Eigen::Vector3d& p) const {
    double best = 1e9;
    const auto k = index(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid_.find(pack(k[0] + dx, k[1] + dy, k[2] + dz));
          if (it == grid_.end()) continue;
          for (auto i : it->second) best = std::min(best, (cloud_.points[i].cast<double>() - p).norm());
        }
    return best;
  }

 private:
  std::array<long, 3> index(const Eigen::Vector3d& p) const {
    return {static_cast<long>(std::floor(p.x() / cell_)), static_cast<long>(std::floor(p.y() / cell_)),
            static_cast<long>(std::floor(p.z() / cell_))};
  }
  static std::uint64_t pack(long x, long y, long z) {
    return (static_cast<std::uint64_t>(x & 0x1FFFFF) << 42) | (static_cast<std::uint64_t>(y & 0x1FFFFF) << 21) |
           static_cast<std::uint64_t>(z & 0x1FFFFF);
  }
  std::uint64_t key(const Eigen::Vector3d& p) const {
    const auto k = index(p);
    return pack(k[0], k[1], k[2]);
  }
  double cell_;
  const PointCloud& cloud_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid_;
};

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(Sim, WritesAKittiRawDriveTheReadersLoad) {
  TempDir dir;
  auto config = small(Scenario::kLoop, 6);
  const auto summary = simulate_drive(config, dir.path());
  EXPECT_EQ(summary.frames, 6u);
  const Dataset d = open_dataset(dir.path());
  EXPECT_EQ(d.kind, DatasetKind::kKittiRaw);
  ASSERT_EQ(d.size(), 6u);
  EXPECT_NEAR(d.duration(), 0.5, 1e-6);
  ASSERT_EQ(d.gps.size(), 6u);
  ASSERT_TRUE(d.T_lidar_imu);
  EXPECT_TRUE(d.T_lidar_imu->translation().isApprox(config.imu_in_lidar, 1e-9));
  ASSERT_TRUE(d.ground_truth);
  EXPECT_EQ(d.ground_truth->kind, "lidar_poses_kitti");
  const auto truth = d.load_ground_truth();
  EXPECT_TRUE(truth.poses[0].isApprox(Eigen::Isometry3d::Identity(), 1e-9));
  const auto scan = d.load_scan(3);
  EXPECT_GT(scan.cloud->size(), 60000u);  // an HDL-64 sweep in town
  EXPECT_LT(scan.cloud->size(), 128000u);
  for (const char* f : {"groundtruth/poses_lidar_enu_kitti.txt", "groundtruth/origin.txt", "groundtruth/gps_error.txt",
                        "groundtruth/town.svg", "calib_velo_to_cam.txt", "oxts/dataformat.txt",
                        "velodyne_points/timestamps_start.txt", "velodyne_points/timestamps_end.txt"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
}

TEST(Sim, SameSeedSameBytesOtherSeedOtherDrive) {
  TempDir a, b, c;
  auto config = small(Scenario::kNoLoop, 3, 11);
  simulate_drive(config, a.path());
  config.threads = 1;  // thread count must not change the result
  simulate_drive(config, b.path());
  config.seed = 12;
  simulate_drive(config, c.path());
  for (const char* f : {"velodyne_points/data/0000000002.bin", "oxts/data/0000000001.txt",
                        "groundtruth/poses_lidar_enu_kitti.txt"}) {
    EXPECT_EQ(slurp(a / f), slurp(b / f)) << f;
    EXPECT_NE(slurp(a / f), slurp(c / f)) << f;
  }
}

TEST(Sim, GroundTruthPutsScansOnTopOfEachOther) {
  // Scan j moved by the truth lands on scan i: the truth is the LiDAR's pose.
  TempDir dir;
  auto config = small(Scenario::kLoop, 12);
  config.range_noise = 0.0;
  simulate_drive(config, dir.path());
  const Dataset d = open_dataset(dir.path());
  const auto truth = d.load_ground_truth();
  const auto target = d.load_scan(0).cloud, source = d.load_scan(10).cloud;
  const Eigen::Isometry3d T = truth.poses[0].inverse() * truth.poses[10];
  ASSERT_GT(T.translation().norm(), 5.0);  // the frames are metres apart
  const NearestNeighbours nn(*target, 0.5);
  auto median_distance = [&](const Eigen::Isometry3d& move) {
    std::vector<double> dist;
    for (std::size_t i = 0; i < source->size(); i += 7) {
      // Structures only (above the ground rings, whose spacing differs from pose to pose).
      if (source->points[i].z() < -1.0) continue;
      const Eigen::Vector3d p = move * source->points[i].cast<double>();
      if (p.norm() < 30) dist.push_back(nn.distance(p));
    }
    std::nth_element(dist.begin(), dist.begin() + static_cast<long>(dist.size() / 2), dist.end());
    return dist[dist.size() / 2];
  };
  const double at_truth = median_distance(T);
  Eigen::Isometry3d off = T;
  off.translation() += Eigen::Vector3d(0.2, 0.2, 0.1);  // a 0.3 m error
  const double off_truth = median_distance(off);
  EXPECT_LT(at_truth, 0.05);
  EXPECT_GT(off_truth, 2.5 * at_truth) << at_truth;
}

TEST(Sim, LoopRevisitsTwiceOnceFromTheOppositeDirection) {
  const auto plan = plan_drive(small(Scenario::kLoop, 600, 1));
  const auto s = travelled(plan.poses);
  EXPECT_NEAR(s.back(), plan.length_m, 0.05 * plan.length_m);
  // A revisit: a run of frames each within 8 m of a frame driven more than 100 m earlier; it is
  // "opposite" if those earlier frames faced the other way.
  struct Revisit {
    std::size_t frames = 0;
    bool opposite = false;
  };
  std::vector<Revisit> revisits;
  bool in_revisit = false;
  for (std::size_t j = 0; j < plan.poses.size(); ++j) {
    bool near = false, against = false;
    for (std::size_t i = 0; i < j && s[j] - s[i] > 100; ++i) {
      if ((plan.poses[j].translation() - plan.poses[i].translation()).head<2>().norm() < 8.0) {
        near = true;
        against |= angle_between(heading(plan.poses[i]), heading(plan.poses[j])) > 2.8;
      }
    }
    if (near && !in_revisit) revisits.emplace_back();
    if (near) revisits.back().frames++, revisits.back().opposite |= against;
    in_revisit = near;
  }
  std::size_t long_ones = 0, opposite = 0;
  for (const auto& r : revisits)
    if (r.frames >= 20) ++long_ones, opposite += r.opposite;  // 20 frames: a street, not a crossing
  EXPECT_GE(long_ones, 2u);
  EXPECT_GE(opposite, 1u);
}

TEST(Sim, NoLoopNeverRevisits) {
  const auto plan = plan_drive(small(Scenario::kNoLoop, 800, 3));
  const auto s = travelled(plan.poses);
  double closest = 1e9;
  for (std::size_t j = 0; j < plan.poses.size(); j += 2)
    for (std::size_t i = 0; i < j; i += 2)
      if (s[j] - s[i] > 60)
        closest = std::min(closest, (plan.poses[j].translation() - plan.poses[i].translation()).norm());
  EXPECT_GT(closest, 25.0);
}

TEST(Sim, TerrainIsNotOnePlaneAndTheRouteClimbsARamp) {
  for (Scenario scenario : {Scenario::kLoop, Scenario::kHills}) {
    const auto plan = plan_drive(small(scenario, 700, 5));
    const auto& terrain = plan.town.world->terrain();
    double zmin = 1e9, zmax = -1e9, max_grade = 0, max_pitch = 0, max_roll = 0;
    const auto s = travelled(plan.poses);
    for (std::size_t i = 0; i < plan.poses.size(); ++i) {
      const auto& p = plan.poses[i];
      zmin = std::min(zmin, p.translation().z()), zmax = std::max(zmax, p.translation().z());
      max_pitch = std::max(max_pitch, std::abs(std::asin(p.linear()(2, 0))));
      max_roll = std::max(max_roll, std::abs(std::atan2(p.linear()(2, 1), p.linear()(2, 2))));
      for (std::size_t j = i + 1; j < plan.poses.size(); ++j)
        if (s[j] - s[i] >= 20) {
          max_grade = std::max(max_grade, std::abs(p.translation().z() - plan.poses[j].translation().z()) / (s[j] - s[i]));
          break;
        }
      // Sensor height above the ground along the vehicle's up axis.
      const Eigen::Vector3d ground = p.translation() - 1.73 * p.linear().col(2);
      EXPECT_NEAR(ground.z(), terrain.height(ground.x(), ground.y()), 0.02);
    }
    EXPECT_GT(zmax - zmin, 3.0) << to_string(scenario);
    EXPECT_GT(max_grade, 0.05) << to_string(scenario);  // the 5-8 % ramp
    EXPECT_LT(max_grade, 0.12) << to_string(scenario);
    EXPECT_GT(max_pitch, 0.04) << to_string(scenario);  // pitch follows the ramp
    EXPECT_GT(max_roll, 0.002) << to_string(scenario);  // and roll the hills' flanks
    ASSERT_EQ(terrain.ramps().size(), 1u);
    EXPECT_GE(terrain.ramps()[0].grade, 0.05);
    EXPECT_LE(terrain.ramps()[0].grade, 0.08);
  }
}

TEST(Sim, LidarModelsHaveTheirBeams) {
  const auto hdl = lidar_spec(LidarModel::kHdl64, 120);
  ASSERT_EQ(hdl.elevations_rad.size(), 64u);
  EXPECT_NEAR(hdl.elevations_rad.front() * 180 / M_PI, 2.0, 1e-9);
  EXPECT_NEAR(hdl.elevations_rad.back() * 180 / M_PI, -24.9, 1e-9);
  EXPECT_EQ(hdl.azimuth_steps, 2000);
  EXPECT_EQ(lidar_spec(LidarModel::kVlp16, 120).elevations_rad.size(), 16u);
  EXPECT_EQ(lidar_spec(LidarModel::kOs128, 120).elevations_rad.size(), 128u);

  // Points of a simulated sweep stay inside the beams' fan and the range.
  TempDir dir;
  for (LidarModel m : {LidarModel::kVlp16, LidarModel::kHdl64, LidarModel::kOs128}) {
    auto config = small(Scenario::kLoop, 2);
    config.lidar = m;
    config.range_noise = 0;
    simulate_drive(config, dir.path());
    const auto spec = lidar_spec(m, config.max_range);
    const auto cloud = read_kitti_bin(dir / "velodyne_points/data/0000000001.bin");
    const auto [lowest, highest] = std::minmax_element(spec.elevations_rad.begin(), spec.elevations_rad.end());
    const double top = *highest, bottom = *lowest;
    std::size_t outside = 0;
    for (const auto& p : cloud->points) {
      const double e = std::atan2(p.z(), std::hypot(p.x(), p.y()));
      if (e > top + 1e-3 || e < bottom - 1e-3 || p.norm() > spec.max_range + 1e-3) ++outside;
    }
    EXPECT_EQ(outside, 0u) << to_string(m);
    const double rays = static_cast<double>(spec.elevations_rad.size()) * spec.azimuth_steps;
    EXPECT_GT(cloud->size(), 0.3 * rays) << to_string(m);
    EXPECT_LT(cloud->size(), 0.99 * rays) << to_string(m);  // dropouts and sky
    for (float r : cloud->intensity) ASSERT_TRUE(r >= 0.f && r <= 1.f);
  }
}

TEST(Sim, GpsErrorIsWhatTheFilesSayAndTheOutageIsWorse) {
  TempDir dir;
  auto config = small(Scenario::kNoLoop, 300);
  config.frames = 300;
  // Only the GPS matters here: a tiny LiDAR keeps the test fast.
  config.lidar = LidarModel::kVlp16;
  simulate_drive(config, dir.path());
  const Dataset d = open_dataset(dir.path());
  const auto enu_truth = read_kitti_trajectory(dir / "groundtruth/poses_lidar_enu_kitti.txt");
  const EnuFrame frame(config.origin);
  const auto lines = read_lines(dir / "groundtruth/gps_error.txt");
  double sum_good = 0, sum_bad = 0;
  int good = 0, bad = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const auto v = *parse_numbers(lines[i + 1]);
    const Eigen::Vector3d error(v[1], v[2], v[3]);
    // Reported position = true position of the unit (LiDAR pose · lever arm) + the listed error.
    const Eigen::Vector3d unit = enu_truth.poses[i] * config.imu_in_lidar;
    const Eigen::Vector3d reported = frame.to_enu({d.gps[i].latitude, d.gps[i].longitude, d.gps[i].altitude});
    EXPECT_LT((reported - unit - error).norm(), 1e-3) << i;
    const bool degraded = v[4] > 0.5;
    EXPECT_EQ(degraded, d.gps[i].status < GpsStatus::kDifferential) << i;
    (degraded ? sum_bad : sum_good) += error.head<2>().squaredNorm();
    (degraded ? bad : good) += 1;
  }
  ASSERT_GT(bad, 10);
  const double rms_good = std::sqrt(sum_good / good), rms_bad = std::sqrt(sum_bad / bad);
  EXPECT_GT(rms_good, 0.05);
  EXPECT_LT(rms_good, 1.0);
  EXPECT_GT(rms_bad, 2.0 * rms_good);
  // The IMU orientation reported is the unit's: within a fraction of a degree of the truth.
  const Eigen::Matrix3d R = enu_truth.poses[100].linear();
  const Eigen::AngleAxisd diff(R.transpose() * d.imu[100].orientation->toRotationMatrix());
  EXPECT_LT(diff.angle(), 0.5 * M_PI / 180);
}

TEST(Sim, MotionDistortionBendsTheSweep) {
  TempDir a, b;
  auto config = small(Scenario::kNoLoop, 3);
  config.range_noise = 0;
  config.dropout = 0;
  simulate_drive(config, a.path());
  config.motion_distortion = true;
  simulate_drive(config, b.path());
  const auto still = read_kitti_bin(a / "velodyne_points/data/0000000001.bin");
  const auto moving = read_kitti_bin(b / "velodyne_points/data/0000000001.bin");
  // At ~8 m/s the start and end of a 0.1 s sweep are 0.4 m from the frame pose: clouds differ by that much.
  const NearestNeighbours nn(*still, 0.5);
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < moving->size(); i += 11) {
    const double dist = nn.distance(moving->points[i].cast<double>());
    if (dist < 1.0) sum += dist, ++n;
  }
  EXPECT_GT(sum / static_cast<double>(n), 0.05);
}

// The rolling sweep (issue 15): every point is where the sensor saw it, in its frame at the point's own time, and
// the drive folder carries those times (read back by the KITTI raw reader); the stamp is where the config says.
TEST(Sim, RollingSweepPointsAreInTheSensorFrameAtTheirOwnTimes) {
  for (const SweepStamp stamp : {SweepStamp::kStart, SweepStamp::kMiddle, SweepStamp::kEnd}) {
    TempDir dir;
    auto config = small(Scenario::kNoLoop, 6);
    config.range_noise = 0;
    config.dropout = 0;
    config.speed_mps = 15;
    config.rolling_sweep = true;
    config.sweep_stamp = stamp;
    simulate_drive(config, dir.path());
    const DrivePlan plan = plan_drive(config);
    const Dataset d = open_dataset(dir.path());
    const Scan scan = d.load_scan(3);
    ASSERT_EQ(scan.cloud->time.size(), scan.cloud->size());
    const auto [first, last] = std::minmax_element(scan.cloud->time.begin(), scan.cloud->time.end());
    const double f = stamp_fraction(stamp), sweep = 1.0 / config.rate_hz;
    EXPECT_NEAR(*first, -f * sweep, 1e-6);
    EXPECT_NEAR(*last, (1 - f) * sweep, sweep / 1000);
    std::size_t checked = 0;
    for (std::size_t i = 0; i < scan.cloud->size(); i += 97) {
      const Eigen::Isometry3d at = plan.path->lidar_pose(plan.times[3] + scan.cloud->time[i], true);
      const Eigen::Vector3d local = scan.cloud->points[i].cast<double>();
      const auto hit = plan.town.world->cast(at.translation(), at.linear() * local.normalized(), 200.0);
      ASSERT_TRUE(hit.has_value());
      EXPECT_NEAR(hit->range, local.norm(), 1e-3) << "point " << i;
      ++checked;
    }
    EXPECT_GT(checked, 500u);
    // Moved along the true motion (constant here: a straight street at constant speed), the points are where a
    // still sensor at the stamp sees them (core/filter/deskew.hpp).
    const Eigen::Isometry3d motion = plan.poses[2].inverse() * plan.poses[3];
    const PointCloud moved = deskew(*scan.cloud, constant_velocity_sweep(motion, 1.0 / config.rate_hz));
    double worst = 0;
    for (std::size_t i = 0; i < scan.cloud->size(); ++i) {
      const Eigen::Isometry3d at = plan.path->lidar_pose(plan.times[3] + scan.cloud->time[i], true);
      const Eigen::Vector3d exact = plan.poses[3].inverse() * at * scan.cloud->points[i].cast<double>();
      worst = std::max(worst, (exact - moved.points[i].cast<double>()).norm());
    }
    EXPECT_LT(worst, 2e-3) << to_string(stamp);
  }
}
