// artslam-server over loopback (docs/api.md, Measured): scan ingest through the API client (KITTI-size scans,
// 1, 2 and 4 connections; the SLAM pipeline replaced by a runner that does nothing, so the figure is the
// server's: decode, encode, commit, answer), and request latency (p50/p95) of session status, keyframe
// region queries and point region queries on a 1k-keyframe map; the viewer's calls: the map with its bounds,
// 2000 loop edges of that map, and the accuracy report (and a plot) of a 1000-scan session with truth.
//
// Scans: the 64 KITTI raw 0013 scans from ../shared/data when present (measurements only; tests never
// read it), else simulated HDL-64 sweeps. The 1k map: a random walk on a street grid, a keyframe every 5 m,
// clouds from pre-filtered sweeps (~20k points), as bench_store's.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <set>
#include <thread>

#include "api/client.hpp"
#include "api/scan_codec.hpp"
#include "core/config/slam_config.hpp"
#include "core/filter/prefilter.hpp"
#include "core/io/dataset.hpp"
#include "tools/bench/bench_data.hpp"
#include "core/io/trajectory_io.hpp"
#include "server/server_app.hpp"
#include "storage/map_store.hpp"
#include "tools/sim/lidar_model.hpp"
#include "tools/sim/simulate.hpp"
#include "tools/bench/street_walk.hpp"
// After Eigen: httplib's <resolv.h> defines a `_res` macro that breaks Eigen.
#include <httplib.h>

namespace {

namespace fs = std::filesystem;
using namespace artslam;
using artslam::bench::street_walk;

const std::string kToken = "bench-token-0123";

struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("artslam_bench_server_" + std::to_string(::getpid()));
  Scratch() { fs::create_directories(dir); }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};
Scratch& scratch() {
  static Scratch s;
  return s;
}

fs::path kitti_drive() {
  static const fs::path drive = bench::data_path(bench::kKittiRaw0013Sync, "KITTI benchmarks");
  return drive;
}

std::string bin_bytes(const PointCloud& c) {
  std::string out(16 * c.size(), '\0');
  for (std::size_t i = 0; i < c.size(); ++i) {
    const float rec[4] = {c.points[i].x(), c.points[i].y(), c.points[i].z(), c.has_intensity() ? c.intensity[i] : 0.f};
    std::memcpy(out.data() + 16 * i, rec, 16);
  }
  return out;
}

// KITTI-size scan bodies (.bin bytes) and pre-filtered keyframe clouds.
struct Scans {
  std::vector<std::string> bodies;
  std::vector<std::string> compact;  // the same scans as compact bodies (api/scan_codec.hpp)
  std::vector<PointCloudConstPtr> keyframe_clouds;
  std::string source;
};

Scans with_compact(Scans s) {
  for (const auto& b : s.bodies) s.compact.push_back(api::encode_compact_scan(*parse_kitti_bin(b, "bench")));
  return s;
}

const Scans& scans() {
  static const Scans s = [] {
    Scans out;
    const SlamConfig config;
    if (const auto drive = kitti_drive(); !drive.empty()) {
      const Dataset d = open_dataset(drive);
      for (std::size_t i = 0; i < d.size(); ++i) {
        out.bodies.push_back(kitti_bin_bytes(*d.load_scan(i).cloud));
        if (i % 8 == 0) out.keyframe_clouds.push_back(prefilter(*d.load_scan(i).cloud, config.prefilter));
      }
      out.source = "KITTI raw 0013";
      return with_compact(std::move(out));
    }
    sim::SimConfig sc;
    sc.frames = 64;
    const auto plan = sim::plan_drive(sc);
    const auto spec = sim::lidar_spec(sc.lidar, sc.max_range);
    for (std::size_t i = 0; i < plan.poses.size(); i += 4) {
      const auto& pose = plan.poses[i];
      const auto raw = sim::scan(*plan.town.world, spec, sc, [&](int) { return pose; }, pose, i);
      out.bodies.push_back(bin_bytes(*raw));
      out.keyframe_clouds.push_back(prefilter(*raw, config.prefilter));
    }
    out.source = "simulated HDL-64";
    return with_compact(std::move(out));
  }();

  return s;
}

// A runner that takes nothing: scans stay in the inbox, the measure is the server alone.
class IdleRunner : public server::SessionRunner {
 public:
  std::size_t step(std::size_t) override { return 0; }
  bool ready_to_finish() const override { return false; }
  void finish() override {}
  storage::SessionProgress progress() const override { return {}; }
};

