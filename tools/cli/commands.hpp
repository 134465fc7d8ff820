#pragma once
#include <CLI/CLI.hpp>

namespace artslam::cli {

// Each subcommand registers itself on the app and runs from its callback.
void add_info_command(CLI::App& app);
void add_sim_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_upload_command(CLI::App& app);
void add_status_command(CLI::App& app);
void add_download_command(CLI::App& app);
void add_match_command(CLI::App& app);
void add_export_command(CLI::App& app);
void add_delete_command(CLI::App& app);
void add_reprocess_command(CLI::App& app);
void add_store_commands(CLI::App& app);  // copy-store, migrate

}  // namespace artslam::cli
