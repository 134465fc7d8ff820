#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "child_process.hpp"
#include "raw_http.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/trajectory_io.hpp"
#include "core/temp_dir.hpp"
#include "storage/sqlite_map_store.hpp"
// After Eigen: httplib's <resolv.h> defines a `_res` macro that breaks Eigen.
#include <httplib.h>

// The real programs: a throwaway artslam-server on 127.0.0.1 (port 0), a simulated drive uploaded with
// `artslam upload` (with its ground truth), then status, the accuracy report, trajectory, a region query
// and an export; SIGTERM and a restart that
// resumes the unfinished session; an upload killed half-way and resumed without resending.

using namespace artslam;
using artslam::test::ChildProcess;
using artslam::test::TempDir;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

namespace {

const std::string kToken = "process-test-token";
constexpr int kFrames = 60;

class ServerProcess : public ::testing::Test {
 protected:
  // One simulated drive for the suite: a 60-frame loop through the town, KITTI raw with OXTS GPS.
  static void SetUpTestSuite() {
    drive_dir_ = new TempDir();
    ChildProcess sim(ARTSLAM_CLI, {"sim", "--scenario", "loop", "--frames", std::to_string(kFrames), "-o",
                                   (drive_dir_->path() / "drive").string()},
                     drive_dir_->path() / "sim.out", drive_dir_->path() / "sim.err");
    ASSERT_EQ(sim.wait(120s), 0) << sim.err();
  }
  static void TearDownTestSuite() {
    delete drive_dir_;
    drive_dir_ = nullptr;
  }
  static std::string drive() { return (drive_dir_->path() / "drive").string(); }

  // Starts artslam-server on a free port; returns its URL ("" if it did not come up).
  std::unique_ptr<ChildProcess> start_server(const std::string& name, std::string& url) {
    auto server = std::make_unique<ChildProcess>(
        ARTSLAM_SERVER,
        std::vector<std::string>{"--port", "0", "--store", (dir / "store.db").string(), "--log-level", "info"},
        dir / (name + ".out"), dir / (name + ".err"), std::vector<std::string>{"ARTSLAM_TOKEN=" + kToken});
    url = server->wait_for_line("listening on ", 30s);
    return server;
  }

  std::unique_ptr<ChildProcess> cli(const std::string& name, std::vector<std::string> args) {
    return std::make_unique<ChildProcess>(ARTSLAM_CLI, std::move(args), dir / (name + ".out"), dir / (name + ".err"),
                                          std::vector<std::string>{"ARTSLAM_TOKEN=" + kToken});
  }

  static httplib::Client http(const std::string& url) {
    httplib::Client c(url);
    c.set_read_timeout(60);
    c.set_default_headers({{"Authorization", "Bearer " + kToken}});
    return c;
  }

  nlohmann::json session_json(const std::string& url, const std::string& session) {
    auto c = http(url);
    const auto r = c.Get("/v1/maps/town/sessions/" + session);
    if (!r || r->status != 200) return {};
    return nlohmann::json::parse(r->body);
  }

  bool wait_done(const std::string& url, const std::string& session, std::chrono::seconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      const auto s = session_json(url, session);
      if (!s.empty() && (s["state"] == "done" || s["state"] == "failed")) return s["state"] == "done";
      std::this_thread::sleep_for(200ms);
    }
    return false;
  }

  TempDir dir;
  static TempDir* drive_dir_;
};

TempDir* ServerProcess::drive_dir_ = nullptr;

}  // namespace

