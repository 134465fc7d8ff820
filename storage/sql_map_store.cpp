#include "storage/sql_map_store.hpp"

#include <cmath>
#include <map>

#include "core/graph/scan_correction.hpp"
#include "storage/edge_repository.hpp"
#include "storage/frontend_repository.hpp"
#include "storage/keyframe_repository.hpp"
#include "storage/lease_repository.hpp"
#include "storage/map_graph_repository.hpp"
#include "storage/placement_repository.hpp"
#include "storage/map_repository.hpp"
#include "storage/region_query.hpp"
#include "storage/scan_inbox.hpp"
#include "storage/sensor_repository.hpp"
#include "storage/session_repository.hpp"
#include "storage/truth_repository.hpp"

namespace artslam::storage {

SqlMapStore::SqlMapStore(StoreOptions options, std::unique_ptr<SqlConnection> writer,
                         ConnectionPool::Opener open_reader, std::string location, ConnectionPool::Opener open_writer,
                         std::size_t max_writers)
    : options_(options),
      pool_(std::move(writer), std::move(open_reader), std::move(open_writer), max_writers),
      location_(std::move(location)) {}

std::string SqlMapStore::location() const { return location_; }
const StoreOptions& SqlMapStore::options() const { return options_; }

// --- Maps ------------------------------------------------------------------------------------------

MapInfo SqlMapStore::create_map(const std::string& name, std::optional<GeoPoint> origin) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  const MapId id = insert_map(w.db(), name, origin);
  MapInfo info = require_map(w.db(), id);
  tx.commit();
  return info;
}

std::optional<MapInfo> SqlMapStore::find_map(const std::string& name) const {
  auto r = pool_.reader();
  return select_map(r.db(), name);
}

MapInfo SqlMapStore::get_map(MapId map) const {
  auto r = pool_.reader();
  return require_map(r.db(), map);
}

std::vector<MapInfo> SqlMapStore::list_maps() const {
  auto r = pool_.reader();
  return select_maps(r.db());
}

bool SqlMapStore::set_map_origin(MapId map, const GeoPoint& origin) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  const bool set = update_map_origin(w.db(), map, origin);
  tx.commit();
  return set;
}

void SqlMapStore::delete_map(MapId map) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  for (const SessionInfo& s : select_sessions(w.db(), map)) delete_session_row(w.db(), s.id);
  delete_map_row(w.db(), map);
  tx.commit();
}

MapExtent SqlMapStore::map_extent(MapId map) const {
  auto r = pool_.reader();
  ReadTransaction snapshot(r.db());
  require_map(r.db(), map);
  return select_map_extent(r.db(), map);
}

// --- Sessions --------------------------------------------------------------------------------------

SessionInfo SqlMapStore::create_session(MapId map, const SessionSpec& spec) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  require_map(w.db(), map);
  const SessionId id = insert_session(w.db(), map, spec, options_.keep_raw);
  SessionInfo info = require_session(w.db(), id);
  tx.commit();
  return info;
}

std::optional<SessionInfo> SqlMapStore::find_session(MapId map, const std::string& name) const {
  auto r = pool_.reader();
  return select_session(r.db(), map, name);
}

SessionInfo SqlMapStore::get_session(SessionId session) const {
  auto r = pool_.reader();
  return require_session(r.db(), session);
}

std::vector<SessionInfo> SqlMapStore::list_sessions(MapId map) const {
  auto r = pool_.reader();
  ReadTransaction snapshot(r.db());
  require_map(r.db(), map);
  return select_sessions(r.db(), map);
}

std::vector<SessionInfo> SqlMapStore::list_sessions(SessionState state) const {
  auto r = pool_.reader();
  return select_sessions(r.db(), state);
}

bool SqlMapStore::transition(SessionId session, SessionState to, const std::string& error) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  const bool changed = update_session_state(w.db(), session, to, error);
  if (changed && to == SessionState::kDone) storage::request_map_optimization(w.db(), session);
  tx.commit();
  return changed;
}

