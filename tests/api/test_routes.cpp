#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <cstring>
#include <set>

#include "api/bodies.hpp"
#include "api/client.hpp"
#include "api/errors.hpp"
#include "api/openapi.hpp"
#include "core/io/cloud_io.hpp"
#include "fake_service.hpp"
#include "http_headers.hpp"
#include "route_harness.hpp"

// The routes against a fake service on loopback: every safety rule (tokens, sizes, malformed bodies,
// unknown ids) is answered with the right status and a JSON {error, detail}, and a refused request never
// reaches the service.

using namespace artslam;
using artslam::test::bearer;
using artslam::test::FakeService;
using artslam::test::kReader;
using artslam::test::kWriter;
using artslam::test::RouteHarness;
using artslam::test::test_route_options;
using ::testing::HasSubstr;

namespace {

api::ClientOptions client_options(const std::string& url, const std::string& token) {
  api::ClientOptions o;
  o.url = url;
  o.token = token;
  return o;
}


// The JSON error of an answer: its status and {error, detail}.
struct ErrorAnswer {
  int status = 0;
  std::string error, detail;
};
ErrorAnswer error_of(const httplib::Result& r) {
  EXPECT_TRUE(r);
  if (!r) return {};
  const auto j = nlohmann::json::parse(r->body, nullptr, false);
  EXPECT_TRUE(j.is_object() && j.contains("error") && j.contains("detail")) << r->status << " " << r->body;
  if (!j.is_object() || !j.contains("error")) return {r->status, "", r->body};
  return {r->status, j["error"].get<std::string>(), j["detail"].get<std::string>()};
}

class Routes : public test::FakeServiceRoutes {
 protected:
  Routes() : FakeServiceRoutes(4) {}
};

}  // namespace

TEST_F(Routes, EveryV1CallNeedsAKnownBearerToken) {
  auto c = harness.raw();
  EXPECT_EQ(error_of(c.Get("/v1/maps")).status, 401);
  EXPECT_EQ(error_of(c.Get("/v1/maps", bearer("nope"))).status, 401);
  const auto malformed = error_of(c.Get("/v1/maps", {{"Authorization", "Basic abc"}}));
  EXPECT_EQ(malformed.status, 401);
  EXPECT_THAT(malformed.detail, HasSubstr("Bearer"));
  EXPECT_EQ(error_of(c.Post("/v1/maps", R"({"name": "other"})", "application/json")).error, "unauthorized");
  EXPECT_EQ(service.writes, 0);
  EXPECT_EQ(c.Get("/v1/maps", bearer(kReader))->status, 200);
  EXPECT_EQ(c.Get("/v1/maps", bearer(kWriter))->status, 200);
}

TEST_F(Routes, AReadOnlyTokenOnAWriteIsForbiddenAndChangesNothing) {
  auto c = harness.raw();
  const std::string bin(32, '\0');
  const auto h = bearer(kReader);
  EXPECT_EQ(error_of(c.Post("/v1/maps", h, R"({"name": "other"})", "application/json")).status, 403);
  EXPECT_EQ(error_of(c.Post("/v1/maps/town/sessions", h, R"({"name": "d2"})", "application/json")).status, 403);
  EXPECT_EQ(error_of(c.Put(session + "/scans/0?stamp=0", h, bin, api::kKittiBinType)).status, 403);
  EXPECT_EQ(error_of(c.Post(session + "/gps", h, R"({"fixes": []})", "application/json")).status, 403);
  EXPECT_EQ(error_of(c.Post(session + "/imu", h, R"({"samples": []})", "application/json")).status, 403);
  const auto finish = error_of(c.Post(session + "/finish", h, "{}", "application/json"));
  EXPECT_EQ(finish.status, 403);
  EXPECT_EQ(finish.error, "forbidden");
  EXPECT_EQ(service.writes, 0);
  EXPECT_EQ(service.maps.size(), 1u);
  EXPECT_TRUE(service.scans.empty());
}

