#pragma once
// Where the benchmarks find the shared measurement data (KITTI scans and the like; never used by tests).
// ARTSLAM_DATA names the folder; by default it is ../shared/data beside the checkout. Each benchmark says on
// stderr which folder it used, or that it found none and what it skipped.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace artslam::bench {

inline std::filesystem::path data_root() {
  if (const char* env = std::getenv("ARTSLAM_DATA"); env && *env) return env;
  return std::filesystem::path(ARTSLAM_SOURCE_DIR).parent_path() / "shared" / "data";
}

// `relative` inside the data folder, or empty (with a note on stderr) when it is not there.
inline std::filesystem::path data_path(const std::filesystem::path& relative, const char* what_is_skipped) {
  const std::filesystem::path p = data_root() / relative;
  if (std::filesystem::exists(p)) {
    std::fprintf(stderr, "data: %s\n", p.string().c_str());
    return p;
  }
  std::fprintf(stderr, "data: %s not found (set ARTSLAM_DATA to the data folder): %s skipped\n", p.string().c_str(),
               what_is_skipped);
  return {};
}

inline constexpr const char* kKittiRaw0013 = "kitti_raw_2011_09_26_drive_0013_first64";
inline constexpr const char* kKittiRaw0013Sync = "kitti_raw_2011_09_26_drive_0013_first64/2011_09_26/2011_09_26_drive_0013_sync";

}  // namespace artslam::bench
