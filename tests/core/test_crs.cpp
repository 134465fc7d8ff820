#include <gtest/gtest.h>

#include "core/geo/crs.hpp"
#include "core/geo/local_crs.hpp"
#include "geo_helpers.hpp"

using namespace artslam;
using artslam::test::ecef_closed_form;
using artslam::test::utm_kruger;

TEST(Crs, UtmZoneEpsgAndNameComeFromTheOrigin) {
  const Crs karlsruhe = utm_crs({49.0, 8.4, 110.0});
  EXPECT_EQ(karlsruhe.kind, CrsKind::kUtm);
  EXPECT_EQ(karlsruhe.zone, 32);
  EXPECT_TRUE(karlsruhe.northp);
  EXPECT_EQ(karlsruhe.epsg, 32632);
  EXPECT_EQ(karlsruhe.name, "WGS 84 / UTM zone 32N");
  const Crs sydney = utm_crs({-33.87, 151.21, 40.0});
  EXPECT_EQ(sydney.zone, 56);
  EXPECT_FALSE(sydney.northp);
  EXPECT_EQ(sydney.epsg, 32756);
  EXPECT_EQ(sydney.name, "WGS 84 / UTM zone 56S");
  // The standard exceptions: south-west Norway is 32V (not 31), Svalbard at 10°E is 33X (not 32).
  EXPECT_EQ(utm_crs({60.5, 5.0, 0.0}).zone, 32);
  EXPECT_EQ(utm_crs({78.0, 10.0, 0.0}).zone, 33);
  EXPECT_EQ(ecef_crs().epsg, 4978);
  EXPECT_EQ(enu_crs().epsg, 0);
  EXPECT_THROW(utm_crs({85.0, 10.0, 0.0}), std::invalid_argument);   // polar cap: UPS, not UTM
  EXPECT_THROW(utm_crs({-81.0, 10.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(utm_zone_crs(61, true), std::invalid_argument);
  EXPECT_EQ(parse_enum<CrsKind>("UTM"), CrsKind::kUtm);
  EXPECT_EQ(to_string(CrsKind::kEcef), "ecef");
}

TEST(Crs, UtmMatchesKnownAnswers) {
  // GeographicLib's documented example (GeoConvert: "33.3 44.4" -> "38n 444140.54 3684706.36", Baghdad).
  const Eigen::Vector3d baghdad = geodetic_to_crs({33.3, 44.4, 0.0}, utm_crs({33.3, 44.4, 0.0}));
  EXPECT_NEAR(baghdad.x(), 444140.54, 0.01);
  EXPECT_NEAR(baghdad.y(), 3684706.36, 0.01);
  // Krüger's series, computed independently, at the test origins; heights pass through unchanged.
  for (const GeoPoint g : {GeoPoint{49.0, 8.4, 110.0}, GeoPoint{-33.87, 151.21, 40.0}, GeoPoint{48.5, 11.97, 500.0},
                           GeoPoint{0.02, 30.0, 12.0}}) {
    const Crs crs = utm_crs(g);
    const Eigen::Vector3d utm = geodetic_to_crs(g, crs);
    const Eigen::Vector2d expected = utm_kruger(g.latitude, g.longitude, crs.zone, crs.northp);
    EXPECT_NEAR(utm.x(), expected.x(), 1e-3) << g.latitude;
    EXPECT_NEAR(utm.y(), expected.y(), 1e-3) << g.latitude;
    EXPECT_DOUBLE_EQ(utm.z(), g.altitude);
  }
  // 8.4°E is 0.6° west of zone 32's central meridian (9°E): easting below 500 km.
  EXPECT_LT(geodetic_to_crs({49.0, 8.4, 0.0}, utm_crs({49.0, 8.4, 0.0})).x(), 500000.0);
}

TEST(Crs, UtmZoneAndHemisphereAreForcedForEveryPoint) {
  // A point 0.05° east of the 12°E border is in zone 33 by the standard rules; the map's zone (32) is kept.
  const Crs zone32 = utm_crs({48.5, 11.97, 0.0});
  ASSERT_EQ(zone32.zone, 32);
  ASSERT_EQ(utm_crs({48.5, 12.05, 0.0}).zone, 33);
  const Eigen::Vector3d east = geodetic_to_crs({48.5, 12.05, 0.0}, zone32);
  EXPECT_NEAR(east.x(), utm_kruger(48.5, 12.05, 32, true).x(), 1e-3);
  EXPECT_GT(east.x(), 700000.0);  // beyond zone 32's usual eastings, continuous across the border
  const GeoPoint back = crs_to_geodetic(east, zone32);
  EXPECT_NEAR(back.longitude, 12.05, 1e-10);
  // South of the equator in a northern map: the northing continues below zero instead of jumping 10 000 km.
  const Crs north = utm_crs({0.02, 30.0, 0.0});
  ASSERT_TRUE(north.northp);
  const Eigen::Vector3d south = geodetic_to_crs({-0.02, 30.0, 0.0}, north);
  EXPECT_NEAR(south.y(), utm_kruger(-0.02, 30.0, 36, true).y(), 1e-3);
  EXPECT_LT(south.y(), 0.0);
  EXPECT_NEAR(crs_to_geodetic(south, north).latitude, -0.02, 1e-10);
}

TEST(Crs, EcefMatchesKnownAnswers) {
  const Eigen::Vector3d zero = geodetic_to_crs({0.0, 0.0, 0.0}, ecef_crs());
  EXPECT_LT((zero - Eigen::Vector3d(6378137.0, 0, 0)).norm(), 1e-6);
  EXPECT_LT((geodetic_to_crs({0.0, 90.0, 0.0}, ecef_crs()) - Eigen::Vector3d(0, 6378137.0, 0)).norm(), 1e-6);
  EXPECT_NEAR(geodetic_to_crs({90.0, 0.0, 0.0}, ecef_crs()).z(), 6356752.314245, 1e-5);  // the polar radius b
  const Eigen::Vector3d ka = geodetic_to_crs({49.0, 8.4, 110.0}, ecef_crs());
  EXPECT_LT((ka - ecef_closed_form(49.0, 8.4, 110.0)).norm(), 1e-6);
  const GeoPoint back = crs_to_geodetic(ka, ecef_crs());
  EXPECT_NEAR(back.latitude, 49.0, 1e-11);
  EXPECT_NEAR(back.longitude, 8.4, 1e-11);
  EXPECT_NEAR(back.altitude, 110.0, 1e-6);
}

TEST(CrsTransform, EcefIsTheEnuFrameMovedToTheEarthCentre) {
  // At (0°, 0°, 0 m) east is +Y, north is +Z and up is +X.
  const CrsTransform t(EnuFrame({0.0, 0.0, 0.0}), CrsKind::kEcef);
  EXPECT_LT((t.from_enu({0, 0, 0}) - Eigen::Vector3d(6378137.0, 0, 0)).norm(), 1e-6);
  EXPECT_LT((t.from_enu({1, 0, 0}) - Eigen::Vector3d(6378137.0, 1, 0)).norm(), 1e-6);
  EXPECT_LT((t.from_enu({0, 1, 0}) - Eigen::Vector3d(6378137.0, 0, 1)).norm(), 1e-6);
  EXPECT_LT((t.from_enu({0, 0, 1}) - Eigen::Vector3d(6378138.0, 0, 0)).norm(), 1e-6);
  // Far from the origin too, the rigid transform equals the geodetic path (ENU -> lat/lon/h -> ECEF).
  const EnuFrame ka({49.0, 8.4, 110.0});
  const CrsTransform k(ka, CrsKind::kEcef);
  for (const auto& p : test::spread_points(5000.0, 20)) {
    const auto g = ka.to_geodetic(p);
    EXPECT_LT((k.from_enu(p) - ecef_closed_form(g.latitude, g.longitude, g.altitude)).norm(), 1e-6);
    EXPECT_LT((k.to_enu(k.from_enu(p)) - p).norm(), 1e-8);
  }
}

TEST(CrsTransform, UtmRoundTripAndKnownAnswers) {
  const EnuFrame frame({49.0, 8.4, 110.0});
  const CrsTransform t(frame, CrsKind::kUtm);
  EXPECT_EQ(t.crs().epsg, 32632);
  const Eigen::Vector2d origin = utm_kruger(49.0, 8.4, 32, true);
  EXPECT_LT((t.from_enu({0, 0, 0}).head<2>() - origin).norm(), 1e-3);
  EXPECT_NEAR(t.from_enu({0, 0, 0}).z(), 110.0, 1e-6);
  for (const auto& p : test::spread_points(5000.0, 50)) {
    const Eigen::Vector3d utm = t.from_enu(p);
    const auto g = frame.to_geodetic(p);
    EXPECT_LT((utm.head<2>() - utm_kruger(g.latitude, g.longitude, 32, true)).norm(), 1e-3);
    EXPECT_NEAR(utm.z(), g.altitude, 1e-9);  // ellipsoidal height, not the ENU up
    EXPECT_LT((t.to_enu(utm) - p).norm(), 1e-6);
  }
  EXPECT_THROW(geodetic_to_crs({49.0, 8.4, 0.0}, enu_crs()), std::invalid_argument);
}

// The local expansion of a CRS transform (core/geo/local_crs.hpp) against the exact one: UTM near and far from the
// central meridian, north and south, over a keyframe's reach.
TEST(LocalCrs, AgreesWithTheExactTransformToAMicrometreOverAKeyframesReach) {
  for (const GeoPoint origin : {GeoPoint{45.4642, 9.19, 122.0}, GeoPoint{60.1, 26.9, 10.0}, GeoPoint{-33.9, 18.4, 5.0}}) {
    const CrsTransform utm(EnuFrame(origin), CrsKind::kUtm);
    for (const Eigen::Vector3d centre : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2500, -1800, 30)}) {
      const LocalCrs local(utm, centre);
      double worst = 0;
      for (int i = -5; i <= 5; ++i)
        for (int j = -5; j <= 5; ++j)
          for (int k = -1; k <= 1; ++k) {
            const Eigen::Vector3d p = centre + Eigen::Vector3d(20.0 * i, 20.0 * j, 15.0 * k);
            worst = std::max(worst, (local.from_enu(p) - utm.from_enu(p)).cwiseAbs().maxCoeff());
          }
      EXPECT_LT(worst, 1e-6) << "origin " << origin.latitude << ", " << origin.longitude << ", centre "
                             << centre.transpose();
    }
  }
}
