#include "core/io/dataset.hpp"

#include <algorithm>

#include "core/io/io_error.hpp"
#include "core/io/kitti_calib.hpp"
#include "core/io/pcd_header.hpp"
#include "core/io/point_times.hpp"
#include "core/io/ros2_bag.hpp"
#include "core/io/rosbag1.hpp"
#include "core/io/text_parse.hpp"

namespace artslam {

namespace fs = std::filesystem;

std::string_view to_string(DatasetKind kind) {
  switch (kind) {
    case DatasetKind::kKittiOdometry: return "kitti_odometry";
    case DatasetKind::kKittiRaw: return "kitti_raw";
    case DatasetKind::kPcdFolder: return "pcd_folder";
    case DatasetKind::kRos1Bag: return "ros1_bag";
    case DatasetKind::kRos2Bag: return "ros2_bag";
  }
  return "unknown";
}

namespace {

constexpr double kAssumedRateHz = 10.0;

std::vector<fs::path> files_with_extension(const fs::path& dir, std::string_view ext) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_regular_file() && entry.path().extension() == ext) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}
bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// Timestamps must not go backwards; equal stamps are suspicious but survivable.
void check_monotonic(const fs::path& file, const std::vector<double>& stamps, std::vector<std::string>& warnings) {
  for (std::size_t i = 1; i < stamps.size(); ++i) {
    if (stamps[i] < stamps[i - 1])
      throw IoError(file, i + 1, "timestamp goes backwards (" + std::to_string(stamps[i]) + " < " +
                                     std::to_string(stamps[i - 1]) + ")");
    if (stamps[i] == stamps[i - 1])
      warnings.push_back(file.string() + ":" + std::to_string(i + 1) + ": timestamp repeats the previous one");
  }
}

std::vector<double> read_seconds_file(const fs::path& file) {
  std::vector<double> stamps;
  const auto lines = read_lines(file);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (is_blank(lines[i])) continue;
    const auto v = parse_numbers(lines[i]);
    if (!v || v->size() != 1 || !std::isfinite((*v)[0]))
      throw IoError(file, i + 1, "expected one timestamp in seconds");
    stamps.push_back((*v)[0]);
  }
  return stamps;
}

std::vector<double> read_datetime_file(const fs::path& file) {
  std::vector<double> stamps;
  const auto lines = read_lines(file);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (is_blank(lines[i])) continue;
    const auto t = parse_kitti_datetime(lines[i]);
    if (!t) throw IoError(file, i + 1, "expected a timestamp 'YYYY-MM-DD HH:MM:SS.fffffffff', found '" + lines[i] + "'");
    stamps.push_back(*t);
  }
  return stamps;
}

void require_count(const fs::path& file, std::size_t found, std::size_t expected, const char* what) {
  if (found != expected)
    throw IoError(file, "holds " + std::to_string(found) + " " + what + " but the drive has " +
                            std::to_string(expected) + " scans");
}

std::vector<double> assumed_stamps(std::size_t n) {
  std::vector<double> stamps(n);
  for (std::size_t i = 0; i < n; ++i) stamps[i] = static_cast<double>(i) / kAssumedRateHz;
  return stamps;
}

// times.txt (seconds, one line a scan) beside the scans; without it, 10 Hz with a warning.
void read_times_or_assume(Dataset& d, const fs::path& times) {
  if (is_file(times)) {
    d.stamps = read_seconds_file(times);
    require_count(times, d.stamps.size(), d.size(), "timestamps");
    check_monotonic(times, d.stamps, d.warnings);
  } else {
    d.warnings.push_back(times.string() + ": missing; assuming 10 Hz scans");
    d.stamps = assumed_stamps(d.size());
  }
}

// The simulator's layout (and any drive a user prepares that way): DIR/groundtruth/poses_lidar_kitti.txt.
void find_lidar_ground_truth(Dataset& d) {
  const fs::path file = d.root / "groundtruth" / "poses_lidar_kitti.txt";
  if (is_file(file)) d.ground_truth = GroundTruthSource{"lidar_poses_kitti", file};
}

Dataset open_kitti_odometry(const fs::path& root) {
  Dataset d;
  d.kind = DatasetKind::kKittiOdometry;
  d.root = root;
  d.scans = scan_files(files_with_extension(root / "velodyne", ".bin"));
  if (d.size() == 0) throw IoError(root / "velodyne", "no .bin scans in the sequence folder");
  read_times_or_assume(d, root / "times.txt");
  const fs::path calib = root / "calib.txt";
  if (is_file(calib)) {
    d.T_cam_lidar = read_kitti_odometry_tr(calib);
  } else {
    d.warnings.push_back(calib.string() + ": missing; ground truth cannot be converted to the LiDAR frame");
  }
  // Official layout: dataset/sequences/NN and dataset/poses/NN.txt.
  const fs::path truth = root.parent_path().parent_path() / "poses" / (root.filename().string() + ".txt");
  if (is_file(truth) && d.T_cam_lidar) d.ground_truth = GroundTruthSource{"kitti_odometry_poses", truth};
  if (!d.ground_truth) find_lidar_ground_truth(d);
  return d;
}

