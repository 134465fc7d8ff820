#pragma once
#include <cstdint>
#include <vector>

namespace artslam {

struct KeyIndex {
  std::uint64_t key;
  std::uint32_t index;
};

// Stable LSD radix sort by the low `key_bits` bits of key (11-bit digits, so 30-bit keys take three
// passes). Several times faster than a comparison sort for the 1e5-point clouds of a scan, and
// stable: equal keys keep their order, which is what makes "the first point of a voxel" well defined.
void radix_sort(std::vector<KeyIndex>& items, int key_bits);

}  // namespace artslam
