#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "api/auth.hpp"
#include "api/errors.hpp"
#include "api/json_codec.hpp"
#include "api/validation.hpp"

// Codecs of the wire types round-trip; validation names what is wrong; loopback detection.

using namespace artslam;
using ::testing::HasSubstr;

namespace {
std::string invalid(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  } catch (const api::ApiError& e) {
    return std::to_string(e.status()) + " " + e.what();
  }
  return "no error";
}
}  // namespace

TEST(WireTypes, SessionStatusRoundTrips) {
  api::SessionStatus s;
  s.id = 4;
  s.map_id = 2;
  s.map = "town";
  s.name = "drive";
  s.state = "processing";
  s.expected_scans = 60;
  s.scans_received = 60;
  s.scans_processed = 41;
  s.keyframes = 9;
  s.loops = 1;
  s.scans_per_s = 7.5;
  s.error = "";
  const auto back = api::session_status_from_json(api::to_json(s));
  EXPECT_EQ(back.id, 4);
  EXPECT_EQ(back.map, "town");
  EXPECT_EQ(back.state, "processing");
  EXPECT_EQ(back.expected_scans, 60u);
  EXPECT_EQ(back.scans_processed, 41u);
  EXPECT_DOUBLE_EQ(back.scans_per_s, 7.5);
  s.expected_scans.reset();
  EXPECT_FALSE(api::session_status_from_json(api::to_json(s)).expected_scans);
  EXPECT_FALSE(back.placement);
  EXPECT_EQ(back.mode, "map");

  // Many drives, one map: how the session was placed, and its loops to earlier sessions.
  s.mode = "localize";
  s.cross_session_loops = 3;
  api::SessionPlacementView p;
  p.method = "lidar";
  p.keyframe_id = 5;
  p.confirmed_keyframe_id = 7;
  p.map_session_id = 1;
  p.map_keyframe_id = 30;
  p.fitness = 0.074;
  p.overlap = 0.96;
  p.searches = 2;
  p.placed_at = 1.5e9;
  s.placement = p;
  const auto placed = api::session_status_from_json(api::to_json(s));
  EXPECT_EQ(placed.mode, "localize");
  EXPECT_EQ(placed.cross_session_loops, 3u);
  ASSERT_TRUE(placed.placement);
  EXPECT_EQ(placed.placement->method, "lidar");
  EXPECT_EQ(placed.placement->keyframe_id, 5u);
  EXPECT_EQ(placed.placement->confirmed_keyframe_id, 7u);
  EXPECT_EQ(placed.placement->map_session_id, 1);
  EXPECT_EQ(placed.placement->map_keyframe_id, 30u);
  EXPECT_DOUBLE_EQ(*placed.placement->fitness, 0.074);
  EXPECT_EQ(placed.placement->searches, 2u);
  EXPECT_DOUBLE_EQ(placed.placement->placed_at, 1.5e9);
  p = {};
  p.method = "gps";
  s.placement = p;
  const auto gps = api::session_status_from_json(api::to_json(s));
  EXPECT_FALSE(gps.placement->keyframe_id);
  EXPECT_TRUE(api::to_json(s)["placement"]["map_session_id"].is_null());
}

TEST(WireTypes, NewSessionTakesOneOrManyConfigLayersAndADatasetObject) {
  api::CreateSessionRequest r;
  r.name = "d";
  r.config = {"a: 1\n", "b: 2\n"};
  r.dataset = R"({"kind": "kitti_raw", "frames": 60})";
  r.expected_scans = 60;
  const auto back = api::create_session_from_json(api::to_json(r));
  EXPECT_EQ(back.config, r.config);
  EXPECT_EQ(nlohmann::json::parse(back.dataset)["frames"], 60);
  EXPECT_EQ(back.expected_scans, 60u);
  EXPECT_EQ(api::create_session_from_json({{"name", "d"}, {"config", "x: 1\n"}}).config.size(), 1u);
  EXPECT_THAT(invalid([] { api::create_session_from_json({{"name", "d"}, {"config", 3}}); }), HasSubstr("'config'"));
  EXPECT_THAT(invalid([] { api::create_session_from_json({{"name", "d"}, {"dataset", "x"}}); }), HasSubstr("'dataset'"));
  EXPECT_THAT(invalid([] { api::create_session_from_json({{"name", "d"}, {"expected_scans", -3}}); }),
              HasSubstr("'expected_scans'"));
  EXPECT_EQ(back.mode, "map");
  r.mode = "localize";
  EXPECT_EQ(api::create_session_from_json(api::to_json(r)).mode, "localize");
  EXPECT_THAT(invalid([] { api::create_session_from_json({{"name", "d"}, {"mode", "survey"}}); }), HasSubstr("'mode'"));
}

