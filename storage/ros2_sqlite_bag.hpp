#pragma once
#include <filesystem>

#include "core/io/bag_reader.hpp"

namespace artslam::storage {

// A rosbag2 SQLite file (.db3: tables topics and messages, CDR payloads) as a bag, opened read-only. Scans'
// payloads are not read at open beyond their header (SQLite's incremental blob reads). Throws IoError naming
// the file.
BagReaderPtr open_ros2_sqlite(const std::filesystem::path& db3);

// What open_dataset needs to read every bag format (core reads all but this one).
BagOpeners bag_openers();

}  // namespace artslam::storage
