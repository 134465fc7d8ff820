#include "core/pipeline/offline_run.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>

#include "core/io/io_error.hpp"
#include "core/pipeline/frontend.hpp"
#include "core/util/memory.hpp"

namespace artslam {

Trajectory OfflineRun::trajectory() const {
  Trajectory t;
  for (const auto& f : frames) t.stamps.push_back(f.stamp), t.poses.push_back(f.pose);
  return t;
}

Trajectory OfflineRun::keyframe_trajectory() const {
  Trajectory t;
  for (std::size_t i = 0; i < keyframes.size(); ++i)
    t.stamps.push_back(keyframes[i]->stamp), t.poses.push_back(keyframe_poses[i]);
  return t;
}

OfflineRun run_offline(const Dataset& dataset, const SlamConfig& config,
                       const std::function<void(std::size_t, std::size_t)>& progress) {
  OfflineRun run;
  const ExecutionMode mode = config.run.threaded ? ExecutionMode::kThreaded : ExecutionMode::kSequential;
  std::mutex mutex;
  std::atomic<std::size_t> done{0};
  const auto begin = std::chrono::steady_clock::now();
  {
    FrontEnd frontend(config, mode);
    auto frames_sub = frontend.frames.subscribe([&](const FramePoseConstPtr& f) {
      std::lock_guard lock(mutex);
      run.frames.push_back(*f);
      ++done;
    });
    auto keyframes_sub = frontend.keyframes.subscribe([&](const KeyframeConstPtr& kf) {
      std::lock_guard lock(mutex);
      run.keyframes.push_back(kf);
    });
    auto floors_sub = frontend.floors.subscribe([&](const FloorCoeffsConstPtr& f) {
      std::lock_guard lock(mutex);
      run.floors.push_back(*f);
    });
    for (std::size_t i = 0; i < dataset.size(); ++i) {
      CloudReadReport report;
      Scan scan;
      try {
        scan = dataset.load_scan(i, &report);
      } catch (const IoError& e) {
        run.unreadable.emplace_back(i, e.what());
        scan = Scan{i, dataset.stamps[i], std::make_shared<const PointCloud>()};
      }
      frontend.push(std::make_shared<const Scan>(std::move(scan)));
      run.dropped_nonfinite += report.dropped_nonfinite;
      if (mode == ExecutionMode::kSequential) frontend.run_until_idle();
      if (progress) progress(done, dataset.size());
    }
    frontend.finish();
    run.stages = frontend.stats();
  }
  // Keyframes carry the floor found in them (the floor stage ran after each keyframe was published).
  std::map<std::uint64_t, const FloorCoeffs*> floor_of;
  for (const auto& f : run.floors) floor_of[f.scan_seq] = &f;
  for (auto& kf : run.keyframes) {
    const auto it = floor_of.find(kf->scan_seq);
    if (kf->floor || it == floor_of.end()) continue;
    auto with_floor = std::make_shared<Keyframe>(*kf);
    with_floor->floor = *it->second;
    kf = with_floor;
  }
  // Back end: loops and the pose graph over the keyframes, then every scan follows its keyframe.
  BackEnd backend(config);
  for (const auto& kf : run.keyframes) backend.add(kf);
  backend.finish();
  run.loops = backend.loops();
  run.stages.push_back(StageStats{"loop", run.keyframes.size(), 0, 0, backend.loop_ms()});
  run.stages.push_back(StageStats{"graph", backend.graph_ms().size(), 0, 0, backend.graph_ms()});
  std::map<std::uint64_t, Eigen::Isometry3d> correction;  // keyframe id -> optimised · odometry⁻¹
  for (const auto& kf : run.keyframes) {
    run.keyframe_poses.push_back(backend.pose(kf->id));
    correction[kf->id] = run.keyframe_poses.back() * kf->odom.inverse();
  }
  run.odometry = run.frames;
  for (auto& f : run.frames) {
    const auto it = correction.find(f.keyframe_id);
    if (it != correction.end()) f.pose = it->second * f.pose;
  }
  run.processing_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  if (progress) progress(dataset.size(), dataset.size());
  // Floor results of parallel workers may arrive out of order.
  std::sort(run.floors.begin(), run.floors.end(), [](const auto& a, const auto& b) { return a.scan_seq < b.scan_seq; });
  run.peak_rss_mb = peak_rss_mb();
  return run;
}

}  // namespace artslam
