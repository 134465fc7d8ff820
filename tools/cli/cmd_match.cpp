#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "core/config/config.hpp"
#include "core/config/named_enum.hpp"
#include "core/filter/prefilter.hpp"
#include "core/filter/vertical_correction.hpp"
#include "core/io/dataset.hpp"
#include "core/io/io_error.hpp"
#include "core/registration/registration.hpp"
#include "core/registration/result.hpp"
#include "core/registration/surface_offsets.hpp"
#include "core/util/geometry.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/dataset_options.hpp"

// `artslam match`: one scan pair of a dataset, registered as the tracker prepares scans, set against
// the dataset's truth. For checking a matcher, a setting, or the truth itself (docs/frontend.md).

namespace artslam::cli {

namespace {

struct MatchOptions {
  std::string dataset, guess = "identity", json;
  std::vector<std::string> configs;
  std::size_t target = 0, source = 1;
  DriveOptions drive;
  double min_z = -std::numeric_limits<double>::infinity(), min_range = 0.0;
};

constexpr double kDeg = 180.0 / std::numbers::pi;

// The scan as the tracker sees it (vertical correction, pre-filter), then the optional crops.
void check_index(const Dataset& dataset, std::size_t i) {
  if (i >= dataset.size())
    throw std::invalid_argument("scan " + std::to_string(i) + " does not exist: the dataset has " +
                                std::to_string(dataset.size()) + " scans (0.." + std::to_string(dataset.size() - 1) + ")");
}

PreparedCloudConstPtr load(const Dataset& dataset, std::size_t i, const SlamConfig& config, const MatchOptions& o) {
  const Scan scan = dataset.load_scan(i);
  PointCloudConstPtr cloud = scan.cloud;
  if (config.prefilter.vertical_angle_correction_deg != 0.0)
    cloud = correct_vertical_angle(*cloud, config.prefilter.vertical_angle_correction_deg);
  const PointCloudPtr filtered = prefilter(*cloud, config.prefilter);
  auto kept = std::make_shared<PointCloud>();
  for (std::size_t n = 0; n < filtered->size(); ++n) {
    const Eigen::Vector3f& p = filtered->points[n];
    if (p.z() < o.min_z || p.head<2>().norm() < o.min_range) continue;
    kept->points.push_back(p);
    if (filtered->has_intensity()) kept->intensity.push_back(filtered->intensity[n]);
  }
  return prepare_cloud(kept, config.registration);
}

nlohmann::json pose_json(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d t = T.translation();
  return {{"t", {t.x(), t.y(), t.z()}},
          {"distance_m", t.norm()},
          {"rotation_deg", rotation_angle(T.linear()) * kDeg},
          {"yaw_deg", std::atan2(T.linear()(1, 0), T.linear()(0, 0)) * kDeg}};
}

nlohmann::json offsets_json(const std::array<AxisOffset, 3>& offsets) {
  nlohmann::json out = nlohmann::json::object();
  for (int a = 0; a < 3; ++a)
    out[std::string(1, "xyz"[a])] = {{"median_m", offsets[a].median_m}, {"pairs", offsets[a].pairs}};
  return out;
}

std::string pose_text(const nlohmann::json& p) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << "t (" << p["t"][0].get<double>() << ' ' << p["t"][1].get<double>() << ' '
    << p["t"][2].get<double>() << ") |t| " << p["distance_m"].get<double>() << " m, rotation "
    << p["rotation_deg"].get<double>() << " deg, yaw " << p["yaw_deg"].get<double>() << " deg";
  return s.str();
}

std::string offsets_text(const nlohmann::json& o) {
  std::ostringstream s;
  s << std::showpos << std::fixed << std::setprecision(3);
  for (const char* a : {"x", "y", "z"})
    s << ' ' << a << ' ' << o[a]["median_m"].get<double>() << " m (" << std::noshowpos << o[a]["pairs"].get<std::size_t>()
      << std::showpos << ")";
  return s.str();
}

void run(const MatchOptions& o) {
  const SlamConfig config = load_config_layers(o.configs);
  const Dataset dataset = open_drive(o.dataset, o.drive);
  check_index(dataset, o.target);
  check_index(dataset, o.source);
  std::optional<Trajectory> truth;
  if (dataset.ground_truth) truth = dataset.load_ground_truth();
  if (truth && std::max(o.target, o.source) >= truth->size())
    throw std::invalid_argument("the ground truth has " + std::to_string(truth->size()) + " poses, scan " +
                                std::to_string(std::max(o.target, o.source)) + " has none");
  if (o.guess == "truth" && !truth) throw std::invalid_argument("--guess truth: the dataset has no ground truth");

  const auto target = load(dataset, o.target, config, o), source = load(dataset, o.source, config, o);
  std::optional<Eigen::Isometry3d> T_truth;
  if (truth) T_truth = truth->poses[o.target].inverse() * truth->poses[o.source];
  const Eigen::Isometry3d guess = o.guess == "truth" ? *T_truth : Eigen::Isometry3d::Identity();
  const RegistrationResult r = make_registration(config.registration)->align(*target, *source, guess);
  const double reach = config.registration.max_correspondence_distance;

  nlohmann::json out = {
      {"target", o.target},
      {"source", o.source},
      {"method", std::string(to_string(config.registration.method))},
      {"points", {target->size(), source->size()}},
      {"guess", o.guess},
      {"result", pose_json(r.transform)},
      {"converged", r.converged},
      {"iterations", r.iterations},
      {"fitness_m2", r.fitness},
      {"pairs", r.correspondences},
      {"surface_offsets", offsets_json(surface_offsets(*target, *source, r.transform, reach))}};
  std::cout << "match: scan " << o.source << " onto scan " << o.target << ", " << out["method"].get<std::string>()
            << ", " << source->size() << " / " << target->size() << " points, guess " << o.guess << '\n'
            << "  result        " << pose_text(out["result"]) << ", " << r.iterations << " iterations"
            << (r.converged ? "" : ", NOT converged") << '\n';
  if (T_truth) {
    const Eigen::Isometry3d error = T_truth->inverse() * r.transform;
    const FitnessScore at_truth = score_alignment(*target, *source, *T_truth, reach);
    out["truth"] = pose_json(*T_truth);
    out["error_m"] = error.translation().norm();
    out["error_deg"] = rotation_angle(error.linear()) * kDeg;
    out["fitness_at_truth_m2"] = at_truth.fitness;
    out["pairs_at_truth"] = at_truth.correspondences;
    out["surface_offsets_at_truth"] = offsets_json(surface_offsets(*target, *source, *T_truth, reach));
    std::cout << "  truth         " << pose_text(out["truth"]) << '\n'
              << "  difference    " << std::fixed << std::setprecision(3) << out["error_m"].get<double>() << " m, "
              << out["error_deg"].get<double>() << " deg\n";
  }
  std::cout << std::defaultfloat << std::setprecision(4) << "  fitness       " << r.fitness << " m² (" << r.correspondences
            << " pairs within " << reach << " m)";
  if (T_truth)
    std::cout << "; at the truth " << out["fitness_at_truth_m2"].get<double>() << " m² ("
              << out["pairs_at_truth"].get<std::size_t>() << " pairs)";
  std::cout << "\n  surfaces      median offset of surfaces facing each axis\n"
            << "    at result  " << offsets_text(out["surface_offsets"]) << '\n';
  if (T_truth) std::cout << "    at truth   " << offsets_text(out["surface_offsets_at_truth"]) << '\n';
  if (!o.json.empty()) {
    std::ofstream file(o.json, std::ios::trunc);
    file << out.dump(2) << '\n';
    if (!file) throw IoError(o.json, "cannot write the match result");
  }
}

}  // namespace

void add_match_command(CLI::App& app) {
  auto o = std::make_shared<MatchOptions>();
  auto* cmd = app.add_subcommand(
      "match", "Register one scan of a dataset onto another (as the tracker prepares them) and compare with the truth");
  cmd->add_option("dataset", o->dataset, "Drive folder or bag (see artslam info)")->required();
  add_drive_options(*cmd, o->drive);
  cmd->add_option("--target", o->target, "Index of the target scan")->capture_default_str();
  cmd->add_option("--source", o->source, "Index of the scan registered onto it")->capture_default_str();
  cmd->add_option("-c,--config", o->configs,
                  "YAML config overlays (prefilter, registration.method, max_correspondence_distance, ...)");
  cmd->add_option("--guess", o->guess, "Initial guess: identity or truth")
      ->check(CLI::IsMember({"identity", "truth"}))
      ->capture_default_str();
  cmd->add_option("--min-z", o->min_z, "Drop points below this height in the sensor frame (e.g. the ground), m");
  cmd->add_option("--min-range", o->min_range, "Drop points nearer than this horizontal range, m")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--json", o->json, "Also write the result as JSON to this file");
  cmd->callback([o] { run(*o); });
}

}  // namespace artslam::cli
