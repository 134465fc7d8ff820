#pragma once
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/geo/enu_frame.hpp"
#include "core/io/dataset.hpp"
#include "core/types/sensors.hpp"

namespace artslam {

// Where the LiDAR truly was on the Earth, scan by scan: poses in the ENU frame at `origin`.
struct GeoTruth {
  std::string kind;  // "simulator" (exact) or "oxts" (the drive's own GPS/INS: agreement, not accuracy)
  GeoPoint origin;
  std::vector<double> stamps;  // when each pose held (OXTS packets have their own clock)
  std::vector<Eigen::Isometry3d> T_enu_lidar;
};

// The simulator's groundtruth/poses_lidar_enu_kitti.txt with origin.txt, else KITTI raw OXTS packets with the
// IMU-to-LiDAR calibration. Nothing when the dataset has neither.
std::optional<GeoTruth> load_geo_truth(const Dataset& dataset);

// How far the georeferenced trajectory is from the truth on the Earth, beside the GPS it was made from.
struct GeorefEvaluation {
  std::string truth_kind;
  std::size_t frames = 0;
  double rmse_m = 0, rmse_horizontal_m = 0, max_m = 0;
  Eigen::Vector3d mean_error = Eigen::Vector3d::Zero();  // ENU, estimate minus truth
  // The GPS fixes at the scans against the truth antenna positions: all of them, and the drive-mean of those
  // the back end could use (accepted by screening), each weighted by its reported inverse variance — the part
  // of the GPS error no fusion can see.
  std::size_t gps_fixes = 0;
  double gps_rmse_m = 0;
  Eigen::Vector3d gps_mean_error = Eigen::Vector3d::Zero();
  double rmse_about_gps_mean_m = 0;  // RMSE of (estimate error - gps_mean_error)
};

// `map_poses`: one LiDAR pose per scan in the ENU frame `map`, at `stamps`. `all_fixes` as recorded,
// `used_fixes` after screening; `lever_arm` the GPS antenna in the LiDAR frame. The truth is interpolated to
// each scan's and each fix's stamp.
GeorefEvaluation evaluate_georef(const GeoTruth& truth, const std::vector<Eigen::Isometry3d>& map_poses,
                                 const EnuFrame& map, const std::vector<double>& stamps,
                                 const std::vector<GpsFix>& all_fixes, const std::vector<GpsFix>& used_fixes,
                                 const Eigen::Vector3d& lever_arm);

std::string georef_evaluation_json(const GeorefEvaluation& e);

}  // namespace artslam
