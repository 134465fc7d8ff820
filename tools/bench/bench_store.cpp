// The map store (issue 6): cloud codec bytes per point, keyframe insert rate, database size of a drive,
// and region query latency (p50/p95) on maps of 1k and 10k keyframes, warm and cold.
//
//   codec/*            encode time; counters: points, bytes_per_point (of the blob), max error
//   insert_keyframes   one transaction per keyframe (cloud, Scan Context, frame poses, odometry edge), as the
//                      pipeline writes them; keyframes/s and MB/s (blob bytes written, input float bytes)
//   drive/sim1000      the keyframes of a 1000-frame simulated HDL-64 drive: database size
//   drive/kitti64      the pipeline's results on the 64-frame KITTI raw drive (measurement only; skipped
//                      when ../shared/data is absent), with and without the raw scan inbox
//   query/*            a 100 m box at random places; warm = a reused connection, cold = a fresh store and
//                      the file's pages dropped from the OS cache (posix_fadvise DONTNEED)
//
//   pg/query/*         the same maps and boxes on PostgreSQL + PostGIS (copied there with copy_store), warm
//   ingest/<engine>    raw scans of KITTI size (120 000 points, exact encoding) into the inbox, one
//                      transaction each, as uploads store them: scans/s
//   lease/<engine>     one lease renewal (claim_session by its owner): the per-turn cost of several processes
// PostgreSQL runs when ARTSLAM_BENCH_POSTGRES names a database (postgresql://…); the benchmark works in a
// schema of its own there, dropped at exit. tools/postgres/test_server.sh starts a throwaway server.
//
// The 1k map reuses the simulated drive's keyframe clouds (≈20k points each); the 10k map is synthetic:
// a random walk on a street grid, one keyframe every 5 m, clouds thinned to 1/20.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>
#include <thread>
#include <mutex>

#include "core/config/config.hpp"
#include "core/filter/prefilter.hpp"
#include "core/io/dataset.hpp"
#include "tools/bench/bench_data.hpp"
#include "core/loop/scan_context.hpp"
#include "core/pipeline/offline_run.hpp"
#include "core/tracking/keyframe_rules.hpp"
#include "storage/cloud_codec.hpp"
#include "storage/copy_store.hpp"
#include "storage/pg_map_store.hpp"
#include "storage/postgres.hpp"
#include "storage/sqlite_map_store.hpp"
#include "tools/sim/lidar_model.hpp"
#include "tools/sim/simulate.hpp"
#include "tools/bench/street_walk.hpp"

namespace {

namespace fs = std::filesystem;
using namespace artslam;
using artslam::bench::street_walk;
using namespace artslam::storage;

fs::path kitti_drive() {
  static const fs::path drive = bench::data_path(bench::kKittiRaw0013Sync, "KITTI benchmarks");
  return drive;
}

// Scratch space for the databases, removed at exit.
struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("artslam_bench_store_" + std::to_string(::getpid()));
  Scratch() { fs::create_directories(dir); }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};
fs::path scratch(const std::string& name) {
  static Scratch s;
  const fs::path p = s.dir / name;
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(p.string() + suffix);
  return p;
}

double mb(double bytes) { return bytes / 1e6; }

// CPU time of the whole process (all threads), ms: steadier than wall time on a loaded machine.
double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// The benchmark's PostgreSQL store: a schema of its own in ARTSLAM_BENCH_POSTGRES's database ("" without it).
struct PgScratch {
  std::string base, schema = "bench_" + std::to_string(::getpid());
  PgScratch() {
    if (const char* url = std::getenv("ARTSLAM_BENCH_POSTGRES")) base = url;
  }
  ~PgScratch() {
    if (base.empty()) return;
    try {
      PgConnection(base).exec_script("DROP SCHEMA IF EXISTS " + schema + " CASCADE");  // our name
    } catch (...) {
    }
  }
  // A fresh schema `name` (dropped first) and the URL whose search path is it.
  std::string location(const std::string& name) const {
    PgConnection(base).exec_script("DROP SCHEMA IF EXISTS " + schema + "_" + name + " CASCADE; CREATE SCHEMA " +
                                   schema + "_" + name);
    return base + (base.find('?') == std::string::npos ? "?" : "&") + "options=-csearch_path%3D" + schema + "_" +
           name + "%2Cpublic";
  }
};

