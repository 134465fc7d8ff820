#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace artslam {

// What one stage did, for reports: how much, how long its core took, how far its queue backed up.
struct StageStats {
  std::string name;
  std::uint64_t processed = 0;       // core calls, including those that threw
  std::uint64_t failed = 0;          // core calls that threw
  std::size_t max_queue_depth = 0;   // most items ever waiting in the queue
  std::vector<double> durations_ms;  // core time of each call, in completion order

  double total_ms() const;
  double mean_ms() const;
  // Nearest-rank percentile of the core time, p in [0, 100]; 0 when nothing was processed.
  double percentile_ms(double p) const;
};

}  // namespace artslam
