#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>
#include <thread>

#include "api/bodies.hpp"
#include "app_harness.hpp"
#include "child_process.hpp"
#include "raw_http.hpp"
#include "core/config/config.hpp"
#include "core/eval/report.hpp"
#include "core/io/dataset.hpp"
#include "core/temp_dir.hpp"
#include "storage/session_processor.hpp"
#include "storage/sqlite_map_store.hpp"
// After Eigen: httplib's <resolv.h> defines a `_res` macro that breaks Eigen.
#include <httplib.h>

// The viewer's calls on the real server and store: a small simulated drive with loop closures mapped into
// the store, then the map's bounds and loop edges against /keyframes, ground truth in and the accuracy
// report out (its numbers and plots as core/eval computes them directly), bad truth refused naming the
// line with the store unchanged; and the report of a session still receiving.

using namespace artslam;
using artslam::test::AppHarness;
using artslam::test::ChildProcess;
using artslam::test::FakeRunnerControl;
using artslam::test::kReadToken;
using artslam::test::kWriteToken;
using artslam::test::TempDir;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

namespace {

httplib::Client client(const AppHarness& h, const std::string& token) {
  httplib::Client c("127.0.0.1", h.port());
  c.set_read_timeout(30);
  c.set_default_headers({{"Authorization", "Bearer " + token}});
  return c;
}

nlohmann::json json_of(const httplib::Result& r, int status) {
  EXPECT_TRUE(r);
  if (!r) return {};
  EXPECT_EQ(r->status, status) << r->body;
  return nlohmann::json::parse(r->body, nullptr, false);
}

Eigen::Vector3d xyz(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

// 100 VLP-16 scans at 2 Hz around the simulated town's loop (400 m): closes loops in a few seconds.
// Every scan is processed; the session stays processing (as while a worker holds it).
void map_simulated_drive(const std::filesystem::path& dir, const std::filesystem::path& store_path) {
  ChildProcess sim(ARTSLAM_CLI,
                   {"sim", "--scenario", "loop", "--frames", "100", "--rate", "2", "--lidar", "vlp16", "-o",
                    (dir / "drive").string()},
                   dir / "sim.out", dir / "sim.err");
  ASSERT_EQ(sim.wait(120s), 0) << sim.err();
  const Dataset dataset = open_dataset(dir / "drive");
  storage::SqliteMapStore store(store_path);
  SlamConfig config;
  config.run.threaded = false;
  const auto map = store.create_map("town");
  storage::SessionSpec spec;
  spec.name = "drive";
  spec.config = to_yaml(config);
  spec.expected_scans = dataset.size();
  const auto session = store.create_session(map.id, spec);
  store.put_gps(session.id, dataset.gps);
  store.put_imu(session.id, dataset.imu);
  for (std::size_t i = 0; i < dataset.size(); ++i) store.put_scan(session.id, dataset.load_scan(i));
  store.transition(session.id, storage::SessionState::kProcessing);
  storage::SessionProcessor processor(store, session.id);
  processor.step();
  // Not finished: the map products take longer than the mapping, and the viewer's calls read the
  // store as it is while a session processes.
  ASSERT_TRUE(processor.ready_to_finish());
}

}  // namespace

TEST(ServerViewer, AMappedDriveGivesBoundsLoopsAndAnAccuracyReportAsCoreEvaluatesIt) {
  TempDir dir;
  const auto store_path = dir / "store.db";
  map_simulated_drive(dir.path(), store_path);
  if (HasFatalFailure()) return;
  FakeRunnerControl control;
  AppHarness h(test::test_config(store_path), control);
  auto c = client(h, kReadToken);

  // Bounds and loops against the keyframes of a region query over everything.
  const auto map = json_of(c.Get("/v1/maps/town"), 200);
  const auto kfs = json_of(c.Get("/v1/maps/town/keyframes?bbox=-1e6,-1e6,1e6,1e6"), 200);
  const auto session = json_of(c.Get("/v1/maps/town/sessions/drive"), 200);
  EXPECT_EQ(session["scans_processed"], 100);
  EXPECT_EQ(map["keyframes"], kfs["count"]);
  EXPECT_EQ(map["keyframes"], session["keyframes"]);
  ASSERT_TRUE(map["bounds"].is_object()) << map.dump();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  std::map<std::uint64_t, Eigen::Vector3d> kf_position;
  for (const auto& k : kfs["keyframes"]) {
    lo = lo.cwiseMin(xyz(k["bounds"]["min"]));
    hi = hi.cwiseMax(xyz(k["bounds"]["max"]));
    kf_position[k["id"].get<std::uint64_t>()] = {k["pose"][3].get<double>(), k["pose"][7].get<double>(), k["pose"][11].get<double>()};
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(map["bounds"]["min"][a].get<double>(), lo[a]);
    EXPECT_NEAR(map["bounds"]["min"][a].get<double>(), lo[a], 1e-3);
    EXPECT_GE(map["bounds"]["max"][a].get<double>(), hi[a]);
    EXPECT_NEAR(map["bounds"]["max"][a].get<double>(), hi[a], 1e-3);
  }
  const auto loops = json_of(c.Get("/v1/maps/town/loops"), 200);
  EXPECT_GE(loops["count"].get<int>(), 1) << "the drive closed no loop";
  EXPECT_EQ(loops["count"], session["loops"]);
  EXPECT_EQ(json_of(c.Get("/v1/maps/town/sessions/drive/loops"), 200), loops);
  EXPECT_EQ(json_of(c.Get("/v1/maps/town/loops?session=drive"), 200), loops);
  for (const auto& l : loops["loops"]) {
    EXPECT_EQ(l["session_id"], session["id"]);
    EXPECT_LT((xyz(l["from_position"]) - kf_position.at(l["from"])).norm(), 1e-9) << l.dump();
    EXPECT_LT((xyz(l["to_position"]) - kf_position.at(l["to"])).norm(), 1e-9) << l.dump();
    EXPECT_NE(l["from"], l["to"]);
  }

  // No truth yet: 404. Then the drive's truth, as `artslam upload` sends it.
  const std::string report_path = "/v1/maps/town/sessions/drive/report";
  EXPECT_THAT(json_of(c.Get(report_path), 404)["detail"].get<std::string>(), HasSubstr("has no ground truth"));
  const Dataset dataset = open_dataset(dir / "drive");
  const std::string truth_text = kitti_trajectory_text(dataset.load_ground_truth());
  auto w = client(h, kWriteToken);
  EXPECT_EQ(json_of(w.Put("/v1/maps/town/sessions/drive/groundtruth", truth_text, api::kKittiPosesType), 200)["poses"], 100);
  EXPECT_EQ(json_of(c.Get("/v1/maps/town/sessions/drive"), 200)["ground_truth"], 100);

  // What core/eval says directly, on the store's per-scan poses made relative to the first.
  Trajectory truth = parse_kitti_trajectory(truth_text, "truth");
  make_relative_to_first(truth);
  Trajectory est;
  for (const auto& f : h.store().optimized_frame_poses(session["id"].get<std::int64_t>())) est.poses.push_back(f.pose);
  make_relative_to_first(est);
  EvalOptions options;
  options.gt_name = "ground truth of session 'drive'";
  options.est_name = "session 'drive'";
  const Evaluation direct = evaluate(truth, est, options);
  const auto expected = nlohmann::json::parse(evaluation_json(direct));

  const auto report = json_of(c.Get(report_path), 200);
  EXPECT_EQ(report["session_id"], session["id"]);
  // The harness's stand-in worker finishes the fully processed session at some point: either state.
  EXPECT_THAT(report["state"].get<std::string>(), ::testing::AnyOf("processing", "done"));
  EXPECT_EQ(report["frames_compared"], 100);
  const auto& ev = report["evaluation"];
  EXPECT_EQ(ev["frames"], 100);
  for (const char* key : {"rmse", "mean", "median", "max"}) EXPECT_DOUBLE_EQ(ev["ate"][key], expected["ate"][key]) << key;
  EXPECT_DOUBLE_EQ(ev["kitti"]["t_err_pct"], expected["kitti"]["t_err_pct"]);
  EXPECT_DOUBLE_EQ(ev["rpe"]["trans_rmse_m"], expected["rpe"]["trans_rmse_m"]);
  EXPECT_DOUBLE_EQ(ev["path_length_m"], expected["path_length_m"]);
  EXPECT_EQ(report["plots"], nlohmann::json(eval_plot_names()));
  ASSERT_EQ(report["series"]["ate_m"].size(), 100u);
  ASSERT_EQ(report["series"]["distance_m"].size(), 100u);
  ASSERT_EQ(report["xy"]["estimate"].size(), 100u);
  ASSERT_EQ(report["xy"]["truth"].size(), 100u);
  EXPECT_DOUBLE_EQ(report["series"]["ate_m"][57], direct.ate.errors[57]);
  EXPECT_DOUBLE_EQ(report["series"]["distance_m"][99], direct.distance_m[99]);
  EXPECT_DOUBLE_EQ(report["xy"]["estimate"][57][0], direct.est_aligned.poses[57].translation().x());
  EXPECT_DOUBLE_EQ(report["xy"]["truth"][57][1], direct.gt.poses[57].translation().y());

  for (const auto& plot : eval_plot_names()) {
    const auto svg = c.Get(report_path + "/" + plot);
    ASSERT_TRUE(svg);
    EXPECT_EQ(svg->status, 200);
    EXPECT_EQ(svg->get_header_value("Content-Type"), "image/svg+xml");
    EXPECT_EQ(svg->body, eval_plot_svg(direct, plot)) << plot;
  }
  EXPECT_EQ(json_of(c.Get(report_path + "/poses.txt"), 404)["error"], "not_found");

  // A bad line is refused naming it, and the stored truth stands.
  const auto before = h.store().get_ground_truth(session["id"].get<std::int64_t>());
  const std::string bad = "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n1 0 0 2 0 1 0 0 0 0 1\n";
  const auto refused = json_of(w.Put("/v1/maps/town/sessions/drive/groundtruth", bad, api::kKittiPosesType), 400);
  EXPECT_THAT(refused["detail"].get<std::string>(), HasSubstr("ground truth body:3: expected 12 numbers"));
  const auto after = h.store().get_ground_truth(session["id"].get<std::int64_t>());
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t i = 0; i < after.size(); ++i) EXPECT_TRUE(after.poses[i].isApprox(before.poses[i], 0)) << i;
  EXPECT_EQ(json_of(c.Get(report_path), 200)["evaluation"]["ate"]["rmse"], ev["ate"]["rmse"]);
  // A read-only token cannot replace it.
  EXPECT_EQ(json_of(c.Put("/v1/maps/town/sessions/drive/groundtruth", truth_text, api::kKittiPosesType), 403)["error"],
            "forbidden");
}

