#include "core/util/radix_sort.hpp"

#include <array>

namespace artslam {

void radix_sort(std::vector<KeyIndex>& items, int key_bits) {
  constexpr int kDigit = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kDigit;
  std::vector<KeyIndex> buffer(items.size());
  for (int shift = 0; shift < key_bits; shift += kDigit) {
    std::array<std::uint32_t, kBuckets> start{};
    for (const KeyIndex& it : items) ++start[(it.key >> shift) & (kBuckets - 1)];
    std::uint32_t sum = 0;
    for (auto& s : start) {
      const std::uint32_t c = s;
      s = sum;
      sum += c;
    }
    for (const KeyIndex& it : items) buffer[start[(it.key >> shift) & (kBuckets - 1)]++] = it;
    items.swap(buffer);
  }
}

}  // namespace artslam
