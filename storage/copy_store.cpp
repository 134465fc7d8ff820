#include "storage/copy_store.hpp"

#include <algorithm>
#include <map>

namespace artslam::storage {

namespace {

constexpr std::size_t kBatch = 64;  // keyframes or scans a transaction carries: bounded memory, few commits

// `ids`: source session id → its copy's, for the sessions copied so far (a session's priors among them).
void copy_session(const MapStore& from, MapStore& to, const SessionInfo& s, MapId map, std::map<SessionId, SessionId>& ids,
                  CopyReport& report) {
  SessionSpec spec;
  spec.name = s.name;
  spec.config = s.config;
  spec.dataset = s.dataset;
  spec.keep_raw = s.keep_raw;
  spec.expected_scans = s.expected_scans;
  spec.localize = s.localize;
  const SessionId id = to.create_session(map, spec).id;
  ids[s.id] = id;
  const auto mapped = [&](SessionId source) {
    const auto it = ids.find(source);
    if (it == ids.end())
      throw StoreError("session '" + s.name + "' refers to session " + std::to_string(source) + ", not copied yet",
                       StoreErrc::kInvalid);
    return it->second;
  };

  // The inbox: every seq up to the highest one the source has seen (gaps are what the upload never sent).
  const MissingScans missing = from.missing_scans(s.id);
  if (missing.highest_received)
    for (std::uint64_t seq = 0; seq <= *missing.highest_received; ++seq)
      if (const auto scan = from.get_scan(s.id, seq)) report.scans += to.put_scan(id, *scan);
  const auto gps = from.get_gps(s.id);
  report.gps_fixes += to.put_gps(id, gps);
  const auto imu = from.get_imu(s.id);
  report.imu_samples += to.put_imu(id, imu);
  const Trajectory truth = from.get_ground_truth(s.id);
  if (!truth.poses.empty()) to.put_ground_truth(id, truth);
  report.truth_poses += truth.poses.size();

  // Results: keyframes in batches, then edges (their endpoints exist by then), frames and the front-end state.
  const auto keyframes = from.load_keyframes(s.id);
  for (std::size_t i = 0; i < keyframes.size(); i += kBatch) {
    ResultBatch batch;
    batch.keyframes.assign(keyframes.begin() + static_cast<std::ptrdiff_t>(i),
                           keyframes.begin() + static_cast<std::ptrdiff_t>(std::min(i + kBatch, keyframes.size())));
    to.put_results(id, batch);
  }
  report.keyframes += keyframes.size();
  ResultBatch rest;
  rest.edges = from.get_edges(s.id);
  rest.frames = from.get_frame_poses(s.id);
  rest.frontend = from.load_frontend_state(s.id);
  if (const auto priors = from.session_priors(s.id); !priors.empty()) {
    rest.priors.emplace();
    for (const SessionId p : priors) rest.priors->push_back(mapped(p));
  }
  rest.cross_edges = from.get_cross_edges(s.id);
  for (auto& e : rest.cross_edges) e.map_session = mapped(e.map_session);
  rest.placement = from.get_placement(s.id);
  if (rest.placement && rest.placement->map_session) rest.placement->map_session = mapped(*rest.placement->map_session);
  to.put_results(id, rest);
  report.edges += rest.edges.size();
  report.cross_session_edges += rest.cross_edges.size();
  report.placements += rest.placement.has_value();
  report.frames += rest.frames.size();

  // Its state last (done drops the inbox unless kept, as the source did), then the store's own bookkeeping.
  switch (s.state) {
    case SessionState::kReceiving: break;
    case SessionState::kProcessing: to.transition(id, SessionState::kProcessing); break;
    case SessionState::kDone:
      to.transition(id, SessionState::kProcessing);
      to.transition(id, SessionState::kDone);
      break;
    case SessionState::kFailed: to.transition(id, SessionState::kFailed, s.error); break;
  }
  to.restore_session_bookkeeping(id, s.scans_received, s.created_at, s.updated_at);
}

// The map's history of map-level optimisations and the earlier versions of its trajectories, its session ids the
// copy's (going to done asked the copy for optimisations the source ran long ago: the history replaces them).
void copy_history(const MapStore& from, MapId source_map, MapStore& to, MapId map,
                  const std::map<SessionId, SessionId>& ids, CopyReport& report) {
  MapHistory h = from.map_history(source_map);
  for (auto& o : h.optimizations) {
    o.session = ids.at(o.session);
    report.pending_map_optimizations += o.state == MapOptimizationState::kPending;
  }
  for (auto& s : h.sessions) {
    s.session = ids.at(s.session);
    report.trajectory_versions += s.versions.size();
  }
  to.restore_map_history(map, h);
}

}  // namespace

CopyReport copy_store(const MapStore& from, MapStore& to, const std::function<void(const std::string&)>& progress) {
  CopyReport report;
  const auto maps = from.list_maps();
  for (const MapInfo& m : maps)
    if (to.find_map(m.name))
      throw StoreError("store '" + to.location() + "' has a map named '" + m.name + "' already: nothing copied",
                       StoreErrc::kConflict);
  for (const MapInfo& m : maps) {
    const MapId map = to.create_map(m.name, m.origin).id;
    ++report.maps;
    // A session after the sessions it refers to (its priors, done before it started: no cycle).
    std::vector<SessionInfo> left = from.list_sessions(m.id);
    std::map<SessionId, SessionId> ids;
    while (!left.empty()) {
      const auto ready = std::find_if(left.begin(), left.end(), [&](const SessionInfo& s) {
        for (const SessionId p : from.session_priors(s.id))
          if (!ids.count(p)) return false;
        for (const auto& e : from.get_cross_edges(s.id))
          if (!ids.count(e.map_session)) return false;
        return true;
      });
      if (ready == left.end())
        throw StoreError("map '" + m.name + "': sessions refer to each other as priors", StoreErrc::kBadFile);
      if (progress) progress("map '" + m.name + "', session '" + ready->name + "'");
      copy_session(from, to, *ready, map, ids, report);
      ++report.sessions;
      left.erase(ready);
    }
    copy_history(from, m.id, to, map, ids, report);
  }
  return report;
}

}  // namespace artslam::storage
