#pragma once
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/types.hpp"
#include "core/types/sensors.hpp"

// JSON of the wire types (docs/api.md). Decoders throw std::invalid_argument naming the field and what is
// wrong with it; the routes answer that as 400 {error: bad_request, detail}.

namespace artslam::api {

// The error body every endpoint returns (DESIGN §7): {"error": short code, "detail": what was wrong}.
nlohmann::json error_body(const std::string& error, const std::string& detail);

// Poses travel as row-major 4x4 arrays of 16 numbers.
nlohmann::json pose_to_json(const Eigen::Isometry3d& pose);
Eigen::Isometry3d pose_from_json(const nlohmann::json& j);  // throws std::invalid_argument

nlohmann::json gps_fix_to_json(const GpsFix& fix);
GpsFix gps_fix_from_json(const nlohmann::json& j);  // throws std::invalid_argument naming the field

// {"stamp", "acc": [3] m/s², "gyro": [3] rad/s, "orientation": [w, x, y, z] (optional, IMU -> ENU)}
nlohmann::json imu_sample_to_json(const ImuSample& sample);
ImuSample imu_sample_from_json(const nlohmann::json& j);

nlohmann::json to_json(const MapView& map);
MapView map_view_from_json(const nlohmann::json& j);
nlohmann::json to_json(const CreateMapRequest& request);
CreateMapRequest create_map_from_json(const nlohmann::json& j);

nlohmann::json to_json(const SessionPlacementView& placement);
nlohmann::json to_json(const SessionStatus& status);
SessionStatus session_status_from_json(const nlohmann::json& j);
nlohmann::json to_json(const CreateSessionRequest& request);
CreateSessionRequest create_session_from_json(const nlohmann::json& j);
nlohmann::json to_json(const FinishRequest& request);
FinishRequest finish_from_json(const nlohmann::json& j);
nlohmann::json to_json(const ReprocessRequest& request);
ReprocessRequest reprocess_from_json(const nlohmann::json& j);

nlohmann::json to_json(const ScanInventory& inventory);
ScanInventory scan_inventory_from_json(const nlohmann::json& j);
nlohmann::json to_json(const PutScanResult& result);

// {"fixes": [...]} / {"samples": [...]}
nlohmann::json gps_batch_to_json(const std::vector<GpsFix>& fixes);
std::vector<GpsFix> gps_batch_from_json(const nlohmann::json& j);
nlohmann::json imu_batch_to_json(const std::vector<ImuSample>& samples);
std::vector<ImuSample> imu_batch_from_json(const nlohmann::json& j);

nlohmann::json to_json(const EnuBox& box);
nlohmann::json to_json(const KeyframeView& keyframe);
// {"points": [[x, y, z, intensity], ...], "keyframes", "points_read"}
nlohmann::json to_json(const RegionPoints& points);
nlohmann::json to_json(const Health& health);
// {"session_id", "from", "to", "from_scan", "to_scan", "from_position": [3], "to_position": [3], "fitness"}
nlohmann::json to_json(const LoopView& loop);
nlohmann::json to_json(const MapOptimizationView& o);
// {"session_id", "state", "frames_compared", "evaluation": {...}, "plots", "series": {"distance_m", "ate_m"},
//  "xy": {"estimate": [[x, y]], "truth": [[x, y]]}}
nlohmann::json to_json(const AccuracyReport& report);

nlohmann::json geo_point_to_json(const GeoPoint& p);  // {"latitude", "longitude", "altitude"}
GeoPoint geo_point_from_json(const nlohmann::json& j, const std::string& what);

}  // namespace artslam::api
