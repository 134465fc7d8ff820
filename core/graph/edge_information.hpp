#pragma once
#include "core/config/slam_config.hpp"
#include "core/types/keyframe.hpp"

namespace artslam {

// How much a registration-derived edge is trusted. Registration's Hessian, scaled by its reduced χ², is the
// information the pairs would carry were their errors independent; they are not (one wall, one sampling
// pattern, one calibration error are shared by thousands of pairs), so its covariance is multiplied by
// `scale` and floored by `min_stddev_*` (added in quadrature, so a well-observed direction keeps the
// Hessian's shape but is never trusted beyond the floor). docs/backend-information.md gives the measurements.
struct EdgeNoise {
  double scale = 1.0;                   // covariance multiplier (the variance inflation of correlated pairs)
  double min_stddev_rotation = 0.0;     // rad
  double min_stddev_translation = 0.0;  // m
};

// The edge's information from a metric one, under `noise`.
Matrix6d edge_information(const Matrix6d& metric, const EdgeNoise& noise);

// The noise models of the graph's registration-derived edges, from the config.
EdgeNoise odometry_noise(const GraphConfig& g);
EdgeNoise loop_noise(const GraphConfig& g);

// A diagonal information from standard deviations: the weight of an edge nothing measured.
Matrix6d diagonal_information(double rotation_stddev, double translation_stddev);

}  // namespace artslam