TEST_F(Routes, OpenEndpointsNeedNoToken) {
  auto c = harness.raw();
  const auto health = c.Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(nlohmann::json::parse(health->body)["status"], "ok");
  const auto metrics = c.Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_EQ(metrics->status, 200);
  EXPECT_THAT(metrics->body, HasSubstr("artslam_fake_up 1"));
  EXPECT_THAT(metrics->body, HasSubstr("artslam_http_requests_total{route=\"/healthz\",method=\"GET\",code=\"200\"} 1"));
  EXPECT_EQ(c.Get("/openapi.json")->status, 200);
}

TEST_F(Routes, OversizedBodiesAre413WithAJsonError) {
  auto c = harness.raw();
  const auto h = bearer(kWriter);
  // Over the scan limit, under httplib's (the larger of the two limits).
  const auto scan = error_of(c.Put(session + "/scans/0?stamp=0", h, std::string(64 * 1024 + 16, '\0'), api::kKittiBinType));
  EXPECT_EQ(scan.status, 413);
  EXPECT_EQ(scan.error, "payload_too_large");
  // A JSON body over the JSON limit.
  const std::string big = R"({"name": "x", "pad": ")" + std::string(5000, 'a') + "\"}";
  EXPECT_EQ(error_of(c.Post("/v1/maps", h, big, "application/json")).status, 413);
  // Over httplib's own limit: refused before any handler, still with a JSON body.
  const auto huge = error_of(c.Put(session + "/scans/1?stamp=0", h, std::string(200 * 1024, '\0'), api::kKittiBinType));
  EXPECT_EQ(huge.status, 413);
  EXPECT_EQ(service.writes, 0);
}

TEST_F(Routes, MalformedRequestsAre400NamingWhatIsWrong) {
  auto c = harness.raw();
  const auto h = bearer(kWriter);
  const auto bad_json = error_of(c.Post("/v1/maps", h, "{\"name\": ", "application/json"));
  EXPECT_EQ(bad_json.status, 400);
  EXPECT_THAT(bad_json.detail, HasSubstr("not valid JSON"));
  EXPECT_THAT(error_of(c.Post("/v1/maps", h, "{}", "application/json")).detail, HasSubstr("'name'"));
  EXPECT_THAT(error_of(c.Post("/v1/maps", h, R"({"name": 7})", "application/json")).detail, HasSubstr("not a string"));
  EXPECT_THAT(error_of(c.Post("/v1/maps", h, R"({"name": "../etc"})", "application/json")).detail, HasSubstr("must start"));
  EXPECT_THAT(error_of(c.Post("/v1/maps", h, R"({"name": "a/b"})", "application/json")).detail, HasSubstr("only letters"));
  EXPECT_THAT(error_of(c.Post("/v1/maps", h, R"({"name": "123"})", "application/json")).detail, HasSubstr("all digits"));
  EXPECT_THAT(error_of(c.Post("/v1/maps", h, R"([1, 2])", "application/json")).detail, HasSubstr("expected a JSON object"));
  // Scans: a missing or bad stamp, a body that is no KITTI scan, an unknown format.
  const std::string bin(32, '\0');
  EXPECT_THAT(error_of(c.Put(session + "/scans/0", h, bin, api::kKittiBinType)).detail, HasSubstr("'stamp'"));
  EXPECT_THAT(error_of(c.Put(session + "/scans/0?stamp=abc", h, bin, api::kKittiBinType)).detail, HasSubstr("'stamp'"));
  const auto cut = error_of(c.Put(session + "/scans/3?stamp=0.1", h, std::string(15, '\0'), api::kKittiBinType));
  EXPECT_EQ(cut.status, 400);
  EXPECT_THAT(cut.detail, HasSubstr("scan 3"));
  EXPECT_THAT(cut.detail, HasSubstr("multiple of 16"));
  EXPECT_THAT(error_of(c.Put(session + "/scans/4?stamp=0", h, "VERSION 0.7\nFIELDS x\n", api::kPcdType)).detail,
              HasSubstr("scan 4"));
  EXPECT_EQ(error_of(c.Put(session + "/scans/0?stamp=0", h, bin, "image/png")).status, 415);
  // GPS: a fix without latitude; a bad OXTS line.
  EXPECT_THAT(error_of(c.Post(session + "/gps", h, R"({"fixes": [{"stamp": 1, "lon": 2, "alt": 3}]})",
                              "application/json")).detail,
              HasSubstr("fixes[0]"));
  EXPECT_THAT(error_of(c.Post(session + "/gps", h, "0.5 1 2 3\n", api::kOxtsType)).detail, HasSubstr("OXTS body:1"));
  // Queries: boxes, formats, voxel.
  EXPECT_THAT(error_of(c.Get("/v1/maps/town/points?bbox=1,2,3", h)).detail, HasSubstr("'bbox'"));
  EXPECT_THAT(error_of(c.Get("/v1/maps/town/points?bbox=5,0,1,1", h)).detail, HasSubstr("min > max"));
  EXPECT_THAT(error_of(c.Get("/v1/maps/town/points?bbox_wgs84=10,50,9,51", h)).detail, HasSubstr("antimeridian"));
  EXPECT_THAT(error_of(c.Get("/v1/maps/town/keyframes", h)).detail, HasSubstr("needs 'bbox'"));
  EXPECT_THAT(error_of(c.Get("/v1/maps/town/points?bbox=0,0,1,1&bbox_wgs84=0,0,1,1", h)).detail, HasSubstr("not both"));
  EXPECT_THAT(error_of(c.Get("/v1/maps/town/trajectory?format=csv", h)).detail, HasSubstr("'format'"));
  EXPECT_THAT(error_of(c.Get("/v1/maps/town/export?format=bt&crs=utm", h)).detail, HasSubstr("crs"));
  EXPECT_THAT(error_of(c.Get("/v1/maps/town/points?bbox=0,0,1,1&voxel=-1", h)).detail, HasSubstr("voxel"));
  EXPECT_EQ(service.writes, 0);
}

