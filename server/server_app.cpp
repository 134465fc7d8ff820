#include "server/server_app.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <thread>
#include <stdexcept>

#include "artslam/version.hpp"
#include "core/config/config.hpp"
#include "server/session_workers.hpp"
#include "server/store_service.hpp"
#include "server/web_assets.hpp"
#include "storage/open_map_store.hpp"
#include "storage/sqlite_map_store.hpp"
#include "api/http_server.hpp"

namespace artslam::server {

namespace {

std::vector<std::string> tokens_in_file(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot read the token file");
  std::vector<std::string> tokens;
  std::size_t line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    tokens.push_back(line.substr(first));
    if (tokens.back().size() < 8)
      throw std::runtime_error(file + ":" + std::to_string(line_no) + ": a token must have at least 8 characters");
  }
  return tokens;
}

// The name this process holds session leases under: the configured one, else <hostname>:<port> (stable across
// restarts, so a restarted server resumes its sessions without waiting for their leases), else with the pid when
// the port is chosen at start.
std::string instance_name(const ServerConfig& c) {
  if (!c.workers.instance.empty()) return c.workers.instance;
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0 || !*host) std::snprintf(host, sizeof host, "localhost");
  return std::string(host) + ":" + (c.http.port ? std::to_string(c.http.port) : "pid" + std::to_string(::getpid()));
}

// Finished sessions' products: the configured folder, else beside a store that is a file (never beside a
// database server's URL).
std::filesystem::path products_root(const ServerConfig& c, const storage::MapStore& store) {
  if (!c.store.products_dir.empty()) return c.store.products_dir;
  if (const auto* file = dynamic_cast<const storage::SqliteMapStore*>(&store)) return file->path().string() + ".products";
  throw std::runtime_error("store " + storage::redacted_location(c.store.path) +
                           ": set store.products_dir (products are written beside a store only when it is a file)");
}

}  // namespace

api::Tokens resolve_tokens(const ServerConfig& config) {
  api::Tokens t;
  t.read_write = config.tokens.read_write;
  t.read_only = config.tokens.read_only;
  if (!config.tokens.read_write_file.empty())
    for (auto& tok : tokens_in_file(config.tokens.read_write_file)) t.read_write.push_back(std::move(tok));
  if (!config.tokens.read_only_file.empty())
    for (auto& tok : tokens_in_file(config.tokens.read_only_file)) t.read_only.push_back(std::move(tok));
  for (const auto* list : {&t.read_write, &t.read_only})
    for (const auto& tok : *list)
      if (tok.size() < 8) throw std::runtime_error("a token must have at least 8 characters");
  return t;
}

ServerApp::ServerApp(const ServerConfig& config, Logger& log, RunnerFactoryMaker runners)
    : config_(config), log_(log) {
  validate(config_, "server config");
  routes_.tokens = resolve_tokens(config_);
  if (routes_.tokens.empty() && !api::is_loopback_host(config_.http.host))
    throw std::runtime_error("refusing to listen on " + config_.http.host +
                             " without a token: configure tokens (--token, --token-file, ARTSLAM_TOKEN, "
                             "tokens.read_write) or listen on 127.0.0.1");
  if (routes_.tokens.empty()) log_.warn("no tokens configured: /v1 is open to every local user of this machine");
  routes_.max_scan_bytes = config_.limits.max_scan_bytes;
  routes_.max_json_bytes = config_.limits.max_json_bytes;
  routes_.max_json_points = config_.limits.max_json_points;
  routes_.version = std::string(kVersion) + " (" + kGitRevision + ")";
  routes_.log = [this](const std::string& level, const std::string& message) {
    log_.log(level == "error" ? LogLevel::kError : LogLevel::kWarn, message);
  };

  // An address that is not one fails before the store file is made.
  api::check_listen_address(config_.http.host);

  ServiceOptions service;
  service.base_config = load_config_layers(config_.slam.configs);
  service.max_pending_scans = config_.limits.max_pending_scans;
  service.max_inflight_uploads = config_.limits.max_inflight_uploads;
  service.max_heavy_answers = config_.limits.max_heavy_answers;
  service.max_answer_points = config_.limits.max_answer_points;
  service.scratch_dir = config_.store.scratch_dir;
  service.version = routes_.version;

  storage::StoreOptions store_options;
  store_options.keep_raw = config_.store.keep_raw;
  store_ = storage::open_map_store(config_.store.path, store_options);
  log_.info("store " + storage::redacted_location(config_.store.path) + " open");
  WorkerOptions workers{config_.workers.threads, config_.workers.scans_per_step, config_.workers.idle_release_s,
                        config_.workers.max_held};
  workers.owner = instance_name(config_);
  RunnerFactory factory =
      runners ? runners(*store_) : processor_runners(*store_, products_root(config_, *store_), workers.owner);
  workers.lease_s = config_.workers.lease_s;
  workers.poll_ms = config_.workers.poll_ms;
  log_.info("instance " + workers.owner + " (session leases of " + std::to_string(workers.lease_s) + " s)");
  workers_ = std::make_unique<SessionWorkers>(*store_, std::move(factory), workers, log_);
  service_ = std::make_unique<StoreService>(*store_, *workers_, std::move(service), log_);

  const auto table = api::bind_routes(*service_, routes_, metrics_);
  if (const auto web = find_web_folder(config_.http.web_root)) {
    bind_web_assets(*table, load_web_assets(*web));
    log_.info("viewer at / from " + web->string());
  } else {
    log_.warn("the web viewer is not built (cmake --build builds it; needs Node.js): / answers 404");
  }
  api::HttpServerOptions http;
  http.host = config_.http.host;
  http.port = config_.http.port;
  http.handler_threads = config_.http.threads;
  http.idle_timeout_s = config_.http.read_timeout_s;
  http.head_timeout_s = config_.http.head_timeout_s;
  http.max_connections = config_.http.max_connections;
  http.max_connections_per_client = config_.http.max_connections_per_client;
  http_ = std::make_unique<api::HttpServer>(http, table);
  port_ = http_->port();
  resumed_ = workers_->resume_unfinished();
  if (resumed_) log_.info("resuming " + std::to_string(resumed_) + " unfinished sessions");
}

ServerApp::~ServerApp() { stop(); }

void ServerApp::run() {
  std::unique_lock lock(run_mutex_);
  stopped_cv_.wait(lock, [&] { return stopped_; });
}

bool ServerApp::stop() {
  {
    std::lock_guard lock(run_mutex_);
    if (stopped_) return clean_;
    stopped_ = true;
  }
  log_.info("stopping: no new requests; workers end their turn");
  service_->set_stopping();
  const auto timeout = config_.http.shutdown_timeout_s;
  // Slow and idle clients are closed with the listener; requests being handled get the timeout.
  bool clean = http_->stop(timeout);
  if (!clean) log_.warn("some requests were still being handled after " + std::to_string(timeout) + " s");
  clean = workers_->stop(std::chrono::seconds(timeout)) && clean;
  if (!clean)
    log_.warn("some workers were still busy after " + std::to_string(timeout) +
              " s; their sessions resume from the last persisted step at the next start");
  clean_ = clean;
  stopped_cv_.notify_all();
  return clean;
}

}  // namespace artslam::server
