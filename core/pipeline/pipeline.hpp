#pragma once
#include <Eigen/Geometry>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/dispatch/executor.hpp"
#include "core/dispatch/stage.hpp"
#include "core/geo/gps_screen.hpp"
#include "core/pipeline/backend.hpp"
#include "core/pipeline/frontend.hpp"

namespace artslam {

// What the pipeline hands on as it runs: the offline run keeps it in memory, the store's session processor
// persists it a step at a time. The pipeline serialises the calls (they come from its threads, never two at
// once); none may call back into the pipeline.
class PipelineSink {
 public:
  virtual ~PipelineSink() = default;
  // The front end, in scan order: every scan's (odometry) pose, and every keyframe as it is made (with its
  // floor), before the back end has it.
  virtual void on_frame(const FramePose&) {}
  virtual void on_keyframe(const KeyframeConstPtr&) {}
  // The back end: every edge of the graph as it is added, every accepted loop (its edge comes with on_edge),
  // and keyframe poses in the map frame as they change: poses[i] is keyframe first_id + i (ids are 0, 1, ...
  // in order). A keyframe taken without an optimisation reports its own; an optimisation reports all.
  virtual void on_edge(const GraphEdge&) {}
  virtual void on_loop(const LoopClosure&) {}
  virtual void on_poses(std::uint64_t /*first_id*/, const std::vector<Eigen::Isometry3d>& /*poses*/) {}
  virtual void on_anchored(const EnuFrame&) {}  // GPS placed the map on the Earth (once)
  // Relocalisation placed the session in the map of earlier sessions (once; BackEnd). Its two loops to map
  // keyframes come with on_loop / on_edge, whose `from` is then a map node (core/types/prior_map.hpp).
  virtual void on_placed(const SessionPlacement&) {}
};

// What the pipeline knows of a drive before its first scan.
struct DriveSetup {
  Eigen::Isometry3d T_lidar_imu = Eigen::Isometry3d::Identity();  // X_lidar = T · X_imu (GPS antenna at the IMU)
  std::optional<GeoPoint> map_origin;  // the map's ENU origin, when an earlier session set it
  PriorMapConstPtr prior_map;          // the map's earlier sessions, to place this one in (BackEnd)
};

// ART-SLAM (paper Fig. 1), the one place its modules are wired:
//
//   scans ─► front end (pre-filter ∥ pre-tracker ─► tracker ─► floor detector) ─► frames ─────────────► sink
//                                                                              └► keyframes ─┐
//   GPS ─► causal screen ─► fixes ─┐                                                         │
//   IMU ───────────────────────────┴──────────────────────► sensor gate ◄────────────────────┘
//                                                              │ a keyframe and the fixes/IMU samples up to it
//                                                              ▼
//                                back end (loop detector, GPS/IMU association, pose graph) ─► keyframes,
//                                                            edges, loops, optimised poses, anchoring ─► sink
//
// The back end is a stage of its own, on its own thread when threaded: keyframes flow to it as they are made
// and the front end never waits for a loop search or an optimisation. The gate hands a keyframe on once the
// GPS and IMU streams are known past it (its stamp plus graph.gps_max_time_gap, resp. kImuMaxTimeGap), or have
// been closed, together with exactly the fixes and samples stamped up to there: the back end's decisions
// depend on the stamps alone, never on when the data arrived, so a drive read from files and the same drive
// uploaded to a server (GPS first, last, or interleaved) give the same graph. The front end also takes the IMU,
// to deskew scans whose points carry times: that uses the samples known when a scan reaches the tracker
// (core/pipeline/frontend.hpp), so there the IMU must come before the scans (as the offline run gives it).
class Pipeline {
 public:
  Pipeline(const SlamConfig& config, const DriveSetup& setup, PipelineSink& sink);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // Sensors in stamp order, as they arrive; each GPS fix is screened on arrival (core/geo/gps_screen.hpp).
  // Fixes and samples older than what was already handed to the back end are dropped (counted).
  void add_gps(const std::vector<GpsFix>& fixes);
  void add_imu(const std::vector<ImuSample>& samples);
  // No more GPS (resp. IMU) will come, or the drive has none: keyframes stop waiting for it.
  void close_gps();
  void close_imu();

  // Scans in order with consecutive seqs (FrontEnd::push). Threaded: returns once queued.
  void push(ScanConstPtr scan);
  // Processes everything pushed so far, back end included (sequential mode does the work here).
  void run_until_idle();
  // Closes the sensors, hands every keyframe on, the back end's final optimisation; stops the threads.
  void finish();

  // Resume (storage's session recorder): before the first push, the front end's saved state with the last
  // scan's raw copy, and the keyframes made so far, which the back end takes again (its decisions are the same
  // for the same inputs, so what it tells the sink again is what it told before).
  // Feed the sensors known so far first, as before the first push.
  void restore(const FrontEnd::State& state, const Scan* previous_raw, const std::vector<KeyframeConstPtr>& keyframes);
  FrontEnd::State frontend_state() const { return frontend_.state(); }

  // Read when idle (after run_until_idle or finish).
  const BackEnd& backend() const { return backend_; }
  // Front-end stages, "backend", then "deskew" (when scans were; inside the tracker's time), "loop" and "graph".
  std::vector<StageStats> stats() const;
  const GpsScreenStats& gps_screen() const { return screen_.stats(); }
  const std::vector<std::string>& gps_warnings() const { return screen_.warnings(); }
  std::size_t late_sensor_samples() const { return late_; }  // dropped: older than what the back end had
  double frontend_stall_ms() const;  // time the tracker spent handing keyframes on (the front end's wait)

 private:
  struct BackEndItem {
    KeyframeConstPtr keyframe;  // null: the final item (finish)
    std::vector<GpsFix> fixes;
    std::vector<ImuSample> imu;
  };
  void on_keyframe(const KeyframeConstPtr& kf);
  void release_ready(bool all);  // needs gate_mutex_
  void run_backend(const BackEndItem& item);
  void emit_backend_results();

  SlamConfig config_;
  PipelineSink& sink_;
  std::mutex sink_mutex_;

  // Gate: what waits for the sensors, and the sensors that wait for keyframes.
  mutable std::mutex gate_mutex_;
  GpsScreen screen_;
  std::deque<KeyframeConstPtr> waiting_;
  std::deque<GpsFix> fixes_;
  std::deque<ImuSample> imu_;
  bool gps_closed_ = false, imu_closed_ = false;
  double imu_until_ = -1e300;
  double handed_until_gps_ = -1e300, handed_until_imu_ = -1e300;  // stamps already given to the back end
  std::size_t late_ = 0;
  double stall_ms_ = 0;

  // Back end state, touched only by the back-end stage.
  BackEnd backend_;
  std::size_t optimizations_seen_ = 0, loops_seen_ = 0, keyframes_seen_ = 0;
  bool anchored_ = false, placed_reported_ = false;

  Executor executor_;
  FrontEnd frontend_;
  Subscription frames_sub_, keyframes_sub_;
  Stage<BackEndItem> backend_stage_;
};

}  // namespace artslam