TEST_F(ServerProcess, UploadWaitThenStatusTrajectoryRegionAndExport) {
  std::string url;
  auto server = start_server("server", url);
  ASSERT_THAT(url, HasSubstr("http://127.0.0.1:")) << server->err();

  auto upload = cli("upload", {"upload", drive(), "--server", url, "--map", "town", "--session", "loop", "--wait"});
  ASSERT_EQ(upload->wait(300s), 0) << upload->err() << upload->out();
  EXPECT_THAT(upload->err(), HasSubstr("uploaded 60 scans (0 already stored)"));
  EXPECT_THAT(upload->err(), HasSubstr("ground truth: 60 poses sent"));
  EXPECT_THAT(upload->out(), HasSubstr("'loop' of map 'town': done"));

  auto status = cli("status", {"status", "--server", url, "--map", "town", "--session", "loop", "--json"});
  ASSERT_EQ(status->wait(60s), 0) << status->err();
  const auto s = nlohmann::json::parse(status->out());
  EXPECT_EQ(s["state"], "done");
  EXPECT_EQ(s["scans_processed"], kFrames);
  EXPECT_GT(s["keyframes"].get<int>(), 3);
  EXPECT_EQ(s["gps_fixes"], kFrames);

  // The trajectory: every scan, in the map's ENU frame.
  const auto traj_file = dir / "loop_kitti.txt";
  auto traj = cli("traj", {"download", "--server", url, "--map", "town", "--session", "loop", "--what", "trajectory",
                           "--format", "kitti", "-o", traj_file.string()});
  ASSERT_EQ(traj->wait(60s), 0) << traj->err();
  const auto trajectory = read_kitti_trajectory(traj_file);
  ASSERT_EQ(trajectory.size(), static_cast<std::size_t>(kFrames));
  // The drive is placed on the Earth by its GPS: the estimate follows the truth (ENU at the simulator's
  // origin; the map's origin is the first fix, a few metres away) up to a constant offset.
  const auto truth = read_kitti_trajectory(std::filesystem::path(drive()) / "groundtruth" / "poses_lidar_enu_kitti.txt");
  ASSERT_EQ(truth.size(), trajectory.size());
  const Eigen::Vector3d offset = truth.poses[0].translation() - trajectory.poses[0].translation();
  for (std::size_t i = 0; i < truth.size(); ++i)
    EXPECT_LT((truth.poses[i].translation() - trajectory.poses[i].translation() - offset).norm(), 1.0) << "scan " << i;

  // The same pipeline as `artslam run` on the drive's files: the same map-frame trajectory and loops.
  auto offline = cli("offline", {"run", drive(), "-o", (dir / "offline").string(), "--no-eval"});
  ASSERT_EQ(offline->wait(300s), 0) << offline->err();
  const auto offline_trajectory = read_kitti_trajectory(dir / "offline" / "poses_map_kitti.txt");
  ASSERT_EQ(offline_trajectory.size(), trajectory.size());
  for (std::size_t i = 0; i < trajectory.size(); ++i)
    EXPECT_LT((offline_trajectory.poses[i].translation() - trajectory.poses[i].translation()).norm(), 1e-3) << "scan " << i;
  {
    auto c = http(url);
    const auto loops = c.Get("/v1/maps/town/sessions/loop/loops");
    ASSERT_TRUE(loops);
    ASSERT_EQ(loops->status, 200) << loops->body;
    const auto served = nlohmann::json::parse(loops->body);
    const auto offline_loops = nlohmann::json::parse(std::ifstream((dir / "offline" / "loops.json").string()));
    EXPECT_EQ(served["loops"].size(), offline_loops.size()) << loops->body;
  }

  // The truth `artslam upload` sent, and the accuracy report against it.
  auto c = http(url);
  EXPECT_EQ(s["ground_truth"], kFrames);
  const auto report = c.Get("/v1/maps/town/sessions/loop/report");
  ASSERT_TRUE(report);
  ASSERT_EQ(report->status, 200) << report->body;
  const auto r = nlohmann::json::parse(report->body);
  EXPECT_EQ(r["frames_compared"], kFrames);
  EXPECT_LT(r["evaluation"]["ate"]["rmse"].get<double>(), 1.0);
  EXPECT_EQ(c.Get("/v1/maps/town/sessions/loop/report/trajectory.svg")->get_header_value("Content-Type"), "image/svg+xml");

  // A region query around the start of the drive, through HTTP.
  const Eigen::Vector3d p0 = trajectory.poses[0].translation();
  const std::string box = std::to_string(p0.x() - 30) + "," + std::to_string(p0.y() - 30) + "," +
                          std::to_string(p0.x() + 30) + "," + std::to_string(p0.y() + 30);
  const auto kfs = c.Get("/v1/maps/town/keyframes?bbox=" + box);
  ASSERT_TRUE(kfs);
  ASSERT_EQ(kfs->status, 200) << kfs->body;
  const auto list = nlohmann::json::parse(kfs->body);
  EXPECT_GE(list["count"].get<int>(), 1);
  const auto points = c.Get("/v1/maps/town/points?voxel=0.5&bbox=" + box);
  ASSERT_EQ(points->status, 200);
  const auto region = parse_pcd(points->body, "region answer");
  EXPECT_GT(region->size(), 100u);
  for (const auto& p : region->points) {
    EXPECT_GE(p.x(), p0.x() - 30 - 1e-3);
    EXPECT_LE(p.y(), p0.y() + 30 + 1e-3);
  }

  // The map as a PCD in ENU, with its georeference sidecar, loads with core's reader.
  const auto map_file = dir / "town.pcd";
  auto map = cli("map", {"download", "--server", url, "--map", "town", "--what", "map", "--format", "pcd", "-o",
                         map_file.string()});
  ASSERT_EQ(map->wait(120s), 0) << map->err();
  EXPECT_GT(read_pcd(map_file)->size(), 10000u);
  const auto sidecar = nlohmann::json::parse(std::ifstream(map_file.string() + ".json"));
  EXPECT_EQ(sidecar["crs"]["kind"], "enu");
  EXPECT_NEAR(sidecar["map_origin"]["latitude"].get<double>(), 45.478, 0.01);

  server->signal(SIGTERM);
  EXPECT_EQ(server->wait(30s), 0) << server->err();
  EXPECT_THAT(server->err(), HasSubstr("stopped cleanly"));
}

