#pragma once
#include <atomic>
#include <chrono>
#include <filesystem>

#include "api/service.hpp"
#include "core/config/slam_config.hpp"
#include "core/eval/evaluation.hpp"
#include "server/log.hpp"
#include "server/session_workers.hpp"

namespace artslam::server {

struct ServiceOptions {
  SlamConfig base_config;                 // every session's config before its own overlays
  std::size_t max_pending_scans = 5000;   // per session, received but not processed: above, 429; 0 = none
  int max_inflight_uploads = 16;          // scan uploads stored at once: above, 503
  int max_heavy_answers = 4;              // region points and exports built or sent at once: above, 503
  std::size_t max_answer_points = 20'000'000;  // points one region or export answer may hold: above, 413
  std::filesystem::path scratch_dir;      // where downloads are built ("" = the system temp folder)
  std::string version;
};

// api::MapService on the store (storage::MapStore) and the worker pool: uploads are acknowledged once
// committed and hand their session to the workers; status, trajectories, region queries and exports read
// the store (so they span every session of a map). Thread safe, like the store.
class StoreService : public api::MapService {
 public:
  StoreService(storage::MapStore& store, SessionWorkers& workers, ServiceOptions options, Logger& log);

  api::MapView create_map(const api::CreateMapRequest& request) override;
  std::vector<api::MapView> list_maps() override;
  api::MapView get_map(const std::string& map) override;

  api::SessionStatus create_session(const std::string& map, const api::CreateSessionRequest& request) override;
  std::vector<api::SessionStatus> list_sessions(const std::string& map) override;
  api::SessionStatus get_session(const std::string& map, const std::string& session) override;
  void delete_map(const std::string& map) override;
  void delete_session(const std::string& map, const std::string& session) override;
  api::SessionStatus reprocess(const std::string& map, const std::string& session,
                               const api::ReprocessRequest& request) override;

  api::PutScanResult put_scan(const std::string& map, const std::string& session, const api::ScanUpload& scan) override;
  api::ScanInventory scan_inventory(const std::string& map, const std::string& session,
                                    const api::InventoryPage& page) override;
  std::size_t put_gps(const std::string& map, const std::string& session, const std::vector<GpsFix>& fixes) override;
  std::size_t put_imu(const std::string& map, const std::string& session, const std::vector<ImuSample>& samples) override;
  api::SessionStatus finish(const std::string& map, const std::string& session, const api::FinishRequest& request) override;

  api::Download trajectory(const std::string& map, const std::optional<std::string>& session,
                           api::TrajectoryFormat format, std::optional<std::uint64_t> version = {}) override;
  std::vector<api::MapOptimizationView> map_optimizations(const std::string& map) override;
  std::vector<api::KeyframeView> region_keyframes(const std::string& map, const api::RegionQuery& query) override;
  api::RegionPoints region_points(const std::string& map, const api::RegionQuery& query) override;
  api::Download export_map(const std::string& map, const api::ExportRequest& request) override;
  std::vector<api::LoopView> loops(const std::string& map, const std::optional<std::string>& session) override;

  std::size_t put_ground_truth(const std::string& map, const std::string& session, const Trajectory& truth) override;
  api::AccuracyReport report(const std::string& map, const std::string& session) override;
  api::Download report_plot(const std::string& map, const std::string& session, const std::string& plot) override;

  api::Health health() override;
  std::string metrics() override;

  // SIGTERM: health says "stopping", writes are answered 503 (the client retries against the restarted server).
  void set_stopping() { stopping_ = true; }

 private:
  storage::MapInfo resolve_map(const std::string& ref) const;
  storage::SessionInfo resolve_session(const storage::MapInfo& map, const std::string& ref) const;
  api::SessionStatus status_of(const storage::SessionInfo& info, const storage::MapInfo& map) const;
  api::MapView view_of(const storage::MapInfo& map) const;  // with its keyframe count and bounds
  Evaluation evaluate_against_truth(const storage::SessionInfo& session) const;
  void refuse_if_stopping() const;

  storage::MapStore& store_;
  SessionWorkers& workers_;
  ServiceOptions options_;
  Logger& log_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  std::atomic<bool> stopping_{false};
  std::atomic<int> inflight_{0};
  std::shared_ptr<std::atomic<int>> heavy_ = std::make_shared<std::atomic<int>>(0);
  std::atomic<std::uint64_t> refused_heavy_{0};
  std::shared_ptr<const void> heavy_lease();  // 503 when max_heavy_answers are out
  std::atomic<std::uint64_t> scans_stored_{0}, scans_repeated_{0}, scan_bytes_{0}, refused_pending_{0},
      refused_inflight_{0}, gps_stored_{0}, imu_stored_{0};
};

}  // namespace artslam::server
