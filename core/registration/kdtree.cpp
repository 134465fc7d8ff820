#include "core/registration/kdtree.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <limits>
#include <numeric>

namespace artslam {

namespace {

constexpr std::uint32_t kLeafSize = 8;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// The single nearest point under a bound that only shrinks.
struct NearestResult {
  float bound;
  std::uint32_t index = kNone;
  float worst() const { return bound; }
  void add(float sq, std::uint32_t i) {
    if (sq < bound) bound = sq, index = i;
  }
};

// The k nearest, kept sorted by insertion (k is small: ~20). Each entry packs the squared distance's bits
// (a non-negative float orders as its bits do) above the point's index: one word moves per shift, and ties in
// distance are ordered by index, whatever order the leaves were visited in.
struct KnnResult {
  std::size_t k;
  std::uint64_t* keys;
  std::size_t count = 0;
  float worst_ = std::numeric_limits<float>::infinity();
  float worst() const { return worst_; }
  void add(float d, std::uint32_t i) {
    if (!(d < worst_)) return;
    const std::uint64_t key = std::uint64_t{std::bit_cast<std::uint32_t>(d)} << 32 | i;
    std::size_t j = count < k ? count++ : k - 1;
    for (; j > 0 && keys[j - 1] > key; --j) keys[j] = keys[j - 1];
    keys[j] = key;
    if (count == k) worst_ = std::bit_cast<float>(static_cast<std::uint32_t>(keys[k - 1] >> 32));
  }
};

}  // namespace

KdTree::KdTree(const std::vector<Eigen::Vector3f>& points) : points_(&points) {
  if (points.empty()) return;
  std::vector<std::uint32_t> order(points.size());
  std::iota(order.begin(), order.end(), 0u);
  nodes_.reserve(2 * points.size() / kLeafSize + 1);
  build(0, static_cast<std::uint32_t>(points.size()), order);
  sorted_.resize(points.size());
  for (std::size_t i = 0; i < order.size(); ++i) sorted_[i] = points[order[i]];
  index_ = std::move(order);
}

std::uint32_t KdTree::build(std::uint32_t begin, std::uint32_t end, std::vector<std::uint32_t>& order) {
  const auto id = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  if (end - begin <= kLeafSize) {
    nodes_[id].first = begin;
    nodes_[id].second = end;
    return id;
  }
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  for (std::uint32_t i = begin; i < end; ++i) {
    lo = lo.cwiseMin((*points_)[order[i]]);
    hi = hi.cwiseMax((*points_)[order[i]]);
  }
  int axis;
  (hi - lo).maxCoeff(&axis);
  // Split by count, not by value: the depth stays log2(n / leaf) even for repeated points.
  const std::uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                   [&](std::uint32_t a, std::uint32_t b) { return (*points_)[a][axis] < (*points_)[b][axis]; });
  const float split = (*points_)[order[mid]][axis];  // left: <= split, right: >= split
  const std::uint32_t left = build(begin, mid, order);
  const std::uint32_t right = build(mid, end, order);
  nodes_[id].axis = axis;
  nodes_[id].split = split;
  nodes_[id].first = left;
  nodes_[id].second = right;
  return id;
}

template <class Result>
void KdTree::search(const Eigen::Vector3f& query, Result& result) const {
  // Each pending subtree carries the squared distance from the query to its cell, built up one
  // axis offset at a time (Arya & Mount): far cells are skipped without visiting them.
  struct Pending {
    std::uint32_t node;
    float bound;
    std::array<float, 3> offset;
  };
  std::array<Pending, 64> stack;  // depth <= log2(n / leaf) + 1 < 64
  std::size_t top = 0;
  stack[top++] = {0, 0.f, {0.f, 0.f, 0.f}};
  while (top > 0) {
    Pending p = stack[--top];
    if (p.bound >= result.worst()) continue;
    const Node* node = &nodes_[p.node];
    while (node->axis >= 0) {
      const int axis = node->axis;
      const float diff = query[axis] - node->split;
      const std::uint32_t near = diff <= 0.f ? node->first : node->second;
      const std::uint32_t far = diff <= 0.f ? node->second : node->first;
      Pending f{far, p.bound - p.offset[axis] * p.offset[axis] + diff * diff, p.offset};
      f.offset[axis] = diff;
      if (f.bound < result.worst()) stack[top++] = f;
      node = &nodes_[near];
    }
    for (std::uint32_t i = node->first; i < node->second; ++i) result.add((sorted_[i] - query).squaredNorm(), index_[i]);
  }
}

std::size_t KdTree::knn(const Eigen::Vector3f& query, std::size_t k, std::vector<std::uint32_t>& indices,
                        std::vector<float>& sq_dists) const {
  k = std::min(k, size());
  indices.resize(k);
  sq_dists.resize(k);
  if (k == 0) return 0;
  std::array<std::uint64_t, 64> small;
  std::vector<std::uint64_t> large(k > small.size() ? k : 0);
  KnnResult result{k, k > small.size() ? large.data() : small.data()};
  search(query, result);
  // Fewer than k only for a non-finite query (no distance is below infinity).
  indices.resize(result.count);
  sq_dists.resize(result.count);
  for (std::size_t j = 0; j < result.count; ++j) {
    indices[j] = static_cast<std::uint32_t>(result.keys[j]);
    sq_dists[j] = std::bit_cast<float>(static_cast<std::uint32_t>(result.keys[j] >> 32));
  }
  return result.count;
}

bool KdTree::nearest(const Eigen::Vector3f& query, float max_sq_dist, std::uint32_t& index, float& sq_dist) const {
  return nearest(query, max_sq_dist, kNone, index, sq_dist);
}

bool KdTree::nearest(const Eigen::Vector3f& query, float max_sq_dist, std::uint32_t candidate, std::uint32_t& index,
                     float& sq_dist) const {
  if (size() == 0) return false;
  NearestResult result{max_sq_dist};
  if (candidate < size()) result.add(((*points_)[candidate] - query).squaredNorm(), candidate);
  search(query, result);
  if (result.index == kNone) return false;
  index = result.index;
  sq_dist = result.bound;
  return true;
}

}  // namespace artslam
