#include "core/graph/pose_graph.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace artslam {

namespace {

// Residual of a relative-pose edge: the 6-vector [rotation (rad), translation (m)] of
// meas⁻¹ · (T_from⁻¹ · T_to), small-angle for the rotation, whitened by sqrt(information).
struct RelativePoseError {
  RelativePoseError(const Eigen::Isometry3d& measurement, const Matrix6d& information)
      : t_meas(measurement.translation()), q_meas(measurement.linear()) {
    sqrt_information = information.llt().matrixU();
  }

  template <typename T>
  bool operator()(const T* t_from_ptr, const T* q_from_ptr, const T* t_to_ptr, const T* q_to_ptr, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_from(t_from_ptr), t_to(t_to_ptr);
    const Eigen::Map<const Eigen::Quaternion<T>> q_from(q_from_ptr), q_to(q_to_ptr);
    const Eigen::Quaternion<T> q_from_inv = q_from.conjugate();
    const Eigen::Quaternion<T> q_rel = q_from_inv * q_to;
    const Eigen::Matrix<T, 3, 1> t_rel = q_from_inv * (t_to - t_from);
    const Eigen::Quaternion<T> q_err = q_meas.template cast<T>().conjugate() * q_rel;
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r.template head<3>() = T(2.0) * q_err.vec();
    r.template tail<3>() = q_meas.template cast<T>().conjugate() * (t_rel - t_meas.template cast<T>());
    r.applyOnTheLeft(sqrt_information.template cast<T>());
    return true;
  }

  Eigen::Vector3d t_meas;
  Eigen::Quaterniond q_meas;
  Matrix6d sqrt_information;
};

// Residual of a position prior: where the node puts the measured point (plus the sensor's bias, when it has
// one), minus the measurement, whitened.
// The noise scale S (per axis, shared by every prior of the graph) multiplies the covariance as S½ C S½.
struct PositionPriorError {
  PositionPriorError(const Eigen::Vector3d& position, const Eigen::Matrix3d& information, const Eigen::Vector3d& lever,
                     const Eigen::Vector3d* inv_sqrt_scale)
      : measured(position), lever_arm(lever), inv_sqrt_scale(inv_sqrt_scale) {
    sqrt_information = information.llt().matrixU();
  }
  template <typename T>
  Eigen::Matrix<T, 3, 1> error(const T* t_ptr, const T* q_ptr) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(t_ptr);
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_ptr);
    return t + q * lever_arm.template cast<T>() - measured.template cast<T>();
  }
  template <typename T>
  bool operator()(const T* t_ptr, const T* q_ptr, T* residual) const {
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = sqrt_information.template cast<T>() * error(t_ptr, q_ptr).cwiseProduct(inv_sqrt_scale->template cast<T>());
    return true;
  }
  template <typename T>
  bool operator()(const T* t_ptr, const T* q_ptr, const T* b_ptr, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> b(b_ptr);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = sqrt_information.template cast<T>() *
        (error(t_ptr, q_ptr) + b).cwiseProduct(inv_sqrt_scale->template cast<T>());
    return true;
  }
  Eigen::Vector3d measured, lever_arm;
  Eigen::Matrix3d sqrt_information;
  const Eigen::Vector3d* inv_sqrt_scale;
};

// First-order Gauss-Markov bias: b ~ N(0, σ²) alone, b - φ·b_prev ~ N(0, σ²(1-φ²)) linked.
struct BiasError {
  double phi, inv_sigma;
  const Eigen::Vector3d* inv_sqrt_scale;  // the graph's bias noise scale, per axis
  template <typename T>
  bool operator()(const T* b_ptr, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = b_ptr[i] * T(inv_sigma * (*inv_sqrt_scale)[i]);
    return true;
  }
  template <typename T>
  bool operator()(const T* prev_ptr, const T* b_ptr, T* residual) const {
    for (int i = 0; i < 3; ++i)
      residual[i] = (b_ptr[i] - T(phi) * prev_ptr[i]) * T(inv_sigma * (*inv_sqrt_scale)[i]);
    return true;
  }
};