TEST_F(Routes, UnknownIdsAndRoutesAre404WithAJsonError) {
  auto c = harness.raw();
  const auto h = bearer(kReader);
  EXPECT_EQ(error_of(c.Get("/v1/maps/nowhere", h)).status, 404);
  EXPECT_EQ(error_of(c.Get("/v1/maps/99", h)).status, 404);
  EXPECT_EQ(error_of(c.Get("/v1/maps/town/sessions/nope", h)).status, 404);
  const auto route = error_of(c.Get("/v1/nothing/here", h));
  EXPECT_EQ(route.status, 404);
  EXPECT_THAT(route.detail, HasSubstr("/v1/nothing/here"));
  EXPECT_EQ(error_of(c.Get("/v1/maps/town/sessions/drive1/scans/x1", h)).status, 404);  // seq must be digits
}

TEST_F(Routes, ScansAreStoredOnceAndTheAnswerSaysWhether) {
  auto c = harness.raw();
  const auto h = bearer(kWriter);
  PointCloud cloud;
  cloud.points = {{1, 2, 3}, {4, 5, 6}};
  cloud.intensity = {0.5f, 0.25f};
  std::string bin(32, '\0');
  const float raw[8] = {1, 2, 3, 0.5f, 4, 5, 6, 0.25f};
  std::memcpy(bin.data(), raw, 32);
  const auto first = c.Put(session + "/scans/2?stamp=0.2", h, bin, api::kKittiBinType);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->status, 201);
  EXPECT_EQ(nlohmann::json::parse(first->body)["stored"], true);
  const auto again = c.Put(session + "/scans/2?stamp=0.2", h, bin, api::kKittiBinType);
  EXPECT_EQ(again->status, 200);
  EXPECT_EQ(nlohmann::json::parse(again->body)["stored"], false);
  // A PCD body, named by the format parameter.
  const auto pcd = c.Put(session + "/scans/0?stamp=0&format=pcd", h, api::encode_pcd_binary(cloud), "application/octet-stream");
  EXPECT_EQ(pcd->status, 201);
  const auto& stored = service.scans[{"town", "drive1"}];
  ASSERT_EQ(stored.size(), 2u);
  EXPECT_DOUBLE_EQ(stored.at(2).stamp, 0.2);
  EXPECT_EQ(stored.at(2).cloud->points[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(stored.at(0).cloud->intensity[1], 0.25f);
  // The inventory tells a resumed upload what is missing.
  const auto inv = nlohmann::json::parse(c.Get(session + "/scans", h)->body);
  EXPECT_EQ(inv["received"], 2);
  EXPECT_EQ(inv["missing"], nlohmann::json::parse("[[1, 1], [3, 3]]"));
  EXPECT_EQ(inv["missing_count"], 2);
  EXPECT_EQ(inv["more"], false);
  // Paged: one range a page, from a seq on.
  const auto page = nlohmann::json::parse(c.Get(session + "/scans?limit=1&from=2", h)->body);
  EXPECT_EQ(page["missing"], nlohmann::json::parse("[[3, 3]]"));
  EXPECT_EQ(c.Get(session + "/scans?limit=100000", h)->status, 400);
}

TEST_F(Routes, BackPressureCarriesRetryAfterAndTheClientWaitsAndRetries) {
  service.busy_left = 2;
  auto c = harness.raw();
  const auto r = c.Put(session + "/scans/0?stamp=0", bearer(kWriter), std::string(16, '\0'), api::kKittiBinType);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 429);
  EXPECT_EQ(r->get_header_value("Retry-After"), "1");
  int retries = 0;
  api::ClientOptions o = client_options(harness.url(), kWriter);
  o.on_retry = [&](const std::string& what, double wait) {
    ++retries;
    EXPECT_THAT(what, HasSubstr("inbox full"));
    EXPECT_DOUBLE_EQ(wait, 1.0);
  };
  api::ApiClient client(o);
  const auto put = client.put_scan("town", "drive1", 0, 0.0, std::string(16, '\0'), api::CloudFormat::kKittiBin);
  EXPECT_TRUE(put.stored);
  EXPECT_EQ(retries, 1);  // one 429 was left for the client
}

