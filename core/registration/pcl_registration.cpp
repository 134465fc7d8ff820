// The one translation unit that includes PCL's registration headers (~30 s and 1 GB to compile).
// GCC 12's late (post-inlining) warnings fire inside PCL's own templates (Eigen::umeyama in ICP's
// SVD estimator, JacobiSVD in NDT), where SYSTEM includes cannot silence them.
#pragma GCC diagnostic ignored "-Warray-bounds"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "core/registration/pcl_registration.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/ndt.h>

#include <algorithm>
#include <exception>

#include "core/registration/parallel.hpp"
#include "core/registration/result.hpp"

namespace artslam {

namespace {

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;

PclCloud::Ptr to_pcl(const PreparedCloud& cloud) {
  auto out = std::make_shared<PclCloud>();
  out->reserve(cloud.size());
  for (const auto& p : cloud.points()) out->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return out;
}

// PCL keeps its iteration count protected; these expose it.
struct PclGicp : pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
  int iterations() const { return nr_iterations_; }
};
struct PclIcp : pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
  int iterations() const { return nr_iterations_; }
};
struct PclNdt : pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> {
  int iterations() const { return nr_iterations_; }
};

template <class Method>
RegistrationResult run_pcl(Method& method, const PreparedCloud& target, const PreparedCloud& source,
                           const Eigen::Isometry3d& guess, const RegistrationConfig& config) {
  // PCL's GICP needs more points than neighbours per covariance; below that it fails inside.
  const auto min_points = std::max<std::size_t>(kMinRegistrationPoints, static_cast<std::size_t>(config.num_neighbors) + 1);
  if (target.size() < min_points || source.size() < min_points) return failed_registration(guess);
  Eigen::Isometry3d T = guess;
  bool converged = false;
  try {
    method.setInputTarget(to_pcl(target));
    method.setInputSource(to_pcl(source));
    PclCloud aligned;
    method.align(aligned, guess.matrix().cast<float>());
    const Eigen::Matrix4d M = method.getFinalTransformation().template cast<double>();
    if (!M.allFinite()) return failed_registration(guess, method.iterations());
    T.matrix() = M;
    // Float output: project the rotation back onto SO(3).
    const Eigen::Quaterniond q(T.linear());
    T.linear() = q.normalized().toRotationMatrix();
    converged = method.hasConverged();
  } catch (const std::exception&) {
    return failed_registration(guess);
  }
  return run_with_threads(config.threads, [&] {
    const auto score = score_alignment(target, source, T, config.max_correspondence_distance);
    // PCL reports "converged" on degenerate input too (identical points, a line); the same
    // observability test as ours, on the point-to-point pairs, catches it.
    if (score.correspondences < kMinRegistrationPoints || !is_well_conditioned(score.point_to_point_hessian))
      return failed_registration(guess, method.iterations());
    RegistrationResult result;
    result.transform = T;
    result.converged = converged && score.correspondences > 0;
    result.iterations = method.iterations();
    result.fitness = score.fitness;
    result.correspondences = score.correspondences;
    result.information = right_perturbation_information(score.point_to_point_hessian, T);
    result.residual_variance =
        reduced_chi2(score.fitness * static_cast<double>(score.correspondences), score.correspondences, 3);
    return result;
  });
}

}  // namespace

RegistrationResult align_pcl_gicp(const PreparedCloud& target, const PreparedCloud& source,
                                  const Eigen::Isometry3d& guess, const RegistrationConfig& config) {
  PclGicp gicp;
  gicp.setMaximumIterations(config.max_iterations);
  gicp.setTransformationEpsilon(config.pcl_transformation_epsilon);
  gicp.setMaxCorrespondenceDistance(config.max_correspondence_distance);
  gicp.setCorrespondenceRandomness(config.num_neighbors);
  return run_pcl(gicp, target, source, guess, config);
}

RegistrationResult align_pcl_icp(const PreparedCloud& target, const PreparedCloud& source,
                                 const Eigen::Isometry3d& guess, const RegistrationConfig& config) {
  PclIcp icp;
  icp.setMaximumIterations(config.max_iterations);
  icp.setTransformationEpsilon(config.pcl_transformation_epsilon);
  icp.setMaxCorrespondenceDistance(config.max_correspondence_distance);
  return run_pcl(icp, target, source, guess, config);
}

RegistrationResult align_pcl_ndt(const PreparedCloud& target, const PreparedCloud& source,
                                 const Eigen::Isometry3d& guess, const RegistrationConfig& config) {
  PclNdt ndt;
  ndt.setMaximumIterations(config.max_iterations);
  ndt.setTransformationEpsilon(config.ndt_transformation_epsilon);
  ndt.setResolution(static_cast<float>(config.ndt_resolution));
  ndt.setStepSize(config.ndt_step_size);
  return run_pcl(ndt, target, source, guess, config);
}

}  // namespace artslam