// Issue 15: the suite's drive as a ROS 2 bag (MCAP, zstd chunks; written by npm's @mcap/core), uploaded with
// `artslam upload BAG --wait` twice: as it is (`--scan-format raw`: the scans as .bin), which maps to the
// trajectory `artslam run` gives on the drive's folder (bar: 1 mm), and compact (the default), whose 1 mm grid
// moves each point by up to half a millimetre: a few millimetres of the trajectory at most, and well under
// the .bin's bytes (the simulator's intensities are continuous floats, sent whole: about 45 %; a KITTI scan,
// 8-bit intensities, is 23 %).
TEST_F(ServerProcess, ABagUploadsAsItsFolderDoesRawOrCompact) {
  const auto bag = dir / "drive.mcap";
  auto writer = std::make_unique<ChildProcess>(ARTSLAM_NODE, std::vector<std::string>{
      ARTSLAM_SOURCE_DIR "/tools/bags/kitti_to_ros2.mjs", drive(), bag.string(), "--compression", "zstd"},
      dir / "writer.out", dir / "writer.err");
  ASSERT_EQ(writer->wait(120s), 0) << writer->err();
  std::string url;
  auto server = start_server("server", url);
  ASSERT_THAT(url, HasSubstr("http://127.0.0.1:")) << server->err();
  auto offline = cli("offline", {"run", drive(), "-o", (dir / "offline").string(), "--no-eval"});
  ASSERT_EQ(offline->wait(300s), 0) << offline->err();
  const auto folder = read_kitti_trajectory(dir / "offline" / "poses_map_kitti.txt");
  double bin_mb = 0;
  for (const auto& f : std::filesystem::directory_iterator(std::filesystem::path(drive()) / "velodyne_points" / "data"))
    bin_mb += static_cast<double>(std::filesystem::file_size(f.path())) / 1e6;

  for (const std::string format : {"raw", "compact"}) {
    SCOPED_TRACE(format);
    const std::string session = "bag_" + format;
    auto upload = cli("upload_" + format, {"upload", bag.string(), "--server", url, "--map", "town", "--session", session,
                                           "--scan-format", format, "--wait"});
    ASSERT_EQ(upload->wait(300s), 0) << upload->err() << upload->out();
    const std::string err = upload->err();
    const std::string said = "uploaded 60 scans (0 already stored), " + format + ", ";
    ASSERT_THAT(err, HasSubstr(said));
    EXPECT_THAT(upload->out(), HasSubstr("'" + session + "' of map 'town': done"));
    const double sent_mb = std::stod(err.substr(err.find(said) + said.size()));

    const auto traj_file = dir / (session + "_kitti.txt");
    auto traj = cli("traj_" + format, {"download", "--server", url, "--map", "town", "--session", session, "--what",
                                       "trajectory", "--format", "kitti", "-o", traj_file.string()});
    ASSERT_EQ(traj->wait(60s), 0) << traj->err();
    const auto trajectory = read_kitti_trajectory(traj_file);
    ASSERT_EQ(folder.size(), trajectory.size());
    double worst = 0;
    for (std::size_t i = 0; i < trajectory.size(); ++i)
      worst = std::max(worst, (folder.poses[i].translation() - trajectory.poses[i].translation()).norm());
    std::printf("bag upload, %s: %.1f MB for %.1f MB of .bin (%.1f %%); worst per-scan position difference from the "
                "folder run %.2e m\n", format.c_str(), sent_mb, bin_mb, 100 * sent_mb / bin_mb, worst);
    EXPECT_LT(worst, format == "raw" ? 1e-3 : 5e-3);
    if (format == "compact") {
      EXPECT_LT(sent_mb * 2, bin_mb);
    }
  }
}

