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
#include "storage/connection_pool.hpp"
#include "storage/records.hpp"

namespace artslam::storage {

struct StoreOptions {
  bool create_if_missing = true;  // false: a missing file is StoreError(kNotFound) (exports, queries)
  bool keep_raw = false;          // default for new sessions: keep raw scans once the session is done
  CloudCodecOptions cloud;        // quantum and intensity width of stored clouds (scans and keyframes)
  int busy_timeout_ms = 5000;     // how long a write waits for another process holding the file
};

// The map store (DESIGN §6, docs/storage.md): maps, their sessions, each session's scan inbox, GPS and IMU
// records, keyframes with compressed clouds, pose-graph edges, per-scan poses and front-end state, and an
// R*Tree of keyframe bounds for region queries. One SQLite file.
//
// Thread safety: every method may be called from any thread, concurrently. Writes go through one writer
// connection, one at a time; reads take a reader connection of their own and see the last committed state
// (WAL), so they run in parallel with writes and with each other. Clouds are encoded and decoded outside
// the writer's lock.
// Durability: a method that writes returns only after its transaction committed with synchronous=FULL;
// what it acknowledged survives a crash or power loss. Every multi-row change is one transaction.
// Errors: StoreError with a StoreErrc (kNotFound, kConflict, kInvalid, kBadFile, kSqlite) and a message
// naming the map, session, keyframe or file.
class MapStore {
 public:
  explicit MapStore(const std::filesystem::path& path, StoreOptions options = {});

  const std::filesystem::path& path() const { return pool_.path(); }
  const StoreOptions& options() const { return options_; }

  // --- Maps -----------------------------------------------------------------------------------------
  // kConflict if the name is taken.
  MapInfo create_map(const std::string& name, std::optional<GeoPoint> origin = {});
  std::optional<MapInfo> find_map(const std::string& name) const;
  MapInfo get_map(MapId map) const;  // kNotFound
  std::vector<MapInfo> list_maps() const;
  // Sets the origin of the map's ENU frame once (its first good GPS fix): true if set now, false if the
  // map already had exactly this origin, kConflict if it had another (moving it would move every pose).
  bool set_map_origin(MapId map, const GeoPoint& origin);
  // The map and everything in it: sessions, scans, keyframes, their index rows, edges, ground truth.
  void delete_map(MapId map);
  // Its keyframe count and map-frame box (kNotFound for an unknown map).
  MapExtent map_extent(MapId map) const;

  // --- Sessions -------------------------------------------------------------------------------------
  SessionInfo create_session(MapId map, const SessionSpec& spec);  // state receiving; kConflict if the name is taken
  std::optional<SessionInfo> find_session(MapId map, const std::string& name) const;
  SessionInfo get_session(SessionId session) const;  // kNotFound
  std::vector<SessionInfo> list_sessions(MapId map) const;
  // Sessions in a state across all maps (e.g. `processing` ones to resume after a restart).
  std::vector<SessionInfo> list_sessions(SessionState state) const;
  // Moves along the state machine (storage/session_state.hpp); kConflict names both states when the step
  // is not allowed. Returns false (and changes nothing) when already in `to`. `error` is recorded when
  // going to failed. Going to done drops the raw scans unless the session keeps them (keep_raw), in the
  // same transaction.
  bool transition(SessionId session, SessionState to, const std::string& error = "");
  // done | failed -> processing with a new config: results (keyframes, edges, poses, front-end state) are
  // cleared so the pipeline starts over from the inbox. kConflict unless every received scan is still in it.
  void reprocess_session(SessionId session, const std::string& config);
  void set_expected_scans(SessionId session, std::uint64_t count);
  void delete_session(SessionId session);

  // --- Scan inbox -----------------------------------------------------------------------------------
  // Stores a raw upload. Idempotent: true if stored now, false if this seq was already stored (the first
  // copy stands). New seqs are accepted only while the session is receiving (kConflict otherwise).
  bool put_scan(SessionId session, const Scan& scan);
  std::optional<Scan> get_scan(SessionId session, std::uint64_t seq) const;
  // Seqs not received, from 0 up to expected_scans (or the highest received): what an upload must resend, as
  // ranges from `from`, at most `limit` of them (scan_inbox.hpp).
  MissingScans missing_scans(SessionId session, std::uint64_t from = 0,
                             std::size_t limit = std::numeric_limits<std::size_t>::max()) const;
  // Stored scans that have no frame pose yet, in seq order, at most `limit`: the pipeline's next input.
  std::vector<Scan> pending_scans(SessionId session, std::size_t limit) const;

