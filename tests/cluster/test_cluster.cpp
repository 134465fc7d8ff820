#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <map>
#include <thread>

#include "server/child_process.hpp"
#include "core/temp_dir.hpp"
#include "storage/sqlite_map_store.hpp"
#include "storage/store_helpers.hpp"
// After Eigen: httplib's <resolv.h> defines a `_res` macro that breaks Eigen.
#include <httplib.h>
#include <nlohmann/json.hpp>

// Several artslam-server processes on one PostgreSQL store (issue 16): three processes, six drives uploaded at
// once across them, one process kill -9'd while it maps, a fourth started. Every session is mapped, no scan is
// lost, no session is ever held by two processes at once (the store's lease log), the dead process's sessions
// are taken over within the lease and 5 s, and each trajectory is within 1 mm of the same drive mapped by one
// server on SQLite.

using namespace artslam;
using artslam::test::ChildProcess;
using artslam::test::TempDir;
using namespace std::chrono_literals;

namespace {

const std::string kToken = "cluster-test-token";
constexpr int kDrives = 6, kFrames = 40, kLeaseS = 5;

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

struct Cluster {
  TempDir dir;

  std::unique_ptr<ChildProcess> server(const std::string& name, const std::string& store, std::string& url) {
    auto p = std::make_unique<ChildProcess>(
        ARTSLAM_SERVER,
        std::vector<std::string>{"--port", "0", "--store", store, "--instance", name, "--products-dir",
                                 (dir / ("products-" + name)).string(), "-c", (dir / "cluster.yaml").string(),
                                 "--log-level", "info"},
        dir / (name + ".out"), dir / (name + ".err"), std::vector<std::string>{"ARTSLAM_TOKEN=" + kToken});
    url = p->wait_for_line("listening on ", 60s);
    return p;
  }

  std::unique_ptr<ChildProcess> upload(int drive, const std::string& url, const std::string& tag) {
    const std::string name = "upload-" + tag + "-" + std::to_string(drive);
    return std::make_unique<ChildProcess>(
        ARTSLAM_CLI,
        std::vector<std::string>{"upload", (dir / ("drive-" + std::to_string(drive))).string(), "--server", url,
                                 "--map", "m" + std::to_string(drive), "--session", "d" + std::to_string(drive),
                                 "--no-truth"},
        dir / (name + ".out"), dir / (name + ".err"), std::vector<std::string>{"ARTSLAM_TOKEN=" + kToken});
  }
};

// Every drive's session (one map each: each simulated town has its own geodetic origin).
std::vector<storage::SessionInfo> sessions(const storage::MapStore& store) {
  std::vector<storage::SessionInfo> out;
  for (const auto& m : store.list_maps())
    for (const auto& s : store.list_sessions(m.id)) out.push_back(s);
  return out;
}

// Every session done (false at once if one failed), within `timeout`.
bool all_done(storage::MapStore& store, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout * ChildProcess::kSlowdown;
  while (std::chrono::steady_clock::now() < end) {
    const auto all = sessions(store);
    std::size_t done = 0;
    for (const auto& s : all) {
      if (s.state == storage::SessionState::kFailed) return false;
      done += s.state == storage::SessionState::kDone;
    }
    if (all.size() == kDrives && done == kDrives) return true;
    std::this_thread::sleep_for(200ms);
  }
  return false;
}

std::map<std::string, std::vector<FramePose>> trajectories(storage::MapStore& store) {
  std::map<std::string, std::vector<FramePose>> out;
  for (const auto& s : sessions(store)) out[s.name] = store.optimized_frame_poses(s.id);
  return out;
}

}  // namespace