// Orientation prior: the rotation error R·R_meas⁻¹ in the map frame, so x/y are tilt and z is heading; with a
// mounting offset m, (R·exp(m))·R_meas⁻¹.
struct OrientationPriorError {
  Eigen::Quaterniond q_meas_inv;
  Eigen::Vector3d inv_sigma;
  template <typename T>
  void whiten(Eigen::Quaternion<T> q_err, T* residual) const {
    if (q_err.w() < T(0)) q_err.coeffs() = -q_err.coeffs();
    for (int i = 0; i < 3; ++i) residual[i] = T(2.0) * q_err.vec()[i] * T(inv_sigma[i]);
  }
  template <typename T>
  bool operator()(const T* q_ptr, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_ptr);
    whiten<T>(q * q_meas_inv.template cast<T>(), residual);
    return true;
  }
  template <typename T>
  bool operator()(const T* q_ptr, const T* m_ptr, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_ptr);
    T wxyz[4];
    ceres::AngleAxisToQuaternion(m_ptr, wxyz);
    const Eigen::Quaternion<T> offset(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    whiten<T>(q * offset * q_meas_inv.template cast<T>(), residual);
    return true;
  }
};

// A rotation offset's prior: m ~ N(0, σ²) per axis.
struct OffsetPriorError {
  double inv_sigma;
  template <typename T>
  bool operator()(const T* m, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = m[i] * T(inv_sigma);
    return true;
  }
};

// Residual of a floor edge: the plane node (map frame) seen from the node, minus the plane the keyframe
// measured in its sensor frame. With x = R p + t, n·x + d = 0 becomes (Rᵀn)·p + (d + n·t) = 0. Compared in
// the sensor frame, the offset is the sensor's height over the plane, not a distance to the far-away map
// origin (which a small tilt would swing by metres).
struct FloorError {
  FloorError(const Eigen::Vector4d& plane, double angle_sigma, double height_sigma)
      : normal(plane.head<3>()), offset(plane.w()), inv_angle(1.0 / angle_sigma), inv_height(1.0 / height_sigma) {}
  template <typename T>
  bool operator()(const T* t_ptr, const T* q_ptr, const T* n_ptr, const T* d_ptr, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(t_ptr), n(n_ptr);
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_ptr);
    const Eigen::Matrix<T, 3, 1> n_sensor = q.conjugate() * n;
    Eigen::Map<Eigen::Matrix<T, 4, 1>> r(residual);
    r.template head<3>() = T(inv_angle) * (n_sensor - normal.template cast<T>());  // small-angle, 2 dof
    r(3) = T(inv_height) * (d_ptr[0] + n.dot(t) - T(offset));
    return true;
  }
  Eigen::Vector3d normal;
  double offset, inv_angle, inv_height;
};

ceres::LossFunction* make_loss(RobustKernel kernel, double width) {
  switch (kernel) {
    case RobustKernel::kHuber: return new ceres::HuberLoss(width);
    case RobustKernel::kCauchy: return new ceres::CauchyLoss(width);
    case RobustKernel::kNone: return nullptr;
  }
  return nullptr;
}

}  // namespace

struct PoseGraph::Impl {
  struct Node {
    Eigen::Vector3d t;
    Eigen::Quaterniond q;
  };
  struct Plane {
    Eigen::Vector3d n;  // unit, on SphereManifold<3>
    double d;
  };
  std::map<std::uint64_t, Node> nodes;  // std::map: node addresses stay put for Ceres
  std::map<std::uint64_t, Eigen::Vector3d> biases;
  std::vector<std::unique_ptr<Eigen::Vector3d>> offsets;  // rotation offsets, id = index
  std::vector<std::unique_ptr<Plane>> planes;  // plane id = index; heap cells stay put too
  ceres::Problem problem;
  std::size_t edges = 0;
  std::vector<std::pair<ceres::ResidualBlockId, EdgeKind>> blocks;
  struct Prior {
    std::uint64_t id;
    const PositionPriorError* error;  // owned by its cost function
    const Node* node;
    const Eigen::Vector3d* bias;  // null without one
    Eigen::Matrix3d covariance;
  };
  std::vector<Prior> priors;
  // Heap cells: the cost functors point at them.
  std::unique_ptr<Eigen::Vector3d> white_inv_sqrt_scale = std::make_unique<Eigen::Vector3d>(Eigen::Vector3d::Ones());
  std::unique_ptr<Eigen::Vector3d> bias_inv_sqrt_scale = std::make_unique<Eigen::Vector3d>(Eigen::Vector3d::Ones());
  std::vector<std::unique_ptr<Eigen::Vector3d>> own_bias_scales;  // add_bias's variance_scale, inverse square roots

