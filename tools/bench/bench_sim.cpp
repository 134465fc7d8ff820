// Simulator speed: one HDL-64 sweep ray cast through the town (frames are independent; the
// simulator runs them in parallel).
#include <benchmark/benchmark.h>

#include "tools/sim/lidar_model.hpp"
#include "tools/sim/simulate.hpp"

namespace {

void BM_SimulateHdl64Sweep(benchmark::State& state) {
  artslam::sim::SimConfig config;
  config.frames = 50;
  const auto plan = artslam::sim::plan_drive(config);
  const auto spec = artslam::sim::lidar_spec(config.lidar, config.max_range);
  std::size_t points = 0, frame = 0;
  for (auto _ : state) {
    const auto& pose = plan.poses[frame++ % plan.poses.size()];
    const auto cloud = artslam::sim::scan(*plan.town.world, spec, config, [&](int) { return pose; }, pose, frame);
    points += cloud->size();
  }
  state.counters["points_per_sweep"] = static_cast<double>(points) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SimulateHdl64Sweep)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
