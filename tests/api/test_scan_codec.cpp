// The compact scan body (issue 15, item 6): coordinates within half a quantum and in the scan's order,
// intensity and per-point time exact, a fraction of a KITTI .bin, damaged bodies named; and the wire:
// the server lists it, a client's compact upload arrives as the same cloud.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "api/bodies.hpp"
#include "api/client.hpp"
#include "api/scan_codec.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/io_error.hpp"
#include "api/errors.hpp"
#include "http_headers.hpp"
#include "route_harness.hpp"

using namespace artslam;
using ::testing::HasSubstr;

namespace {

// A scan-like cloud: rings of points around the sensor, as a spinning LiDAR gives them, with 8-bit-like
// intensities (a few distinct floats) and per-point times across a 0.1 s sweep.
PointCloud ring_cloud(std::size_t n, unsigned seed, bool wide_intensity = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> range(3.0f, 60.0f), jitter(-0.02f, 0.02f);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    const float azimuth = 6.2831853f * static_cast<float>(i % 2000) / 2000.0f;
    const float elevation = -0.4f + 0.02f * static_cast<float>(i / 2000 % 32);
    const float r = range(rng) * 0.1f + 10.0f + jitter(rng);
    c.points.emplace_back(r * std::cos(elevation) * std::cos(azimuth), r * std::cos(elevation) * std::sin(azimuth),
                          r * std::sin(elevation));
    const float raw = static_cast<float>(rng() % (wide_intensity ? 60000 : 100));
    c.intensity.push_back(wide_intensity ? raw : raw / 100.0f);
    c.time.push_back(0.1f * static_cast<float>(i % 2000) / 2000.0f);
  }
  return c;
}

