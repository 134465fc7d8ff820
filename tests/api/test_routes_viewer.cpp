#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "api/bodies.hpp"
#include "api/client.hpp"
#include "api/json_codec.hpp"
#include "api/openapi.hpp"
#include "fake_service.hpp"
#include "http_headers.hpp"
#include "route_harness.hpp"

// The calls a map viewer makes beyond the region queries, on the fake service: map bounds, loop edges,
// ground truth (KITTI pose text) and the accuracy report with its plots. Shapes, errors, access.

using namespace artslam;
using artslam::test::bearer;
using artslam::test::FakeService;
using artslam::test::kReader;
using artslam::test::kWriter;
using artslam::test::RouteHarness;
using artslam::test::test_route_options;
using ::testing::HasSubstr;

namespace {


nlohmann::json body_of(const httplib::Result& r, int status) {
  EXPECT_TRUE(r);
  if (!r) return {};
  EXPECT_EQ(r->status, status) << r->body;
  return nlohmann::json::parse(r->body, nullptr, false);
}

// KITTI lines of poses translated by (i, 2i, 0) from a start at (10, 0, 0).
std::string kitti_lines(int n) {
  std::string text;
  for (int i = 0; i < n; ++i)
    text += "1 0 0 " + std::to_string(10 + i) + " 0 1 0 " + std::to_string(2 * i) + " 0 0 1 0\n";
  return text;
}

class ViewerRoutes : public test::FakeServiceRoutes {};

}  // namespace

TEST_F(ViewerRoutes, MapsCarryTheirKeyframeCountAndBoundsOrNull) {
  auto c = harness.raw();
  const auto h = bearer(kReader);
  auto empty = body_of(c.Get("/v1/maps/town", h), 200);
  EXPECT_EQ(empty["keyframes"], 0);
  EXPECT_TRUE(empty["bounds"].is_null());
  {
    std::lock_guard lock(service.mutex);
    service.maps["town"].keyframes = 7;
    service.maps["town"].bounds = api::EnuBox{{-1, -2, -3}, {4, 5, 6}};
  }
  const auto m = body_of(c.Get("/v1/maps/town", h), 200);
  EXPECT_EQ(m["keyframes"], 7);
  EXPECT_EQ(m["bounds"]["min"], nlohmann::json({-1.0, -2.0, -3.0}));
  EXPECT_EQ(m["bounds"]["max"], nlohmann::json({4.0, 5.0, 6.0}));
  EXPECT_EQ(body_of(c.Get("/v1/maps", h), 200)["maps"][0]["bounds"], m["bounds"]);
  // The client reads both back.
  const api::MapView view = api::map_view_from_json(m);
  EXPECT_EQ(view.keyframes, 7u);
  ASSERT_TRUE(view.bounds);
  EXPECT_EQ(view.bounds->max.z(), 6.0);
  EXPECT_FALSE(api::map_view_from_json(empty).bounds);
}

TEST_F(ViewerRoutes, LoopsOfAMapOrOfASessionWithPositionsAndFitness) {
  auto c = harness.raw();
  const auto h = bearer(kReader);
  const auto all = body_of(c.Get("/v1/maps/town/loops", h), 200);
  EXPECT_EQ(all["count"], 2);
  ASSERT_EQ(all["loops"].size(), 2u);
  const auto& l = all["loops"][0];
  EXPECT_EQ(l["session_id"], 1);
  EXPECT_EQ(l["from"], 2);
  EXPECT_EQ(l["to"], 9);
  EXPECT_EQ(l["from_scan"], 20);
  EXPECT_EQ(l["to_scan"], 90);
  EXPECT_EQ(l["from_position"], nlohmann::json({1.0, 2.0, 3.0}));
  EXPECT_EQ(l["to_position"], nlohmann::json({4.0, 5.0, 6.0}));
  EXPECT_EQ(l["fitness"], 0.25);
  EXPECT_TRUE(all["loops"][1]["fitness"].is_null());
  EXPECT_FALSE(service.last_loops_session);

  body_of(c.Get("/v1/maps/town/loops?session=drive1", h), 200);
  EXPECT_EQ(service.last_loops_session, "drive1");
  body_of(c.Get(session + "/loops", h), 200);
  EXPECT_EQ(service.last_loops_session, "drive1");
  EXPECT_EQ(body_of(c.Get("/v1/maps/town/loops?session=nope", h), 404)["error"], "not_found");
  EXPECT_EQ(body_of(c.Get("/v1/maps/nowhere/loops", h), 404)["error"], "not_found");
  EXPECT_EQ(body_of(c.Get("/v1/maps/town/loops"), 401)["error"], "unauthorized");
}

