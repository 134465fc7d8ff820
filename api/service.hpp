#pragma once
#include <optional>
#include <string>
#include <vector>

#include "api/types.hpp"
#include "core/io/trajectory_io.hpp"
#include "core/types/sensors.hpp"

namespace artslam::api {

// What the HTTP routes (api/routes.hpp) call: the server implements it on the store (server/), the
// route tests on a fake. `map` and `session` are path references: an id (digits) or a name. Every method
// may be called from many threads at once and reports failures as ApiError (api/errors.hpp): unknown
// references not_found, state conflicts conflict, bad values bad_request, back-pressure
// too_many_requests / unavailable with a Retry-After.
class MapService {
 public:
  virtual ~MapService() = default;

  virtual MapView create_map(const CreateMapRequest& request) = 0;  // conflict if the name is taken
  virtual std::vector<MapView> list_maps() = 0;
  virtual MapView get_map(const std::string& map) = 0;

  virtual SessionStatus create_session(const std::string& map, const CreateSessionRequest& request) = 0;
  virtual std::vector<SessionStatus> list_sessions(const std::string& map) = 0;
  virtual SessionStatus get_session(const std::string& map, const std::string& session) = 0;
  // Deletes the map or session and all it holds, and gives the space back. A session being mapped
  // (processing) is conflict: wait for done or failed; a receiving one is deleted (its upload ends).
  virtual void delete_map(const std::string& map) = 0;
  virtual void delete_session(const std::string& map, const std::string& session) = 0;
  // A done or failed session mapped again from its raw scans (conflict without them, or in another state).
  virtual SessionStatus reprocess(const std::string& map, const std::string& session, const ReprocessRequest& request) = 0;

  // Idempotent per seq: the same seq twice stores once. Acknowledged only once durable.
  virtual PutScanResult put_scan(const std::string& map, const std::string& session, const ScanUpload& scan) = 0;
  virtual ScanInventory scan_inventory(const std::string& map, const std::string& session, const InventoryPage& page) = 0;
  // Idempotent per stamp; return how many were new.
  virtual std::size_t put_gps(const std::string& map, const std::string& session, const std::vector<GpsFix>& fixes) = 0;
  virtual std::size_t put_imu(const std::string& map, const std::string& session,
                              const std::vector<ImuSample>& samples) = 0;
  // No more uploads: the session goes to processing; its map is built once every scan is processed.
  virtual SessionStatus finish(const std::string& map, const std::string& session, const FinishRequest& request) = 0;

  // Every scan's pose (a session's, or every session of the map in turn) as a file of `format`: the latest version
  // of each trajectory, or a session's `version` (not_found beyond its latest).
  virtual Download trajectory(const std::string& map, const std::optional<std::string>& session,
                              TrajectoryFormat format, std::optional<std::uint64_t> version = {}) = 0;
  virtual std::vector<KeyframeView> region_keyframes(const std::string& map, const RegionQuery& query) = 0;
  virtual RegionPoints region_points(const std::string& map, const RegionQuery& query) = 0;
  virtual Download export_map(const std::string& map, const ExportRequest& request) = 0;
  // The map's map-level optimisations, in request order.
  virtual std::vector<MapOptimizationView> map_optimizations(const std::string& map) = 0;
  // Loop closures of every session of the map (or of `session`).
  virtual std::vector<LoopView> loops(const std::string& map, const std::optional<std::string>& session) = 0;

  // Replaces the session's ground truth (any state): pose i is scan seq i's, LiDAR frame, pose 0 = identity.
  // Returns how many poses are stored.
  virtual std::size_t put_ground_truth(const std::string& map, const std::string& session, const Trajectory& truth) = 0;
  // The session's trajectory so far against its truth: not_found without truth, conflict without poses.
  virtual AccuracyReport report(const std::string& map, const std::string& session) = 0;
  // One plot of the report as SVG; `plot` is one of core/eval/report.hpp eval_plot_names().
  virtual Download report_plot(const std::string& map, const std::string& session, const std::string& plot) = 0;

  virtual Health health() = 0;
  // Prometheus text exposition lines of the service's own gauges and counters (the routes add HTTP ones).
  virtual std::string metrics() = 0;
};

}  // namespace artslam::api
