#include "server/server_config.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <variant>

#include "server/log.hpp"

namespace artslam::server {

namespace {

using Slot = std::variant<bool*, int*, std::size_t*, std::string*, std::vector<std::string>*>;
struct Field {
  std::string key;  // section.name
  Slot slot;
};

// The one list of the file's keys: the loader, the key list and the documentation test walk it.
std::vector<Field> fields(ServerConfig& c) {
  return {{"http.host", &c.http.host},
          {"http.port", &c.http.port},
          {"http.threads", &c.http.threads},
          {"http.read_timeout_s", &c.http.read_timeout_s},
          {"http.head_timeout_s", &c.http.head_timeout_s},
          {"http.max_connections", &c.http.max_connections},
          {"http.max_connections_per_client", &c.http.max_connections_per_client},
          {"http.shutdown_timeout_s", &c.http.shutdown_timeout_s},
          {"http.web_root", &c.http.web_root},
          {"store.path", &c.store.path},
          {"store.keep_raw", &c.store.keep_raw},
          {"store.products_dir", &c.store.products_dir},
          {"store.scratch_dir", &c.store.scratch_dir},
          {"workers.threads", &c.workers.threads},
          {"workers.scans_per_step", &c.workers.scans_per_step},
          {"workers.idle_release_s", &c.workers.idle_release_s},
          {"workers.max_held", &c.workers.max_held},
          {"workers.instance", &c.workers.instance},
          {"workers.lease_s", &c.workers.lease_s},
          {"workers.poll_ms", &c.workers.poll_ms},
          {"tokens.read_write", &c.tokens.read_write},
          {"tokens.read_only", &c.tokens.read_only},
          {"tokens.read_write_file", &c.tokens.read_write_file},
          {"tokens.read_only_file", &c.tokens.read_only_file},
          {"limits.max_scan_bytes", &c.limits.max_scan_bytes},
          {"limits.max_json_bytes", &c.limits.max_json_bytes},
          {"limits.max_json_points", &c.limits.max_json_points},
          {"limits.max_answer_points", &c.limits.max_answer_points},
          {"limits.max_heavy_answers", &c.limits.max_heavy_answers},
          {"limits.max_pending_scans", &c.limits.max_pending_scans},
          {"limits.max_inflight_uploads", &c.limits.max_inflight_uploads},
          {"slam.configs", &c.slam.configs},
          {"log.level", &c.log.level}};
}

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& why) {
  throw std::runtime_error(source + ": " + key + ": " + why);
}

void read_value(const YAML::Node& node, const Slot& slot, const std::string& source, const std::string& key) {
  try {
    std::visit(
        [&](auto* target) {
          using T = std::remove_pointer_t<decltype(target)>;
          if constexpr (std::is_same_v<T, std::vector<std::string>>) {
            if (node.IsNull()) return target->clear();
            if (!node.IsSequence()) fail(source, key, "must be a list of strings");
            target->clear();
            for (const auto& item : node) target->push_back(item.as<std::string>());
          } else if constexpr (std::is_same_v<T, std::string>) {
            if (node.IsNull()) return target->clear();
            if (!node.IsScalar()) fail(source, key, "must be a string");
            *target = node.as<std::string>();
          } else if constexpr (std::is_same_v<T, std::size_t>) {
            if (!node.IsScalar() || node.Scalar().find('-') != std::string::npos)
              fail(source, key, "must be a non-negative integer");
            *target = node.as<std::size_t>();
          } else {
            if (!node.IsScalar()) fail(source, key, "must be a single value");
            *target = node.as<T>();
          }
        },
        slot);
  } catch (const YAML::Exception&) {
    fail(source, key, "'" + (node.IsScalar() ? node.Scalar() : std::string("?")) + "' has the wrong type");
  }
}

void check_range(const std::string& source, const std::string& key, long long v, long long lo, long long hi) {
  if (v < lo || v > hi)
    fail(source, key, std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

}  // namespace

void validate(const ServerConfig& c, const std::string& source) {
  if (c.http.host.empty()) fail(source, "http.host", "must not be empty");
  check_range(source, "http.port", c.http.port, 0, 65535);
  check_range(source, "http.threads", c.http.threads, 1, 256);
  check_range(source, "http.read_timeout_s", c.http.read_timeout_s, 1, 3600);
  check_range(source, "http.head_timeout_s", c.http.head_timeout_s, 1, 3600);
  check_range(source, "http.max_connections", c.http.max_connections, 1, 100000);
  check_range(source, "http.max_connections_per_client", c.http.max_connections_per_client, 1, 100000);
  check_range(source, "http.shutdown_timeout_s", c.http.shutdown_timeout_s, 1, 3600);
  if (c.store.path.empty()) fail(source, "store.path", "must not be empty");
  check_range(source, "workers.threads", c.workers.threads, 1, 256);
  check_range(source, "workers.scans_per_step", c.workers.scans_per_step, 1, 10000);
  check_range(source, "workers.idle_release_s", c.workers.idle_release_s, 0, 86400);
  check_range(source, "workers.max_held", c.workers.max_held, 1, 10000);
  check_range(source, "workers.lease_s", c.workers.lease_s, 1, 3600);
  check_range(source, "workers.poll_ms", c.workers.poll_ms, 10, 60000);
  if (c.workers.poll_ms >= 1000 * c.workers.lease_s) fail(source, "workers.poll_ms", "must be shorter than the lease");
  if (c.limits.max_scan_bytes < 16) fail(source, "limits.max_scan_bytes", "must be at least 16");
  if (c.limits.max_json_bytes < 1024) fail(source, "limits.max_json_bytes", "must be at least 1024");
  check_range(source, "limits.max_inflight_uploads", c.limits.max_inflight_uploads, 1, 4096);
  check_range(source, "limits.max_heavy_answers", c.limits.max_heavy_answers, 1, 1024);
  if (c.limits.max_answer_points < 1) fail(source, "limits.max_answer_points", "must be at least 1");
  for (const auto& t : c.tokens.read_write)
    if (t.size() < 8) fail(source, "tokens.read_write", "tokens must have at least 8 characters");
  for (const auto& t : c.tokens.read_only)
    if (t.size() < 8) fail(source, "tokens.read_only", "tokens must have at least 8 characters");
  try {
    parse_log_level(c.log.level);
  } catch (const std::invalid_argument& e) {
    fail(source, "log.level", e.what());
  }
}

ServerConfig parse_server_config(const std::string& text, const std::string& source) {
  ServerConfig config;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(source + ": not valid YAML: " + e.what());
  }
  if (root.IsNull()) return config;
  if (!root.IsMap()) throw std::runtime_error(source + ": expected a mapping of sections (http, store, ...)");
  const auto list = fields(config);
  for (const auto& section : root) {
    const std::string name = section.first.as<std::string>();
    if (!section.second.IsMap() && !section.second.IsNull()) fail(source, name, "must be a mapping");
    bool known_section = false;
    for (const auto& f : list) known_section |= f.key.rfind(name + ".", 0) == 0;
    if (!known_section) fail(source, name, "unknown section");
    if (section.second.IsNull()) continue;
    for (const auto& item : section.second) {
      const std::string key = name + "." + item.first.as<std::string>();
      const Field* field = nullptr;
      for (const auto& f : list)
        if (f.key == key) field = &f;
      if (!field) fail(source, key, "unknown key");
      read_value(item.second, field->slot, source, key);
    }
  }
  validate(config, source);
  return config;
}

ServerConfig load_server_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the server config");
  std::stringstream text;
  text << in.rdbuf();
  return parse_server_config(text.str(), path);
}

std::vector<std::string> server_config_keys() {
  ServerConfig c;
  std::vector<std::string> keys;
  for (const auto& f : fields(c)) keys.push_back(f.key);
  return keys;
}

}  // namespace artslam::server
