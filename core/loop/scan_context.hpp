#pragma once
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/types/point_cloud.hpp"

namespace artslam {

// Scan Context (Kim & Kim, IROS 2018; paper §II-G phase 2): the scan as a polar grid, rings × sectors,
// each bin holding the highest point in it (heights offset so ground is ~0 and empty bins are 0). The
// ring key (the share of occupied sectors in each ring) does not change when the sensor turns, so it
// indexes the descriptors; comparing two descriptors column-shifted gives both a distance and the yaw.
struct ScanContext {
  int rings = 0, sectors = 0;
  Eigen::MatrixXf bins;      // rings × sectors
  Eigen::VectorXf ring_key;  // rings
};

using ScanContextConstPtr = std::shared_ptr<const ScanContext>;

// `height_offset` is added to every z (the sensor's height above the ground, so bins hold heights above it).
// `centre`: where in the cloud's xy plane the polar grid is rooted (the sensor by default); a shifted root
// describes the place as a sensor standing there would roughly see it (Scan Context's root shifting).
ScanContext make_scan_context(const PointCloud& cloud, const ScanContextConfig& config, double height_offset,
                              const Eigen::Vector2f& centre = Eigen::Vector2f::Zero());

struct ScanContextMatch {
  double distance = 1.0;  // mean cosine distance of the aligned columns: 0 same place, 1 unrelated
  int shift = 0;          // sectors
  double yaw = 0.0;       // rad: the query is the candidate turned by this about z (query ≈ Rz(yaw)·candidate)
};

// The best column shift of `query` against `candidate`. Columns empty in either are not compared; fewer
// than a quarter of the columns in common count as unrelated.
ScanContextMatch compare(const ScanContext& query, const ScanContext& candidate);

}  // namespace artslam
