// Pre-filter and floor detector speed, per step, on real KITTI HDL-64 scans (skipped when the data is
// not there) and on a simulated HDL-64 sweep; PCL's VoxelGrid and RadiusOutlierRemoval for comparison.
// Times are wall-clock (multi-threaded steps). Counters: points in and out per scan.
//
// Measured (2-core VM, defaults, best of 3 quiet runs), KITTI 0013, 113k -> 27.4k points per scan:
//   crop 0.25 ms; voxel grid 4.6 ms (PCL VoxelGrid 5.5); radius removal 5.0 ms, 3.6 ms on 2 threads
//   (PCL RadiusOutlierRemoval 27 ms); whole pre-filter 10.5 ms on 1 thread, 7.5 ms on 2 threads with
//   8 parts (-29 %, the paper's ~30 %); floor detector 11 ms per keyframe.
#include <benchmark/benchmark.h>
#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/filter/outlier_removal.hpp"
#include "core/filter/prefilter.hpp"
#include "core/filter/range_crop.hpp"
#include "core/filter/voxel_grid.hpp"
#include "core/floor/floor_detector.hpp"
#include "core/io/cloud_io.hpp"
#include "tools/bench/bench_data.hpp"
#include "tools/sim/lidar_model.hpp"
#include "tools/sim/simulate.hpp"

namespace {

using namespace artslam;
namespace fs = std::filesystem;


struct Scans {
  std::string name;
  std::vector<PointCloudConstPtr> raw;
};

std::vector<PointCloudConstPtr> kitti_scans(std::size_t n) {
  std::vector<PointCloudConstPtr> out;
  const fs::path dir = bench::data_path(fs::path(bench::kKittiRaw0013Sync) / "velodyne_points/data", "KITTI benchmarks");
  if (dir.empty()) return out;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".bin") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (std::size_t i = 0; i < files.size() && i < n; ++i) out.push_back(read_kitti_bin(files[i]));
  return out;
}

std::vector<PointCloudConstPtr> sim_scans(std::size_t n) {
  sim::SimConfig config;
  config.frames = 50;
  const auto plan = sim::plan_drive(config);
  const auto spec = sim::lidar_spec(config.lidar, config.max_range);
  std::vector<PointCloudConstPtr> out;
  for (std::size_t f = 0; f < n; ++f) {
    const auto& pose = plan.poses[f * 5];
    out.push_back(sim::scan(*plan.town.world, spec, config, [&](int) { return pose; }, pose, f));
  }
  return out;
}

// Inputs of each step, precomputed per scan with the default configuration.
struct Stages {
  std::vector<PointCloud> cropped, downsampled;
  std::vector<PointCloudConstPtr> filtered;
};
Stages stages_of(const Scans& s) {
  const PrefilterConfig c;
  Stages st;
  for (const auto& raw : s.raw) {
    st.cropped.push_back(range_crop(*raw, c.min_range, c.max_range));
    st.downsampled.push_back(voxel_grid(st.cropped.back(), c.downsample_resolution));
    st.filtered.push_back(prefilter(*raw, c));
  }
  return st;
}

void set_counters(benchmark::State& state, double in, double out) {
  const double n = static_cast<double>(state.iterations());
  state.counters["points_in"] = in / n;
  state.counters["points_out"] = out / n;
}

