# ART-SLAM default configuration: every key, equal to the struct defaults in
# core/config/slam_config.hpp (a test keeps the two identical). Values marked "Table I" are the
# paper's (Frosi & Matteucci, ART-SLAM, Table I); the rest are hdl_graph_slam-like choices.
# Overlays (kitti.yaml, sim.yaml, a user -c file) need only the keys they change.

prefilter:                        # range crop, downsampling and outlier removal of each scan
  min_range: 1.0                  # m; nearer points are dropped (vehicle body, sensor housing)
  max_range: 100.0                # m; farther points are dropped (sparse and noisy)
  downsample_method: voxelgrid    # voxelgrid | approx_voxelgrid | none; Table I: VOXELGRID
  downsample_resolution: 0.25     # m, voxel edge; Table I
  outlier_removal_method: radius  # radius | statistical | none; Table I: RADIUS
  radius_search: 0.4              # m; Table I. Must exceed downsample_resolution
  radius_min_neighbors: 2         # fewer neighbours within radius_search: point removed
  statistical_mean_k: 30          # neighbours per point (statistical removal)
  statistical_stddev: 1.2         # threshold in standard deviations of the mean distance
  parallel_parts: 8               # octants filtered in parallel, as 4 pairs (paper)
  threads: 0                      # 0 = hardware concurrency
  vertical_angle_correction_deg: 0.0  # deg; raw points turned up about their horizontal axis
  deskew: auto                    # auto | on | off: each point moved to the scan's stamp by its own time
                                  #   (auto: when the points carry times that are not all equal)
  deskew_imu: true                # the sweep's motion from the IMU when the drive has one: its gyro's
                                  #   rotation, and its accelerometer when it reports orientations and at
                                  #   least twice a sweep (else the velocity the tracker measures)

pretracker:                       # coarse registration giving the tracker its initial guess
  enabled: true
  coarse_resolution: 1.0          # m; heavy downsample, keeps < 10 % of the points
  fine_resolution: 0.5            # m; second, finer scale (must be < coarse_resolution)
  large_cloud_points: 60000       # raw points; at or above: coarse scale only (paper: 60K)
  max_iterations: 32              # per scale
  startup_resolution: 2.0         # m; without a motion history (first pair, after a failed match) the
                                  #   coarse match is also tried after a wider step at this voxel
                                  #   (finds ~8 m per scan from standstill, not ~5 m); 0 = off

registration:                     # scan matching, used by the tracker and the loop detector
  method: gicp                    # gicp | vgicp | icp | ndt | pcl_gicp | pcl_icp | pcl_ndt
                                  #   gicp = our fast multithreaded GICP (Table I: FAST_GICP)
  max_iterations: 64              # Table I
  # Table I's transformation epsilon 0.1 is fast_gicp's convergence test: stop once the
  # Gauss-Newton update is below epsilon in both rotation (rad) and translation (m) norm.
  # Each method gets it in its own terms:
  #   gicp, vgicp, icp, ndt (ours): transformation_epsilon, that update-norm test, 0.1.
  #   pcl_icp, pcl_gicp: PCL bounds the *squared* change of the transform instead, so 0.1
  #     would stop at once; they use pcl_transformation_epsilon (1e-8).
  #   pcl_ndt: ndt_transformation_epsilon, at most 1e-4 (PCL NDT at 0.1 stops after one
  #     iteration 0.4 m off, measured).
  transformation_epsilon: 0.1     # rad and m, update norm; Table I
  num_neighbors: 20               # k nearest neighbours per point covariance
  max_correspondence_distance: 1.0  # m; farther pairs are not matched (GICP/ICP)
  vgicp_resolution: 1.0           # m; VGICP voxel edge
  ndt_resolution: 2.0             # m; NDT cell edge (1.0 failed on real re-scans)
  ndt_step_size: 0.1              # m; NDT line search maximum step
  pcl_transformation_epsilon: 1.0e-8  # PCL ICP/GICP, squared transform change
  ndt_transformation_epsilon: 1.0e-4  # PCL NDT; must be <= 1e-4
  threads: 0                      # 0 = hardware concurrency
  robust_kernel: none             # none | huber | cauchy, on the matching residuals
  robust_kernel_width: 1.0        # m

tracker:                          # scan-to-keyframe odometry and keyframe selection
  # A scan becomes a keyframe once it moved, turned or aged this much since the last one.
  keyframe_delta_trans: 5.0       # m; Table I
  keyframe_delta_angle: 0.25      # rad; Table I
  keyframe_delta_time: 1.0        # s; Table I
  guess: pretracker               # pretracker | constant_motion | external_odometry
  skip_non_keyframes: false       # true: with a trusted guess (pre-tracker, external odometry),
                                  #   scans that cannot become keyframes are not matched (paper):
                                  #   ~2x faster, non-keyframe poses only as good as the guess
  max_fitness: 2.0                # m²; above: registration failed, use the motion guess
  max_jump_trans: 5.0             # m per scan; larger steps rejected as implausible
  max_jump_angle: 1.0             # rad per scan; likewise

floor:                            # ground plane detection
  enabled: true
  tilt_deg: 0.0                   # deg; sensor pitch on its mount, undone before fitting
  sensor_height: 1.73             # m above ground (KITTI HDL-64E: ~1.73)
  height_clip_range: 1.0          # m; only points this close to the expected ground are fitted
  min_points: 512                 # fewer candidates: no floor for this keyframe
  normal_filter: true             # keep only points whose normal is near vertical
  normal_filter_angle_deg: 20.0   # deg from vertical
  ransac_distance: 0.1            # m; plane inlier distance (must be < height_clip_range)
  ransac_max_iterations: 1000
  max_floor_tilt_deg: 10.0        # deg; steeper planes rejected (walls, ramps)
  rough_terrain_radius: 5.0       # m; least-squares plane over this radius if RANSAC fails
  slope_change_deg: 3.0           # deg; the graph builder starts a new floor plane beyond this
  height_change: 0.05             # m; or when a keyframe's height over the plane disagrees by more
                                  #   than this with its measured floor (curved ground)