void SqlMapStore::reprocess_session(SessionId session, const std::string& config) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  const SessionInfo s = require_session(w.db(), session);
  if (s.state != SessionState::kDone && s.state != SessionState::kFailed)
    throw StoreError(describe(s) + " is " + std::string(to_string(s.state)) + "; only a done or failed session is reprocessed",
                     StoreErrc::kConflict);
  if (s.scans_in_inbox < s.scans_received)
    throw StoreError(describe(s) + " keeps " + std::to_string(s.scans_in_inbox) + " of its " +
                         std::to_string(s.scans_received) + " raw scans (keep_raw was off): it cannot be reprocessed",
                     StoreErrc::kConflict);
  clear_placement(w.db(), session);
  clear_trajectory_versions(w.db(), session);
  clear_session_results(w.db(), session);
  update_session_config(w.db(), session, config);
  update_session_state(w.db(), session, SessionState::kProcessing, "");
  tx.commit();
}

void SqlMapStore::set_expected_scans(SessionId session, std::uint64_t count) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  require_session_head(w.db(), session);
  update_expected_scans(w.db(), session, count);
  tx.commit();
}

void SqlMapStore::restore_session_bookkeeping(SessionId session, std::uint64_t scans_received, double created_at,
                                              double updated_at) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  require_session_head(w.db(), session);
  auto q = w->cached("UPDATE sessions SET scans_received = ?, created_at = ?, updated_at = ? WHERE id = ?");
  q->bind(1, static_cast<std::int64_t>(scans_received)).bind(2, created_at).bind(3, updated_at).bind(4, session);
  q->run();
  tx.commit();
}

void SqlMapStore::delete_session(SessionId session) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  delete_session_row(w.db(), session);
  tx.commit();
}

// --- Scan inbox ------------------------------------------------------------------------------------

bool SqlMapStore::put_scan(SessionId session, const Scan& scan) {
  if (!std::isfinite(scan.stamp))
    throw StoreError("scan " + std::to_string(scan.seq) + ": the stamp is not finite", StoreErrc::kInvalid);
  static const PointCloud kEmpty;
  const PointCloud& cloud = scan.cloud ? *scan.cloud : kEmpty;
  const auto blob = encode_cloud_exact(cloud);  // as uploaded, bit for bit; outside the writer's lock
  auto w = pool_.writer();
  Transaction tx(w.db());
  const SessionHead s = require_session_head(w.db(), session);
  if (scan_exists(w.db(), session, scan.seq)) return false;  // idempotent: the first copy stands
  if (s.state != SessionState::kReceiving)
    throw StoreError(describe(s) + " is " + std::string(to_string(s.state)) + ": it accepts no new scans (scan " +
                         std::to_string(scan.seq) + ")",
                     StoreErrc::kConflict);
  const bool stored = insert_scan(w.db(), session, scan.seq, scan.stamp, cloud.size(), blob);
  tx.commit();
  return stored;
}

std::optional<Scan> SqlMapStore::get_scan(SessionId session, std::uint64_t seq) const {
  auto r = pool_.reader();
  return select_scan(r.db(), session, seq);
}

MissingScans SqlMapStore::missing_scans(SessionId session, std::uint64_t from, std::size_t limit) const {
  auto r = pool_.reader();
  ReadTransaction snapshot(r.db());
  const SessionInfo s = require_session(r.db(), session);
  return select_missing_seqs(r.db(), session, s.expected_scans, from, limit);
}

std::vector<Scan> SqlMapStore::pending_scans(SessionId session, std::size_t limit) const {
  auto r = pool_.reader();
  return select_pending_scans(r.db(), session, limit);
}

// --- GPS and IMU -----------------------------------------------------------------------------------

std::size_t SqlMapStore::put_gps(SessionId session, std::span<const GpsFix> fixes) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  require_session_head(w.db(), session);
  const std::size_t added = insert_gps(w.db(), session, fixes);
  tx.commit();
  return added;
}

std::vector<GpsFix> SqlMapStore::get_gps(SessionId session, std::optional<double> after) const {
  auto r = pool_.reader();
  return select_gps(r.db(), session, after);
}

std::size_t SqlMapStore::put_imu(SessionId session, std::span<const ImuSample> samples) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  require_session_head(w.db(), session);
  const std::size_t added = insert_imu(w.db(), session, samples);
  tx.commit();
  return added;
}

std::vector<ImuSample> SqlMapStore::get_imu(SessionId session, std::optional<double> after) const {
  auto r = pool_.reader();
  return select_imu(r.db(), session, after);
}

// --- Ground truth ----------------------------------------------------------------------------------

void SqlMapStore::put_ground_truth(SessionId session, const Trajectory& truth) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  require_session_head(w.db(), session);
  replace_ground_truth(w.db(), session, truth);
  touch_session(w.db(), session);
  tx.commit();
}

