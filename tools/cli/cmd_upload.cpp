#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "api/client.hpp"
#include "api/errors.hpp"
#include "api/json_codec.hpp"
#include "api/scan_codec.hpp"
#include "core/io/dataset.hpp"
#include "core/io/io_error.hpp"
#include "core/io/text_parse.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/dataset_options.hpp"
#include "tools/cli/progress_bar.hpp"
#include "tools/cli/server_options.hpp"
#include "tools/cli/session_wait.hpp"

// artslam upload DATASET --server URL --map M [--session S] [--token T] [--wait]: streams a drive to
// artslam-server (scans in order, GPS, IMU), resumes what an earlier attempt left (the server says which
// seqs it lacks), sends the drive's ground truth when it has one (unless --no-truth), finishes the session
// and optionally waits for its map (issue 7).

namespace artslam::cli {

namespace {

namespace fs = std::filesystem;

struct UploadOptions {
  ServerOptions server;
  std::string dataset, map, session;
  std::vector<std::string> configs;
  bool wait = false, json = false, no_truth = false, keep_raw = false, localize = false;
  DriveOptions drive;
  int parallel = 2;
  std::optional<std::uint64_t> limit;
  std::string scan_format = "auto";  // auto | compact | raw
  double quantum = 0.001;            // m, for compact scans
};

std::string text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the config overlay");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A session name from the drive's folder: what the server accepts ([A-Za-z0-9._-], not all digits).
std::string session_name_for(const Dataset& d) {
  std::string name = d.root.filename().string();
  if (name.empty()) name = d.root.parent_path().filename().string();
  for (auto& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') c = '_';
  while (!name.empty() && !std::isalnum(static_cast<unsigned char>(name[0]))) name.erase(0, 1);
  if (name.empty() || std::all_of(name.begin(), name.end(), ::isdigit)) name = "drive-" + name;
  return name.substr(0, 64);
}

// The GPS fixes and IMU samples an upload of the first `frames` scans sends: those up to its last scan.
template <class T>
std::vector<T> up_to_last_scan(const std::vector<T>& samples, const Dataset& d, std::size_t frames) {
  std::vector<T> out;
  for (const auto& s : samples)
    if (s.stamp <= d.stamps[frames - 1]) out.push_back(s);
  return out;
}

// What the server keeps about the drive; T_lidar_imu places GPS at the right lever arm. The GPS and IMU counts
// are what this upload sends: the server's pipeline stops waiting for more once it has them.
std::string dataset_json(const Dataset& d, std::size_t frames) {
  nlohmann::json j = {{"kind", std::string(to_string(d.kind))},
                      {"name", d.root.filename().string()},
                      {"frames", frames},
                      {"duration_s", d.duration()},
                      {"gps_fixes", up_to_last_scan(d.gps, d, frames).size()},
                      {"imu_samples", up_to_last_scan(d.imu, d, frames).size()}};
  if (d.T_lidar_imu) j["T_lidar_imu"] = api::pose_to_json(*d.T_lidar_imu);
  return j.dump();
}

// Scan seq as the server takes it: compact (api/scan_codec.hpp: ~22 % of a .bin, per-point time kept) when
// `compact`; else a file the server reads (KITTI .bin, PCD) goes as it is, and any other scan (a bag's message,
// a PLY file) is read through the dataset and sent as KITTI .bin (x, y, z, intensity).
std::pair<std::string, api::CloudFormat> scan_body(const Dataset& d, std::uint64_t seq, const api::CompactScanOptions* compact) {
  if (compact) return {api::encode_compact_scan(*d.load_scan(seq).cloud, *compact), api::CloudFormat::kCompact};
  if (const auto file = d.scans->file(seq)) {
    std::string ext = file->extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext == ".bin") return {read_bytes(*file), api::CloudFormat::kKittiBin};
    if (ext == ".pcd") return {read_bytes(*file), api::CloudFormat::kPcd};
  }
  return {kitti_bin_bytes(*d.load_scan(seq).cloud), api::CloudFormat::kKittiBin};
}

// The seqs still to send: what the server lacks up to its count, and everything past what it has seen.
std::vector<std::uint64_t> to_send(const api::ScanInventory& inv, std::uint64_t frames) {
  std::set<std::uint64_t> seqs;
  for (const auto& r : inv.missing)
    for (std::uint64_t s = r.first; s <= r.last && s < frames; ++s) seqs.insert(s);
  const std::uint64_t seen = inv.expected ? *inv.expected : inv.received + inv.missing_count;
  for (std::uint64_t s = seen; s < frames; ++s) seqs.insert(s);
  return {seqs.begin(), seqs.end()};
}

template <class T>
void send_in_batches(const std::vector<T>& items, std::size_t batch,
                     const std::function<std::size_t(const std::vector<T>&)>& send) {
  for (std::size_t i = 0; i < items.size(); i += batch) {
    const std::vector<T> part(items.begin() + static_cast<std::ptrdiff_t>(i),
                              items.begin() + static_cast<std::ptrdiff_t>(std::min(items.size(), i + batch)));
    send(part);
  }
}

struct Sent {
  std::atomic<std::uint64_t> stored{0}, repeated{0}, bytes{0};
};

// Scans in seq order over `parallel` connections (each worker takes the next seq), so the server sees
// them nearly in order and can map as they arrive. Stops at the first error that is not worth a retry.
void send_scans(const UploadOptions& o, const Dataset& d, const std::string& map, const std::string& session,
                const std::vector<std::uint64_t>& seqs, const api::CompactScanOptions* compact, Sent& sent) {
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex mutex;
  std::string first_error;
  ProgressBar bar("upload", seqs.size());
  const auto worker = [&] {
    try {
      api::ApiClient client(client_options(o.server));
      for (std::size_t i = next++; i < seqs.size(); i = next++) {
        {
          std::lock_guard lock(mutex);
          if (!first_error.empty()) return;
        }
        const std::uint64_t seq = seqs[i];
        const auto [body, format] = scan_body(d, seq, compact);
        const auto r = client.put_scan(map, session, seq, d.stamps[seq], body, format);
        (r.stored ? sent.stored : sent.repeated)++;
        sent.bytes += body.size();
        std::lock_guard lock(mutex);
        bar.update(++done);
      }
    } catch (const std::exception& e) {
      std::lock_guard lock(mutex);
      if (first_error.empty()) first_error = e.what();
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::max(1, o.parallel); ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  bar.finish();
  if (!first_error.empty()) throw std::runtime_error("upload stopped: " + first_error);
}

int run_upload(const UploadOptions& o) {
  const Dataset d = open_drive(o.dataset, o.drive);
  for (const auto& w : d.warnings) std::cerr << "warning: " << w << '\n';
  const std::uint64_t frames = o.limit ? std::min<std::uint64_t>(*o.limit, d.size()) : d.size();
  if (frames == 0) throw std::runtime_error(o.dataset + ": the drive has no scans");
  api::ApiClient client(client_options(o.server));
  // Compact scans when the server reads them (an older one lists no scan types) or when asked.
  const auto& types = o.scan_format == "auto" ? client.health().scan_types : std::vector<std::string>{};
  const bool compact = o.scan_format == "compact" ||
                       (o.scan_format == "auto" && std::find(types.begin(), types.end(), api::kCompactScanType) != types.end());
  api::CompactScanOptions compact_options;
  compact_options.quantum = o.quantum;

  const auto map = client.ensure_map(o.map);
  api::CreateSessionRequest request;
  request.name = o.session.empty() ? session_name_for(d) : o.session;
  for (const auto& c : o.configs) request.config.push_back(text_file(c));
  request.dataset = dataset_json(d, frames);
  request.expected_scans = frames;
  if (o.keep_raw) request.keep_raw = true;
  if (o.localize) request.mode = "localize";
  auto session = client.ensure_session(map.name, request);
  const std::string ref = std::to_string(session.id);
  std::cerr << "map '" << map.name << "' (id " << map.id << "), session '" << session.name << "' (id " << session.id
            << "), " << session.state << '\n';

  // The drive's ground truth (LiDAR frame, frame 0 = identity), so the server can report the accuracy.
  // Sent whatever the session's state: a PUT replaces it, so a resumed upload sends it again harmlessly.
  if (d.ground_truth && !o.no_truth) {
    try {
      Trajectory truth = d.load_ground_truth();
      truth.poses.resize(std::min<std::size_t>(truth.poses.size(), frames));
      truth.stamps.clear();
      const std::size_t stored = client.put_ground_truth(map.name, ref, truth);
      std::cerr << "ground truth: " << stored << " poses sent (" << d.ground_truth->kind << ")\n";
    } catch (const IoError& e) {
      std::cerr << "warning: ground truth not sent: " << e.what() << '\n';  // the drive still maps
    }
  }

  const auto start = std::chrono::steady_clock::now();
  Sent sent;
  if (session.state == "receiving") {
    // GPS and IMU first (idempotent per stamp), so the pipeline has them when the scans come.
    const std::vector<GpsFix> gps = up_to_last_scan(d.gps, d, frames);
    const std::vector<ImuSample> imu = up_to_last_scan(d.imu, d, frames);
    send_in_batches<GpsFix>(gps, 2000, [&](const auto& part) { return client.put_gps(map.name, ref, part); });
    send_in_batches<ImuSample>(imu, 2000, [&](const auto& part) { return client.put_imu(map.name, ref, part); });

    const auto inventory = client.scan_inventory(map.name, ref);
    const auto seqs = to_send(inventory, frames);
    if (seqs.size() < frames)
      std::cerr << "resuming: the server has " << frames - seqs.size() << " of " << frames << " scans\n";
    send_scans(o, d, map.name, ref, seqs, compact ? &compact_options : nullptr, sent);
    session = client.finish(map.name, ref, api::FinishRequest{frames});
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double mb = static_cast<double>(sent.bytes) / 1e6;
  std::cerr << std::fixed << std::setprecision(1) << "uploaded " << sent.stored << " scans (" << sent.repeated
            << " already stored), " << (compact ? "compact" : "raw") << ", " << mb << " MB in " << seconds << " s: "
            << (seconds > 0 ? static_cast<double>(sent.stored + sent.repeated) / seconds : 0.0) << " scans/s, "
            << (seconds > 0 ? mb / seconds : 0.0) << " MB/s\n"
            << std::defaultfloat;
  if (o.wait) session = wait_for_session(client, map.name, ref);
  print_session(session, o.json);
  if (session.state == "failed") return 1;
  return 0;
}

}  // namespace

void add_upload_command(CLI::App& app) {
  auto o = std::make_shared<UploadOptions>();
  auto* cmd = app.add_subcommand("upload", "Stream a recorded drive to artslam-server, resuming what it already has");
  cmd->add_option("dataset", o->dataset, "Drive: a folder (KITTI raw or odometry, PCD files), a ROS 1 .bag or a ROS 2 bag (see artslam info)")->required();
  add_drive_options(*cmd, o->drive);
  add_server_options(*cmd, o->server);
  cmd->add_option("--map", o->map, "Map name (created if missing)")->required();
  cmd->add_option("--session", o->session, "Session name (created if missing; default: the drive's folder name)");
  cmd->add_option("-c,--config", o->configs, "SLAM config overlays for this session, applied in order");
  cmd->add_flag("--wait", o->wait, "Wait until the session's map is built; non-zero exit if processing failed");
  cmd->add_flag("--json", o->json, "Print the final status as JSON");
  cmd->add_option("--parallel", o->parallel, "Concurrent uploads")->check(CLI::Range(1, 16))->capture_default_str();
  cmd->add_option("--frames", o->limit, "Upload only the first N scans");
  cmd->add_flag("--keep-raw", o->keep_raw, "Keep the raw scans once done, so the session can be reprocessed");
  cmd->add_flag("--localize", o->localize,
                "Localisation only: place the drive in the map and return its trajectory there, changing nothing of the map");
  cmd->add_option("--scan-format", o->scan_format,
                  "auto (compact when the server reads it), compact (1 mm, zstd; ~22 % of a .bin) or raw (files as they are)")
      ->check(CLI::IsMember({"auto", "compact", "raw"}))
      ->capture_default_str();
  cmd->add_option("--quantum", o->quantum, "Compact scans: coordinate grid, m")->check(CLI::Range(1e-6, 0.1))->capture_default_str();
  cmd->add_flag("--no-truth", o->no_truth, "Do not send the drive's ground truth (sent by default when it has one)");
  cmd->callback([o] {
    const int code = run_upload(*o);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace artslam::cli
