#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/loop/ring_key_index.hpp"

using namespace artslam;

namespace {

std::vector<Eigen::VectorXf> random_keys(std::size_t n, int dims, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<Eigen::VectorXf> keys;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::VectorXf k(dims);
    for (int d = 0; d < dims; ++d) k(d) = u(rng);
    keys.push_back(k);
  }
  return keys;
}

// The exhaustive answer: indices of the k nearest keys passing `keep`, nearest first.
std::vector<std::size_t> brute_force(const std::vector<Eigen::VectorXf>& keys, const Eigen::VectorXf& q, std::size_t k,
                                     const std::function<bool(std::size_t)>& keep) {
  std::vector<std::pair<float, std::size_t>> all;
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (keep(i)) all.emplace_back((keys[i] - q).squaredNorm(), i);
  std::sort(all.begin(), all.end());
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < std::min(k, all.size()); ++i) out.push_back(all[i].second);
  return out;
}

}  // namespace

TEST(RingKeyIndex, GrownKeyByKeyItAnswersAsTheExhaustiveSearchDoes) {
  const int dims = 20;
  const auto keys = random_keys(700, dims, 3);
  const auto queries = random_keys(20, dims, 4);
  RingKeyIndex index(dims);
  const auto all = [](std::size_t) { return true; };
  const auto every_seventh = [](std::size_t i) { return i % 7 == 3; };  // a filter keeping a small share
  for (std::size_t i = 0; i < keys.size(); ++i) {
    index.add(keys[i]);
    if (i != 0 && i != 9 && i != 200 && i != 699) continue;  // check at a few sizes, past rebuilds
    const std::vector<Eigen::VectorXf> seen(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(i + 1));
    for (const auto& q : queries) {
      for (const auto& keep : {std::function<bool(std::size_t)>(all), std::function<bool(std::size_t)>(every_seventh)}) {
        const auto hits = index.nearest(q, 10, keep);
        const auto expected = brute_force(seen, q, 10, keep);
        ASSERT_EQ(hits.size(), expected.size()) << "size " << i + 1;
        for (std::size_t h = 0; h < hits.size(); ++h) {
          EXPECT_EQ(hits[h].index, expected[h]) << "size " << i + 1 << " rank " << h;
          EXPECT_NEAR(hits[h].squared_distance, (seen[hits[h].index] - q).squaredNorm(), 1e-5);
        }
      }
    }
  }
  EXPECT_EQ(index.size(), keys.size());
  EXPECT_TRUE(index.nearest(queries[0], 5, [](std::size_t) { return false; }).empty());
  EXPECT_THROW(index.add(Eigen::VectorXf::Zero(3)), std::invalid_argument);
  EXPECT_THROW(RingKeyIndex(0), std::invalid_argument);
}