std::optional<fs::path> find_calib(const fs::path& drive, const char* name) {
  for (const fs::path& dir : {drive, drive.parent_path()})
    if (is_file(dir / name)) return dir / name;
  return std::nullopt;
}

Dataset open_kitti_raw(const fs::path& root) {
  Dataset d;
  d.kind = DatasetKind::kKittiRaw;
  d.root = root;
  auto scans = files_with_extension(root / "velodyne_points" / "data", ".bin");
  if (scans.empty()) throw IoError(root / "velodyne_points" / "data", "no .bin scans in the drive");
  // Per-point times (the simulator's rolling sweep): one sidecar a scan, named as the scan.
  std::vector<fs::path> point_times;
  const fs::path times_dir = root / "velodyne_points" / "point_times";
  if (is_dir(times_dir)) {
    for (const auto& scan : scans) {
      point_times.push_back(times_dir / scan.filename());
      if (!is_file(point_times.back())) throw IoError(point_times.back(), "missing: every scan needs its point times");
    }
  }
  if (!point_times.empty())
    d.scan_fields = "x y z intensity (float32); per-point time: velodyne_points/point_times (float32 s from the stamp)";
  d.scans = scan_files(std::move(scans), std::move(point_times));
  const fs::path times = root / "velodyne_points" / "timestamps.txt";
  if (!is_file(times)) throw IoError(times, "missing: a KITTI raw drive needs its scan timestamps");
  d.stamps = read_datetime_file(times);
  require_count(times, d.stamps.size(), d.size(), "timestamps");
  check_monotonic(times, d.stamps, d.warnings);

  if (const auto calib = find_calib(root, "calib_imu_to_velo.txt")) {
    d.T_lidar_imu = read_kitti_rt_calib(*calib);
  } else {
    d.warnings.push_back((root / "calib_imu_to_velo.txt").string() +
                         ": missing (also in the parent folder); GPS/IMU lever arm unknown");
  }

  const fs::path oxts_dir = root / "oxts" / "data";
  if (is_dir(oxts_dir)) {
    const auto packets = files_with_extension(oxts_dir, ".txt");
    const fs::path oxts_times_file = root / "oxts" / "timestamps.txt";
    std::vector<double> oxts_stamps;
    if (is_file(oxts_times_file)) {
      oxts_stamps = read_datetime_file(oxts_times_file);
      require_count(oxts_times_file, oxts_stamps.size(), packets.size(), "timestamps for the OXTS packets, "
                                                                           "which");
      check_monotonic(oxts_times_file, oxts_stamps, d.warnings);
    } else if (packets.size() == d.size()) {
      d.warnings.push_back(oxts_times_file.string() + ": missing; OXTS packets take their scans' timestamps");
      oxts_stamps = d.stamps;
    } else {
      throw IoError(oxts_times_file, "missing, and the OXTS packets do not pair one to one with the scans");
    }
    for (std::size_t i = 0; i < packets.size(); ++i) {
      d.oxts.push_back(read_oxts_file(packets[i]));
      d.gps.push_back(gps_fix_from_oxts(d.oxts.back(), oxts_stamps[i]));
      d.imu.push_back(imu_sample_from_oxts(d.oxts.back(), oxts_stamps[i]));
    }
  }
  find_lidar_ground_truth(d);
  if (!d.ground_truth && d.oxts.size() == d.size() && d.T_lidar_imu) d.ground_truth = GroundTruthSource{"oxts", {}};
  return d;
}

// The first scan's fields as its header gives them (`artslam info`), with the per-point time convention found.
std::string describe_pcd_fields(const fs::path& file) {
  const PcdHeader h = check_pcd_file(file);
  std::string s;
  std::vector<NamedField> named;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    s += (s.empty() ? "" : " ") + h.fields[i] + ":" + h.types[i] + std::to_string(h.sizes[i]);
    named.push_back({h.fields[i], pcd_field_datatype(h.types[i], h.sizes[i])});
  }
  if (const auto t = find_point_time_field(named).kind; t != PointTimeField::kNone)
    s += "; per-point time: " + std::string(to_string(t));
  return s;
}

