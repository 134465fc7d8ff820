#include "storage/session_processor.hpp"

#include <chrono>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/config/config.hpp"
#include "core/geo/gps_screen.hpp"
#include "core/map/map_products.hpp"
#include "core/pipeline/backend.hpp"
#include "core/pipeline/frontend.hpp"
#include "storage/frontend_state_codec.hpp"

namespace artslam::storage {

namespace {

// The IMU/GPS-to-LiDAR calibration the uploader gave in the session's dataset description:
// {"T_lidar_imu": [16 numbers, row-major]} (X_lidar = T · X_imu). Identity when absent.
Eigen::Isometry3d lidar_from_imu(const SessionInfo& info) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (info.dataset.empty()) return T;
  const auto j = nlohmann::json::parse(info.dataset, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("T_lidar_imu")) return T;
  const auto& m = j["T_lidar_imu"];
  if (!m.is_array() || m.size() != 16)
    throw StoreError("session " + info.name + ": dataset T_lidar_imu must be 16 numbers, row-major", StoreErrc::kInvalid);
  for (int i = 0; i < 16; ++i) {
    if (!m[static_cast<std::size_t>(i)].is_number())
      throw StoreError("session " + info.name + ": dataset T_lidar_imu holds a non-number", StoreErrc::kInvalid);
    T.matrix()(i / 4, i % 4) = m[static_cast<std::size_t>(i)].get<double>();
  }
  return T;
}

SlamConfig config_of(const SessionInfo& info) {
  SlamConfig config;
  if (!info.config.empty()) apply_yaml(config, info.config, "session " + info.name + " config");
  return config;
}

}  // namespace

struct SessionProcessor::Impl {
  Impl(MapStore& s, SessionId id)
      : store(s),
        session(id),
        info(store.get_session(id)),
        config(config_of(info)),
        frontend(config, config.run.threaded ? ExecutionMode::kThreaded : ExecutionMode::kSequential),
        backend(config, lidar_from_imu(info), store.get_map(info.map_id).origin) {
    frames_sub = frontend.frames.subscribe([this](const FramePoseConstPtr& f) {
      std::lock_guard lock(mutex);
      step_frames.push_back(*f);
    });
    keyframes_sub = frontend.keyframes.subscribe([this](const KeyframeConstPtr& kf) {
      std::lock_guard lock(mutex);
      step_keyframes.push_back(kf);
    });
    floors_sub = frontend.floors.subscribe([this](const FloorCoeffsConstPtr& f) {
      std::lock_guard lock(mutex);
      step_floors[f->scan_seq] = *f;
    });
    resume();
  }

  // Picks up what an earlier processor acknowledged: the keyframes (into the back end again, which finds the
  // same loops), the front end's state, and the last scan for the pre-tracker.
  void resume() {
    feed_sensors();
    const auto saved = store.load_frontend_state(session);
    if (!saved) return;
    const DecodedFrontEndState decoded = decode_frontend_state(saved->bytes);
    for (const auto& record : store.load_keyframes(session)) {
      keyframes.push_back(record.keyframe);
      add_to_backend(record.keyframe);
    }
    FrontEnd::State state = decoded.state;
    if (decoded.keyframe_id) {
      for (const auto& kf : keyframes)
        if (kf->id == *decoded.keyframe_id) state.tracker.keyframe = kf;
      if (!state.tracker.keyframe)
        throw StoreError("session " + info.name + ": front-end state names keyframe " +
                             std::to_string(*decoded.keyframe_id) + ", which is not stored",
                         StoreErrc::kBadFile);
    }
    std::optional<Scan> previous;
    if (saved->last_seq) previous = store.get_scan(session, *saved->last_seq);
    frontend.restore(state, previous ? &*previous : nullptr);
    next_seq = state.next_seq;
    processed = saved->last_seq ? *saved->last_seq + 1 : 0;
    optimizations_seen = backend.graph_ms().size();
    loops_seen = backend.loops().size();
  }

