// Loop detector speed (paper §II-G), on a simulated HDL-64 sweep (prefiltered as the pipeline does):
//   BM_ScanContext:            one descriptor (20 x 60) from a filtered scan, made once per keyframe.
//   BM_RingKeyTree/N:          the 3·top_k = 30 nearest ring keys among N keyframes, through the k-d tree.
//   BM_RingKeyTreeFiltered/N:  the same, keeping only 1 key in 8 (phase 1's share): asks the tree for more.
//   BM_RingKeyBruteForce/N:    the 30 nearest by an exhaustive pass, for comparison.
//   BM_RingKeyAdd/N:           adding one key to an index of N (nanoflann's dynamic forest, amortised).
//   BM_DetectorAddNoRevisit/N: LoopDetector::add with N keyframes behind, none near: descriptor, index,
//                              phase 1. What most keyframes cost.
//   BM_DetectorAddRevisit/N:   add() at a revisit: phase 1 finds ~16 keyframes within 40 m, phase 2
//                              ranks them, phase 3 registers the survivors (up to top_k = 10).
// Random ring keys stand in for N keyframes' (the tree's cost depends on N and the dimension, 20).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <random>

#include "core/filter/prefilter.hpp"
#include "core/loop/loop_detector.hpp"
#include "core/loop/ring_key_index.hpp"
#include "core/loop/scan_context.hpp"
#include "tools/sim/lidar_model.hpp"
#include "tools/sim/simulate.hpp"

namespace {

using namespace artslam;

PointCloudConstPtr filtered_sweep() {
  static const PointCloudConstPtr cloud = [] {
    sim::SimConfig config;
    config.frames = 20;
    const auto plan = sim::plan_drive(config);
    const auto spec = sim::lidar_spec(config.lidar, config.max_range);
    const auto& pose = plan.poses[10];
    const auto raw = sim::scan(*plan.town.world, spec, config, [&](int) { return pose; }, pose, 10);
    return PointCloudConstPtr(prefilter(*raw, PrefilterConfig{}));
  }();
  return cloud;
}

std::vector<Eigen::VectorXf> random_keys(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<Eigen::VectorXf> keys(n, Eigen::VectorXf(20));
  for (auto& k : keys)
    for (int d = 0; d < 20; ++d) k(d) = u(rng);
  return keys;
}

void BM_ScanContext(benchmark::State& state) {
  const auto cloud = filtered_sweep();
  const ScanContextConfig config;
  for (auto _ : state) benchmark::DoNotOptimize(make_scan_context(*cloud, config, 1.73));
  state.counters["points"] = static_cast<double>(cloud->size());
}
BENCHMARK(BM_ScanContext)->Unit(benchmark::kMicrosecond);

void ring_key_search(benchmark::State& state, std::size_t keep_one_in) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto keys = random_keys(n, 1), queries = random_keys(64, 2);
  RingKeyIndex index(20);
  for (const auto& k : keys) index.add(k);
  std::size_t q = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(index.nearest(queries[q++ % queries.size()], 30,
                                           [&](std::size_t i) { return i % keep_one_in == 0; }));
}
void BM_RingKeyTree(benchmark::State& state) { ring_key_search(state, 1); }
void BM_RingKeyTreeFiltered(benchmark::State& state) { ring_key_search(state, 8); }
BENCHMARK(BM_RingKeyTree)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RingKeyTreeFiltered)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

void BM_RingKeyBruteForce(benchmark::State& state) {
  const auto keys = random_keys(static_cast<std::size_t>(state.range(0)), 1), queries = random_keys(64, 2);
  std::vector<std::pair<float, std::size_t>> ranked(keys.size());
  std::size_t q = 0;
  for (auto _ : state) {
    const auto& query = queries[q++ % queries.size()];
    for (std::size_t i = 0; i < keys.size(); ++i) ranked[i] = {(keys[i] - query).squaredNorm(), i};
    std::partial_sort(ranked.begin(), ranked.begin() + 30, ranked.end());
    benchmark::DoNotOptimize(ranked.data());
  }
}
BENCHMARK(BM_RingKeyBruteForce)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

void BM_RingKeyAdd(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto keys = random_keys(n + 4096, 3);
  std::optional<RingKeyIndex> index;
  std::size_t next = keys.size();
  for (auto _ : state) {
    if (next == keys.size()) {  // keep the size near n: start over (not timed)
      state.PauseTiming();
      index.emplace(20);
      for (std::size_t i = 0; i < n; ++i) index->add(keys[i]);
      next = n;
      state.ResumeTiming();
    }
    index->add(keys[next++]);
  }
}
BENCHMARK(BM_RingKeyAdd)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

// N keyframes 5 m apart along a line, each with a thinned copy of the sweep (descriptors are made from it).
std::unique_ptr<LoopDetector> filled_detector(std::size_t n, double& accum) {
  const auto full = filtered_sweep();
  auto thin = std::make_shared<PointCloud>();
  for (std::size_t i = 0; i < full->size(); i += 10) thin->points.push_back(full->points[i]);
  auto detector = std::make_unique<LoopDetector>(LoopConfig{}, RegistrationConfig{}, 1.73);
  for (std::size_t i = 0; i < n; ++i) {
    auto kf = std::make_shared<Keyframe>();
    kf->id = i;
    kf->accum_distance = accum = 5.0 * static_cast<double>(i);
    kf->odom.translation() << 5.0 * static_cast<double>(i), 0, 0;
    kf->cloud = i == n / 2 ? full : thin;  // the revisited keyframe has the real scan
    detector->add(kf, kf->odom);
  }
  return detector;
}

void detector_add(benchmark::State& state, bool revisit) {
  const auto n = static_cast<std::size_t>(state.range(0));
  double accum = 0;
  const auto detector = filled_detector(n, accum);
  std::uint64_t id = n;
  std::size_t loops = 0;
  for (auto _ : state) {
    auto kf = std::make_shared<Keyframe>();
    kf->id = id++;
    kf->accum_distance = accum += 10.0;  // past min_interval: every add searches
    // Near the middle of the line (a revisit of keyframe n/2), or 1 km off its end.
    // (the no-revisit queries move on 10 m each, so they never revisit one another either).
    kf->odom.translation() << (revisit ? 2.5 * static_cast<double>(n) + 1.0 : 1000.0 + accum), 0.5, 0;
    kf->cloud = filtered_sweep();
    loops += detector->add(kf, kf->odom).has_value();
    state.counters["phase1"] = static_cast<double>(detector->last_stats().phase1);
    state.counters["registered"] = static_cast<double>(detector->last_stats().registered);
  }
  state.counters["loops_per_add"] = static_cast<double>(loops) / static_cast<double>(state.iterations());
}
void BM_DetectorAddNoRevisit(benchmark::State& state) { detector_add(state, false); }
void BM_DetectorAddRevisit(benchmark::State& state) { detector_add(state, true); }
BENCHMARK(BM_DetectorAddNoRevisit)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectorAddRevisit)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