Dataset open_pcd_folder(const fs::path& root) {
  Dataset d;
  d.kind = DatasetKind::kPcdFolder;
  d.root = root;
  const auto files = files_with_extension(root, ".pcd");
  if (!files.empty()) d.scan_fields = describe_pcd_fields(files.front());
  d.scans = scan_files(files);
  read_times_or_assume(d, root / "times.txt");
  find_lidar_ground_truth(d);
  return d;
}

std::optional<DatasetKind> kind_of(const fs::path& dir) {
  if (is_dir(dir / "velodyne_points" / "data")) return DatasetKind::kKittiRaw;
  if (is_dir(dir / "velodyne") && !files_with_extension(dir / "velodyne", ".bin").empty())
    return DatasetKind::kKittiOdometry;
  if (!files_with_extension(dir, ".pcd").empty()) return DatasetKind::kPcdFolder;
  return std::nullopt;
}

void find_below(const fs::path& dir, int depth, std::vector<fs::path>& found) {
  if (depth == 0) return;
  std::error_code ec;
  std::vector<fs::path> children;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_directory()) children.push_back(entry.path());
  std::sort(children.begin(), children.end());
  for (const auto& child : children) {
    if (kind_of(child)) found.push_back(child);
    else find_below(child, depth - 1, found);
  }
}

Dataset open_at(const fs::path& root, DatasetKind kind) {
  switch (kind) {
    case DatasetKind::kKittiOdometry: return open_kitti_odometry(root);
    case DatasetKind::kKittiRaw: return open_kitti_raw(root);
    case DatasetKind::kPcdFolder: return open_pcd_folder(root);
    case DatasetKind::kRos1Bag:
    case DatasetKind::kRos2Bag: break;
  }
  throw IoError(root, "unknown dataset kind");
}

}  // namespace

Dataset open_dataset(const fs::path& path, const DatasetTopics& topics, const BagOpeners& openers) {
  if (is_file(path) && path.extension() == ".bag") return open_ros1_bag(fs::absolute(path), topics);
  if (is_file(path) && (path.extension() == ".mcap" || path.extension() == ".db3"))
    return open_ros2_bag(fs::absolute(path), topics, openers);
  if (!is_dir(path)) throw IoError(path, "not a folder nor a bag file (name the folder of a drive, a .bag, .mcap or .db3)");
  const fs::path root = fs::weakly_canonical(fs::absolute(path));
  if (is_file(root / "metadata.yaml")) return open_ros2_bag(root, topics, openers);
  if (const auto kind = kind_of(root)) return open_at(root, *kind);
  std::vector<fs::path> found;
  find_below(root, 3, found);
  if (found.size() == 1) return open_at(found.front(), *kind_of(found.front()));
  if (found.empty())
    throw IoError(root, "no dataset here: expected a KITTI odometry sequence (velodyne/*.bin), a KITTI raw drive "
                        "(velodyne_points/data/*.bin) or a folder of .pcd files");
  std::string list;
  for (const auto& f : found) list += "\n  " + f.string();
  throw IoError(root, "holds " + std::to_string(found.size()) + " datasets; name one:" + list);
}

Scan Dataset::load_scan(std::size_t i, CloudReadReport* report) const {
  if (i >= size()) throw IoError(root, "scan " + std::to_string(i) + " does not exist (" + std::to_string(size()) +
                                           " scans)");
  Scan scan;
  scan.seq = i;
  scan.stamp = stamps[i];
  CloudReadReport own;
  if (!report) report = &own;
  auto cloud = scans->read(i, report);
  if (report->time_origin) anchor_point_times(*cloud, *report->time_origin, scan.stamp);
  scan.cloud = std::move(cloud);
  return scan;
}

Trajectory Dataset::load_ground_truth() const {
  if (!ground_truth) throw IoError(root, "the dataset has no ground truth");
  Trajectory truth;
  if (ground_truth->kind == "oxts") {
    truth = lidar_poses_from_oxts(oxts, *T_lidar_imu);
  } else if (ground_truth->kind == "kitti_odometry_poses") {
    truth = camera_to_lidar(read_kitti_trajectory(ground_truth->file), *T_cam_lidar);
  } else {
    truth = read_kitti_trajectory(ground_truth->file);
  }
  const fs::path where = ground_truth->file.empty() ? root / "oxts" : ground_truth->file;
  if (truth.size() < size())
    throw IoError(where, "ground truth holds " + std::to_string(truth.size()) + " poses for " +
                             std::to_string(size()) + " scans");
  truth.poses.resize(size());  // official truth files may cover more frames than a clip holds
  truth.stamps = stamps;
  make_relative_to_first(truth);  // whatever the file's origin
  return truth;
}

}  // namespace artslam