  void add(ceres::ResidualBlockId id, EdgeKind kind) {
    blocks.emplace_back(id, kind);
    ++edges;
  }

  Node& node(std::uint64_t id) {
    const auto it = nodes.find(id);
    if (it == nodes.end()) throw std::invalid_argument("pose graph: no node " + std::to_string(id));
    return it->second;
  }
  Eigen::Vector3d& bias(std::uint64_t id) {
    const auto it = biases.find(id);
    if (it == biases.end()) throw std::invalid_argument("pose graph: no bias node " + std::to_string(id));
    return it->second;
  }
};

PoseGraph::PoseGraph() : impl_(std::make_unique<Impl>()) {}
PoseGraph::~PoseGraph() = default;

void PoseGraph::add_node(std::uint64_t id, const Eigen::Isometry3d& initial) {
  auto [it, inserted] = impl_->nodes.emplace(id, Impl::Node{initial.translation(), Eigen::Quaterniond(initial.linear())});
  if (!inserted) throw std::invalid_argument("pose graph: node " + std::to_string(id) + " exists");
  it->second.q.normalize();
  impl_->problem.AddParameterBlock(it->second.t.data(), 3);
  impl_->problem.AddParameterBlock(it->second.q.coeffs().data(), 4, new ceres::EigenQuaternionManifold);
}

void PoseGraph::set_fixed(std::uint64_t id, bool fixed) {
  auto& n = impl_->node(id);
  if (fixed) {
    impl_->problem.SetParameterBlockConstant(n.t.data());
    impl_->problem.SetParameterBlockConstant(n.q.coeffs().data());
  } else {
    impl_->problem.SetParameterBlockVariable(n.t.data());
    impl_->problem.SetParameterBlockVariable(n.q.coeffs().data());
  }
}

void PoseGraph::add_relative(std::uint64_t from, std::uint64_t to, const Eigen::Isometry3d& measurement,
                             const Matrix6d& information, RobustKernel kernel, double width, EdgeKind kind) {
  if (!information.allFinite() || information.ldlt().info() != Eigen::Success)
    throw std::invalid_argument("pose graph: edge information is not finite");
  auto& a = impl_->node(from);
  auto& b = impl_->node(to);
  // A tiny diagonal keeps the square root defined for positive semi-definite information.
  const Matrix6d info = information + 1e-9 * Matrix6d::Identity();
  auto* cost = new ceres::AutoDiffCostFunction<RelativePoseError, 6, 3, 4, 3, 4>(new RelativePoseError(measurement, info));
  impl_->add(impl_->problem.AddResidualBlock(cost, make_loss(kernel, width), a.t.data(), a.q.coeffs().data(),
                                              b.t.data(), b.q.coeffs().data()),
             kind);
}

