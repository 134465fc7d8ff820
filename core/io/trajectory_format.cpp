#include "core/io/trajectory_format.hpp"

#include "core/io/io_error.hpp"
#include "core/io/text_parse.hpp"

namespace artslam {

std::string_view to_string(TrajectoryFormat format) {
  return format == TrajectoryFormat::kitti ? "kitti" : "tum";
}

std::optional<TrajectoryFormat> parse_trajectory_format(std::string_view text) {
  if (text == "kitti") return TrajectoryFormat::kitti;
  if (text == "tum") return TrajectoryFormat::tum;
  return std::nullopt;
}

TrajectoryFormat detect_trajectory_format(const std::filesystem::path& file) {
  const auto lines = read_lines(file);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& line = lines[i];
    if (is_blank(line) || line[line.find_first_not_of(" \t")] == '#') continue;
    const auto values = parse_numbers(line);
    if (values && values->size() == 12) return TrajectoryFormat::kitti;
    if (values && values->size() == 8) return TrajectoryFormat::tum;
    throw IoError(file, i + 1, "neither KITTI (12 numbers a line) nor TUM (t tx ty tz qx qy qz qw)");
  }
  throw IoError(file, "holds no poses");
}

Trajectory read_trajectory(const std::filesystem::path& file, std::optional<TrajectoryFormat> format) {
  const auto f = format ? *format : detect_trajectory_format(file);
  auto trajectory = f == TrajectoryFormat::kitti ? read_kitti_trajectory(file) : read_tum_trajectory(file);
  if (trajectory.size() == 0) throw IoError(file, "holds no poses");
  return trajectory;
}

}  // namespace artslam
