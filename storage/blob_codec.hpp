#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <vector>

#include "core/loop/scan_context.hpp"
#include "core/types/sensors.hpp"

// The small fixed blobs of the schema (storage/schema.cpp), little-endian doubles: exact round trips, so a
// resumed run reads back bit for bit what the pipeline wrote. Decoders throw StoreError(kBadFile) naming
// `what` when the size or content is wrong.

namespace artslam::storage {

using Blob = std::vector<std::uint8_t>;
using BlobView = std::span<const std::uint8_t>;

// 12 doubles: the 3×4 [R | t], row-major.
Blob pose_blob(const Eigen::Isometry3d& pose);
Eigen::Isometry3d pose_from_blob(BlobView blob, const char* what = "pose blob");

// Doubles, no header: the count is the size / 8.
Blob doubles_blob(std::span<const double> values);
std::vector<double> doubles_from_blob(BlobView blob, const char* what = "vector blob");

// rows, cols (uint32), then row-major doubles.
Blob matrix_blob(const Eigen::MatrixXd& m);
Eigen::MatrixXd matrix_from_blob(BlobView blob, const char* what = "matrix blob");

// rings, sectors (uint16), bins row-major, then the ring key, as floats.
Blob scan_context_blob(const ScanContext& sc);
ScanContext scan_context_from_blob(BlobView blob, const char* what = "scan context blob");

// stamp, acceleration, angular velocity, then the orientation (w, x, y, z) when present.
Blob imu_blob(const ImuSample& imu);
ImuSample imu_from_blob(BlobView blob, const char* what = "imu blob");

}  // namespace artslam::storage
