#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/geo/enu_frame.hpp"
#include "core/geo/gps_screen.hpp"

using namespace artslam;

namespace {
// A drive east at 10 m/s, one fix a second, from a fixed origin.
std::vector<GpsFix> drive(int n) {
  const EnuFrame frame({45.0, 9.0, 120.0});
  std::vector<GpsFix> fixes;
  for (int i = 0; i < n; ++i) {
    const GeoPoint g = frame.to_geodetic({10.0 * i, 0.0, 0.0});
    GpsFix f;
    f.stamp = i;
    f.latitude = g.latitude, f.longitude = g.longitude, f.altitude = g.altitude;
    f.status = GpsStatus::kDifferential;
    fixes.push_back(f);
  }
  return fixes;
}
}  // namespace

TEST(GpsScreen, InjectedFaultsAreRejectedAndCounted) {
  auto fixes = drive(30);
  fixes[3].latitude = std::numeric_limits<double>::quiet_NaN();
  fixes[5].latitude = fixes[5].longitude = 0.0;
  fixes[7].status = GpsStatus::kNoFix;
  fixes[9].status = GpsStatus::kInvalid;
  fixes[12].latitude += 0.005;  // ~555 m north: a jump of hundreds of metres
  fixes[20].longitude = 400;    // out of range
  GpsScreenStats stats;
  std::vector<std::string> warnings;
  const auto ok = screen_gps(fixes, 100.0, &stats, &warnings);
  EXPECT_EQ(stats.nonfinite, 2u);
  EXPECT_EQ(stats.zero, 1u);
  EXPECT_EQ(stats.bad_status, 2u);
  EXPECT_EQ(stats.jumps, 1u);
  EXPECT_EQ(stats.accepted, 24u);
  EXPECT_EQ(ok.size(), 24u);
  EXPECT_EQ(warnings.size(), 6u);
  for (const auto& f : ok) EXPECT_TRUE(std::isfinite(f.latitude));
}

TEST(GpsScreen, ABadFirstFixDoesNotPoisonTheTrack) {
  auto fixes = drive(20);
  fixes[0].latitude += 0.01;  // the very first fix 1.1 km off
  GpsScreenStats stats;
  const auto ok = screen_gps(fixes, 100.0, &stats);
  // Fixes 1..3 agree with each other and outvote the first: the track re-anchors there.
  ASSERT_EQ(ok.size(), 19u);
  EXPECT_EQ(stats.jumps, 1u);
  EXPECT_DOUBLE_EQ(ok.front().stamp, 1.0);
  // A single wild fix in the middle is dropped, and steady motion never counts as a jump.
  auto later = drive(20);
  later[10].longitude += 0.02;
  const auto ok2 = screen_gps(later, 100.0, &stats);
  EXPECT_EQ(ok2.size(), 19u);
  EXPECT_EQ(stats.jumps, 1u);
}

// Causal screening: fix by fix, it decides as the whole-drive screen does, holding back only a few fixes.
TEST(GpsScreen, PushedOneByOneItAgreesWithTheWholeDriveAndHoldsBackLittle) {
  auto fixes = drive(60);
  fixes[0].latitude += 0.01;            // outvoted by the next three
  fixes[10].status = GpsStatus::kNoFix;
  fixes[20].longitude += 0.02;          // a single wild fix
  for (int i = 40; i < 43; ++i) fixes[static_cast<std::size_t>(i)].latitude += 0.01;  // the track moves: re-anchors
  GpsScreenStats batch_stats;
  std::vector<std::string> batch_warnings;
  const auto batch = screen_gps(fixes, 100.0, &batch_stats, &batch_warnings);

  GpsScreen screen(100.0);
  std::vector<GpsFix> incremental;
  std::size_t most_held = 0, pushed = 0;
  for (const auto& f : fixes) {
    for (const auto& a : screen.push(f)) incremental.push_back(a);
    ++pushed;
    // Every fix at or before decided_until() is out (or rejected); only the last few can still be waiting.
    EXPECT_LE(screen.decided_until(), f.stamp);
    std::size_t undecided = 0;
    for (std::size_t i = 0; i < pushed; ++i) undecided += fixes[i].stamp > screen.decided_until();
    most_held = std::max(most_held, undecided);
  }
  for (const auto& a : screen.flush()) incremental.push_back(a);
  ASSERT_EQ(incremental.size(), batch.size());
  for (std::size_t i = 0; i < batch.size(); ++i) EXPECT_EQ(incremental[i].stamp, batch[i].stamp) << i;
  EXPECT_EQ(screen.stats().accepted, batch_stats.accepted);
  EXPECT_EQ(screen.stats().jumps, batch_stats.jumps);
  EXPECT_EQ(screen.warnings().size(), batch_warnings.size());
  EXPECT_LE(most_held, 3u);
  EXPECT_EQ(batch.size(), 57u);  // 60 less the outvoted first, the no-fix and the wild one; both re-anchors kept
}
