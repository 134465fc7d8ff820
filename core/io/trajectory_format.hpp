#pragma once
#include <filesystem>
#include <optional>
#include <string_view>

#include "core/io/trajectory_io.hpp"

namespace artslam {

enum class TrajectoryFormat { kitti, tum };
std::string_view to_string(TrajectoryFormat format);
std::optional<TrajectoryFormat> parse_trajectory_format(std::string_view text);

// Guesses from the first line that is not blank or a '#' comment: 12 numbers is KITTI, 8 is TUM.
// Throws IoError naming the file if it cannot be read, holds no pose, or is neither.
TrajectoryFormat detect_trajectory_format(const std::filesystem::path& file);

// Reads the file in the given format (guessed when nullopt). Throws IoError if it holds no pose.
Trajectory read_trajectory(const std::filesystem::path& file, std::optional<TrajectoryFormat> format);

}  // namespace artslam