// A session still receiving: 409 until it has scan poses, then the report of the scans so far.
TEST(ServerViewer, TheReportOfASessionStillReceivingCoversTheScansSoFar) {
  TempDir dir;
  FakeRunnerControl control;
  AppHarness h(test::test_config(dir / "store.db"), control);
  auto w = client(h, kWriteToken);
  json_of(w.Post("/v1/maps", R"({"name": "town"})", "application/json"), 201);
  json_of(w.Post("/v1/maps/town/sessions", R"({"name": "live"})", "application/json"), 201);
  const std::string s = "/v1/maps/town/sessions/live";
  EXPECT_EQ(json_of(w.Put(s + "/groundtruth", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n1 0 0 2 0 1 0 0 0 0 1 0\n",
                          "text/plain"), 200)["poses"], 3);
  const auto early = json_of(w.Get(s + "/report"), 409);
  EXPECT_EQ(early["error"], "conflict");
  EXPECT_THAT(early["detail"].get<std::string>(), HasSubstr("no scan poses yet"));

  // Two scans; the fake pipeline gives each an identity pose.
  std::string body(16 * 10, '\0');
  for (int seq = 0; seq < 2; ++seq)
    json_of(w.Put(s + "/scans/" + std::to_string(seq) + "?stamp=" + std::to_string(seq), body, api::kKittiBinType), 201);
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < end &&
         json_of(w.Get(s), 200)["scans_processed"].get<int>() < 2)
    std::this_thread::sleep_for(10ms);
  const auto report = json_of(w.Get(s + "/report"), 200);
  EXPECT_EQ(report["state"], "receiving");
  EXPECT_EQ(report["frames_compared"], 2);
  // Truth moves 1 m, the estimate stays: after the SE(3) alignment the error is ±0.5 m.
  EXPECT_NEAR(report["evaluation"]["ate"]["rmse"].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(report["series"]["distance_m"][1].get<double>(), 1.0, 1e-12);
}

