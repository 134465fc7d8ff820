#include "api/client.hpp"

#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "api/bodies.hpp"
#include "api/errors.hpp"
#include "api/json_codec.hpp"
#include "api/validation.hpp"

namespace artslam::api {

namespace {

bool retryable(int status) { return status == 429 || status == 502 || status == 503 || status == 504; }

ApiError error_from(int status, const std::string& body) {
  try {
    const auto j = nlohmann::json::parse(body);
    if (j.is_object() && j.contains("error") && j.contains("detail"))
      return {status, j["error"].get<std::string>(), j["detail"].get<std::string>()};
  } catch (const nlohmann::json::exception&) {
  }
  return {status, "http_" + std::to_string(status), body.substr(0, 200)};
}

nlohmann::json parse_answer(const std::string& body, const std::string& what) {
  try {
    return nlohmann::json::parse(body);
  } catch (const nlohmann::json::exception& e) {
    throw ApiError(0, "bad_answer", what + ": the server's answer is not JSON: " + e.what());
  }
}

std::string ref_path(const std::string& map) { return "/v1/maps/" + map; }
std::string ref_path(const std::string& map, const std::string& session) {
  return "/v1/maps/" + map + "/sessions/" + session;
}

}  // namespace

ApiClient::ApiClient(ClientOptions options) : options_(std::move(options)) {
  http_ = std::make_unique<httplib::Client>(options_.url);
  if (!http_->is_valid()) throw ApiError(0, "bad_url", "not a server URL: '" + options_.url + "' (http://host:port)");
  const auto sec = static_cast<time_t>(std::ceil(options_.timeout_s));
  http_->set_connection_timeout(sec);
  http_->set_read_timeout(sec);
  http_->set_write_timeout(sec);
  http_->set_keep_alive(true);
  http_->set_tcp_nodelay(true);  // small requests must not wait for delayed ACKs (Nagle)
}

ApiClient::~ApiClient() = default;

ApiClient::Answer ApiClient::call(const std::string& method, const std::string& path, const std::string& body,
                                  const std::string& content_type) {
  httplib::Headers headers;
  if (!options_.token.empty()) headers.emplace("Authorization", "Bearer " + options_.token);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.retry_budget_s);
  double backoff = 0.25;
  for (;;) {
    httplib::Result res = method == "GET"    ? http_->Get(path, headers)
                          : method == "PUT"  ? http_->Put(path, headers, body, content_type)
                          : method == "POST" ? http_->Post(path, headers, body, content_type)
                                             : http_->Delete(path, headers, body, content_type);
    std::string failure;
    double wait = backoff;
    int status = 0;
    if (!res) {
      failure = method + " " + path + ": no answer from " + options_.url + " (" + httplib::to_string(res.error()) + ")";
    } else if (retryable(res->status)) {
      status = res->status;
      failure = method + " " + path + ": " + error_from(res->status, res->body).what();
      if (res->has_header("Retry-After")) {
        try {
          wait = std::clamp(std::stod(res->get_header_value("Retry-After")), 0.05, 60.0);
        } catch (...) {
        }
      }
    } else {
      if (res->status >= 400) throw error_from(res->status, res->body);
      Answer a{res->status, res->body, res->get_header_value("Content-Type"), {}};
      for (const auto& [k, v] : res->headers) a.headers.emplace_back(k, v);
      return a;
    }
    if (std::chrono::steady_clock::now() + std::chrono::duration<double>(wait) > deadline)
      throw ApiError(status, status ? "gave_up" : "unreachable",
                     failure + "; gave up after " + std::to_string(static_cast<int>(options_.retry_budget_s)) + " s");
    if (options_.on_retry) options_.on_retry(failure, wait);
    std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    backoff = std::min(backoff * 2, 8.0);
  }
}

Health ApiClient::health() {
  const auto j = parse_answer(call("GET", "/healthz").body, "health");
  Health h;
  h.status = j.value("status", "");
  h.version = j.value("version", "");
  h.uptime_s = j.value("uptime_s", 0.0);
  h.store = j.value("store", "");
  if (const auto t = j.find("scan_types"); t != j.end() && t->is_array())
    for (const auto& v : *t)
      if (v.is_string()) h.scan_types.push_back(v.get<std::string>());
  return h;
}

std::vector<MapView> ApiClient::list_maps() {
  std::vector<MapView> out;
  const auto j = parse_answer(call("GET", "/v1/maps").body, "maps");
  for (const auto& m : j.at("maps")) out.push_back(map_view_from_json(m));
  return out;
}

MapView ApiClient::get_map(const std::string& map) {
  return map_view_from_json(parse_answer(call("GET", ref_path(map)).body, "map"));
}

std::optional<MapView> ApiClient::find_map(const std::string& name) {
  validate_name(name, "map");
  const auto j = parse_answer(call("GET", "/v1/maps?name=" + name).body, "maps");
  for (const auto& m : j.at("maps"))
    if (m.value("name", "") == name) return map_view_from_json(m);
  return std::nullopt;
}

MapView ApiClient::create_map(const CreateMapRequest& request) {
  validate_name(request.name, "map");
  return map_view_from_json(parse_answer(call("POST", "/v1/maps", to_json(request).dump(), "application/json").body, "map"));
}

