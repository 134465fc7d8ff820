#pragma once
#include <Eigen/Core>
#include <vector>

namespace artslam {

// The points whose local surface is near horizontal: normal = direction of least spread of the
// point's k nearest neighbours (itself included); kept if it is within max_angle_rad of the z axis
// (either sign). Walls, car sides and poles have horizontal normals and go. A neighbourhood without
// a plane (fewer than 3 points or all on a line) gives no normal and its point goes too. Order kept.
std::vector<Eigen::Vector3f> keep_vertical_normals(const std::vector<Eigen::Vector3f>& points,
                                                   double max_angle_rad, int k = 10);

}  // namespace artslam
