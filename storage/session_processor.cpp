#include "storage/session_processor.hpp"

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <set>
#include <nlohmann/json.hpp>

#include "core/config/config.hpp"
#include "core/map/map_products.hpp"
#include "core/pipeline/pipeline.hpp"
#include "storage/frontend_state_codec.hpp"
#include "storage/session_dataset.hpp"

namespace artslam::storage {

namespace {

// The dataset description, checked when the session was created (a store written before that check, or by
// hand, still gets a clear error).
SessionDataset dataset_of(const SessionInfo& info) {
  try {
    return parse_session_dataset(info.dataset, "session " + info.name + ": dataset");
  } catch (const std::invalid_argument& e) {
    throw StoreError(e.what(), StoreErrc::kInvalid);
  }
}

SlamConfig config_of(const SessionInfo& info) {
  SlamConfig config;
  if (!info.config.empty()) apply_yaml(config, info.config, "session " + info.name + " config");
  return config;
}

// The map a session is placed in (issue 17): the sessions recorded as its priors, or, on its first run, the
// map's done sessions in the map frame (recorded with the first results, so a resume joins the same map).
struct MapPriors {
  std::vector<SessionId> sessions;
  PriorMapConstPtr map;
  bool record = false;  // not yet stored
};

MapPriors map_priors(const MapStore& store, const SessionInfo& info) {
  MapPriors p;
  p.sessions = store.session_priors(info.id);
  if (p.sessions.empty() && !store.load_frontend_state(info.id)) {
    p.sessions = store.placed_sessions(info.map_id, info.id);
    p.record = !p.sessions.empty();
  }
  if (p.sessions.empty()) return p;
  auto map = std::make_shared<PriorMap>();
  for (const SessionId s : p.sessions)
    for (const KeyframeRecord& r : store.load_keyframes(s))
      map->keyframes.push_back(MapKeyframe{s, r.keyframe->id, r.keyframe->stamp, r.optimized, r.keyframe->cloud});
  map->georeferenced = store.get_map(info.map_id).origin.has_value();
  p.map = std::move(map);
  return p;
}

// What the pipeline emitted since the last step, gathered for one transaction. Thread safe: the pipeline calls
// it from its threads, the processor takes the batch from its own.
class BatchSink : public PipelineSink {
 public:
  void on_frame(const FramePose& f) override {
    std::lock_guard lock(mutex_);
    batch_.frames.push_back(f);
  }
  void on_keyframe(const KeyframeConstPtr& kf) override {
    // Stored as the front end made it, so that a resume finds it even before the back end took it; placed by
    // the latest correction the back end gave (its own pose follows with on_poses).
    std::lock_guard lock(mutex_);
    odom_.push_back(kf->odom);
    batch_.keyframes.push_back(KeyframeRecord{kf, correction_ * kf->odom, nullptr});
    ++keyframes;
  }
  void on_edge(const GraphEdge& e) override {
    std::lock_guard lock(mutex_);
    if (is_map_node(e.from)) {  // a loop to an earlier session's keyframe
      const MapKeyframe& m = map_->keyframes.at(map_index(e.from));
      batch_.cross_edges.push_back(
          CrossSessionEdge{*e.to, m.session, m.keyframe_id, relative_pose(e), e.information, e.fitness});
      ++cross_loops;
      return;
    }
    batch_.edges.push_back(e);
    if (e.kind == EdgeKind::kGps) gps_from_.insert(e.from), gps_priors = gps_from_.size();
  }
  void on_loop(const LoopClosure&) override { ++loops; }
  void on_poses(std::uint64_t first, const std::vector<Eigen::Isometry3d>& poses) override {
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < poses.size(); ++i) optimized_[first + i] = poses[i];
    const std::uint64_t last = first + poses.size() - 1;
    if (!poses.empty() && last < odom_.size()) correction_ = poses.back() * odom_[last].inverse();
  }
  void on_placed(const SessionPlacement& placed) override {
    std::lock_guard lock(mutex_);
    const MapKeyframe& m = map_->keyframes.at(placed.proposed.map_keyframe);
    PlacementRecord p;
    p.method = PlacementMethod::kLidar;
    p.keyframe_id = placed.proposed.query;
    p.confirmed_keyframe_id = placed.confirmed.query;
    p.map_session = m.session;
    p.map_keyframe_id = m.keyframe_id;
    p.fitness = placed.proposed.fitness;
    p.overlap = placed.proposed.overlap;
    p.scan_context_distance = placed.proposed.scan_context_distance;
    p.searches = placed.searches;
    batch_.placement = p;
  }
  void on_anchored(const EnuFrame& enu) override {
    std::lock_guard lock(mutex_);
    anchor_ = enu.origin();
  }

