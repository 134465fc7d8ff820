#pragma once
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/bag_reader.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/oxts.hpp"
#include "core/io/scan_source.hpp"
#include "core/io/trajectory_io.hpp"
#include "core/types/scan.hpp"
#include "core/types/sensors.hpp"

namespace artslam {

enum class DatasetKind { kKittiOdometry, kKittiRaw, kPcdFolder, kRos1Bag, kRos2Bag };
std::string_view to_string(DatasetKind kind);

// Where a drive's ground truth comes from, if it has one.
struct GroundTruthSource {
  std::string kind;            // "kitti_odometry_poses", "lidar_poses_kitti", "oxts"
  std::filesystem::path file;  // empty for "oxts" (computed from the packets)
};

// A recorded drive: its scans (read on demand from their source: a folder's files in name order, a bag's
// messages), their timestamps, GPS/IMU and calibration. Every command reads drives through this, whatever
// their format.
struct Dataset {
  DatasetKind kind = DatasetKind::kPcdFolder;
  std::filesystem::path root;
  ScanSourcePtr scans;
  std::vector<double> stamps;  // seconds, one per scan, never decreasing

  std::vector<OxtsRecord> oxts;  // KITTI raw: one packet per scan
  std::vector<GpsFix> gps;
  std::vector<ImuSample> imu;

  // X_lidar = T_lidar_imu · X_imu. GPS positions refer to the IMU/GPS unit's origin, so this is also the
  // lever arm between the GPS position and the LiDAR.
  std::optional<Eigen::Isometry3d> T_lidar_imu;
  // KITTI odometry `Tr`: X_cam0 = Tr · X_lidar.
  std::optional<Eigen::Isometry3d> T_cam_lidar;

  std::optional<GroundTruthSource> ground_truth;
  std::vector<std::string> warnings;  // things the user should know (assumed rates, missing calib, ...)

  // What a recording holds (a bag's topics), for `artslam info`: each stream, the one read as what.
  struct Stream {
    std::string topic, type;
    std::size_t messages = 0;
    double first = 0, last = 0;  // stamps of its first and last message (recording time)
    std::string used_as;         // "scans", "gps", "imu", "extrinsics" or ""
  };
  std::vector<Stream> streams;
  std::string scan_fields;                // the scans' point fields as recorded, "" when not known
  std::vector<std::string> static_frames;  // "parent -> child" of the static transforms

  std::size_t size() const { return scans ? scans->size() : 0; }
  double duration() const { return stamps.size() < 2 ? 0.0 : stamps.back() - stamps.front(); }

  // Reads scan i. Non-finite points are dropped and counted in `report`.
  Scan load_scan(std::size_t i, CloudReadReport* report = nullptr) const;

  // Ground truth as LiDAR poses, frame 0 = identity (KITTI odometry truth converted with Tr).
  Trajectory load_ground_truth() const;
};

// The topics of a bag's streams; empty: the one topic of its type (an error lists them when there are several).
struct DatasetTopics {
  std::string lidar, gps, imu;
};

// Recognises the dataset at `path`: a ROS 1 bag (a .bag file), a ROS 2 bag (a rosbag2 folder with its
// metadata.yaml, a .mcap or a .db3 file; `openers.sqlite` reads .db3), a KITTI odometry sequence
// (…/sequences/NN), a KITTI raw drive (…/<date>_drive_NNNN_sync) or a folder of PCD files; `topics` names a
// bag's streams. A folder that is none of these but holds exactly one of them a few levels down is taken as
// that one. Throws IoError with the reason otherwise.
Dataset open_dataset(const std::filesystem::path& path, const DatasetTopics& topics = {}, const BagOpeners& openers = {});

}  // namespace artslam