void PoseGraph::add_position_prior(std::uint64_t id, const Eigen::Vector3d& position,
                                   const Eigen::Matrix3d& covariance, const Eigen::Vector3d& lever_arm,
                                   RobustKernel kernel, double width, std::optional<std::uint64_t> bias) {
  if (!position.allFinite() || !covariance.allFinite() || !lever_arm.allFinite())
    throw std::invalid_argument("pose graph: position prior is not finite");
  Eigen::LLT<Eigen::Matrix3d> llt(covariance);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("pose graph: prior covariance not positive definite");
  auto& n = impl_->node(id);
  auto* error = new PositionPriorError(position, covariance.inverse(), lever_arm, impl_->white_inv_sqrt_scale.get());
  const Eigen::Vector3d* b = nullptr;
  if (bias) {
    b = &impl_->bias(*bias);
    auto* cost = new ceres::AutoDiffCostFunction<PositionPriorError, 3, 3, 4, 3>(error);
    impl_->add(impl_->problem.AddResidualBlock(cost, make_loss(kernel, width), n.t.data(), n.q.coeffs().data(),
                                               impl_->bias(*bias).data()),
               EdgeKind::kGps);
  } else {
    auto* cost = new ceres::AutoDiffCostFunction<PositionPriorError, 3, 3, 4>(error);
    impl_->add(impl_->problem.AddResidualBlock(cost, make_loss(kernel, width), n.t.data(), n.q.coeffs().data()),
               EdgeKind::kGps);
  }
  impl_->priors.push_back(Impl::Prior{id, error, &n, b, covariance});
}

void PoseGraph::add_bias(std::uint64_t bias_id, double sigma, double tau, std::optional<std::uint64_t> previous,
                         double dt, std::optional<Eigen::Vector3d> variance_scale) {
  if (!(sigma > 0) || !(tau > 0) || !(dt >= 0)) throw std::invalid_argument("pose graph: bias needs sigma, tau > 0");
  if (variance_scale && !(variance_scale->minCoeff() > 0 && variance_scale->allFinite()))
    throw std::invalid_argument("pose graph: bias variance scale must be positive and finite");
  auto [it, inserted] = impl_->biases.emplace(bias_id, previous ? impl_->bias(*previous) : Eigen::Vector3d::Zero());
  if (!inserted) throw std::invalid_argument("pose graph: bias node " + std::to_string(bias_id) + " exists");
  double* b = it->second.data();
  impl_->problem.AddParameterBlock(b, 3);
  const Eigen::Vector3d* scale = impl_->bias_inv_sqrt_scale.get();
  if (variance_scale) {
    impl_->own_bias_scales.push_back(std::make_unique<Eigen::Vector3d>(variance_scale->cwiseSqrt().cwiseInverse()));
    scale = impl_->own_bias_scales.back().get();
  }
  if (!previous) {
    impl_->add(impl_->problem.AddResidualBlock(
                   new ceres::AutoDiffCostFunction<BiasError, 3, 3>(new BiasError{0.0, 1.0 / sigma, scale}), nullptr, b),
               EdgeKind::kGpsBias);
  } else {
    const double phi = std::exp(-dt / tau);
    // A floor on the step's variance keeps two fixes at the same instant from locking the chain solid.
    const double step_sigma = sigma * std::sqrt(std::max(1.0 - phi * phi, 1e-6));
    impl_->add(impl_->problem.AddResidualBlock(
                   new ceres::AutoDiffCostFunction<BiasError, 3, 3, 3>(new BiasError{phi, 1.0 / step_sigma, scale}),
                   nullptr, impl_->bias(*previous).data(), b),
               EdgeKind::kGpsBias);
  }
}

Eigen::Vector3d PoseGraph::bias(std::uint64_t bias_id) const {
  const auto it = impl_->biases.find(bias_id);
  if (it == impl_->biases.end()) throw std::invalid_argument("pose graph: no bias node " + std::to_string(bias_id));
  return it->second;
}

