#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "tools/sim/terrain.hpp"

namespace artslam::sim {

// What a surface is made of: decides its reflectance (KITTI-like, in [0, 1]).
enum class Material : std::uint8_t { kAsphalt, kConcrete, kFacade, kGlass, kVegetation, kBark, kMetal, kCarPaint, kGrass };
float reflectance(Material m);

// A box with vertical sides, rotated about z by `yaw` around its centre: buildings, cars, curbs, walls.
struct Box {
  Eigen::Vector2d center;
  Eigen::Vector2d half_size;  // along its own x and y
  double yaw = 0.0;
  double z_min = 0.0, z_max = 0.0;
  Material material = Material::kConcrete;
  double cos_yaw = 1.0, sin_yaw = 0.0;  // filled in by World::add
};

// A vertical cylinder: poles and tree trunks.
struct Cylinder {
  Eigen::Vector2d center;
  double radius = 0.1;
  double z_min = 0.0, z_max = 0.0;
  Material material = Material::kMetal;
};

// An axis-aligned ellipsoid: tree canopies and bushes.
struct Ellipsoid {
  Eigen::Vector3d center;
  Eigen::Vector3d radii;
  Material material = Material::kVegetation;
};

struct Hit {
  double range = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Material material = Material::kAsphalt;
};

// The static scene: terrain plus primitives, indexed by a uniform 2-D grid so that a ray only tests
// what lies in the cells it crosses.
class World {
 public:
  explicit World(Terrain terrain, double cell_size = 4.0);

  void add(const Box& b);
  void add(const Cylinder& c);
  void add(const Ellipsoid& e);
  // Ground within half_width of the segment is road (asphalt); elsewhere grass.
  void add_street(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double half_width);
  Material ground_material(const Eigen::Vector2d& xy) const;
  // Builds the grid; call once after all add()s and before cast().
  void finalize();

  // Nearest surface along the unit direction `dir` from `origin`, up to `max_range`.
  std::optional<Hit> cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range) const;

  const Terrain& terrain() const { return terrain_; }
  const std::vector<Box>& boxes() const { return boxes_; }
  const std::vector<Cylinder>& cylinders() const { return cylinders_; }
  const std::vector<Ellipsoid>& ellipsoids() const { return ellipsoids_; }
  // Axis-aligned xy bounds of everything added.
  Eigen::Vector2d min_xy() const { return min_xy_; }
  Eigen::Vector2d max_xy() const { return max_xy_; }

 private:
  struct Ref {
    std::uint8_t kind;  // 0 box, 1 cylinder, 2 ellipsoid
    std::uint32_t index;
    float z_lo, z_hi;  // vertical extent: rays passing above or below skip the exact test
  };
  void bounds_of(const Ref& r, Eigen::Vector2d& lo, Eigen::Vector2d& hi) const;
  bool intersect(const Ref& r, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, Hit& hit) const;

  Terrain terrain_;
  double cell_ = 4.0;
  std::vector<Box> boxes_;
  std::vector<Cylinder> cylinders_;
  std::vector<Ellipsoid> ellipsoids_;
  struct Street {
    Eigen::Vector2d a, dir;
    double length, half_width;
  };
  std::vector<Street> streets_;
  Eigen::Vector2d min_xy_{1e300, 1e300}, max_xy_{-1e300, -1e300};
  // Grid in CSR form: refs of cell k are refs_[start_[k] .. start_[k+1]).
  Eigen::Vector2d grid_origin_ = Eigen::Vector2d::Zero();
  int nx_ = 0, ny_ = 0;
  std::vector<std::uint32_t> start_;
  std::vector<float> cell_z_hi_;  // highest point in each cell
  std::vector<Ref> refs_;
};

}  // namespace artslam::sim
