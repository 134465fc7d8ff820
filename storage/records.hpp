#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/geo/enu_frame.hpp"
#include "core/graph/graph_edge.hpp"
#include "core/graph/map_graph.hpp"
#include "core/loop/scan_context.hpp"
#include "core/tracking/frame_pose.hpp"
#include "core/types/scan.hpp"
#include "core/types/keyframe.hpp"
#include "storage/bbox.hpp"
#include "storage/session_state.hpp"

// The values the store takes and gives (storage/map_store.hpp). Core types where core has one (Scan,
// GpsFix, ImuSample, Keyframe, FramePose); these add what only the store knows.

namespace artslam::storage {

using MapId = std::int64_t;
using SessionId = std::int64_t;

struct MapInfo {
  MapId id = 0;
  std::string name;
  std::optional<GeoPoint> origin;  // of the map's ENU frame; none until set (first good GPS fix)
  double created_at = 0;           // Unix seconds
  std::size_t sessions = 0;
};

struct SessionSpec {
  std::string name;
  std::string config;   // the effective SlamConfig as YAML (to_yaml), so a resume or a reprocess uses it
  std::string dataset;  // what the caller says about the drive (JSON text; the store does not read it)
  std::optional<bool> keep_raw;               // keep raw scans once done; default StoreOptions::keep_raw
  std::optional<std::uint64_t> expected_scans;  // when the caller knows the drive's length
  // Localisation only (issue 17): placed in the map and tracked there, the map unchanged (MapStore).
  bool localize = false;
};

struct SessionInfo {
  SessionId id = 0;
  MapId map_id = 0;
  std::string name;
  SessionState state = SessionState::kReceiving;
  bool keep_raw = false;
  bool localize = false;  // SessionSpec::localize
  std::string config, dataset, error;
  std::optional<std::uint64_t> expected_scans;
  std::uint64_t scans_received = 0;  // distinct seqs ever stored
  std::uint64_t scans_in_inbox = 0;  // raw scans held now
  std::uint64_t frames = 0;          // scans with a stored pose
  std::uint64_t keyframes = 0, edges = 0, gps_fixes = 0, imu_samples = 0;
  std::uint64_t loops = 0;  // its loop closures, those to keyframes of earlier sessions of the map included
  std::uint64_t cross_session_loops = 0;  // of them, those to earlier sessions' keyframes
  std::uint64_t ground_truth = 0;    // truth poses stored (0: none)
  // Its trajectory's version: 0 as its own back end left it, +1 each time a map-level optimisation moved it.
  std::uint64_t trajectory_version = 0;
  double created_at = 0, updated_at = 0;
};

// Who processes a session (several server processes on one store, issue 16): a lease held by an owner (a server
// instance's name) until expires_at, renewed by its heartbeat. Times are the database's clock (Unix seconds),
// so the processes' own clocks never disagree about expiry.
struct SessionLease {
  SessionId session = 0;
  std::string owner;
  double claimed_at = 0, expires_at = 0;
};

// One line of the lease log: a session claimed (from nobody, from an expired or released lease, or by its own
// owner again after a restart) or released. Renewals are not logged.
struct LeaseEvent {
  std::int64_t id = 0;
  SessionId session = 0;
  std::string owner, event;     // event: "claim" | "release"
  std::string previous_owner;   // a claim's: the owner whose lease it replaced ("" if none)
  double at = 0;                // the database's clock
  double previous_expires_at = 0;  // a claim's: when the replaced lease ran out (0 if none)
};

// Seqs an upload has not sent: count is all of them, ranges a page of them.
struct MissingScans {
  std::uint64_t count = 0;
  std::vector<SeqRange> ranges;
  bool more = false;  // ranges beyond this page
  std::optional<std::uint64_t> highest_received;
  bool empty() const { return count == 0; }
};

// A keyframe as the pipeline gives it, with what the back end adds.
struct KeyframeRecord {
  KeyframeConstPtr keyframe;  // id, scan_seq, stamp, accum_distance, odom, cloud (sensor frame), floor, imu
  Eigen::Isometry3d optimized = Eigen::Isometry3d::Identity();  // map frame
  ScanContextConstPtr scan_context;  // may be null
};

// A keyframe without its cloud: what lists and region queries return.
struct KeyframeSummary {
  SessionId session_id = 0;
  std::uint64_t id = 0, scan_seq = 0;
  double stamp = 0, accum_distance = 0;
  Eigen::Isometry3d odom = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d optimized = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Vector4d> floor;
  std::size_t points = 0;
  BBox local_bounds;  // of the cloud, sensor frame
  BBox bounds;        // map frame, under `optimized` (transformed_bounds)
};

// How much of a map is mapped: its keyframes over every session and the map-frame box of their bounds
// (none without a keyframe), read from the R*Tree, so it follows re-optimised poses as region queries do.
struct MapExtent {
  std::size_t keyframes = 0;
  std::optional<BBox> bounds;
};

// A loop closure of a session with where its two keyframes are: their scans and optimised map-frame
// positions.
struct LoopEdge {
  SessionId session_id = 0;
  std::uint64_t from = 0, to = 0, from_scan = 0, to_scan = 0;
  Eigen::Vector3d from_position = Eigen::Vector3d::Zero(), to_position = Eigen::Vector3d::Zero();
  std::optional<double> fitness;
};

struct KeyframePose {
  std::uint64_t id = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

// A pose-graph constraint as the back end made it (core/graph/graph_edge.hpp gives the layouts). The store
// keeps odometry, loop, floor, GPS and IMU edges; the GPS bias chain and the INS offset follow from those.
using EdgeType = EdgeKind;
using EdgeRecord = GraphEdge;
using artslam::relative_edge;
// The stored kinds' names (core's to_string); StoreError(kInvalid) naming the text for any other.
EdgeType parse_edge_type(std::string_view text);
bool storable(EdgeType type);
EdgeRecord loop_edge(const LoopClosure& loop);
// The pose of a relative edge; StoreError(kInvalid) if it is not one.
Eigen::Isometry3d relative_pose(const EdgeRecord& edge);

// Opaque bytes the pipeline saves to resume, with the last scan they account for.
struct FrontEndState {
  std::optional<std::uint64_t> last_seq;
  std::vector<std::uint8_t> bytes;
  double saved_at = 0;  // set by the store
};

// Everything one step of the pipeline produced, written in one transaction (so a resume never sees a
// keyframe without the front-end state that follows it, or the reverse). Parts may be empty.
// How a session came to be in its map's frame (issue 17; schema v5 session_placements).
enum class PlacementMethod { kFirst, kGps, kLidar };
std::string_view to_string(PlacementMethod m);
PlacementMethod parse_placement_method(std::string_view text);  // StoreError kBadFile on an unknown name

struct PlacementRecord {
  PlacementMethod method = PlacementMethod::kFirst;
  // kLidar: relocalisation matched keyframe_id to the map keyframe (map_session, map_keyframe_id) and a later
  // keyframe confirmed it (core/pipeline/backend.hpp SessionPlacement).
  std::optional<std::uint64_t> keyframe_id, confirmed_keyframe_id;
  std::optional<SessionId> map_session;
  std::optional<std::uint64_t> map_keyframe_id;
  std::optional<double> fitness, overlap, scan_context_distance;
  std::optional<std::uint64_t> searches;
  double placed_at = 0;  // Unix seconds (set by the store)
};

// The map-level graph (issue 17): an optimisation of a map's sessions together, asked for when a session with loops
// to earlier sessions is done, and run by whoever processes sessions (storage/map_optimizer.hpp).
using MapOptimizationId = std::int64_t;
enum class MapOptimizationState { kPending, kDone, kFailed, kSkipped };
std::string_view to_string(MapOptimizationState s);
MapOptimizationState parse_map_optimization_state(std::string_view text);  // StoreError kBadFile on an unknown name

struct MapOptimizationRecord {
  MapOptimizationId id = 0;
  MapId map = 0;
  SessionId session = 0;  // the joining session
  MapOptimizationState state = MapOptimizationState::kPending;
  double requested_at = 0;
  std::optional<double> finished_at;
  // When done: what it solved (core/graph/map_graph.hpp MapGraphResult).
  std::size_t sessions = 0, free_keyframes = 0, fixed_keyframes = 0, edges = 0;
  int iterations = 0;
  double initial_cost = 0, final_cost = 0, ms = 0, max_shift = 0;
  std::size_t links = 0;  // loops it found to sessions mapped at the same time as the joining one
  std::string error;  // failed, skipped: why
};

// A version of a session's trajectory after the first: which map optimisation made it, when.
struct TrajectoryVersion {
  std::uint64_t version = 0;
  std::optional<MapOptimizationId> optimization;
  double created_at = 0;
};

// A map's history of map-level optimisations, for a copy of the map (copy_store.hpp): its optimisations, and per
// session its versions with the poses they replaced (a keyframe's pose in `version`: trajectory_versions).
struct KeyframeVersion {
  std::uint64_t keyframe_id = 0, version = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};
struct SessionHistory {
  SessionId session = 0;
  std::uint64_t trajectory_version = 0;
  std::vector<TrajectoryVersion> versions;
  std::vector<KeyframeVersion> poses;
};
struct MapHistory {
  std::int64_t graph_version = 0;
  std::vector<MapOptimizationRecord> optimizations;
  std::vector<SessionHistory> sessions;  // those with a version after 0
};

// What a map-level optimisation reads, in one snapshot: the map's done sessions in its frame (not localisation-only)
// with their keyframes, edges and configs, their loops across sessions, and the map's graph version (an
// optimisation is applied only onto the version it read).
struct MapGraphInput {
  std::int64_t graph_version = 0;
  std::vector<MapGraphSession> sessions;
  std::vector<MapGraphLink> links;
};

// A loop edge from a keyframe of an earlier session of the map to one of this session's.
struct CrossSessionEdge {
  std::uint64_t keyframe_id = 0;  // this session's
  SessionId map_session = 0;
  std::uint64_t map_keyframe_id = 0;
  Eigen::Isometry3d relative = Eigen::Isometry3d::Identity();  // the keyframe in the map keyframe's frame
  Matrix6d information = Matrix6d::Zero();
  std::optional<double> fitness;
};

// A cross-session loop as the map lists it, with both keyframes' scans and optimised positions.
struct CrossSessionLoop {
  SessionId session = 0, map_session = 0;
  std::uint64_t keyframe_id = 0, map_keyframe_id = 0, scan = 0, map_scan = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero(), map_position = Eigen::Vector3d::Zero();
  std::optional<double> fitness;
};

struct ResultBatch {
  // Non-empty: a fence. The batch is written only while this owner holds the session's live lease (the same
  // transaction checks it), else StoreError kLeaseLost and nothing is written: a process that lost a session
  // to another (frozen past its lease) cannot write over the new holder's results.
  std::string lease_owner;
  std::vector<KeyframeRecord> keyframes;
  std::vector<KeyframePose> optimized;  // new optimised poses of stored keyframes
  std::vector<EdgeRecord> edges;
  std::vector<FramePose> frames;
  std::optional<FrontEndState> frontend;
  // Issue 17: the sessions the pipeline was given as the map (recorded once, with the first batch), the loops to
  // their keyframes, and the relocalisation that placed this session among them.
  std::optional<std::vector<SessionId>> priors;
  std::vector<CrossSessionEdge> cross_edges;
  std::optional<PlacementRecord> placement;
};

// The merged points of a region query, in the map frame.
struct RegionPoints {
  PointCloud cloud;
  std::size_t keyframes = 0;    // keyframes read
  std::size_t points_read = 0;  // their points before cropping
};

struct PointsOptions {
  std::optional<SessionId> session;  // one session only; default: every session of the map
  double voxel = 0;                  // m; > 0: downsampled on this grid (core VoxelMap centroids)
};

}  // namespace artslam::storage
