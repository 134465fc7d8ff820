// Map products (issue 5) on simulated HDL-64 keyframes: a 300-frame town loop, every 6th frame (~5 m,
// the tracker's keyframe distance) ray cast and pre-filtered with the default config (0.25 m voxels,
// radius outlier removal) as the pipeline's keyframes are.
//   BM_VoxelMapAdd:         one keyframe into the streaming voxel map (0.1 m), the map growing over the drive
//   BM_OctreeInsert/res/range: one keyframe into the OctoMap octree (ours: endpoints discretised to leaves)
//   BM_OctomapRawInsert:    the same through OctoMap's insertPointCloud with every point a ray (reference)
//   BM_Convert/<crs>:       the merged map from ENU to UTM or ECEF, per point
//   BM_Write/<product>:     writing the merged map: float PCD, UTM PCD + sidecar, double PLY, the .bt
//   BM_WriteMapProducts:    write_map_products for the whole drive with a frame (every file)
// Run: artslam_bench_map --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <filesystem>
#include <unistd.h>

#include "core/filter/prefilter.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/ply_double.hpp"
#include "core/map/georeferenced_export.hpp"
#include "core/map/map_products.hpp"
#include "core/map/octomap_export.hpp"
#include "core/map/voxel_map.hpp"
#include "tools/sim/lidar_model.hpp"
#include "tools/sim/simulate.hpp"