loop:                             # loop closure detection
  enabled: true
  min_accum_distance: 25.0        # m travelled between a loop's keyframes beyond the straight line
                                  #   joining them (a detour, not the same street); Table I
  search_radius: 40.0             # m; farther candidates are not tried; Table I
  min_interval: 5.0               # m travelled between two loop searches
  scan_context:                   # Scan Context place recognition
    rings: 20                     # radial bins
    sectors: 60                   # azimuth bins
    max_range: 80.0               # m; descriptor extent
    top_k: 10                     # candidates from the ring-key search
    distance_threshold: 0.4       # accept below this distance (0 same .. 1 unrelated)
    lateral_shift: 6.0            # m; the query is also described from roots this far left and
                                  #   right (a revisit driven the other way, lanes aside); 0 = off
  max_heading_disagreement_deg: 30.0  # deg; a loop turning this far from the odometry's relative
                                  #   heading is refused (symmetric streets fool the descriptor)
  fitness_threshold: 0.5          # m²; a loop is accepted below this registration fitness
  min_overlap: 0.75               # and with this share of the query's points paired within
                                  #   registration.max_correspondence_distance (a slide along a street fails)
  robust_kernel: cauchy           # none | huber | cauchy, on loop edges (false loops)
  robust_kernel_width: 1.0        # standard deviations
  relocalization:                 # placing a session in the map of earlier sessions (issue 17)
    enabled: true                 # also closes loops across sessions once placed (needs loop.enabled)
    submap_radius: 30.0           # m; map keyframes this close to a candidate make its submap
    submap_keyframes: 6           # at most this many, nearest first
    min_overlap: 0.9              # share of the query's points paired with the submap (a right
                                  #   placement pairs nearly all; one slid along a street does not)
    max_disagreement: 1.0         # m; a later keyframe must register this close to where the
                                  #   odometry predicts it from the proposal...
    max_disagreement_deg: 3.0     # deg; ...and turned at most this much, to place the session

graph:                            # pose graph construction and optimisation
  optimize_every_keyframes: 10    # optimise after this many new keyframes
  max_iterations: 50              # solver iterations per optimisation
  # Edge weights come from the registrations (docs/backend-information.md): covariance = scale ·
  # (Hessian / reduced chi²)^-1 + floor², so a corridor's weak direction stays weak.
  odometry_noise_scale: 10.0      # covariance multiplier (pairs' errors are correlated, not independent)
  odometry_min_stddev_rotation: 0.0001   # rad; floor per keyframe-to-keyframe edge
  odometry_min_stddev_translation: 0.005 # m; likewise
  odometry_stddev_rotation: 0.005 # rad; an edge no registration measured (motion guess)
  odometry_stddev_translation: 0.05  # m; likewise
  loop_noise_scale: 10.0          # loops: the same model, their own floor
  loop_min_stddev_rotation: 0.0002  # rad
  loop_min_stddev_translation: 0.01  # m
  fix_first_node: true            # anchor the first keyframe
  use_floor: false                # floor plane edges; off by default: they cost accuracy on town drives
  floor_stddev_height: 0.1        # m; floor plane distance
  floor_stddev_angle: 0.05        # rad; floor plane normal
  use_gps: true
  gps_stddev_xy: 2.5              # m; for fixes without covariance
  gps_stddev_z: 5.0               # m; likewise
  gps_robust_kernel: huber        # none | huber | cauchy
  gps_robust_width: 1.0           # standard deviations
  gps_max_jump: 100.0             # m from the predicted position; farther fixes dropped
  gps_max_time_gap: 0.5           # s; a keyframe takes a GPS position only between fixes this close
  gps_bias_stddev: 0.0            # m; slowly drifting receiver error (Gauss-Markov); 0 = independent fixes
                                  #   (off: measured, the chain cost georeferencing once odometry weighs right)
  gps_bias_tau: 60.0              # s; correlation time of that bias
  gps_align_min_distance: 20.0    # m of travel spanned by fixes before odometry is aligned to ENU (no IMU)
  use_imu: true
  imu_stddev_tilt: 0.01           # rad; INS roll and pitch
  imu_stddev_yaw: 0.05            # rad; INS heading
  imu_misalignment_stddev: 0.02   # rad; prior of the INS mounting error the graph estimates (0 = calibration exact)
  gps_estimate_noise: true        # estimate the GPS noise from its agreement with the LiDAR (per axis group)
  gps_noise_max_scale: 10000.0    # largest variance multiplier that estimate may reach
  map_graph:                      # the map-level graph over a map's sessions (issue 17)
    enabled: true                 # optimise a map's sessions together when one joins (cross-session loops)
    window_radius: 100.0          # m; earlier sessions' keyframes this close to the joining one are optimised,
                                  #   those joined to them by an edge held fixed, the rest left out (bounded cost)
    max_free_keyframes: 3000      # at most this many earlier keyframes optimised, nearest first

map:                              # map export
  voxel_resolution: 0.1           # m; voxel grid of the exported point cloud
  octomap_resolution: 0.2         # m; octomap leaf size
  octomap_max_range: 50.0         # m; octomap rays cut here (free up to it, no occupied end)
  write_octomap: true             # write map.bt (ray casting, ~0.15 s per HDL-64 keyframe)

run:                              # execution mode
  threaded: true                  # modules in their own threads; false = sequential