  void set_map(PriorMapConstPtr map) { map_ = std::move(map); }

  // Keyframes the processor resumed with (their odometry poses, by id).
  void resumed(const std::vector<KeyframeConstPtr>& keyframes_so_far) {
    std::lock_guard lock(mutex_);
    for (const auto& kf : keyframes_so_far) odom_.push_back(kf->odom);
    keyframes = keyframes_so_far.size();
  }

  // The batch so far (emptied): a keyframe made in it is stored with its latest pose, the others updated.
  ResultBatch take() {
    std::lock_guard lock(mutex_);
    ResultBatch out = std::move(batch_);
    batch_ = {};
    for (auto& k : out.keyframes)
      if (const auto it = optimized_.find(k.keyframe->id); it != optimized_.end()) k.optimized = it->second, optimized_.erase(it);
    for (const auto& [id, pose] : optimized_) out.optimized.push_back(KeyframePose{id, pose});
    optimized_.clear();
    return out;
  }
  std::optional<GeoPoint> take_anchor() {
    std::lock_guard lock(mutex_);
    auto a = anchor_;
    anchor_.reset();
    return a;
  }

  std::atomic<std::uint64_t> keyframes{0}, loops{0}, gps_priors{0}, cross_loops{0};

 private:
  std::mutex mutex_;
  PriorMapConstPtr map_;
  ResultBatch batch_;
  std::map<std::uint64_t, Eigen::Isometry3d> optimized_;
  std::vector<Eigen::Isometry3d> odom_;  // every keyframe's odometry pose, by id
  Eigen::Isometry3d correction_ = Eigen::Isometry3d::Identity();  // the back end's latest: map · odometry⁻¹
  std::set<std::uint64_t> gps_from_;
  std::optional<GeoPoint> anchor_;
};

bool empty(const ResultBatch& b) {
  return b.keyframes.empty() && b.edges.empty() && b.frames.empty() && b.optimized.empty() && b.cross_edges.empty() &&
         !b.placement;
}

}  // namespace

struct SessionProcessor::Impl {
  Impl(MapStore& s, SessionId id)
      : store(s),
        session(id),
        info(store.get_session(id)),
        dataset(dataset_of(info)),
        config(config_of(info)),
        priors(map_priors(store, info)),
        pipeline(config, DriveSetup{dataset.T_lidar_imu, store.get_map(info.map_id).origin, priors.map}, sink) {
    sink.set_map(priors.map);
    resume();
  }

  // Picks up what an earlier processor acknowledged: the sensors, the keyframes (into the back end again, which
  // takes the same decisions), the front end's state, and the last scan for the pre-tracker.
  void resume() {
    feed_sensors();
    const auto saved = store.load_frontend_state(session);
    if (!saved) return;
    const DecodedFrontEndState decoded = decode_frontend_state(saved->bytes);
    std::vector<KeyframeConstPtr> keyframes;
    for (const auto& record : store.load_keyframes(session)) keyframes.push_back(record.keyframe);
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
    sink.resumed(keyframes);
    pipeline.restore(state, previous ? &*previous : nullptr, keyframes);
    next_seq = state.next_seq;
    last_seq = saved->last_seq;
    processed = saved->last_seq ? *saved->last_seq + 1 : 0;
  }