  // New GPS fixes (screened together with the earlier ones) and IMU samples go to the back end.
  void feed_sensors() {
    const auto fixes = store.get_gps(session);
    if (fixes.size() != gps_seen) {
      gps_seen = fixes.size();
      std::vector<GpsFix> fresh;
      for (const auto& f : screen_gps(fixes, config.graph.gps_max_jump))
        if (!last_gps_stamp || f.stamp > *last_gps_stamp) fresh.push_back(f);
      if (!fresh.empty()) last_gps_stamp = fresh.back().stamp;
      backend.add_gps(fresh);
    }
    const auto imu = store.get_imu(session);
    if (imu.size() != imu_seen) {
      std::vector<ImuSample> fresh(imu.begin() + static_cast<std::ptrdiff_t>(imu_seen), imu.end());
      imu_seen = imu.size();
      backend.add_imu(fresh);
    }
  }

  void add_to_backend(const KeyframeConstPtr& kf) {
    if (!backend_keyframes.empty()) {
      const KeyframeConstPtr& prev = backend_keyframes.back();
      pending_edges.push_back(relative_edge(EdgeType::kOdometry, prev->id, kf->id, prev->odom.inverse() * kf->odom,
                                            backend.odometry_information()));
    }
    backend.add(kf);
    backend_keyframes.push_back(kf);
  }

  std::size_t step(std::size_t max_scans) {
    const auto begin = std::chrono::steady_clock::now();
    feed_sensors();
    std::vector<Scan> scans = store.pending_scans(session, max_scans);
    std::size_t taken = 0;
    for (auto& scan : scans) {
      if (next_seq && scan.seq != *next_seq) break;  // a gap: wait for the missing scan
      if (!next_seq && scan.seq != 0) break;
      next_seq = scan.seq + 1;
      last_seq = scan.seq;
      frontend.push(std::make_shared<const Scan>(std::move(scan)));
      if (!config.run.threaded) frontend.run_until_idle();
      ++taken;
    }
    if (taken == 0) return 0;
    frontend.run_until_idle();

    ResultBatch batch;
    {
      std::lock_guard lock(mutex);
      batch.frames = std::move(step_frames);
      step_frames.clear();
      for (auto kf : step_keyframes) {
        if (const auto f = step_floors.find(kf->scan_seq); f != step_floors.end() && !kf->floor) {
          auto with_floor = std::make_shared<Keyframe>(*kf);
          with_floor->floor = f->second;
          kf = with_floor;
        }
        keyframes.push_back(kf);
        add_to_backend(kf);
        batch.keyframes.push_back(KeyframeRecord{kf, backend.pose(kf->id), nullptr});
      }
      step_keyframes.clear();
      step_floors.clear();
    }
    take_new_loops();
    batch.edges = std::move(pending_edges);
    pending_edges.clear();
    collect_optimized(batch);
    batch.frontend = FrontEndState{last_seq, encode_frontend_state(frontend.state()), 0};
    store.put_results(session, batch);
    anchor_map();
    processed += taken;
    processing_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    return taken;
  }

  // Loops the back end accepted since the last call become edges of the next batch.
  void take_new_loops() {
    for (std::size_t i = loops_seen; i < backend.loops().size(); ++i) pending_edges.push_back(loop_edge(backend.loops()[i]));
    loops_seen = backend.loops().size();
  }

  // After an optimisation every keyframe may have moved: all their poses go with the batch.
  void collect_optimized(ResultBatch& batch) {
    if (backend.graph_ms().size() == optimizations_seen && !anchored_now()) return;
    optimizations_seen = backend.graph_ms().size();
    std::map<std::uint64_t, bool> in_batch;
    for (const auto& r : batch.keyframes) in_batch[r.keyframe->id] = true;
    for (const auto& kf : keyframes)
      if (!in_batch.count(kf->id)) batch.optimized.push_back(KeyframePose{kf->id, backend.pose(kf->id)});
  }

