#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <nanoflann.hpp>
#include <vector>

namespace artslam {

// A k-d tree (nanoflann) over points the caller keeps alive and unchanged. Exact searches; results
// come sorted by distance. nanoflann 1.4 indexes with uint32_t. Not named KdTree: that is the
// registration's tree (core/registration/kdtree.hpp), and two classes of one name in one library
// break the one-definition rule (at -O0 the linker gave this header's users the other constructor).
class NanoflannTree {
 public:
  explicit NanoflannTree(const std::vector<Eigen::Vector3f>& points)
      : adaptor_{points}, tree_(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}

  // The k nearest points to q (q itself among them if it is in the tree): fills indices and squared
  // distances, returns how many were found (fewer than k only if the tree is smaller).
  std::size_t knn(const Eigen::Vector3f& q, std::size_t k, std::uint32_t* indices, float* sq_dists) const {
    return tree_.knnSearch(q.data(), k, indices, sq_dists);
  }

 private:
  struct Adaptor {
    const std::vector<Eigen::Vector3f>& points;
    std::size_t kdtree_get_point_count() const { return points.size(); }
    float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][static_cast<Eigen::Index>(dim)]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
      return false;
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor>, Adaptor, 3,
                                                   std::uint32_t>;
  Adaptor adaptor_;
  Tree tree_;
};

}  // namespace artslam
