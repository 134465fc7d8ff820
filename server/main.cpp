#include <CLI/CLI.hpp>
#include <iostream>

#include "artslam/version.hpp"

// The HTTP service is built in issue 7; until then the process only reports what it is.
int main(int argc, char** argv) {
  CLI::App app{"artslam-server: the ART-SLAM map-building service"};
  app.set_version_flag("--version", std::string("artslam-server ") + artslam::kVersion + " (" +
                                        artslam::kGitRevision + ")");
  CLI11_PARSE(app, argc, argv);
  std::cerr << "artslam-server " << artslam::kVersion
            << ": the HTTP service is not implemented yet (see issue 7); nothing to serve.\n";
  return 2;
}
