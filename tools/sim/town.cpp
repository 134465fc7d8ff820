#include "tools/sim/town.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

namespace artslam::sim {

namespace {

using Vec2 = Eigen::Vector2d;
using Idx = Eigen::Vector2i;

// A deterministic number in [0, 1) from the seed and a key: street spacings must not depend on the
// order in which they are asked for.
double hash01(std::uint64_t seed, std::uint64_t a, std::int64_t b) {
  std::uint64_t x = seed * 0x9E3779B97F4A7C15ULL ^ (a + 0x632BE59BD9B4E019ULL) * 0xBF58476D1CE4E5B9ULL ^
                    static_cast<std::uint64_t>(b) * 0x94D049BB133111EBULL;
  x ^= x >> 31, x *= 0xD6E8FEB86659FD93ULL, x ^= x >> 32, x *= 0xD6E8FEB86659FD93ULL, x ^= x >> 32;
  return static_cast<double>(x >> 11) * 0x1.0p-53;
}

// The town is built axis-aligned and turned by theta about the origin.
Vec2 rotate(const Vec2& p, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * p.x() - s * p.y(), s * p.x() + c * p.y()};
}

class Grid {
 public:
  Grid(std::uint64_t seed, double block) : seed_(seed), block_(block) {}
  double spacing(int axis, int i) const { return block_ * (0.75 + 0.55 * hash01(seed_, 100 + axis, i)); }
  double line(int axis, int i) const {
    double p = 0;
    if (i > 0)
      for (int k = 0; k < i; ++k) p += spacing(axis, k);
    else
      for (int k = i; k < 0; ++k) p -= spacing(axis, k);
    return p;
  }
  Vec2 at(const Idx& ij) const { return {line(0, ij.x()), line(1, ij.y())}; }

 private:
  std::uint64_t seed_;
  double block_;
};

double polyline_length(const Grid& g, const std::vector<Idx>& pts) {
  double len = 0;
  for (std::size_t i = 1; i < pts.size(); ++i) len += (g.at(pts[i]) - g.at(pts[i - 1])).norm();
  return len;
}

// Loop: a lap of a 2x1-block rectangle, then its first street again (a revisit in the same direction),
// the middle street, and the lap's last two streets driven the other way (a revisit from the opposite
// direction); further laps if the drive is longer.
const std::vector<Idx> kLoopBase = {{0, 0}, {2, 0}, {2, 1}, {0, 1}, {0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 0}};

std::vector<Idx> loop_pattern(const Grid& g, double length) {
  std::vector<Idx> p = kLoopBase;
  const Idx lap[] = {{0, 0}, {0, 1}, {2, 1}, {2, 0}};  // clockwise, continuing from (2, 0)
  for (int k = 0; polyline_length(g, p) < length; ++k) p.push_back(lap[k % 4]);
  return p;
}

// A staircase east and north: never comes back.
std::vector<Idx> staircase_pattern(const Grid& g, double length, std::mt19937_64& rng, int max_east) {
  std::vector<Idx> p = {{0, 0}};
  std::uniform_int_distribution<int> east(1, max_east), north(1, 2);
  for (bool go_east = true; polyline_length(g, p) < length; go_east = !go_east) {
    Idx next = p.back();
    if (go_east) next.x() += east(rng);
    else next.y() += north(rng);
    p.push_back(next);
  }
  return p;
}

// Offsets the centre-line path to the right lane; corners where consecutive offset lines meet.
std::vector<Vec2> right_lane(const std::vector<Vec2>& c, double offset) {
  std::vector<Vec2> out;
  auto normal = [](const Vec2& a, const Vec2& b) {
    const Vec2 u = (b - a).normalized();
    return Vec2(u.y(), -u.x());
  };
  out.push_back(c[0] + offset * normal(c[0], c[1]));
  for (std::size_t i = 1; i + 1 < c.size(); ++i) {
    const Vec2 n0 = normal(c[i - 1], c[i]), n1 = normal(c[i], c[i + 1]);
    const Vec2 bis = n0 + n1;
    // The corner lies along the bisector at offset / cos(half-angle); straight on, it is the plain offset.
    out.push_back(bis.norm() < 1e-9 ? Vec2(c[i] + offset * n0) : Vec2(c[i] + offset * bis / (1.0 + n0.dot(n1))));
  }
  out.push_back(c.back() + offset * normal(c[c.size() - 2], c.back()));
  return out;
}

struct Builder {
  World& world;
  const Terrain& terrain;
  std::mt19937_64& rng;
  double theta;  // town rotation about the origin
  std::uint64_t scene_seed = 0;  // SimConfig::scene_seed
  std::uint64_t cars = 0;        // parked cars placed so far: each one's scene change is keyed by its number
  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  bool chance(double p) { return uni(0, 1) < p; }

