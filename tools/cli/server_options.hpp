#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include "api/client.hpp"

namespace artslam::cli {

// The options every command that talks to artslam-server shares: --server, --token, --token-file
// (ARTSLAM_SERVER and ARTSLAM_TOKEN when not given, so tokens need not be on a command line).
struct ServerOptions {
  std::string server, token, token_file;
  double retry_budget_s = 300;
};
void add_server_options(CLI::App& cmd, ServerOptions& o);
// The client for these options; retries are reported on stderr.
api::ClientOptions client_options(const ServerOptions& o);

}  // namespace artslam::cli
