# Overlay for KITTI drives (Velodyne HDL-64E on the car roof, 10 Hz, ~120K points per scan).
# Load after default.yaml; only KITTI-specific values are here.

prefilter:
  max_range: 80.0     # HDL-64E returns beyond ~80 m are few and noisy on KITTI
  # KITTI's scans have their beams about 0.2° too steep (a calibration defect of the dataset, known
  # across the odometry and raw sequences); turning points back up straightens the ground.
  vertical_angle_correction_deg: 0.205
floor:
  sensor_height: 1.73  # KITTI's Velodyne mount height above the road (same as the default)
  tilt_deg: 0.0        # the scanner is mounted level
loop:
  scan_context:
    max_range: 80.0    # descriptor extent matches the range crop above
# Unchanged on purpose: at 10 Hz keyframe_delta_time 1.0 s still means at most one keyframe
# every 10 scans; ~120K raw points is above pretracker.large_cloud_points, so pre-tracking uses
# the coarse scale only, as the paper does for dense scanners.
graph:
  # KITTI's INS is an OXTS RT3003: 0.03° roll/pitch and 0.1° heading (its datasheet; the OXTS records carry
  # position and velocity accuracies, not orientation ones).
  imu_stddev_tilt: 0.0005
  imu_stddev_yaw: 0.0017