const PgScratch& pg_scratch() {
  static PgScratch s;
  return s;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

double max_error(const PointCloud& original, const PointCloud& decoded) {
  // The codec reorders points; rounding to the grid keeps the order of each coordinate, so the i-th
  // smallest x of the decoded cloud is the i-th smallest x of the original, quantised.
  double worst = 0;
  for (int a = 0; a < 3; ++a) {
    std::vector<float> x, y;
    for (const auto& p : original.points) x.push_back(p[a]);
    for (const auto& p : decoded.points) y.push_back(p[a]);
    std::sort(x.begin(), x.end());
    std::sort(y.begin(), y.end());
    for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) worst = std::max(worst, static_cast<double>(std::abs(x[i] - y[i])));
  }
  return worst;
}

// --- The keyframes of a 1000-frame simulated drive -----------------------------------------------

struct Drive {
  std::vector<KeyframeRecord> keyframes;
  std::vector<FramePose> frames;
  PointCloudConstPtr raw_sample;  // one raw sweep, for the codec
  std::size_t points = 0;
};

ScanContextConstPtr scan_context_of(const PointCloud& cloud, const SlamConfig& config) {
  return std::make_shared<const ScanContext>(make_scan_context(cloud, config.loop.scan_context, config.floor.sensor_height));
}

// Keyframes chosen by the tracker's rule on the true poses, ray cast and pre-filtered with the defaults.
const Drive& sim_drive() {
  static const Drive drive = [] {
    sim::SimConfig sc;
    sc.frames = 1000;
    const auto plan = sim::plan_drive(sc);
    const auto spec = sim::lidar_spec(sc.lidar, sc.max_range);
    const SlamConfig config;
    Drive d;
    std::size_t last = 0;
    double distance = 0;
    for (std::size_t i = 0; i < plan.poses.size(); ++i) {
      if (i > 0) distance += (plan.poses[i].translation() - plan.poses[i - 1].translation()).norm();
      const Eigen::Isometry3d odom = plan.poses[0].inverse() * plan.poses[i];
      const bool due = i == 0 || keyframe_due(config.tracker, plan.poses[last].inverse() * plan.poses[i],
                                               plan.times[i] - plan.times[last]);
      if (due) {
        const auto& pose = plan.poses[i];
        const auto raw = sim::scan(*plan.town.world, spec, sc, [&](int) { return pose; }, pose, i);
        if (!d.raw_sample) d.raw_sample = raw;
        auto kf = std::make_shared<Keyframe>();
        kf->id = d.keyframes.size();
        kf->scan_seq = i;
        kf->stamp = plan.times[i];
        kf->accum_distance = distance;
        kf->odom = odom;
        kf->cloud = prefilter(*raw, config.prefilter);
        d.points += kf->cloud->size();
        KeyframeRecord r;
        r.keyframe = kf;
        r.optimized = pose;  // the map frame is ENU at the drive's origin
        r.scan_context = scan_context_of(*kf->cloud, config);
        d.keyframes.push_back(r);
        last = i;
      }
      FramePose f;
      f.seq = i;
      f.stamp = plan.times[i];
      f.pose = odom;
      f.keyframe = due;
      f.matched = true;
      f.fitness = 0.05;
      f.keyframe_id = d.keyframes.size() - 1;
      d.frames.push_back(f);
    }
    return d;
  }();
  return drive;
}

// One pipeline step's batch: keyframe k, its frames, the odometry edge to k - 1.
ResultBatch batch_for(const Drive& d, std::size_t k, std::uint64_t id_offset = 0) {
  ResultBatch b;
  KeyframeRecord r = d.keyframes[k % d.keyframes.size()];
  auto kf = std::make_shared<Keyframe>(*r.keyframe);
  kf->id += id_offset;
  r.keyframe = kf;
  b.keyframes.push_back(r);
  if (kf->id > 0)
    b.edges.push_back(relative_edge(EdgeType::kOdometry, kf->id - 1, kf->id, Eigen::Isometry3d::Identity(), Matrix6d::Identity() * 100));
  for (const FramePose& f : d.frames)
    if (f.keyframe_id == k % d.keyframes.size()) {
      FramePose g = f;
      g.seq += id_offset * 10;
      g.keyframe_id = kf->id;
      b.frames.push_back(g);
    }
  b.frontend = FrontEndState{kf->scan_seq, std::vector<std::uint8_t>(4096, 1)};
  return b;
}

