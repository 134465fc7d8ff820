#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <nlohmann/json.hpp>

#include "raw_http.hpp"
#include "safety_helpers.hpp"

// Issue 14's findings of an adversarial test, each against the real server on loopback: the request that
// exposed the defect, and what the server must answer now.

using namespace artslam;
using artslam::test::kReadToken;
using artslam::test::kWriteToken;
using artslam::test::raw_request;
using artslam::test::RawConnection;
using ::testing::HasSubstr;
using namespace artslam::test::safety;

namespace {

class ServerHardening : public LoopbackServer {
 protected:
  std::string head(const std::string& method, const std::string& path, const std::string& extra = "") const {
    return method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra + "\r\n";
  }
  static nlohmann::json json_of(const artslam::test::RawAnswer& a) { return nlohmann::json::parse(a.body(), nullptr, false); }
};

// Item 9: a body is not read before the token is checked, nor when its declared size is over the limit; the
// answer comes at once (the body is never sent).
TEST_F(ServerHardening, BodiesAreRefusedOnTheirHeadersBeforeAByteOfThemIsRead) {
  const std::string before = fingerprint(harness.store());
  const std::string put = session + "/scans/1?stamp=0.1";
  for (const auto& [extra, status] : std::vector<std::pair<std::string, int>>{
           {"Content-Type: application/x-kitti-bin\r\nContent-Length: 67108864\r\n", 401},
           {"Authorization: Bearer not-a-token-at-all\r\nContent-Length: 67108864\r\n", 401},
           {"Authorization: Bearer " + kReadToken + "\r\nContent-Length: 67108864\r\n", 403},
           {"Authorization: Bearer " + kWriteToken + "\r\nContent-Length: 67108864\r\n", 413}}) {
    const auto a = raw_request(harness.port(), head("PUT", put, extra), 5.0);
    EXPECT_EQ(a.status(), status) << extra << a.text;
    EXPECT_LT(a.seconds, 1.0) << extra;
    EXPECT_TRUE(json_of(a).contains("error")) << a.body();
  }
  EXPECT_EQ(fingerprint(harness.store()), before);
  // A small body is read and refused by its handler: the connection stays good for the next request.
  RawConnection c(harness.port());
  const std::string body = kitti_body(4);
  c.send(head("PUT", put, "Authorization: Bearer wrong-token-here\r\nContent-Type: application/x-kitti-bin\r\n"
                          "Content-Length: " + std::to_string(body.size()) + "\r\n") + body);
  EXPECT_EQ(c.receive(5.0).status(), 401);
  c.send(head("GET", "/healthz"));
  EXPECT_EQ(c.receive(5.0).status(), 200);
  EXPECT_EQ(fingerprint(harness.store()), before);
}

// Items 14 and 15: a Content-Length that is not one byte count is malformed (and two that differ are how a
// request is smuggled past a proxy): 400 at once, nothing stored.
TEST_F(ServerHardening, AMalformedOrDoubledContentLengthIs400AtOnce) {
  const std::string before = fingerprint(harness.store());
  const std::string auth = "Authorization: Bearer " + kWriteToken + "\r\nContent-Type: application/x-kitti-bin\r\n";
  const std::string body = kitti_body(2);
  for (const std::string& lengths : {std::string("Content-Length: -5\r\n"), std::string("Content-Length: 0x20\r\n"),
                                     std::string("Content-Length: 32, 32\r\n"),
                                     std::string("Content-Length: 32\r\nContent-Length: 16\r\n"),
                                     std::string("Content-Length: 32\r\nContent-Length: 32\r\n"),
                                     std::string("Content-Length: 32\r\nTransfer-Encoding: chunked\r\n")}) {
    const auto a = raw_request(harness.port(), head("PUT", session + "/scans/1?stamp=0.1", auth + lengths) + body, 5.0);
    EXPECT_EQ(a.status(), 400) << lengths << a.text;
    EXPECT_LT(a.seconds, 1.0) << lengths;
    // libmicrohttpd refuses what it cannot frame itself (its own short page); the rest the guard names.
    if (const auto j = json_of(a); j.is_object()) {
      EXPECT_THAT(j.value("detail", ""), HasSubstr("Content-Length")) << a.body();
    }
  }
  EXPECT_EQ(fingerprint(harness.store()), before);
}

// Item 16: a known path with a method it does not have is 405 naming what it allows; OPTIONS lists them; a
// POST without a length is 411.
TEST_F(ServerHardening, OtherMethodsAre405WithAllowAndABodyWithoutLengthIs411) {
  const std::string auth = "Authorization: Bearer " + kWriteToken + "\r\n";
  auto a = raw_request(harness.port(), head("PATCH", session, auth + "Content-Length: 0\r\n"));
  EXPECT_EQ(a.status(), 405) << a.text;
  EXPECT_TRUE(a.has_header("Allow: GET, DELETE, HEAD, OPTIONS")) << a.text;
  a = raw_request(harness.port(), head("DELETE", session + "/scans", auth));
  EXPECT_EQ(a.status(), 405) << a.text;
  EXPECT_TRUE(a.has_header("Allow: GET, HEAD, OPTIONS")) << a.text;
  a = raw_request(harness.port(), head("OPTIONS", session + "/scans/3", ""));
  EXPECT_EQ(a.status(), 204) << a.text;
  EXPECT_TRUE(a.has_header("Allow: PUT, OPTIONS")) << a.text;
  a = raw_request(harness.port(), head("POST", session + "/finish", auth));
  EXPECT_EQ(a.status(), 411) << a.text;
  EXPECT_EQ(json_of(a).value("error", ""), "length_required");
  // Not the API's paths: still 404.
  a = raw_request(harness.port(), head("PATCH", "/v1/nothing/here", auth + "Content-Length: 0\r\n"));
  EXPECT_EQ(a.status(), 404) << a.text;
}

// Item 19: the scheme of an Authorization header is case-insensitive (RFC 9110 §11.1); the token is not.
TEST_F(ServerHardening, TheBearerSchemeIsCaseInsensitiveButTheTokenIsNot) {
  auto c = http();
  for (const std::string scheme : {"bearer", "BEARER", "Bearer", "bEaReR"})
    EXPECT_EQ(c.Get("/v1/maps", {{"Authorization", scheme + " " + kReadToken}})->status, 200) << scheme;
  std::string upper = kReadToken;
  for (auto& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  EXPECT_EQ(c.Get("/v1/maps", {{"Authorization", "Bearer " + upper}})->status, 401);
  EXPECT_EQ(c.Get("/v1/maps", {{"Authorization", "Basic " + kReadToken}})->status, 401);
  EXPECT_EQ(c.Get("/v1/maps", {{"Authorization", "Bearer"}})->status, 401);
}

// Item 13: bytes that are not UTF-8 in a path, a name or a query are 400 with a JSON body (the encoder no
// longer throws inside the error handler), logged and counted.
TEST_F(ServerHardening, BytesThatAreNotUtf8Are400WithAValidJsonBodyAndCounted) {
  const std::string auth = "Authorization: Bearer " + kWriteToken + "\r\n";
  for (const std::string& path : {std::string("/v1/maps/t%FFwn"), std::string("/v1/maps/town?bbox=%C0%AF"),
                                  std::string("/v1/maps/\xff\xfe"), std::string("/v1/maps/town/sessions/%ED%A0%80")}) {
    const auto a = raw_request(harness.port(), head("GET", path, auth));
    EXPECT_EQ(a.status(), 400) << path << a.text;
    const auto j = json_of(a);
    ASSERT_TRUE(j.is_object()) << a.body();
    EXPECT_THAT(j.value("detail", ""), HasSubstr("UTF-8"));
  }
  // A name in a JSON body with a stray byte: the error quotes it escaped.
  auto c = http();
  const auto r = c.Post("/v1/maps", {{"Authorization", "Bearer " + kWriteToken}}, "{\"name\": \"to\\u0000wn\"}",
                        "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_TRUE(nlohmann::json::parse(r->body, nullptr, false).is_object()) << r->body;
  const auto metrics = c.Get("/metrics")->body;
  EXPECT_THAT(metrics, HasSubstr("artslam_http_requests_total{route=\"(unrouted)\",method=\"GET\",code=\"400\"} 4"));
}

}  // namespace

namespace {

Answer post_json(httplib::Client& c, const std::string& path, const std::string& body) {
  return answer(c.Post(path, {{"Authorization", "Bearer " + kWriteToken}}, body, "application/json"));
}

// No answer ever carries SQL or a server path.
void expect_clean(const Answer& a) {
  EXPECT_THAT(a.detail, ::testing::Not(HasSubstr("INSERT")));
  EXPECT_THAT(a.detail, ::testing::Not(HasSubstr("constraint")));
  EXPECT_THAT(a.detail, ::testing::Not(HasSubstr("/tmp")));
}

}  // namespace

// Items 5, 12 and 18: garbage fixes and samples are refused naming the record and the field, so they can no
// longer take a stamp ahead of the real fix (GPS is idempotent per stamp) nor leave a map without an origin.
TEST_F(ServerHardening, GarbageGpsAndImuAre400NamingTheRecordAndTheFieldAndStoreNothing) {
  auto c = http();
  const std::string before = fingerprint(harness.store());
  const auto fix = [](const std::string& fields) {
    return R"({"fixes": [{"stamp": 1.0, "lat": 49.0, "lon": 8.4, "alt": 110.0, "status": "rtk_fixed"},
                         {)" + fields + "}]}";
  };
  for (const auto& [fields, field] : std::vector<std::pair<std::string, std::string>>{
           {R"("stamp": 2.0, "lat": 91, "lon": 8.4, "alt": 110)", "latitude"},
           {R"("stamp": 2.0, "lat": 49, "lon": 999, "alt": 110)", "longitude"},
           {R"("stamp": 2.0, "lat": 49, "lon": 8.4, "alt": 1e308)", "altitude"},
           {R"("stamp": 1e308, "lat": 49, "lon": 8.4, "alt": 110)", "stamp"},
           {R"("stamp": -1, "lat": 49, "lon": 8.4, "alt": 110)", "stamp"},
           {R"("stamp": 2.0, "lat": 49, "lon": 8.4, "alt": 110, "satellites": -5)", "satellites"}}) {
    const auto a = post_json(c, session + "/gps", fix(fields));
    EXPECT_EQ(a.status, 400) << fields << " " << a.detail;
    EXPECT_THAT(a.detail, HasSubstr("fixes[1]")) << fields;
    EXPECT_THAT(a.detail, HasSubstr(field)) << fields;
    expect_clean(a);
  }
  const auto imu = post_json(c, session + "/imu",
                             R"({"samples": [{"stamp": 1.0, "acc": [0, 0, 1e308], "gyro": [0, 0, 0]}]})");
  EXPECT_EQ(imu.status, 400) << imu.detail;
  EXPECT_THAT(imu.detail, HasSubstr("linear_acceleration"));
  // OXTS text: a line of NaN is refused naming the line, not a NOT NULL constraint.
  std::string nan_line = "1.5";
  for (int i = 0; i < 30; ++i) nan_line += " nan";
  for (const char* sensor : {"/gps", "/imu"}) {
    const auto a = answer(c.Post(session + sensor, {{"Authorization", "Bearer " + kWriteToken}}, nan_line + "\n", "text/x-oxts"));
    EXPECT_EQ(a.status, 400) << sensor << " " << a.detail;
    EXPECT_THAT(a.detail, HasSubstr("line 1")) << sensor;
    expect_clean(a);
  }
  EXPECT_EQ(fingerprint(harness.store()), before);
  // The real fix of that stamp is still taken.
  const auto good = c.Post(session + "/gps", {{"Authorization", "Bearer " + kWriteToken}},
                           R"({"fixes": [{"stamp": 2.0, "lat": 49.0, "lon": 8.4, "alt": 110.0, "status": "rtk_fixed"}]})",
                           "application/json");
  ASSERT_TRUE(good);
  EXPECT_EQ(good->status, 200) << good->body;
  EXPECT_EQ(nlohmann::json::parse(good->body)["new"], 1);
}

