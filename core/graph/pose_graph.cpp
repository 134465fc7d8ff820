#include "core/graph/pose_graph.hpp"

#include <ceres/ceres.h>

#include <chrono>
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

// Residual of a position prior: where the node puts the measured point, minus the measurement, whitened.
struct PositionPriorError {
  PositionPriorError(const Eigen::Vector3d& position, const Eigen::Matrix3d& information, const Eigen::Vector3d& lever)
      : measured(position), lever_arm(lever) {
    sqrt_information = information.llt().matrixU();
  }
  template <typename T>
  bool operator()(const T* t_ptr, const T* q_ptr, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(t_ptr);
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_ptr);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = sqrt_information.template cast<T>() * (t + q * lever_arm.template cast<T>() - measured.template cast<T>());
    return true;
  }
  Eigen::Vector3d measured, lever_arm;
  Eigen::Matrix3d sqrt_information;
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
  std::map<std::uint64_t, Node> nodes;  // std::map: node addresses stay put for Ceres
  ceres::Problem problem;
  std::size_t edges = 0;

  Node& node(std::uint64_t id) {
    const auto it = nodes.find(id);
    if (it == nodes.end()) throw std::invalid_argument("pose graph: no node " + std::to_string(id));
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
                             const Matrix6d& information, RobustKernel kernel, double width) {
  if (!information.allFinite() || information.ldlt().info() != Eigen::Success)
    throw std::invalid_argument("pose graph: edge information is not finite");
  auto& a = impl_->node(from);
  auto& b = impl_->node(to);
  // A tiny diagonal keeps the square root defined for positive semi-definite information.
  const Matrix6d info = information + 1e-9 * Matrix6d::Identity();
  auto* cost = new ceres::AutoDiffCostFunction<RelativePoseError, 6, 3, 4, 3, 4>(new RelativePoseError(measurement, info));
  impl_->problem.AddResidualBlock(cost, make_loss(kernel, width), a.t.data(), a.q.coeffs().data(), b.t.data(),
                                  b.q.coeffs().data());
  ++impl_->edges;
}

void PoseGraph::add_position_prior(std::uint64_t id, const Eigen::Vector3d& position,
                                   const Eigen::Matrix3d& covariance, const Eigen::Vector3d& lever_arm,
                                   RobustKernel kernel, double width) {
  if (!position.allFinite() || !covariance.allFinite() || !lever_arm.allFinite())
    throw std::invalid_argument("pose graph: position prior is not finite");
  Eigen::LLT<Eigen::Matrix3d> llt(covariance);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("pose graph: prior covariance not positive definite");
  auto& n = impl_->node(id);
  auto* cost = new ceres::AutoDiffCostFunction<PositionPriorError, 3, 3, 4>(
      new PositionPriorError(position, covariance.inverse(), lever_arm));
  impl_->problem.AddResidualBlock(cost, make_loss(kernel, width), n.t.data(), n.q.coeffs().data());
  ++impl_->edges;
}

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

std::size_t PoseGraph::nodes() const { return impl_->nodes.size(); }
std::size_t PoseGraph::edges() const { return impl_->edges; }

}  // namespace artslam
