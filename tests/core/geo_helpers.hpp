#pragma once
// Independent answers for the CRS tests: closed forms written from the textbook formulas, not GeographicLib.
#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace artslam::test {

inline constexpr double kWgs84A = 6378137.0, kWgs84F = 1 / 298.257223563;

// UTM by Krüger's series to third order in n (Karney 2011, eq. 35; the Wikipedia "Universal Transverse
// Mercator" formulas). The series error is ~n^4 a ≈ 2e-5 m, far below the tests' millimetre.
inline Eigen::Vector2d utm_kruger(double lat_deg, double lon_deg, int zone, bool north) {
  const double n = kWgs84F / (2 - kWgs84F), k0 = 0.9996;
  const double A = kWgs84A / (1 + n) * (1 + n * n / 4 + n * n * n * n / 64);
  const double alpha[3] = {n / 2 - 2 * n * n / 3 + 5 * n * n * n / 16, 13 * n * n / 48 - 3 * n * n * n / 5,
                           61 * n * n * n / 240};
  const double deg = std::numbers::pi / 180;
  const double phi = lat_deg * deg, dl = lon_deg * deg - (6.0 * zone - 183.0) * deg;
  const double c = 2 * std::sqrt(n) / (1 + n);
  const double t = std::sinh(std::atanh(std::sin(phi)) - c * std::atanh(c * std::sin(phi)));
  const double xi = std::atan(t / std::cos(dl)), eta = std::atanh(std::sin(dl) / std::sqrt(1 + t * t));
  double E = eta, N = xi;
  for (int j = 1; j <= 3; ++j) {
    E += alpha[j - 1] * std::cos(2 * j * xi) * std::sinh(2 * j * eta);
    N += alpha[j - 1] * std::sin(2 * j * xi) * std::cosh(2 * j * eta);
  }
  return {500000.0 + k0 * A * E, (north ? 0.0 : 10000000.0) + k0 * A * N};
}

// Geodetic to ECEF, the closed form (prime vertical radius N).
inline Eigen::Vector3d ecef_closed_form(double lat_deg, double lon_deg, double h) {
  const double deg = std::numbers::pi / 180, e2 = kWgs84F * (2 - kWgs84F);
  const double phi = lat_deg * deg, lam = lon_deg * deg;
  const double N = kWgs84A / std::sqrt(1 - e2 * std::sin(phi) * std::sin(phi));
  return {(N + h) * std::cos(phi) * std::cos(lam), (N + h) * std::cos(phi) * std::sin(lam),
          (N * (1 - e2) + h) * std::sin(phi)};
}

// ENU points up to ±extent m horizontally (the corners included) and ±50 m in height.
inline std::vector<Eigen::Vector3d> spread_points(double extent, int n, unsigned seed = 7) {
  std::vector<Eigen::Vector3d> pts = {{0, 0, 0},           {extent, extent, 30},   {-extent, -extent, -20},
                                      {extent, -extent, 5}, {-extent, extent, 50}, {extent, 0, 0}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-extent, extent), z(-50, 50);
  for (int i = 0; i < n; ++i) pts.emplace_back(xy(rng), xy(rng), z(rng));
  return pts;
}

}  // namespace artslam::test
