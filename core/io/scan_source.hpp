#pragma once
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/io/cloud_io.hpp"
#include "core/types/point_cloud.hpp"

namespace artslam {

// Where a drive's scans come from: the files of a folder, the messages of a bag. Scan i is the i-th in
// recording order, read on demand. Implementations are safe to read from one thread at a time.
class ScanSource {
 public:
  virtual ~ScanSource() = default;
  virtual std::size_t size() const = 0;
  // Scan i's points, non-finite ones dropped and counted in `report`. Throws IoError naming the scan.
  virtual PointCloudPtr read(std::size_t i, CloudReadReport* report) const = 0;
  // Scan i as its user finds it: a file's path, or "BAG: TOPIC message K".
  virtual std::string name(std::size_t i) const = 0;
  // Its number of points (artslam info): cheaper than read() where the format says it.
  virtual std::size_t count_points(std::size_t i) const { return read(i, nullptr)->size(); }
  // The file that holds scan i as it is, when there is one (an upload may send it unchanged).
  virtual std::optional<std::filesystem::path> file(std::size_t) const { return std::nullopt; }
};
using ScanSourcePtr = std::shared_ptr<const ScanSource>;

// One scan a file (.bin, .pcd or .ply), in the order given; with `point_times`, each .bin's sidecar of per-point
// times (cloud_io.hpp), one a file.
ScanSourcePtr scan_files(std::vector<std::filesystem::path> files, std::vector<std::filesystem::path> point_times = {});

}  // namespace artslam