TEST_F(Routes, TheClientCreatesByNameIdempotentlyAndReportsServerErrors) {
  api::ApiClient client(client_options(harness.url(), kWriter));
  const auto a = client.ensure_map("harbour");
  const auto b = client.ensure_map("harbour");
  EXPECT_EQ(a.id, b.id);
  api::CreateSessionRequest r;
  r.name = "d1";
  r.expected_scans = 10;
  r.config = {"tracker:\n  keyframe_delta_trans: 3.0\n"};
  const auto s1 = client.ensure_session("harbour", r);
  const auto s2 = client.ensure_session("harbour", r);
  EXPECT_EQ(s1.id, s2.id);
  EXPECT_EQ(s1.expected_scans, 10u);
  EXPECT_EQ(client.list_maps().size(), 2u);
  try {
    client.get_session("harbour", "nope");
    FAIL();
  } catch (const api::ApiError& e) {
    EXPECT_EQ(e.status(), 404);
    EXPECT_EQ(e.code(), "not_found");
  }
  api::ApiClient reader(client_options(harness.url(), kReader));
  try {
    reader.ensure_map("other");
    FAIL();
  } catch (const api::ApiError& e) {
    EXPECT_EQ(e.status(), 403);
  }
}

TEST_F(Routes, TheClientGivesUpOnAnUnreachableServerAfterItsBudget) {
  api::ClientOptions o = client_options("http://127.0.0.1:1", kWriter);
  o.retry_budget_s = 0.6;
  o.timeout_s = 1;
  int retries = 0;
  o.on_retry = [&](const std::string&, double) { ++retries; };
  api::ApiClient client(o);
  try {
    client.health();
    FAIL();
  } catch (const api::ApiError& e) {
    EXPECT_EQ(e.code(), "unreachable");
  }
  EXPECT_GE(retries, 1);
}

TEST_F(Routes, GpsAndImuAcceptJsonAndOxtsText) {
  api::ApiClient client(client_options(harness.url(), kWriter));
  GpsFix fix;
  fix.stamp = 1.5;
  fix.latitude = 49;
  fix.longitude = 8.4;
  fix.altitude = 110;
  EXPECT_EQ(client.put_gps("town", "drive1", {fix, fix}), 2u);
  ImuSample s;
  s.stamp = 1.5;
  s.angular_velocity = {0, 0, 0.1};
  s.orientation = Eigen::Quaterniond::Identity();
  EXPECT_EQ(client.put_imu("town", "drive1", {s}), 1u);
  // OXTS text: the stamp, then the 30 values of a packet.
  std::string packet = "49.01 8.43 113.5 0.01 0.02 1.5";
  for (int i = 6; i < 30; ++i) packet += i >= 25 ? " 4" : " 0.1";
  auto c = harness.raw();
  const auto r = c.Post(session + "/gps", bearer(kWriter), "# comment\n" + api::oxts_text_line(2.0, packet), api::kOxtsType);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  ASSERT_EQ(service.gps.size(), 3u);
  EXPECT_DOUBLE_EQ(service.gps[2].stamp, 2.0);
  EXPECT_DOUBLE_EQ(service.gps[2].latitude, 49.01);
  ASSERT_EQ(service.imu.size(), 1u);
  EXPECT_TRUE(service.imu[0].orientation.has_value());
}

