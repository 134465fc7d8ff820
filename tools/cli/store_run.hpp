#pragma once
#include <filesystem>
#include <string>

#include "core/config/slam_config.hpp"
#include "core/io/dataset.hpp"

namespace artslam::cli {

struct StoreRunOptions {
  std::filesystem::path store;
  std::string map = "default";
  std::string session;  // default: the dataset folder's name
  bool localize = false;  // a localisation-only session (storage SessionSpec::localize)
};

// `artslam run DATASET --store FILE.db`: the drive goes into the store's inbox (what is already there is
// skipped), the session recorder processes it step by step (each step durable), and the outputs are written
// from the store. Run again after an interruption, it resumes the session; on a finished session it says so
// and writes the outputs from the store.
void run_into_store(const Dataset& dataset, const SlamConfig& config, const StoreRunOptions& options,
                    const std::filesystem::path& out);

}  // namespace artslam::cli
