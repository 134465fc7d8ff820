#include "core/util/voxel_hash.hpp"

#include <algorithm>
#include <bit>

namespace artslam {

VoxelIndex::VoxelIndex(std::size_t expected_cells) {
  const std::size_t capacity = std::bit_ceil(std::max<std::size_t>(16, 2 * expected_cells));
  slots_.resize(capacity);
  mask_ = capacity - 1;
  keys_.reserve(expected_cells);
}

std::uint32_t VoxelIndex::insert(const VoxelKey& key) {
  if (2 * (keys_.size() + 1) > slots_.size()) grow();
  for (std::size_t i = hash_voxel(key) & mask_;; i = (i + 1) & mask_) {
    Slot& slot = slots_[i];
    if (slot.id == kNone) {
      slot.key = key;
      slot.id = static_cast<std::uint32_t>(keys_.size());
      keys_.push_back(key);
      return slot.id;
    }
    if (slot.key == key) return slot.id;
  }
}

void VoxelIndex::grow() {
  std::vector<Slot> old = std::move(slots_);
  slots_.assign(old.size() * 2, Slot{});
  mask_ = slots_.size() - 1;
  for (const Slot& s : old) {
    if (s.id == kNone) continue;
    std::size_t i = hash_voxel(s.key) & mask_;
    while (slots_[i].id != kNone) i = (i + 1) & mask_;
    slots_[i] = s;
  }
}

}  // namespace artslam