// An in-process server on a fresh store.
struct Server {
  explicit Server(const std::string& name) {
    config.http.port = 0;
    config.store.path = (scratch().dir / (name + ".db")).string();
    config.store.scratch_dir = scratch().dir.string();
    config.tokens.read_write = {kToken};
    config.limits.max_pending_scans = 0;
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(config.store.path + suffix);
    app = std::make_unique<server::ServerApp>(config, log, [](storage::MapStore&) -> server::RunnerFactory {
      return [](storage::SessionId) { return std::make_unique<IdleRunner>(); };
    });
    thread = std::thread([this] { app->run(); });
  }
  ~Server() {
    app->stop();
    thread.join();
  }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(app->port()); }
  api::ApiClient client() const {
    api::ClientOptions o;
    o.url = url();
    o.token = kToken;
    return api::ApiClient(o);
  }
  server::ServerConfig config;
  server::Logger log{server::LogLevel::kError};
  std::unique_ptr<server::ServerApp> app;
  std::thread thread;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p / 100.0 * static_cast<double>(v.size())))];
}

void BM_Ingest(benchmark::State& state) {
  const int connections = static_cast<int>(state.range(0));
  const bool compact = state.range(1) == 1;
  const auto& s = scans();
  const auto& bodies = compact ? s.compact : s.bodies;
  constexpr std::uint64_t kScans = 256;
  double seconds = 0, bytes = 0;
  for (auto _ : state) {
    Server server("ingest_" + std::to_string(connections));
    auto c = server.client();
    c.ensure_map("bench");
    api::CreateSessionRequest r;
    r.name = "drive";
    r.expected_scans = kScans;
    c.ensure_session("bench", r);
    std::atomic<std::uint64_t> next{0};
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::thread> threads;
    for (int t = 0; t < connections; ++t)
      threads.emplace_back([&] {
        auto client = server.client();
        for (std::uint64_t seq = next++; seq < kScans; seq = next++)
          client.put_scan("bench", "drive", seq, 0.1 * static_cast<double>(seq), bodies[seq % bodies.size()],
                          compact ? api::CloudFormat::kCompact : api::CloudFormat::kKittiBin);
      });
    for (auto& t : threads) t.join();
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    bytes = 0;
    for (std::uint64_t seq = 0; seq < kScans; ++seq) bytes += static_cast<double>(bodies[seq % bodies.size()].size());
    state.SetIterationTime(seconds);
  }
  state.counters["scans_per_s"] = static_cast<double>(kScans) / seconds;
  state.counters["MB_per_s"] = bytes / 1e6 / seconds;
  state.counters["MB_per_scan"] = bytes / 1e6 / static_cast<double>(kScans);
  state.SetLabel(s.source);
}
// Second argument: 0 KITTI .bin bodies, 1 compact bodies.
BENCHMARK(BM_Ingest)->Name("ingest/connections/compact")->ArgsProduct({{1, 2, 4}, {0, 1}})->Iterations(1)->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// The 1k-keyframe map, written straight into the store, then served.
constexpr std::size_t kLoops = 2000, kReportScans = 1000;
struct QueryServer {
  QueryServer() : server("query_1k") {
    const auto& s = scans();
    constexpr std::size_t n = 1000;
    side = std::sqrt(static_cast<double>(n) * 1000.0);
    const auto poses = street_walk(n, side, 7);
    auto& store = server.app->store();
    const auto map = store.create_map("m", GeoPoint{45.478, 9.227, 130.0});
    storage::SessionSpec spec;
    spec.name = "walk";
    const auto session = store.create_session(map.id, spec);
    std::vector<storage::KeyframeRecord> batch;
    for (std::size_t i = 0; i < n; ++i) {
      auto kf = std::make_shared<Keyframe>();
      kf->id = i;
      kf->scan_seq = 10 * i;
      kf->odom = poses[i];
      kf->cloud = s.keyframe_clouds[i % s.keyframe_clouds.size()];
      storage::KeyframeRecord r;
      r.keyframe = kf;
      r.optimized = poses[i];
      batch.push_back(r);
      if (batch.size() == 250 || i + 1 == n) {
        store.put_keyframes(session.id, batch);
        batch.clear();
      }
    }
    // Many loops: 2000 loop edges between random keyframes of the walk (the viewer draws them all).
    std::mt19937_64 rng(11);
    std::vector<storage::EdgeRecord> loops;
    std::set<std::pair<std::uint64_t, std::uint64_t>> pairs;
    while (loops.size() < kLoops) {
      const std::uint64_t a = rng() % n, b = rng() % n;
      if (a == b || !pairs.insert({a, b}).second) continue;
      loops.push_back(storage::relative_edge(storage::EdgeType::kLoop, a, b, poses[a].inverse() * poses[b],
                                             Matrix6d::Identity(), 0.05));
    }
    store.put_edges(session.id, loops);
    // A 1000-scan session with ground truth for the report: truth a scan every 1 m along the walk, the
    // estimate drifting from it (0.5° of yaw per 100 m, 1 cm of noise); no keyframes, so the frames'
    // poses are the map-frame ones.
    spec.name = "drive1k";
    const auto drive = store.create_session(map.id, spec);
    Trajectory truth;
    std::vector<FramePose> frames;
    std::normal_distribution<double> noise(0, 0.01);
    const auto walk = street_walk(kReportScans / 5 + 1, side, 3);
    for (std::size_t i = 0; i < kReportScans; ++i) {
      Eigen::Isometry3d t = walk[i / 5];
      t.translation() += (static_cast<double>(i % 5) / 5.0) * (walk[i / 5 + 1].translation() - walk[i / 5].translation());
      truth.poses.push_back(t);
      FramePose f;
      f.seq = i;
      f.stamp = 0.1 * static_cast<double>(i);
      f.keyframe_id = 1u << 30;  // no such keyframe: the pose stands as given
      f.pose = Eigen::AngleAxisd(0.5 * M_PI / 180 * static_cast<double>(i) / 100, Eigen::Vector3d::UnitZ()) * t;
      f.pose.translation() += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      frames.push_back(f);
    }
    store.put_frame_poses(drive.id, frames);
    make_relative_to_first(truth);
    store.put_ground_truth(drive.id, truth);
    for (std::size_t i = 0; i < 300; ++i) {
      const auto& p = poses[(i * 7919) % n].translation();
      boxes.push_back(std::to_string(p.x() - 50) + "," + std::to_string(p.y() - 50) + "," + std::to_string(p.x() + 50) +
                      "," + std::to_string(p.y() + 50));
    }
  }
  Server server;
  double side = 0;
  std::vector<std::string> boxes;
};

