// Scan matching speed and accuracy (paper §II-D): PCL's GICP/ICP/NDT against ours, on the shipped
// HDL-32E pair and on two consecutive KITTI raw scans (from ARTSLAM_DATA, default ../shared/data, when present), both
// voxelised at 0.25 m, guess = identity.
//   BM_Prepare/<data>/<method>: making one cloud ready (KD-tree, covariances, voxels) — paid once
//                               per scan, which is then source once and target once.
//   BM_Align/<data>/<method>:   registration alone, on clouds prepared beforehand. PCL builds its
//                               trees and covariances inside align(), so its time includes them.
// Counters: err_t_m / err_r_deg against the reference (HDL-32: fast_gicp's relative.txt; KITTI:
// the OXTS-derived relative pose), vs_tight_t_m / vs_tight_r_deg against our GICP run to
// epsilon 1e-6, iterations, fitness (m², our common measure), points.
// Run: artslam_bench_registration --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "core/filter/voxel_grid.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "core/io/cloud_io.hpp"
#include "core/registration/registration.hpp"
#include "tools/bench/bench_data.hpp"

namespace {

using namespace artslam;

// Centroid voxel grid (the prefilter's job in the pipeline; kept local so the benchmark stands alone).
PointCloudPtr voxel_downsample(const PointCloud& cloud, double resolution) {
  return std::make_shared<PointCloud>(voxel_grid(cloud, resolution));  // the project's voxel grid
}

Eigen::Isometry3d isometry(const Eigen::Matrix4d& m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(m.block<3, 3>(0, 0)).normalized().toRotationMatrix();
  T.translation() = m.block<3, 1>(0, 3);
  return T;
}

struct Pair {
  std::string name;
  PointCloudConstPtr target, source;
  Eigen::Isometry3d reference;  // T_target_source
  Eigen::Isometry3d tight = Eigen::Isometry3d::Identity();  // our GICP at epsilon 1e-6
};

std::optional<Pair> hdl32_pair() {
  const std::filesystem::path dir = std::filesystem::path(ARTSLAM_SOURCE_DIR) / "tests/fixtures/hdl32_pair";
  Pair pair;
  pair.name = "hdl32";
  pair.target = voxel_downsample(*read_pcd(dir / "251370668.pcd"), 0.25);
  pair.source = voxel_downsample(*read_pcd(dir / "251371071.pcd"), 0.25);
  std::ifstream in(dir / "relative.txt");
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) in >> m(i / 4, i % 4);
  pair.reference = isometry(m);
  return pair;
}

// Frames 0 and 1 of KITTI raw 2011_09_26_drive_0013 (~1.2 m apart); reference = T_velo0_velo1 from OXTS.
std::optional<Pair> kitti_pair() {
  const std::filesystem::path root = bench::data_path(bench::kKittiRaw0013, "KITTI benchmarks");
  if (root.empty()) return std::nullopt;
  const auto scans = root / "2011_09_26/2011_09_26_drive_0013_sync/velodyne_points/data";
  const auto poses = root / "derived/poses_velo_from_oxts.txt";
  if (!std::filesystem::exists(scans / "0000000000.bin") || !std::filesystem::exists(scans / "0000000001.bin") ||
      !std::filesystem::exists(poses))
    return std::nullopt;
  Pair pair;
  pair.name = "kitti";
  pair.target = voxel_downsample(*read_kitti_bin(scans / "0000000000.bin"), 0.25);
  pair.source = voxel_downsample(*read_kitti_bin(scans / "0000000001.bin"), 0.25);
  std::ifstream in(poses);
  std::vector<Eigen::Isometry3d> T(2);
  for (auto& pose : T) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 12; ++i) in >> m(i / 4, i % 4);
    pose = isometry(m);
  }
  pair.reference = T[0].inverse() * T[1];
  return pair;
}

struct Variant {
  std::string name;
  RegistrationConfig config;
};

