// The text formats of drives and their products: OXTS bodies (as the API decodes them), KITTI and TUM
// trajectories, KITTI calibration files.
#include "api/bodies.hpp"
#include "api/errors.hpp"
#include "core/io/io_error.hpp"
#include "core/io/kitti_calib.hpp"
#include "core/io/trajectory_io.hpp"
#include "tests/fuzz/fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artslam;
  if (size == 0) return 0;
  const auto body = fuzz::text(data + 1, size - 1);
  try {
    switch (data[0] % 6) {
      case 0: api::gps_from_oxts_text(body); break;
      case 1: api::imu_from_oxts_text(body); break;
      case 2: parse_kitti_trajectory(body, "fuzz.txt"); break;
      case 3: read_tum_trajectory(fuzz::as_file(data + 1, size - 1, ".tum")); break;
      case 4: read_kitti_rt_calib(fuzz::as_file(data + 1, size - 1, ".txt")); break;
      default: read_kitti_odometry_tr(fuzz::as_file(data + 1, size - 1, ".txt")); break;
    }
  } catch (const IoError&) {
  } catch (const api::ApiError& e) {
    if (e.status() != 400) throw;
  }
  return 0;
}