void PoseGraph::add_orientation_prior(std::uint64_t id, const Eigen::Quaterniond& rotation, double sigma_tilt,
                                      double sigma_yaw, RobustKernel kernel, double width,
                                      std::optional<std::uint64_t> offset) {
  if (!rotation.coeffs().allFinite() || !(sigma_tilt > 0) || !(sigma_yaw > 0))
    throw std::invalid_argument("pose graph: orientation prior is not finite or its sigmas are not positive");
  auto& n = impl_->node(id);
  auto* error = new OrientationPriorError{rotation.normalized().conjugate(),
                                          Eigen::Vector3d(1.0 / sigma_tilt, 1.0 / sigma_tilt, 1.0 / sigma_yaw)};
  if (offset) {
    if (*offset >= impl_->offsets.size())
      throw std::invalid_argument("pose graph: no rotation offset " + std::to_string(*offset));
    impl_->add(impl_->problem.AddResidualBlock(new ceres::AutoDiffCostFunction<OrientationPriorError, 3, 4, 3>(error),
                                               make_loss(kernel, width), n.q.coeffs().data(),
                                               impl_->offsets[*offset]->data()),
               EdgeKind::kImu);
    return;
  }
  impl_->add(impl_->problem.AddResidualBlock(new ceres::AutoDiffCostFunction<OrientationPriorError, 3, 4>(error),
                                             make_loss(kernel, width), n.q.coeffs().data()),
             EdgeKind::kImu);
}

std::uint64_t PoseGraph::add_rotation_offset(double sigma) {
  if (!(sigma > 0)) throw std::invalid_argument("pose graph: a rotation offset needs sigma > 0");
  impl_->offsets.push_back(std::make_unique<Eigen::Vector3d>(Eigen::Vector3d::Zero()));
  double* m = impl_->offsets.back()->data();
  impl_->problem.AddParameterBlock(m, 3);
  impl_->add(impl_->problem.AddResidualBlock(
                 new ceres::AutoDiffCostFunction<OffsetPriorError, 3, 3>(new OffsetPriorError{1.0 / sigma}), nullptr, m),
             EdgeKind::kImuOffset);
  return impl_->offsets.size() - 1;
}

Eigen::Vector3d PoseGraph::rotation_offset(std::uint64_t offset_id) const {
  if (offset_id >= impl_->offsets.size())
    throw std::invalid_argument("pose graph: no rotation offset " + std::to_string(offset_id));
  return *impl_->offsets[offset_id];
}

void PoseGraph::set_pose(std::uint64_t id, const Eigen::Isometry3d& pose) {
  auto& n = impl_->node(id);
  n.t = pose.translation();
  n.q = Eigen::Quaterniond(pose.linear()).normalized();
}

bool PoseGraph::is_fixed(std::uint64_t id) const {
  const auto it = impl_->nodes.find(id);
  if (it == impl_->nodes.end()) throw std::invalid_argument("pose graph: no node " + std::to_string(id));
  return impl_->problem.IsParameterBlockConstant(it->second.t.data());
}
std::uint64_t PoseGraph::add_plane(const Eigen::Vector4d& initial) {
  const Eigen::Vector3d n = initial.head<3>();
  if (!initial.allFinite() || !(n.norm() > 1e-9)) throw std::invalid_argument("pose graph: plane is not finite or has no normal");
  auto plane = std::make_unique<Impl::Plane>(Impl::Plane{n.normalized(), initial.w() / n.norm()});
  impl_->problem.AddParameterBlock(plane->n.data(), 3, new ceres::SphereManifold<3>);
  impl_->problem.AddParameterBlock(&plane->d, 1);
  impl_->planes.push_back(std::move(plane));
  return impl_->planes.size() - 1;
}

void PoseGraph::add_floor(std::uint64_t id, std::uint64_t plane_id, const Eigen::Vector4d& measured,
                          double angle_sigma, double height_sigma, RobustKernel kernel, double width) {
  const Eigen::Vector3d n = measured.head<3>();
  if (!measured.allFinite() || !(n.norm() > 1e-9)) throw std::invalid_argument("pose graph: floor is not finite");
  if (!(angle_sigma > 0) || !(height_sigma > 0)) throw std::invalid_argument("pose graph: floor sigmas must be positive");
  if (plane_id >= impl_->planes.size()) throw std::invalid_argument("pose graph: no plane " + std::to_string(plane_id));
  auto& node = impl_->node(id);
  auto& plane = *impl_->planes[plane_id];
  const Eigen::Vector4d unit = measured / n.norm();
  auto* cost = new ceres::AutoDiffCostFunction<FloorError, 4, 3, 4, 3, 1>(new FloorError(unit, angle_sigma, height_sigma));
  impl_->add(impl_->problem.AddResidualBlock(cost, make_loss(kernel, width), node.t.data(), node.q.coeffs().data(),
                                             plane.n.data(), &plane.d),
             EdgeKind::kFloor);
}

