#include <algorithm>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <cmath>
#include <nlohmann/json.hpp>

#include "artslam/version.hpp"
#include "core/io/dataset.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/dataset_options.hpp"

namespace artslam::cli {

namespace {

struct InfoOptions {
  std::string path, export_truth;
  bool json = false;
  DriveOptions drive;
};

nlohmann::json streams_json(const Dataset& d) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& s : d.streams) {
    const double span = s.last - s.first;
    out.push_back({{"topic", s.topic}, {"type", s.type}, {"messages", s.messages}, {"duration_s", span},
                   {"rate_hz", span > 0 && s.messages > 1 ? static_cast<double>(s.messages - 1) / span : 0.0},
                   {"used_as", s.used_as}});
  }
  return out;
}

// Whether the drive places its GPS/IMU unit on the LiDAR (and where: what the lever arm will be).
nlohmann::json calibration_json(const Dataset& d) {
  nlohmann::json c = {{"lidar_imu", d.T_lidar_imu.has_value()}, {"cam_lidar", d.T_cam_lidar.has_value()}};
  if (d.T_lidar_imu) {
    const Eigen::Vector3d t = d.T_lidar_imu->translation();
    const Eigen::Quaterniond q(d.T_lidar_imu->linear());
    c["T_lidar_imu"] = {{"translation_m", {t.x(), t.y(), t.z()}}, {"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
  }
  return c;
}

nlohmann::json describe(const Dataset& d) {
  std::vector<std::size_t> counts;
  counts.reserve(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) counts.push_back(d.scans->count_points(i));
  std::sort(counts.begin(), counts.end());
  nlohmann::json points = nullptr;
  if (!counts.empty())
    points = {{"min", counts.front()}, {"median", counts[counts.size() / 2]}, {"max", counts.back()}};

  nlohmann::json gps = {{"present", !d.gps.empty()}, {"fixes", d.gps.size()}};
  if (!d.gps.empty()) {
    std::map<std::string, int> by_status;
    for (const auto& fix : d.gps) ++by_status[std::string(to_string(fix.status))];
    gps["status"] = by_status;
    const auto& first = d.gps.front();
    gps["first_fix"] = {{"lat", first.latitude}, {"lon", first.longitude}, {"alt", first.altitude}};
    double best = 1e300, worst = 0;
    for (const auto& fix : d.gps) {
      best = std::min(best, std::sqrt(fix.covariance(0, 0)));
      worst = std::max(worst, std::sqrt(fix.covariance(0, 0)));
    }
    gps["horizontal_sigma_m"] = {{"min", best}, {"max", worst}};
  }
  const bool orientation =
      !d.imu.empty() && std::all_of(d.imu.begin(), d.imu.end(), [](const auto& s) { return s.orientation.has_value(); });
  nlohmann::json imu = {{"present", !d.imu.empty()}, {"samples", d.imu.size()}, {"orientation", orientation}};

  nlohmann::json truth = {{"present", d.ground_truth.has_value()}};
  if (d.ground_truth) {
    truth["source"] = d.ground_truth->kind;
    if (!d.ground_truth->file.empty()) truth["file"] = d.ground_truth->file.string();
  }
  const double duration = d.duration();
  return {{"kind", std::string(to_string(d.kind))},
          {"path", d.root.string()},
          {"frames", d.size()},
          {"duration_s", duration},
          {"rate_hz", duration > 0 ? static_cast<double>(d.size() - 1) / duration : 0.0},
          {"points", points},
          {"gps", gps},
          {"imu", imu},
          {"ground_truth", truth},
          {"calibration", calibration_json(d)},
          {"warnings", d.warnings},
          {"streams", streams_json(d)},
          {"scan_fields", d.scan_fields},
          {"static_frames", d.static_frames},
          {"version", std::string(kVersion) + " (" + kGitRevision + ")"}};
}

void print_table(const nlohmann::json& j) {
  auto row = [](const std::string& key, const std::string& value) {
    std::cout << "  " << std::left << std::setw(14) << key << value << '\n';
  };
  std::cout << j["path"].get<std::string>() << '\n';
  row("kind", j["kind"].get<std::string>());
  row("frames", std::to_string(j["frames"].get<std::size_t>()));
  std::ostringstream dur;
  dur << std::fixed << std::setprecision(2) << j["duration_s"].get<double>() << " s (" << std::setprecision(1)
      << j["rate_hz"].get<double>() << " Hz)";
  row("duration", dur.str());
  if (!j["points"].is_null())
    row("points/scan", "min " + j["points"]["min"].dump() + ", median " + j["points"]["median"].dump() + ", max " +
                           j["points"]["max"].dump());
  const auto& gps = j["gps"];
  if (gps["present"].get<bool>()) {
    std::ostringstream g;
    g << gps["fixes"].get<std::size_t>() << " fixes, first " << std::setprecision(10)
      << gps["first_fix"]["lat"].get<double>() << ", " << gps["first_fix"]["lon"].get<double>() << ", "
      << std::setprecision(6) << gps["first_fix"]["alt"].get<double>() << " m; status " << gps["status"].dump()
      << "; sigma " << std::setprecision(3) << gps["horizontal_sigma_m"]["min"].get<double>() << "-"
      << gps["horizontal_sigma_m"]["max"].get<double>() << " m";
    row("gps", g.str());
  } else {
    row("gps", "none");
  }
  const auto& imu = j["imu"];
  row("imu", imu["present"].get<bool>() ? std::to_string(imu["samples"].get<std::size_t>()) + " samples" +
                                              (imu["orientation"].get<bool>() ? ", with orientation" : "")
                                        : "none");
  const auto& gt = j["ground_truth"];
  row("ground truth", gt["present"].get<bool>()
                          ? gt["source"].get<std::string>() + (gt.contains("file") ? " (" + gt["file"].get<std::string>() + ")" : "")
                          : "none");
  for (const auto& s : j["streams"]) {
    std::ostringstream t;
    t << s["topic"].get<std::string>() << "  " << s["type"].get<std::string>() << "  " << s["messages"].get<std::size_t>()
      << " messages, " << std::fixed << std::setprecision(1) << s["rate_hz"].get<double>() << " Hz";
    if (!s["used_as"].get<std::string>().empty()) t << "  -> " << s["used_as"].get<std::string>();
    row("topic", t.str());
  }
  if (!j["scan_fields"].get<std::string>().empty()) row("scan fields", j["scan_fields"].get<std::string>());
  for (const auto& f : j["static_frames"]) row("tf_static", f.get<std::string>());
  if (const auto& c = j["calibration"]; c.contains("T_lidar_imu")) {
    std::ostringstream t;
    const auto& p = c["T_lidar_imu"]["translation_m"];
    const auto& q = c["T_lidar_imu"]["rotation_xyzw"];
    t << std::fixed << std::setprecision(3) << "T_lidar_imu translation " << p[0].get<double>() << " " << p[1].get<double>()
      << " " << p[2].get<double>() << " m, rotation (xyzw) " << std::setprecision(4) << q[0].get<double>() << " "
      << q[1].get<double>() << " " << q[2].get<double>() << " " << q[3].get<double>();
    row("extrinsics", t.str());
  }
  for (const auto& w : j["warnings"]) std::cout << "  warning: " << w.get<std::string>() << '\n';
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  auto* cmd = app.add_subcommand("info", "Describe a dataset: kind, frames, duration, points, GPS/IMU, truth");
  add_drive_options(*cmd, options->drive);
  cmd->add_option("path", options->path, "Drive: a folder (KITTI odometry sequence, KITTI raw drive, PCD files) or a ROS 1 .bag")
      ->required();
  cmd->add_flag("--json", options->json, "Print JSON instead of a table");
  cmd->add_option("--export-truth", options->export_truth,
                  "Write the ground truth as LiDAR poses (KITTI format, frame 0 = identity) to this file");
  cmd->callback([options] {
    const Dataset dataset = open_drive(options->path, options->drive);
    if (!options->export_truth.empty()) write_kitti_trajectory(options->export_truth, dataset.load_ground_truth());
    const auto j = describe(dataset);
    if (options->json) {
      std::cout << j.dump(2) << '\n';
    } else {
      print_table(j);
    }
  });
}

}  // namespace artslam::cli
