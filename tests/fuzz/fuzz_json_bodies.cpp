// Every JSON request body of the API, decoded as the routes decode them, and the session's dataset
// description: a malformed one is a 400-kind error (json parse, invalid_argument, ApiError 400), never a crash.
#include <nlohmann/json.hpp>

#include "api/bodies.hpp"
#include "api/errors.hpp"
#include "api/json_codec.hpp"
#include "storage/session_dataset.hpp"
#include "tests/fuzz/fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artslam;
  if (size == 0) return 0;
  const auto body = fuzz::text(data + 1, size - 1);
  try {
    if (data[0] % 9 == 7) {
      api::ground_truth_from_kitti_text(body);
      return 0;
    }
    if (data[0] % 9 == 8) {
      storage::parse_session_dataset(body, "fuzz dataset");
      return 0;
    }
    const auto j = nlohmann::json::parse(body);
    switch (data[0] % 9) {
      case 0: api::create_map_from_json(j); break;
      case 1: api::create_session_from_json(j); break;
      case 2: api::finish_from_json(j); break;
      case 3: api::reprocess_from_json(j); break;
      case 4: api::gps_batch_from_json(j); break;
      case 5: api::imu_batch_from_json(j); break;
      default: api::scan_inventory_from_json(j); break;
    }
  } catch (const nlohmann::json::exception&) {
  } catch (const std::invalid_argument&) {
  } catch (const api::ApiError& e) {
    if (e.status() != 400) throw;
  }
  return 0;
}