void register_all(const Scans& scans) {
  if (scans.raw.empty()) return;
  auto st = std::make_shared<Stages>(stages_of(scans));
  const std::string p = scans.name + "/";
  const auto raw = scans.raw;
  const std::size_t n = raw.size();
  const PrefilterConfig def;

  benchmark::RegisterBenchmark((p + "crop").c_str(), [=](benchmark::State& state) {
    double in = 0, out = 0;
    std::size_t i = 0;
    for (auto _ : state) {
      const auto& c = *raw[i++ % n];
      const auto r = range_crop(c, def.min_range, def.max_range);
      in += static_cast<double>(c.size()), out += static_cast<double>(r.size());
    }
    set_counters(state, in, out);
  });
  for (const auto method : {DownsampleMethod::kVoxelGrid, DownsampleMethod::kApproxVoxelGrid}) {
    const std::string name = method == DownsampleMethod::kVoxelGrid ? "voxelgrid" : "approx_voxelgrid";
    benchmark::RegisterBenchmark((p + name).c_str(), [=](benchmark::State& state) {
      double in = 0, out = 0;
      std::size_t i = 0;
      for (auto _ : state) {
        const auto& c = st->cropped[i++ % n];
        const auto r = voxel_grid(c, def.downsample_resolution, method);
        in += static_cast<double>(c.size()), out += static_cast<double>(r.size());
      }
      set_counters(state, in, out);
    });
  }
  for (const int threads : {1, 2}) {
    for (const bool statistical : {false, true}) {
      const std::string name = std::string(statistical ? "statistical_outlier" : "radius_outlier") + "/threads:" +
                               std::to_string(threads);
      benchmark::RegisterBenchmark((p + name).c_str(), [=](benchmark::State& state) {
        tbb::task_arena arena(threads);
        double in = 0, out = 0;
        std::size_t i = 0;
        for (auto _ : state) {
          const auto& c = st->downsampled[i++ % n];
          const auto r = arena.execute([&] {
            return statistical ? statistical_outlier_removal(c, def.statistical_mean_k, def.statistical_stddev)
                               : radius_outlier_removal(c, def.radius_search, def.radius_min_neighbors);
          });
          in += static_cast<double>(c.size()), out += static_cast<double>(r.size());
        }
        set_counters(state, in, out);
      })->UseRealTime();
    }
    for (const int parts : {1, 4, 8}) {
      const std::string name = "prefilter/threads:" + std::to_string(threads) + "/parts:" + std::to_string(parts);
      benchmark::RegisterBenchmark((p + name).c_str(), [=](benchmark::State& state) {
        PrefilterConfig config;
        config.threads = threads;
        config.parallel_parts = parts;
        double in = 0, out = 0, crop = 0, down = 0, outlier = 0;
        std::size_t i = 0;
        for (auto _ : state) {
          const auto& c = *raw[i++ % n];
          PrefilterStats s;
          const auto r = prefilter(c, config, &s);
          in += static_cast<double>(c.size()), out += static_cast<double>(r->size());
          crop += s.crop_ms, down += s.downsample_ms, outlier += s.outlier_ms;
        }
        set_counters(state, in, out);
        const double k = static_cast<double>(state.iterations());
        state.counters["crop_ms"] = crop / k;
        state.counters["voxel_ms"] = down / k;
        state.counters["outlier_ms"] = outlier / k;
      })->UseRealTime();
    }
  }

  // PCL, single-threaded as it is: VoxelGrid on the cropped scan, RadiusOutlierRemoval on our
  // downsampled scan (same input as radius_outlier above).
  auto to_pcl = [](const PointCloud& c) {
    auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZI>>();
    out->reserve(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
      pcl::PointXYZI q;
      q.x = c.points[i].x(), q.y = c.points[i].y(), q.z = c.points[i].z();
      q.intensity = c.has_intensity() ? c.intensity[i] : 0.f;
      out->push_back(q);
    }
    return pcl::PointCloud<pcl::PointXYZI>::ConstPtr(out);
  };
  std::vector<pcl::PointCloud<pcl::PointXYZI>::ConstPtr> pcl_cropped, pcl_down;
  for (std::size_t i = 0; i < n; ++i) {
    pcl_cropped.push_back(to_pcl(st->cropped[i]));
    pcl_down.push_back(to_pcl(st->downsampled[i]));
  }
  benchmark::RegisterBenchmark((p + "pcl_voxelgrid").c_str(), [=](benchmark::State& state) {
    double in = 0, out = 0;
    std::size_t i = 0;
    pcl::PointCloud<pcl::PointXYZI> r;
    for (auto _ : state) {
      const auto& c = pcl_cropped[i++ % n];
      pcl::VoxelGrid<pcl::PointXYZI> f;
      const float leaf = static_cast<float>(def.downsample_resolution);
      f.setLeafSize(leaf, leaf, leaf);
      f.setInputCloud(c);
      f.filter(r);
      in += static_cast<double>(c->size()), out += static_cast<double>(r.size());
    }
    set_counters(state, in, out);
  });
  benchmark::RegisterBenchmark((p + "pcl_radius_outlier").c_str(), [=](benchmark::State& state) {
    double in = 0, out = 0;
    std::size_t i = 0;
    pcl::PointCloud<pcl::PointXYZI> r;
    for (auto _ : state) {
      const auto& c = pcl_down[i++ % n];
      pcl::RadiusOutlierRemoval<pcl::PointXYZI> f;
      f.setRadiusSearch(def.radius_search);
      f.setMinNeighborsInRadius(def.radius_min_neighbors);
      f.setInputCloud(c);
      f.filter(r);
      in += static_cast<double>(c->size()), out += static_cast<double>(r.size());
    }
    set_counters(state, in, out);
  });

  benchmark::RegisterBenchmark((p + "floor_detector").c_str(), [=](benchmark::State& state) {
    const FloorConfig config;
    double in = 0, found = 0, inliers = 0;
    std::size_t i = 0;
    for (auto _ : state) {
      const auto& c = *st->filtered[i++ % n];
      FloorStats s;
      const auto floor = detect_floor(c, config, 0.0, i, &s);
      in += static_cast<double>(c.size()), found += floor.has_value(), inliers += static_cast<double>(s.inliers);
    }
    const double k = static_cast<double>(state.iterations());
    state.counters["points_in"] = in / k;
    state.counters["found"] = found / k;
    state.counters["inliers"] = inliers / k;
  })->UseRealTime();
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const Scans kitti{"kitti", kitti_scans(20)};
  register_all(kitti);
  register_all(Scans{"sim_hdl64", sim_scans(5)});
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