std::vector<Variant> variants() {
  const auto make = [](RegistrationMethod method, double epsilon, int threads = 2) {
    RegistrationConfig config;
    config.method = method;
    config.threads = threads;
    if (epsilon > 0) config.transformation_epsilon = epsilon;
    return config;
  };
  using M = RegistrationMethod;
  return {
      {"pcl_gicp", make(M::kPclGicp, 0)},           {"gicp", make(M::kGicp, 0)},  // Table I: epsilon 0.1
      {"gicp_eps1e-3", make(M::kGicp, 1e-3)},       {"gicp_eps1e-3_1thread", make(M::kGicp, 1e-3, 1)},
      {"vgicp", make(M::kVgicp, 0)},                {"vgicp_eps1e-3", make(M::kVgicp, 1e-3)},
      {"icp_eps1e-3", make(M::kIcp, 1e-3)},         {"ndt_eps1e-3", make(M::kNdt, 1e-3)},
      {"pcl_icp", make(M::kPclIcp, 0)},             {"pcl_ndt", make(M::kPclNdt, 0)},
  };
}

double rotation_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return so3_log((a.inverse() * b).linear()).norm() * 180.0 / std::numbers::pi;
}
double translation_m(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.inverse() * b).translation().norm();
}

void BM_Prepare(benchmark::State& state, const Pair& pair, const RegistrationConfig& config) {
  for (auto _ : state) benchmark::DoNotOptimize(prepare_cloud(pair.source, config));
  state.counters["points"] = static_cast<double>(pair.source->size());
}

void BM_Align(benchmark::State& state, const Pair& pair, const RegistrationConfig& config) {
  const auto target = prepare_cloud(pair.target, config);
  const auto source = prepare_cloud(pair.source, config);
  const auto registration = make_registration(config);
  RegistrationResult result;
  for (auto _ : state) {
    result = registration->align(*target, *source, Eigen::Isometry3d::Identity());
    benchmark::DoNotOptimize(result);
  }
  state.counters["err_t_m"] = translation_m(pair.reference, result.transform);
  state.counters["err_r_deg"] = rotation_deg(pair.reference, result.transform);
  state.counters["vs_tight_t_m"] = translation_m(pair.tight, result.transform);
  state.counters["vs_tight_r_deg"] = rotation_deg(pair.tight, result.transform);
  state.counters["iterations"] = result.iterations;
  state.counters["fitness"] = result.fitness;
  state.counters["converged"] = result.converged;
  state.counters["points"] = static_cast<double>(pair.source->size());
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  static std::vector<Pair> pairs;
  pairs.push_back(*hdl32_pair());
  if (auto kitti = kitti_pair()) pairs.push_back(*kitti);

  static const auto all = variants();
  for (auto& pair : pairs) {
    RegistrationConfig tight;
    tight.threads = 2;
    tight.transformation_epsilon = 1e-6;
    tight.max_iterations = 200;
    pair.tight = make_registration(tight)
                     ->align(*prepare_cloud(pair.target, tight), *prepare_cloud(pair.source, tight),
                             Eigen::Isometry3d::Identity())
                     .transform;
    std::fprintf(stderr, "%s: %zu / %zu points; tight GICP vs reference: %.4f m %.3f deg\n", pair.name.c_str(),
                 pair.target->size(), pair.source->size(), translation_m(pair.reference, pair.tight),
                 rotation_deg(pair.reference, pair.tight));
  }
  for (const auto& pair : pairs) {
    std::set<std::pair<RegistrationMethod, int>> prepared;  // once per method and thread count; PCL's prepares inside align()
    for (const auto& v : all) {
      const bool ours = v.config.method != RegistrationMethod::kPclGicp && v.config.method != RegistrationMethod::kPclIcp &&
                        v.config.method != RegistrationMethod::kPclNdt;
      if (ours && prepared.insert({v.config.method, v.config.threads}).second)
        benchmark::RegisterBenchmark(("BM_Prepare/" + pair.name + "/" + v.name).c_str(),
                                     [&](benchmark::State& s) { BM_Prepare(s, pair, v.config); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
    }
    for (const auto& v : all)
      benchmark::RegisterBenchmark(("BM_Align/" + pair.name + "/" + v.name).c_str(),
                                   [&](benchmark::State& s) { BM_Align(s, pair, v.config); })
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
