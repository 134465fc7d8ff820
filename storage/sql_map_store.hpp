#pragma once
#include <filesystem>

#include "storage/connection_pool.hpp"
#include "storage/map_store.hpp"

namespace artslam::storage {

// The map store over SQL (the repositories, storage/*_repository.hpp): everything a store does that does not
// depend on the engine. SqliteMapStore and PgMapStore open their databases, say how space is reclaimed and
// checked, and hand this class a pool: one writer connection used by one thread at a time, and readers that
// see the last committed state, so region queries run in parallel with writes. Clouds are encoded and decoded
// outside the writer's lock.
class SqlMapStore : public MapStore {
 public:
  std::string location() const override;
  const StoreOptions& options() const override;
  MapInfo create_map(const std::string& name, std::optional<GeoPoint> origin = {}) override;
  std::optional<MapInfo> find_map(const std::string& name) const override;
  MapInfo get_map(MapId map) const override;
  std::vector<MapInfo> list_maps() const override;
  bool set_map_origin(MapId map, const GeoPoint& origin) override;
  void delete_map(MapId map) override;
  MapExtent map_extent(MapId map) const override;
  SessionInfo create_session(MapId map, const SessionSpec& spec) override;
  std::optional<SessionInfo> find_session(MapId map, const std::string& name) const override;
  SessionInfo get_session(SessionId session) const override;
  std::vector<SessionInfo> list_sessions(MapId map) const override;
  std::vector<SessionInfo> list_sessions(SessionState state) const override;
  bool transition(SessionId session, SessionState to, const std::string& error = "") override;
  void reprocess_session(SessionId session, const std::string& config) override;
  void set_expected_scans(SessionId session, std::uint64_t count) override;
  void restore_session_bookkeeping(SessionId session, std::uint64_t scans_received, double created_at,
                                   double updated_at) override;
  void delete_session(SessionId session) override;
  bool put_scan(SessionId session, const Scan& scan) override;
  std::optional<Scan> get_scan(SessionId session, std::uint64_t seq) const override;
  MissingScans missing_scans(SessionId session, std::uint64_t from = 0,
                                     std::size_t limit = std::numeric_limits<std::size_t>::max()) const override;
  std::vector<Scan> pending_scans(SessionId session, std::size_t limit) const override;
  std::size_t put_gps(SessionId session, std::span<const GpsFix> fixes) override;
  std::vector<GpsFix> get_gps(SessionId session, std::optional<double> after = {}) const override;
  std::size_t put_imu(SessionId session, std::span<const ImuSample> samples) override;
  std::vector<ImuSample> get_imu(SessionId session, std::optional<double> after = {}) const override;
  void put_ground_truth(SessionId session, const Trajectory& truth) override;
  Trajectory get_ground_truth(SessionId session) const override;
  void put_results(SessionId session, const ResultBatch& batch) override;
  void put_keyframes(SessionId session, std::span<const KeyframeRecord> keyframes) override;
  void update_optimized_poses(SessionId session, std::span<const KeyframePose> poses) override;
  void put_edges(SessionId session, std::span<const EdgeRecord> edges) override;
  void put_frame_poses(SessionId session, std::span<const FramePose> frames) override;
  void save_frontend_state(SessionId session, const FrontEndState& state) override;
  std::optional<FrontEndState> load_frontend_state(SessionId session) const override;
  std::optional<KeyframeRecord> get_keyframe(SessionId session, std::uint64_t id) const override;
  std::vector<KeyframeSummary> list_keyframes(SessionId session) const override;
  std::vector<KeyframeRecord> load_keyframes(SessionId session) const override;
  std::vector<EdgeRecord> get_edges(SessionId session) const override;
  std::vector<FramePose> get_frame_poses(SessionId session) const override;
  std::vector<FramePose> optimized_frame_poses(SessionId session, std::optional<std::uint64_t> version = {}) const override;
  std::vector<LoopEdge> loop_edges(MapId map, std::optional<SessionId> session = {}) const override;
  std::vector<SessionId> session_priors(SessionId session) const override;
  std::vector<SessionId> placed_sessions(MapId map, SessionId except) const override;
  std::optional<PlacementRecord> get_placement(SessionId session) const override;
  std::optional<PlacementMethod> settle_placement(SessionId session, bool gps_in_map_frame) override;
  std::vector<CrossSessionEdge> get_cross_edges(SessionId session) const override;
  std::vector<CrossSessionLoop> cross_session_loops(MapId map, std::optional<SessionId> session = {}) const override;
  std::vector<MapOptimizationRecord> map_optimizations(MapId map) const override;
  std::optional<MapOptimizationId> request_map_optimization(SessionId session) override;
  std::vector<MapOptimizationRecord> runnable_map_optimizations(std::optional<MapId> map = {}) const override;
  MapGraphInput map_graph(MapId map) const override;
  bool apply_map_optimization(MapOptimizationId id, std::int64_t graph_version, const MapGraphResult& result,
                              const std::vector<std::pair<SessionId, CrossSessionEdge>>& links = {}) override;
  void close_map_optimization(MapOptimizationId id, MapOptimizationState state, const std::string& why) override;
  bool place_late(MapOptimizationId id, SessionId session, const PlacementRecord& placement,
                  const std::vector<CrossSessionEdge>& edges, const Eigen::Isometry3d& T) override;
  std::vector<TrajectoryVersion> trajectory_versions(SessionId session) const override;
  MapHistory map_history(MapId map) const override;
  void restore_map_history(MapId map, const MapHistory& history) override;
  std::vector<KeyframePose> keyframe_poses(SessionId session, std::optional<std::uint64_t> version = {}) const override;
  std::vector<KeyframeSummary> keyframes_in_box(MapId map, const BBox& box,
                                                std::optional<SessionId> session = {}) const override;
  std::vector<KeyframeSummary> keyframes_in_box(MapId map, const BBoxWgs84& box,
                                                std::optional<SessionId> session = {}) const override;
  RegionPoints points_in_box(MapId map, const BBox& box, const PointsOptions& options = {}) const override;
  RegionPoints points_in_box(MapId map, const BBoxWgs84& box, const PointsOptions& options = {}) const override;
  bool claim_session(SessionId session, const std::string& owner, double seconds) override;
  bool release_session(SessionId session, const std::string& owner) override;
  std::optional<SessionLease> session_lease(SessionId session) const override;
  std::vector<SessionId> unclaimed_sessions() const override;
  std::vector<LeaseEvent> lease_log(std::optional<SessionId> session = {}) const override;

 protected:
  SqlMapStore(StoreOptions options, std::unique_ptr<SqlConnection> writer, ConnectionPool::Opener open_reader,
              std::string location, ConnectionPool::Opener open_writer = {}, std::size_t max_writers = 1);
  ConnectionPool& pool() const { return pool_; }

 private:
  StoreOptions options_;
  mutable ConnectionPool pool_;
  std::string location_;
};

}  // namespace artslam::storage
