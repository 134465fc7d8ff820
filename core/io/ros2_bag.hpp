#pragma once
#include <filesystem>
#include <vector>

#include "core/io/bag_reader.hpp"
#include "core/io/dataset.hpp"

namespace artslam {

// A ROS 2 recording: a rosbag2 folder (metadata.yaml and its .mcap or .db3 files, one after another; each
// message zstd'd when its compression mode is MESSAGE), or a bare .mcap or .db3 file. Scans, GPS, IMU and
// /tf_static as for a ROS 1 bag (core/io/rosbag1.hpp); messages in CDR. `openers.sqlite` reads .db3 files.
// Throws IoError naming the file (and the topic and message index).
Dataset open_ros2_bag(const std::filesystem::path& path, const DatasetTopics& topics, const BagOpeners& openers);

// The drive the messages of one recording make (its files in order; `root` names it).
Dataset dataset_from_bags(const std::vector<BagReaderPtr>& bags, const std::filesystem::path& root,
                          const DatasetTopics& topics);

}  // namespace artslam