TEST_F(ServerProcess, SigtermStopsCleanlyAndARestartResumesTheUnfinishedSession) {
  std::string url;
  auto first = start_server("first", url);
  ASSERT_FALSE(url.empty()) << first->err();
  auto upload = cli("upload", {"upload", drive(), "--server", url, "--map", "town", "--session", "loop", "--no-truth"});
  ASSERT_EQ(upload->wait(300s), 0) << upload->err();  // every scan acknowledged, the session finished
  EXPECT_THAT(upload->err(), ::testing::Not(HasSubstr("ground truth")));
  const auto before = session_json(url, "loop");
  ASSERT_FALSE(before.empty());
  EXPECT_EQ(before["scans_received"], kFrames);
  EXPECT_EQ(before["ground_truth"], 0);

  const auto sent = std::chrono::steady_clock::now();
  first->signal(SIGTERM);
  ASSERT_EQ(first->wait(40s), 0) << first->err();
  EXPECT_LT(std::chrono::steady_clock::now() - sent, 25s);  // within the shutdown bound (20 s) and a step
  EXPECT_THAT(first->err(), HasSubstr("received SIGTERM"));

  // What the first server left: everything acknowledged, and (the drive maps slower than it uploads) an
  // unfinished session.
  std::string state;
  {
    storage::SqliteMapStore store(dir / "store.db");
    const auto map = store.find_map("town");
    ASSERT_TRUE(map);
    const auto s = store.find_session(map->id, "loop");
    ASSERT_TRUE(s);
    EXPECT_EQ(s->scans_received, static_cast<std::uint64_t>(kFrames));
    state = std::string(storage::to_string(s->state));
    EXPECT_EQ(store.integrity_check(), "ok");
  }

  auto second = start_server("second", url);
  ASSERT_FALSE(url.empty()) << second->err();
  if (state != "done") {
    EXPECT_THAT(second->err(), HasSubstr("resuming 1 unfinished sessions"));
  }
  ASSERT_TRUE(wait_done(url, "loop", 300s)) << second->err();
  const auto after = session_json(url, "loop");
  EXPECT_EQ(after["scans_processed"], kFrames);
  auto c = http(url);
  const auto traj = c.Get("/v1/maps/town/sessions/loop/trajectory?format=tum");
  ASSERT_EQ(traj->status, 200);
  EXPECT_EQ(std::count(traj->body.begin(), traj->body.end(), '\n'), kFrames);
  second->signal(SIGTERM);
  EXPECT_EQ(second->wait(30s), 0);
}

TEST_F(ServerProcess, AnUploadKilledHalfWayResumesWithoutResendingWhatTheServerHas) {
  std::string url;
  auto server = start_server("server", url);
  ASSERT_FALSE(url.empty()) << server->err();
  auto first = cli("upload1", {"upload", drive(), "--server", url, "--map", "town", "--session", "cut", "--parallel", "1"});
  // Kill the client once the server holds a third of the scans.
  const auto end = std::chrono::steady_clock::now() + 120s;
  int received = 0;
  while (std::chrono::steady_clock::now() < end && received < kFrames / 3) {
    const auto s = session_json(url, "cut");
    if (!s.empty()) received = s["scans_received"].get<int>();
    std::this_thread::sleep_for(20ms);
  }
  first->signal(SIGKILL);
  first->wait(10s);
  std::this_thread::sleep_for(300ms);  // a request the client had in flight is stored or dropped by now
  const int had = session_json(url, "cut")["scans_received"].get<int>();
  ASSERT_GE(had, kFrames / 3);
  ASSERT_LT(had, kFrames) << "the upload ended before it could be interrupted";

  auto second = cli("upload2", {"upload", drive(), "--server", url, "--map", "town", "--session", "cut"});
  ASSERT_EQ(second->wait(300s), 0) << second->err();
  EXPECT_THAT(second->err(), HasSubstr("resuming: the server has " + std::to_string(had) + " of 60 scans"));
  EXPECT_THAT(second->err(), HasSubstr("uploaded " + std::to_string(kFrames - had) + " scans (0 already stored)"));
  EXPECT_EQ(session_json(url, "cut")["scans_received"], kFrames);
  auto c = http(url);
  EXPECT_THAT(c.Get("/metrics")->body, HasSubstr("artslam_scans_repeated_total 0"));
  server->signal(SIGTERM);
  EXPECT_EQ(server->wait(40s), 0);
}

