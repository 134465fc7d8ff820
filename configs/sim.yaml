# Overlay for the project's simulated drives: a simulated HDL-64 at 10 Hz, the scanner and rate
# the defaults are tuned for, so scanner-related values stay as they are. floor.sensor_height
# (default 1.73 m) must match the simulator's mount height if that ever changes.

run:
  threaded: false  # one scan at a time, in order: simulated runs are compared run to run,
                   # so they must be reproducible
graph:
  # The simulator's INS (tools/sim/gps_model.cpp): 0.02° roll/pitch and 0.08° heading, white.
  imu_stddev_tilt: 0.00035
  imu_stddev_yaw: 0.0014
  imu_misalignment_stddev: 0.0  # the simulator's INS-to-LiDAR calibration is exact by construction