std::uintmax_t store_bytes(const fs::path& p) {
  std::uintmax_t total = 0;
  std::error_code ec;
  for (const char* suffix : {"", "-wal"})
    if (const auto n = fs::file_size(p.string() + suffix, ec); !ec) total += n;
  return total;
}

// --- Codec ----------------------------------------------------------------------------------------

void codec_benchmark(benchmark::State& state, const std::vector<PointCloudConstPtr>& clouds) {
  std::size_t i = 0;
  double points = 0, bytes = 0;
  for (auto _ : state) {
    const auto& c = *clouds[i++ % clouds.size()];
    const auto blob = encode_cloud(c);
    benchmark::DoNotOptimize(blob.data());
    points += static_cast<double>(c.size());
    bytes += static_cast<double>(blob.size());
  }
  const auto& c0 = *clouds[0];
  state.counters["points"] = points / static_cast<double>(state.iterations());
  state.counters["bytes_per_point"] = bytes / points;
  state.counters["max_error_um"] = 1e6 * max_error(c0, decode_cloud(encode_cloud(c0)));
  state.counters["input_MB/s"] = benchmark::Counter(points * 16 / 1e6, benchmark::Counter::kIsRate);
}

void decode_benchmark(benchmark::State& state, const std::vector<PointCloudConstPtr>& clouds) {
  std::vector<std::vector<std::uint8_t>> blobs;
  for (const auto& c : clouds) blobs.push_back(encode_cloud(*c));
  std::size_t i = 0;
  double points = 0;
  for (auto _ : state) {
    const auto cloud = decode_cloud(blobs[i++ % blobs.size()]);
    points += static_cast<double>(cloud.size());
    benchmark::DoNotOptimize(cloud.points.data());
  }
  state.counters["Mpoints/s"] = benchmark::Counter(points / 1e6, benchmark::Counter::kIsRate);
}

std::vector<PointCloudConstPtr> sim_keyframe_clouds() {
  std::vector<PointCloudConstPtr> out;
  for (const auto& k : sim_drive().keyframes) out.push_back(k.keyframe->cloud);
  return out;
}

std::vector<PointCloudConstPtr> kitti_clouds(bool filtered) {
  std::vector<PointCloudConstPtr> out;
  const fs::path dir = kitti_drive();
  if (dir.empty()) return out;
  const Dataset d = open_dataset(dir);
  SlamConfig config = load_config_layers({std::string(ARTSLAM_SOURCE_DIR) + "/configs/default.yaml",
                                          std::string(ARTSLAM_SOURCE_DIR) + "/configs/kitti.yaml"});
  for (std::size_t i = 0; i < d.size(); i += 8) {
    const Scan s = d.load_scan(i);
    out.push_back(filtered ? PointCloudConstPtr(prefilter(*s.cloud, config.prefilter)) : s.cloud);
  }
  return out;
}

// --- Inserts and drive sizes ----------------------------------------------------------------------

