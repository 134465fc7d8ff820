#pragma once
#include <Eigen/Core>
#include <climits>
#include <compare>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace artslam {

// Integer coordinates of a cell of a regular grid anchored at the origin: cell (i, j, k) spans
// [i·s, (i+1)·s) × [j·s, (j+1)·s) × [k·s, (k+1)·s) for edge s. Anchoring at the origin means no cell
// straddles a coordinate plane, so a cloud split by octant never splits a cell.
// Three 32-bit integers, never one flattened index: a flattened index (PCL's VoxelGrid) overflows on
// large extents, whereas here ±2^31 cells per axis is ±536 000 km at 0.25 m.
struct VoxelKey {
  std::int32_t x = 0, y = 0, z = 0;
  friend auto operator<=>(const VoxelKey&, const VoxelKey&) = default;  // lexicographic: x, y, z
};

// floor(v) as an int32, clamped to the int32 range (NaN to its low end) instead of being undefined
// behaviour. Without SSE4.1, std::floor is a library call; this is a truncation and a compare.
inline std::int32_t floor_to_int32(double v) {
  if (!(v >= -2147483648.0)) return INT32_MIN;
  if (v >= 2147483647.0) return INT32_MAX;
  const auto t = static_cast<std::int64_t>(v);  // rounds toward zero
  return static_cast<std::int32_t>(t - (static_cast<double>(t) > v));
}

// The cell containing p, for cells of edge 1 / inv_edge.
inline VoxelKey voxel_key(const Eigen::Vector3f& p, double inv_edge) {
  return {floor_to_int32(static_cast<double>(p.x()) * inv_edge), floor_to_int32(static_cast<double>(p.y()) * inv_edge),
          floor_to_int32(static_cast<double>(p.z()) * inv_edge)};
}

// The same from double coordinates (map frames far from the origin, where float would blur cells).
inline VoxelKey voxel_key(const Eigen::Vector3d& p, double inv_edge) {
  return {floor_to_int32(p.x() * inv_edge), floor_to_int32(p.y() * inv_edge), floor_to_int32(p.z() * inv_edge)};
}

inline std::uint64_t hash_voxel(const VoxelKey& k) {
  // The column (x, y) is mixed (splitmix64's finaliser) to a random place in the table and z is added
  // on: the cells above and below one another are adjacent slots, so a look-up of the 3×3×3 cells
  // around a point touches 9 places in memory, not 27.
  std::uint64_t h = static_cast<std::uint32_t>(k.x);
  h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(k.y);
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 31;
  return h + static_cast<std::uint32_t>(k.z);
}

// A map from cell to a dense id 0, 1, 2, ... in order of first insertion (open addressing, linear
// probing). Callers keep per-cell data in plain vectors indexed by id, which is much faster than a
// node-based std::unordered_map and gives a deterministic id order.
class VoxelIndex {
 public:
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;

  explicit VoxelIndex(std::size_t expected_cells = 64);

  // Id of `key`, assigning the next id if it is new.
  std::uint32_t insert(const VoxelKey& key);
  // Id of `key`, or kNone. Inline: it is the inner loop of neighbour searches.
  std::uint32_t find(const VoxelKey& key) const {
    for (std::size_t i = hash_voxel(key) & mask_;; i = (i + 1) & mask_) {
      const Slot& slot = slots_[i];
      if (slot.id == kNone) return kNone;  // the table is never full, so probing ends
      if (slot.key == key) return slot.id;
    }
  }

  std::size_t size() const { return keys_.size(); }
  const std::vector<VoxelKey>& keys() const { return keys_; }  // indexed by id

 private:
  struct Slot {
    VoxelKey key;
    std::uint32_t id = kNone;
  };
  void grow();

  std::vector<Slot> slots_;  // power-of-two size, kept at most half full
  std::vector<VoxelKey> keys_;
  std::size_t mask_ = 0;
};

}  // namespace artslam
