// Recordings as artslam reads them (not ROS 1 bags: Debian's rosbag trusts offsets inside chunks, see
// docs/hardening.md): MCAP files (records, chunks, compression, summary), CDR messages
// (PointCloud2, NavSatFix, Imu, TFMessage) and rosbag2 SQLite files; and compact scan bodies as the server
// decodes them: a malformed input is an IoError, never a crash, a leak, a huge allocation or another exception.
#include "api/scan_codec.hpp"
#include "core/io/cdr.hpp"
#include "core/io/dataset.hpp"
#include "core/io/io_error.hpp"
#include "core/io/ros_messages.hpp"
#include "storage/ros2_sqlite_bag.hpp"
#include "tests/fuzz/fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artslam;
  if (size == 0) return 0;
  const std::span<const std::uint8_t> body(data + 1, size - 1);
  try {
    switch (data[0] % 4) {
      case 3: api::decode_compact_scan(fuzz::text(body.data(), body.size()), "fuzz"); break;
      case 0:
      case 2: {
        const char* kind = data[0] % 4 == 0 ? ".mcap" : ".db3";
        const auto file = fuzz::as_file(body.data(), body.size(), kind);
        const Dataset d = open_dataset(file, {}, storage::bag_openers());
        for (std::size_t i = 0; i < d.size(); ++i) d.load_scan(i);
        break;
      }
      default: {
        try {
          cloud_from_pointcloud2(pointcloud2_from_cdr(body), "fuzz");
        } catch (const CdrError&) {
        }
        try {
          navsatfix_from_cdr(body);
        } catch (const CdrError&) {
        }
        try {
          imu_from_cdr(body);
        } catch (const CdrError&) {
        }
        try {
          tf_message_from_cdr(body);
        } catch (const CdrError&) {
        }
      }
    }
  } catch (const IoError&) {
  }
  return 0;
}