TEST_F(Routes, QueriesPassTheirParametersAndAnswerInTheAskedFormat) {
  auto c = harness.raw();
  const auto h = bearer(kReader);
  const auto kf = c.Get("/v1/maps/town/keyframes?bbox=-10,-20,30,40&session=drive1", h);
  ASSERT_EQ(kf->status, 200);
  EXPECT_EQ(nlohmann::json::parse(kf->body)["count"], 1);
  ASSERT_TRUE(service.last_query.enu);
  EXPECT_EQ(service.last_query.enu->min, Eigen::Vector3d(-10, -20, -std::numeric_limits<double>::infinity()));
  EXPECT_EQ(service.last_query.session, "drive1");
  // Points as PCD (the default) load with core's reader; JSON over the point limit is refused.
  const auto pcd = c.Get("/v1/maps/town/points?bbox_wgs84=8.1,48.9,8.2,49.1&voxel=0.5", h);
  ASSERT_EQ(pcd->status, 200);
  EXPECT_EQ(pcd->get_header_value("Content-Type"), api::kPcdType);
  const auto cloud = parse_pcd(pcd->body, "answer");
  ASSERT_EQ(cloud->size(), 5u);
  EXPECT_EQ(cloud->points[4], Eigen::Vector3f(4, 2, 3));
  EXPECT_EQ(cloud->intensity[4], 40.f);
  ASSERT_TRUE(service.last_query.wgs84);
  EXPECT_DOUBLE_EQ(service.last_query.wgs84->north, 49.1);
  EXPECT_DOUBLE_EQ(service.last_query.voxel, 0.5);
  EXPECT_EQ(error_of(c.Get("/v1/maps/town/points?bbox=0,0,1,1&format=json", h)).status, 413);
  // Exports: headers and attachment name pass through.
  const auto ex = c.Get(session + "/export?format=ply&crs=utm&bbox=0,0,10,10", h);
  ASSERT_EQ(ex->status, 200);
  EXPECT_EQ(ex->body, "bytes");
  EXPECT_EQ(ex->get_header_value("X-Test"), "1");
  EXPECT_THAT(ex->get_header_value("Content-Disposition"), HasSubstr("map.ply"));
  EXPECT_EQ(service.last_export.session, "drive1");
  EXPECT_EQ(service.last_export.crs, "utm");
  ASSERT_TRUE(service.last_export.enu);
}

TEST_F(Routes, OpenApiDescribesEveryBoundRoute) {
  const auto doc = nlohmann::json::parse(api::openapi_document());
  EXPECT_EQ(doc["openapi"], "3.0.3");
  std::set<std::string> methods;
  for (const auto& r : harness.routes()) {
    std::string m = r.method;
    for (auto& ch : m) ch = static_cast<char>(std::tolower(ch));
    ASSERT_TRUE(doc["paths"].contains(r.path)) << r.path;
    EXPECT_TRUE(doc["paths"][r.path].contains(m)) << r.method << " " << r.path;
    if (r.access != api::Access::kOpen) {
      EXPECT_TRUE(doc["paths"][r.path][m]["responses"].contains("401")) << r.path;
    }
    methods.insert(r.method + " " + r.path);
  }
  // And nothing is described that is not bound.
  for (const auto& [path, ops] : doc["paths"].items())
    for (const auto& [m, _] : ops.items()) {
      std::string upper = m;
      for (auto& ch : upper) ch = static_cast<char>(std::toupper(ch));
      EXPECT_TRUE(methods.count(upper + " " + path)) << upper << " " << path;
    }
  EXPECT_GE(harness.routes().size(), 20u);
}