  Vec2 rot(const Vec2& p) const { return rotate(p, theta); }
  double ground(const Vec2& town_xy) const {
    const Vec2 w = rot(town_xy);
    return terrain.height(w.x(), w.y());
  }

  // A box given in town coordinates (axis-aligned there), its base on the ground.
  void box(const Vec2& center, const Vec2& half, double z_below, double height, Material m, bool flat_top = false) {
    double lo = 1e300, hi = -1e300;
    for (int sx : {-1, 1})
      for (int sy : {-1, 1}) {
        const double h = ground(center + Vec2(sx * half.x(), sy * half.y()));
        lo = std::min(lo, h), hi = std::max(hi, h);
      }
    const double top = flat_top ? ground(center) + height : hi + height;
    world.add(Box{rot(center), half, theta, lo - z_below, top, m});
  }
  void pole(const Vec2& p, double radius, double height, Material m) {
    const double h = ground(p);
    world.add(Cylinder{rot(p), radius, h - 0.3, h + height, m});
  }
  void tree(const Vec2& p) {
    const double h = ground(p), trunk = uni(2.0, 3.5), r = uni(1.5, 3.0);
    world.add(Cylinder{rot(p), uni(0.15, 0.3), h - 0.3, h + trunk + 0.5 * r, Material::kBark});
    const Vec2 w = rot(p);
    world.add(Ellipsoid{{w.x(), w.y(), h + trunk + 0.6 * r}, {r, r, 0.8 * r}, Material::kVegetation});
  }
  void car(Vec2 center, bool along_x) {
    if (scene_seed) {
      // Keyed by the car's number, not drawn from rng: the rest of the town stays as built.
      const std::uint64_t k = cars++;
      const double u = hash01(scene_seed, 7, static_cast<std::int64_t>(k));
      if (u < 0.2) return;  // driven away
      if (u < 0.4) {        // parked again a little further on
        const double shift = (hash01(scene_seed, 8, static_cast<std::int64_t>(k)) < 0.5 ? -1 : 1) *
                             (2.0 + 2.0 * hash01(scene_seed, 9, static_cast<std::int64_t>(k)));
        (along_x ? center.x() : center.y()) += shift;
      }
    }
    const Vec2 body = along_x ? Vec2(2.25, 0.9) : Vec2(0.9, 2.25);
    const Vec2 cabin = along_x ? Vec2(1.2, 0.8) : Vec2(0.8, 1.2);
    const double h = ground(center);
    const Vec2 w = rot(center);
    world.add(Box{w, body, theta, h + 0.25, h + 1.0, Material::kCarPaint});
    world.add(Box{w, cabin, theta, h + 1.0, h + 1.5, Material::kGlass});
  }
  // A straight run of something from a to b in town coordinates, in pieces so that it follows the ground.
  void wall(const Vec2& a, const Vec2& b, double height, double thickness, Material m) {
    const double len = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / 4.0)));
    const bool along_x = std::abs(b.x() - a.x()) > std::abs(b.y() - a.y());
    for (int k = 0; k < n; ++k) {
      const Vec2 c = a + (b - a) * ((k + 0.5) / n);
      const double half_len = 0.5 * len / n;
      box(c, along_x ? Vec2(half_len, thickness / 2) : Vec2(thickness / 2, half_len), 0.3, height, m, true);
    }
  }
  void fence(const Vec2& a, const Vec2& b) {
    const double len = (b - a).norm();
    const int posts = std::max(2, static_cast<int>(len / 2.5) + 1);
    for (int k = 0; k < posts; ++k) pole(a + (b - a) * (static_cast<double>(k) / (posts - 1)), 0.05, 1.5, Material::kMetal);
    const bool along_x = std::abs(b.x() - a.x()) > std::abs(b.y() - a.y());
    for (int k = 0; k + 1 < posts; ++k) {
      const Vec2 c = a + (b - a) * ((k + 0.5) / (posts - 1));
      const double half_len = 0.5 * len / (posts - 1);
      const Vec2 half = along_x ? Vec2(half_len, 0.03) : Vec2(0.03, half_len);
      for (double z : {0.5, 1.3}) {
        const double g = ground(c);
        world.add(Box{rot(c), half, theta, g + z - 0.04, g + z + 0.04, Material::kMetal});
      }
    }
  }
};

enum class BlockKind { kBuildings, kPark, kParking, kOpen };

