#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

// The messages of a ROS 2 recording, whatever holds them (an MCAP file, a rosbag2 SQLite file): its topics,
// and each message in the file's order, found once and read again on demand. The readers are ours (see
// DESIGN): MCAP in core/io/mcap.cpp, the SQLite storage in storage/ (core knows nothing of SQLite).

namespace artslam {

struct BagTopic {
  std::string name, type;  // type as recorded: "sensor_msgs/msg/PointCloud2"
  std::string encoding;    // "cdr" for ROS 2
};

// Where a message is: the reader's own address (a chunk's offset and the message's place in it, a row id).
struct BagMessageRef {
  std::uint32_t topic = 0;  // index into topics()
  std::int64_t log_time = 0;  // ns, when it was recorded
  std::uint64_t where = 0, offset = 0;
  std::uint64_t size = 0;
};

class BagReader {
 public:
  virtual ~BagReader() = default;
  virtual const std::filesystem::path& file() const = 0;
  virtual const std::vector<BagTopic>& topics() const = 0;
  // Every message in the file's order. `visit` sees its bytes only during the call; of a topic `whole` says
  // no to, it may see only the first bytes (at least 256, enough for the header), to spare reading the rest.
  virtual void scan(const std::function<bool(std::uint32_t topic)>& whole,
                    const std::function<void(const BagMessageRef&, std::span<const std::uint8_t>)>& visit) const = 0;
  // One message's bytes again; safe to call from one thread at a time.
  virtual std::vector<std::uint8_t> read(const BagMessageRef& ref) const = 0;
  // What the reader had to work around (no index: read linearly; a truncated end).
  virtual std::vector<std::string> warnings() const { return {}; }
};
using BagReaderPtr = std::shared_ptr<const BagReader>;

// The bag readers open_dataset cannot provide itself: a rosbag2 SQLite file (storage/ros2_sqlite_bag.hpp).
struct BagOpeners {
  std::function<BagReaderPtr(const std::filesystem::path& db3)> sqlite;
};

}  // namespace artslam
