#pragma once
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/io/trajectory_io.hpp"
#include "core/types/scan.hpp"
#include "core/types/sensors.hpp"
#include "storage/cloud_codec.hpp"
#include "storage/records.hpp"
#include "storage/store_error.hpp"

namespace artslam::storage {

struct StoreOptions {
  bool create_if_missing = true;  // false: a missing file is StoreError(kNotFound) (exports, queries)
  bool keep_raw = false;          // default for new sessions: keep raw scans once the session is done
  CloudCodecOptions cloud;        // quantum and intensity width of stored clouds (scans and keyframes)
  int busy_timeout_ms = 5000;     // how long a write waits for another process holding the file
  int writers = 4;                // PostgreSQL: connections writing at once (SQLite has one writer)
};

// The map store (DESIGN §6, docs/storage.md): maps, their sessions, each session's scan inbox, GPS and IMU
// records, keyframes with compressed clouds, pose-graph edges, per-scan poses and front-end state, and a
// spatial index of keyframe bounds for region queries. Every user of the store (server, workers, exports, CLI)
// takes this interface; the implementation is chosen by the store's location (open_map_store.hpp): SQLite
// (one file, the embedded default; sqlite_map_store.hpp).
//
// Every implementation keeps these promises:
// Thread safety: every method may be called from any thread, concurrently; reads see the last committed state.
// Durability: a method that writes returns only after its transaction committed durably; what it
// acknowledged survives a crash or power loss. Every multi-row change is one transaction.
// Errors: StoreError with a StoreErrc (kNotFound, kConflict, kInvalid, kBadFile, kSqlite) and a message
// naming the map, session, keyframe or file.
class MapStore {
 public:
  virtual ~MapStore() = default;

  // Where the store is, for messages and reports (a file path, a URL without its password).
  virtual std::string location() const = 0;
  virtual const StoreOptions& options() const = 0;

  // --- Maps -----------------------------------------------------------------------------------------
  // kConflict if the name is taken.
  virtual MapInfo create_map(const std::string& name, std::optional<GeoPoint> origin = {}) = 0;
  virtual std::optional<MapInfo> find_map(const std::string& name) const = 0;
  virtual MapInfo get_map(MapId map) const = 0;  // kNotFound
  virtual std::vector<MapInfo> list_maps() const = 0;
  // Sets the origin of the map's ENU frame once (its first good GPS fix): true if set now, false if the
  // map already had exactly this origin, kConflict if it had another (moving it would move every pose).
  virtual bool set_map_origin(MapId map, const GeoPoint& origin) = 0;
  // The map and everything in it: sessions, scans, keyframes, their index rows, edges, ground truth.
  virtual void delete_map(MapId map) = 0;
  // Its keyframe count and map-frame box (kNotFound for an unknown map).
  virtual MapExtent map_extent(MapId map) const = 0;

  // --- Sessions -------------------------------------------------------------------------------------
  virtual SessionInfo create_session(MapId map, const SessionSpec& spec) = 0;  // state receiving; kConflict if the name is taken
  virtual std::optional<SessionInfo> find_session(MapId map, const std::string& name) const = 0;
  virtual SessionInfo get_session(SessionId session) const = 0;  // kNotFound
  virtual std::vector<SessionInfo> list_sessions(MapId map) const = 0;
  // Sessions in a state across all maps (e.g. `processing` ones to resume after a restart).
  virtual std::vector<SessionInfo> list_sessions(SessionState state) const = 0;
  // Moves along the state machine (storage/session_state.hpp); kConflict names both states when the step
  // is not allowed. Returns false (and changes nothing) when already in `to`. `error` is recorded when
  // going to failed. Going to done drops the raw scans unless the session keeps them (keep_raw), in the
  // same transaction.
  virtual bool transition(SessionId session, SessionState to, const std::string& error = "") = 0;
  // done | failed -> processing with a new config: results (keyframes, edges, poses, front-end state) are
  // cleared so the pipeline starts over from the inbox. kConflict unless every received scan is still in it.
  virtual void reprocess_session(SessionId session, const std::string& config) = 0;
  virtual void set_expected_scans(SessionId session, std::uint64_t count) = 0;
  // Sets what the store keeps by itself (received count, creation and update times), for a copy of a session
  // from another store (copy_store.hpp); nothing else writes these.
  virtual void restore_session_bookkeeping(SessionId session, std::uint64_t scans_received, double created_at,
                                           double updated_at) = 0;
  virtual void delete_session(SessionId session) = 0;

