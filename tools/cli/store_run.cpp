#include "tools/cli/store_run.hpp"

#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/config/config.hpp"
#include "core/io/trajectory_io.hpp"
#include "storage/map_optimizer.hpp"
#include "storage/open_map_store.hpp"
#include "storage/session_processor.hpp"
#include "tools/cli/graph_report.hpp"
#include "tools/cli/progress_bar.hpp"

namespace artslam::cli {

namespace fs = std::filesystem;
using namespace artslam::storage;

namespace {

std::string dataset_json(const Dataset& dataset) {
  nlohmann::json j = {{"path", fs::absolute(dataset.root).string()},
                      {"kind", std::string(to_string(dataset.kind))},
                      {"scans", dataset.size()},
                      {"gps_fixes", dataset.gps.size()},
                      {"imu_samples", dataset.imu.size()}};
  if (dataset.T_lidar_imu) {
    nlohmann::json T = nlohmann::json::array();
    for (int i = 0; i < 16; ++i) T.push_back(dataset.T_lidar_imu->matrix()(i / 4, i % 4));
    j["T_lidar_imu"] = T;
  }
  return j.dump();
}

// Trajectories and a short report, from what the store holds.
void write_store_outputs(const MapStore& store, SessionId session, const fs::path& out, double wall_s,
                         const SessionProcessor* processor = nullptr) {
  fs::create_directories(out);
  Trajectory map_frame;
  for (const auto& f : store.optimized_frame_poses(session)) map_frame.stamps.push_back(f.stamp), map_frame.poses.push_back(f.pose);
  write_kitti_trajectory(out / "poses_map_kitti.txt", map_frame);
  Trajectory relative = map_frame;
  make_relative_to_first(relative);
  write_kitti_trajectory(out / "poses_kitti.txt", relative);
  write_tum_trajectory(out / "poses_tum.txt", relative);
  const SessionInfo info = store.get_session(session);
  nlohmann::json report = {{"store", store.location()},
                           {"map", store.get_map(info.map_id).name},
                           {"session", info.name},
                           {"state", std::string(to_string(info.state))},
                           {"frames", info.frames},
                           {"keyframes", info.keyframes},
                           {"loops", info.loops},
                           {"gps_fixes", info.gps_fixes},
                           {"wall_s", wall_s},
                           {"scans_per_s", wall_s > 0 ? static_cast<double>(info.frames) / wall_s : 0.0}};
  // Issue 17: how the session is in the map frame, and its loops to earlier sessions of the map.
  report["cross_session_loops"] = info.cross_session_loops;
  if (const auto p = store.get_placement(session)) {
    nlohmann::json placement = {{"method", std::string(to_string(p->method))}};
    if (p->method == PlacementMethod::kLidar)
      placement.update({{"keyframe_id", *p->keyframe_id},
                        {"confirmed_keyframe_id", p->confirmed_keyframe_id.value_or(0)},
                        {"map_session_id", *p->map_session},
                        {"map_keyframe_id", *p->map_keyframe_id},
                        {"fitness", p->fitness.value_or(0)},
                        {"overlap", p->overlap.value_or(0)},
                        {"searches", p->searches.value_or(0)}});
    report["placement"] = placement;
  } else {
    report["placement"] = nullptr;
  }
  // The map-level optimisations this session's joining asked for, and its trajectory's version.
  report["trajectory_version"] = info.trajectory_version;
  nlohmann::json optimizations = nlohmann::json::array();
  for (const auto& o : store.map_optimizations(info.map_id))
    if (o.session == session)
      optimizations.push_back({{"id", o.id},
                               {"state", std::string(to_string(o.state))},
                               {"sessions", o.sessions},
                               {"free_keyframes", o.free_keyframes},
                               {"fixed_keyframes", o.fixed_keyframes},
                               {"edges", o.edges},
                               {"iterations", o.iterations},
                               {"links", o.links},
                               {"ms", o.ms},
                               {"max_shift_m", o.max_shift},
                               {"error", o.error}});
  report["map_optimizations"] = optimizations;
  if (processor) {  // this run processed the session: its graph's consistency, as artslam run reports it
    report["graph"] = graph_report(processor->chi2());
    const GpsUsage u = processor->gps_usage();
    report["gps"] = {{"keyframe_priors", u.priors},
                     {"imu_orientation_priors", u.imu_priors},
                     {"aligned_to_enu", u.aligned},
                     {"noise_scale_enu", {u.noise_scale.x(), u.noise_scale.y(), u.noise_scale.z()}},
                     {"bias_noise_scale_enu", {u.bias_noise_scale.x(), u.bias_noise_scale.y(), u.bias_noise_scale.z()}}};
  }
  std::ofstream(out / "report.json") << report.dump(2) << '\n';
}

}  // namespace

void run_into_store(const Dataset& dataset, const SlamConfig& config, const StoreRunOptions& options,
                    const fs::path& out) {
  const auto opened = open_map_store(options.store.string());
  MapStore& store = *opened;
  const std::string session_name =
      options.session.empty() ? fs::absolute(dataset.root).lexically_normal().filename().string() : options.session;
  const MapInfo map = store.find_map(options.map) ? *store.find_map(options.map) : store.create_map(options.map);
  std::optional<SessionInfo> session = store.find_session(map.id, session_name);
  if (!session) {
    SessionSpec spec;
    spec.name = session_name;
    spec.config = to_yaml(config);
    spec.dataset = dataset_json(dataset);
    spec.expected_scans = dataset.size();
    spec.localize = options.localize;
    session = store.create_session(map.id, spec);
  }
  const SessionId id = session->id;
  if (session->state == SessionState::kDone) {
    std::cout << "session '" << session_name << "' of map '" << map.name << "' is already done; writing its outputs "
              << "from " << options.store.string() << '\n';
    write_store_outputs(store, id, out, 0.0);
    return;
  }
  if (session->state == SessionState::kFailed)
    throw std::runtime_error("session '" + session_name + "' failed earlier: " + session->error);
  if (session->state == SessionState::kReceiving) {
    // The inbox keeps what an interrupted run already put there; only the missing scans are read again.
    const auto missing = store.missing_scans(id);
    ProgressBar upload("store", missing.count);
    std::size_t n = 0;
    for (const auto& range : missing.ranges)
      for (std::uint64_t seq = range.first; seq <= range.last && seq < dataset.size(); ++seq) {
        store.put_scan(id, dataset.load_scan(seq));
        upload.update(++n);
      }
    upload.finish();
    store.put_gps(id, dataset.gps);
    store.put_imu(id, dataset.imu);
    store.transition(id, SessionState::kProcessing);
  }
  const auto begin = std::chrono::steady_clock::now();
  SessionProcessor processor(store, id);
  const std::size_t already = processor.progress().scans_processed;
  if (already > 0) std::cout << "resuming session '" << session_name << "' after scan " << already - 1 << '\n';
  ProgressBar bar("run", dataset.size());
  while (processor.step(10) > 0) bar.update(processor.progress().scans_processed);
  bar.finish();
  if (!processor.ready_to_finish())
    throw std::runtime_error("session '" + session_name + "': scans are missing from the store");
  processor.finish(out);
  // Its joining refines the map: the earlier sessions around it are optimised with it (new trajectory versions).
  for (const auto& o : run_pending_map_optimizations(store, map.id)) {
    if (o.state == MapOptimizationState::kDone)
      std::cout << "run: map-level optimisation: " << o.sessions << " sessions, " << o.free_keyframes
                << " keyframes optimised (" << o.fixed_keyframes << " held), " << std::fixed << std::setprecision(1)
                << o.ms << " ms, largest move " << std::setprecision(3) << o.max_shift << " m\n";
    else
      std::cout << "run: map-level optimisation " << to_string(o.state) << ": " << o.error << '\n';
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  write_store_outputs(store, id, out, wall_s, &processor);
  const auto p = processor.progress();
  std::cout << "run: " << p.scans_processed << " scans, " << p.keyframes << " keyframes, " << p.loops << " loops, "
            << std::fixed << std::setprecision(2) << p.scans_per_s << " scans/s, session '" << session_name
            << "' done in " << options.store.string() << " -> " << out.string() << '\n';
  if (const auto placed = store.get_placement(id); placed && placed->method == PlacementMethod::kLidar)
    std::cout << "run: placed in map '" << map.name << "' at keyframe " << *placed->keyframe_id << " against session "
              << *placed->map_session << " keyframe " << *placed->map_keyframe_id << " (fitness "
              << std::setprecision(3) << placed->fitness.value_or(0) << " m²), " << p.cross_session_loops
              << " loops to earlier sessions\n";
  else if (!store.session_priors(id).empty() && !placed)
    std::cout << "run: not placed in map '" << map.name << "' (no confirmed match): the session keeps its own frame\n";
}

}  // namespace artslam::cli
