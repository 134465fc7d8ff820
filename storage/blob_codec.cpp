#include "storage/blob_codec.hpp"

#include <string>

#include "storage/byte_io.hpp"

namespace artslam::storage {

Blob pose_blob(const Eigen::Isometry3d& pose) {
  ByteWriter w;
  w.reserve(96);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) w.put(pose.matrix()(r, c));
  return w.take();
}

Eigen::Isometry3d pose_from_blob(BlobView blob, const char* what) {
  ByteReader r(blob, what);
  if (blob.size() != 96) r.fail("a pose is 96 bytes");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int row = 0; row < 3; ++row)
    for (int c = 0; c < 4; ++c) pose.matrix()(row, c) = r.get<double>();
  return pose;
}

Blob doubles_blob(std::span<const double> values) {
  ByteWriter w;
  w.reserve(values.size() * 8);
  for (double v : values) w.put(v);
  return w.take();
}

std::vector<double> doubles_from_blob(BlobView blob, const char* what) {
  ByteReader r(blob, what);
  if (blob.size() % 8 != 0) r.fail("not a whole number of doubles");
  std::vector<double> out(blob.size() / 8);
  for (double& v : out) v = r.get<double>();
  return out;
}

Blob matrix_blob(const Eigen::MatrixXd& m) {
  ByteWriter w;
  w.reserve(8 + static_cast<std::size_t>(m.size()) * 8);
  w.put(static_cast<std::uint32_t>(m.rows()));
  w.put(static_cast<std::uint32_t>(m.cols()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) w.put(m(r, c));
  return w.take();
}

Eigen::MatrixXd matrix_from_blob(BlobView blob, const char* what) {
  ByteReader r(blob, what);
  const std::uint64_t rows = r.get<std::uint32_t>(), cols = r.get<std::uint32_t>();
  if (rows * cols * 8 != r.remaining()) r.fail("its size does not match " + std::to_string(rows) + "×" + std::to_string(cols));
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) m(i, j) = r.get<double>();
  return m;
}

Blob scan_context_blob(const ScanContext& sc) {
  ByteWriter w;
  w.put(static_cast<std::uint16_t>(sc.rings));
  w.put(static_cast<std::uint16_t>(sc.sectors));
  for (int i = 0; i < sc.rings; ++i)
    for (int j = 0; j < sc.sectors; ++j) w.put(sc.bins(i, j));
  for (int i = 0; i < sc.rings; ++i) w.put(sc.ring_key(i));
  return w.take();
}

ScanContext scan_context_from_blob(BlobView blob, const char* what) {
  ByteReader r(blob, what);
  ScanContext sc;
  sc.rings = r.get<std::uint16_t>();
  sc.sectors = r.get<std::uint16_t>();
  if (static_cast<std::size_t>(sc.rings) * (sc.sectors + 1) * 4 != r.remaining())
    r.fail("its size does not match " + std::to_string(sc.rings) + " rings × " + std::to_string(sc.sectors) + " sectors");
  sc.bins.resize(sc.rings, sc.sectors);
  sc.ring_key.resize(sc.rings);
  for (int i = 0; i < sc.rings; ++i)
    for (int j = 0; j < sc.sectors; ++j) sc.bins(i, j) = r.get<float>();
  for (int i = 0; i < sc.rings; ++i) sc.ring_key(i) = r.get<float>();
  return sc;
}

Blob imu_blob(const ImuSample& imu) {
  ByteWriter w;
  w.put(imu.stamp);
  for (int i = 0; i < 3; ++i) w.put(imu.linear_acceleration[i]);
  for (int i = 0; i < 3; ++i) w.put(imu.angular_velocity[i]);
  if (imu.orientation) {
    w.put(imu.orientation->w());
    w.put(imu.orientation->x());
    w.put(imu.orientation->y());
    w.put(imu.orientation->z());
  }
  return w.take();
}

ImuSample imu_from_blob(BlobView blob, const char* what) {
  ByteReader r(blob, what);
  if (blob.size() != 56 && blob.size() != 88) r.fail("an IMU sample is 56 or 88 bytes");
  ImuSample imu;
  imu.stamp = r.get<double>();
  for (int i = 0; i < 3; ++i) imu.linear_acceleration[i] = r.get<double>();
  for (int i = 0; i < 3; ++i) imu.angular_velocity[i] = r.get<double>();
  if (r.remaining() == 32) {
    const double w = r.get<double>(), x = r.get<double>(), y = r.get<double>(), z = r.get<double>();
    imu.orientation = Eigen::Quaterniond(w, x, y, z);
  }
  return imu;
}

}  // namespace artslam::storage
