#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "api/types.hpp"
#include "core/io/trajectory_io.hpp"
#include "core/types/sensors.hpp"

namespace httplib {
class Client;
}

namespace artslam::api {

struct ClientOptions {
  std::string url;    // http://host:port
  std::string token;  // sent as Authorization: Bearer <token> when not empty
  // How long one call keeps retrying what may pass (no connection, a dropped connection, 429, 502-504),
  // with exponential back-off from 0.25 s to 8 s, or the server's Retry-After.
  double retry_budget_s = 300;
  double timeout_s = 60;  // per attempt, connect and read
  // Told about each retry (what failed, the wait), e.g. to print it; may be empty.
  std::function<void(const std::string& what, double wait_s)> on_retry;
};

// The HTTP client of the API (docs/api.md) the CLI uses. Errors: ApiError with the server's status, code
// and detail; when the retry budget runs out without an answer, ApiError status 0 "unreachable".
// Not thread safe: one client per thread (each keeps its own connection alive).
class ApiClient {
 public:
  explicit ApiClient(ClientOptions options);
  ~ApiClient();
  ApiClient(const ApiClient&) = delete;
  ApiClient& operator=(const ApiClient&) = delete;

  Health health();
  std::vector<MapView> list_maps();
  MapView get_map(const std::string& map);  // by id or name
  std::optional<MapView> find_map(const std::string& name);
  MapView create_map(const CreateMapRequest& request);
  MapView ensure_map(const std::string& name);  // find, else create (a concurrent creator wins: found then)

  std::vector<SessionStatus> list_sessions(const std::string& map);
  std::optional<SessionStatus> find_session(const std::string& map, const std::string& name);
  SessionStatus get_session(const std::string& map, const std::string& session);
  SessionStatus create_session(const std::string& map, const CreateSessionRequest& request);
  SessionStatus ensure_session(const std::string& map, const CreateSessionRequest& request);
  void delete_map(const std::string& map);
  void delete_session(const std::string& map, const std::string& session);
  SessionStatus reprocess(const std::string& map, const std::string& session, const ReprocessRequest& request);

  ScanInventory scan_inventory(const std::string& map, const std::string& session);
  // `body` is the scan file's bytes as they are (KITTI .bin or PCD).
  PutScanResult put_scan(const std::string& map, const std::string& session, std::uint64_t seq, double stamp,
                         const std::string& body, CloudFormat format);
  std::size_t put_gps(const std::string& map, const std::string& session, const std::vector<GpsFix>& fixes);
  std::size_t put_imu(const std::string& map, const std::string& session, const std::vector<ImuSample>& samples);
  SessionStatus finish(const std::string& map, const std::string& session, const FinishRequest& request);
  // Replaces the session's ground truth (pose i = scan seq i, LiDAR frame); returns the poses stored.
  std::size_t put_ground_truth(const std::string& map, const std::string& session, const Trajectory& truth);

  // A file answer (trajectory, export, points): GET `path_and_query` under the server URL.
  Download download(const std::string& path_and_query);

  const ClientOptions& options() const { return options_; }

 private:
  struct Answer {
    int status = 0;
    std::string body, content_type;
    std::vector<std::pair<std::string, std::string>> headers;
  };
  Answer call(const std::string& method, const std::string& path, const std::string& body = {},
              const std::string& content_type = {});

  ClientOptions options_;
  std::unique_ptr<httplib::Client> http_;
};

}  // namespace artslam::api