std::string error_of(const std::string& body) {
  try {
    api::decode_compact_scan(body, "scan 7");
  } catch (const IoError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(CompactScan, KeepsOrderIntensityAndTimeAndEachCoordinateWithinHalfAQuantum) {
  for (const bool wide : {false, true}) {  // intensity as a palette, and as byte planes
    const PointCloud c = ring_cloud(20000, 3, wide);
    for (const double quantum : {0.001, 0.01}) {
      api::CompactScanOptions o;
      o.quantum = quantum;
      const auto d = api::decode_compact_scan(api::encode_compact_scan(c, o), "scan");
      ASSERT_EQ(d->size(), c.size());
      double worst = 0;
      for (std::size_t i = 0; i < c.size(); ++i) worst = std::max(worst, (d->points[i] - c.points[i]).cast<double>().cwiseAbs().maxCoeff());
      EXPECT_LE(worst, quantum / 2 + 1e-5) << quantum;
      EXPECT_GT(worst, quantum / 10) << "the coordinates are quantised";
      EXPECT_EQ(d->intensity, c.intensity);
      EXPECT_EQ(d->time, c.time);
    }
  }
  // A cloud on the 1 mm grid already (KITTI's scans are) comes back bit for bit.
  PointCloud grid;
  for (int i = 0; i < 5000; ++i)
    grid.points.emplace_back(static_cast<float>(i % 97 * 0.013 - 0.6), static_cast<float>(i * 0.001 - 2.5), static_cast<float>(-1.731));
  const auto g = api::decode_compact_scan(api::encode_compact_scan(grid), "grid");
  EXPECT_EQ(g->points, grid.points);
  EXPECT_FALSE(g->has_intensity());
  EXPECT_FALSE(g->has_time());
  // Empty; and what cannot be coded.
  EXPECT_EQ(api::decode_compact_scan(api::encode_compact_scan(PointCloud{}), "empty")->size(), 0u);
  PointCloud bad = grid;
  bad.points[3].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(api::encode_compact_scan(bad), std::invalid_argument);
  api::CompactScanOptions coarse;
  coarse.quantum = 1.0;
  EXPECT_THROW(api::encode_compact_scan(grid, coarse), std::invalid_argument);
}

// A KITTI-like scan (x y z intensity, no per-point time): 64 rings over a street, ranges that change
// smoothly along a ring with centimetre noise, 100 intensity levels.
TEST(CompactScan, IsAFractionOfAKittiBin) {
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  PointCloud c;
  for (int ring = 0; ring < 64; ++ring)
    for (int k = 0; k < 1800; ++k) {
      const float az = 6.2831853f * static_cast<float>(k) / 1800.0f, el = -0.43f + 0.0075f * static_cast<float>(ring);
      // A street: walls 8 m to each side, the ground 1.7 m below; the nearer surface is hit.
      const float to_wall = 8.0f / std::max(0.05f, std::abs(std::sin(az))), to_ground = el < 0 ? 1.7f / -std::sin(el) : 1e9f;
      const float r = std::min({to_wall / std::cos(el), to_ground, 80.0f}) + noise(rng);
      c.points.emplace_back(r * std::cos(el) * std::cos(az), r * std::cos(el) * std::sin(az), r * std::sin(el));
      c.intensity.push_back(static_cast<float>(rng() % 100) / 100.0f);
    }
  const std::size_t bin = kitti_bin_bytes(c).size(), compact = api::encode_compact_scan(c).size();
  std::printf("compact scan: %zu bytes for %zu points (%.2f B/pt), %.1f %% of its .bin\n", compact, c.size(),
              static_cast<double>(compact) / static_cast<double>(c.size()), 100.0 * static_cast<double>(compact) / static_cast<double>(bin));
  EXPECT_LT(compact * 3, bin);
}

TEST(CompactScan, DamagedBodiesAreErrorsNamingTheScan) {
  const std::string good = api::encode_compact_scan(ring_cloud(3000, 9));
  EXPECT_THAT(error_of("ASC"), HasSubstr("scan 7: not a compact scan"));
  EXPECT_THAT(error_of("XXXX" + good.substr(4)), HasSubstr("not a compact scan"));
  EXPECT_THAT(error_of(good.substr(0, good.size() - 10)), HasSubstr("scan 7: compact scan"));
  std::string version = good;
  version[4] = 9;
  EXPECT_THAT(error_of(version), HasSubstr("version 9"));
  std::string count = good;
  count[8] ^= 0x01;  // one point more or less than the payload holds
  EXPECT_THAT(error_of(count), HasSubstr("scan 7: compact scan"));
  std::string size = good;
  size[20] ^= 0x10;
  EXPECT_THAT(error_of(size), HasSubstr("scan 7: compact scan"));
  std::string flags = good;
  flags[5] = static_cast<char>(0x40);
  EXPECT_THAT(error_of(flags), HasSubstr("unknown flags"));
  // Through the scan body decoder: a 400 naming the seq.
  try {
    api::decode_scan_body(good.substr(0, 40), api::CloudFormat::kCompact, 7, 0.0);
    FAIL();
  } catch (const api::ApiError& e) {
    EXPECT_EQ(e.status(), 400);
    EXPECT_THAT(e.what(), HasSubstr("scan 7"));
  }
}

class CompactRoutes : public test::FakeServiceRoutes {};

TEST_F(CompactRoutes, TheServerListsCompactScansAndAClientsCompactUploadArrivesAsTheSameCloud) {
  api::ClientOptions o;
  o.url = harness.url();
  o.token = test::kWriter;
  api::ApiClient client(o);
  const auto types = client.health().scan_types;
  EXPECT_THAT(types, testing::Contains(std::string(api::kCompactScanType)));
  const PointCloud c = ring_cloud(3000, 11);
  const auto put = client.put_scan("town", "drive1", 0, 0.5, api::encode_compact_scan(c), api::CloudFormat::kCompact);
  EXPECT_TRUE(put.stored);
  const auto& stored = service.scans.at({"town", "drive1"}).at(0);
  ASSERT_EQ(stored.cloud->size(), c.size());
  EXPECT_EQ(stored.cloud->intensity, c.intensity);
  EXPECT_EQ(stored.cloud->time, c.time);
  EXPECT_LT((stored.cloud->points[100] - c.points[100]).norm(), 1e-3);
  // ?format=compact says it when the Content-Type does not.
  auto raw = harness.raw();
  const auto r = raw.Put(session + "/scans/1?stamp=0.6&format=compact", test::bearer(test::kWriter), api::encode_compact_scan(c),
                         "application/octet-stream");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 201) << r->body;
}

// A PCD body uploaded as it was exported from a Hesai bag: its absolute point times become times from the stamp
// the upload gives the scan.
TEST(ScanBodies, APcdBodysAbsolutePointTimesCountFromTheUploadsStamp) {
  const std::string body =
      "VERSION 0.7\nFIELDS x y z timestamp\nSIZE 4 4 4 8\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 0 0 1700000000.00\n0 1 0 1700000000.08\n";
  const auto upload = api::decode_scan_body(body, api::CloudFormat::kPcd, 3, 1700000000.05);
  ASSERT_TRUE(upload.cloud->has_time());
  EXPECT_NEAR(upload.cloud->time[0], -0.05, 1e-6);
  EXPECT_NEAR(upload.cloud->time[1], 0.03, 1e-6);
}