  // GPS fixes and IMU samples stored since the last look (stamp order, read incrementally); once the upload
  // has finished, or sent as many as it said it would, the pipeline stops waiting for more.
  void feed_sensors() {
    if (!gps_closed) {
      const auto fixes = store.get_gps(session, last_gps);
      if (!fixes.empty()) last_gps = fixes.back().stamp, gps_seen += fixes.size();
      pipeline.add_gps(fixes);
    }
    if (!imu_closed) {
      const auto imu = store.get_imu(session, last_imu);
      if (!imu.empty()) last_imu = imu.back().stamp, imu_seen += imu.size();
      pipeline.add_imu(imu);
    }
    const bool uploaded = store.get_session(session).state != SessionState::kReceiving;
    if (!gps_closed && (uploaded || (dataset.gps_fixes && gps_seen >= *dataset.gps_fixes))) pipeline.close_gps(), gps_closed = true;
    if (!imu_closed && (uploaded || (dataset.imu_samples && imu_seen >= *dataset.imu_samples))) pipeline.close_imu(), imu_closed = true;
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
      pipeline.push(std::make_shared<const Scan>(std::move(scan)));
      if (!config.run.threaded) pipeline.run_until_idle();
      ++taken;
    }
    pipeline.run_until_idle();
    // Nothing new from the scans may still leave news: keyframes the sensors that came let the back end take.
    ResultBatch batch = sink.take();
    if (taken == 0 && empty(batch)) return 0;
    batch.frontend = FrontEndState{last_seq, encode_frontend_state(pipeline.frontend_state()), 0};
    persist(std::move(batch));
    processed += taken;
    processing_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    return taken;
  }

  // One transaction: what the pipeline emitted (and the front-end state that follows it); then the map's origin.
  void persist(ResultBatch batch) {
    batch.lease_owner = lease_owner;
    if (priors.record) batch.priors = priors.sessions;
    store.put_results(session, batch);
    priors.record = false;
    // A localisation-only session changes nothing of the map, its origin included.
    if (const auto anchor = sink.take_anchor(); anchor && !info.localize) store.set_map_origin(info.map_id, *anchor);
  }

  MapStore& store;
  SessionId session;
  SessionInfo info;
  SessionDataset dataset;
  SlamConfig config;
  MapPriors priors;
  BatchSink sink;
  Pipeline pipeline;

  std::optional<std::uint64_t> next_seq, last_seq;
  std::optional<double> last_gps, last_imu;
  std::uint64_t gps_seen = 0, imu_seen = 0;
  bool gps_closed = false, imu_closed = false;
  std::uint64_t processed = 0;
  double processing_s = 0;
  std::string lease_owner;  // fences every write (ResultBatch::lease_owner); "" = none
};

SessionProcessor::SessionProcessor(MapStore& store, SessionId session, std::string lease_owner)
    : impl_(std::make_unique<Impl>(store, session)) {
  impl_->lease_owner = std::move(lease_owner);
}

namespace {
bool lease_lost(const std::exception& e) {
  const auto* s = dynamic_cast<const StoreError*>(&e);
  return s && s->code() == StoreErrc::kLeaseLost;
}
}  // namespace
SessionProcessor::~SessionProcessor() = default;

std::size_t SessionProcessor::step(std::size_t max_scans) {
  try {
    return impl_->step(max_scans);
  } catch (const std::exception& e) {
    if (!lease_lost(e)) impl_->store.transition(impl_->session, SessionState::kFailed, e.what());
    throw;
  }
}

bool SessionProcessor::ready_to_finish() const {
  const SessionInfo info = impl_->store.get_session(impl_->session);
  return info.state == SessionState::kProcessing && impl_->store.pending_scans(impl_->session, 1).empty() &&
         impl_->store.missing_scans(impl_->session, 0, 0).empty();
}

void SessionProcessor::finish(const std::optional<std::filesystem::path>& products_dir) {
  Impl& d = *impl_;
  try {
    d.feed_sensors();
    d.pipeline.finish();
    d.persist(d.sink.take());
    if (products_dir) {
      const BackEnd& backend = d.pipeline.backend();
      std::vector<Eigen::Isometry3d> poses, scans;
      for (const auto& kf : backend.keyframes()) poses.push_back(backend.pose(kf->id));
      for (const auto& f : d.store.optimized_frame_poses(d.session)) scans.push_back(f.pose);
      const auto enu = backend.gps_usage().aligned ? backend.enu() : std::optional<EnuFrame>();
      write_map_products(*products_dir, map_products_input(backend.keyframes(), poses, scans, enu), d.config.map);
    }
    const GpsUsage gps = d.pipeline.backend().gps_usage();
    d.store.settle_placement(d.session, gps.aligned && !gps.ignored_for_map_frame);
    d.store.transition(d.session, SessionState::kDone);
  } catch (const std::exception& e) {
    if (!lease_lost(e)) d.store.transition(d.session, SessionState::kFailed, e.what());
    throw;
  }
}

std::map<EdgeKind, Chi2> SessionProcessor::chi2() const { return impl_->pipeline.backend().chi2(); }
GpsUsage SessionProcessor::gps_usage() const { return impl_->pipeline.backend().gps_usage(); }

SessionProgress SessionProcessor::progress() const {
  const SessionInfo info = impl_->store.get_session(impl_->session);
  SessionProgress p;
  p.state = info.state;
  p.scans_received = info.scans_received;
  p.scans_processed = impl_->processed;
  p.keyframes = impl_->sink.keyframes;
  p.loops = impl_->sink.loops;
  p.cross_session_loops = impl_->sink.cross_loops;
  p.gps_fixes_used = impl_->sink.gps_priors;
  p.scans_per_s = impl_->processing_s > 0 ? static_cast<double>(impl_->processed) / impl_->processing_s : 0.0;
  p.error = info.error;
  return p;
}

}  // namespace artslam::storage
