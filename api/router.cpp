#include "api/router.hpp"

#include <chrono>
#include <new>
#include <stdexcept>

#include "api/json_codec.hpp"
#include "api/validation.hpp"

namespace artslam::api {

std::optional<std::string> Exchange::query(const char* key) const {
  if (!req.has_param(key)) return std::nullopt;
  return req.get_param_value(key);
}

void reply_json(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  // Replace, not throw: a detail may quote bytes a client sent that are not UTF-8.
  res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), "application/json");
}

void reply_error(httplib::Response& res, const ApiError& error) {
  res.headers.clear();
  if (error.retry_after_s() > 0) res.set_header("Retry-After", std::to_string(error.retry_after_s()));
  reply_json(res, error.status(), error_body(error.code(), error.detail()));
}

nlohmann::json json_body(const httplib::Request& req, std::size_t limit) {
  if (req.body.size() > limit)
    throw payload_too_large("a JSON body may hold at most " + std::to_string(limit) + " bytes, this one has " +
                            std::to_string(req.body.size()));
  if (req.body.empty()) return nullptr;
  try {
    return nlohmann::json::parse(req.body);
  } catch (const nlohmann::json::parse_error& e) {
    throw bad_request(std::string("the body is not valid JSON: ") + e.what());
  }
}

namespace {

// "/v1/maps/{map}/scans/{seq}" -> "/v1/maps/([^/]+)/scans/(\d+)" and the names in order.
std::string template_regex(const std::string& path, std::vector<std::string>& names) {
  std::string regex;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (path[i] != '{') {
      if (path[i] == '.') regex += '\\';
      regex += path[i];
      continue;
    }
    const std::size_t end = path.find('}', i);
    if (end == std::string::npos) throw std::logic_error("route template without '}': " + path);
    names.push_back(path.substr(i + 1, end - i - 1));
    regex += names.back() == "seq" ? R"((\d+))" : "([^/]+)";
    i = end;
  }
  return regex;
}

}  // namespace

void Router::add(const std::string& method, const std::string& path, Access access,
                 std::function<void(Exchange&)> handler, std::size_t body_limit) {
  std::vector<std::string> names;
  const std::string regex = template_regex(path, names);
  const RouteOptions& options = table_.options();
  HttpMetrics& metrics = table_.metrics();
  auto wrapped = [&options, &metrics, method, path, access, names,
                  handler = std::move(handler)](const httplib::Request& req, httplib::Response& res) {
    const auto start = std::chrono::steady_clock::now();
    const auto log = [&](const std::string& level, const std::string& what) {
      if (options.log) options.log(level, method + " " + printable(req.path) + ": " + what);
    };
    try {
      authorize(options.tokens, req.get_header_value("Authorization"), access);  // the guard did; kept for a table used alone
      Exchange ex{req, res, {}};
      for (std::size_t i = 0; i < names.size() && i + 1 < req.matches.size(); ++i) ex.path[names[i]] = req.matches[i + 1];
      handler(ex);
    } catch (const ApiError& e) {
      // 503 is back-pressure or shutdown, answered by design (and counted in /metrics), not a fault.
      if (e.status() >= 500 && e.status() != 503) log("error", e.what());
      reply_error(res, e);
    } catch (const std::invalid_argument& e) {
      reply_error(res, bad_request(e.what()));
    } catch (const nlohmann::json::exception& e) {
      reply_error(res, bad_request(e.what()));
    } catch (const std::bad_alloc&) {
      log("error", "out of memory");
      reply_error(res, unavailable("the server is out of memory for this request", 5));
    } catch (const std::exception& e) {
      log("error", e.what());
      reply_error(res, internal_error(e.what()));
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    metrics.record(path, method, res.status, seconds);
  };
  if (method != "GET" && method != "POST" && method != "PUT" && method != "DELETE")
    throw std::logic_error("unsupported method " + method);
  table_.add(Route{method, path, std::regex(regex), access, body_limit ? body_limit : options.max_json_bytes, true,
                   std::move(wrapped)});
}

}  // namespace artslam::api
