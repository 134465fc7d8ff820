#pragma once
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>

#include "core/types/sensors.hpp"

namespace artslam::api {

// The error body every endpoint returns (DESIGN §7): {"error": short code, "detail": what was wrong}.
nlohmann::json error_body(const std::string& error, const std::string& detail);

// Poses travel as row-major 4x4 arrays of 16 numbers.
nlohmann::json pose_to_json(const Eigen::Isometry3d& pose);
Eigen::Isometry3d pose_from_json(const nlohmann::json& j);  // throws std::invalid_argument

nlohmann::json gps_fix_to_json(const GpsFix& fix);
GpsFix gps_fix_from_json(const nlohmann::json& j);  // throws std::invalid_argument naming the field

}  // namespace artslam::api
