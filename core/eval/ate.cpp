#include "core/eval/ate.hpp"

#include <stdexcept>
#include <string>

namespace artslam {

std::string_view to_string(Alignment alignment) {
  switch (alignment) {
    case Alignment::none: return "none";
    case Alignment::se3: return "se3";
    case Alignment::sim3: return "sim3";
  }
  return "?";
}

std::optional<Alignment> parse_alignment(std::string_view text) {
  for (auto a : {Alignment::none, Alignment::se3, Alignment::sim3})
    if (text == to_string(a)) return a;
  return std::nullopt;
}

namespace {
Eigen::Matrix3Xd positions(const Trajectory& t) {
  Eigen::Matrix3Xd p(3, static_cast<Eigen::Index>(t.size()));
  for (std::size_t i = 0; i < t.size(); ++i) p.col(static_cast<Eigen::Index>(i)) = t.poses[i].translation();
  return p;
}
}  // namespace

AteResult compute_ate(const Trajectory& gt, const Trajectory& est, Alignment alignment) {
  if (gt.size() != est.size())
    throw std::invalid_argument("ATE: " + std::to_string(gt.size()) + " true poses but " +
                                std::to_string(est.size()) + " estimated");
  if (gt.size() < 2) throw std::invalid_argument("ATE: needs at least 2 associated poses");
  const Eigen::Matrix3Xd p_gt = positions(gt);
  const Eigen::Matrix3Xd p_est = positions(est);

  AteResult r;
  if (alignment != Alignment::none) r.transform = umeyama(p_est, p_gt, alignment == Alignment::sim3);
  r.errors.resize(gt.size());
  for (Eigen::Index i = 0; i < p_gt.cols(); ++i)
    r.errors[static_cast<std::size_t>(i)] =
        (p_gt.col(i) - r.transform * Eigen::Vector3d(p_est.col(i))).norm();
  r.stats = error_stats(r.errors);
  return r;
}

Trajectory transform_trajectory(const Trajectory& trajectory, const Similarity3& T) {
  Trajectory out;
  out.stamps = trajectory.stamps;
  out.poses.reserve(trajectory.size());
  for (const auto& pose : trajectory.poses) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = T.rotation * pose.linear();
    p.translation() = T * pose.translation();
    out.poses.push_back(p);
  }
  return out;
}

}  // namespace artslam
