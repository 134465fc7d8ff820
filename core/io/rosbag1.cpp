#include "core/io/rosbag1.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <fstream>
#include <optional>
#include <set>
#include <string_view>
#include <map>
#include <mutex>

#include "core/io/bag_dataset.hpp"
#include "core/io/io_error.hpp"
#include "core/io/ros_messages.hpp"

namespace artslam {

namespace {

namespace fs = std::filesystem;

// ROS 1's generated messages name `Allocator::rebind`, which C++20 took out of std::allocator: the messages are
// read with an allocator that still has it (the serialisation is the same whatever the allocator).
template <class T>
struct RosAllocator : std::allocator<T> {
  using value_type = T;
  RosAllocator() = default;
  template <class U>
  RosAllocator(const RosAllocator<U>&) noexcept {}
  template <class U>
  struct rebind {
    using other = RosAllocator<U>;
  };
};
template <class A, class B>
bool operator==(const RosAllocator<A>&, const RosAllocator<B>&) { return true; }

using PointCloud2 = sensor_msgs::PointCloud2_<RosAllocator<void>>;
using NavSatFix = sensor_msgs::NavSatFix_<RosAllocator<void>>;
using Imu = sensor_msgs::Imu_<RosAllocator<void>>;
using TFMessage = tf2_msgs::TFMessage_<RosAllocator<void>>;

double seconds(const ros::Time& t) { return t.toSec(); }

PointCloud2Msg view_of(const PointCloud2& m) {
  PointCloud2Msg v;
  v.stamp = seconds(m.header.stamp);
  v.frame_id = std::string(m.header.frame_id.begin(), m.header.frame_id.end());
  v.height = m.height;
  v.width = m.width;
  for (const auto& f : m.fields) v.fields.push_back({std::string(f.name.begin(), f.name.end()), f.offset, f.datatype, f.count});
  v.is_bigendian = m.is_bigendian;
  v.point_step = m.point_step;
  v.row_step = m.row_step;
  v.data = std::span<const std::uint8_t>(m.data.data(), m.data.size());
  return v;
}

// The scans of one topic, read on demand (rosbag's reader is not thread safe: one read at a time).
class BagScans : public ScanSource {
 public:
  BagScans(std::shared_ptr<rosbag::Bag> bag, fs::path file, std::string topic, std::vector<rosbag::MessageInstance> messages)
      : bag_(std::move(bag)), file_(std::move(file)), topic_(std::move(topic)), messages_(std::move(messages)) {}
  std::size_t size() const override { return messages_.size(); }
  std::string name(std::size_t i) const override { return file_.string() + ": " + topic_ + " message " + std::to_string(i); }
  PointCloudPtr read(std::size_t i, CloudReadReport* report) const override {
    std::lock_guard lock(mutex_);
    PointCloud2::ConstPtr m;
    try {
      m = messages_.at(i).instantiate<PointCloud2>();
    } catch (const std::exception& e) {
      throw IoError(name(i), std::string("unreadable (") + e.what() + ")");
    }
    if (!m) throw IoError(name(i), "not a sensor_msgs/PointCloud2");
    return cloud_from_pointcloud2(view_of(*m), name(i), report);
  }