void BM_InsertKeyframes(benchmark::State& state) {
  const Drive& d = sim_drive();
  const fs::path path = scratch("insert.db");
  SqliteMapStore store(path);
  const auto session = store.create_session(store.create_map("m").id, SessionSpec{"s", "", "", {}, {}});
  std::size_t k = 0;
  double blob_bytes_before = static_cast<double>(store_bytes(path)), input = 0;
  for (auto _ : state) {
    const ResultBatch b = batch_for(d, k, (k / d.keyframes.size()) * d.keyframes.size());
    input += static_cast<double>(b.keyframes[0].keyframe->cloud->size()) * 16;
    store.put_results(session.id, b);
    ++k;
  }
  const double written = static_cast<double>(store_bytes(path)) - blob_bytes_before;
  state.counters["keyframes/s"] = benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
  state.counters["stored_MB/s"] = benchmark::Counter(mb(written), benchmark::Counter::kIsRate);
  state.counters["input_MB/s"] = benchmark::Counter(mb(input), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_InsertKeyframes)->Name("insert_keyframes")->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();

void BM_DriveSim1000(benchmark::State& state) {
  const Drive& d = sim_drive();
  double seconds = 0;
  std::uintmax_t bytes = 0, cloud_bytes = 0;
  for (auto _ : state) {
    const fs::path path = scratch("sim1000.db");
    const auto t0 = std::chrono::steady_clock::now();
    {
      SqliteMapStore store(path);
      const auto session = store.create_session(store.create_map("m").id, SessionSpec{"sim", "", "", {}, {}});
      for (std::size_t k = 0; k < d.keyframes.size(); ++k) store.put_results(session.id, batch_for(d, k));
    }
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    bytes = store_bytes(path);
  }
  for (const auto& k : d.keyframes) cloud_bytes += encode_cloud(*k.keyframe->cloud).size();
  state.counters["frames"] = static_cast<double>(d.frames.size());
  state.counters["keyframes"] = static_cast<double>(d.keyframes.size());
  state.counters["points_per_keyframe"] = static_cast<double>(d.points) / static_cast<double>(d.keyframes.size());
  state.counters["db_MB"] = mb(static_cast<double>(bytes));
  state.counters["db_kB_per_keyframe"] = static_cast<double>(bytes) / 1e3 / static_cast<double>(d.keyframes.size());
  state.counters["cloud_bytes_per_point"] = static_cast<double>(cloud_bytes) / static_cast<double>(d.points);
  state.counters["db_bytes_per_point"] = static_cast<double>(bytes) / static_cast<double>(d.points);
  state.counters["write_s"] = seconds;
}
BENCHMARK(BM_DriveSim1000)->Name("drive/sim1000")->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_DriveKitti64(benchmark::State& state) {
  const fs::path dir = kitti_drive();
  if (dir.empty()) {
    state.SkipWithError("KITTI raw 0013 not found under ARTSLAM_DATA (default ../shared/data)");
    return;
  }
  const Dataset dataset = open_dataset(dir);
  SlamConfig config = load_config_layers({std::string(ARTSLAM_SOURCE_DIR) + "/configs/default.yaml",
                                          std::string(ARTSLAM_SOURCE_DIR) + "/configs/kitti.yaml"});
  config.run.threaded = false;
  const OfflineRun run = run_offline(dataset, config);
  std::uintmax_t results_bytes = 0, with_raw_bytes = 0;
  std::size_t raw_points = 0, kf_points = 0;
  for (auto _ : state) {
    for (const bool raw : {false, true}) {
      const fs::path path = scratch(raw ? "kitti_raw.db" : "kitti.db");
      {
        SqliteMapStore store(path);
        const auto map = store.create_map("kitti");
        const auto session = store.create_session(map.id, SessionSpec{"0013", to_yaml(config), "", {}, 64});
        if (raw)
          for (std::size_t i = 0; i < dataset.size(); ++i) {
            const Scan s = dataset.load_scan(i);
            raw_points += s.cloud->size();
            store.put_scan(session.id, s);
          }
        store.put_gps(session.id, dataset.gps);
        store.put_imu(session.id, dataset.imu);
        for (std::size_t k = 0; k < run.keyframes.size(); ++k) {
          ResultBatch b;
          KeyframeRecord r;
          r.keyframe = run.keyframes[k];
          r.optimized = run.keyframe_poses[k];
          r.scan_context = scan_context_of(*r.keyframe->cloud, config);
          if (!raw) kf_points += r.keyframe->cloud->size();
          b.keyframes.push_back(r);
          if (k > 0)
            b.edges.push_back(relative_edge(EdgeType::kOdometry, k - 1, k,
                                            run.keyframes[k - 1]->odom.inverse() * run.keyframes[k]->odom, Matrix6d::Identity()));
          for (const FramePose& f : run.odometry)
            if (f.keyframe_id == run.keyframes[k]->id) b.frames.push_back(f);
          store.put_results(session.id, b);
        }
        std::vector<EdgeRecord> loops;
        for (const auto& l : run.loops) loops.push_back(loop_edge(l));
        store.put_edges(session.id, loops);
      }
      (raw ? with_raw_bytes : results_bytes) = store_bytes(path);
    }
  }
  state.counters["keyframes"] = static_cast<double>(run.keyframes.size());
  state.counters["points_per_keyframe"] = static_cast<double>(kf_points) / static_cast<double>(run.keyframes.size());
  state.counters["db_MB_results"] = mb(static_cast<double>(results_bytes));
  state.counters["db_MB_with_raw"] = mb(static_cast<double>(with_raw_bytes));
  state.counters["raw_inbox_bytes_per_point"] =
      static_cast<double>(with_raw_bytes - results_bytes) / static_cast<double>(raw_points);
  state.counters["db_bytes_per_keyframe_point"] = static_cast<double>(results_bytes) / static_cast<double>(kf_points);
}
BENCHMARK(BM_DriveKitti64)->Name("drive/kitti64")->Unit(benchmark::kMillisecond)->Iterations(1);

// --- Region queries -------------------------------------------------------------------------------

struct QueryMap {
  fs::path path;
  std::string postgres;  // the same map on PostgreSQL, when there is one
  MapId map = 0;
  SessionId session = 0;
  double side = 0;  // the area is [0, side]²
  std::vector<Eigen::Isometry3d> poses;
};

const QueryMap& query_map(std::size_t n) {
  static std::map<std::size_t, QueryMap> maps;
  if (auto it = maps.find(n); it != maps.end()) return it->second;
  const Drive& d = sim_drive();
  QueryMap q;
  q.side = std::sqrt(static_cast<double>(n) * 1000.0);  // one keyframe per 1000 m² in both maps
  q.path = scratch("query_" + std::to_string(n) + ".db");
  const bool thin = n > 2000;
  std::vector<PointCloudConstPtr> clouds;
  for (const auto& k : d.keyframes) {
    if (!thin) {
      clouds.push_back(k.keyframe->cloud);
      continue;
    }
    auto c = std::make_shared<PointCloud>();
    for (std::size_t i = 0; i < k.keyframe->cloud->size(); i += 20) {
      c->points.push_back(k.keyframe->cloud->points[i]);
      c->intensity.push_back(k.keyframe->cloud->intensity[i]);
    }
    clouds.push_back(c);
  }
  q.poses = street_walk(n, q.side, 7);
  const auto& poses = q.poses;
  SqliteMapStore store(q.path);
  q.map = store.create_map("m", GeoPoint{45.478, 9.227, 130.0}).id;
  const auto session = store.create_session(q.map, SessionSpec{"walk", "", "", {}, {}});
  q.session = session.id;
  std::vector<KeyframeRecord> batch;
  for (std::size_t i = 0; i < n; ++i) {
    auto kf = std::make_shared<Keyframe>();
    kf->id = i;
    kf->scan_seq = 10 * i;
    kf->odom = poses[i];
    kf->cloud = clouds[i % clouds.size()];
    KeyframeRecord r;
    r.keyframe = kf;
    r.optimized = poses[i];
    batch.push_back(r);
    if (batch.size() == 500 || i + 1 == n) {
      store.put_keyframes(session.id, batch);
      batch.clear();
    }
  }
  if (!pg_scratch().base.empty()) {
    q.postgres = pg_scratch().location("query_" + std::to_string(n));
    PgMapStore pg(q.postgres);
    copy_store(store, pg);  // the same keyframes: one map, one session, the same ids
  }
  return maps[n] = q;
}

// Drops the store's file pages from the OS cache (only this file's; nothing else is touched).
void drop_file_cache(const fs::path& p) {
  for (const char* suffix : {"", "-wal"}) {
    const int fd = ::open((p.string() + suffix).c_str(), O_RDONLY);
    if (fd < 0) continue;
    ::fdatasync(fd);
    ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
    ::close(fd);
  }
}

// 100 m boxes around random places of the drive (so every query has an answer to read).
std::vector<BBox> query_boxes(const QueryMap& q, std::size_t count) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-30, 30);
  std::vector<BBox> boxes;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d c = q.poses[rng() % q.poses.size()].translation();
    const double x = c.x() + u(rng) - 50, y = c.y() + u(rng) - 50;
    boxes.push_back(BBox::xy(x, y, x + 100, y + 100));
  }
  return boxes;
}

