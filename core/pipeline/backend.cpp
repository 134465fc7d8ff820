#include "core/pipeline/backend.hpp"

#include <chrono>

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
  if (!loops_.empty()) optimize();
}

void BackEnd::optimize() {
  since_optimization_ = 0;
  if (loops_.empty()) return;  // an odometry chain alone is already at its optimum
  const auto begin = std::chrono::steady_clock::now();
  graph_.optimize(config_.graph.max_iterations);
  graph_ms_.push_back(ms_since(begin));
  loop_detector_.update_poses([this](std::uint64_t id) { return graph_.pose(id); });
}

}  // namespace artslam
