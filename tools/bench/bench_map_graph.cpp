// The map-level graph (issue 17): what one optimisation costs when a session joins a map of 1, 3, 10, 30 sessions.
// Synthetic maps (the graph's cost does not depend on the clouds): every session drives the same 2 km ring road,
// 1000 keyframes 2 m apart, in a lane of its own (3.5 m apart); its stored poses carry a drift of its own (a heading
// error growing to 0.2°), its odometry edges measure the truth, and it closed loops to the session before it at every
// other keyframe. The joining session is the last.
//   BM_MapGraphSolve: core's optimize_map_graph alone (the window, the solve).
//   BM_MapGraphInStore: the whole optimisation as a server runs it in a SQLite store: reading the map's graph,
//     solving, writing a new version of every moved trajectory in one transaction.
// Counters: keyframes optimised (free) and held (the window's border), edges, iterations, ms, and the map's size.
// The window (graph.map_graph: 100 m around the joining session, at most 3000 keyframes of earlier sessions) bounds
// the solve; reading the map's graph is linear in the map.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include <unistd.h>

#include "core/graph/edge_information.hpp"
#include "core/graph/map_graph.hpp"
#include "core/util/memory.hpp"
#include "storage/map_optimizer.hpp"
#include "storage/sqlite_map_store.hpp"

namespace {

namespace fs = std::filesystem;
using namespace artslam;

constexpr int kKeyframes = 1000;
constexpr double kRing = 2000.0;

Eigen::Isometry3d on_ring(int i, double lane) {
  const double a = 2 * M_PI * i / kKeyframes, r = kRing / (2 * M_PI) + lane;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0);
  return T;
}

double lane(int s) { return 3.5 * s; }

Eigen::Isometry3d stored_pose(int s, int i) {
  const double drift = (s % 2 ? 1 : -1) * 0.2 * M_PI / 180 * i / kKeyframes;
  return Eigen::Isometry3d(Eigen::AngleAxisd(drift, Eigen::Vector3d::UnitZ())) * on_ring(i, lane(s));
}

std::vector<MapGraphSession> synthetic_sessions(int n, std::vector<MapGraphLink>& links) {
  std::vector<MapGraphSession> out;
  for (int s = 0; s < n; ++s) {
    MapGraphSession m;
    m.id = s + 1;
    for (int i = 0; i < kKeyframes; ++i) {
      m.keyframes.push_back(MapGraphKeyframe{static_cast<std::uint64_t>(i), 0.1 * i, stored_pose(s, i)});
      if (i > 0)
        m.edges.push_back(relative_edge(EdgeKind::kOdometry, static_cast<std::uint64_t>(i - 1), static_cast<std::uint64_t>(i),
                                        on_ring(i - 1, lane(s)).inverse() * on_ring(i, lane(s)),
                                        diagonal_information(1e-3, 0.01)));
      if (s > 0 && i % 2 == 0)
        links.push_back(MapGraphLink{s + 1, static_cast<std::uint64_t>(i), s, static_cast<std::uint64_t>(i),
                                     on_ring(i, lane(s - 1)).inverse() * on_ring(i, lane(s)),
                                     diagonal_information(2e-3, 0.02)});
    }
    out.push_back(std::move(m));
  }
  return out;
}

void report(benchmark::State& state, const MapGraphResult& r, int sessions) {
  state.counters["map_keyframes"] = static_cast<double>(sessions * kKeyframes);
  state.counters["free_keyframes"] = static_cast<double>(r.free_keyframes);
  state.counters["held_keyframes"] = static_cast<double>(r.fixed_keyframes);
  state.counters["edges"] = static_cast<double>(r.edges);
  state.counters["iterations"] = r.summary.iterations;
  state.counters["solve_ms"] = r.summary.ms;
}

