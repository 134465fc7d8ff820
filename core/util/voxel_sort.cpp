#include "core/util/voxel_sort.hpp"

#include <algorithm>
#include <bit>
#include <numeric>

namespace artslam {

namespace {

std::uint64_t span(std::int32_t a, std::int32_t b) { return static_cast<std::uint64_t>(std::int64_t{b} - a); }

}  // namespace

VoxelKey VoxelSort::voxel(const KeyIndex& item) const {
  if (!packed) return ranked[item.key];
  const std::uint64_t z_mask = (std::uint64_t{1} << z_bits) - 1, y_mask = (std::uint64_t{1} << y_bits) - 1;
  // Each field is at most 32 bits wide; y and z together take all 64 only if x has width 0.
  const std::uint64_t x = y_bits + z_bits < 64 ? item.key >> (y_bits + z_bits) : 0;
  const std::uint64_t y = (item.key >> z_bits) & y_mask;
  return {static_cast<std::int32_t>(lo.x + static_cast<std::int64_t>(x)),
          static_cast<std::int32_t>(lo.y + static_cast<std::int64_t>(y)),
          static_cast<std::int32_t>(lo.z + static_cast<std::int64_t>(item.key & z_mask))};
}

VoxelSort sort_by_voxel(const std::vector<VoxelKey>& keys, std::span<const std::uint32_t> payload) {
  VoxelSort s;
  s.items.resize(keys.size());
  if (keys.empty()) return s;
  VoxelKey lo = keys[0], hi = keys[0];
  for (const VoxelKey& k : keys) {
    lo = {std::min(lo.x, k.x), std::min(lo.y, k.y), std::min(lo.z, k.z)};
    hi = {std::max(hi.x, k.x), std::max(hi.y, k.y), std::max(hi.z, k.z)};
  }
  s.lo = lo;
  s.y_bits = std::bit_width(span(lo.y, hi.y));
  s.z_bits = std::bit_width(span(lo.z, hi.z));
  const int bits = std::bit_width(span(lo.x, hi.x)) + s.y_bits + s.z_bits;
  if (bits <= 64) {
    const int yz = s.y_bits + s.z_bits;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const VoxelKey& k = keys[i];
      // A shift by 64 is undefined; x needs it only when its width is 0.
      const std::uint64_t code = (yz < 64 ? span(lo.x, k.x) << yz : 0) | span(lo.y, k.y) << s.z_bits | span(lo.z, k.z);
      s.items[i] = {code, payload[i]};
    }
    radix_sort(s.items, bits);
    return s;
  }
  s.packed = false;
  std::vector<std::uint32_t> pos(keys.size());
  std::iota(pos.begin(), pos.end(), 0u);
  std::sort(pos.begin(), pos.end(), [&](std::uint32_t a, std::uint32_t b) {
    return keys[a] != keys[b] ? keys[a] < keys[b] : a < b;
  });
  for (std::size_t j = 0; j < pos.size(); ++j) {
    if (j == 0 || keys[pos[j]] != keys[pos[j - 1]]) s.ranked.push_back(keys[pos[j]]);
    s.items[j] = {s.ranked.size() - 1, payload[pos[j]]};
  }
  return s;
}

}  // namespace artslam