// Issue 14, item 21: a startup error names where the bad value came from, and a host that cannot be bound
// leaves no store file behind.
TEST(ServerStartupMessages, ATokenTooShortNamesItsSourceAndABadHostMakesNoStore) {
  TempDir dir;
  const auto store = dir / "maps.db";
  {
    ChildProcess p(ARTSLAM_SERVER, {"--port", "0", "--store", store.string()}, dir / "out1", dir / "err1",
                   {"ARTSLAM_TOKEN=short"});
    ASSERT_EQ(p.wait(20s), 1);
    EXPECT_THAT(p.err(), HasSubstr("ARTSLAM_TOKEN: a token must have at least 8 characters (this one has 5)"));
    EXPECT_THAT(p.err(), ::testing::Not(HasSubstr("server.yaml")));
  }
  {
    ChildProcess p(ARTSLAM_SERVER, {"--port", "0", "--store", store.string(), "--host", "+127.0.0.1"}, dir / "out2",
                   dir / "err2", {"ARTSLAM_TOKEN=long-enough-token"});
    ASSERT_EQ(p.wait(20s), 1);
    EXPECT_THAT(p.err(), HasSubstr("cannot listen on +127.0.0.1"));
  }
  EXPECT_FALSE(std::filesystem::exists(store));
}

// Issue 14, item 3: SIGTERM with slow and silent clients open exits within the shutdown bound.
TEST(ServerStartupMessages, SigtermWithSlowClientsOpenExitsWithinTheBound) {
  TempDir dir;
  ChildProcess p(ARTSLAM_SERVER, {"--port", "0", "--store", (dir / "maps.db").string()}, dir / "out", dir / "err",
                 {"ARTSLAM_TOKEN=long-enough-token"});
  const std::string listening = p.wait_for_line("listening on http://127.0.0.1:", 20s);
  ASSERT_FALSE(listening.empty()) << p.err();
  const int port = std::stoi(listening);
  std::vector<std::unique_ptr<test::RawConnection>> clients;
  for (int i = 0; i < 60; ++i) {
    clients.push_back(std::make_unique<test::RawConnection>(port));
    if (i % 2) clients.back()->send("GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: a");  // a head never ended
  }
  std::this_thread::sleep_for(200ms);
  const auto start = std::chrono::steady_clock::now();
  p.signal(SIGTERM);
  const auto code = p.wait(30s);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(code.has_value()) << "still running 30 s after SIGTERM";
  EXPECT_EQ(*code, 0) << p.err();
  std::printf("exit %.2f s after SIGTERM with 60 slow clients\n", seconds);
  EXPECT_LT(seconds, 5.0);
}

// Issue 14: deletion and reprocessing from the command line, against the real processes.
TEST_F(ServerProcess, ArtslamReprocessAndDeleteDoWhatTheySay) {
  std::string url;
  auto server = start_server("server", url);
  ASSERT_FALSE(url.empty()) << server->err();
  auto upload = cli("upload", {"upload", drive(), "--server", url, "--map", "town", "--session", "loop", "--keep-raw",
                               "--no-truth", "--wait"});
  ASSERT_EQ(upload->wait(300s), 0) << upload->err();
  const auto first = session_json(url, "loop");
  test::write_text(dir / "nogps.yaml", "graph:\n  use_gps: false\n");
  auto again = cli("reprocess", {"reprocess", "--server", url, "--map", "town", "--session", "loop", "-c",
                                 (dir / "nogps.yaml").string(), "--wait"});
  ASSERT_EQ(again->wait(300s), 0) << again->err();
  const auto second = session_json(url, "loop");
  EXPECT_EQ(second["state"], "done");
  EXPECT_EQ(second["scans_processed"], first["scans_processed"]);
  auto unconfirmed = cli("delete1", {"delete", "--server", url, "--map", "town", "--session", "loop"});
  EXPECT_NE(unconfirmed->wait(30s), 0);
  EXPECT_THAT(unconfirmed->err(), HasSubstr("--yes"));
  EXPECT_FALSE(session_json(url, "loop").empty());
  auto del = cli("delete2", {"delete", "--server", url, "--map", "town", "--session", "loop", "--yes"});
  ASSERT_EQ(del->wait(30s), 0) << del->err();
  EXPECT_TRUE(session_json(url, "loop").empty());
  auto del_map = cli("delete3", {"delete", "--server", url, "--map", "town", "--yes"});
  ASSERT_EQ(del_map->wait(30s), 0) << del_map->err();
  EXPECT_EQ(http(url).Get("/v1/maps/town")->status, 404);
}