  // --- GPS and IMU (idempotent per stamp: a re-sent batch stores nothing twice) -----------------------
  std::size_t put_gps(SessionId session, std::span<const GpsFix> fixes);  // returns how many were new
  // In stamp order; with `after`, only those stamped later (an incremental reader's next part).
  std::vector<GpsFix> get_gps(SessionId session, std::optional<double> after = {}) const;
  std::size_t put_imu(SessionId session, std::span<const ImuSample> samples);
  std::vector<ImuSample> get_imu(SessionId session, std::optional<double> after = {}) const;

  // --- Ground truth (an input: kept through a reprocess, gone with its session) ---------------------
  // Replaces the session's truth in any state: pose i is the truth of scan seq i (LiDAR frame).
  void put_ground_truth(SessionId session, const Trajectory& truth);
  Trajectory get_ground_truth(SessionId session) const;  // empty when none; no stamps

  // --- Pipeline results (each call one transaction; re-putting the same item overwrites it) ----------
  // Accepted while the session is receiving or processing; a done or failed session's results are final
  // (kConflict).
  void put_results(SessionId session, const ResultBatch& batch);
  void put_keyframes(SessionId session, std::span<const KeyframeRecord> keyframes);
  void update_optimized_poses(SessionId session, std::span<const KeyframePose> poses);  // kNotFound for unknown ids
  void put_edges(SessionId session, std::span<const EdgeRecord> edges);
  void put_frame_poses(SessionId session, std::span<const FramePose> frames);
  void save_frontend_state(SessionId session, const FrontEndState& state);

  std::optional<FrontEndState> load_frontend_state(SessionId session) const;
  std::optional<KeyframeRecord> get_keyframe(SessionId session, std::uint64_t id) const;
  std::vector<KeyframeSummary> list_keyframes(SessionId session) const;  // in id order
  std::vector<KeyframeRecord> load_keyframes(SessionId session) const;   // with clouds, in id order (resume)
  std::vector<EdgeRecord> get_edges(SessionId session) const;            // in insertion order
  std::vector<FramePose> get_frame_poses(SessionId session) const;       // odometry frame, in seq order
  // Every scan's pose in the map frame: its odometry pose under the correction interpolated between its
  // neighbouring keyframes (core/graph/scan_correction.hpp, as the offline run does).
  std::vector<FramePose> optimized_frame_poses(SessionId session) const;
  // Loop closures of every session of the map (or of `session`) with their keyframes' scans and
  // optimised map-frame positions, by session then the order they were found.
  std::vector<LoopEdge> loop_edges(MapId map, std::optional<SessionId> session = {}) const;

  // --- Region queries (map frame: ENU at the map's origin) ---------------------------------------------
  // Keyframes of every session of the map (or of `session`) whose map-frame bounds intersect the box,
  // ordered by session then id. The R*Tree makes the cost follow the answer, not the map.
  std::vector<KeyframeSummary> keyframes_in_box(MapId map, const BBox& box,
                                                std::optional<SessionId> session = {}) const;
  // The same for a WGS84 box, through the map's origin (kConflict if it has none yet): keyframes whose
  // bounds intersect the ENU box spanned by its edges (storage/bbox.hpp enu_bounds).
  std::vector<KeyframeSummary> keyframes_in_box(MapId map, const BBoxWgs84& box,
                                                std::optional<SessionId> session = {}) const;
  // The points inside the box: those keyframes' clouds under their optimised poses, cropped to the box
  // (a WGS84 box tests each point's own longitude and latitude), optionally voxel-downsampled.
  RegionPoints points_in_box(MapId map, const BBox& box, const PointsOptions& options = {}) const;
  RegionPoints points_in_box(MapId map, const BBoxWgs84& box, const PointsOptions& options = {}) const;

  // --- Maintenance ----------------------------------------------------------------------------------
  // A consistent copy of the whole store at `target` while it stays in use (SQLite's online backup API),
  // written to a temporary file beside it and renamed into place. kConflict if `target` exists.
  void backup(const std::filesystem::path& target) const;
  // Gives the pages freed by deletes (sessions, maps, the inbox of done sessions) back to the file system;
  // without it they are reused by later writes but the file does not shrink. Writes every moved page.
  void reclaim_space();
  // PRAGMA integrity_check: "ok", or SQLite's findings.
  std::string integrity_check() const;

 private:
  StoreOptions options_;
  ConnectionPool pool_;
};

}  // namespace artslam::storage
