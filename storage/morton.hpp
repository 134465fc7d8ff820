#pragma once
#include <array>
#include <cstdint>
#include <vector>

namespace artslam::storage {

// A Morton (Z-order) code of three axes of unequal bit widths: level by level from the least significant
// bit, x then y then z, an axis dropping out above its width (a flat cloud spends no code bits on the
// height it does not have). Points close in space are mostly close in code order, which is what makes the
// sorted codes' gaps small (storage/cloud_codec.hpp). Table driven: 3 × 4 look-ups to encode, 8 to decode.
class MortonCode {
 public:
  // Widths of x, y, z: each at most 31 bits, together at most 63.
  explicit MortonCode(const std::array<int, 3>& bits);

  std::uint64_t encode(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    std::uint64_t code = 0;
    const std::uint32_t v[3] = {x, y, z};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 4; ++b) code |= spread_[(a * 4 + b) * 256 + ((v[a] >> (8 * b)) & 0xFF)];
    return code;
  }
  std::array<std::uint32_t, 3> decode(std::uint64_t code) const {
    std::array<std::uint32_t, 3> v{0, 0, 0};
    for (int b = 0; b < 8; ++b) {
      const auto& g = gather_[b * 256 + ((code >> (8 * b)) & 0xFF)];
      v[0] |= g[0], v[1] |= g[1], v[2] |= g[2];
    }
    return v;
  }
  int total_bits() const { return total_bits_; }

 private:
  int total_bits_ = 0;
  std::vector<std::uint64_t> spread_;                 // [axis][byte of the coordinate][value]
  std::vector<std::array<std::uint32_t, 3>> gather_;  // [byte of the code][value] -> x, y, z parts
};

}  // namespace artslam::storage
