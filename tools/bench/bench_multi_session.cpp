// Many drives, one map (issue 17): what the n-th session of a map costs as the map grows. Sequential pipeline
// (configs/sim.yaml), so the stages' times add up in scans_per_s. Ten simulated drives
// through one town (tools/sim: town seed 5, 40 m blocks, 120 m each, HDL-64; the first with GPS, the others
// without, each another route image and start, parked cars moved), mapped one after the other into one map
// (run_offline joining the map of the sessions before it). Reported for the last session of maps of 1, 3 and
// 10 sessions: the map's keyframes, the searches and time its placement took, the loop stage (relocalisation
// included) and the graph stage per keyframe / per optimisation, the front end's stall (time the tracker spent
// handing keyframes on: 0 means it never waited for the back end), peak RSS, and the session's ATE in the map
// frame (the map frame brought onto the truth once, from the first session).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <unistd.h>

#include "core/config/config.hpp"
#include "core/eval/ate.hpp"
#include "core/io/dataset.hpp"
#include "core/io/trajectory_io.hpp"
#include "core/pipeline/offline_run.hpp"
#include "core/util/memory.hpp"
#include "tools/sim/simulate.hpp"

namespace {

namespace fs = std::filesystem;
using namespace artslam;

constexpr int kDrives = 10;

struct Drives {
  fs::path dir;
  std::vector<fs::path> folders;
  std::vector<Trajectory> truth;
  ~Drives() { fs::remove_all(dir); }
};

const Drives& drives() {
  static const auto* d = [] {
    auto* out = new Drives;
    out->dir = fs::temp_directory_path() / ("artslam_bench_multi_session_" + std::to_string(::getpid()));
    for (int i = 0; i < kDrives; ++i) {
      sim::SimConfig c;
      c.town_seed = 5;
      c.town_block_m = 40.0;
      c.route_variant = i % 8;
      c.seed = 300 + static_cast<std::uint64_t>(i);
      c.scene_seed = i == 0 ? 0 : 50 + static_cast<std::uint64_t>(i);
      c.gps = i == 0;
      c.frames = 120;
      c.length_m = 120.0;
      const fs::path folder = out->dir / ("drive" + std::to_string(i));
      sim::simulate_drive(c, folder);
      out->folders.push_back(folder);
      out->truth.push_back(read_kitti_trajectory(folder / "groundtruth/poses_lidar_enu_kitti.txt"));
    }
    std::fprintf(stderr, "data: %d simulated drives in %s\n", kDrives, out->dir.string().c_str());
    return out;
  }();
  return *d;
}

const StageStats* stage(const OfflineRun& run, const std::string& name) {
  for (const auto& s : run.stages)
    if (s.name == name) return &s;
  return nullptr;
}

void BM_NthSessionOfAMap(benchmark::State& state) {
  const int sessions = static_cast<int>(state.range(0));
  const Drives& d = drives();
  const SlamConfig config = load_config_layers({std::string(ARTSLAM_SOURCE_DIR) + "/configs/default.yaml",
                                                std::string(ARTSLAM_SOURCE_DIR) + "/configs/sim.yaml"});
  for (auto _ : state) {
    PriorMap map;
    OfflineMap joined;
    Similarity3 T;
    OfflineRun last;
    for (int s = 0; s < sessions; ++s) {
      const Dataset dataset = open_dataset(d.folders[static_cast<std::size_t>(s)]);
      OfflineRun run = run_offline(dataset, config, {}, joined);
      if (s == 0) T = compute_ate(d.truth[0], run.map_trajectory(), Alignment::se3).transform;
      if (s + 1 == sessions) {
        state.counters["map_keyframes"] = static_cast<double>(map.keyframes.size());
        last = run;
      }
      add_to_map(map, run, s + 1);
      if (!joined.origin && run.enu) joined.origin = run.enu->origin();
      joined.prior = std::make_shared<const PriorMap>(map);
    }
    const StageStats* loop = stage(last, "loop");
    const StageStats* graph = stage(last, "graph");
    state.counters["placed"] = last.placed ? 1 : 0;
    state.counters["searches"] = last.placement ? static_cast<double>(last.placement->searches) : 0;
    std::size_t cross = 0;
    for (const auto& l : last.loops) cross += is_map_node(l.from);
    state.counters["cross_loops"] = static_cast<double>(cross);
    state.counters["loop_ms_mean"] = loop ? loop->mean_ms() : 0;
    state.counters["loop_ms_p95"] = loop ? loop->percentile_ms(95) : 0;
    state.counters["loop_ms_max"] = loop ? loop->percentile_ms(100) : 0;
    state.counters["graph_ms_mean"] = graph ? graph->mean_ms() : 0;
    state.counters["graph_ms_max"] = graph ? graph->percentile_ms(100) : 0;
    state.counters["optimisations"] = graph ? static_cast<double>(graph->processed) : 0;
    state.counters["frontend_stall_ms"] = last.frontend_stall_ms;
    state.counters["scans_per_s"] = static_cast<double>(last.frames.size()) / last.processing_s;
    state.counters["peak_rss_mb"] = peak_rss_mb();
    // Millimetres: Google Benchmark prints small values with SI prefixes (0.003 as "3m"), which reads as metres.
    state.counters["ate_map_frame_mm"] =
        1000 * compute_ate(d.truth[static_cast<std::size_t>(sessions - 1)],
                           transform_trajectory(last.map_trajectory(), T), Alignment::none)
                   .stats.rmse;
  }
}
BENCHMARK(BM_NthSessionOfAMap)->Arg(1)->Arg(3)->Arg(10)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