// Issue 17: the map-level optimisations of a map, and a session's earlier trajectory by its version.
TEST_F(ViewerRoutes, MapOptimizationsAndEarlierTrajectoryVersions) {
  auto c = harness.raw();
  const auto h = bearer(kReader);
  const auto list = body_of(c.Get("/v1/maps/town/optimizations", h), 200);
  EXPECT_EQ(list["count"], 1);
  const auto& o = list["optimizations"][0];
  EXPECT_EQ(o["id"], 4);
  EXPECT_EQ(o["session"], "b");
  EXPECT_EQ(o["state"], "done");
  EXPECT_EQ(o["free_keyframes"], 80);
  EXPECT_EQ(o["max_shift_m"], 0.01);
  EXPECT_TRUE(o["finished_at"].is_null());
  EXPECT_EQ(body_of(c.Get("/v1/maps/nowhere/optimizations", h), 404)["error"], "not_found");

  const auto got = c.Get(session + "/trajectory?version=2", h);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->status, 200);
  EXPECT_EQ(service.last_trajectory_version, 2u);
  ASSERT_TRUE(c.Get(session + "/trajectory", h));
  EXPECT_FALSE(service.last_trajectory_version);
  ASSERT_TRUE(c.Get("/v1/maps/town/trajectory?session=drive1&version=0", h));
  EXPECT_EQ(service.last_trajectory_version, 0u);
  const auto bad = body_of(c.Get("/v1/maps/town/trajectory?version=1", h), 400);
  EXPECT_NE(bad["detail"].get<std::string>().find("session"), std::string::npos) << bad.dump();
  EXPECT_EQ(body_of(c.Get(session + "/trajectory?version=x", h), 400)["error"], "bad_request");
}