Trajectory SqlMapStore::get_ground_truth(SessionId session) const {
  auto r = pool_.reader();
  return select_ground_truth(r.db(), session);
}

// --- Pipeline results ------------------------------------------------------------------------------

void SqlMapStore::put_results(SessionId session, const ResultBatch& batch) {
  std::vector<EncodedKeyframe> encoded;  // outside the writer's lock
  encoded.reserve(batch.keyframes.size());
  for (const KeyframeRecord& k : batch.keyframes) encoded.push_back(encode_keyframe(k, options_.cloud));
  auto w = pool_.writer();
  Transaction tx(w.db());
  const SessionHead s = require_session_head(w.db(), session);
  if (!batch.lease_owner.empty()) require_lease(w.db(), session, batch.lease_owner);
  if (s.state == SessionState::kDone || s.state == SessionState::kFailed)
    throw StoreError(describe(s) + " is " + std::string(to_string(s.state)) +
                         ": its results are final (reprocess it to start over)",
                     StoreErrc::kConflict);
  upsert_keyframes(w.db(), s, encoded);
  update_optimized(w.db(), s, batch.optimized);
  upsert_edges(w.db(), session, batch.edges);
  if (batch.priors) insert_priors(w.db(), session, *batch.priors);
  upsert_cross_edges(w.db(), session, batch.cross_edges);
  if (batch.placement) upsert_placement(w.db(), session, *batch.placement);
  upsert_frame_poses(w.db(), session, batch.frames);
  if (batch.frontend) upsert_frontend_state(w.db(), session, *batch.frontend);
  touch_session(w.db(), session);
  tx.commit();
}

void SqlMapStore::put_keyframes(SessionId session, std::span<const KeyframeRecord> keyframes) {
  ResultBatch batch;
  batch.keyframes.assign(keyframes.begin(), keyframes.end());
  put_results(session, batch);
}

void SqlMapStore::update_optimized_poses(SessionId session, std::span<const KeyframePose> poses) {
  ResultBatch batch;
  batch.optimized.assign(poses.begin(), poses.end());
  put_results(session, batch);
}

void SqlMapStore::put_edges(SessionId session, std::span<const EdgeRecord> edges) {
  ResultBatch batch;
  batch.edges.assign(edges.begin(), edges.end());
  put_results(session, batch);
}

void SqlMapStore::put_frame_poses(SessionId session, std::span<const FramePose> frames) {
  ResultBatch batch;
  batch.frames.assign(frames.begin(), frames.end());
  put_results(session, batch);
}

void SqlMapStore::save_frontend_state(SessionId session, const FrontEndState& state) {
  ResultBatch batch;
  batch.frontend = state;
  put_results(session, batch);
}

std::optional<FrontEndState> SqlMapStore::load_frontend_state(SessionId session) const {
  auto r = pool_.reader();
  return select_frontend_state(r.db(), session);
}

std::optional<KeyframeRecord> SqlMapStore::get_keyframe(SessionId session, std::uint64_t id) const {
  auto r = pool_.reader();
  return select_keyframe(r.db(), session, id);
}

std::vector<KeyframeSummary> SqlMapStore::list_keyframes(SessionId session) const {
  auto r = pool_.reader();
  return select_keyframe_summaries(r.db(), session);
}

std::vector<KeyframeRecord> SqlMapStore::load_keyframes(SessionId session) const {
  auto r = pool_.reader();
  return select_keyframes(r.db(), session);
}

std::vector<EdgeRecord> SqlMapStore::get_edges(SessionId session) const {
  auto r = pool_.reader();
  return select_edges(r.db(), session);
}

std::vector<FramePose> SqlMapStore::get_frame_poses(SessionId session) const {
  auto r = pool_.reader();
  return select_frame_poses(r.db(), session);
}

std::vector<FramePose> SqlMapStore::optimized_frame_poses(SessionId session, std::optional<std::uint64_t> version) const {
  std::vector<FramePose> frames;
  std::vector<KeyframeAnchor> anchors;
  {
    auto r = pool_.reader();
    ReadTransaction snapshot(r.db());
    frames = select_frame_poses(r.db(), session);
    const auto summaries = select_keyframe_summaries(r.db(), session);
    const auto poses = version ? select_keyframe_poses(r.db(), session, *version) : std::vector<KeyframePose>{};
    for (std::size_t i = 0; i < summaries.size(); ++i)
      anchors.push_back(KeyframeAnchor{summaries[i].scan_seq, summaries[i].odom, version ? poses[i].pose : summaries[i].optimized});
  }
  return corrected_scan_poses(std::move(frames), anchors);
}