// Items 6 and 18: geodetic inputs and scan stamps are checked at the API.
TEST_F(ServerHardening, OriginsAndScanStampsOutsideTheirRangesAre400) {
  auto c = http();
  for (const std::string origin : {R"({"latitude": 49, "longitude": 8, "altitude": 1e308})",
                                   R"({"latitude": 95, "longitude": 8, "altitude": 100})",
                                   R"({"latitude": 49, "longitude": -181, "altitude": 100})"}) {
    const auto a = post_json(c, "/v1/maps", R"({"name": "elsewhere", "origin": )" + origin + "}");
    EXPECT_EQ(a.status, 400) << origin << " " << a.detail;
    EXPECT_THAT(a.detail, HasSubstr("origin")) << a.detail;
  }
  EXPECT_EQ(harness.store().find_map("elsewhere"), std::nullopt);
  const std::string before = fingerprint(harness.store());
  for (const std::string stamp : {"1e308", "-1", "0x10", "inf", "nan", "1e400"}) {
    const auto a = answer(c.Put(session + "/scans/5?stamp=" + stamp, {{"Authorization", "Bearer " + kWriteToken}},
                                kitti_body(10), "application/x-kitti-bin"));
    EXPECT_EQ(a.status, 400) << stamp << " " << a.detail;
    EXPECT_THAT(a.detail, HasSubstr("stamp")) << a.detail;
  }
  EXPECT_EQ(fingerprint(harness.store()), before);
}