namespace {

using namespace artslam;

struct Drive {
  std::vector<PointCloudConstPtr> clouds;
  std::vector<Eigen::Isometry3d> poses;
  GeoPoint origin;
  std::size_t raw_points = 0, points = 0;
};

const Drive& drive() {
  static const Drive d = [] {
    sim::SimConfig config;
    config.frames = 300;
    const auto plan = sim::plan_drive(config);
    const auto spec = sim::lidar_spec(config.lidar, config.max_range);
    Drive out;
    out.origin = config.origin;
    for (std::size_t f = 0; f < plan.poses.size(); f += 6) {
      const auto& pose = plan.poses[f];
      const auto raw = sim::scan(*plan.town.world, spec, config, [&](int) { return pose; }, pose, f);
      out.raw_points += raw->size();
      out.clouds.push_back(prefilter(*raw, PrefilterConfig{}));
      out.points += out.clouds.back()->size();
      out.poses.push_back(pose);
    }
    return out;
  }();
  return d;
}

void keyframe_counters(benchmark::State& state) {
  const Drive& d = drive();
  state.counters["keyframes"] = static_cast<double>(d.clouds.size());
  state.counters["points_per_keyframe"] = static_cast<double>(d.points) / static_cast<double>(d.clouds.size());
  state.counters["raw_points_per_keyframe"] = static_cast<double>(d.raw_points) / static_cast<double>(d.clouds.size());
}

const MapCloud& merged_map() {
  static const MapCloud map = [] {
    VoxelMap voxels(MapConfig{}.voxel_resolution);
    for (std::size_t i = 0; i < drive().clouds.size(); ++i) voxels.add(*drive().clouds[i], drive().poses[i]);
    return voxels.centroids();
  }();
  return map;
}

std::filesystem::path scratch() {
  static const auto dir = [] {
    auto p = std::filesystem::temp_directory_path() / ("artslam_bench_map_" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  return dir;
}

void BM_VoxelMapAdd(benchmark::State& state) {
  const Drive& d = drive();
  VoxelMap map(MapConfig{}.voxel_resolution);
  std::size_t i = 0;
  for (auto _ : state) {
    map.add(*d.clouds[i % d.clouds.size()], d.poses[i % d.clouds.size()]);
    ++i;
  }
  keyframe_counters(state);
  state.counters["map_voxels"] = static_cast<double>(map.size());
}
BENCHMARK(BM_VoxelMapAdd)->Unit(benchmark::kMillisecond);

// Args: resolution in cm, max range in m. Each repetition builds the octree over the whole drive once
// (iterations = keyframes), so per-iteration time is the mean per keyframe on a growing tree.
void BM_OctreeInsert(benchmark::State& state) {
  const Drive& d = drive();
  const double resolution = static_cast<double>(state.range(0)) / 100.0;
  std::unique_ptr<OccupancyOctree> octree;
  std::size_t i = 0;
  for (auto _ : state) {
    if (i % d.clouds.size() == 0) {
      state.PauseTiming();
      octree = std::make_unique<OccupancyOctree>(resolution, static_cast<double>(state.range(1)));
      state.ResumeTiming();
    }
    octree->insert(*d.clouds[i % d.clouds.size()], d.poses[i % d.clouds.size()]);
    ++i;
  }
  keyframe_counters(state);
  state.counters["rays_per_keyframe"] =
      static_cast<double>(octree->stats().rays) / static_cast<double>(octree->stats().keyframes);
  state.counters["tree_mb"] = static_cast<double>(octree->memory_bytes()) / (1024.0 * 1024.0);
}
BENCHMARK(BM_OctreeInsert)
    ->Args({20, 50})
    ->Args({20, 100})
    ->Args({10, 50})
    ->Iterations(50)
    ->Unit(benchmark::kMillisecond);

void BM_OctomapRawInsert(benchmark::State& state) {
  const Drive& d = drive();
  octomap::OcTree tree(0.2);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& cloud = *d.clouds[i % d.clouds.size()];
    const auto& pose = d.poses[i % d.clouds.size()];
    octomap::Pointcloud scan;
    for (const auto& q : cloud.points) {
      const Eigen::Vector3d p = pose * q.cast<double>();
      scan.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    }
    const Eigen::Vector3d o = pose.translation();
    tree.insertPointCloud(scan, octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                                 static_cast<float>(o.z())),
                          50.0, true, false);
    ++i;
  }
  keyframe_counters(state);
}
BENCHMARK(BM_OctomapRawInsert)->Iterations(50)->Unit(benchmark::kMillisecond);

void BM_Convert(benchmark::State& state) {
  const auto kind = static_cast<CrsKind>(state.range(0));
  const CrsTransform transform(EnuFrame(drive().origin), kind);
  for (auto _ : state) benchmark::DoNotOptimize(convert_map_cloud(merged_map(), transform));
  state.counters["points"] = static_cast<double>(merged_map().size());
  state.counters["ns_per_point"] = benchmark::Counter(
      static_cast<double>(merged_map().size()) * 1e-9, benchmark::Counter::kIsIterationInvariantRate |
                                                           benchmark::Counter::kInvert);
  state.SetLabel(std::string(to_string(kind)));
}
BENCHMARK(BM_Convert)->Arg(static_cast<int>(CrsKind::kUtm))->Arg(static_cast<int>(CrsKind::kEcef))
    ->UseRealTime()  // TBB threads: the main thread's CPU time is not the cost
    ->Unit(benchmark::kMillisecond);

void BM_Write(benchmark::State& state) {
  const EnuFrame frame(drive().origin);
  const CrsCloud utm = convert_map_cloud(merged_map(), CrsTransform(frame, CrsKind::kUtm));
  PointCloud floats;
  for (const auto& p : merged_map().points) floats.points.push_back(p.cast<float>());
  floats.intensity = merged_map().intensity;
  const auto dir = scratch();
  for (auto _ : state) {
    switch (state.range(0)) {
      case 0: write_pcd(dir / "map.pcd", floats, PcdEncoding::kBinaryCompressed); break;
      case 1: write_georeferenced_pcd(dir / "map_utm.pcd", utm); break;
      case 2: write_georeferenced_ply(dir / "map_utm.ply", utm); break;
    }
  }
  static const char* names[] = {"map.pcd (float)", "map_utm.pcd + sidecar", "map_utm.ply (double)"};
  state.SetLabel(names[state.range(0)]);
  state.counters["points"] = static_cast<double>(merged_map().size());
}
BENCHMARK(BM_Write)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_WriteMapProducts(benchmark::State& state) {
  const Drive& d = drive();
  std::vector<KeyframeConstPtr> keyframes;
  for (const auto& c : d.clouds) {
    auto kf = std::make_shared<Keyframe>();
    kf->cloud = c;
    keyframes.push_back(kf);
  }
  const auto input = map_products_input(keyframes, d.poses, d.poses, EnuFrame(d.origin));
  MapProductsReport report;
  for (auto _ : state) report = write_map_products(scratch() / "products", input, MapConfig{});
  keyframe_counters(state);
  for (const auto& [name, ms] : report.stages_ms) state.counters[name + "_ms"] = ms;
  double write_ms = 0;
  for (const auto& p : report.products) write_ms += p.ms;
  state.counters["write_ms"] = write_ms;
  state.counters["map_points"] = static_cast<double>(report.map_points);
  state.counters["octree_leaves"] = static_cast<double>(report.octree_leaves);
}
BENCHMARK(BM_WriteMapProducts)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::filesystem::remove_all(scratch());
  return 0;
}
