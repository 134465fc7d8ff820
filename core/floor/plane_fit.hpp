#pragma once
#include <Eigen/Core>
#include <optional>
#include <span>

namespace artslam {

// The plane normal·p + d = 0, unit normal, oriented up (normal.z() >= 0).
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  double distance(const Eigen::Vector3f& p) const { return normal.dot(p.cast<double>()) + d; }  // signed
};

// Total least squares: the plane through the centroid normal to the direction of least spread
// (smallest eigenvector of the covariance); minimises perpendicular distances. nullopt for fewer
// than 3 points or (nearly) collinear ones.
std::optional<Plane> fit_plane(std::span<const Eigen::Vector3f> points);

// Closed-form least squares of heights, z = a·x + b·y + c (normal equations on centred data);
// minimises vertical distances, the natural error for ground seen as a height field. Used on rough
// terrain. nullopt for fewer than 3 points or points on one vertical line or plane.
std::optional<Plane> fit_height_plane(std::span<const Eigen::Vector3f> points);

}  // namespace artslam
