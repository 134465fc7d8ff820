#include "core/geo/gps_screen.hpp"

#include <cmath>

namespace artslam {

namespace {

constexpr std::size_t kReanchorRun = 3;

bool coordinates_finite(const GpsFix& f) {
  return std::isfinite(f.latitude) && std::isfinite(f.longitude) && std::isfinite(f.altitude) &&
         std::abs(f.latitude) <= 90.0 && std::abs(f.longitude) <= 180.0;
}

}  // namespace

std::vector<GpsFix> screen_gps(const std::vector<GpsFix>& fixes, double max_jump_m, GpsScreenStats* stats,
                               std::vector<std::string>* warnings, double max_speed_mps) {
  GpsScreenStats s;
  std::vector<GpsFix> accepted;
  std::vector<GpsFix> run;       // consecutive jumps that agree with each other
  std::size_t anchor_start = 0;  // where the current stretch of mutually consistent fixes began
  auto warn = [&](const GpsFix& f, const std::string& why) {
    if (warnings) warnings->push_back("GPS fix at t=" + std::to_string(f.stamp) + " rejected: " + why);
  };
  for (const GpsFix& f : fixes) {
    if (!coordinates_finite(f)) {
      ++s.nonfinite, warn(f, "coordinates not finite or out of range");
      continue;
    }
    if (f.latitude == 0.0 && f.longitude == 0.0) {
      ++s.zero, warn(f, "zero coordinates (no solution)");
      continue;
    }
    if (f.status < GpsStatus::kSingle) {
      ++s.bad_status, warn(f, std::string("status ") + std::string(to_string(f.status)));
      continue;
    }
    if (accepted.empty()) {
      accepted.push_back(f);
      continue;
    }
    // Distances in a local frame at the last accepted fix: metres, whatever the latitude.
    const GpsFix& last = accepted.back();
    const EnuFrame local({last.latitude, last.longitude, last.altitude});
    const double allowed = max_jump_m + max_speed_mps * std::abs(f.stamp - last.stamp);
    if (local.to_enu({f.latitude, f.longitude, f.altitude}).norm() <= allowed) {
      accepted.push_back(f);
      run.clear();
      continue;
    }
    // A jump. Several in a row that agree with each other mean the track itself moved.
    if (!run.empty()) {
      const EnuFrame prev({run.back().latitude, run.back().longitude, run.back().altitude});
      if (prev.to_enu({f.latitude, f.longitude, f.altitude}).norm() >
          max_jump_m + max_speed_mps * std::abs(f.stamp - run.back().stamp))
        run.clear();
    }
    run.push_back(f);
    if (run.size() == kReanchorRun) {
      s.jumps -= kReanchorRun - 1;  // the run's earlier members were counted as jumps: they are accepted now
      if (warnings) warnings->resize(warnings->size() - (kReanchorRun - 1));
      // Fewer good fixes behind us than in the run: those were the outliers, not the run.
      if (accepted.size() - anchor_start < kReanchorRun) {
        for (std::size_t i = anchor_start; i < accepted.size(); ++i) ++s.jumps, warn(accepted[i], "outvoted by later fixes");
        accepted.resize(anchor_start);
      }
      anchor_start = accepted.size();
      for (const auto& r : run) accepted.push_back(r);
      run.clear();
      continue;
    }
    ++s.jumps, warn(f, "jumps " + std::to_string(local.to_enu({f.latitude, f.longitude, f.altitude}).norm()) +
                           " m from the last good fix");
  }
  s.accepted = accepted.size();
  if (stats) *stats = s;
  return accepted;
}

}  // namespace artslam
