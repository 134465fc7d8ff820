#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <pthread.h>
#include <thread>

#include "artslam/version.hpp"
#include "server/log.hpp"
#include "server/server_app.hpp"
#include "server/server_config.hpp"
#include "storage/open_map_store.hpp"

// artslam-server -c configs/server.yaml [--host H] [--port P] [--store PATH] [--token T | --token-file F]
// Prints "listening on http://HOST:PORT" once it serves; SIGTERM or SIGINT stop it cleanly (issue 7).

int main(int argc, char** argv) {
  using namespace artslam::server;
  CLI::App app{"artslam-server: the ART-SLAM map-building service (docs/api.md)"};
  app.set_version_flag("--version", std::string("artslam-server ") + artslam::kVersion + " (" +
                                        artslam::kGitRevision + ")");
  std::string config_file, host, store, token, token_file, log_level, web_root, instance, products_dir;
  int port = -1, workers = 0;
  app.add_option("-c,--config", config_file, "Server config (YAML; configs/server.yaml documents every key)");
  app.add_option("--host", host, "Listen address (default 127.0.0.1; beyond loopback only with a token)");
  app.add_option("--port", port, "Listen port; 0 = any free port")->check(CLI::Range(0, 65535));
  app.add_option("--store", store,
                 "The map store: a SQLite file (or sqlite:FILE; created if missing), or postgresql://… (docs/deployment.md)");
  app.add_option("--instance", instance, "This process's name in session leases (default <hostname>:<port>)");
  app.add_option("--products-dir", products_dir, "Where finished sessions' map products go (needed with PostgreSQL)");
  app.add_option("--token", token, "A read-write token (prefer --token-file or ARTSLAM_TOKEN: command lines are visible)");
  app.add_option("--token-file", token_file, "A file of read-write tokens, one a line");
  app.add_option("--workers", workers, "Sessions processed at once")->check(CLI::Range(1, 256));
  app.add_option("--log-level", log_level, "debug | info | warn | error");
  app.add_option("--web-root", web_root, "The built web viewer to serve at / (default: the installed one)");
  CLI11_PARSE(app, argc, argv);

  // Signals go to one thread that waits for them; every other thread is started with them blocked.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);  // a client that hangs up must not kill the server

  try {
    ServerConfig config = config_file.empty() ? ServerConfig{} : load_server_config(config_file);
    if (!host.empty()) config.http.host = host;
    if (port >= 0) config.http.port = port;
    if (!store.empty()) config.store.path = store;
    if (!instance.empty()) config.workers.instance = instance;
    if (!products_dir.empty()) config.store.products_dir = products_dir;
    if (workers > 0) config.workers.threads = workers;
    if (!log_level.empty()) config.log.level = log_level;
    if (!web_root.empty()) config.http.web_root = web_root;
    // Each token is checked where it came from, so an error names that place and not the config file.
    const auto add_token = [&](const std::string& t, const char* source) {
      if (t.size() < 8)
        throw std::runtime_error(std::string(source) + ": a token must have at least 8 characters (this one has " +
                                 std::to_string(t.size()) + ")");
      config.tokens.read_write.push_back(t);
    };
    if (!token.empty()) add_token(token, "--token");
    if (!token_file.empty()) config.tokens.read_write_file = token_file;
    if (const char* env = std::getenv("ARTSLAM_TOKEN"); env && *env) add_token(env, "ARTSLAM_TOKEN");
    validate(config, config_file.empty() ? "command line" : config_file);

    Logger log(parse_log_level(config.log.level));
    ServerApp server(config, log);
    std::cout << "listening on http://" << server.host() << ":" << server.port() << std::endl;
    log.info("artslam-server " + std::string(artslam::kVersion) + " serving " + artslam::storage::redacted_location(config.store.path) + " on " +
             server.host() + ":" + std::to_string(server.port()) + " with " + std::to_string(config.workers.threads) +
             " workers");

    bool clean = true;
    std::thread waiter([&] {
      int received = 0;
      sigwait(&signals, &received);
      log.info(std::string("received ") + (received == SIGTERM ? "SIGTERM" : "SIGINT"));
      clean = server.stop();
    });
    server.run();
    waiter.join();
    if (!clean) {
      // Workers still inside a step: everything acknowledged is in the store; leave without waiting.
      log.warn("exiting with workers busy");
      std::_Exit(0);
    }
    log.info("stopped cleanly");
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "artslam-server: error: " << e.what() << '\n';
    return 1;
  }
}