// Item 7: the dataset description's fields the pipeline reads are checked when the session is created.
TEST_F(ServerHardening, ABadDatasetDescriptionIsTheCreatingRequests400) {
  auto c = http();
  const std::string identity = "[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]";
  for (const auto& [dataset, what] : std::vector<std::pair<std::string, std::string>>{
           {R"({"T_lidar_imu": [1, 2, 3]})", "16 numbers"},
           {R"({"T_lidar_imu": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]})", "rotation"},
           {R"({"T_lidar_imu": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,1,1]})", "last row"},
           {R"({"T_lidar_imu": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,"x"]})", "T_lidar_imu[15]"},
           {R"({"gps_fixes": -3})", "gps_fixes"},
           {R"({"imu_samples": 1e30})", "imu_samples"}}) {
    const auto a = post_json(c, "/v1/maps/town/sessions", R"({"name": "bad", "dataset": )" + dataset + "}");
    EXPECT_EQ(a.status, 400) << dataset << " " << a.detail;
    EXPECT_THAT(a.detail, HasSubstr(what)) << dataset;
    EXPECT_THAT(a.detail, HasSubstr("dataset")) << dataset;
  }
  const auto good = c.Post("/v1/maps/town/sessions", {{"Authorization", "Bearer " + kWriteToken}},
                           R"({"name": "good", "dataset": {"kind": "kitti_raw", "T_lidar_imu": )" + identity +
                               R"(, "gps_fixes": 3}})",
                           "application/json");
  ASSERT_TRUE(good);
  EXPECT_EQ(good->status, 201) << good->body;
}