TEST(WireTypes, ImuSamplesRoundTripAndRefuseABadQuaternion) {
  ImuSample s;
  s.stamp = 3.25;
  s.linear_acceleration = {0.1, 0.2, 9.81};
  s.angular_velocity = {0.0, 0.01, 0.3};
  s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  const auto back = api::imu_sample_from_json(api::imu_sample_to_json(s));
  EXPECT_DOUBLE_EQ(back.stamp, 3.25);
  EXPECT_EQ(back.linear_acceleration, s.linear_acceleration);
  EXPECT_TRUE(back.orientation->isApprox(*s.orientation, 1e-15));
  auto j = api::imu_sample_to_json(s);
  j["orientation"] = {2, 0, 0, 0};
  EXPECT_THAT(invalid([&] { api::imu_sample_from_json(j); }), HasSubstr("unit quaternion"));
  j.erase("gyro");
  EXPECT_THAT(invalid([&] { api::imu_sample_from_json(j); }), HasSubstr("'gyro'"));
}

TEST(WireTypes, InventoryAndMapsRoundTrip) {
  api::ScanInventory inv{5, 9, 4, {{1, 1}, {6, 8}}, true};
  const auto back = api::scan_inventory_from_json(api::to_json(inv));
  EXPECT_EQ(back.received, 5u);
  EXPECT_EQ(back.expected, 9u);
  EXPECT_EQ(back.missing_count, 4u);
  EXPECT_EQ(back.missing, inv.missing);
  EXPECT_TRUE(back.more);
  api::MapView m;
  m.id = 7;
  m.name = "harbour";
  m.origin = GeoPoint{49.0, 8.4, 110.0};
  m.sessions = 2;
  const auto mb = api::map_view_from_json(api::to_json(m));
  EXPECT_EQ(mb.name, "harbour");
  ASSERT_TRUE(mb.origin);
  EXPECT_DOUBLE_EQ(mb.origin->longitude, 8.4);
  EXPECT_THAT(invalid([] { api::create_map_from_json({{"name", "x"}, {"origin", {{"latitude", 95}, {"longitude", 0}}}}); }),
              HasSubstr("latitude"));
}

TEST(WireTypes, ValidationNamesTheParameter) {
  EXPECT_NO_THROW(api::validate_name("drive_2011-09-26.0013", "session"));
  EXPECT_THAT(invalid([] { api::validate_name("", "map"); }), HasSubstr("400 map name"));
  EXPECT_THAT(invalid([] { api::validate_name(std::string(65, 'a'), "map"); }), HasSubstr("1 to 64"));
  EXPECT_THAT(invalid([] { api::validate_name("a b", "map"); }), HasSubstr("only letters"));
  EXPECT_TRUE(api::is_id_reference("42"));
  EXPECT_FALSE(api::is_id_reference("4x2"));
  EXPECT_THAT(invalid([] { api::parse_number("1e999", "stamp"); }), HasSubstr("'stamp'"));
  EXPECT_THAT(invalid([] { api::parse_count("-1", "seq"); }), HasSubstr("'seq'"));
  const auto box = api::parse_enu_box("-1,-2,-3,4,5,6", "bbox");
  EXPECT_EQ(box.min, Eigen::Vector3d(-1, -2, -3));
  EXPECT_EQ(box.max, Eigen::Vector3d(4, 5, 6));
  EXPECT_THAT(invalid([] { api::parse_wgs84_box("0,95,1,96", "bbox_wgs84"); }), HasSubstr("±90"));
  EXPECT_EQ(api::parse_trajectory_format("geojson"), api::TrajectoryFormat::kGeoJson);
}

TEST(WireTypes, LoopbackHostsAreRecognised) {
  for (const char* h : {"127.0.0.1", "127.8.9.10", "localhost", "::1"}) EXPECT_TRUE(api::is_loopback_host(h)) << h;
  for (const char* h : {"0.0.0.0", "192.168.1.4", "::", "127.0.0.1.example.com", "128.0.0.1", "example.com"})
    EXPECT_FALSE(api::is_loopback_host(h)) << h;
}

TEST(WireTypes, TokensAreCheckedByRole) {
  api::Tokens t;
  t.read_write = {"writer"};
  t.read_only = {"reader"};
  EXPECT_NO_THROW(api::authorize(t, "Bearer writer", api::Access::kWrite));
  EXPECT_NO_THROW(api::authorize(t, "Bearer reader", api::Access::kRead));
  EXPECT_THAT(invalid([&] { api::authorize(t, "Bearer reader", api::Access::kWrite); }), HasSubstr("403"));
  EXPECT_THAT(invalid([&] { api::authorize(t, "Bearer writ", api::Access::kRead); }), HasSubstr("401"));
  EXPECT_THAT(invalid([&] { api::authorize(t, "Bearer writerx", api::Access::kRead); }), HasSubstr("401"));
  EXPECT_THAT(invalid([&] { api::authorize(t, "", api::Access::kRead); }), HasSubstr("401"));
  EXPECT_NO_THROW(api::authorize(t, "", api::Access::kOpen));
  EXPECT_NO_THROW(api::authorize(api::Tokens{}, "", api::Access::kWrite));  // no tokens: open (loopback only)
}
