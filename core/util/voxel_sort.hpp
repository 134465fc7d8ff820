#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "core/util/radix_sort.hpp"
#include "core/util/voxel_hash.hpp"

namespace artslam {

// Items grouped by voxel: sorted by voxel key (x, then y, then z), stable (the items of one voxel
// keep their input order). items[j].key is a code, equal for items of the same voxel and growing with
// the voxel key; items[j].index is the item's payload (e.g. its index in a cloud).
struct VoxelSort {
  std::vector<KeyIndex> items;
  VoxelKey voxel(const KeyIndex& item) const;  // the voxel of an item

  // Codes are the keys packed relative to the lowest cell (x in the high bits) when the extent fits
  // 64 bits, radix-sorted; otherwise (e.g. ±1e5 m at 5 cm) ranks after a comparison sort.
  bool packed = true;
  VoxelKey lo;
  int y_bits = 0, z_bits = 0;
  std::vector<VoxelKey> ranked;  // voxel of each rank, when not packed
};

// keys[i] is the voxel of item i and payload[i] its payload.
VoxelSort sort_by_voxel(const std::vector<VoxelKey>& keys, std::span<const std::uint32_t> payload);

}  // namespace artslam
