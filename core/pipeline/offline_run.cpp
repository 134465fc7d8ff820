#include "core/pipeline/offline_run.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>

#include "core/graph/scan_correction.hpp"
#include "core/io/io_error.hpp"
#include "core/pipeline/pipeline.hpp"
#include "core/util/memory.hpp"

namespace artslam {

Eigen::Isometry3d OfflineRun::T_map_first() const {
  return frames.empty() ? Eigen::Isometry3d::Identity() : frames.front().pose;
}

Trajectory OfflineRun::map_trajectory() const {
  Trajectory t;
  for (const auto& f : frames) t.stamps.push_back(f.stamp), t.poses.push_back(f.pose);
  return t;
}

Trajectory OfflineRun::trajectory() const {
  Trajectory t = map_trajectory();
  make_relative_to_first(t);
  return t;
}

Trajectory OfflineRun::keyframe_trajectory() const {
  Trajectory t;
  const Eigen::Isometry3d first_inv = T_map_first().inverse();
  for (std::size_t i = 0; i < keyframes.size(); ++i)
    t.stamps.push_back(keyframes[i]->stamp), t.poses.push_back(first_inv * keyframe_poses[i]);
  return t;
}

namespace {

// The run kept in memory: the front end's frames and keyframes as they come (the back end's results are read
// from it at the end).
class CollectingSink : public PipelineSink {
 public:
  explicit CollectingSink(OfflineRun& run) : run_(run) {}
  void on_frame(const FramePose& f) override {
    run_.odometry.push_back(f);
    ++done;
  }
  void on_keyframe(const KeyframeConstPtr& kf) override { run_.keyframes.push_back(kf); }
  std::atomic<std::size_t> done{0};

 private:
  OfflineRun& run_;
};

}  // namespace

void add_to_map(PriorMap& map, const OfflineRun& run, std::int64_t session) {
  for (std::size_t i = 0; i < run.keyframes.size(); ++i)
    map.keyframes.push_back(MapKeyframe{session, run.keyframes[i]->id, run.keyframes[i]->stamp, run.keyframe_poses[i],
                                        run.keyframes[i]->cloud});
  map.georeferenced = map.georeferenced || run.enu.has_value();
}

OfflineRun run_offline(const Dataset& dataset, const SlamConfig& config,
                       const std::function<void(std::size_t, std::size_t)>& progress, const OfflineMap& map) {
  OfflineRun run;
  CollectingSink sink(run);
  const auto begin = std::chrono::steady_clock::now();
  const double cpu_begin = cpu_seconds();
  DriveSetup setup;
  setup.T_lidar_imu = dataset.T_lidar_imu.value_or(Eigen::Isometry3d::Identity());
  setup.map_origin = map.origin;
  setup.prior_map = map.prior;
  Pipeline pipeline(config, setup, sink);
  // The GPS and IMU are known before the first scan: a keyframe never waits for them.
  if (config.graph.use_gps && !dataset.gps.empty() && !dataset.T_lidar_imu)
    run.gps_warnings.push_back("no IMU/GPS-to-LiDAR calibration: GPS positions taken at the LiDAR itself");
  pipeline.add_gps(dataset.gps);
  pipeline.close_gps();
  pipeline.add_imu(dataset.imu);
  pipeline.close_imu();
  for (std::size_t i = 0; i < dataset.size(); ++i) {
    CloudReadReport report;
    Scan scan;
    try {
      scan = dataset.load_scan(i, &report);
    } catch (const IoError& e) {
      run.unreadable.emplace_back(i, e.what());
      scan = Scan{i, dataset.stamps[i], std::make_shared<const PointCloud>()};
    }
    pipeline.push(std::make_shared<const Scan>(std::move(scan)));
    run.dropped_nonfinite += report.dropped_nonfinite;
    if (!config.run.threaded) pipeline.run_until_idle();
    if (progress) progress(sink.done, dataset.size());
  }
  pipeline.finish();
  run.stages = pipeline.stats();
  run.frontend_stall_ms = pipeline.frontend_stall_ms();

  const BackEnd& backend = pipeline.backend();
  run.gps_screen = pipeline.gps_screen();
  run.gps_warnings.insert(run.gps_warnings.end(), pipeline.gps_warnings().begin(), pipeline.gps_warnings().end());
  run.gps_usage = backend.gps_usage();
  run.chi2 = backend.chi2();
  if (run.gps_usage.aligned) run.enu = backend.enu();
  run.loops = backend.loops();
  run.placed = backend.placed();
  run.placement = backend.placement();
  std::vector<KeyframeAnchor> anchors;
  for (const auto& kf : run.keyframes) {
    run.keyframe_poses.push_back(backend.pose(kf->id));
    anchors.push_back(KeyframeAnchor{kf->scan_seq, kf->odom, run.keyframe_poses.back()});
    if (kf->floor) run.floors.push_back(*kf->floor);
  }
  run.frames = corrected_scan_poses(run.odometry, anchors);
  run.processing_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  run.processing_cpu_s = cpu_seconds() - cpu_begin;
  if (progress) progress(dataset.size(), dataset.size());
  run.peak_rss_mb = peak_rss_mb();
  return run;
}

}  // namespace artslam
