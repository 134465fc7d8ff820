#include "core/io/kitti_calib.hpp"

#include <map>
#include <string>
#include <vector>

#include "core/io/io_error.hpp"
#include "core/io/text_parse.hpp"
#include "core/io/trajectory_io.hpp"

namespace artslam {

namespace {

// "key: numbers" lines; lines whose values are not numbers (e.g. calib_time) are ignored.
std::map<std::string, std::pair<std::size_t, std::vector<double>>> read_keyed_numbers(
    const std::filesystem::path& file) {
  std::map<std::string, std::pair<std::size_t, std::vector<double>>> entries;
  const auto lines = read_lines(file);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto colon = lines[i].find(':');
    if (colon == std::string::npos) continue;
    std::string key = lines[i].substr(0, colon);
    key.erase(0, key.find_first_not_of(" \t"));
    if (auto values = parse_numbers(std::string_view(lines[i]).substr(colon + 1)))
      entries[key] = {i + 1, std::move(*values)};
  }
  return entries;
}

const std::vector<double>& require(const std::filesystem::path& file,
                                   const std::map<std::string, std::pair<std::size_t, std::vector<double>>>& e,
                                   const std::string& key, std::size_t count) {
  const auto it = e.find(key);
  if (it == e.end()) throw IoError(file, "missing '" + key + ":' line");
  if (it->second.second.size() != count)
    throw IoError(file, it->second.first,
                  "'" + key + ":' needs " + std::to_string(count) + " numbers, found " +
                      std::to_string(it->second.second.size()));
  return it->second.second;
}

Eigen::Isometry3d make_pose(const std::filesystem::path& file, const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  if ((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || r.determinant() < 0)
    throw IoError(file, "rotation is not orthonormal");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = nearest_rotation(r);
  pose.translation() = t;
  return pose;
}

}  // namespace

Eigen::Isometry3d read_kitti_rt_calib(const std::filesystem::path& file) {
  const auto entries = read_keyed_numbers(file);
  const auto& r = require(file, entries, "R", 9);
  const auto& t = require(file, entries, "T", 3);
  Eigen::Matrix3d rot;
  for (int i = 0; i < 9; ++i) rot(i / 3, i % 3) = r[static_cast<std::size_t>(i)];
  return make_pose(file, rot, Eigen::Vector3d(t[0], t[1], t[2]));
}

Eigen::Isometry3d read_kitti_odometry_tr(const std::filesystem::path& file) {
  const auto entries = read_keyed_numbers(file);
  const auto& v = require(file, entries, "Tr", 12);
  Eigen::Matrix3d rot;
  Eigen::Vector3d t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rot(r, c) = v[static_cast<std::size_t>(4 * r + c)];
    t(r) = v[static_cast<std::size_t>(4 * r + 3)];
  }
  return make_pose(file, rot, t);
}

}  // namespace artslam
