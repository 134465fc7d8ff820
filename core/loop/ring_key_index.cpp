#include "core/loop/ring_key_index.hpp"

#include <algorithm>
#include <nanoflann.hpp>
#include <stdexcept>
#include <string>

namespace artslam {

namespace {

struct KeyTable {
  const std::vector<float>& keys;  // the index's own storage: read through the vector, so growth is safe
  std::size_t dims;
  std::size_t kdtree_get_point_count() const { return keys.size() / dims; }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return keys[i * dims + d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using DynamicTree = nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<float, KeyTable>,
                                                               KeyTable, -1, std::uint32_t>;

}  // namespace

struct RingKeyIndex::Tree {
  Tree(const std::vector<float>& keys, int dims)
      : table{keys, static_cast<std::size_t>(dims)},
        tree(dims, table, nanoflann::KDTreeSingleIndexAdaptorParams(8), 1u << 24) {}
  KeyTable table;
  DynamicTree tree;
};

RingKeyIndex::RingKeyIndex(int dims) : dims_(dims) {
  if (dims < 1) throw std::invalid_argument("ring key index: dimension must be positive");
  tree_ = std::make_unique<Tree>(keys_, dims);
}

RingKeyIndex::~RingKeyIndex() = default;

void RingKeyIndex::add(const Eigen::VectorXf& key) {
  if (key.size() != dims_)
    throw std::invalid_argument("ring key index: key of size " + std::to_string(key.size()) + ", expected " +
                                std::to_string(dims_));
  keys_.insert(keys_.end(), key.data(), key.data() + dims_);
  tree_->tree.addPoints(static_cast<std::uint32_t>(count_), static_cast<std::uint32_t>(count_));
  ++count_;
}

std::vector<RingKeyIndex::Hit> RingKeyIndex::nearest(const Eigen::VectorXf& key, std::size_t k,
                                                     const std::function<bool(std::size_t)>& keep) const {
  if (key.size() != dims_) throw std::invalid_argument("ring key index: query of the wrong size");
  std::vector<Hit> kept;
  if (k == 0 || count_ == 0) return kept;
  std::vector<std::uint32_t> indices;
  std::vector<float> distances;
  for (std::size_t ask = k;; ask = std::min(count_, 2 * ask)) {
    indices.resize(ask);
    distances.resize(ask);
    nanoflann::KNNResultSet<float, std::uint32_t> result(ask);
    result.init(indices.data(), distances.data());
    tree_->tree.findNeighbors(result, key.data(), nanoflann::SearchParams());
    kept.clear();
    for (std::size_t i = 0; i < result.size() && kept.size() < k; ++i)
      if (!keep || keep(indices[i])) kept.push_back({indices[i], distances[i]});
    if (kept.size() == k || ask == count_) return kept;
  }
}

std::vector<std::size_t> RingKeyIndex::nearest_eligible(const Eigen::VectorXf& key, std::size_t m,
                                                        const std::vector<char>& eligible, std::size_t eligible_count,
                                                        bool* through_tree) const {
  std::vector<std::size_t> out;
  const bool tree = eligible_count * kDirectShare > count_;
  if (through_tree) *through_tree = tree;
  if (tree) {
    for (const auto& hit : nearest(key, m, [&](std::size_t i) { return eligible[i] != 0; })) out.push_back(hit.index);
    return out;
  }
  std::vector<std::pair<float, std::size_t>> ranked;
  for (std::size_t i = 0; i < count_; ++i)
    if (eligible[i]) ranked.emplace_back((Eigen::Map<const Eigen::VectorXf>(&keys_[i * dims_], dims_) - key).squaredNorm(), i);
  const std::size_t n = std::min(m, ranked.size());
  std::partial_sort(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(n), ranked.end());
  for (std::size_t i = 0; i < n; ++i) out.push_back(ranked[i].second);
  return out;
}

}  // namespace artslam