MapView ApiClient::ensure_map(const std::string& name) {
  if (auto m = find_map(name)) return *m;
  try {
    return create_map({name, std::nullopt});
  } catch (const ApiError& e) {
    if (e.status() != 409) throw;
  }
  if (auto m = find_map(name)) return *m;
  throw ApiError(409, "conflict", "map '" + name + "' could neither be found nor created");
}

std::vector<SessionStatus> ApiClient::list_sessions(const std::string& map) {
  std::vector<SessionStatus> out;
  const auto j = parse_answer(call("GET", ref_path(map) + "/sessions").body, "sessions");
  for (const auto& s : j.at("sessions")) out.push_back(session_status_from_json(s));
  return out;
}

std::optional<SessionStatus> ApiClient::find_session(const std::string& map, const std::string& name) {
  validate_name(name, "session");
  const auto j = parse_answer(call("GET", ref_path(map) + "/sessions?name=" + name).body, "sessions");
  for (const auto& s : j.at("sessions"))
    if (s.value("name", "") == name) return session_status_from_json(s);
  return std::nullopt;
}

SessionStatus ApiClient::get_session(const std::string& map, const std::string& session) {
  return session_status_from_json(parse_answer(call("GET", ref_path(map, session)).body, "session"));
}

SessionStatus ApiClient::create_session(const std::string& map, const CreateSessionRequest& request) {
  validate_name(request.name, "session");
  return session_status_from_json(
      parse_answer(call("POST", ref_path(map) + "/sessions", to_json(request).dump(), "application/json").body, "session"));
}

SessionStatus ApiClient::ensure_session(const std::string& map, const CreateSessionRequest& request) {
  if (auto s = find_session(map, request.name)) return *s;
  try {
    return create_session(map, request);
  } catch (const ApiError& e) {
    if (e.status() != 409) throw;
  }
  if (auto s = find_session(map, request.name)) return *s;
  throw ApiError(409, "conflict", "session '" + request.name + "' could neither be found nor created");
}

ScanInventory ApiClient::scan_inventory(const std::string& map, const std::string& session) {
  // Page by page: the ranges are as many as the gaps between the scans the server holds.
  ScanInventory all;
  for (std::uint64_t from = 0;;) {
    auto page = scan_inventory_from_json(parse_answer(
        call("GET", ref_path(map, session) + "/scans?limit=" + std::to_string(InventoryPage::kMaxLimit) +
                        "&from=" + std::to_string(from)).body,
        "inventory"));
    all.received = page.received, all.expected = page.expected, all.missing_count = page.missing_count;
    all.missing.insert(all.missing.end(), page.missing.begin(), page.missing.end());
    if (!page.more || page.missing.empty()) return all;
    from = page.missing.back().last + 1;
  }
}

PutScanResult ApiClient::put_scan(const std::string& map, const std::string& session, std::uint64_t seq, double stamp,
                                  const std::string& body, CloudFormat format) {
  char stamp_text[64];
  std::snprintf(stamp_text, sizeof stamp_text, "%.9f", stamp);
  const auto a = call("PUT", ref_path(map, session) + "/scans/" + std::to_string(seq) + "?stamp=" + stamp_text, body,
                      scan_media_type(format));
  const auto j = parse_answer(a.body, "scan");
  return {j.value("stored", false), j.value("seq", seq)};
}

std::size_t ApiClient::put_gps(const std::string& map, const std::string& session, const std::vector<GpsFix>& fixes) {
  const auto a = call("POST", ref_path(map, session) + "/gps", gps_batch_to_json(fixes).dump(), "application/json");
  return parse_answer(a.body, "gps").value("new", std::size_t{0});
}

std::size_t ApiClient::put_imu(const std::string& map, const std::string& session,
                               const std::vector<ImuSample>& samples) {
  const auto a = call("POST", ref_path(map, session) + "/imu", imu_batch_to_json(samples).dump(), "application/json");
  return parse_answer(a.body, "imu").value("new", std::size_t{0});
}

void ApiClient::delete_map(const std::string& map) { call("DELETE", ref_path(map)); }

void ApiClient::delete_session(const std::string& map, const std::string& session) {
  call("DELETE", ref_path(map, session));
}

SessionStatus ApiClient::reprocess(const std::string& map, const std::string& session, const ReprocessRequest& request) {
  const auto a = call("POST", ref_path(map, session) + "/reprocess", to_json(request).dump(), "application/json");
  return session_status_from_json(parse_answer(a.body, "reprocess"));
}

SessionStatus ApiClient::finish(const std::string& map, const std::string& session, const FinishRequest& request) {
  const auto a = call("POST", ref_path(map, session) + "/finish", to_json(request).dump(), "application/json");
  return session_status_from_json(parse_answer(a.body, "finish"));
}

std::size_t ApiClient::put_ground_truth(const std::string& map, const std::string& session, const Trajectory& truth) {
  const auto a = call("PUT", ref_path(map, session) + "/groundtruth", kitti_trajectory_text(truth), kKittiPosesType);
  return parse_answer(a.body, "ground truth").value("poses", std::size_t{0});
}

Download ApiClient::download(const std::string& path_and_query) {
  auto a = call("GET", path_and_query);
  Download d;
  d.content_type = a.content_type;
  d.body = std::move(a.body);
  for (auto& [k, v] : a.headers) d.headers[k] = v;
  return d;
}

}  // namespace artslam::api
