#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace artslam::server {

// Everything artslam-server reads from its YAML file (configs/server.yaml documents every key with its
// default); command-line flags override it (server/main.cpp). Plain structs with defaults.
struct ServerConfig {
  struct Http {
    std::string host = "127.0.0.1";  // listen address; beyond loopback only with tokens
    int port = 8080;                 // 0: any free port (the chosen one is printed)
    int threads = 16;                // requests handled at once (a slow or idle connection holds none)
    int read_timeout_s = 30;         // a connection that sends nothing for this long is closed
    int head_timeout_s = 30;         // a request's head must be whole this long after it may begin, else closed
    int max_connections = 2048;      // open at once; beyond, new ones are refused
    int max_connections_per_client = 512;  // open at once from one address
    int shutdown_timeout_s = 20;     // SIGTERM: the exit waits at most this for running steps
    std::string web_root;            // the built viewer served at /; "" = installed copy, else the build's
  } http;
  struct Store {
    std::string path = "artslam.db";  // the SQLite store (created if missing)
    bool keep_raw = false;            // keep raw scans of done sessions (reprocessing needs them)
    std::string products_dir;         // where finished sessions' map products go; "" = beside the store
    std::string scratch_dir;          // where downloads are built; "" = the system temp folder
  } store;
  struct Workers {
    int threads = 2;          // sessions processed at once
    int scans_per_step = 5;   // scans a worker processes before it lets another session have a turn
    int idle_release_s = 60;  // a session waiting for scans keeps its pipeline this long, then resumes from the store
    int max_held = 8;         // pipelines held at once (sessions waiting for scans); the longest idle goes first
    // Several processes on one store (issue 16; docs/deployment.md): this process's name in session leases
    // ("" = <hostname>:<port>; a restart under the same name takes its sessions back at once), how long a
    // lease lasts without renewal (a dead process's sessions are taken over after it), how often the store is
    // polled for sessions nobody holds and for scans uploaded to other processes.
    std::string instance;
    int lease_s = 10;
    int poll_ms = 1000;
  } workers;
  struct TokenConfig {
    std::vector<std::string> read_write, read_only;  // bearer tokens; none at all: /v1 open, loopback only
    std::string read_write_file, read_only_file;     // files with one token a line (kept off command lines)
  } tokens;
  struct Limits {
    std::size_t max_scan_bytes = 64u << 20;    // a scan upload body (413 above)
    std::size_t max_json_bytes = 8u << 20;     // a JSON or OXTS body (413 above)
    std::size_t max_json_points = 2'000'000;   // points in a JSON region answer (413 above)
    std::size_t max_answer_points = 20'000'000;  // points in any region answer or export (413 above)
    int max_heavy_answers = 4;                 // region points and exports built or sent at once (503 above)
    std::size_t max_pending_scans = 5000;      // per session, received but not processed (429 above); 0 = none
    int max_inflight_uploads = 16;             // scan uploads being decoded and stored at once (503 above)
  } limits;
  struct Slam {
    std::vector<std::string> configs;  // SLAM config overlays for every session, in order (configs/*.yaml)
  } slam;
  struct Log {
    std::string level = "info";  // debug | info | warn | error
  } log;
};

// Overlays the YAML file on the defaults. Throws std::runtime_error naming the file, the key and the
// reason: an unknown key, a wrong type, a value out of range. Relative paths in it stay as written.
ServerConfig load_server_config(const std::string& path);
// The same on YAML text (`source` is what errors name).
ServerConfig parse_server_config(const std::string& yaml_text, const std::string& source);

// Every key ("http.host", ...) in order: the file format's reference (a test checks configs/server.yaml).
std::vector<std::string> server_config_keys();

// Range checks of a config built in code or overridden by flags (the same the loader runs).
void validate(const ServerConfig& config, const std::string& source);

}  // namespace artslam::server
