#include <CLI/CLI.hpp>
#include <iostream>

#include "artslam/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"artslam: ART-SLAM LiDAR mapping tools"};
  app.set_version_flag("--version", std::string("artslam ") + artslam::kVersion + " (" + artslam::kGitRevision + ")");
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
