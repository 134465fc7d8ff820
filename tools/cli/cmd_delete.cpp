#include <fstream>
#include <iostream>
#include <sstream>

#include "api/client.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/server_options.hpp"
#include "tools/cli/session_wait.hpp"

// artslam delete --server URL --map M [--session S] --yes: a map with all its sessions, or one session.
// artslam reprocess --server URL --map M --session S [-c overlay.yaml ...] [--wait]: a done or failed session
// mapped again from its raw scans (kept with keep_raw).

namespace artslam::cli {

namespace {

struct DeleteOptions {
  ServerOptions server;
  std::string map, session;
  bool yes = false;
};

void run_delete(const DeleteOptions& o) {
  if (!o.yes) throw CLI::ValidationError("--yes", "deleting cannot be undone: add --yes to confirm");
  api::ApiClient client(client_options(o.server));
  if (o.session.empty()) {
    client.delete_map(o.map);
    std::cout << "map '" << o.map << "' deleted with its sessions\n";
  } else {
    client.delete_session(o.map, o.session);
    std::cout << "session '" << o.session << "' of map '" << o.map << "' deleted\n";
  }
}

struct ReprocessOptions {
  ServerOptions server;
  std::string map, session;
  std::vector<std::string> configs;
  bool wait = false;
};

void run_reprocess(const ReprocessOptions& o) {
  api::ReprocessRequest request;
  for (const auto& file : o.configs) {
    std::ifstream in(file);
    std::ostringstream text;
    if (!in || !(text << in.rdbuf())) throw std::runtime_error(file + ": cannot read the config overlay");
    request.config.push_back(text.str());
  }
  api::ApiClient client(client_options(o.server));
  print_session(client.reprocess(o.map, o.session, request), false);
  if (o.wait) print_session(wait_for_session(client, o.map, o.session), false);
}

}  // namespace

void add_delete_command(CLI::App& app) {
  auto o = std::make_shared<DeleteOptions>();
  auto* cmd = app.add_subcommand("delete", "Delete a map (with its sessions) or one session on artslam-server");
  add_server_options(*cmd, o->server);
  cmd->add_option("--map", o->map, "Map name or id")->required();
  cmd->add_option("--session", o->session, "Session name or id (without it: the whole map)");
  cmd->add_flag("--yes", o->yes, "Confirm: the data cannot be recovered");
  cmd->callback([o] { run_delete(*o); });
}

void add_reprocess_command(CLI::App& app) {
  auto o = std::make_shared<ReprocessOptions>();
  auto* cmd = app.add_subcommand("reprocess", "Map a done or failed session again from its raw scans, with new settings");
  add_server_options(*cmd, o->server);
  cmd->add_option("--map", o->map, "Map name or id")->required();
  cmd->add_option("--session", o->session, "Session name or id")->required();
  cmd->add_option("-c,--config", o->configs, "SLAM config overlays (YAML), applied in order on the server's")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--wait", o->wait, "Wait until the session is done or failed");
  cmd->callback([o] { run_reprocess(*o); });
}

}  // namespace artslam::cli