Eigen::Vector4d PoseGraph::plane(std::uint64_t plane_id) const {
  if (plane_id >= impl_->planes.size()) throw std::invalid_argument("pose graph: no plane " + std::to_string(plane_id));
  const auto& p = *impl_->planes[plane_id];
  Eigen::Vector4d out;
  out << p.n.normalized(), p.d;
  return out;
}

std::size_t PoseGraph::planes() const { return impl_->planes.size(); }

GraphSummary PoseGraph::optimize(int max_iterations) {
  const auto begin = std::chrono::steady_clock::now();
  ceres::Solver::Options options;
  options.max_num_iterations = max_iterations;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.num_threads = 2;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &impl_->problem, &summary);
  GraphSummary s;
  s.iterations = static_cast<int>(summary.iterations.size());
  s.initial_cost = summary.initial_cost;
  s.final_cost = summary.final_cost;
  s.converged = summary.termination_type == ceres::CONVERGENCE;
  s.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
  return s;
}

Eigen::Isometry3d PoseGraph::pose(std::uint64_t id) const {
  const auto it = impl_->nodes.find(id);
  if (it == impl_->nodes.end()) throw std::invalid_argument("pose graph: no node " + std::to_string(id));
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = it->second.q.normalized().toRotationMatrix();
  p.translation() = it->second.t;
  return p;
}

void PoseGraph::set_position_noise_scale(const Eigen::Vector3d& white, const Eigen::Vector3d& bias) {
  if (!(white.minCoeff() > 0) || !(bias.minCoeff() > 0) || !white.allFinite() || !bias.allFinite())
    throw std::invalid_argument("pose graph: position noise scales must be positive and finite");
  *impl_->white_inv_sqrt_scale = white.cwiseSqrt().cwiseInverse();
  *impl_->bias_inv_sqrt_scale = bias.cwiseSqrt().cwiseInverse();
}

std::vector<PositionResidual> PoseGraph::position_residuals() const {
  std::vector<PositionResidual> out;
  out.reserve(impl_->priors.size());
  for (const auto& p : impl_->priors) {
    PositionResidual r;
    r.id = p.id;
    r.error = -(p.error->error(p.node->t.data(), p.node->q.coeffs().data()) + (p.bias ? *p.bias : Eigen::Vector3d::Zero()));
    r.covariance = p.covariance;
    if (p.bias) r.bias = *p.bias;
    out.push_back(r);
  }
  return out;
}

std::map<EdgeKind, Chi2> PoseGraph::chi2() const {
  std::map<EdgeKind, Chi2> out;
  std::vector<double> residuals;
  for (const auto& [id, kind] : impl_->blocks) {
    const int n = impl_->problem.GetCostFunctionForResidualBlock(id)->num_residuals();
    residuals.resize(static_cast<std::size_t>(n));
    double cost = 0;
    if (!impl_->problem.EvaluateResidualBlock(id, false, &cost, residuals.data(), nullptr)) continue;
    Chi2& c = out[kind];
    ++c.edges;
    c.chi2 += 2.0 * cost;  // Ceres' cost is ½‖r‖²
    c.dof += static_cast<std::size_t>(n);
  }
  return out;
}

std::string_view to_string(EdgeKind kind) {
  switch (kind) {
    case EdgeKind::kOdometry: return "odometry";
    case EdgeKind::kLoop: return "loop";
    case EdgeKind::kGps: return "gps";
    case EdgeKind::kGpsBias: return "gps_bias";
    case EdgeKind::kImu: return "imu";
    case EdgeKind::kImuOffset: return "imu_offset";
    case EdgeKind::kFloor: return "floor";
  }
  return "unknown";
}

std::size_t PoseGraph::nodes() const { return impl_->nodes.size(); }
std::size_t PoseGraph::edges() const { return impl_->edges; }

}  // namespace artslam
