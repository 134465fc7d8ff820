#include <iostream>
#include <nlohmann/json.hpp>

#include "api/client.hpp"
#include "api/json_codec.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/server_options.hpp"
#include "tools/cli/session_wait.hpp"

// artslam status --server URL --map M [--session S] [--json]: a map and its sessions, or one session.

namespace artslam::cli {

namespace {

struct StatusOptions {
  ServerOptions server;
  std::string map, session;
  bool json = false;
};

void run_status(const StatusOptions& o) {
  api::ApiClient client(client_options(o.server));
  if (!o.session.empty()) {
    print_session(client.get_session(o.map, o.session), o.json);
    return;
  }
  const auto sessions = client.list_sessions(o.map);
  if (o.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& s : sessions) list.push_back(api::to_json(s));
    std::cout << nlohmann::json{{"map", api::to_json(client.get_map(o.map))}, {"sessions", list}}.dump(2) << '\n';
    return;
  }
  const auto map = client.get_map(o.map);
  std::cout << "map " << map.id << " '" << map.name << "': " << sessions.size() << " sessions";
  if (map.origin)
    std::cout << ", origin " << map.origin->latitude << ", " << map.origin->longitude << ", " << map.origin->altitude;
  std::cout << '\n';
  for (const auto& s : sessions) print_session(s, false);
}

}  // namespace

void add_status_command(CLI::App& app) {
  auto o = std::make_shared<StatusOptions>();
  auto* cmd = app.add_subcommand("status", "A map's sessions on artslam-server, or one session's progress");
  add_server_options(*cmd, o->server);
  cmd->add_option("--map", o->map, "Map name or id")->required();
  cmd->add_option("--session", o->session, "Session name or id");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] { run_status(*o); });
}

}  // namespace artslam::cli