// The same answer without the R*Tree: every keyframe of the map read and tested (what the index saves).
void BM_QueryFullScan(benchmark::State& state) {
  const QueryMap& q = query_map(10000);
  const auto boxes = query_boxes(q, 20);
  StoreOptions options;
  options.create_if_missing = false;
  const SqliteMapStore store(q.path, options);
  std::vector<double> ms;
  double hits = 0;
  for (auto _ : state)
    for (const BBox& box : boxes) {
      const auto t0 = std::chrono::steady_clock::now();
      for (const auto& k : store.list_keyframes(q.session)) hits += k.bounds.intersects(box);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
  state.counters["p50_ms"] = percentile(ms, 0.5);
  state.counters["keyframes_per_answer"] = hits / static_cast<double>(ms.size());
}

void query_benchmark(benchmark::State& state, std::size_t n, bool cold, bool points, bool postgres = false) {
  const QueryMap& q = query_map(n);
  if (postgres && q.postgres.empty()) {
    state.SkipWithError("ARTSLAM_BENCH_POSTGRES is not set (postgresql://…; tools/postgres/test_server.sh)");
    return;
  }
  const auto boxes = query_boxes(q, cold ? 60 : (points ? 60 : 300));
  std::vector<double> ms, cpu_ms, open_ms;
  double hits = 0, out_points = 0;
  StoreOptions options;
  options.create_if_missing = false;
  std::optional<SqliteMapStore> warm;
  std::unique_ptr<MapStore> pg;
  if (postgres) pg = std::make_unique<PgMapStore>(q.postgres, options);
  for (auto _ : state) {
    ms.clear();
    for (const BBox& box : boxes) {
      std::optional<SqliteMapStore> fresh;
      if (cold) {
        drop_file_cache(q.path);
        const auto t0 = std::chrono::steady_clock::now();
        fresh.emplace(q.path, options);
        open_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      } else if (!warm && !postgres) {
        warm.emplace(q.path, options);
      }
      const MapStore& store = postgres ? *pg : cold ? static_cast<const MapStore&>(*fresh) : *warm;
      const double c0 = process_cpu_ms();
      const auto t0 = std::chrono::steady_clock::now();
      if (points) {
        const auto r = store.points_in_box(q.map, box);
        hits += static_cast<double>(r.keyframes);
        out_points += static_cast<double>(r.cloud.size());
      } else {
        hits += static_cast<double>(store.keyframes_in_box(q.map, box).size());
      }
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      cpu_ms.push_back(process_cpu_ms() - c0);
    }
  }
  const double queries = static_cast<double>(ms.size() * state.iterations());
  state.counters["map_keyframes"] = static_cast<double>(n);
  state.counters["p50_ms"] = percentile(ms, 0.5);
  state.counters["p95_ms"] = percentile(ms, 0.95);
  state.counters["cpu_p50_ms"] = percentile(cpu_ms, 0.5);
  state.counters["keyframes_per_answer"] = hits / queries;
  if (points) state.counters["points_per_answer"] = out_points / queries;
  if (cold) state.counters["open_ms_p50"] = percentile(open_ms, 0.5);
}

void register_queries() {
  for (const std::size_t n : {1000, 10000})
    for (const bool cold : {false, true}) {
      const std::string name = "query/" + std::to_string(n / 1000) + "k/" + (cold ? "cold" : "warm");
      benchmark::RegisterBenchmark((name + "/keyframes").c_str(), [=](benchmark::State& s) { query_benchmark(s, n, cold, false); })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1);
      if (n == 1000)
        benchmark::RegisterBenchmark((name + "/points").c_str(), [=](benchmark::State& s) { query_benchmark(s, n, cold, true); })
            ->Unit(benchmark::kMillisecond)
            ->Iterations(1);
    }
  benchmark::RegisterBenchmark("query/10k/warm/keyframes_without_index", BM_QueryFullScan)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(1);
  for (const std::size_t n : {1000, 10000}) {
    const std::string name = "pg/query/" + std::to_string(n / 1000) + "k/warm";
    benchmark::RegisterBenchmark((name + "/keyframes").c_str(), [=](benchmark::State& s) { query_benchmark(s, n, false, false, true); })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
    if (n == 1000)
      benchmark::RegisterBenchmark((name + "/points").c_str(), [=](benchmark::State& s) { query_benchmark(s, n, false, true, true); })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1);
  }
}

