#include "core/types/sensors.hpp"

namespace artslam {

std::string_view to_string(GpsStatus status) {
  switch (status) {
    case GpsStatus::kInvalid: return "invalid";
    case GpsStatus::kNoFix: return "no_fix";
    case GpsStatus::kSingle: return "single";
    case GpsStatus::kDifferential: return "differential";
    case GpsStatus::kRtkFloat: return "rtk_float";
    case GpsStatus::kRtkFixed: return "rtk_fixed";
  }
  return "invalid";
}

}  // namespace artslam
