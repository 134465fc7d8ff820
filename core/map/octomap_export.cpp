// The one translation unit that includes OctoMap.
#include "core/map/octomap_export.hpp"

#include <octomap/OcTree.h>

#include <fstream>
#include <iomanip>
#include <stdexcept>

#include "core/io/io_error.hpp"

namespace artslam {

struct OccupancyOctree::Impl {
  explicit Impl(double resolution) : tree(resolution) {}
  octomap::OcTree tree;
  bool inner_stale = false;  // insertions are lazy; inner nodes are updated once, before writing
};

OccupancyOctree::OccupancyOctree(double resolution, double max_range) : resolution_(resolution), max_range_(max_range) {
  if (!(resolution > 0)) throw std::invalid_argument("octree resolution must be positive");
  if (!(max_range > 0)) throw std::invalid_argument("octree max range must be positive");
  impl_ = std::make_unique<Impl>(resolution);
}

OccupancyOctree::~OccupancyOctree() = default;

double OccupancyOctree::half_extent() const { return 32768.0 * resolution_; }  // 16-bit keys, centred

void OccupancyOctree::insert(const PointCloud& cloud, const Eigen::Isometry3d& pose) {
  auto& tree = impl_->tree;
  const Eigen::Vector3d o = pose.translation();
  const octomap::point3d origin(static_cast<float>(o.x()), static_cast<float>(o.y()), static_cast<float>(o.z()));
  octomap::OcTreeKey key;
  if (!o.allFinite() || !tree.coordToKeyChecked(origin, key)) {
    ++stats_.skipped_keyframes;
    stats_.skipped_points += cloud.size();
    return;
  }
  // One ray per leaf (OctoMap's `discretize`, done here to count the rays): a point within max_range casts
  // to its leaf's centre and occupies it; a farther one is cut at max_range and only frees, one ray per
  // leaf its cut end falls in. OctoMap warns on stderr for every ray ending outside its cube, so the ends
  // are tested first and those points counted instead.
  octomap::KeySet near, far;
  octomap::Pointcloud scan;
  scan.reserve(cloud.size() / 2);
  for (const auto& q : cloud.points) {
    const Eigen::Vector3d p = pose * q.cast<double>();
    const Eigen::Vector3d d = p - o;
    const double range = d.norm();
    if (!p.allFinite()) {
      ++stats_.skipped_points;
    } else if (range <= max_range_) {
      if (!tree.coordToKeyChecked(p.x(), p.y(), p.z(), key)) ++stats_.skipped_points;
      else if (near.insert(key).second) scan.push_back(tree.keyToCoord(key));
    } else {
      const Eigen::Vector3d end = o + d * (max_range_ / range);
      if (!tree.coordToKeyChecked(end.x(), end.y(), end.z(), key)) ++stats_.skipped_points;
      else if (far.insert(key).second) scan.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    }
  }
  tree.insertPointCloud(scan, origin, max_range_, /*lazy_eval=*/true, /*discretize=*/false);
  impl_->inner_stale = true;
  ++stats_.keyframes;
  stats_.rays += scan.size();
}

void OccupancyOctree::write_binary(const std::filesystem::path& file) {
  auto& tree = impl_->tree;
  if (impl_->inner_stale) tree.updateInnerOccupancy();
  impl_->inner_stale = false;
  tree.toMaxLikelihood();  // .bt keeps free/occupied only
  tree.prune();
  // The header of OctoMap's writeBinaryConst(), then its node encoder: the library's writeBinaryData()
  // is built with debug output and would print " done." on stderr for every export.
  std::ofstream out(file, std::ios::binary);
  if (!out) throw IoError(file, "cannot create file");
  out << "# Octomap OcTree binary file\n# written by ART-SLAM map server\n#\n"
      << "id " << tree.getTreeType() << "\nsize " << tree.size() << "\n"
      << std::setprecision(17) << "res " << tree.getResolution() << "\ndata\n";
  if (tree.getRoot()) tree.writeBinaryNode(out, tree.getRoot());
  if (!out.flush()) throw IoError(file, "cannot write the octree");
}

std::size_t OccupancyOctree::leaves() const { return impl_->tree.getNumLeafNodes(); }

std::size_t OccupancyOctree::memory_bytes() const { return impl_->tree.memoryUsage(); }

}  // namespace artslam
