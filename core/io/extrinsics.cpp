#include "core/io/extrinsics.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <vector>

#include "core/io/io_error.hpp"

namespace artslam {

namespace {

std::vector<double> numbers(const YAML::Node& node, const std::filesystem::path& file, const std::string& key, std::size_t n) {
  if (!node.IsSequence() || node.size() != n)
    throw IoError(file, "T_lidar_imu." + key + ": expected a list of " + std::to_string(n) + " numbers");
  std::vector<double> v;
  for (const auto& x : node) {
    double d = 0;
    try {
      d = x.as<double>();
    } catch (const YAML::Exception&) {
      throw IoError(file, "T_lidar_imu." + key + ": '" + x.Scalar() + "' is not a number");
    }
    if (!std::isfinite(d)) throw IoError(file, "T_lidar_imu." + key + ": not finite");
    v.push_back(d);
  }
  return v;
}

}  // namespace

Eigen::Isometry3d read_extrinsics_yaml(const std::filesystem::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw IoError(file, "cannot read the extrinsics file");
  } catch (const YAML::Exception& e) {
    throw IoError(file, std::string("not YAML: ") + e.what());
  }
  const YAML::Node t = root["T_lidar_imu"];
  if (!t || !t.IsMap()) throw IoError(file, "no T_lidar_imu map (translation, rotation or rpy_deg, or matrix)");
  for (const auto& kv : t) {
    const auto key = kv.first.as<std::string>();
    if (key != "translation" && key != "rotation" && key != "rpy_deg" && key != "matrix")
      throw IoError(file, "T_lidar_imu." + key + ": unknown key (translation, rotation, rpy_deg, matrix)");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (t["matrix"]) {
    if (t["translation"] || t["rotation"] || t["rpy_deg"])
      throw IoError(file, "T_lidar_imu: a matrix, or translation and rotation, not both");
    const auto m = numbers(t["matrix"], file, "matrix", 16);
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = m[static_cast<std::size_t>(i)];
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0 ||
        (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
      throw IoError(file, "T_lidar_imu.matrix: not a rigid transform (its rotation must be orthonormal, its last row 0 0 0 1)");
    T.linear() = R;
    T.translation() = M.topRightCorner<3, 1>();
    return T;
  }
  if (t["rotation"] && t["rpy_deg"]) throw IoError(file, "T_lidar_imu: rotation or rpy_deg, not both");
  if (t["translation"]) {
    const auto p = numbers(t["translation"], file, "translation", 3);
    T.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  }
  if (t["rotation"]) {
    const auto q = numbers(t["rotation"], file, "rotation", 4);
    const Eigen::Quaterniond r(q[3], q[0], q[1], q[2]);
    if (std::abs(r.norm() - 1.0) > 1e-3) throw IoError(file, "T_lidar_imu.rotation: not a unit quaternion [qx, qy, qz, qw]");
    T.linear() = r.normalized().toRotationMatrix();
  } else if (t["rpy_deg"]) {
    const auto a = numbers(t["rpy_deg"], file, "rpy_deg", 3);
    constexpr double k = M_PI / 180.0;
    T.linear() = (Eigen::AngleAxisd(a[2] * k, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(a[1] * k, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(a[0] * k, Eigen::Vector3d::UnitX())).toRotationMatrix();
  }
  return T;
}

}  // namespace artslam
