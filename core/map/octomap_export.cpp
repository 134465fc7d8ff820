// The one translation unit that includes OctoMap.
#include "core/map/octomap_export.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <bit>
#include <fstream>
#include <iomanip>
#include <stdexcept>

#include "core/io/io_error.hpp"

namespace artslam {

namespace {

// OctoMap's 16-bit keys interleaved (x, y, z from the top bit down) into a 48-bit Morton code: sorted
// codes visit the tree depth-first, so consecutive updates walk the same branches (in cache).
std::uint64_t spread(std::uint64_t v) {
  v &= 0xFFFF;
  v = (v | v << 16) & 0x0000FF0000FFull;
  v = (v | v << 8) & 0x00F00F00F00Full;
  v = (v | v << 4) & 0x0C30C30C30C3ull;
  return (v | v << 2) & 0x249249249249ull;
}

std::uint64_t compact(std::uint64_t v) {
  v &= 0x249249249249ull;
  v = (v | v >> 2) & 0x0C30C30C30C3ull;
  v = (v | v >> 4) & 0x00F00F00F00Full;
  v = (v | v >> 8) & 0x0000FF0000FFull;
  return (v | v >> 16) & 0xFFFF;
}

std::uint64_t morton(const octomap::OcTreeKey& k) { return spread(k[0]) << 2 | spread(k[1]) << 1 | spread(k[2]); }

octomap::OcTreeKey octree_key(std::uint64_t code) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(compact(code >> 2)),
                            static_cast<octomap::key_type>(compact(code >> 1)),
                            static_cast<octomap::key_type>(compact(code)));
}

// Morton code -> dense id 0, 1, 2, ... in order of first insertion: open addressing with a full mix of the
// code. (core/util's VoxelIndex puts a column's cells in adjacent slots, which suits neighbour searches
// but makes long probe runs for the dense, column-coherent cells that rays cross.)
class CodeIndex {
 public:
  explicit CodeIndex(std::size_t expected) : slots_(std::bit_ceil(std::max<std::size_t>(64, 2 * expected))) {}

  // The id of `code`, and whether it was new.
  std::pair<std::uint32_t, bool> insert(std::uint64_t code) {
    if (2 * (codes_.size() + 1) > slots_.size()) grow();
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = mix(code) & mask;; i = (i + 1) & mask) {
      Slot& s = slots_[i];
      if (s.code == code) return {s.id, false};
      if (s.code == kEmpty) {
        s = {code, static_cast<std::uint32_t>(codes_.size())};
        codes_.push_back(code);
        return {s.id, true};
      }
    }
  }
  bool contains(std::uint64_t code) const {
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = mix(code) & mask;; i = (i + 1) & mask) {
      if (slots_[i].code == code) return true;
      if (slots_[i].code == kEmpty) return false;
    }
  }
  const std::vector<std::uint64_t>& codes() const { return codes_; }  // by id

 private:
  static constexpr std::uint64_t kEmpty = ~0ull;  // never a 48-bit code
  struct Slot {
    std::uint64_t code = kEmpty;
    std::uint32_t id = 0;
  };
  static std::uint64_t mix(std::uint64_t h) {  // splitmix64's finaliser
    h ^= h >> 30;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 27;
    h *= 0x94D049BB133111EBull;
    return h ^ (h >> 31);
  }
  void grow() {
    std::vector<Slot> old(slots_.size() * 2);
    old.swap(slots_);
    const std::size_t mask = slots_.size() - 1;
    for (const Slot& s : old) {
      if (s.code == kEmpty) continue;
      std::size_t i = mix(s.code) & mask;
      while (slots_[i].code != kEmpty) i = (i + 1) & mask;
      slots_[i] = s;
    }
  }
  std::vector<Slot> slots_;
  std::vector<std::uint64_t> codes_;
};

// The leaves the rays of one keyframe cross, as bits of 8×8×8-leaf blocks (one cache line each) keyed by
// the block's code (the leaf code without its low 9 bits). Consecutive cells of a ray mostly share a
// block, so a ray costs a hash look-up every few cells instead of a cache miss per cell; and the blocks,
// sorted, give the leaves in Morton order.
class LeafBits {
 public:
  explicit LeafBits(std::size_t expected_blocks) : index_(expected_blocks) { bits_.reserve(expected_blocks); }

  void set(std::uint64_t code) {
    const std::uint64_t block = code >> 9;
    if (block != last_block_ || !last_) {
      const auto [id, added] = index_.insert(block);
      if (added) bits_.emplace_back();
      last_ = bits_[id].data();
      last_block_ = block;
    }
    last_[(code >> 6) & 7] |= std::uint64_t{1} << (code & 63);
  }

  // f(code) for every leaf set, in Morton order.
  template <class F>
  void for_each_in_order(F&& f) const {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> blocks;
    blocks.reserve(index_.codes().size());
    for (std::uint32_t id = 0; id < index_.codes().size(); ++id) blocks.emplace_back(index_.codes()[id], id);
    std::sort(blocks.begin(), blocks.end());
    for (const auto& [block, id] : blocks)
      for (std::uint64_t w = 0; w < 8; ++w)
        for (std::uint64_t word = bits_[id][w]; word; word &= word - 1)
          f(block << 9 | w << 6 | static_cast<std::uint64_t>(std::countr_zero(word)));
  }

 private:
  CodeIndex index_;
  std::vector<std::array<std::uint64_t, 8>> bits_;
  std::uint64_t last_block_ = 0;
  std::uint64_t* last_ = nullptr;
};

}  // namespace

