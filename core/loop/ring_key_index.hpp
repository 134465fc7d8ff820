#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

namespace artslam {

// A k-d tree (nanoflann) over Scan Context ring keys, grown one key at a time (paper §II-G phase 2; Kim &
// Kim's ring-key tree). nanoflann's dynamic index keeps a forest of trees of sizes 2^i (the logarithmic
// method): an insertion rebuilds only the small trees it merges, O(log² n) amortised, so adding the
// thousandth keyframe costs about what the tenth did, and a search visits O(log n) trees.
class RingKeyIndex {
 public:
  explicit RingKeyIndex(int dims);
  ~RingKeyIndex();
  RingKeyIndex(const RingKeyIndex&) = delete;
  RingKeyIndex& operator=(const RingKeyIndex&) = delete;

  // Adds a key; its index is the number of keys added before it. Throws on a key of the wrong size.
  void add(const Eigen::VectorXf& key);
  std::size_t size() const { return count_; }

  struct Hit {
    std::size_t index;
    float squared_distance;
  };
  // The (up to) k nearest keys to `key` for which keep(index) is true, nearest first: exact. Asks the tree
  // for k, then twice as many, and so on while too few are kept, so a filter that keeps a share p of the
  // keys costs about k / p neighbours.
  std::vector<Hit> nearest(const Eigen::VectorXf& key, std::size_t k,
                           const std::function<bool(std::size_t)>& keep = {}) const;

  // The (up to) m nearest keys among those with eligible[i] (eligible_count of them), nearest first. A small share
  // of all keys (one in kDirectShare or fewer) is ranked directly: the tree would have to be asked for about
  // m / share neighbours to find m of them. `through_tree` (optional) tells which way it went.
  static constexpr std::size_t kDirectShare = 16;
  std::vector<std::size_t> nearest_eligible(const Eigen::VectorXf& key, std::size_t m, const std::vector<char>& eligible,
                                            std::size_t eligible_count, bool* through_tree = nullptr) const;

 private:
  struct Tree;
  int dims_;
  std::vector<float> keys_;  // row-major, dims_ per key
  std::size_t count_ = 0;
  std::unique_ptr<Tree> tree_;
};

}  // namespace artslam
