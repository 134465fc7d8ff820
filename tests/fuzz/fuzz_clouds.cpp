// KITTI .bin and PCD (ascii, binary, binary_compressed) bodies, as the scan upload decodes them, and PLY files:
// a malformed input is an IoError, never a crash, a leak or another exception.
#include "core/io/cloud_io.hpp"
#include "core/io/io_error.hpp"
#include "core/io/ply_double.hpp"
#include "tests/fuzz/fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artslam;
  if (size == 0) return 0;
  const auto body = fuzz::text(data + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0: parse_kitti_bin(body, "fuzz.bin"); break;
      case 1: parse_pcd(body, "fuzz.pcd"); break;
      default: read_ply_double(fuzz::as_file(data + 1, size - 1, ".ply")); break;
    }
  } catch (const IoError&) {
  }
  return 0;
}