// Items 1 and 11: absurd counts and seqs are 400 naming the field (never SQL text), and a session that expects
// 10^8 scans and holds one answers its inventory and its finish with ranges, at once.
TEST_F(ServerHardening, HugeSeqsAndCountsAre400AndMissingScansComeAsRanges) {
  auto c = http();
  for (const std::string n : {"9223372036854775807", "18446744073709551615", "100000001"}) {
    const auto a = post_json(c, "/v1/maps/town/sessions", R"({"name": "huge", "expected_scans": )" + n + "}");
    EXPECT_EQ(a.status, 400) << n << " " << a.detail;
    EXPECT_THAT(a.detail, HasSubstr("expected_scans"));
    expect_clean(a);
  }
  for (const std::string seq : {"1000000000000000", "9223372036854775808", "100000000"}) {
    const auto a = answer(c.Put(session + "/scans/" + seq + "?stamp=1", {{"Authorization", "Bearer " + kWriteToken}},
                                kitti_body(10), "application/x-kitti-bin"));
    EXPECT_EQ(a.status, 400) << seq << " " << a.detail;
    EXPECT_THAT(a.detail, HasSubstr("seq"));
    expect_clean(a);
  }
  const auto created = c.Post("/v1/maps/town/sessions", {{"Authorization", "Bearer " + kWriteToken}},
                              R"({"name": "long", "expected_scans": 100000000})", "application/json");
  ASSERT_TRUE(created);
  ASSERT_EQ(created->status, 201) << created->body;
  const std::string long_session = "/v1/maps/town/sessions/long";
  ASSERT_EQ(c.Put(long_session + "/scans/0?stamp=0", {{"Authorization", "Bearer " + kWriteToken}}, kitti_body(10),
                  "application/x-kitti-bin")->status, 201);
  const auto start = std::chrono::steady_clock::now();
  const auto inventory = c.Get(long_session + "/scans", {{"Authorization", "Bearer " + kReadToken}});
  ASSERT_TRUE(inventory);
  ASSERT_EQ(inventory->status, 200) << inventory->body;
  EXPECT_LT(inventory->body.size(), 200u) << inventory->body;
  const auto j = nlohmann::json::parse(inventory->body);
  EXPECT_EQ(j["missing_count"], 99'999'999u);
  EXPECT_EQ(j["missing"], nlohmann::json::parse("[[1, 99999999]]"));
  const auto finish = post_json(c, long_session + "/finish", "{}");
  EXPECT_EQ(finish.status, 409);
  EXPECT_THAT(finish.detail, HasSubstr("99999999 scans are missing (1-99999999)"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
  EXPECT_EQ(c.Get(long_session + "/scans?limit=0", {{"Authorization", "Bearer " + kReadToken}})->status, 400);
}

// Item 17: a finish never declares fewer scans than were sent.
TEST_F(ServerHardening, FinishingWithFewerExpectedScansThanSentIs409) {
  auto c = http();
  for (int seq = 1; seq < 8; ++seq)
    ASSERT_EQ(c.Put(session + "/scans/" + std::to_string(seq) + "?stamp=" + std::to_string(0.1 * seq),
                    {{"Authorization", "Bearer " + kWriteToken}}, kitti_body(10), "application/x-kitti-bin")->status,
              201);
  const auto a = post_json(c, session + "/finish", R"({"expected_scans": 3})");
  EXPECT_EQ(a.status, 409) << a.detail;
  EXPECT_THAT(a.detail, HasSubstr("up to seq 7"));
  EXPECT_EQ(harness.store().get_session(harness.store().find_session(harness.store().find_map("town")->id, "drive")->id).state,
            storage::SessionState::kReceiving);
  const auto ok = c.Post(session + "/finish", {{"Authorization", "Bearer " + kWriteToken}}, R"({"expected_scans": 8})",
                         "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 202) << ok->body;
}

// Item 4: a voxel below the documented minimum is 400 on /points and /export, not 8 points of a map.
TEST_F(ServerHardening, VoxelsBelowTheMinimumAre400) {
  auto c = http();
  const httplib::Headers auth{{"Authorization", "Bearer " + kReadToken}};
  for (const std::string v : {"1e-300", "1e-12", "0.001", "-1", "1e9"}) {
    for (const std::string& path : {"/v1/maps/town/points?bbox=-10,-10,10,10&voxel=" + v,
                                   "/v1/maps/town/export?format=pcd&voxel=" + v}) {
      const auto a = answer(c.Get(path, auth));
      EXPECT_EQ(a.status, 400) << path << " " << a.detail;
      EXPECT_THAT(a.detail, HasSubstr("voxel")) << path;
    }
  }
}

// Item 21: a NUL or a stray byte in a name is quoted escaped, not cut off.
TEST_F(ServerHardening, ANameWithANulIsQuotedWholeInItsError) {
  auto c = http();
  const auto a = post_json(c, "/v1/maps", "{\"name\": \"to\\u0000wn-\\u00ff\"}");
  EXPECT_EQ(a.status, 400);
  EXPECT_THAT(a.detail, HasSubstr("to\\x00wn-\\xc3\\xbf")) << a.detail;
}

// Item 2: 200 slow or silent sockets (a header byte every 0.3 s, or nothing) do not keep /healthz from a new
// client: the server is event-driven, a socket that sends nothing holds no thread.
TEST_F(ServerHardening, HealthzAnswersWithinASecondWhile200SlowSocketsAreOpen) {
  std::vector<std::unique_ptr<RawConnection>> slow, silent;
  for (int i = 0; i < 100; ++i) {
    slow.push_back(std::make_unique<RawConnection>(harness.port()));
    silent.push_back(std::make_unique<RawConnection>(harness.port()));
  }
  const std::string head = "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ";
  std::atomic<bool> done{false};
  std::thread drip([&] {
    for (std::size_t k = 0; !done && k < head.size() + 200; ++k) {
      for (auto& c : slow) c->send(std::string(1, k < head.size() ? head[k] : 'a'));
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  double worst = 0;
  for (int i = 0; i < 10; ++i) {
    httplib::Client c("127.0.0.1", harness.port());
    c.set_connection_timeout(5);
    c.set_read_timeout(5);
    const auto start = std::chrono::steady_clock::now();
    const auto r = c.Get("/healthz");
    worst = std::max(worst, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    ASSERT_TRUE(r) << "attempt " << i;
    EXPECT_EQ(r->status, 200);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  done = true;
  drip.join();
  std::printf("healthz with 200 slow sockets open: worst of 10 %.1f ms\n", 1000 * worst);
  EXPECT_LT(worst, 1.0);
}

// Item 2, the head deadline (http.head_timeout_s): a head that keeps dripping (so it is never idle) and a
// connection that never sends are closed once their head is late; a client sending whole requests keeps its
// connection across several of them, its clock starting again after each answer.
TEST(ServerHeadDeadline, ADrippingHeadIsClosedAtItsDeadlineWholeRequestsKeepTheirConnection) {
  test::TempDir dir;
  test::FakeRunnerControl control;
  auto config = test::test_config(dir / "store.db");
  config.http.head_timeout_s = 2;
  config.http.read_timeout_s = 30;
  test::AppHarness harness(config, control);
  RawConnection drip(harness.port()), silent(harness.port()), good(harness.port());
  const std::string head = "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ";
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  double drip_closed_at = -1;
  int good_answers = 0;
  for (std::size_t k = 0; elapsed() < 7.0; ++k) {
    if (drip_closed_at < 0) {
      drip.send(std::string(1, k < head.size() ? head[k] : 'a'));
      if (drip.receive(0.2).closed) drip_closed_at = elapsed();
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    if (k % 7 == 0) {  // a whole request every ~1.4 s on one kept-alive connection
      ASSERT_TRUE(good.send("GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")) << "at " << elapsed() << " s";
      const auto a = good.receive(3.0);
      ASSERT_EQ(a.status(), 200) << "request " << good_answers << " at " << elapsed() << " s: " << a.text;
      ASSERT_FALSE(a.closed);
      ++good_answers;
    }
  }
  EXPECT_GE(good_answers, 4);
  ASSERT_GT(drip_closed_at, 0) << "the dripping head was never closed";
  EXPECT_GT(drip_closed_at, 1.5);  // not before its deadline (2 s; swept every second)
  EXPECT_LT(drip_closed_at, 4.5);
  EXPECT_TRUE(silent.receive(0.5).closed) << "a connection that never sent a head outlived its deadline";
  std::printf("dripping head closed after %.1f s (head_timeout_s 2); %d whole requests on one connection\n",
              drip_closed_at, good_answers);
}
