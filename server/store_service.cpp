#include "server/store_service.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "api/errors.hpp"
#include "api/validation.hpp"
#include "core/config/config.hpp"
#include "server/store_errors.hpp"
#include "storage/session_dataset.hpp"

// Maps, sessions and uploads (docs/api.md); the queries are in store_service_queries.cpp.

namespace artslam::server {

namespace {

// Back-pressure: how long a client should wait before sending more, from the session's processing rate.
int retry_after_for(std::uint64_t excess, double scans_per_s) {
  if (scans_per_s <= 0) return 5;
  return std::clamp(static_cast<int>(std::ceil(static_cast<double>(excess) / scans_per_s)), 1, 30);
}

// Holds one of the bounded upload slots (503 when none is free).
class InflightSlot {
 public:
  InflightSlot(std::atomic<int>& count, int limit, std::atomic<std::uint64_t>& refused) : count_(count) {
    if (count_.fetch_add(1) >= limit) {
      count_.fetch_sub(1);
      ++refused;
      throw api::unavailable("the server is storing " + std::to_string(limit) + " uploads already; retry shortly", 1);
    }
  }
  ~InflightSlot() { count_.fetch_sub(1); }
  InflightSlot(const InflightSlot&) = delete;
  InflightSlot& operator=(const InflightSlot&) = delete;