// Issue 14, item 8: region answers stream from one copy of the points (JSON ≈40 bytes a point, not ≈300),
// hold their heavy-answer lease until sent, and are capped: a client that does not read its answer holds one
// of limits.max_heavy_answers (1 here) and the next is 503; beyond limits.max_answer_points, 413.
TEST(ServerViewer, LargeAnswersStreamTheSamePointsHoldTheirLeaseUntilSentAndAreCapped) {
  TempDir dir;
  const auto store_path = dir / "store.db";
  map_simulated_drive(dir.path(), store_path);
  if (HasFatalFailure()) return;
  FakeRunnerControl control;
  auto config = test::test_config(store_path);
  config.limits.max_heavy_answers = 1;
  config.limits.max_json_points = 100'000'000;
  std::size_t total = 0;
  {
    AppHarness h(config, control);
    auto c = client(h, kReadToken);
    const std::string all = "/v1/maps/town/points?bbox=-1e6,-1e6,1e6,1e6&voxel=0.5";
    const auto pcd = c.Get(all);
    ASSERT_TRUE(pcd);
    ASSERT_EQ(pcd->status, 200);
    const auto json = json_of(c.Get(all + "&format=json"), 200);
    total = json["count"].get<std::size_t>();
    ASSERT_GT(total, 1000u);
    ASSERT_EQ(json["points"].size(), total);
    const std::size_t data = pcd->body.find("DATA binary\n") + 12;
    ASSERT_EQ(pcd->body.size(), data + 16 * total);
    for (std::size_t i = 0; i < total; i += 97) {
      float rec[4];
      std::memcpy(rec, pcd->body.data() + data + 16 * i, sizeof rec);
      for (int k = 0; k < 4; ++k) ASSERT_EQ(json["points"][i][k].get<float>(), rec[k]) << i;
    }
    std::printf("%zu points: PCD %zu bytes, JSON %zu bytes\n", total, pcd->body.size(), json.dump().size());

    // LAS 1.4 in UTM (issue 18): its header counts what X-Artslam-Points says, its CRS is there, the rounding under
    // half a millimetre.
    const auto las = c.Get("/v1/maps/town/export?format=las&crs=utm&voxel=0.5");
    ASSERT_TRUE(las);
    ASSERT_EQ(las->status, 200) << las->body;
    EXPECT_THAT(las->get_header_value("Content-Type"), HasSubstr("application/vnd.las"));
    ASSERT_GT(las->body.size(), 375u);
    EXPECT_EQ(las->body.substr(0, 4), "LASF");
    std::uint64_t las_points = 0;
    std::memcpy(&las_points, las->body.data() + 247, sizeof las_points);
    EXPECT_GT(las_points, 1000u);
    EXPECT_EQ(std::to_string(las_points), las->get_header_value("X-Artslam-Points"));
    EXPECT_LE(std::stod(las->get_header_value("X-Artslam-Max-Rounding-M")), 0.0005 + 1e-9);
    EXPECT_NE(las->body.find("UTM zone"), std::string::npos);

    // A client that asks for every point and reads nothing holds the one lease.
    test::RawConnection stalled(h.port());
    stalled.send("GET /v1/maps/town/points?bbox=-1e6,-1e6,1e6,1e6&voxel=0 HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                 kReadToken + "\r\n\r\n");
    std::this_thread::sleep_for(1500ms);
    const auto busy = c.Get(all);
    ASSERT_TRUE(busy);
    EXPECT_EQ(busy->status, 503) << busy->body;
    EXPECT_TRUE(busy->has_header("Retry-After"));
    stalled.receive(30.0);  // read it all: the lease goes back
  }
  {
    AppHarness h(config, control);
    auto c = client(h, kReadToken);
    EXPECT_EQ(c.Get("/v1/maps/town/points?bbox=-1e6,-1e6,1e6,1e6&voxel=0.5")->status, 200);
  }
  config.limits.max_answer_points = total - 1;
  AppHarness h(config, control);
  auto c = client(h, kReadToken);
  const auto capped = json_of(c.Get("/v1/maps/town/points?bbox=-1e6,-1e6,1e6,1e6&voxel=0.5"), 413);
  EXPECT_THAT(capped["detail"].get<std::string>(), HasSubstr("larger voxel"));
  EXPECT_EQ(c.Get("/v1/maps/town/export?format=pcd&voxel=0.5")->status, 413);
}
