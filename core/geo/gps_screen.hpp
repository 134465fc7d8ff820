#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/geo/enu_frame.hpp"
#include "core/types/sensors.hpp"

namespace artslam {

struct GpsScreenStats {
  std::size_t accepted = 0, nonfinite = 0, zero = 0, bad_status = 0, jumps = 0;
  std::size_t rejected() const { return nonfinite + zero + bad_status + jumps; }
};

// Which fixes may become position priors (issue 5: bad GPS never bends the map): finite coordinates
// inside WGS84 ranges, not the (0, 0) a receiver writes without a solution, a status of at least a single
// fix, and no jump: farther than max_jump_m plus max_speed_mps·dt from the last accepted fix. A run of three
// mutually consistent "jumps" is taken as the receiver having been right and the earlier fixes wrong: the
// track re-anchors there; if fewer good fixes stood behind the old anchor, they are withdrawn as outliers.
//
// Causal: fixes are pushed in stamp order as they arrive and each is decided with a bounded look-ahead — an
// accepted fix is held only while fewer than three stand behind the current anchor (it could still be outvoted)
// or a run of jumps is open; the state is the last accepted fix and those few held ones, so the cost per fix
// does not grow with the drive. Pushing a drive fix by fix gives the same fixes as screening it at once.
class GpsScreen {
 public:
  explicit GpsScreen(double max_jump_m, double max_speed_mps = 70.0);

  // The fixes that became final with this one (accepted for good), in stamp order.
  std::vector<GpsFix> push(const GpsFix& fix);
  // No more fixes: the held ones are final as they stand.
  std::vector<GpsFix> flush();
  // Every fix pushed with a stamp at or before this is decided (-inf before the first).
  double decided_until() const;

  const GpsScreenStats& stats() const { return stats_; }
  // Each rejection explained, in the order they became final.
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  void accept(const GpsFix& fix);
  std::vector<GpsFix> release();
  void reject_run();  // the open run of jumps stays rejected

  double max_jump_m_, max_speed_mps_;
  std::optional<GpsFix> last_;      // the last accepted fix
  std::vector<GpsFix> held_;        // accepted since the current anchor, while they could still be outvoted
  std::size_t stretch_ = 0;         // fixes accepted since the current anchor
  std::vector<GpsFix> run_;         // consecutive jumps that agree with each other
  std::vector<std::string> run_warnings_;
  std::optional<double> last_stamp_;
  GpsScreenStats stats_;
  std::vector<std::string> warnings_;
};

// A whole drive's fixes through a GpsScreen.
std::vector<GpsFix> screen_gps(const std::vector<GpsFix>& fixes, double max_jump_m, GpsScreenStats* stats = nullptr,
                               std::vector<std::string>* warnings = nullptr, double max_speed_mps = 70.0);

}  // namespace artslam
