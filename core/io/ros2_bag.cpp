#include "core/io/ros2_bag.hpp"

#include <yaml-cpp/yaml.h>
#include <zstd.h>

#include <algorithm>
#include <map>

#include "core/io/bag_dataset.hpp"
#include "core/io/cdr.hpp"
#include "core/io/io_error.hpp"
#include "core/io/mcap.hpp"

namespace artslam {

namespace fs = std::filesystem;

namespace {

// One message of one of the recording's files.
struct Located {
  std::size_t bag = 0;
  BagMessageRef ref;
};

// rosbag2's MESSAGE compression: each message's bytes are one zstd frame.
std::vector<std::uint8_t> unzstd(std::span<const std::uint8_t> in, const std::string& where) {
  const auto size = ZSTD_getFrameContentSize(in.data(), in.size());
  if (size == ZSTD_CONTENTSIZE_ERROR || size == ZSTD_CONTENTSIZE_UNKNOWN || size > (1ull << 31))
    throw IoError(where, "not a zstd frame with its size (the bag's compression mode is MESSAGE)");
  std::vector<std::uint8_t> out(size);
  const auto n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
  if (ZSTD_isError(n) || n != size) throw IoError(where, std::string("zstd: ") + (ZSTD_isError(n) ? ZSTD_getErrorName(n) : "short"));
  return out;
}

class ZstdMessages : public BagReader {
 public:
  explicit ZstdMessages(BagReaderPtr inner) : inner_(std::move(inner)) {}
  const fs::path& file() const override { return inner_->file(); }
  const std::vector<BagTopic>& topics() const override { return inner_->topics(); }
  std::vector<std::string> warnings() const override { return inner_->warnings(); }
  void scan(const std::function<bool(std::uint32_t)>&,
            const std::function<void(const BagMessageRef&, std::span<const std::uint8_t>)>& visit) const override {
    inner_->scan([](std::uint32_t) { return true; }, [&](const BagMessageRef& ref, std::span<const std::uint8_t> bytes) {
      visit(ref, unzstd(bytes, where(ref)));
    });
  }
  std::vector<std::uint8_t> read(const BagMessageRef& ref) const override { return unzstd(inner_->read(ref), where(ref)); }

 private:
  std::string where(const BagMessageRef& ref) const {
    return inner_->file().string() + ": " + inner_->topics().at(ref.topic).name + " message at " + std::to_string(ref.where);
  }
  BagReaderPtr inner_;
};

class Ros2Scans : public ScanSource {
 public:
  Ros2Scans(std::vector<BagReaderPtr> bags, std::string topic, std::vector<Located> messages, std::vector<std::size_t> index)
      : bags_(std::move(bags)), topic_(std::move(topic)), messages_(std::move(messages)), index_(std::move(index)) {}
  std::size_t size() const override { return messages_.size(); }
  std::string name(std::size_t i) const override {
    return bags_.at(messages_.at(i).bag)->file().string() + ": " + topic_ + " message " + std::to_string(index_.at(i));
  }
  PointCloudPtr read(std::size_t i, CloudReadReport* report) const override {
    const auto& m = messages_.at(i);
    const std::vector<std::uint8_t> bytes = bags_[m.bag]->read(m.ref);
    try {
      return cloud_from_pointcloud2(pointcloud2_from_cdr(bytes), name(i), report);
    } catch (const CdrError& e) {
      throw IoError(name(i), std::string("not a readable sensor_msgs/msg/PointCloud2: ") + e.what());
    }
  }

