#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/geo/enu_frame.hpp"
#include "core/types/point_cloud.hpp"
#include "core/types/scan.hpp"

// The values of the wire contract (docs/api.md): what the routes decode from requests, hand to the service
// (api/service.hpp) and encode from its answers. Plain structs; JSON in api/json_codec.hpp.

namespace artslam::api {

// Boxes of region queries and exports: ENU metres in the map frame (z unbounded unless given), or
// WGS84 degrees, longitude first as GeoJSON.
struct EnuBox {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
};

// Maps and sessions are addressed in paths by id (digits) or by name (names are never all digits).
struct MapView {
  std::int64_t id = 0;
  std::string name;
  std::optional<GeoPoint> origin;  // of the map's ENU frame; none until its first good GPS fix
  double created_at = 0;           // Unix seconds
  std::size_t sessions = 0;
  std::uint64_t keyframes = 0;  // over every session
  // The map-frame box of every keyframe's bounds (under its optimised pose); none without a keyframe.
  std::optional<EnuBox> bounds;
};

struct CreateMapRequest {
  std::string name;
  std::optional<GeoPoint> origin;  // a fixed origin; default: the first good GPS fix
};

struct CreateSessionRequest {
  std::string name;
  // SLAM config overlays (YAML text, each a partial config as in configs/), applied in order on the
  // server's base config; validated when the session is created.
  std::vector<std::string> config;
  std::string dataset = "{}";                   // what the client says about the drive (JSON object text)
  std::optional<bool> keep_raw;                 // keep raw scans once done (default: the server's)
  std::optional<std::uint64_t> expected_scans;  // the drive's length, when known
  // "map" (default): the session joins the map; "localize": placed in the map and tracked there, the map
  // unchanged (issue 17: its keyframes are in no region query or export, it is no later session's prior).
  std::string mode = "map";
};

// A session and its progress (scans received and processed, keyframes, loops, rate, state, error).
// How a session is in its map's frame (issue 17): method first (its frame is the map's), gps (its fixes put it in
// the map's ENU frame) or lidar (relocalised: keyframe_id matched map_keyframe_id of session map_session_id, and
// confirmed_keyframe_id confirmed it). None while it is mapped, or when it never was placed (its own frame).
struct SessionPlacementView {
  std::string method;
  std::optional<std::uint64_t> keyframe_id, confirmed_keyframe_id, map_keyframe_id, searches;
  std::optional<std::int64_t> map_session_id;
  std::optional<double> fitness, overlap;
  double placed_at = 0;
};

struct SessionStatus {
  std::int64_t id = 0, map_id = 0;
  std::string map, name;
  std::string state;  // receiving | processing | done | failed
  std::string mode = "map";  // map | localize (CreateSessionRequest::mode)
  std::optional<std::uint64_t> expected_scans;
  std::uint64_t scans_received = 0, scans_processed = 0, keyframes = 0, loops = 0, gps_fixes = 0,
                imu_samples = 0;
  std::uint64_t ground_truth = 0;  // truth poses stored for the session (0: none)
  std::uint64_t cross_session_loops = 0;  // loops to keyframes of the map's earlier sessions (counted in loops too)
  std::optional<SessionPlacementView> placement;
  // Its trajectory's version: 0 as mapped, +1 each time a map-level optimisation refined it (GET …/trajectory?version=).
  std::uint64_t trajectory_version = 0;
  double scans_per_s = 0;  // processing rate (0 when no worker holds the session)
  std::string error;
  double created_at = 0, updated_at = 0;
};

// Seqs and expected_scans are below this (10⁸ scans: 115 days at 10 Hz); larger ones are 400.
inline constexpr std::uint64_t kMaxScansPerSession = 100'000'000;

// What an upload must still send (resume): the seqs not received, from 0 up to expected_scans, or up to
// the highest received when the count is unknown (then highest = received + missing_count - 1). The missing
// seqs come as ranges, a page of them from `from` (GET …/scans?from=&limit=): `more` says a next page exists.
struct ScanInventory {
  std::uint64_t received = 0;
  std::optional<std::uint64_t> expected;
  std::uint64_t missing_count = 0;
  std::vector<SeqRange> missing;
  bool more = false;
};
struct InventoryPage {
  std::uint64_t from = 0;
  std::size_t limit = 1000;
  static constexpr std::size_t kMaxLimit = 10000;
};

enum class CloudFormat { kKittiBin, kPcd, kCompact };  // kCompact: api/scan_codec.hpp

struct ScanUpload {
  std::uint64_t seq = 0;
  double stamp = 0;
  PointCloudConstPtr cloud;
  std::size_t body_bytes = 0;
  std::size_t dropped_nonfinite = 0;
};

struct PutScanResult {
  bool stored = false;  // false: this seq was stored before (the first copy stands)
  std::uint64_t seq = 0;
};

// Maps a done or failed session again from its raw scans (kept with keep_raw) with new SLAM config overlays
// (YAML texts applied in order on the server's base config, as at creation).
struct ReprocessRequest {
  std::vector<std::string> config;
};

struct FinishRequest {
  std::optional<std::uint64_t> expected_scans;  // refuse to finish while any of these seqs is missing
};

// A WGS84 box of region queries and exports, degrees.
struct Wgs84Box {
  double west = 0, south = 0, east = 0, north = 0;
};

struct RegionQuery {
  std::optional<EnuBox> enu;
  std::optional<Wgs84Box> wgs84;     // exactly one of the two
  std::optional<std::string> session;  // one session only (id or name); default: every session of the map
  double voxel = 0;                  // m; > 0: points downsampled on this grid
};

struct KeyframeView {
  std::int64_t session_id = 0;
  std::uint64_t id = 0, scan_seq = 0;
  double stamp = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // optimised, map frame
  std::size_t points = 0;
  EnuBox bounds;  // map frame
};

// A loop closure: its session, its keyframes (ids and scan seqs) and their optimised map-frame positions.
struct LoopView {
  std::int64_t session_id = 0;
  // A cross-session loop: `from` is a keyframe of this earlier session of the map, `to` one of session_id's.
  std::optional<std::int64_t> from_session_id;
  std::uint64_t from = 0, to = 0, from_scan = 0, to_scan = 0;
  Eigen::Vector3d from_position = Eigen::Vector3d::Zero(), to_position = Eigen::Vector3d::Zero();
  std::optional<double> fitness;  // registration fitness (m²)
};

// A map-level optimisation (GET /v1/maps/{map}/optimizations): a session joined the map and the sessions around it
// were optimised with it (storage/map_optimizer.hpp).
struct MapOptimizationView {
  std::int64_t id = 0, session_id = 0;  // the joining session
  std::string session;
  std::string state;  // pending | done | failed | skipped
  std::uint64_t sessions = 0, free_keyframes = 0, fixed_keyframes = 0, edges = 0, iterations = 0;
  std::uint64_t links = 0;  // loops it found to sessions mapped at the same time as the joining one
  double ms = 0, max_shift_m = 0, requested_at = 0;
  std::optional<double> finished_at;
  std::string error;
};

// A session's trajectory against its ground truth (docs/api.md): core/eval's evaluation and what a
// viewer draws, each series at most kReportMaxEntries entries (evenly spaced, first and last kept).
struct AccuracyReport {
  static constexpr std::size_t kReportMaxEntries = 2000;
  std::int64_t session_id = 0;
  std::string state;
  std::size_t frames_compared = 0;
  std::string evaluation;               // core/eval/report.hpp evaluation_json() text
  std::vector<std::string> plots;       // names for GET …/report/{plot}
  std::vector<double> distance_m, ate_m;  // along the truth; the ATE of each compared scan
  std::vector<Eigen::Vector2d> estimate_xy, truth_xy;  // aligned estimate and truth, truth frame
};

struct RegionPoints {
  PointCloud cloud;  // map frame
  std::size_t keyframes = 0, points_read = 0;
  std::shared_ptr<const void> lease;  // what the service counts against its limits until the answer is sent
};

enum class TrajectoryFormat { kKitti, kTum, kGeoJson };

struct ExportRequest {
  std::string format = "pcd";  // pcd | ply | bt
  std::string crs = "enu";     // enu | utm | ecef (pcd, ply); bt is always the map frame
  std::optional<std::string> session;  // one session; default: the whole map
  std::optional<EnuBox> enu;
  std::optional<Wgs84Box> wgs84;
  std::optional<double> voxel;  // m; points merged on this grid (0: every point); default: the server's map voxel
};

// A file answer (trajectory, export): the bytes, their media type and the file name offered.
struct Download {
  std::string content_type = "application/octet-stream";
  std::string filename;
  std::string body;
  std::map<std::string, std::string> headers;  // extra response headers (e.g. a PCD's georeference)
  std::shared_ptr<const void> lease;           // held until the answer is sent
};

struct Health {
  std::string status = "ok";  // ok | stopping
  std::string version;
  double uptime_s = 0;
  std::string store;  // "ok" or what is wrong with it
  // The scan body media types the server decodes; a client sends the compact one when it is listed (an older
  // server lists none: the client falls back to KITTI .bin).
  std::vector<std::string> scan_types;
};

}  // namespace artslam::api
