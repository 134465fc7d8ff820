#pragma once
#include "core/types/point_cloud.hpp"

namespace artslam {

// Turns every point up by `degrees` about its own horizontal axis (p × z): undoes a beam-elevation
// bias of the sensor's calibration, such as KITTI HDL-64E scans' (~0.2° too steep). Points on the
// vertical axis are left as they are.
PointCloudPtr correct_vertical_angle(const PointCloud& cloud, double degrees);

}  // namespace artslam
