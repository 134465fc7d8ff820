#pragma once
#include <atomic>
#include <map>
#include <mutex>

#include "api/errors.hpp"
#include "api/service.hpp"
#include "api/validation.hpp"

// An in-memory MapService for the route tests: maps and sessions by name, scans by seq, and counters of
// what reached it (a refused request must not).

namespace artslam::test {

class FakeService : public api::MapService {
 public:
  std::atomic<int> writes{0};      // write calls that reached the service
  std::atomic<int> busy_left{0};   // put_scan answers 429 this many times first
  std::mutex mutex;
  std::map<std::string, api::MapView> maps;
  std::map<std::pair<std::string, std::string>, api::SessionStatus> sessions;
  std::map<std::pair<std::string, std::string>, std::map<std::uint64_t, api::ScanUpload>> scans;
  std::vector<GpsFix> gps;
  std::vector<ImuSample> imu;
  api::RegionQuery last_query;
  api::ExportRequest last_export;
  std::optional<std::string> last_loops_session;
  std::optional<std::uint64_t> last_trajectory_version;
  std::map<std::pair<std::string, std::string>, Trajectory> truths;

  api::MapView create_map(const api::CreateMapRequest& r) override {
    std::lock_guard lock(mutex);
    ++writes;
    if (maps.count(r.name)) throw api::conflict("map '" + r.name + "' exists");
    api::MapView m;
    m.id = static_cast<std::int64_t>(maps.size()) + 1;
    m.name = r.name;
    m.origin = r.origin;
    return maps[r.name] = m;
  }
  std::vector<api::MapView> list_maps() override {
    std::lock_guard lock(mutex);
    std::vector<api::MapView> out;
    for (const auto& [_, m] : maps) out.push_back(m);
    return out;
  }
  api::MapView get_map(const std::string& map) override {
    std::lock_guard lock(mutex);
    return find_map(map);
  }
  api::SessionStatus create_session(const std::string& map, const api::CreateSessionRequest& r) override {
    std::lock_guard lock(mutex);
    ++writes;
    const auto m = find_map(map);
    if (sessions.count({m.name, r.name})) throw api::conflict("session exists");
    api::SessionStatus s;
    s.id = static_cast<std::int64_t>(sessions.size()) + 1;
    s.map_id = m.id;
    s.map = m.name;
    s.name = r.name;
    s.state = "receiving";
    s.expected_scans = r.expected_scans;
    return sessions[{m.name, r.name}] = s;
  }
  std::vector<api::SessionStatus> list_sessions(const std::string& map) override {
    std::lock_guard lock(mutex);
    const auto m = find_map(map);
    std::vector<api::SessionStatus> out;
    for (const auto& [k, s] : sessions)
      if (k.first == m.name) out.push_back(s);
    return out;
  }
  api::SessionStatus get_session(const std::string& map, const std::string& session) override {
    std::lock_guard lock(mutex);
    return find_session(map, session);
  }
  void delete_map(const std::string& map) override {
    std::lock_guard lock(mutex);
    ++writes;
    const auto m = find_map(map);
    std::erase_if(sessions, [&](const auto& kv) { return kv.first.first == m.name; });
    maps.erase(m.name);
  }
  void delete_session(const std::string& map, const std::string& session) override {
    std::lock_guard lock(mutex);
    ++writes;
    const auto s = find_session(map, session);
    if (s.state == "processing") throw api::conflict("session '" + s.name + "' is being mapped");
    sessions.erase({s.map, s.name});
  }
  std::vector<std::string> last_reprocess_config;
  api::SessionStatus reprocess(const std::string& map, const std::string& session, const api::ReprocessRequest& r) override {
    std::lock_guard lock(mutex);
    ++writes;
    auto& s = find_session(map, session);
    if (s.state != "done" && s.state != "failed") throw api::conflict("session '" + s.name + "' is " + s.state);
    last_reprocess_config = r.config;
    s.state = "processing";
    return s;
  }
  api::PutScanResult put_scan(const std::string& map, const std::string& session, const api::ScanUpload& scan) override {
    std::lock_guard lock(mutex);
    if (busy_left > 0) {
      --busy_left;
      throw api::too_many_requests("inbox full", 1);
    }
    ++writes;
    auto& s = find_session(map, session);
    auto& list = scans[{s.map, s.name}];
    if (list.count(scan.seq)) return {false, scan.seq};
    list[scan.seq] = scan;
    ++s.scans_received;
    return {true, scan.seq};
  }
  api::ScanInventory scan_inventory(const std::string& map, const std::string& session,
                                    const api::InventoryPage& page) override {
    std::lock_guard lock(mutex);
    auto& s = find_session(map, session);
    api::ScanInventory inv;
    const auto& list = scans[{s.map, s.name}];
    inv.received = list.size();
    inv.expected = s.expected_scans;
    const std::uint64_t end = s.expected_scans ? *s.expected_scans : (list.empty() ? 0 : list.rbegin()->first + 1);
    for (std::uint64_t i = 0; i < end; ++i) {
      if (list.count(i)) continue;
      ++inv.missing_count;
      if (i < page.from) continue;
      if (!inv.missing.empty() && inv.missing.back().last + 1 == i) inv.missing.back().last = i;
      else if (inv.missing.size() < page.limit) inv.missing.push_back({i, i});
      else inv.more = true;
    }
    return inv;
  }
  std::size_t put_gps(const std::string& map, const std::string& session, const std::vector<GpsFix>& fixes) override {
    std::lock_guard lock(mutex);
    ++writes;
    find_session(map, session);
    gps.insert(gps.end(), fixes.begin(), fixes.end());
    return fixes.size();
  }
  std::size_t put_imu(const std::string& map, const std::string& session, const std::vector<ImuSample>& samples) override {
    std::lock_guard lock(mutex);
    ++writes;
    find_session(map, session);
    imu.insert(imu.end(), samples.begin(), samples.end());
    return samples.size();
  }
  api::SessionStatus finish(const std::string& map, const std::string& session, const api::FinishRequest&) override {
    std::lock_guard lock(mutex);
    ++writes;
    auto& s = find_session(map, session);
    s.state = "processing";
    return s;
  }
  api::Download trajectory(const std::string& map, const std::optional<std::string>& session,
                           api::TrajectoryFormat format, std::optional<std::uint64_t> version = {}) override {
    std::lock_guard lock(mutex);
    find_map(map);
    if (session) find_session(map, *session);
    last_trajectory_version = version;
    return {"text/plain", "trajectory." + std::string(api::to_string(format)), "1 0 0 0 0 1 0 0 0 0 1 0\n", {}, nullptr};
  }
  std::vector<api::KeyframeView> region_keyframes(const std::string& map, const api::RegionQuery& q) override {
    std::lock_guard lock(mutex);
    find_map(map);
    last_query = q;
    api::KeyframeView k;
    k.id = 3;
    k.points = 100;
    return {k};
  }
  api::RegionPoints region_points(const std::string& map, const api::RegionQuery& q) override {
    std::lock_guard lock(mutex);
    find_map(map);
    last_query = q;
    api::RegionPoints p;
    for (int i = 0; i < 5; ++i) {
      p.cloud.points.emplace_back(static_cast<float>(i), 2.f, 3.f);
      p.cloud.intensity.push_back(static_cast<float>(10 * i));
    }
    p.keyframes = 1;
    return p;
  }
  api::Download export_map(const std::string& map, const api::ExportRequest& r) override {
    std::lock_guard lock(mutex);
    find_map(map);
    last_export = r;
    return {"application/octet-stream", "map." + r.format, "bytes", {{"X-Test", "1"}}, nullptr};
  }
  std::vector<api::MapOptimizationView> map_optimizations(const std::string& map) override {
    std::lock_guard lock(mutex);
    find_map(map);
    api::MapOptimizationView o;
    o.id = 4;
    o.session_id = 2;
    o.session = "b";
    o.state = "done";
    o.sessions = 2;
    o.free_keyframes = 80;
    o.max_shift_m = 0.01;
    return {o};
  }
  std::vector<api::LoopView> loops(const std::string& map, const std::optional<std::string>& session) override {
    std::lock_guard lock(mutex);
    find_map(map);
    if (session) find_session(map, *session);
    last_loops_session = session;
    api::LoopView l;
    l.session_id = 1;
    l.from = 2;
    l.to = 9;
    l.from_scan = 20;
    l.to_scan = 90;
    l.from_position = {1, 2, 3};
    l.to_position = {4, 5, 6};
    api::LoopView unmeasured = l;
    unmeasured.fitness.reset();
    l.fitness = 0.25;
    return {l, unmeasured};
  }
  std::size_t put_ground_truth(const std::string& map, const std::string& session, const Trajectory& truth) override {
    std::lock_guard lock(mutex);
    ++writes;
    auto& s = find_session(map, session);
    truths[{s.map, s.name}] = truth;
    s.ground_truth = truth.size();
    return truth.size();
  }
  // A fixed report once the session has truth (404 before, as the server).
  api::AccuracyReport report(const std::string& map, const std::string& session) override {
    std::lock_guard lock(mutex);
    auto& s = find_session(map, session);
    if (!truths.count({s.map, s.name})) throw api::not_found("session " + s.name + " has no ground truth");
    api::AccuracyReport r;
    r.session_id = s.id;
    r.state = s.state;
    r.frames_compared = 3;
    r.evaluation = R"({"frames": 3, "ate": {"rmse": 0.5}})";
    r.plots = {"trajectory.svg"};
    r.distance_m = {0, 1, 2};
    r.ate_m = {0.1, 0.2, 0.3};
    r.estimate_xy = {{0, 0}, {1, 0}, {2, 0}};
    r.truth_xy = {{0, 0}, {1, 0.5}, {2, 1}};
    return r;
  }
  std::string last_plot;
  api::Download report_plot(const std::string& map, const std::string& session, const std::string& plot) override {
    std::lock_guard lock(mutex);
    find_session(map, session);
    last_plot = plot;
    return {"image/svg+xml", "", "<svg/>", {}, nullptr};
  }
  api::Health health() override { return {}; }
  std::string metrics() override { return "artslam_fake_up 1\n"; }

 private:
  api::MapView& find_map(const std::string& ref) {
    for (auto& [_, m] : maps)
      if (m.name == ref || std::to_string(m.id) == ref) return m;
    throw api::not_found("no map '" + ref + "'");
  }
  api::SessionStatus& find_session(const std::string& map, const std::string& ref) {
    const auto& m = find_map(map);
    for (auto& [k, s] : sessions)
      if (k.first == m.name && (s.name == ref || std::to_string(s.id) == ref)) return s;
    throw api::not_found("no session '" + ref + "' in map '" + m.name + "'");
  }
};

}  // namespace artslam::test