 private:
  std::atomic<int>& count_;
};

}  // namespace

std::shared_ptr<const void> StoreService::heavy_lease() {
  if (heavy_->fetch_add(1) >= options_.max_heavy_answers) {
    heavy_->fetch_sub(1);
    ++refused_heavy_;
    throw api::unavailable("the server is building or sending " + std::to_string(options_.max_heavy_answers) +
                               " large answers already; retry shortly",
                           1);
  }
  // Returned when the answer's last byte is sent (the routes hold it that long), from whichever thread.
  return std::shared_ptr<const void>(nullptr, [count = heavy_](const void*) { count->fetch_sub(1); });
}

StoreService::StoreService(storage::MapStore& store, SessionWorkers& workers, ServiceOptions options, Logger& log)
    : store_(store), workers_(workers), options_(std::move(options)), log_(log) {}

void StoreService::refuse_if_stopping() const {
  if (stopping_) throw api::unavailable("the server is shutting down; retry against its restart", 2);
}

storage::MapInfo StoreService::resolve_map(const std::string& ref) const {
  return answer_errors([&] {
    if (api::is_id_reference(ref)) return store_.get_map(std::stoll(ref));
    const auto m = store_.find_map(ref);
    if (!m) throw api::not_found("no map named '" + ref + "'");
    return *m;
  });
}

storage::SessionInfo StoreService::resolve_session(const storage::MapInfo& map, const std::string& ref) const {
  return answer_errors([&] {
    if (api::is_id_reference(ref)) {
      const auto s = store_.get_session(std::stoll(ref));
      if (s.map_id != map.id) throw api::not_found("map '" + map.name + "' has no session " + ref);
      return s;
    }
    const auto s = store_.find_session(map.id, ref);
    if (!s) throw api::not_found("map '" + map.name + "' has no session named '" + ref + "'");
    return *s;
  });
}

api::MapView StoreService::view_of(const storage::MapInfo& m) const {
  const storage::MapExtent extent = answer_errors([&] { return store_.map_extent(m.id); });
  api::MapView v{m.id, m.name, m.origin, m.created_at, m.sessions, extent.keyframes, std::nullopt};
  if (extent.bounds) v.bounds = api::EnuBox{extent.bounds->min, extent.bounds->max};
  return v;
}

api::SessionStatus StoreService::status_of(const storage::SessionInfo& s, const storage::MapInfo& map) const {
  api::SessionStatus st;
  st.id = s.id;
  st.map_id = s.map_id;
  st.map = map.name;
  st.name = s.name;
  st.state = std::string(storage::to_string(s.state));
  st.mode = s.localize ? "localize" : "map";
  st.expected_scans = s.expected_scans;
  st.scans_received = s.scans_received;
  st.scans_processed = s.frames;
  st.keyframes = s.keyframes;
  st.loops = s.loops;
  st.gps_fixes = s.gps_fixes;
  st.imu_samples = s.imu_samples;
  st.ground_truth = s.ground_truth;
  st.error = s.error;
  st.created_at = s.created_at;
  st.updated_at = s.updated_at;
  if (const auto p = workers_.progress(s.id)) st.scans_per_s = p->scans_per_s;
  st.cross_session_loops = s.cross_session_loops;
  st.trajectory_version = s.trajectory_version;
  if (const auto p = answer_errors([&] { return store_.get_placement(s.id); })) {
    api::SessionPlacementView v;
    v.method = std::string(storage::to_string(p->method));
    v.keyframe_id = p->keyframe_id;
    v.confirmed_keyframe_id = p->confirmed_keyframe_id;
    v.map_session_id = p->map_session;
    v.map_keyframe_id = p->map_keyframe_id;
    v.fitness = p->fitness;
    v.overlap = p->overlap;
    v.searches = p->searches;
    v.placed_at = p->placed_at;
    st.placement = v;
  }
  return st;
}

api::MapView StoreService::create_map(const api::CreateMapRequest& request) {
  refuse_if_stopping();
  return answer_errors([&] {
    if (store_.find_map(request.name)) throw api::conflict("a map named '" + request.name + "' exists");
    const auto m = store_.create_map(request.name, request.origin);
    log_.info("map " + std::to_string(m.id) + " '" + m.name + "' created");
    return view_of(m);
  });
}

std::vector<api::MapView> StoreService::list_maps() {
  return answer_errors([&] {
    std::vector<api::MapView> out;
    for (const auto& m : store_.list_maps()) out.push_back(view_of(m));
    return out;
  });
}

api::MapView StoreService::get_map(const std::string& map) { return view_of(resolve_map(map)); }

api::SessionStatus StoreService::create_session(const std::string& map, const api::CreateSessionRequest& request) {
  refuse_if_stopping();
  const auto m = resolve_map(map);
  return answer_errors([&] {
    if (store_.find_session(m.id, request.name))
      throw api::conflict("map '" + m.name + "' has a session named '" + request.name + "'");
    // The session's effective SLAM config: the server's, then the request's overlays, checked now so that
    // a bad key is this request's 400 and not a failure later on a worker.
    SlamConfig config = options_.base_config;
    for (std::size_t i = 0; i < request.config.size(); ++i)
      apply_yaml(config, request.config[i], "session config layer " + std::to_string(i));
    storage::parse_session_dataset(request.dataset, "new session: dataset");  // 400 naming the field
    storage::SessionSpec spec;
    spec.name = request.name;
    spec.config = to_yaml(config);
    spec.dataset = request.dataset;
    spec.keep_raw = request.keep_raw;
    spec.expected_scans = request.expected_scans;
    spec.localize = request.mode == "localize";
    const auto s = store_.create_session(m.id, spec);
    log_.info("session " + std::to_string(s.id) + " '" + s.name + "' created in map '" + m.name + "'");
    return status_of(s, m);
  });
}

std::vector<api::SessionStatus> StoreService::list_sessions(const std::string& map) {
  const auto m = resolve_map(map);
  return answer_errors([&] {
    std::vector<api::SessionStatus> out;
    for (const auto& s : store_.list_sessions(m.id)) out.push_back(status_of(s, m));
    return out;
  });
}

api::SessionStatus StoreService::get_session(const std::string& map, const std::string& session) {
  const auto m = resolve_map(map);
  return status_of(resolve_session(m, session), m);
}

namespace {

// A session a worker may be mapping cannot be deleted under it (the rule of MapService::delete_session).
void refuse_if_mapping(const storage::SessionInfo& s) {
  if (s.state == storage::SessionState::kProcessing)
    throw api::conflict("session '" + s.name + "' is being mapped; delete it once it is done or failed");
}

}  // namespace

void StoreService::delete_session(const std::string& map, const std::string& session) {
  refuse_if_stopping();
  const auto m = resolve_map(map);
  const auto s = resolve_session(m, session);
  refuse_if_mapping(s);
  if (!workers_.forget(s.id)) throw api::conflict("session '" + s.name + "' is being stepped this moment; retry");
  answer_errors([&] {
    store_.delete_session(s.id);
    store_.reclaim_space();
  });
  log_.info("session " + std::to_string(s.id) + " '" + s.name + "' deleted from map '" + m.name + "'");
}

void StoreService::delete_map(const std::string& map) {
  refuse_if_stopping();
  const auto m = resolve_map(map);
  const auto sessions = answer_errors([&] { return store_.list_sessions(m.id); });
  for (const auto& s : sessions) refuse_if_mapping(s);
  for (const auto& s : sessions)
    if (!workers_.forget(s.id)) throw api::conflict("session '" + s.name + "' is being stepped this moment; retry");
  answer_errors([&] {
    store_.delete_map(m.id);
    store_.reclaim_space();
  });
  log_.info("map " + std::to_string(m.id) + " '" + m.name + "' deleted with its " + std::to_string(sessions.size()) +
            " sessions");
}

api::SessionStatus StoreService::reprocess(const std::string& map, const std::string& session,
                                           const api::ReprocessRequest& request) {
  refuse_if_stopping();
  const auto m = resolve_map(map);
  const auto s = resolve_session(m, session);
  const auto info = answer_errors([&] {
    // The new overlays on the server's base config, checked now (a bad key is this request's 400); none: as before.
    std::string config = s.config;
    if (!request.config.empty()) {
      SlamConfig c = options_.base_config;
      for (std::size_t i = 0; i < request.config.size(); ++i)
        apply_yaml(c, request.config[i], "reprocess config layer " + std::to_string(i));
      config = to_yaml(c);
    }
    store_.reprocess_session(s.id, config);
    return store_.get_session(s.id);
  });
  log_.info("session " + std::to_string(s.id) + " '" + s.name + "': reprocessing");
  workers_.notify(s.id);
  return status_of(info, m);
}

api::PutScanResult StoreService::put_scan(const std::string& map, const std::string& session, const api::ScanUpload& scan) {
  refuse_if_stopping();
  const InflightSlot slot(inflight_, options_.max_inflight_uploads, refused_inflight_);
  const auto m = resolve_map(map);
  const auto s = resolve_session(m, session);
  if (options_.max_pending_scans > 0 && s.state == storage::SessionState::kReceiving) {
    const std::uint64_t pending = s.scans_received > s.frames ? s.scans_received - s.frames : 0;
    if (pending >= options_.max_pending_scans) {
      ++refused_pending_;
      workers_.notify(s.id);  // make sure a worker is on it
      const auto p = workers_.progress(s.id);
      throw api::too_many_requests("session '" + s.name + "' has " + std::to_string(pending) +
                                       " scans waiting to be processed (limit " +
                                       std::to_string(options_.max_pending_scans) + "); slow down",
                                   retry_after_for(pending + 1 - options_.max_pending_scans, p ? p->scans_per_s : 0));
    }
  }
  // A finished upload had no gaps (finish checks), so every seq below the count was stored, even if a done
  // session's raw scans are gone: a client re-sending one is told so.
  if ((s.state == storage::SessionState::kProcessing || s.state == storage::SessionState::kDone) &&
      scan.seq < s.scans_received) {
    ++scans_repeated_;
    return {false, scan.seq};
  }
  const bool stored = answer_errors([&] { return store_.put_scan(s.id, Scan{scan.seq, scan.stamp, scan.cloud}); });
  if (stored) {
    ++scans_stored_;
    scan_bytes_ += scan.body_bytes;
    workers_.notify(s.id);
  } else {
    ++scans_repeated_;
  }
  return {stored, scan.seq};
}

api::ScanInventory StoreService::scan_inventory(const std::string& map, const std::string& session,
                                                const api::InventoryPage& page) {
  const auto m = resolve_map(map);
  const auto s = resolve_session(m, session);
  return answer_errors([&] {
    const auto missing = store_.missing_scans(s.id, page.from, page.limit);
    api::ScanInventory inv;
    inv.received = s.scans_received;
    inv.expected = s.expected_scans;
    inv.missing_count = missing.count;
    inv.missing = missing.ranges;
    inv.more = missing.more;
    return inv;
  });
}

std::size_t StoreService::put_gps(const std::string& map, const std::string& session, const std::vector<GpsFix>& fixes) {
  refuse_if_stopping();
  const auto m = resolve_map(map);
  const auto s = resolve_session(m, session);
  if (s.state != storage::SessionState::kReceiving)
    throw api::conflict("session '" + s.name + "' is " + std::string(storage::to_string(s.state)) + ": it takes no more GPS");
  const std::size_t added = answer_errors([&] { return store_.put_gps(s.id, fixes); });
  gps_stored_ += added;
  if (added) workers_.notify(s.id);
  return added;
}

std::size_t StoreService::put_imu(const std::string& map, const std::string& session,
                                  const std::vector<ImuSample>& samples) {
  refuse_if_stopping();
  const auto m = resolve_map(map);
  const auto s = resolve_session(m, session);
  if (s.state != storage::SessionState::kReceiving)
    throw api::conflict("session '" + s.name + "' is " + std::string(storage::to_string(s.state)) + ": it takes no more IMU");
  const std::size_t added = answer_errors([&] { return store_.put_imu(s.id, samples); });
  imu_stored_ += added;
  return added;
}

api::SessionStatus StoreService::finish(const std::string& map, const std::string& session,
                                        const api::FinishRequest& request) {
  refuse_if_stopping();
  const auto m = resolve_map(map);
  auto s = resolve_session(m, session);
  // Idempotent: a session already past receiving is answered as it is (a client retrying its finish), and
  // one being mapped is handed to the workers again, in case it waits.
  if (s.state != storage::SessionState::kReceiving) {
    if (s.state == storage::SessionState::kProcessing) workers_.notify(s.id);
    return status_of(s, m);
  }
  answer_errors([&] {
    if (request.expected_scans && s.expected_scans != request.expected_scans) {
      // The rule: a finish may say how many scans the drive has, never fewer than were sent.
      const auto highest = store_.missing_scans(s.id, 0, 0).highest_received;
      if (highest && *request.expected_scans <= *highest)
        throw api::conflict("session '" + s.name + "' holds scans up to seq " + std::to_string(*highest) +
                            "; expected_scans " + std::to_string(*request.expected_scans) + " would drop some");
      store_.set_expected_scans(s.id, *request.expected_scans);
    }
    const auto missing = store_.missing_scans(s.id, 0, 10);
    if (!missing.empty()) {
      std::ostringstream list;
      for (std::size_t i = 0; i < missing.ranges.size(); ++i) {
        const auto& r = missing.ranges[i];
        list << (i ? ", " : "") << r.first;
        if (r.last > r.first) list << "-" << r.last;
      }
      if (missing.more) list << ", ...";
      throw api::conflict("session '" + s.name + "' cannot finish: " + std::to_string(missing.count) +
                          " scans are missing (" + list.str() + ")");
    }
    store_.transition(s.id, storage::SessionState::kProcessing);
  });
  log_.info("session " + std::to_string(s.id) + " '" + s.name + "': upload finished, " +
            std::to_string(s.scans_received) + " scans");
  workers_.notify(s.id);
  return status_of(answer_errors([&] { return store_.get_session(s.id); }), m);
}

api::Health StoreService::health() {
  api::Health h;
  h.status = stopping_ ? "stopping" : "ok";
  h.version = options_.version;
  h.uptime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  try {
    store_.list_maps();
    h.store = "ok";
  } catch (const std::exception& e) {
    h.status = "degraded";
    h.store = e.what();
  }
  return h;
}

std::string StoreService::metrics() {
  std::ostringstream out;
  const auto counter = [&](const char* name, const char* help, std::uint64_t v) {
    out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << " counter\n" << name << ' ' << v << '\n';
  };
  const auto gauge = [&](const char* name, const char* help, double v) {
    out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << " gauge\n" << name << ' ' << v << '\n';
  };
  counter("artslam_scans_received_total", "Scans stored (first copies).", scans_stored_);
  counter("artslam_scans_repeated_total", "Scan uploads of a seq already stored (answered, not stored again).",
          scans_repeated_);
  counter("artslam_scan_bytes_received_total", "Bytes of stored scan bodies.", scan_bytes_);
  counter("artslam_gps_fixes_received_total", "GPS fixes stored.", gps_stored_);
  counter("artslam_imu_samples_received_total", "IMU samples stored.", imu_stored_);
  out << "# HELP artslam_backpressure_total Uploads refused to slow a client down (it retries).\n"
         "# TYPE artslam_backpressure_total counter\n"
      << "artslam_backpressure_total{reason=\"pending_scans\"} " << refused_pending_ << '\n'
      << "artslam_backpressure_total{reason=\"inflight_uploads\"} " << refused_inflight_ << '\n'
      << "artslam_backpressure_total{reason=\"heavy_answers\"} " << refused_heavy_ << '\n';
  gauge("artslam_uploads_inflight", "Scan uploads being stored now (limits.max_inflight_uploads above: 503).",
        static_cast<double>(inflight_.load()));
  const WorkerStats w = workers_.stats();
  gauge("artslam_worker_queue_depth", "Sessions waiting for a worker.", static_cast<double>(w.queued));
  gauge("artslam_workers_busy", "Workers stepping a session now.", static_cast<double>(w.running));
  gauge("artslam_sessions_held", "Sessions whose pipeline is in memory.", static_cast<double>(w.held));
  counter("artslam_scans_processed_total", "Scans processed by the workers since start.", w.scans_processed);
  counter("artslam_sessions_finished_total", "Sessions finished since start.", w.finished);
  counter("artslam_sessions_failed_total", "Sessions failed since start.", w.failed);
  counter("artslam_pipelines_released_total", "Pipelines let go by sessions waiting for scans (they resume).", w.released);
  // Several processes on one store (docs/deployment.md): this process's side of the session leases.
  counter("artslam_lease_claims_refused_total", "Turns skipped: another process held the session's lease.",
          w.claims_refused);
  counter("artslam_leases_lost_total", "Sessions this process let go because another process took them over.",
          w.leases_lost);
  counter("artslam_lease_renewals_total", "Lease renewals of held sessions by the poller.", w.renewals);
  out << "# HELP artslam_sessions Sessions in the store, by state.\n# TYPE artslam_sessions gauge\n";
  try {
    for (const auto state : {storage::SessionState::kReceiving, storage::SessionState::kProcessing,
                             storage::SessionState::kDone, storage::SessionState::kFailed})
      out << "artslam_sessions{state=\"" << storage::to_string(state) << "\"} " << store_.list_sessions(state).size()
          << '\n';
  } catch (const std::exception& e) {
    log_.warn(std::string("metrics: cannot count sessions: ") + e.what());
  }
  gauge("artslam_uptime_seconds", "Seconds since the server started.",
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count());
  return out.str();
}

}  // namespace artslam::server
