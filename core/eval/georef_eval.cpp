#include "core/eval/georef_eval.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/io/io_error.hpp"
#include "core/io/oxts.hpp"

namespace artslam {

namespace fs = std::filesystem;

std::optional<GeoTruth> load_geo_truth(const Dataset& dataset) {
  const fs::path sim_poses = dataset.root / "groundtruth" / "poses_lidar_enu_kitti.txt";
  const fs::path sim_origin = dataset.root / "groundtruth" / "origin.txt";
  GeoTruth truth;
  if (fs::is_regular_file(sim_poses) && fs::is_regular_file(sim_origin)) {
    std::ifstream in(sim_origin);
    if (!(in >> truth.origin.latitude >> truth.origin.longitude >> truth.origin.altitude))
      throw IoError(sim_origin, "expected 'latitude longitude altitude'");
    truth.kind = "simulator";
    const Trajectory poses = read_kitti_trajectory(sim_poses);
    truth.T_enu_lidar.assign(poses.poses.begin(), poses.poses.end());
    truth.stamps = dataset.stamps;
  } else if (!dataset.oxts.empty() && dataset.T_lidar_imu && dataset.oxts.size() == dataset.size()) {
    truth.kind = "oxts";
    const auto& first = dataset.oxts.front();
    truth.origin = GeoPoint{first.lat, first.lon, first.alt};
    const EnuFrame frame(truth.origin);
    const Eigen::Isometry3d T_imu_lidar = dataset.T_lidar_imu->inverse();
    truth.stamps.clear();
    for (const auto& g : dataset.gps) truth.stamps.push_back(g.stamp);  // one fix per packet, its stamp
    for (const auto& r : dataset.oxts) {
      Eigen::Isometry3d T_enu_imu = Eigen::Isometry3d::Identity();
      const auto imu = imu_sample_from_oxts(r, 0.0);
      if (imu.orientation) T_enu_imu.linear() = imu.orientation->toRotationMatrix();
      T_enu_imu.translation() = frame.to_enu(GeoPoint{r.lat, r.lon, r.alt});
      truth.T_enu_lidar.push_back(T_enu_imu * T_imu_lidar);
    }
  } else {
    return std::nullopt;
  }
  if (truth.T_enu_lidar.size() < dataset.size())
    throw IoError(sim_poses, "geo truth holds " + std::to_string(truth.T_enu_lidar.size()) + " poses for " +
                                 std::to_string(dataset.size()) + " scans");
  truth.T_enu_lidar.resize(truth.stamps.size());
  return truth;
}

namespace {

// The truth pose at `t`: translation interpolated between the samples around it, rotation of the nearer one.
std::optional<Eigen::Isometry3d> truth_at(const GeoTruth& truth, double t) {
  const auto& ts = truth.stamps;
  if (ts.empty() || t < ts.front() - 1e-6 || t > ts.back() + 1e-6) return std::nullopt;
  const std::size_t b = std::min<std::size_t>(
      static_cast<std::size_t>(std::lower_bound(ts.begin(), ts.end(), t) - ts.begin()), ts.size() - 1);
  const std::size_t a = b == 0 ? 0 : b - 1;
  const double w = ts[b] > ts[a] ? std::clamp((t - ts[a]) / (ts[b] - ts[a]), 0.0, 1.0) : 1.0;
  Eigen::Isometry3d pose = truth.T_enu_lidar[w < 0.5 ? a : b];
  pose.translation() = (1 - w) * truth.T_enu_lidar[a].translation() + w * truth.T_enu_lidar[b].translation();
  return pose;
}

}  // namespace

GeorefEvaluation evaluate_georef(const GeoTruth& truth, const std::vector<Eigen::Isometry3d>& map_poses,
                                 const EnuFrame& map, const std::vector<double>& stamps,
                                 const std::vector<GpsFix>& all_fixes, const std::vector<GpsFix>& used_fixes,
                                 const Eigen::Vector3d& lever_arm) {
  if (map_poses.size() != stamps.size() || truth.stamps.size() != truth.T_enu_lidar.size())
    throw std::invalid_argument("evaluate_georef: poses and stamps disagree in length");
  const EnuFrame truth_frame(truth.origin);
  GeorefEvaluation e;
  e.truth_kind = truth.kind;
  double sq = 0, sq_h = 0;
  std::vector<Eigen::Vector3d> errors;
  for (std::size_t i = 0; i < map_poses.size(); ++i) {
    const auto t = truth_at(truth, stamps[i]);
    if (!t) continue;
    const Eigen::Vector3d err = truth_frame.to_enu(map.to_geodetic(map_poses[i].translation())) - t->translation();
    errors.push_back(err);
    sq += err.squaredNorm(), sq_h += err.head<2>().squaredNorm();
    e.max_m = std::max(e.max_m, err.norm());
    e.mean_error += err;
  }
  e.frames = errors.size();
  if (errors.empty()) return e;
  const double n = static_cast<double>(errors.size());
  e.rmse_m = std::sqrt(sq / n), e.rmse_horizontal_m = std::sqrt(sq_h / n), e.mean_error /= n;

  auto fix_error = [&](const GpsFix& f) -> std::optional<Eigen::Vector3d> {
    const auto t = truth_at(truth, f.stamp);
    if (!t) return std::nullopt;
    return Eigen::Vector3d(truth_frame.to_enu(GeoPoint{f.latitude, f.longitude, f.altitude}) - *t * lever_arm);
  };
  double gps_sq = 0;
  for (const auto& f : all_fixes)
    if (const auto err = fix_error(f)) gps_sq += err->squaredNorm(), ++e.gps_fixes;
  if (e.gps_fixes) e.gps_rmse_m = std::sqrt(gps_sq / static_cast<double>(e.gps_fixes));
  // Weighted as a fusion weighs them: a fix that says it is poor (an outage) counts for little.
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero(), weight = Eigen::Vector3d::Zero();
  for (const auto& f : used_fixes) {
    const auto err = fix_error(f);
    const Eigen::Vector3d w = f.covariance.diagonal().cwiseInverse();
    if (err && w.allFinite()) weighted += w.cwiseProduct(*err), weight += w;
  }
  if ((weight.array() > 0).all()) e.gps_mean_error = weighted.cwiseQuotient(weight);
  double about = 0;
  for (const auto& err : errors) about += (err - e.gps_mean_error).squaredNorm();
  e.rmse_about_gps_mean_m = std::sqrt(about / n);
  return e;
}

std::string georef_evaluation_json(const GeorefEvaluation& e) {
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json j = {{"truth", e.truth_kind},
                      {"frames", e.frames},
                      {"rmse_m", e.rmse_m},
                      {"rmse_horizontal_m", e.rmse_horizontal_m},
                      {"max_m", e.max_m},
                      {"mean_error_enu_m", vec(e.mean_error)},
                      {"gps_fixes", e.gps_fixes},
                      {"gps_rmse_m", e.gps_rmse_m},
                      {"gps_mean_error_enu_m", vec(e.gps_mean_error)},
                      {"gps_mean_error_m", e.gps_mean_error.norm()},
                      {"rmse_about_gps_mean_m", e.rmse_about_gps_mean_m}};
  return j.dump();
}

}  // namespace artslam