  // --- Scan inbox -----------------------------------------------------------------------------------
  // Stores a raw upload. Idempotent: true if stored now, false if this seq was already stored (the first
  // copy stands). New seqs are accepted only while the session is receiving (kConflict otherwise).
  virtual bool put_scan(SessionId session, const Scan& scan) = 0;
  virtual std::optional<Scan> get_scan(SessionId session, std::uint64_t seq) const = 0;
  // Seqs not received, from 0 up to expected_scans (or the highest received): what an upload must resend, as
  // ranges from `from`, at most `limit` of them (scan_inbox.hpp).
  virtual MissingScans missing_scans(SessionId session, std::uint64_t from = 0,
                                     std::size_t limit = std::numeric_limits<std::size_t>::max()) const = 0;
  // Stored scans that have no frame pose yet, in seq order, at most `limit`: the pipeline's next input.
  virtual std::vector<Scan> pending_scans(SessionId session, std::size_t limit) const = 0;

  // --- GPS and IMU (idempotent per stamp: a re-sent batch stores nothing twice) -----------------------
  virtual std::size_t put_gps(SessionId session, std::span<const GpsFix> fixes) = 0;  // returns how many were new
  // In stamp order; with `after`, only those stamped later (an incremental reader's next part).
  virtual std::vector<GpsFix> get_gps(SessionId session, std::optional<double> after = {}) const = 0;
  virtual std::size_t put_imu(SessionId session, std::span<const ImuSample> samples) = 0;
  virtual std::vector<ImuSample> get_imu(SessionId session, std::optional<double> after = {}) const = 0;

  // --- Ground truth (an input: kept through a reprocess, gone with its session) ---------------------
  // Replaces the session's truth in any state: pose i is the truth of scan seq i (LiDAR frame).
  virtual void put_ground_truth(SessionId session, const Trajectory& truth) = 0;
  virtual Trajectory get_ground_truth(SessionId session) const = 0;  // empty when none; no stamps

  // --- Pipeline results (each call one transaction; re-putting the same item overwrites it) ----------
  // Accepted while the session is receiving or processing; a done or failed session's results are final
  // (kConflict).
  virtual void put_results(SessionId session, const ResultBatch& batch) = 0;
  virtual void put_keyframes(SessionId session, std::span<const KeyframeRecord> keyframes) = 0;
  virtual void update_optimized_poses(SessionId session, std::span<const KeyframePose> poses) = 0;  // kNotFound for unknown ids
  virtual void put_edges(SessionId session, std::span<const EdgeRecord> edges) = 0;
  virtual void put_frame_poses(SessionId session, std::span<const FramePose> frames) = 0;
  virtual void save_frontend_state(SessionId session, const FrontEndState& state) = 0;

  virtual std::optional<FrontEndState> load_frontend_state(SessionId session) const = 0;
  virtual std::optional<KeyframeRecord> get_keyframe(SessionId session, std::uint64_t id) const = 0;
  virtual std::vector<KeyframeSummary> list_keyframes(SessionId session) const = 0;  // in id order
  virtual std::vector<KeyframeRecord> load_keyframes(SessionId session) const = 0;   // with clouds, in id order (resume)
  virtual std::vector<EdgeRecord> get_edges(SessionId session) const = 0;            // in insertion order
  virtual std::vector<FramePose> get_frame_poses(SessionId session) const = 0;       // odometry frame, in seq order
  // Every scan's pose in the map frame: its odometry pose under the correction interpolated between its
  // neighbouring keyframes (core/graph/scan_correction.hpp, as the offline run does); in the latest version of
  // the trajectory, or in `version` (kNotFound beyond the latest).
  virtual std::vector<FramePose> optimized_frame_poses(SessionId session,
                                                       std::optional<std::uint64_t> version = {}) const = 0;
  // Loop closures of every session of the map (or of `session`) with their keyframes' scans and
  // optimised map-frame positions, by session then the order they were found.
  virtual std::vector<LoopEdge> loop_edges(MapId map, std::optional<SessionId> session = {}) const = 0;

