#include "core/pipeline/backend.hpp"

#include <chrono>
#include <cmath>

namespace artslam {

namespace {

// Edge uncertainties. Scan-to-keyframe GICP is good to a few centimetres and a fraction of a degree
// between consecutive keyframes; a loop, registered from farther apart, to about twice that. GICP's own
// Hessian has no metric scale (unit covariances), so it is not used as the weight here.
Matrix6d information(double rotation_sigma, double translation_sigma) {
  Matrix6d info = Matrix6d::Zero();
  info.diagonal().head<3>().setConstant(1.0 / (rotation_sigma * rotation_sigma));
  info.diagonal().tail<3>().setConstant(1.0 / (translation_sigma * translation_sigma));
  return info;
}

double ms_since(std::chrono::steady_clock::time_point begin) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
}

}  // namespace

BackEnd::BackEnd(const SlamConfig& config)
    : config_(config), loop_detector_(config.loop, config.registration, config.floor.sensor_height) {}

void BackEnd::add(const KeyframeConstPtr& kf) {
  if (keyframes_.empty()) {
    graph_.add_node(kf->id, kf->odom);
    if (config_.graph.fix_first_node) graph_.set_fixed(kf->id);
  } else {
    const KeyframeConstPtr& prev = keyframes_.back();
    const Eigen::Isometry3d measured = prev->odom.inverse() * kf->odom;
    // New nodes start where the corrected graph puts them, not where raw odometry drifted to.
    graph_.add_node(kf->id, graph_.pose(prev->id) * measured);
    graph_.add_relative(prev->id, kf->id, measured,
                        config_.graph.odometry_information_scale * information(0.005, 0.05));
  }
  keyframes_.push_back(kf);
  add_floor_edge(*kf);

  const auto begin = std::chrono::steady_clock::now();
  const auto loop = loop_detector_.add(kf, graph_.pose(kf->id));
  loop_ms_.push_back(ms_since(begin));
  if (loop) {
    loops_.push_back(*loop);
    graph_.add_relative(loop->from, loop->to, loop->relative, information(0.01, 0.1), config_.loop.robust_kernel,
                        config_.loop.robust_kernel_width);
    optimize();
  } else if (++since_optimization_ >= static_cast<std::size_t>(config_.graph.optimize_every_keyframes)) {
    optimize();
  }
}

void BackEnd::finish() {
  if (!loops_.empty() || floor_edges_ > 0) optimize();
}

// The keyframe's floor against the current floor plane (paper §II-F). Seen from the map, a floor that turned
// more than floor.slope_change_deg away from the current plane is a new slope: it starts a plane of its
// own, so a ramp is not forced into the plane of the street before it. So does a floor whose height under
// the keyframe disagrees with the plane's by floor.height_change: a hill curves away from any one plane
// (1e-3/m of curvature is 0.05 m off the tangent plane 10 m on) well before it has turned 3°.
void BackEnd::add_floor_edge(const Keyframe& kf) {
  if (!config_.graph.use_floor || !kf.floor) return;
  const Eigen::Vector4d& measured = kf.floor->coeffs;
  const double norm = measured.head<3>().norm();
  if (!measured.allFinite() || !(norm > 0)) return;
  const Eigen::Isometry3d pose = graph_.pose(kf.id);
  const Eigen::Vector3d normal = pose.linear() * measured.head<3>() / norm;
  const double cos_change = std::cos(config_.floor.slope_change_deg * M_PI / 180.0);
  const auto leaves = [&](const Eigen::Vector4d& current) {
    const double height_over = current.head<3>().dot(pose.translation()) + current.w();
    return normal.dot(current.head<3>()) < cos_change ||
           std::abs(height_over - measured.w() / norm) > config_.floor.height_change;
  };
  if (!floor_plane_ || leaves(graph_.plane(*floor_plane_))) {
    Eigen::Vector4d plane;
    plane << normal, measured.w() / norm - normal.dot(pose.translation());
    floor_plane_ = graph_.add_plane(plane);
  }
  // Huber: a floor fitted to a car roof or a kerb is a few sigma off; it should not bend the chain.
  graph_.add_floor(kf.id, *floor_plane_, measured, config_.graph.floor_stddev_angle, config_.graph.floor_stddev_height,
                   RobustKernel::kHuber, 1.0);
  ++floor_edges_;
}

void BackEnd::optimize() {
  since_optimization_ = 0;
  if (loops_.empty() && floor_edges_ == 0) return;  // an odometry chain alone is already at its optimum
  const auto begin = std::chrono::steady_clock::now();
  graph_.optimize(config_.graph.max_iterations);
  graph_ms_.push_back(ms_since(begin));
  loop_detector_.update_poses([this](std::uint64_t id) { return graph_.pose(id); });
}

}  // namespace artslam
