#pragma once
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>

#include "api/http_metrics.hpp"
#include "api/routes.hpp"
#include "server/log.hpp"
#include "server/server_config.hpp"
#include "server/session_runner.hpp"

namespace artslam::api {
class HttpServer;
}

namespace artslam::server {

class SessionWorkers;
class StoreService;

// Tokens from the config's lists and token files (one a line; blank lines and '#' comments skipped).
// Throws std::runtime_error naming an unreadable file or a token shorter than 8 characters.
api::Tokens resolve_tokens(const ServerConfig& config);

// The whole service (issue 7): opens the store, starts the worker pool and resumes every unfinished
// session, binds the listen address, and serves the API until stop(). Refuses to listen beyond loopback
// without a token. `runners` replaces the SLAM processor (tests): given the store, it makes the factory;
// empty: storage::SessionProcessor.
using RunnerFactoryMaker = std::function<RunnerFactory(storage::MapStore&)>;

class ServerApp {
 public:
  ServerApp(const ServerConfig& config, Logger& log, RunnerFactoryMaker runners = {});
  ~ServerApp();
  ServerApp(const ServerApp&) = delete;
  ServerApp& operator=(const ServerApp&) = delete;

  int port() const { return port_; }
  const std::string& host() const { return config_.http.host; }
  std::size_t resumed_sessions() const { return resumed_; }
  storage::MapStore& store() { return *store_; }

  // Serves (from the constructor on) until stop(); returns once stopped.
  void run();
  // From any thread (the SIGTERM handler's): stop accepting, finish the requests in flight, let the
  // workers end their turn within http.shutdown_timeout_s. Returns false if some worker did not stop in
  // time (its session resumes from its last persisted step at the next start). Idempotent.
  bool stop();

 private:
  ServerConfig config_;
  Logger& log_;
  api::RouteOptions routes_;
  api::HttpMetrics metrics_;
  std::unique_ptr<storage::MapStore> store_;
  std::unique_ptr<SessionWorkers> workers_;
  std::unique_ptr<StoreService> service_;
  std::unique_ptr<api::HttpServer> http_;
  int port_ = 0;
  std::size_t resumed_ = 0;
  std::mutex run_mutex_;
  std::condition_variable stopped_cv_;
  bool stopped_ = false;
  std::atomic<bool> clean_{true};
};

}  // namespace artslam::server