// One of the eight images of a loop pattern in its 2×1-block rectangle (SimConfig::route_variant).
std::vector<Idx> route_image(std::vector<Idx> p, int variant) {
  for (Idx& q : p) {
    if (variant & 1) q.x() = 2 - q.x();
    if (variant & 2) q.y() = 1 - q.y();
  }
  if (variant & 4) std::reverse(p.begin(), p.end());
  return p;
}

}  // namespace

Town generate_town(const SimConfig& config) {
  const bool shared = config.town_seed != 0;
  if (shared && config.scenario != Scenario::kLoop)
    throw std::invalid_argument("a town of its own (town_seed) is built for the loop scenario only");
  if (shared && !(config.town_block_m >= 30.0 && config.town_block_m <= 300.0))
    throw std::invalid_argument("town_block_m must lie in [30, 300] m");
  if (config.route_variant < 0 || config.route_variant > 7) throw std::invalid_argument("route_variant must lie in 0..7");
  const std::uint64_t town_seed = shared ? config.town_seed : config.seed;
  std::mt19937_64 rng(town_seed * 0x2545F4914F6CDD1DULL + 0x1234567ULL);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const double length = config.length_m > 0 ? config.length_m
                                            : static_cast<double>(config.frames) / config.rate_hz * config.speed_mps;
  // The lane offset and rounded corners shorten the driven path a little: leave room past the end.
  const double route_length = 1.05 * length + 60.0;
  const bool sparse = config.scenario == Scenario::kSparse;
  const bool hills = config.scenario == Scenario::kHills;

  // 1. The street grid and the route through it.
  // `town_pattern` decides the town's extent and ramp, `pattern` is the route: the same unless the town is shared.
  std::vector<Idx> town_pattern, pattern;
  double block = 0;
  if (shared) {
    block = config.town_block_m;
    town_pattern = kLoopBase;
    pattern = route_image(loop_pattern(Grid(town_seed, block), route_length), config.route_variant);
  } else if (config.scenario == Scenario::kLoop) {
    // Blocks sized so that the whole base pattern (both revisits) fits in the drive.
    block = std::clamp(length / (1.1 * polyline_length(Grid(config.seed, 1.0), kLoopBase)), 30.0, 150.0);
    pattern = loop_pattern(Grid(config.seed, block), route_length);
  } else {
    block = sparse ? uni(120, 200) : uni(60, 100);
    pattern = staircase_pattern(Grid(config.seed, block), route_length, rng, hills ? 4 : 3);
  }
  if (!shared) town_pattern = pattern;
  const Grid grid(town_seed, block);
  const double theta = uni(0, 2 * M_PI);
  const double street_half = sparse ? 4.0 : 6.0, lane = sparse ? 2.0 : 3.0;

  Idx lo = town_pattern[0], hi = town_pattern[0];
  for (const auto& p : town_pattern) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  lo.array() -= 1, hi.array() += 1;

  // 2. Terrain: gentle hills over the town and one ramp on the route's first street.
  std::vector<Vec2> center_line, town_line;
  for (const auto& p : pattern) center_line.push_back(grid.at(p));
  for (const auto& p : town_pattern) town_line.push_back(grid.at(p));
  const Vec2 town_lo = grid.at(lo), town_hi = grid.at(hi);
  auto rotv = [&](const Vec2& p) { return rotate(p, theta); };
  std::vector<Hill> hill_list;
  const int n_hills = hills ? 7 : 5;
  for (int k = 0; k < n_hills; ++k) {
    // y drawn before x, in statements of their own: a constructor's argument order is the compiler's choice
    // (gcc, which made the drives so far, went right to left).
    const double cy = uni(town_lo.y(), town_hi.y());
    const double cx = uni(town_lo.x(), town_hi.x());
    const Vec2 c(cx, cy);
    const double amplitude = hills ? uni(4.0, 9.0) : uni(1.0, 3.5);
    hill_list.push_back({rotv(c), (k % 2 ? -1.0 : 1.0) * amplitude, uni(hills ? 90.0 : 70.0, 180.0)});
  }
  const Vec2 seg_a = town_line[0], seg_b = town_line[1];
  const double seg_len = (seg_b - seg_a).norm();
  Ramp ramp;
  ramp.direction = rotv((seg_b - seg_a).normalized());
  ramp.length = std::clamp(0.6 * seg_len, 40.0, 100.0);
  ramp.start = rotv(seg_a + (seg_b - seg_a).normalized() * std::max(10.0, 0.2 * seg_len));
  ramp.grade = uni(0.055, 0.075);
  ramp.knee = 8.0;
  Terrain terrain(hill_list, {ramp});
  {
    // Cache the ground over the rotated town plus the LiDAR's reach.
    Eigen::Vector2d wlo(1e300, 1e300), whi(-1e300, -1e300);
    for (const Vec2& corner : {town_lo, town_hi, Vec2(town_lo.x(), town_hi.y()), Vec2(town_hi.x(), town_lo.y())})
      wlo = wlo.cwiseMin(rotv(corner)), whi = whi.cwiseMax(rotv(corner));
    const double reach = config.max_range + 10;
    const double area = (whi.x() - wlo.x() + 2 * reach) * (whi.y() - wlo.y() + 2 * reach);
    terrain.build_cache(wlo.array() - reach, whi.array() + reach, std::max(1.0, std::sqrt(area / 2e7)));
  }
  auto world = std::make_shared<World>(std::move(terrain));
  Builder b{*world, world->terrain(), rng, theta, config.scene_seed};

  // 3. Streets: sidewalks with curbs, lamp poles, street trees, parked cars.
  Town town;
  town.street_width = 2 * street_half;
  for (int axis = 0; axis < 2; ++axis) {
    const int n_lines = axis == 0 ? hi.y() - lo.y() + 1 : hi.x() - lo.x() + 1;
    for (int l = 0; l < n_lines; ++l) {
      // axis 0: streets along x at y = line(1, ·); axis 1: along y at x = line(0, ·).
      const int fixed = (axis == 0 ? lo.y() : lo.x()) + l;
      const int run_lo = axis == 0 ? lo.x() : lo.y(), run_hi = axis == 0 ? hi.x() : hi.y();
      const double c = grid.line(axis == 0 ? 1 : 0, fixed);
      auto P = [&](double along, double across) { return axis == 0 ? Vec2(along, c + across) : Vec2(c + across, along); };
      town.streets.emplace_back(rotv(P(grid.line(axis, run_lo), 0)), rotv(P(grid.line(axis, run_hi), 0)));
      const bool has_trees = b.chance(0.4), has_cars = !sparse && b.chance(0.5);
      for (int k = run_lo; k < run_hi; ++k) {
        const double a0 = grid.line(axis, k) + street_half, a1 = grid.line(axis, k + 1) - street_half;
        if (a1 - a0 < 4) continue;
        for (int side : {-1, 1}) {
          if (!sparse) {
            for (double s = a0; s < a1 - 0.5; s += 3.0) {
              const double e = std::min(a1, s + 3.0);
              const Vec2 half = axis == 0 ? Vec2((e - s) / 2, 1.25) : Vec2(1.25, (e - s) / 2);
              b.box(P((s + e) / 2, side * (street_half + 1.25)), half, 0.3, 0.15, Material::kConcrete, true);
            }
          }
          for (double s = a0 + b.uni(3, 15); s < a1 - 3; s += b.uni(25, 35))
            b.pole(P(s, side * (street_half + (sparse ? 1.5 : 0.6))), 0.12, b.uni(6, 8), Material::kMetal);
          if (has_trees)
            for (double s = a0 + b.uni(2, 8); s < a1 - 2; s += b.uni(8, 15)) b.tree(P(s, side * (street_half + 1.8)));
          if (has_cars)
            for (double s = a0 + 10; s < a1 - 10; s += b.uni(5.5, 7.5))
              if (b.chance(0.6)) b.car(P(s, side * (street_half - 1.0)), axis == 0);
        }
      }
    }
  }

  // 4. Blocks: buildings of varied footprint and height, parks, parking lots, open land, walls, fences.
  for (int i = lo.x(); i < hi.x(); ++i) {
    for (int j = lo.y(); j < hi.y(); ++j) {
      const Vec2 bl = grid.at({i, j}), tr = grid.at({i + 1, j + 1});
      const double inset = street_half + (sparse ? 2.0 : 2.5);
      const Vec2 zlo = bl.array() + inset, zhi = tr.array() - inset;
      if ((zhi - zlo).minCoeff() < 6) continue;
      const double r = b.uni(0, 1);
      BlockKind kind = sparse ? (r < 0.12 ? BlockKind::kBuildings : BlockKind::kOpen)
                              : r < 0.6 ? BlockKind::kBuildings : r < 0.75 ? BlockKind::kPark
                              : r < 0.87 ? BlockKind::kParking : BlockKind::kOpen;
      const Vec2 size = zhi - zlo;
      switch (kind) {
        case BlockKind::kBuildings: {
          // Lots along each of the four edges, facing the street.
          for (int edge = 0; edge < 4; ++edge) {
            const bool along_x = edge % 2 == 0;
            const double run = along_x ? size.x() : size.y();
            const double max_depth = std::min(20.0, 0.5 * (along_x ? size.y() : size.x()));
            if (max_depth < 4) continue;
            for (double s = 0; s < run - 5;) {
              const double w = std::min(b.uni(10, 30), run - s), depth = b.uni(std::min(8.0, max_depth), max_depth);
              const double setback = b.uni(0, 3), height = b.chance(0.1) ? b.uni(28, 40) : b.uni(5, 22);
              if (!b.chance(0.15)) {
                const double m = b.uni(0, 1);
                const Material mat = m < 0.6 ? Material::kFacade : m < 0.85 ? Material::kConcrete : Material::kGlass;
                Vec2 c, half;
                if (along_x) {
                  c = {zlo.x() + s + w / 2, edge == 0 ? zlo.y() + setback + depth / 2 : zhi.y() - setback - depth / 2};
                  half = {w / 2 - 0.2, depth / 2};
                } else {
                  c = {edge == 1 ? zhi.x() - setback - depth / 2 : zlo.x() + setback + depth / 2, zlo.y() + s + w / 2};
                  half = {depth / 2, w / 2 - 0.2};
                }
                b.box(c, half, 1.0, height, mat);
              }
              s += w;
            }
          }
          break;
        }
        case BlockKind::kPark: {
          const int n = static_cast<int>(size.x() * size.y() / 150);
          for (int k = 0; k < n; ++k) b.tree({b.uni(zlo.x() + 2, zhi.x() - 2), b.uni(zlo.y() + 2, zhi.y() - 2)});
          if (b.chance(0.5)) b.fence({zlo.x(), zlo.y()}, {zhi.x(), zlo.y()});
          if (b.chance(0.5)) b.fence({zlo.x(), zhi.y()}, {zlo.x(), zlo.y()});
          break;
        }
        case BlockKind::kParking: {
          for (double y = zlo.y() + 3; y < zhi.y() - 3; y += 7)
            for (double x = zlo.x() + 2; x < zhi.x() - 2; x += 2.6)
              if (b.chance(0.55)) b.car({x, y}, false);
          b.pole({zlo.x() + 1, zlo.y() + 1}, 0.12, 8, Material::kMetal);
          b.pole({zhi.x() - 1, zhi.y() - 1}, 0.12, 8, Material::kMetal);
          break;
        }
        case BlockKind::kOpen: {
          // Open land: weak geometry, perhaps a wall or a few trees.
          if (b.chance(0.4)) b.wall({zlo.x(), zhi.y()}, {zhi.x(), zhi.y()}, b.uni(1.8, 3.0), 0.25, Material::kConcrete);
          const int n = sparse ? static_cast<int>(b.uni(0, 4)) : static_cast<int>(b.uni(0, 2));
          for (int k = 0; k < n; ++k) b.tree({b.uni(zlo.x() + 2, zhi.x() - 2), b.uni(zlo.y() + 2, zhi.y() - 2)});
          break;
        }
      }
    }
  }

  // 5. Scene changes: new objects at the kerbs (vans, skips), placed by the scene seed alone.
  if (config.scene_seed) {
    const int n_new = 3 * static_cast<int>(town.streets.size());
    for (int k = 0; k < n_new; ++k) {
      const auto& [a, b2] = town.streets[static_cast<std::size_t>(k) % town.streets.size()];
      const Vec2 dir = (b2 - a).normalized(), normal(-dir.y(), dir.x());
      const double t = 0.1 + 0.8 * hash01(config.scene_seed, 10, k);
      const double side = hash01(config.scene_seed, 11, k) < 0.5 ? -1.0 : 1.0;
      const Vec2 c = a + t * (b2 - a) + side * (street_half - 1.1) * normal;
      const bool van = hash01(config.scene_seed, 12, k) < 0.5;
      const Vec2 half = van ? Vec2(2.6, 1.0) : Vec2(1.8, 0.9);
      const double h = world->terrain().height(c.x(), c.y());
      world->add(Box{c, half, std::atan2(dir.y(), dir.x()), h - 0.3, h + (van ? 2.5 : 1.4),
                     van ? Material::kCarPaint : Material::kMetal});
    }
  }

  // 6. The driven path: the right lane of the centre line. The town's first intersection is the ENU origin (and
  // the route's start, unless the town is shared).
  for (const auto& p : right_lane(center_line, lane)) town.route.push_back(rotv(p));
  for (const auto& [a, b2] : town.streets) world->add_street(a, b2, street_half);
  world->finalize();
  town.world = world;
  return town;
}

}  // namespace artslam::sim
