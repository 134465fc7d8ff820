#include "core/registration/prepared_cloud.hpp"

#include <tbb/parallel_for.h>

#include <stdexcept>

#include "core/registration/covariance.hpp"
#include "core/registration/parallel.hpp"

namespace artslam {

PreparedCloud::PreparedCloud(PointCloudConstPtr cloud, const RegistrationConfig& config)
    : cloud_(cloud ? std::move(cloud) : std::make_shared<const PointCloud>()),
      num_neighbors_(config.num_neighbors),
      threads_(config.threads) {}

PreparedCloud::~PreparedCloud() = default;

const KdTree& PreparedCloud::kdtree() const {
  std::call_once(kdtree_once_, [&] { kdtree_ = std::make_unique<const KdTree>(cloud_->points); });
  return *kdtree_;
}

const std::vector<Eigen::Matrix3d>& PreparedCloud::covariances() const {
  std::call_once(covariances_once_,
                 [&] { covariances_ = estimate_covariances(cloud_->points, kdtree(), num_neighbors_, threads_); });
  return covariances_;
}

const std::vector<Eigen::Vector3d>& PreparedCloud::normals() const {
  std::call_once(normals_once_, [&] {
    const auto& covs = covariances();
    normals_.resize(covs.size());
    run_with_threads(threads_, [&] {
      tbb::parallel_for(std::size_t{0}, covs.size(), [&](std::size_t i) { normals_[i] = covariance_normal(covs[i]); });
    });
  });
  return normals_;
}

const GaussianVoxelMap& PreparedCloud::vgicp_voxels(double resolution) const { return voxels(false, resolution); }
const GaussianVoxelMap& PreparedCloud::ndt_voxels(double resolution) const { return voxels(true, resolution); }

const GaussianVoxelMap& PreparedCloud::voxels(bool ndt, double resolution) const {
  // Covariances first and outside the lock: they have their own once-flag.
  if (!ndt) covariances();
  std::lock_guard lock(voxels_mutex_);
  for (const auto& entry : voxel_maps_)
    if (entry.ndt == ndt && entry.resolution == resolution) return *entry.map;
  auto map = ndt ? build_ndt_voxels(cloud_->points, resolution)
                 : build_vgicp_voxels(cloud_->points, covariances_, resolution);
  voxel_maps_.push_back({ndt, resolution, std::make_unique<const GaussianVoxelMap>(std::move(map))});
  return *voxel_maps_.back().map;
}

namespace {
// Builds now what config.method needs of `prepared` (whatever was given already is kept).
void build_for_method(const PreparedCloud& prepared, const RegistrationConfig& config);
}  // namespace

PreparedCloudConstPtr prepare_cloud(PointCloudConstPtr cloud, const RegistrationConfig& config) {
  auto prepared = std::make_shared<const PreparedCloud>(std::move(cloud), config);
  build_for_method(*prepared, config);
  return prepared;
}

PreparedCloudConstPtr prepare_moved(const PreparedCloud& before, PointCloudConstPtr moved,
                                    const std::vector<Eigen::Matrix3d>& rotations, const RegistrationConfig& config) {
  const bool uses_covariances = config.method == RegistrationMethod::kGicp ||
                                config.method == RegistrationMethod::kVgicp || config.method == RegistrationMethod::kIcp;
  if (!uses_covariances) return prepare_cloud(std::move(moved), config);
  auto prepared = std::make_shared<PreparedCloud>(std::move(moved), config);
  if (prepared->size() != before.size() || rotations.size() != before.size())
    throw std::invalid_argument("prepare_moved: the moved cloud must hold the same points as before");
  const auto& covs = before.covariances();
  std::call_once(prepared->covariances_once_, [&] {
    prepared->covariances_.resize(covs.size());
    run_with_threads(config.threads, [&] {
      tbb::parallel_for(std::size_t{0}, covs.size(), [&](std::size_t i) {
        prepared->covariances_[i] = rotations[i] * covs[i] * rotations[i].transpose();
      });
    });
  });
  build_for_method(*prepared, config);
  return prepared;
}

namespace {
void build_for_method(const PreparedCloud& prepared, const RegistrationConfig& config) {
  prepared.kdtree();
  switch (config.method) {
    case RegistrationMethod::kGicp: prepared.covariances(); break;
    case RegistrationMethod::kVgicp: prepared.vgicp_voxels(config.vgicp_resolution); break;
    case RegistrationMethod::kIcp: prepared.normals(); break;
    case RegistrationMethod::kNdt: prepared.ndt_voxels(config.ndt_resolution); break;
    // PCL's registrations build their own trees and covariances on every align().
    case RegistrationMethod::kPclGicp:
    case RegistrationMethod::kPclIcp:
    case RegistrationMethod::kPclNdt: break;
  }
}
}  // namespace

}  // namespace artslam
