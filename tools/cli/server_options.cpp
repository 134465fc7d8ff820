#include "tools/cli/server_options.hpp"

#include <cstdlib>
#include <fstream>
#include <iostream>

namespace artslam::cli {

void add_server_options(CLI::App& cmd, ServerOptions& o) {
  cmd.add_option("--server", o.server, "Server URL (default: $ARTSLAM_SERVER, else http://127.0.0.1:8080)");
  cmd.add_option("--token", o.token, "Bearer token (default: $ARTSLAM_TOKEN)");
  cmd.add_option("--token-file", o.token_file, "A file whose first line is the token");
  cmd.add_option("--retry-budget", o.retry_budget_s, "Seconds a call keeps retrying an unreachable or busy server")
      ->capture_default_str();
}

api::ClientOptions client_options(const ServerOptions& o) {
  api::ClientOptions c;
  c.url = o.server;
  if (c.url.empty())
    if (const char* env = std::getenv("ARTSLAM_SERVER"); env && *env) c.url = env;
  if (c.url.empty()) c.url = "http://127.0.0.1:8080";
  c.token = o.token;
  if (c.token.empty() && !o.token_file.empty()) {
    std::ifstream in(o.token_file);
    if (!in) throw std::runtime_error(o.token_file + ": cannot read the token file");
    std::getline(in, c.token);
    while (!c.token.empty() && (c.token.back() == '\r' || c.token.back() == ' ')) c.token.pop_back();
  }
  if (c.token.empty())
    if (const char* env = std::getenv("ARTSLAM_TOKEN"); env && *env) c.token = env;
  c.retry_budget_s = o.retry_budget_s;
  c.on_retry = [](const std::string& what, double wait) {
    std::cerr << "\nretrying in " << wait << " s: " << what << '\n';
  };
  return c;
}

}  // namespace artslam::cli