// --- Ingest and leases on both engines -------------------------------------------------------------

std::unique_ptr<MapStore> engine_store(benchmark::State& state, bool postgres, const std::string& name) {
  if (!postgres) return std::make_unique<SqliteMapStore>(scratch(name + ".db"));
  if (pg_scratch().base.empty()) {
    state.SkipWithError("ARTSLAM_BENCH_POSTGRES is not set (postgresql://…; tools/postgres/test_server.sh)");
    return nullptr;
  }
  return std::make_unique<PgMapStore>(pg_scratch().location(name));
}

// KITTI-size scans (a HDL-64 sweep: 120 000 points with intensity) stored as uploads store them, by `uploads`
// threads at once (each its own session: parallel uploads), 60 scans each.
void ingest_benchmark(benchmark::State& state, bool postgres, int uploads) {
  const auto store = engine_store(state, postgres, "ingest_" + std::to_string(uploads));
  if (!store) return;
  const auto map = store->create_map("m").id;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> u(-80.f, 80.f), z(-3.f, 3.f), i01(0.f, 1.f);
  std::vector<PointCloudConstPtr> clouds;
  for (int c = 0; c < 8; ++c) {
    auto cloud = std::make_shared<PointCloud>();
    for (int i = 0; i < 120000; ++i) {
      cloud->points.emplace_back(u(rng), u(rng), z(rng));
      cloud->intensity.push_back(i01(rng));
    }
    clouds.push_back(cloud);
  }
  constexpr std::uint64_t kScans = 60;
  std::vector<double> ms;
  std::mutex ms_mutex;
  double seconds = 0;
  for (auto _ : state) {
    std::vector<SessionId> sessions;
    for (int t = 0; t < uploads; ++t)
      sessions.push_back(store->create_session(map, SessionSpec{"s" + std::to_string(t), "", "", {}, {}}).id);
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> threads;
    for (int t = 0; t < uploads; ++t)
      threads.emplace_back([&, t] {
        for (std::uint64_t seq = 0; seq < kScans; ++seq) {
          const auto s0 = std::chrono::steady_clock::now();
          store->put_scan(sessions[t], Scan{seq, 0.1 * static_cast<double>(seq), clouds[seq % clouds.size()]});
          const double took = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s0).count();
          std::lock_guard lock(ms_mutex);
          ms.push_back(took);
        }
      });
    for (auto& t : threads) t.join();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  state.counters["scans_per_s"] = static_cast<double>(ms.size()) / seconds;
  state.counters["MB_per_s"] = static_cast<double>(ms.size()) * 120000 * 16 / 1e6 / seconds;
  state.counters["p50_ms"] = percentile(ms, 0.5);
  state.counters["p95_ms"] = percentile(ms, 0.95);
}

