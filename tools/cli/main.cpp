#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "artslam/version.hpp"
#include "tools/cli/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"artslam: ART-SLAM LiDAR mapping tools"};
  app.set_version_flag("--version", std::string("artslam ") + artslam::kVersion + " (" + artslam::kGitRevision + ")");
  app.require_subcommand(1);
  artslam::cli::add_info_command(app);
  artslam::cli::add_sim_command(app);
  artslam::cli::add_eval_command(app);
  artslam::cli::add_run_command(app);
  artslam::cli::add_upload_command(app);
  artslam::cli::add_status_command(app);
  artslam::cli::add_download_command(app);
  artslam::cli::add_match_command(app);
  artslam::cli::add_export_command(app);
  artslam::cli::add_delete_command(app);
  artslam::cli::add_reprocess_command(app);
  artslam::cli::add_store_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "artslam: error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