  bool anchored_now() const { return backend.enu() && !map_anchored; }

  // The first session that places the map on the Earth sets its origin; later ones share it.
  void anchor_map() {
    if (!backend.enu() || map_anchored) return;
    store.set_map_origin(info.map_id, backend.enu()->origin());
    map_anchored = true;
  }

  MapStore& store;
  SessionId session;
  SessionInfo info;
  SlamConfig config;
  FrontEnd frontend;
  BackEnd backend;
  std::mutex mutex;  // the notifiers may call from front-end threads
  std::vector<FramePose> step_frames;
  std::vector<KeyframeConstPtr> step_keyframes;
  std::map<std::uint64_t, FloorCoeffs> step_floors;
  Subscription frames_sub, keyframes_sub, floors_sub;

  std::vector<KeyframeConstPtr> keyframes, backend_keyframes;
  std::vector<EdgeRecord> pending_edges;
  std::optional<std::uint64_t> next_seq, last_seq;
  std::optional<double> last_gps_stamp;
  std::size_t gps_seen = 0, imu_seen = 0, optimizations_seen = 0, loops_seen = 0;
  std::uint64_t processed = 0;
  double processing_s = 0;
  bool map_anchored = false;
};

SessionProcessor::SessionProcessor(MapStore& store, SessionId session)
    : impl_(std::make_unique<Impl>(store, session)) {}
SessionProcessor::~SessionProcessor() = default;

std::size_t SessionProcessor::step(std::size_t max_scans) {
  try {
    return impl_->step(max_scans);
  } catch (const std::exception& e) {
    impl_->store.transition(impl_->session, SessionState::kFailed, e.what());
    throw;
  }
}

bool SessionProcessor::ready_to_finish() const {
  const SessionInfo info = impl_->store.get_session(impl_->session);
  return info.state == SessionState::kProcessing && impl_->store.pending_scans(impl_->session, 1).empty() &&
         impl_->store.missing_scans(impl_->session).empty();
}

void SessionProcessor::finish(const std::optional<std::filesystem::path>& products_dir) {
  Impl& d = *impl_;
  try {
    d.feed_sensors();
    d.backend.finish();
    ResultBatch batch;
    for (const auto& kf : d.keyframes) batch.optimized.push_back(KeyframePose{kf->id, d.backend.pose(kf->id)});
    d.take_new_loops();
    batch.edges = std::move(d.pending_edges);
    d.pending_edges.clear();
    d.store.put_results(d.session, batch);
    d.anchor_map();
    if (products_dir) {
      std::vector<Eigen::Isometry3d> poses, scans;
      for (const auto& kf : d.keyframes) poses.push_back(d.backend.pose(kf->id));
      for (const auto& f : d.store.optimized_frame_poses(d.session)) scans.push_back(f.pose);
      const auto input = map_products_input(d.keyframes, poses, scans,
                                            d.backend.enu() ? d.backend.enu() : std::optional<EnuFrame>());
      write_map_products(*products_dir, input, d.config.map);
    }
    d.store.transition(d.session, SessionState::kDone);
  } catch (const std::exception& e) {
    d.store.transition(d.session, SessionState::kFailed, e.what());
    throw;
  }
}

SessionProgress SessionProcessor::progress() const {
  const SessionInfo info = impl_->store.get_session(impl_->session);
  SessionProgress p;
  p.state = info.state;
  p.scans_received = info.scans_received;
  p.scans_processed = impl_->processed;
  p.keyframes = impl_->keyframes.size();
  p.loops = impl_->backend.loops().size();
  p.gps_fixes_used = impl_->backend.gps_usage().priors;
  p.scans_per_s = impl_->processing_s > 0 ? static_cast<double>(impl_->processed) / impl_->processing_s : 0.0;
  p.error = info.error;
  return p;
}

}  // namespace artslam::storage