void lease_benchmark(benchmark::State& state, bool postgres) {
  const auto store = engine_store(state, postgres, "lease");
  if (!store) return;
  const auto session = store->create_session(store->create_map("m").id, SessionSpec{"s", "", "", {}, {}});
  std::vector<double> ms;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!store->claim_session(session.id, "bench", 10)) state.SkipWithError("the lease was refused");
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  state.counters["p50_ms"] = percentile(ms, 0.5);
  state.counters["p95_ms"] = percentile(ms, 0.95);
}

void register_engines() {
  for (const bool pg : {false, true}) {
    const std::string engine = pg ? "postgres" : "sqlite";
    for (const int uploads : {1, 2, 4})
      benchmark::RegisterBenchmark(("ingest/" + engine + "/kitti_size_scans/uploads:" + std::to_string(uploads)).c_str(),
                                   [pg, uploads](benchmark::State& s) { ingest_benchmark(s, pg, uploads); })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1);
    benchmark::RegisterBenchmark(("lease/" + engine + "/renew").c_str(), [pg](benchmark::State& s) { lease_benchmark(s, pg); })
        ->Unit(benchmark::kMillisecond)
        ->MinTime(2.0)
        ->UseRealTime();
  }
}

void register_codecs() {
  benchmark::RegisterBenchmark("codec/sim_hdl64_keyframe", [](benchmark::State& s) { codec_benchmark(s, sim_keyframe_clouds()); })
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("codec/sim_hdl64_raw", [](benchmark::State& s) { codec_benchmark(s, {sim_drive().raw_sample}); })
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("decode/sim_hdl64_keyframe", [](benchmark::State& s) { decode_benchmark(s, sim_keyframe_clouds()); })
      ->Unit(benchmark::kMillisecond);
  for (const bool filtered : {false, true}) {
    const std::string name = std::string("codec/kitti_") + (filtered ? "filtered" : "raw");
    benchmark::RegisterBenchmark(name.c_str(), [filtered](benchmark::State& s) {
      const auto clouds = kitti_clouds(filtered);
      if (clouds.empty()) {
        s.SkipWithError("KITTI raw 0013 not found under ARTSLAM_DATA (default ../shared/data)");
        return;
      }
      codec_benchmark(s, clouds);
    })->Unit(benchmark::kMillisecond);
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_codecs();
  register_queries();
  register_engines();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
