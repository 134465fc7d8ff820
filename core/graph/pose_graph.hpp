#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/types/keyframe.hpp"

namespace artslam {

// What an edge of the graph stands for: its χ² is reported per kind.
enum class EdgeKind { kOdometry, kLoop, kGps, kGpsBias, kImu, kImuOffset, kFloor };
std::string_view to_string(EdgeKind kind);

// Σ of the squared whitened residuals (without the robust kernel) of the edges of one kind at the current
// estimate, and their degrees of freedom: chi2 / dof near 1 means the weights match the errors; far above,
// the edges are trusted more than they deserve; far below, less.
struct Chi2 {
  std::size_t edges = 0;
  double chi2 = 0;
  std::size_t dof = 0;
  double per_dof() const { return dof ? chi2 / static_cast<double>(dof) : 0.0; }
};

// A position prior's error at the current estimate: measured − (node · lever arm + bias), m, map frame, with
// the covariance it was given (before the noise scale) and its bias, if it has one.
struct PositionResidual {
  std::uint64_t id = 0;
  Eigen::Vector3d error = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  std::optional<Eigen::Vector3d> bias;
};

struct GraphSummary {
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  double ms = 0;
  bool converged = false;
};

// A pose graph over SE(3) keyframe nodes (paper §II-H), solved with Ceres in place of g2o: each node a
// translation and a unit quaternion (EigenQuaternionManifold), relative-pose edges weighted by their
// information matrices ([rotation, translation] order, as registration gives them), optionally robust.
// Absolute constraints: GPS positions (optionally through a Gauss-Markov bias chain, so the slowly wandering
// error of a GNSS receiver is not mistaken for motion) and IMU orientations.
// Floor planes (paper §II-F) are nodes of their own: a unit normal on the sphere (SphereManifold<3>,
// two degrees of freedom) and an offset, a·x + b·y + c·z + d = 0 in the map frame. A plane is free: it
// is where the keyframes that see it (and the fixed first node) agree it is, so a ramp gets its own.
class PoseGraph {
 public:
  PoseGraph();
  ~PoseGraph();

  void add_node(std::uint64_t id, const Eigen::Isometry3d& initial);
  // Holds a node still: the gauge (the first node, when no absolute constraint fixes the map).
  void set_fixed(std::uint64_t id, bool fixed = true);
  // `measurement` is the pose of `to` in the frame of `from`.
  void add_relative(std::uint64_t from, std::uint64_t to, const Eigen::Isometry3d& measurement,
                    const Matrix6d& information, RobustKernel kernel = RobustKernel::kNone, double width = 1.0,
                    EdgeKind kind = EdgeKind::kOdometry);

  // An absolute position measured at `lever_arm` (in the node's frame, e.g. the GPS antenna's offset from
  // the LiDAR) of node `id`: GPS in the map's ENU frame. `covariance` in m².
  // With `bias`, the measurement is position + b for the bias node b (see add_bias).
  void add_position_prior(std::uint64_t id, const Eigen::Vector3d& position, const Eigen::Matrix3d& covariance,
                          const Eigen::Vector3d& lever_arm = Eigen::Vector3d::Zero(),
                          RobustKernel kernel = RobustKernel::kNone, double width = 1.0,
                          std::optional<std::uint64_t> bias = std::nullopt);

  // A 3-vector node (m) for the error of a positioning sensor that drifts slowly, first-order Gauss-Markov:
  // b ~ N(0, sigma²) on its own; linked to `previous` after dt seconds with correlation time tau:
  // b = exp(-dt/tau)·b_prev + w, w ~ N(0, sigma²(1 - exp(-2dt/tau))).
  // `variance_scale`: this node's own variance multipliers per axis, in place of the graph's
  // (set_position_noise_scale), for a graph that joins chains estimated apart (the map-level graph).
  void add_bias(std::uint64_t bias_id, double sigma, double tau, std::optional<std::uint64_t> previous = std::nullopt,
                double dt = 0.0, std::optional<Eigen::Vector3d> variance_scale = std::nullopt);
  Eigen::Vector3d bias(std::uint64_t bias_id) const;

  // Multiplies the variances of every position prior (white: their covariances; bias: the bias chain's) by
  // `white` and `bias`, per axis ([east, north, up]); 1 = as given. Takes effect at the next optimize().
  void set_position_noise_scale(const Eigen::Vector3d& white, const Eigen::Vector3d& bias);
  std::vector<PositionResidual> position_residuals() const;

  // An absolute orientation measured by an IMU/INS: the node's rotation (map frame) should be `rotation`;
  // `sigma_tilt` for roll/pitch (gravity), `sigma_yaw` for heading, radians.
  // With `offset` (see add_rotation_offset), the measurement is the node's rotation · exp(offset): an INS
  // mounted a little askew of its calibration.
  void add_orientation_prior(std::uint64_t id, const Eigen::Quaterniond& rotation, double sigma_tilt,
                             double sigma_yaw, RobustKernel kernel = RobustKernel::kNone, double width = 1.0,
                             std::optional<std::uint64_t> offset = std::nullopt);
  // A constant rotation (angle-axis 3-vector, rad, in the node frame) between what orientation priors measure
  // and the nodes, ~ N(0, sigma²) per axis: the sensor's mounting error, estimated by the graph. Returns its id.
  std::uint64_t add_rotation_offset(double sigma);
  Eigen::Vector3d rotation_offset(std::uint64_t offset_id) const;

  // Moves a node (e.g. when the odometry frame is aligned to ENU); edges keep their measurements.
  void set_pose(std::uint64_t id, const Eigen::Isometry3d& pose);
  bool is_fixed(std::uint64_t id) const;

  // A floor plane node (a, b, c, d) in the map frame, normalised; returns its id (0, 1, ... in order).
  std::uint64_t add_plane(const Eigen::Vector4d& initial);
  // Node `id` saw plane `plane_id` as `measured` (a, b, c, d) in its own frame: the plane seen from the
  // node's pose must equal it, normal to angle_sigma (rad, each component), offset (the node's height over
  // the plane) to height_sigma (m).
  void add_floor(std::uint64_t id, std::uint64_t plane_id, const Eigen::Vector4d& measured, double angle_sigma,
                 double height_sigma, RobustKernel kernel = RobustKernel::kNone, double width = 1.0);
  Eigen::Vector4d plane(std::uint64_t plane_id) const;  // current estimate, unit normal
  std::size_t planes() const;

  GraphSummary optimize(int max_iterations);
  std::map<EdgeKind, Chi2> chi2() const;  // at the current estimate, edge kinds that have edges
  Eigen::Isometry3d pose(std::uint64_t id) const;
  std::size_t nodes() const;
  std::size_t edges() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace artslam
