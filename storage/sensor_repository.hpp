#pragma once
#include <optional>
#include <span>
#include <vector>

#include "core/types/sensors.hpp"
#include "storage/records.hpp"
#include "storage/sql.hpp"

// GPS fixes and IMU samples of a session, keyed by stamp (a re-sent batch stores nothing twice).

namespace artslam::storage {

std::size_t insert_gps(SqlConnection& db, SessionId session, std::span<const GpsFix> fixes);  // how many were new
// In stamp order; with `after`, only those stamped later (what a reader that has the rest needs).
std::vector<GpsFix> select_gps(SqlConnection& db, SessionId session, std::optional<double> after = {});
std::size_t insert_imu(SqlConnection& db, SessionId session, std::span<const ImuSample> samples);
std::vector<ImuSample> select_imu(SqlConnection& db, SessionId session, std::optional<double> after = {});

}  // namespace artslam::storage
