#include "core/geo/gps_screen.hpp"

#include <cmath>
#include <limits>

namespace artslam {

namespace {

constexpr std::size_t kReanchorRun = 3;

bool coordinates_finite(const GpsFix& f) {
  return std::isfinite(f.latitude) && std::isfinite(f.longitude) && std::isfinite(f.altitude) &&
         std::abs(f.latitude) <= 90.0 && std::abs(f.longitude) <= 180.0;
}

std::string rejected(const GpsFix& f, const std::string& why) {
  return "GPS fix at t=" + std::to_string(f.stamp) + " rejected: " + why;
}

// Metres between two fixes, in a local frame at the first (whatever the latitude).
double distance(const GpsFix& from, const GpsFix& to) {
  const EnuFrame local({from.latitude, from.longitude, from.altitude});
  return local.to_enu({to.latitude, to.longitude, to.altitude}).norm();
}

}  // namespace

GpsScreen::GpsScreen(double max_jump_m, double max_speed_mps) : max_jump_m_(max_jump_m), max_speed_mps_(max_speed_mps) {}

void GpsScreen::accept(const GpsFix& fix) {
  last_ = fix;
  held_.push_back(fix);
  ++stretch_;
  ++stats_.accepted;
}

std::vector<GpsFix> GpsScreen::release() {
  std::vector<GpsFix> out;
  if (stretch_ >= kReanchorRun) out.swap(held_);  // enough behind the anchor: none of them can be outvoted
  return out;
}

void GpsScreen::reject_run() {
  stats_.jumps += run_.size();
  warnings_.insert(warnings_.end(), run_warnings_.begin(), run_warnings_.end());
  run_.clear();
  run_warnings_.clear();
}

std::vector<GpsFix> GpsScreen::push(const GpsFix& f) {
  last_stamp_ = f.stamp;
  if (!coordinates_finite(f)) {
    ++stats_.nonfinite, warnings_.push_back(rejected(f, "coordinates not finite or out of range"));
    return {};
  }
  if (f.latitude == 0.0 && f.longitude == 0.0) {
    ++stats_.zero, warnings_.push_back(rejected(f, "zero coordinates (no solution)"));
    return {};
  }
  if (f.status < GpsStatus::kSingle) {
    ++stats_.bad_status, warnings_.push_back(rejected(f, std::string("status ") + std::string(to_string(f.status))));
    return {};
  }
  if (!last_) {
    accept(f);
    return release();
  }
  const double jump = distance(*last_, f);
  if (jump <= max_jump_m_ + max_speed_mps_ * std::abs(f.stamp - last_->stamp)) {
    reject_run();
    accept(f);
    return release();
  }
  // A jump. Several in a row that agree with each other mean the track itself moved.
  if (!run_.empty() && distance(run_.back(), f) > max_jump_m_ + max_speed_mps_ * std::abs(f.stamp - run_.back().stamp))
    reject_run();
  run_.push_back(f);
  run_warnings_.push_back(rejected(f, "jumps " + std::to_string(jump) + " m from the last good fix"));
  if (run_.size() < kReanchorRun) return {};
  // Fewer good fixes behind the anchor than in the run: those were the outliers, not the run.
  std::vector<GpsFix> out;
  if (stretch_ < kReanchorRun) {
    for (const auto& h : held_) ++stats_.jumps, --stats_.accepted, warnings_.push_back(rejected(h, "outvoted by later fixes"));
  } else {
    out.swap(held_);
  }
  held_.clear();
  stretch_ = 0;
  const std::vector<GpsFix> run = std::move(run_);
  run_.clear();
  run_warnings_.clear();
  for (const auto& r : run) accept(r);
  for (auto& r : release()) out.push_back(r);
  return out;
}

std::vector<GpsFix> GpsScreen::flush() {
  reject_run();
  std::vector<GpsFix> out;
  out.swap(held_);
  stretch_ = kReanchorRun;  // nothing pushed later can outvote what is final now
  return out;
}

double GpsScreen::decided_until() const {
  if (!last_stamp_) return -std::numeric_limits<double>::infinity();
  double pending = std::numeric_limits<double>::infinity();
  if (!held_.empty()) pending = held_.front().stamp;
  else if (!run_.empty()) pending = run_.front().stamp;
  if (pending == std::numeric_limits<double>::infinity()) return *last_stamp_;
  return std::nextafter(pending, -std::numeric_limits<double>::infinity());
}

std::vector<GpsFix> screen_gps(const std::vector<GpsFix>& fixes, double max_jump_m, GpsScreenStats* stats,
                               std::vector<std::string>* warnings, double max_speed_mps) {
  GpsScreen screen(max_jump_m, max_speed_mps);
  std::vector<GpsFix> accepted;
  for (const GpsFix& f : fixes)
    for (auto& a : screen.push(f)) accepted.push_back(std::move(a));
  for (auto& a : screen.flush()) accepted.push_back(std::move(a));
  if (stats) *stats = screen.stats();
  if (warnings) warnings->insert(warnings->end(), screen.warnings().begin(), screen.warnings().end());
  return accepted;
}

}  // namespace artslam
