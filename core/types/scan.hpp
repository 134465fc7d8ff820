#pragma once
#include <cstdint>
#include <memory>

#include "core/types/point_cloud.hpp"

namespace artslam {

// Consecutive scan seqs, [first, last]: how missing seqs are listed (never one entry per seq).
struct SeqRange {
  std::uint64_t first = 0, last = 0;
  std::uint64_t size() const { return last - first + 1; }
  bool operator==(const SeqRange&) const = default;
};

// One LiDAR sweep as it enters the pipeline. `seq` is the scan's index in its drive (0-based).
struct Scan {
  std::uint64_t seq = 0;
  double stamp = 0.0;  // seconds
  PointCloudConstPtr cloud;
};

using ScanConstPtr = std::shared_ptr<const Scan>;

}  // namespace artslam