 private:
  std::vector<BagReaderPtr> bags_;
  std::string topic_;
  std::vector<Located> messages_;
  std::vector<std::size_t> index_;  // each scan's index among its topic's messages
};

struct Rosbag2Folder {
  std::vector<fs::path> files;
  bool zstd_messages = false;
  std::string storage;
};

Rosbag2Folder read_metadata(const fs::path& dir) {
  const fs::path meta = dir / "metadata.yaml";
  Rosbag2Folder f;
  try {
    const YAML::Node info = YAML::LoadFile(meta.string())["rosbag2_bagfile_information"];
    if (!info) throw IoError(meta, "no rosbag2_bagfile_information: not a rosbag2 metadata file");
    f.storage = info["storage_identifier"] ? info["storage_identifier"].as<std::string>() : "";
    const std::string format = info["compression_format"] ? info["compression_format"].as<std::string>() : "";
    const std::string mode = info["compression_mode"] ? info["compression_mode"].as<std::string>() : "";
    if (!mode.empty() && mode != "NONE") {
      if (format != "zstd") throw IoError(meta, "compression_format '" + format + "' is not read (zstd only)");
      if (mode == "MESSAGE") f.zstd_messages = true;
      else if (mode != "FILE") throw IoError(meta, "compression_mode '" + mode + "' is not one of FILE, MESSAGE");
    }
    for (const auto& p : info["relative_file_paths"]) {
      fs::path file = dir / p.as<std::string>();
      // FILE mode: each file zstd'd whole; read once uncompressed beside it (`zstd -d FILE`).
      if (mode == "FILE" && file.extension() == ".zstd") {
        fs::path plain = file;
        plain.replace_extension();
        if (!fs::exists(plain))
          throw IoError(file, "compressed whole (rosbag2's FILE mode): uncompress it beside itself first (zstd -d '" +
                                  file.string() + "')");
        file = plain;
      }
      if (!fs::is_regular_file(file)) throw IoError(meta, "lists " + file.string() + ", which is not there");
      f.files.push_back(file);
    }
  } catch (const YAML::Exception& e) {
    throw IoError(meta, std::string("unreadable: ") + e.what());
  }
  if (f.files.empty()) throw IoError(meta, "lists no files (relative_file_paths)");
  return f;
}

BagReaderPtr open_file(const fs::path& file, const BagOpeners& openers) {
  if (file.extension() == ".mcap") return open_mcap(file);
  if (file.extension() == ".db3") {
    if (!openers.sqlite) throw IoError(file, "a rosbag2 SQLite file: this program was built without its reader");
    return openers.sqlite(file);
  }
  throw IoError(file, "neither .mcap nor .db3: not a ROS 2 bag file");
}

}  // namespace

Dataset open_ros2_bag(const fs::path& path, const DatasetTopics& topics, const BagOpeners& openers) {
  std::vector<BagReaderPtr> bags;
  if (fs::is_directory(path)) {
    const Rosbag2Folder folder = read_metadata(path);
    for (const auto& f : folder.files) {
      auto bag = open_file(f, openers);
      bags.push_back(folder.zstd_messages ? std::make_shared<ZstdMessages>(std::move(bag)) : std::move(bag));
    }
  } else {
    bags.push_back(open_file(path, openers));
  }
  return dataset_from_bags(bags, path, topics);
}

Dataset dataset_from_bags(const std::vector<BagReaderPtr>& bags, const fs::path& root, const DatasetTopics& wanted) {
  Dataset d;
  d.kind = DatasetKind::kRos2Bag;
  d.root = root;
  // Topics by name across the files; a topic is the same type in each.
  std::map<std::string, std::string> types, recorded;
  for (const auto& bag : bags)
    for (const auto& t : bag->topics()) {
      const auto [it, added] = recorded.emplace(t.name, t.type);
      if (!added && it->second != t.type)
        throw IoError(bag->file(), "topic " + t.name + " is " + t.type + " here and " + it->second + " in an earlier file");
      types[t.name] = ros1_type_name(t.type);
    }
  const std::string lidar = choose_topic(root, types, kCloudType, wanted.lidar, "--lidar-topic", true);
  const std::string gps = choose_topic(root, types, kFixType, wanted.gps, "--gps-topic", false);
  const std::string imu = choose_topic(root, types, kImuType, wanted.imu, "--imu-topic", false);
  const std::string tf = types.count("/tf_static") && types["/tf_static"] == kTfType ? "/tf_static" : "";
  for (const auto& bag : bags)
    for (const auto& t : bag->topics())
      if ((t.name == lidar || t.name == gps || t.name == imu || t.name == tf) && t.encoding != "cdr")
        throw IoError(bag->file(), "topic " + t.name + " is encoded as '" + t.encoding + "': only cdr (ROS 2) is read");

  std::map<std::string, Dataset::Stream> streams;
  std::vector<Located> scans;
  std::vector<double> stamps;
  std::vector<StaticTransform> transforms;
  std::string lidar_frame, imu_frame, gps_frame;
  for (std::size_t b = 0; b < bags.size(); ++b) {
    const BagReader& bag = *bags[b];
    std::vector<std::string> topic(bag.topics().size());
    for (std::size_t i = 0; i < topic.size(); ++i) topic[i] = bag.topics()[i].name;
    const auto whole = [&](std::uint32_t t) { return topic[t] != lidar; };
    bag.scan(whole, [&](const BagMessageRef& ref, std::span<const std::uint8_t> bytes) {
      const std::string& name = topic[ref.topic];
      auto& s = streams[name];
      const double when = 1e-9 * static_cast<double>(ref.log_time);
      if (s.messages == 0) s = {name, recorded[name], 0, when, when, ""};
      s.first = std::min(s.first, when), s.last = std::max(s.last, when);
      const std::size_t k = s.messages++;
      if (name != lidar && name != gps && name != imu && name != tf) return;
      try {
        if (name == lidar) {
          std::string frame;
          stamps.push_back(header_stamp_from_cdr(bytes, &frame));
          scans.push_back({b, ref});
          if (lidar_frame.empty()) lidar_frame = frame;
        } else if (name == gps) {
          const NavSatFixMsg m = navsatfix_from_cdr(bytes);
          d.gps.push_back(gps_fix_from(m));
          if (gps_frame.empty()) gps_frame = m.frame_id;
        } else if (name == imu) {
          const ImuMsg m = imu_from_cdr(bytes);
          d.imu.push_back(imu_sample_from(m));
          if (imu_frame.empty()) imu_frame = m.frame_id;
        } else {
          for (auto& t : tf_message_from_cdr(bytes)) transforms.push_back(std::move(t));
        }
      } catch (const CdrError& e) {
        throw IoError(bag.file(), name + " message " + std::to_string(k) + ": not a readable " + recorded[name] + ": " + e.what());
      }
    });
    for (auto& w : bag.warnings()) d.warnings.push_back(std::move(w));
  }
  for (auto& [name, s] : streams) {
    s.used_as = name == lidar ? "scans" : name == gps ? "gps" : name == imu ? "imu" : name == tf ? "extrinsics" : "";
    d.streams.push_back(s);
  }
  if (scans.empty()) throw IoError(root, "topic " + lidar + " holds no scans");

  const auto name_of = [&](std::size_t k) { return bags[scans[k].bag]->file().string() + ": " + lidar + " message " + std::to_string(k); };
  std::vector<Located> sorted;
  std::vector<std::size_t> sorted_index;
  for (const auto i : order_by_stamp(d, stamps, name_of)) sorted.push_back(scans[i]), sorted_index.push_back(i);
  {
    const auto& first = scans.front();
    const std::vector<std::uint8_t> bytes = bags[first.bag]->read(first.ref);
    try {
      d.scan_fields = describe_fields(pointcloud2_from_cdr(bytes));
    } catch (const CdrError& e) {
      throw IoError(name_of(0), std::string("not a readable sensor_msgs/msg/PointCloud2: ") + e.what());
    }
  }
  d.scans = std::make_shared<Ros2Scans>(bags, lidar, std::move(sorted), std::move(sorted_index));
  finish_bag_dataset(d, lidar_frame, imu_frame, gps_frame, transforms);
  return d;
}

}  // namespace artslam