 private:
  std::shared_ptr<rosbag::Bag> bag_;  // the messages point into it
  fs::path file_;
  std::string topic_;
  std::vector<rosbag::MessageInstance> messages_;
  mutable std::mutex mutex_;
};

template <class Msg, class F>
void for_each_message(rosbag::Bag& bag, const std::string& topic, F&& f) {
  if (topic.empty()) return;
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  std::size_t k = 0;
  for (const rosbag::MessageInstance& m : view) f(m.instantiate<Msg>(), k++);
}

// rosbag allocates what a record's length fields say before checking them against the file (fuzz_bags:
// a connection header claiming 2.3 GB). The record structure is walked first, as the PCD header is checked
// before PCL reads it: every record's header and data inside the file, headers of sane size and well formed,
// chunks of a known compression and an uncompressed size rosbag can hold, the index and chunk pointers on
// records. Seeks only. What lies inside compressed chunks is rosbag's to parse, and it trusts the offsets
// there (docs/hardening.md): bags are read by the CLI on the user's own recordings, never by the server.
void check_bag_records(const fs::path& file) {
  constexpr std::uint64_t kMaxHeader = 16u << 20, kMaxChunk = 1u << 30;
  std::ifstream in(file, std::ios::binary);
  const std::uint64_t size = fs::file_size(file);
  char magic[13] = {};
  if (!in.read(magic, 13) || std::string_view(magic, 13) != "#ROSBAG V2.0\n")
    throw IoError(file, "not a ROS 1 bag of format 2.0 (no '#ROSBAG V2.0' line at its start)");
  const auto u32 = [&](std::uint64_t at) {
    std::uint8_t b[4];
    in.seekg(static_cast<std::streamoff>(at));
    if (!in.read(reinterpret_cast<char*>(b), 4)) return std::uint64_t{0};
    return std::uint64_t{b[0]} | std::uint64_t{b[1]} << 8 | std::uint64_t{b[2]} << 16 | std::uint64_t{b[3]} << 24;
  };
  std::set<std::uint64_t> starts;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> pointers;
  for (std::uint64_t at = 13; at < size;) {
    const auto where = [&] { return "the record at byte " + std::to_string(at); };
    if (size - at < 8) throw IoError(file, where() + " is cut short (`rosbag reindex` repairs a recording cut short)");
    const std::uint64_t header = u32(at);
    if (header > kMaxHeader || header > size - at - 8)
      throw IoError(file, where() + " has a header of " + std::to_string(header) + " bytes, past the end of the file");
    std::string h(header, '\0');
    in.seekg(static_cast<std::streamoff>(at + 4));
    in.read(h.data(), static_cast<std::streamsize>(header));
    const std::uint64_t data = u32(at + 4 + header);
    if (data > size - at - 8 - header)
      throw IoError(file, where() + " holds " + std::to_string(data) + " bytes, past the end of the file "
                                     "(`rosbag reindex` repairs a recording cut short)");
    // Header fields: a 4-byte length, then name=value.
    std::string op, compression;
    std::optional<std::uint64_t> unpacked, pointer;  // a chunk's size; the bag header's index_pos, a chunk info's chunk_pos
    for (std::size_t p = 0; p + 4 <= h.size();) {
      const std::size_t n = std::size_t{std::uint8_t(h[p])} | std::size_t{std::uint8_t(h[p + 1])} << 8 |
                            std::size_t{std::uint8_t(h[p + 2])} << 16 | std::size_t{std::uint8_t(h[p + 3])} << 24;
      if (n > h.size() - p - 4) throw IoError(file, where() + ": a header field runs past its header");
      const std::string_view field(h.data() + p + 4, n);
      const auto eq = field.find('=');
      if (eq == std::string_view::npos) throw IoError(file, where() + ": a header field without '='");
      const auto name = field.substr(0, eq), value = field.substr(eq + 1);
      if (name == "op" && value.size() == 1) op = std::string(value);
      if (name == "compression") compression = std::string(value);
      if ((name == "index_pos" || name == "chunk_pos") && value.size() == 8) {
        pointer = 0;
        for (int k = 7; k >= 0; --k) *pointer = *pointer << 8 | std::uint8_t(value[static_cast<std::size_t>(k)]);
      }
      if (name == "size" && value.size() == 4)
        unpacked = std::uint64_t{std::uint8_t(value[0])} | std::uint64_t{std::uint8_t(value[1])} << 8 |
                   std::uint64_t{std::uint8_t(value[2])} << 16 | std::uint64_t{std::uint8_t(value[3])} << 24;
      p += 4 + n;
    }
    if (op == "\x05") {  // a chunk
      if (compression != "none" && compression != "bz2" && compression != "lz4")
        throw IoError(file, where() + ": chunk compression '" + compression + "' is not none, bz2 or lz4");
      if (!unpacked || *unpacked > kMaxChunk || (compression == "none" && *unpacked != data))
        throw IoError(file, where() + ": a chunk whose uncompressed size is missing, beyond 1 GiB or not its data's");
    }
    if ((op == "\x03" || op == "\x06") && pointer && *pointer != 0) pointers.push_back({at, *pointer});
    starts.insert(at);
    at += 8 + header + data;
  }
  // rosbag jumps to these and parses what it finds there: each must be a record.
  for (const auto& [from, to] : pointers)
    if (!starts.count(to))
      throw IoError(file, "the record at byte " + std::to_string(from) + " points to byte " + std::to_string(to) +
                              ", where no record starts (`rosbag reindex` rebuilds the index)");
}

}  // namespace

Dataset open_ros1_bag(const fs::path& file, const DatasetTopics& wanted) {
  check_bag_records(file);
  auto bag = std::make_shared<rosbag::Bag>();
  try {
    bag->open(file.string(), rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    throw IoError(file, "the bag has no index (its recorder stopped before writing it): `rosbag reindex` it first");
  } catch (const std::exception& e) {
    // A bag's index sits at its end: a recording cut short (or a copy) leaves the header pointing past the end.
    throw IoError(file, std::string("not a readable ROS 1 bag: truncated, or not a bag (") + e.what() +
                            "); a recording cut short can be repaired with `rosbag reindex`");
  }
  Dataset d;
  d.kind = DatasetKind::kRos1Bag;
  d.root = file;
  try {
    std::map<std::string, std::string> types;
    {
      rosbag::View all(*bag);
      for (const auto* c : all.getConnections()) types[c->topic] = c->datatype;
    }
    for (const auto& [topic, type] : types) {
      rosbag::View v(*bag, rosbag::TopicQuery(topic));
      d.streams.push_back({topic, type, v.size(), seconds(v.getBeginTime()), seconds(v.getEndTime()), ""});
    }
    const std::string lidar = choose_topic(file, types, kCloudType, wanted.lidar, "--lidar-topic", true);
    const std::string gps = choose_topic(file, types, kFixType, wanted.gps, "--gps-topic", false);
    const std::string imu = choose_topic(file, types, kImuType, wanted.imu, "--imu-topic", false);
    for (auto& s : d.streams)
      s.used_as = s.topic == lidar ? "scans" : s.topic == gps ? "gps" : s.topic == imu ? "imu" : s.topic == "/tf_static" ? "extrinsics" : "";

    // Every scan's stamp, read once here; the points when a scan is wanted.
    std::vector<rosbag::MessageInstance> messages;
    std::vector<double> stamps;
    std::string lidar_frame;
    {
      rosbag::View view(*bag, rosbag::TopicQuery(lidar));
      for (const rosbag::MessageInstance& m : view) {
        const auto pc = m.instantiate<PointCloud2>();
        if (!pc) throw IoError(file, lidar + " message " + std::to_string(messages.size()) + ": not a PointCloud2");
        messages.push_back(m);
        stamps.push_back(seconds(pc->header.stamp));
        if (lidar_frame.empty()) {
          const PointCloud2Msg first = view_of(*pc);
          lidar_frame = first.frame_id;
          d.scan_fields = describe_fields(first);
        }
      }
    }
    if (messages.empty()) throw IoError(file, "topic " + lidar + " holds no scans");
    std::vector<rosbag::MessageInstance> sorted;
    for (const auto i : order_by_stamp(d, stamps, [&](std::size_t k) { return file.string() + ": " + lidar + " message " + std::to_string(k); }))
      sorted.push_back(messages[i]);
    d.scans = std::make_shared<BagScans>(bag, file, lidar, std::move(sorted));

    std::string imu_frame, gps_frame;
    for_each_message<NavSatFix>(*bag, gps, [&](const NavSatFix::ConstPtr& m, std::size_t k) {
      if (!m) throw IoError(file, gps + " message " + std::to_string(k) + ": not a NavSatFix");
      NavSatFixMsg v;
      v.stamp = seconds(m->header.stamp);
      v.frame_id.assign(m->header.frame_id.begin(), m->header.frame_id.end());
      v.status = m->status.status;
      v.service = m->status.service;
      v.latitude = m->latitude;
      v.longitude = m->longitude;
      v.altitude = m->altitude;
      std::copy(m->position_covariance.begin(), m->position_covariance.end(), v.position_covariance.begin());
      v.position_covariance_type = m->position_covariance_type;
      d.gps.push_back(gps_fix_from(v));
      if (gps_frame.empty()) gps_frame = v.frame_id;
    });
    for_each_message<Imu>(*bag, imu, [&](const Imu::ConstPtr& m, std::size_t k) {
      if (!m) throw IoError(file, imu + " message " + std::to_string(k) + ": not an Imu");
      ImuMsg v;
      v.stamp = seconds(m->header.stamp);
      v.frame_id.assign(m->header.frame_id.begin(), m->header.frame_id.end());
      v.orientation = Eigen::Quaterniond(m->orientation.w, m->orientation.x, m->orientation.y, m->orientation.z);
      v.orientation_covariance0 = m->orientation_covariance[0];
      v.angular_velocity = {m->angular_velocity.x, m->angular_velocity.y, m->angular_velocity.z};
      v.linear_acceleration = {m->linear_acceleration.x, m->linear_acceleration.y, m->linear_acceleration.z};
      d.imu.push_back(imu_sample_from(v));
      if (imu_frame.empty()) imu_frame = v.frame_id;
    });
    std::vector<StaticTransform> transforms;
    if (types.count("/tf_static"))
      for_each_message<TFMessage>(*bag, "/tf_static", [&](const TFMessage::ConstPtr& m, std::size_t) {
        if (!m) return;
        for (const auto& t : m->transforms) {
          StaticTransform s;
          s.parent.assign(t.header.frame_id.begin(), t.header.frame_id.end());
          s.child.assign(t.child_frame_id.begin(), t.child_frame_id.end());
          s.T = Eigen::Translation3d(t.transform.translation.x, t.transform.translation.y, t.transform.translation.z) *
                Eigen::Quaterniond(t.transform.rotation.w, t.transform.rotation.x, t.transform.rotation.y,
                                   t.transform.rotation.z).normalized();
          transforms.push_back(s);
        }
      });
    finish_bag_dataset(d, lidar_frame, imu_frame, gps_frame, transforms);
  } catch (const IoError&) {
    throw;
  } catch (const std::exception& e) {
    // rosbag's own errors, and ROS serialisation's (a message shorter than its type: StreamOverrunException).
    throw IoError(file, std::string("unreadable bag (") + e.what() + ")");
  }
  return d;
}

}  // namespace artslam