TEST(ServerCluster, ThreeProcessesSixDrivesOneKilledEverySessionMappedOnceAsAlone) {
  Cluster c;
  {
    std::ofstream(c.dir / "cluster.yaml") << "workers:\n  threads: 1\n  lease_s: " << kLeaseS << "\n  poll_ms: 250\n";
  }
  std::vector<std::unique_ptr<ChildProcess>> sims;
  for (int d = 0; d < kDrives; ++d)
    sims.push_back(std::make_unique<ChildProcess>(
        ARTSLAM_CLI,
        std::vector<std::string>{"sim", "--scenario", d % 2 ? "hills" : "loop", "--frames", std::to_string(kFrames),
                                 "--seed", std::to_string(d + 1), "-o", (c.dir / ("drive-" + std::to_string(d))).string()},
        c.dir / ("sim" + std::to_string(d) + ".out"), c.dir / ("sim" + std::to_string(d) + ".err")));
  for (auto& s : sims) ASSERT_EQ(s->wait(180s), 0) << s->err();

  // The same drives mapped by one server on SQLite: the reference.
  std::map<std::string, std::vector<FramePose>> alone;
  {
    std::string url;
    auto single = c.server("alone", (c.dir / "alone.db").string(), url);
    ASSERT_FALSE(url.empty()) << single->err();
    std::vector<std::unique_ptr<ChildProcess>> uploads;
    for (int d = 0; d < kDrives; ++d) uploads.push_back(c.upload(d, url, "alone"));
    for (auto& u : uploads) ASSERT_EQ(u->wait(300s), 0) << u->err() << single->err();
    storage::SqliteMapStore store(c.dir / "alone.db");
    ASSERT_TRUE(all_done(store, 600s)) << single->err();
    alone = trajectories(store);
    single->signal(SIGTERM);
    ASSERT_EQ(single->wait(60s), 0);
  }

  artslam::test::StoreLocation pg(artslam::test::Engine::kPostgres);
  std::vector<std::unique_ptr<ChildProcess>> servers;
  std::vector<std::string> urls(3);
  for (int i = 0; i < 3; ++i) {
    servers.push_back(c.server("s" + std::to_string(i), pg.location(), urls[i]));
    ASSERT_FALSE(urls[i].empty()) << servers.back()->err();
  }
  std::vector<std::unique_ptr<ChildProcess>> uploads;
  for (int d = 0; d < kDrives; ++d) uploads.push_back(c.upload(d, urls[d % 3], "pg"));
  for (auto& u : uploads) ASSERT_EQ(u->wait(300s), 0) << u->err();  // every scan acknowledged

  // Kill the process holding the most unfinished sessions, while it maps them.
  auto store = pg.open();
  std::map<std::string, int> held;
  for (const auto& s : sessions(*store))
    if (s.state != storage::SessionState::kDone)
      if (const auto lease = store->session_lease(s.id)) ++held[lease->owner];
  ASSERT_FALSE(held.empty()) << "every session was mapped before the kill: make the drives longer";
  std::string victim = held.begin()->first;
  for (const auto& [owner, n] : held)
    if (n > held[victim]) victim = owner;
  const int index = victim[1] - '0';
  servers[index]->signal(SIGKILL);
  const double killed_at = unix_now();
  ASSERT_EQ(servers[index]->wait(10s), -SIGKILL);
  std::string url4;
  servers.push_back(c.server("s3", pg.location(), url4));
  ASSERT_FALSE(url4.empty()) << servers.back()->err();

  ASSERT_TRUE(all_done(*store, 600s)) << servers.back()->err();
  // Every live process answers every session's status the same, whichever mapped it.
  for (const auto& url : {urls[(index + 1) % 3], urls[(index + 2) % 3], url4})
    for (int d = 0; d < kDrives; ++d) {
      httplib::Client http(url);
      http.set_default_headers({{"Authorization", "Bearer " + kToken}});
      const auto r = http.Get("/v1/maps/m" + std::to_string(d) + "/sessions/d" + std::to_string(d));
      ASSERT_TRUE(r && r->status == 200) << url;
      const auto j = nlohmann::json::parse(r->body);
      EXPECT_EQ(j["state"], "done") << url << " d" << d;
      EXPECT_EQ(j["scans_processed"], kFrames) << url << " d" << d;
    }
  for (const auto& s : sessions(*store)) {
    EXPECT_EQ(s.scans_received, static_cast<std::uint64_t>(kFrames)) << s.name;
    EXPECT_EQ(s.frames, static_cast<std::uint64_t>(kFrames)) << s.name << ": every scan mapped";
  }

  // The lease log: a session changes hands only once its lease was released or had run out, and the dead
  // process's sessions were taken over within the lease and 5 s of its death.
  std::size_t taken_over = 0;
  for (const auto& s : sessions(*store)) {
    std::string holder;
    for (const auto& e : store->lease_log(s.id)) {
      if (e.event == "release") {
        EXPECT_EQ(e.owner, holder) << s.name;
        holder.clear();
        continue;
      }
      if (!holder.empty() && holder != e.owner) {
        EXPECT_EQ(e.previous_owner, holder) << s.name;
        EXPECT_LE(e.previous_expires_at, e.at) << s.name << ": " << e.owner << " claimed it while " << holder
                                               << "'s lease ran";
      }
      if (e.previous_owner == victim && e.owner != victim) {
        ++taken_over;
        EXPECT_LE(e.at - killed_at, kLeaseS + 5.0) << s.name << " taken over " << e.at - killed_at << " s after the kill";
        std::cout << "[ takeover ] " << s.name << " by " << e.owner << " " << e.at - killed_at << " s after the kill\n";
      }
      holder = e.owner;
    }
  }
  EXPECT_GE(taken_over, 1u);

  // Each trajectory as the drive mapped alone on SQLite.
  const auto shared = trajectories(*store);
  ASSERT_EQ(shared.size(), alone.size());
  for (const auto& [name, poses] : shared) {
    const auto& ref = alone.at(name);
    ASSERT_EQ(poses.size(), ref.size()) << name;
    double worst = 0;
    for (std::size_t i = 0; i < poses.size(); ++i)
      worst = std::max(worst, (poses[i].pose.translation() - ref[i].pose.translation()).norm());
    EXPECT_LE(worst, 1e-3) << name << ": " << worst << " m from the drive mapped alone";
  }
  for (auto& s : servers)
    if (!s->wait(0ms)) s->signal(SIGTERM);
  for (auto& s : servers) s->wait(60s);

  // The shared store moved to a SQLite file with the command-line tool: the same trajectories.
  ChildProcess copy(ARTSLAM_CLI, {"copy-store", pg.location(), (c.dir / "copy.db").string()}, c.dir / "copy.out",
                    c.dir / "copy.err");
  ASSERT_EQ(copy.wait(120s), 0) << copy.err();
  EXPECT_NE(copy.out().find("copied 6 maps, 6 sessions"), std::string::npos) << copy.out();
  storage::SqliteMapStore copied(c.dir / "copy.db");
  const auto moved = trajectories(copied);
  ASSERT_EQ(moved.size(), shared.size());
  for (const auto& [name, poses] : shared)
    for (std::size_t i = 0; i < poses.size(); ++i)
      ASSERT_LE((moved.at(name)[i].pose.translation() - poses[i].pose.translation()).norm(), 1e-9) << name;
}