TEST_F(ViewerRoutes, GroundTruthIsKittiTextMadeRelativeToItsFirstPose) {
  auto c = harness.raw();
  const auto h = bearer(kWriter);
  EXPECT_EQ(body_of(c.Put(session + "/groundtruth", h, kitti_lines(5), api::kKittiPosesType), 200)["poses"], 5);
  Trajectory stored;
  {
    std::lock_guard lock(service.mutex);
    stored = service.truths.at({"town", "drive1"});
  }
  ASSERT_EQ(stored.size(), 5u);
  EXPECT_TRUE(stored.poses[0].isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_TRUE(stored.poses[4].translation().isApprox(Eigen::Vector3d(4, 8, 0)));
  EXPECT_TRUE(stored.stamps.empty());
  // text/plain too (with a charset), and a PUT replaces.
  EXPECT_EQ(body_of(c.Put(session + "/groundtruth", h, kitti_lines(3), "text/plain; charset=utf-8"), 200)["poses"], 3);
  EXPECT_EQ(body_of(c.Get(session, h), 200)["ground_truth"], 3);
  // The client sends what core writes.
  api::ClientOptions o;
  o.url = harness.url();
  o.token = kWriter;
  api::ApiClient client(o);
  EXPECT_EQ(client.put_ground_truth("town", "drive1", stored), 5u);
  EXPECT_EQ(client.get_session("town", "drive1").ground_truth, 5u);
}

TEST_F(ViewerRoutes, BadGroundTruthIsRefusedNamingTheLineAndNeverReachesTheService) {
  auto c = harness.raw();
  const auto h = bearer(kWriter);
  const auto error = [&](const httplib::Result& r, int status) {
    const auto j = body_of(r, status);
    return j.is_object() ? j.value("detail", "") : std::string();
  };
  const std::string short_line = kitti_lines(2) + "1 0 0 0 0 1 0 0 0 0 1\n";
  EXPECT_THAT(error(c.Put(session + "/groundtruth", h, short_line, api::kKittiPosesType), 400),
              HasSubstr("ground truth body:3: expected 12 numbers"));
  EXPECT_THAT(error(c.Put(session + "/groundtruth", h, kitti_lines(1) + "1 0 0 nan 0 1 0 0 0 0 1 0\n", api::kKittiPosesType), 400),
              HasSubstr(":2: pose holds NaN"));
  EXPECT_THAT(error(c.Put(session + "/groundtruth", h, "1 0 0 x 0 1 0 0 0 0 1 0\n", api::kKittiPosesType), 400),
              HasSubstr(":1: not a line of numbers"));
  EXPECT_THAT(error(c.Put(session + "/groundtruth", h, "2 0 0 0 0 1 0 0 0 0 1 0\n", api::kKittiPosesType), 400),
              HasSubstr(":1: the 3x3 part is not a rotation"));
  EXPECT_THAT(error(c.Put(session + "/groundtruth", h, "", api::kKittiPosesType), 400), HasSubstr("empty"));
  EXPECT_THAT(error(c.Put(session + "/groundtruth", h, "\n \n", api::kKittiPosesType), 400), HasSubstr("no pose"));
  EXPECT_EQ(body_of(c.Put(session + "/groundtruth", h, kitti_lines(300), api::kKittiPosesType), 413)["error"],
            "payload_too_large");  // over max_json_bytes (4 kB here)
  EXPECT_EQ(body_of(c.Put(session + "/groundtruth", h, kitti_lines(2), "application/json"), 415)["error"],
            "unsupported_media_type");
  EXPECT_EQ(body_of(c.Put(session + "/groundtruth", bearer(kReader), kitti_lines(2), api::kKittiPosesType), 403)["error"],
            "forbidden");
  EXPECT_EQ(body_of(c.Put(session + "/groundtruth", kitti_lines(2), api::kKittiPosesType), 401)["error"], "unauthorized");
  EXPECT_EQ(service.writes, 0);
  EXPECT_EQ(body_of(c.Put("/v1/maps/town/sessions/nope/groundtruth", h, kitti_lines(2), api::kKittiPosesType), 404)["error"],
            "not_found");
  EXPECT_TRUE(service.truths.empty());
}

TEST_F(ViewerRoutes, TheReportHasItsShapeAndItsPlotsAreSvgByNameFromAFixedList) {
  auto c = harness.raw();
  const auto h = bearer(kReader);
  const auto none = body_of(c.Get(session + "/report", h), 404);
  EXPECT_EQ(none["error"], "not_found");
  EXPECT_THAT(none["detail"].get<std::string>(), HasSubstr("no ground truth"));
  body_of(c.Put(session + "/groundtruth", bearer(kWriter), kitti_lines(3), api::kKittiPosesType), 200);

  const auto r = body_of(c.Get(session + "/report", h), 200);
  EXPECT_EQ(r["session_id"], 1);
  EXPECT_EQ(r["state"], "receiving");
  EXPECT_EQ(r["frames_compared"], 3);
  EXPECT_TRUE(r["evaluation"].is_object());  // parsed, not a string
  EXPECT_EQ(r["evaluation"]["ate"]["rmse"], 0.5);
  EXPECT_EQ(r["plots"], nlohmann::json({"trajectory.svg"}));
  EXPECT_EQ(r["series"]["distance_m"], nlohmann::json({0.0, 1.0, 2.0}));
  EXPECT_EQ(r["series"]["ate_m"].size(), 3u);
  EXPECT_EQ(r["xy"]["estimate"][1], nlohmann::json({1.0, 0.0}));
  EXPECT_EQ(r["xy"]["truth"][2], nlohmann::json({2.0, 1.0}));

  const auto svg = c.Get(session + "/report/trajectory.svg", h);
  ASSERT_TRUE(svg);
  EXPECT_EQ(svg->status, 200);
  EXPECT_EQ(svg->get_header_value("Content-Type"), "image/svg+xml");
  EXPECT_EQ(svg->body, "<svg/>");
  EXPECT_EQ(service.last_plot, "trajectory.svg");
  body_of(c.Get(session + "/report/error_over_distance.svg", h), 200);
  // Names off the list never reach the service.
  for (const std::string bad : {"map.svg", "..", "trajectory.svg.bak", "%2e%2e%2fetc%2fpasswd"}) {
    const auto j = body_of(c.Get(session + "/report/" + bad, h), 404);
    EXPECT_EQ(j["error"], "not_found") << bad;
  }
  EXPECT_EQ(service.last_plot, "error_over_distance.svg");
  EXPECT_EQ(body_of(c.Get(session + "/report"), 401)["error"], "unauthorized");
}

TEST_F(ViewerRoutes, OpenApiDescribesTheNewShapes) {
  const auto doc = nlohmann::json::parse(api::openapi_document());
  const auto& schemas = doc["components"]["schemas"];
  EXPECT_TRUE(schemas["Map"]["properties"]["bounds"]["allOf"].is_array());
  EXPECT_TRUE(schemas["Map"]["properties"].contains("keyframes"));
  EXPECT_TRUE(schemas["Session"]["properties"].contains("ground_truth"));
  EXPECT_TRUE(schemas["Report"]["properties"].contains("xy"));
  EXPECT_TRUE(doc["paths"]["/v1/maps/{map}/sessions/{session}/groundtruth"]["put"]["responses"].contains("403"));
  EXPECT_TRUE(doc["paths"]["/v1/maps/{map}/sessions/{session}/report/{plot}"]["get"]["responses"]["200"]["content"]
                  .contains("image/svg+xml"));
}