void BM_MapGraphSolve(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<MapGraphLink> links;
  const auto sessions = synthetic_sessions(n, links);
  MapGraphResult r;
  for (auto _ : state) r = optimize_map_graph(sessions, links, n, MapGraphConfig{}, 50);
  report(state, r, n);
}
BENCHMARK(BM_MapGraphSolve)->Arg(1)->Arg(3)->Arg(10)->Arg(30)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_MapGraphInStore(benchmark::State& state) {
  using namespace artslam::storage;
  const int n = static_cast<int>(state.range(0));
  const fs::path dir = fs::temp_directory_path() / ("artslam_bench_map_graph_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  SqliteMapStore store(dir / "map.db");
  const MapId map = store.create_map("ring").id;
  std::vector<MapGraphLink> links;
  const auto sessions = synthetic_sessions(n, links);
  auto cloud = std::make_shared<PointCloud>();
  for (int i = 0; i < 8; ++i) cloud->points.emplace_back(static_cast<float>(i), 0.f, 0.f), cloud->intensity.push_back(0.5f);
  std::vector<SessionId> ids;
  for (int s = 0; s < n; ++s) {
    SessionSpec spec;
    spec.name = "drive" + std::to_string(s);
    const SessionId id = store.create_session(map, spec).id;
    ids.push_back(id);
    store.transition(id, SessionState::kProcessing);
    ResultBatch batch;
    for (const auto& k : sessions[static_cast<std::size_t>(s)].keyframes) {
      KeyframeRecord rec;
      auto kf = std::make_shared<Keyframe>();
      kf->id = k.id;
      kf->scan_seq = k.id;
      kf->stamp = k.stamp;
      kf->odom = k.pose;
      kf->cloud = cloud;
      rec.keyframe = kf;
      rec.optimized = k.pose;
      batch.keyframes.push_back(rec);
    }
    batch.edges = sessions[static_cast<std::size_t>(s)].edges;
    for (const auto& l : links)
      if (l.session == s + 1)
        batch.cross_edges.push_back(CrossSessionEdge{l.keyframe, ids[static_cast<std::size_t>(s - 1)], l.map_keyframe,
                                                     l.relative, l.information, std::nullopt});
    if (s > 0) {
      batch.priors = std::vector<SessionId>(ids.begin(), ids.end() - 1);
      PlacementRecord p;
      p.method = PlacementMethod::kLidar;
      p.keyframe_id = 0;
      p.map_session = ids[static_cast<std::size_t>(s - 1)];
      p.map_keyframe_id = 0;
      batch.placement = p;
    }
    store.put_results(id, batch);
    store.settle_placement(id, false);
    store.transition(id, SessionState::kDone);
  }
  // Only the last session's joining is measured: the earlier ones' optimisations are dropped unrun.
  for (const auto& o : store.runnable_map_optimizations(map))
    if (o.session != ids.back()) store.close_map_optimization(o.id, MapOptimizationState::kSkipped, "benchmark setup");
  MapOptimizationRecord last;
  double wall_ms = 0;
  for (auto _ : state) {
    if (n == 1) {  // a map of one session: nothing joins it; what solving it alone costs, read from the store
      const auto begin = std::chrono::steady_clock::now();
      const MapGraphInput in = store.map_graph(map);
      const MapGraphResult r = optimize_map_graph(in.sessions, in.links, ids.back(), MapGraphConfig{}, 50);
      wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
      last.free_keyframes = r.free_keyframes;
      last.edges = r.edges;
      last.ms = r.summary.ms;
      last.iterations = r.summary.iterations;
      continue;
    }
    state.PauseTiming();
    auto pending = store.runnable_map_optimizations(map);
    if (pending.empty()) {  // the next iteration: the same session joins again, onto the refined map
      store.request_map_optimization(ids.back());
      pending = store.runnable_map_optimizations(map);
    }
    const MapOptimizationRecord todo = pending.front();
    state.ResumeTiming();
    const auto begin = std::chrono::steady_clock::now();
    last = run_map_optimization(store, todo);
    wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
  }
  state.counters["map_keyframes"] = static_cast<double>(n * kKeyframes);
  state.counters["free_keyframes"] = static_cast<double>(last.free_keyframes);
  state.counters["held_keyframes"] = static_cast<double>(last.fixed_keyframes);
  state.counters["edges"] = static_cast<double>(last.edges);
  state.counters["iterations"] = last.iterations;
  state.counters["solve_ms"] = last.ms;
  state.counters["total_ms"] = wall_ms;  // read + solve + write
  state.counters["peak_rss_mb"] = peak_rss_mb();
  fs::remove_all(dir);
}
BENCHMARK(BM_MapGraphInStore)->Arg(1)->Arg(3)->Arg(10)->Arg(30)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
