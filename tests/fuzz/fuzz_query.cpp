// The values of paths and query strings (boxes, numbers, counts, voxels, names, formats) as the routes read them.
#include "api/errors.hpp"
#include "api/validation.hpp"
#include "tests/fuzz/fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artslam;
  if (size == 0) return 0;
  const std::string value(fuzz::text(data + 1, size - 1));
  try {
    switch (data[0] % 9) {
      case 0: api::parse_enu_box(value, "bbox"); break;
      case 1: api::parse_wgs84_box(value, "bbox_wgs84"); break;
      case 2: api::parse_number(value, "stamp"); break;
      case 3: api::parse_count(value, "seq"); break;
      case 4: api::parse_voxel(value); break;
      case 5: api::validate_name(value, "map"); break;
      case 6: api::parse_trajectory_format(value); break;
      case 7: api::parse_cloud_format(value); break;
      default:
        if (api::printable(value).size() > 4 * 64 + 3) __builtin_trap();  // quoted errors stay short
        api::is_utf8(value);
        break;
    }
  } catch (const api::ApiError& e) {
    if (e.status() != 400 && e.status() != 415) throw;
  }
  return 0;
}
