#pragma once
#include <memory>
#include <thread>

#include "fake_runner.hpp"
#include "server/server_app.hpp"
#include "storage/map_store.hpp"

// The real server (ServerApp: store, worker pool, routes) in this process on 127.0.0.1, any free port,
// with the fake runner in place of the SLAM pipeline.

namespace artslam::test {

inline const std::string kWriteToken = "write-token-for-tests";
inline const std::string kReadToken = "read-token-for-tests";

inline server::ServerConfig test_config(const std::filesystem::path& store) {
  server::ServerConfig c;
  c.http.port = 0;
  c.http.shutdown_timeout_s = 5;
  c.store.path = store.string();
  c.store.scratch_dir = store.parent_path().string();
  c.tokens.read_write = {kWriteToken};
  c.tokens.read_only = {kReadToken};
  c.workers.threads = 2;
  return c;
}

class AppHarness {
 public:
  AppHarness(const server::ServerConfig& config, FakeRunnerControl& control)
      : log_(server::LogLevel::kError),
        app_(config, log_, [&control](storage::MapStore& store) { return fake_runners(store, control); }) {
    thread_ = std::thread([this] { app_.run(); });
  }
  ~AppHarness() { stop(); }
  void stop() {
    if (thread_.joinable()) {
      app_.stop();
      thread_.join();
    }
  }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(app_.port()); }
  int port() const { return app_.port(); }
  server::ServerApp& app() { return app_; }
  storage::MapStore& store() { return app_.store(); }

 private:
  server::Logger log_;
  server::ServerApp app_;
  std::thread thread_;
};

}  // namespace artslam::test
