#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace artslam {

// Exact nearest-neighbour search over a fixed set of 3-D points: a KD-tree split at the median of
// the widest axis, leaves of up to 8 points stored contiguously (in tree order, so a leaf scan
// reads one cache line or two), searched iteratively with the incremental cell distance of
// Arya & Mount. Queries are const and safe from many threads at once. The points are referenced
// (for seeded searches) and must outlive the tree.
class KdTree {
 public:
  explicit KdTree(const std::vector<Eigen::Vector3f>& points);

  std::size_t size() const { return index_.size(); }

  // All point indices in leaf order: neighbours in this list are neighbours in space, so batch
  // queries issued in this order (e.g. one per point of the cloud) stay in cache.
  const std::vector<std::uint32_t>& spatial_order() const { return index_; }

  // The k nearest points, nearest first (fewer if the tree has fewer). Squared distances in m².
  // Returns the number found; `indices` and `sq_dists` are resized to it. Equal distances come in index
  // order.
  std::size_t knn(const Eigen::Vector3f& query, std::size_t k, std::vector<std::uint32_t>& indices,
                  std::vector<float>& sq_dists) const;

  // The nearest point strictly within sqrt(max_sq_dist); false if there is none. Bounding the
  // search radius from the start prunes most of the tree for far queries.
  bool nearest(const Eigen::Vector3f& query, float max_sq_dist, std::uint32_t& index, float& sq_dist) const;

  // The same answer, seeded with a candidate point (e.g. last iteration's partner; any value, an
  // out-of-range one is ignored): its distance bounds the search from the start.
  bool nearest(const Eigen::Vector3f& query, float max_sq_dist, std::uint32_t candidate, std::uint32_t& index,
               float& sq_dist) const;

 private:
  struct Node {
    float split = 0.f;
    int axis = -1;              // -1: leaf
    std::uint32_t first = 0;    // leaf: begin in sorted_; inner: left child
    std::uint32_t second = 0;   // leaf: end in sorted_;   inner: right child
  };
  std::uint32_t build(std::uint32_t begin, std::uint32_t end, std::vector<std::uint32_t>& order);
  template <class Result>
  void search(const Eigen::Vector3f& query, Result& result) const;

  const std::vector<Eigen::Vector3f>* points_;
  std::vector<Node> nodes_;
  std::vector<Eigen::Vector3f> sorted_;  // points in leaf order
  std::vector<std::uint32_t> index_;     // original index of sorted_[i]
};

}  // namespace artslam