QueryServer& query_server() {
  static QueryServer q;
  return q;
}

// Latency of GET `paths` over one keep-alive connection, as the client sees it.
void latency(benchmark::State& state, const std::vector<std::string>& paths) {
  auto& q = query_server();
  httplib::Client c(q.server.url());
  c.set_keep_alive(true);
  c.set_tcp_nodelay(true);
  c.set_read_timeout(60);
  c.set_default_headers({{"Authorization", "Bearer " + kToken}});
  std::vector<double> ms;
  double bytes = 0;
  for (auto _ : state) {
    ms.clear();
    bytes = 0;
    for (const auto& p : paths) {
      const auto start = std::chrono::steady_clock::now();
      const auto r = c.Get(p);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      if (!r || r->status != 200) {
        state.SkipWithError(("GET " + p + " failed").c_str());
        return;
      }
      bytes += static_cast<double>(r->body.size());
    }
  }
  state.counters["p50_ms"] = percentile(ms, 50);
  state.counters["p95_ms"] = percentile(ms, 95);
  state.counters["kB_per_answer"] = bytes / 1e3 / static_cast<double>(paths.size());
}

void BM_Status(benchmark::State& state) {
  auto& q = query_server();
  (void)q;
  latency(state, std::vector<std::string>(1000, "/v1/maps/m/sessions/walk"));
}
BENCHMARK(BM_Status)->Name("latency/session_status")->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_Keyframes(benchmark::State& state) {
  std::vector<std::string> paths;
  for (const auto& b : query_server().boxes) paths.push_back("/v1/maps/m/keyframes?bbox=" + b);
  latency(state, paths);
}
BENCHMARK(BM_Keyframes)->Name("latency/region_keyframes_100m_1k")->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_Points(benchmark::State& state) {
  std::vector<std::string> paths;
  const auto& boxes = query_server().boxes;
  for (std::size_t i = 0; i < 60; ++i) paths.push_back("/v1/maps/m/points?voxel=0.5&bbox=" + boxes[i]);
  latency(state, paths);
}
BENCHMARK(BM_Points)->Name("latency/region_points_100m_1k_voxel0.5_pcd")->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_MapView(benchmark::State& state) {
  query_server();
  latency(state, std::vector<std::string>(1000, "/v1/maps/m"));  // with its keyframe count and bounds
}
BENCHMARK(BM_MapView)->Name("latency/map_with_bounds_1k")->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_Loops(benchmark::State& state) {
  query_server();
  latency(state, std::vector<std::string>(100, "/v1/maps/m/loops"));
}
BENCHMARK(BM_Loops)->Name("latency/loops_2k_of_map_1k")->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_Report(benchmark::State& state) {
  query_server();
  latency(state, std::vector<std::string>(30, "/v1/maps/m/sessions/drive1k/report"));
}
BENCHMARK(BM_Report)->Name("latency/report_1k_scans")->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_ReportPlot(benchmark::State& state) {
  query_server();
  latency(state, std::vector<std::string>(30, "/v1/maps/m/sessions/drive1k/report/trajectory.svg"));
}
BENCHMARK(BM_ReportPlot)->Name("latency/report_plot_trajectory_1k_scans")->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