std::vector<LoopEdge> SqlMapStore::loop_edges(MapId map, std::optional<SessionId> session) const {
  auto r = pool_.reader();
  ReadTransaction snapshot(r.db());
  require_map(r.db(), map);
  return select_loop_edges(r.db(), map, session);
}

std::vector<SessionId> SqlMapStore::session_priors(SessionId session) const {
  auto r = pool_.reader();
  return select_priors(r.db(), session);
}

std::vector<SessionId> SqlMapStore::placed_sessions(MapId map, SessionId except) const {
  auto r = pool_.reader();
  return select_placed_done_sessions(r.db(), map, except);
}

std::optional<PlacementRecord> SqlMapStore::get_placement(SessionId session) const {
  auto r = pool_.reader();
  return select_placement(r.db(), session);
}

std::optional<PlacementMethod> SqlMapStore::settle_placement(SessionId session, bool gps_in_map_frame) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  const SessionInfo s = require_session(w.db(), session);
  if (const auto p = select_placement(w.db(), session)) return p->method;
  std::optional<PlacementMethod> method;
  if (gps_in_map_frame) {
    // Unless a session without GPS made its own frame the map's first (mapped beside this one, unseen).
    if (!map_has_first_session(w.db(), s.map_id)) method = PlacementMethod::kGps;
  } else if (!s.localize && select_priors(w.db(), session).empty() && !require_map(w.db(), s.map_id).origin &&
             !map_has_placed_session(w.db(), s.map_id)) {
    method = PlacementMethod::kFirst;
  }
  if (method) {
    PlacementRecord p;
    p.method = *method;
    upsert_placement(w.db(), session, p);
  }
  tx.commit();
  return method;
}

std::vector<CrossSessionEdge> SqlMapStore::get_cross_edges(SessionId session) const {
  auto r = pool_.reader();
  return select_cross_edges(r.db(), session);
}

std::vector<CrossSessionLoop> SqlMapStore::cross_session_loops(MapId map, std::optional<SessionId> session) const {
  auto r = pool_.reader();
  ReadTransaction snapshot(r.db());
  require_map(r.db(), map);
  return select_cross_loops(r.db(), map, session);
}

// --- Leases ----------------------------------------------------------------------------------------

bool SqlMapStore::claim_session(SessionId session, const std::string& owner, double seconds) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  const bool held = upsert_lease(w.db(), session, owner, seconds);
  tx.commit();
  return held;
}

bool SqlMapStore::release_session(SessionId session, const std::string& owner) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  const bool released = delete_lease(w.db(), session, owner);
  tx.commit();
  return released;
}

std::optional<SessionLease> SqlMapStore::session_lease(SessionId session) const {
  auto r = pool_.reader();
  return select_lease(r.db(), session);
}

std::vector<SessionId> SqlMapStore::unclaimed_sessions() const {
  auto r = pool_.reader();
  return select_unclaimed_sessions(r.db());
}

std::vector<LeaseEvent> SqlMapStore::lease_log(std::optional<SessionId> session) const {
  auto r = pool_.reader();
  return select_lease_log(r.db(), session);
}

// --- Region queries --------------------------------------------------------------------------------

namespace {

std::vector<KeyframeSummary> summaries(std::vector<BoxHit> hits) {
  std::vector<KeyframeSummary> out;
  out.reserve(hits.size());
  for (BoxHit& h : hits) out.push_back(std::move(h.summary));
  return out;
}

EnuFrame frame_of(const MapInfo& m) {
  if (!m.origin)
    throw StoreError("map '" + m.name + "' has no geodetic origin yet: WGS84 boxes need one", StoreErrc::kConflict);
  return EnuFrame(*m.origin);
}

}  // namespace

// --- The map-level graph -----------------------------------------------------------------------------

std::vector<MapOptimizationRecord> SqlMapStore::map_optimizations(MapId map) const {
  auto r = pool_.reader();
  return select_map_optimizations(r.db(), map, std::nullopt);
}