  // --- Many drives, one map (issue 17) ------------------------------------------------------------------
  // A localisation-only session (SessionSpec::localize) is placed and tracked like any other and its results are
  // stored (its trajectory in the map frame, resumable), but it is not part of the map: its keyframes are not in
  // the spatial index (region queries, exports and the extent do not see them), it is no later session's prior,
  // never the map's frame, and it does not set the map's origin.
  // The sessions a session was placed among (ResultBatch::priors, recorded with its first results), ascending.
  virtual std::vector<SessionId> session_priors(SessionId session) const = 0;
  // The map's done sessions that are in its frame (a placement of any method), but `except`: the map a new
  // session is placed in.
  virtual std::vector<SessionId> placed_sessions(MapId map, SessionId except) const = 0;
  virtual std::optional<PlacementRecord> get_placement(SessionId session) const = 0;
  // At a session's end, how it is in the map frame: its relocalisation (stored when it happened), else GPS when
  // `gps_in_map_frame` (its fixes put it in the map's ENU frame) and no session is the map's frame by method
  // first, else `first` when it had no priors and the map
  // has no origin and no session in its frame yet (its own frame becomes the map's); else none (its own frame,
  // not the map's). Decided and recorded in one transaction.
  virtual std::optional<PlacementMethod> settle_placement(SessionId session, bool gps_in_map_frame) = 0;
  virtual std::vector<CrossSessionEdge> get_cross_edges(SessionId session) const = 0;
  // The cross-session loops of the map (or those `session` found), with both keyframes' scans and positions.
  virtual std::vector<CrossSessionLoop> cross_session_loops(MapId map, std::optional<SessionId> session = {}) const = 0;

  // --- The map-level graph (issue 17; core/graph/map_graph.hpp, storage/map_optimizer.hpp) -------------------
  // Going to done, a session that joined its map (not localisation-only, with loops to earlier sessions) asks for
  // an optimisation of the map, in the same transaction: pending survives a crash, and whoever processes sessions
  // runs it from the stored graph. Applying one writes a new version of each trajectory it moved; the keyframes'
  // optimised poses (and so region queries, exports, the spatial index) are always the latest version.
  virtual std::vector<MapOptimizationRecord> map_optimizations(MapId map) const = 0;  // in request order
  // Asks for one now with `session` joining (done, not localisation-only, with loops to earlier sessions): its id,
  // or none when the session cannot join or one is pending for it already (artslam optimize-map --session).
  virtual std::optional<MapOptimizationId> request_map_optimization(SessionId session) = 0;
  // Pending optimisations whose joining session is done (of `map`, or of every map), oldest first.
  virtual std::vector<MapOptimizationRecord> runnable_map_optimizations(std::optional<MapId> map = {}) const = 0;
  // The map's graph in one snapshot (MapGraphInput).
  virtual MapGraphInput map_graph(MapId map) const = 0;
  // One transaction: false when `id` is no longer pending (applied by another process); kConflict when the map's
  // graph moved since `graph_version` was read (solve again).
  // `links`: loops between sessions mapped at the same time it found (stored as the first's cross-session edges).
  virtual bool apply_map_optimization(MapOptimizationId id, std::int64_t graph_version, const MapGraphResult& result,
                                      const std::vector<std::pair<SessionId, CrossSessionEdge>>& links = {}) = 0;
  virtual void close_map_optimization(MapOptimizationId id, MapOptimizationState state, const std::string& why) = 0;
  // A session not in the map frame, placed after the fact by optimisation `id` (pending): its poses moved by T as a
  // new version, its placement and the loops that made it, in one transaction; false if `id` is no longer pending
  // or the session is placed already.
  virtual bool place_late(MapOptimizationId id, SessionId session, const PlacementRecord& placement,
                          const std::vector<CrossSessionEdge>& edges, const Eigen::Isometry3d& T) = 0;
  // The versions after the first of a session's trajectory, ascending (SessionInfo::trajectory_version is the latest).
  virtual std::vector<TrajectoryVersion> trajectory_versions(SessionId session) const = 0;
  // The map's history (MapHistory), and its restoration into a copy of the map whose sessions have their latest
  // poses already: the copy's own optimisation log is replaced by `history`'s (ids renumbered; session ids must be
  // the copy's), so what ran in the source is not asked for again and what was pending still is.
  virtual MapHistory map_history(MapId map) const = 0;
  virtual void restore_map_history(MapId map, const MapHistory& history) = 0;
  // Every keyframe's optimised pose in `version` (latest when none), in id order.
  virtual std::vector<KeyframePose> keyframe_poses(SessionId session, std::optional<std::uint64_t> version = {}) const = 0;