constexpr std::size_t kPruneAtNodes = std::size_t{1} << 20;  // no pruning below (~60 MB of nodes)

struct OccupancyOctree::Impl {
  explicit Impl(double resolution) : tree(resolution) {}
  octomap::OcTree tree;
  std::size_t pruned_nodes = 0;  // tree size after the last prune
};

OccupancyOctree::OccupancyOctree(double resolution, double max_range) : resolution_(resolution), max_range_(max_range) {
  if (!(resolution > 0)) throw std::invalid_argument("octree resolution must be positive");
  if (!(max_range > 0)) throw std::invalid_argument("octree max range must be positive");
  impl_ = std::make_unique<Impl>(resolution);
}

OccupancyOctree::~OccupancyOctree() = default;

double OccupancyOctree::half_extent() const { return 32768.0 * resolution_; }  // 16-bit keys, centred

void OccupancyOctree::insert(const PointCloud& cloud, const Eigen::Isometry3d& pose) {
  auto& tree = impl_->tree;
  const Eigen::Vector3d o = pose.translation();
  const octomap::point3d origin(static_cast<float>(o.x()), static_cast<float>(o.y()), static_cast<float>(o.z()));
  octomap::OcTreeKey key;
  if (!o.allFinite() || !tree.coordToKeyChecked(origin, key)) {
    ++stats_.skipped_keyframes;
    stats_.skipped_points += cloud.size();
    return;
  }
  // One ray per leaf (OctoMap's `discretize`): a point within max_range casts to its leaf's centre and
  // occupies it; a farther one is cut at max_range and only frees, one ray per leaf its cut end falls in.
  // OctoMap warns on stderr for every ray ending outside its cube, so the ends are tested first and those
  // points counted instead.
  CodeIndex near(cloud.size()), far(1024);
  octomap::Pointcloud ends;
  ends.reserve(cloud.size());
  for (const auto& q : cloud.points) {
    const Eigen::Vector3d p = pose * q.cast<double>();
    const Eigen::Vector3d d = p - o;
    const double range = d.norm();
    const bool inside = range <= max_range_;
    const Eigen::Vector3d end = inside ? p : Eigen::Vector3d(o + d * (max_range_ / range));
    // In float, as OctoMap's own points are: a point on a leaf border falls where OctoMap would put it.
    const octomap::point3d e(static_cast<float>(end.x()), static_cast<float>(end.y()), static_cast<float>(end.z()));
    if (!p.allFinite() || !tree.coordToKeyChecked(e, key)) {
      ++stats_.skipped_points;
      continue;
    }
    if (!(inside ? near : far).insert(morton(key)).second) continue;  // this leaf has its ray already
    ends.push_back(inside ? tree.keyToCoord(key) : e);
  }

  // The leaves the rays cross, each once (OctoMap's own std::unordered_set of keys took most of the time),
  // minus the occupied ones: a leaf that holds a return is not also freed by another ray. Updated in
  // Morton order, so that consecutive updates walk the same branches of the tree (in cache).
  LeafBits free(ends.size());
  octomap::KeyRay ray;
  for (std::size_t i = 0; i < ends.size(); ++i)
    if (tree.computeRayKeys(origin, ends[i], ray))
      for (const auto& k : ray) free.set(morton(k));
  free.for_each_in_order([&](std::uint64_t c) {
    if (!near.contains(c)) tree.updateNode(octree_key(c), false, /*lazy_eval=*/true);
  });
  for (const std::uint64_t c : near.codes()) tree.updateNode(octree_key(c), true, /*lazy_eval=*/true);
  ++stats_.keyframes;
  // Free space seen again and again is clamped; pruning merges such leaves into larger nodes (updates are
  // lazy, so nothing prunes on the fly). A prune walks the whole tree, so it runs each time the tree has
  // grown by half: the walks add up to a few times the final tree, whatever the number of keyframes.
  if (tree.size() > std::max<std::size_t>(kPruneAtNodes, impl_->pruned_nodes + impl_->pruned_nodes / 2)) {
    tree.prune();
    impl_->pruned_nodes = tree.size();
  }
  stats_.rays += ends.size();
}

void OccupancyOctree::write_binary(const std::filesystem::path& file) {
  auto& tree = impl_->tree;
  // Leaves only: the file stores each leaf's free/occupied and no inner values, so the lazy inserts' stale
  // inner nodes need no update.
  tree.toMaxLikelihood();  // equal classes become equal values, so that pruning merges them
  tree.prune();
  // The header of OctoMap's writeBinaryConst(), then its node encoder: the library's writeBinaryData()
  // is built with debug output and would print " done." on stderr for every export.
  std::ofstream out(file, std::ios::binary);
  if (!out) throw IoError(file, "cannot create file");
  out << "# Octomap OcTree binary file\n# written by ART-SLAM map server\n#\n"
      << "id " << tree.getTreeType() << "\nsize " << tree.size() << "\n"
      << std::setprecision(17) << "res " << tree.getResolution() << "\ndata\n";
  if (tree.getRoot()) tree.writeBinaryNode(out, tree.getRoot());
  if (!out.flush()) throw IoError(file, "cannot write the octree");
}

std::size_t OccupancyOctree::leaves() const { return impl_->tree.getNumLeafNodes(); }

std::size_t OccupancyOctree::memory_bytes() const { return impl_->tree.memoryUsage(); }

}  // namespace artslam
