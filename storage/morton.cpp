#include "storage/morton.hpp"

#include <algorithm>
#include <stdexcept>

namespace artslam::storage {

MortonCode::MortonCode(const std::array<int, 3>& bits) : spread_(3 * 4 * 256, 0), gather_(8 * 256) {
  for (int b : bits)
    if (b < 0 || b > 31) throw std::invalid_argument("Morton code: an axis needs 0..31 bits");
  // position[a][l]: the code bit holding bit l of axis a.
  std::array<std::array<int, 32>, 3> position{};
  for (int level = 0; level < *std::max_element(bits.begin(), bits.end()); ++level)
    for (int a = 0; a < 3; ++a)
      if (level < bits[a]) position[a][level] = total_bits_++;
  if (total_bits_ > 63) throw std::invalid_argument("Morton code: more than 63 bits in all");

  for (int a = 0; a < 3; ++a)
    for (int byte = 0; byte < 4; ++byte)
      for (int value = 0; value < 256; ++value) {
        std::uint64_t code = 0;
        for (int j = 0; j < 8; ++j) {
          const int level = 8 * byte + j;
          if (level < bits[a] && (value >> j & 1)) code |= std::uint64_t{1} << position[a][level];
        }
        spread_[(a * 4 + byte) * 256 + value] = code;
      }
  for (int a = 0; a < 3; ++a)
    for (int level = 0; level < bits[a]; ++level) {
      const int p = position[a][level];
      for (int value = 0; value < 256; ++value)
        if (value >> (p % 8) & 1) gather_[(p / 8) * 256 + value][a] |= std::uint32_t{1} << level;
    }
}

}  // namespace artslam::storage