  // --- Region queries (map frame: ENU at the map's origin) ---------------------------------------------
  // Keyframes of every session of the map (or of `session`) whose map-frame bounds intersect the box,
  // ordered by session then id. The R*Tree makes the cost follow the answer, not the map.
  virtual std::vector<KeyframeSummary> keyframes_in_box(MapId map, const BBox& box,
                                                std::optional<SessionId> session = {}) const = 0;
  // The same for a WGS84 box, through the map's origin (kConflict if it has none yet): keyframes whose
  // bounds intersect the ENU box spanned by its edges (storage/bbox.hpp enu_bounds).
  virtual std::vector<KeyframeSummary> keyframes_in_box(MapId map, const BBoxWgs84& box,
                                                std::optional<SessionId> session = {}) const = 0;
  // The points inside the box: those keyframes' clouds under their optimised poses, cropped to the box
  // (a WGS84 box tests each point's own longitude and latitude), optionally voxel-downsampled.
  virtual RegionPoints points_in_box(MapId map, const BBox& box, const PointsOptions& options = {}) const = 0;
  virtual RegionPoints points_in_box(MapId map, const BBoxWgs84& box, const PointsOptions& options = {}) const = 0;

  // --- Leases: which process processes a session (several server processes on one store) ------------
  // Claims the session for `owner` for `seconds` of the database's clock: true if `owner` holds it now (it was
  // free, expired, released, already its own: a renewal), false if another owner's lease runs or the session
  // is done or failed. Claims that change hands are logged (lease_log).
  virtual bool claim_session(SessionId session, const std::string& owner, double seconds) = 0;
  // Gives the lease back (true if `owner` held it): another process may claim the session at once.
  virtual bool release_session(SessionId session, const std::string& owner) = 0;
  virtual std::optional<SessionLease> session_lease(SessionId session) const = 0;
  // Sessions with work that no live lease holds, in id order: what a process may claim. Work: processing, or
  // receiving with a stored scan beyond the last processed one (a receiving session idle for its next scan is
  // claimed by the process its upload comes to).
  virtual std::vector<SessionId> unclaimed_sessions() const = 0;
  // The claims and releases of one session (or all), in the order they happened.
  virtual std::vector<LeaseEvent> lease_log(std::optional<SessionId> session = {}) const = 0;

  // --- Maintenance ----------------------------------------------------------------------------------
  // Gives the space freed by deletes (sessions, maps, the inbox of done sessions) back to the system; without
  // it the space is reused by later writes but the store does not shrink.
  virtual void reclaim_space() = 0;
  // The database's own consistency check: "ok", or its findings.
  virtual std::string integrity_check() const = 0;
};

}  // namespace artslam::storage