std::optional<MapOptimizationId> SqlMapStore::request_map_optimization(SessionId session) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  const SessionInfo info = require_session(w.db(), session);
  std::optional<MapOptimizationId> id;
  if (info.state == SessionState::kDone) id = storage::request_map_optimization(w.db(), session);
  tx.commit();
  return id;
}

std::vector<MapOptimizationRecord> SqlMapStore::runnable_map_optimizations(std::optional<MapId> map) const {
  auto r = pool_.reader();
  return select_runnable_map_optimizations(r.db(), map);
}

MapGraphInput SqlMapStore::map_graph(MapId map) const {
  auto r = pool_.reader();
  ReadTransaction snapshot(r.db());
  return select_map_graph(r.db(), map);
}

bool SqlMapStore::apply_map_optimization(MapOptimizationId id, std::int64_t graph_version, const MapGraphResult& result,
                                         const std::vector<std::pair<SessionId, CrossSessionEdge>>& links) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  const bool applied = storage::apply_map_optimization(w.db(), id, graph_version, result, links);
  tx.commit();
  return applied;
}

void SqlMapStore::close_map_optimization(MapOptimizationId id, MapOptimizationState state, const std::string& why) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  storage::close_map_optimization(w.db(), id, state, why);
  tx.commit();
}

bool SqlMapStore::place_late(MapOptimizationId id, SessionId session, const PlacementRecord& placement,
                             const std::vector<CrossSessionEdge>& edges, const Eigen::Isometry3d& T) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  const bool placed = storage::place_late(w.db(), id, session, placement, edges, T);
  tx.commit();
  return placed;
}

std::vector<TrajectoryVersion> SqlMapStore::trajectory_versions(SessionId session) const {
  auto r = pool_.reader();
  ReadTransaction snapshot(r.db());
  require_session_head(r.db(), session);
  return select_trajectory_versions(r.db(), session);
}

MapHistory SqlMapStore::map_history(MapId map) const {
  auto r = pool_.reader();
  ReadTransaction snapshot(r.db());
  return select_map_history(r.db(), map);
}

void SqlMapStore::restore_map_history(MapId map, const MapHistory& history) {
  auto w = pool_.writer();
  Transaction tx(w.db());
  storage::restore_map_history(w.db(), map, history);
  tx.commit();
}

std::vector<KeyframePose> SqlMapStore::keyframe_poses(SessionId session, std::optional<std::uint64_t> version) const {
  auto r = pool_.reader();
  ReadTransaction snapshot(r.db());
  const SessionInfo info = require_session(r.db(), session);
  return select_keyframe_poses(r.db(), session, version.value_or(info.trajectory_version));
}

std::vector<KeyframeSummary> SqlMapStore::keyframes_in_box(MapId map, const BBox& box,
                                                        std::optional<SessionId> session) const {
  auto r = pool_.reader();
  ReadTransaction snapshot(r.db());
  require_map(r.db(), map);
  return summaries(select_keyframes_in_box(r.db(), map, box, session));
}

std::vector<KeyframeSummary> SqlMapStore::keyframes_in_box(MapId map, const BBoxWgs84& box,
                                                        std::optional<SessionId> session) const {
  validate(box);
  auto r = pool_.reader();
  ReadTransaction snapshot(r.db());
  const EnuFrame frame = frame_of(require_map(r.db(), map));
  return summaries(select_keyframes_in_box(r.db(), map, enu_bounds(box, frame), session));
}

RegionPoints SqlMapStore::points_in_box(MapId map, const BBox& box, const PointsOptions& options) const {
  auto r = pool_.reader();
  ReadTransaction snapshot(r.db());
  require_map(r.db(), map);
  return read_points(r.db(), select_keyframes_in_box(r.db(), map, box, options.session), box, {}, options.voxel);
}

RegionPoints SqlMapStore::points_in_box(MapId map, const BBoxWgs84& box, const PointsOptions& options) const {
  validate(box);
  auto r = pool_.reader();
  ReadTransaction snapshot(r.db());
  const EnuFrame frame = frame_of(require_map(r.db(), map));
  const BBox enu = enu_bounds(box, frame);
  const auto inside = [&](const Eigen::Vector3d& p) { return box.contains(frame.to_geodetic(p)); };
  return read_points(r.db(), select_keyframes_in_box(r.db(), map, enu, options.session), enu, inside, options.voxel);
}

}  // namespace artslam::storage
