#pragma once
#include <array>
#include <numbers>
#include <span>
#include <string_view>

#include "core/config/limits.hpp"
#include "core/config/named_enum.hpp"

// Every tunable of the SLAM engine, one plain struct per module, aggregated in SlamConfig.
// Defaults are the paper's Table I (Frosi & Matteucci, ART-SLAM) where it gives a value, else
// hdl_graph_slam-like choices; configs/default.yaml spells out exactly these values.
//
// Each struct lists its fields once, in visit(): YAML key, reference, one-line description and the
// valid range. Loading, validation, YAML/JSON output and the key list are all generic code over
// that single list (core/config/config.hpp), so a field added here is everywhere at once.
// A visitor provides:
//   v(key, bool&, description)
//   v(key, int& | double&, description, Limits)   -- Limits from core/config/limits.hpp
//   v(key, NamedEnum&, description)                -- allowed values come from enum_names()
//   v.section(key, SubStruct&, description)        -- a nested mapping with its own visit()

namespace artslam {

// --- Enumerations (names are the YAML spellings; lower case, matched case-insensitively) ---------

enum class DownsampleMethod { kVoxelGrid, kApproxVoxelGrid, kNone };
inline std::span<const std::string_view> enum_names(DownsampleMethod) {
  static constexpr std::array<std::string_view, 3> names{"voxelgrid", "approx_voxelgrid", "none"};
  return names;
}

enum class OutlierRemovalMethod { kRadius, kStatistical, kNone };
inline std::span<const std::string_view> enum_names(OutlierRemovalMethod) {
  static constexpr std::array<std::string_view, 3> names{"radius", "statistical", "none"};
  return names;
}

// gicp/vgicp/icp/ndt are our own multithreaded solvers; gicp is the paper's FAST_GICP.
// The pcl_* values run the PCL implementations, mainly as a reference to compare against.
enum class RegistrationMethod { kGicp, kVgicp, kIcp, kNdt, kPclGicp, kPclIcp, kPclNdt };
inline std::span<const std::string_view> enum_names(RegistrationMethod) {
  static constexpr std::array<std::string_view, 7> names{"gicp",     "vgicp",   "icp",    "ndt",
                                                         "pcl_gicp", "pcl_icp", "pcl_ndt"};
  return names;
}

enum class RobustKernel { kNone, kHuber, kCauchy };
inline std::span<const std::string_view> enum_names(RobustKernel) {
  static constexpr std::array<std::string_view, 3> names{"none", "huber", "cauchy"};
  return names;
}

// Whether scans are deskewed (core/filter/deskew.hpp): auto = when their points carry times that are not all
// equal; on = whenever they carry times; off = never.
enum class DeskewMode { kAuto, kOn, kOff };
inline std::span<const std::string_view> enum_names(DeskewMode) {
  static constexpr std::array<std::string_view, 3> names{"auto", "on", "off"};
  return names;
}

// Where the tracker's initial guess for scan-to-keyframe matching comes from.
enum class TrackerGuess { kPretracker, kConstantMotion, kExternalOdometry };
inline std::span<const std::string_view> enum_names(TrackerGuess) {
  static constexpr std::array<std::string_view, 3> names{"pretracker", "constant_motion", "external_odometry"};
  return names;
}

// --- Modules -------------------------------------------------------------------------------------

struct PrefilterConfig {
  double min_range = 1.0;    // m; nearer points are dropped (vehicle body, sensor housing)
  double max_range = 100.0;  // m; farther points are dropped (sparse and noisy)
  DownsampleMethod downsample_method = DownsampleMethod::kVoxelGrid;  // Table I: VOXELGRID
  double downsample_resolution = 0.25;                                // m, voxel edge; Table I
  OutlierRemovalMethod outlier_removal_method = OutlierRemovalMethod::kRadius;  // Table I: RADIUS
  double radius_search = 0.4;      // m; radius outlier search radius; Table I
  int radius_min_neighbors = 2;    // a point with fewer neighbours within radius_search is removed
  int statistical_mean_k = 30;     // neighbours whose mean distance is tested (statistical removal)
  double statistical_stddev = 1.2;  // removal threshold, in standard deviations of the mean distance
  int parallel_parts = 8;  // the cloud is split into octants filtered in parallel, as 4 pairs (paper)
  int threads = 0;         // worker threads; 0 = hardware concurrency
  // KITTI's HDL-64E scans come with their beams ~0.2° too steep (a known calibration defect of the
  // dataset): each point is turned this much upwards about its horizontal axis before anything else.
  double vertical_angle_correction_deg = 0.0;
  // Points taken over a sweep while the vehicle moves are moved to the scan's stamp before registration, along
  // the velocity the tracker measures (constant velocity) or, with an IMU, its gyro's rotation (and its
  // accelerometer when it reports orientations and resolves the sweep).
  DeskewMode deskew = DeskewMode::kAuto;
  bool deskew_imu = true;  // use the IMU through the sweep when the drive has one

  template <class V>
  void visit(V& v) {
    v("min_range", min_range, "m; nearer points are dropped (vehicle body, sensor housing)", at_least(0.0));
    v("max_range", max_range, "m; farther points are dropped (sparse and noisy)", positive());
    v("downsample_method", downsample_method, "downsampling filter (Table I: voxelgrid)");
    v("downsample_resolution", downsample_resolution, "m; voxel edge length (Table I)", positive());
    v("outlier_removal_method", outlier_removal_method, "outlier filter (Table I: radius)");
    v("radius_search", radius_search, "m; radius outlier search radius (Table I)", positive());
    v("radius_min_neighbors", radius_min_neighbors, "points with fewer neighbours in radius_search are removed",
      at_least(1));
    v("statistical_mean_k", statistical_mean_k, "neighbours per point for statistical removal", at_least(1));
    v("statistical_stddev", statistical_stddev, "statistical removal threshold, in standard deviations",
      positive());
    v("parallel_parts", parallel_parts, "parts (octants) filtered in parallel, processed as pairs (paper)",
      between(1, 64));
    v("threads", threads, "worker threads; 0 = hardware concurrency", between(0, 1024));
    v("vertical_angle_correction_deg", vertical_angle_correction_deg,
      "deg; turns each raw point up about its horizontal axis (KITTI HDL-64E: 0.205)", between(-2.0, 2.0));
    v("deskew", deskew, "move each point to the scan's stamp by its own time: auto (times not all equal), on, off");
    v("deskew_imu", deskew_imu, "deskew with the IMU (gyro; accelerometer with orientations) when the drive has one");
  }
};

// A cheap coarse registration that gives the tracker its initial guess (paper: pre-tracking).
struct PretrackerConfig {
  bool enabled = true;
  double coarse_resolution = 1.0;  // m; heavy downsample, keeps < 10 % of the points
  double fine_resolution = 0.5;    // m; second, finer scale, used for small clouds only
  int large_cloud_points = 60000;  // raw points; at or above: coarse scale only (paper: 60K)
  int max_iterations = 32;         // per scale
  // m; without a motion history (first scan pair, after a failed match) the coarse match is also
  // tried from a wider first step at this voxel, and the better-fitting result is kept: the coarse
  // scale alone finds motions up to ~5 m per scan from a standstill guess. 0 = off.
  double startup_resolution = 2.0;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "run the coarse pre-tracking registration");
    v("coarse_resolution", coarse_resolution, "m; coarse downsample voxel, keeps < 10 % of the points",
      positive());
    v("fine_resolution", fine_resolution, "m; finer second scale, for clouds below large_cloud_points",
      positive());
    v("large_cloud_points", large_cloud_points, "raw points; at or above: coarse scale only (paper: 60K)",
      at_least(0));
    v("max_iterations", max_iterations, "registration iterations per scale", at_least(1));
    v("startup_resolution", startup_resolution,
      "m; wider first step tried without a motion history (must exceed coarse_resolution); 0 = off",
      at_least(0.0));
  }
};

// Scan matching, shared by the tracker and the loop detector.
struct RegistrationConfig {
  RegistrationMethod method = RegistrationMethod::kGicp;  // Table I: FAST_GICP
  int max_iterations = 64;                                // Table I
  // Table I: 0.1, fast_gicp's meaning: stop once the Gauss-Newton update is below it in both
  // rotation (rad) and translation (m) norm. Used by our own solvers (gicp, vgicp, icp, ndt).
  double transformation_epsilon = 0.1;
  int num_neighbors = 20;                    // k nearest neighbours per point covariance
  double max_correspondence_distance = 1.0;  // m; farther pairs are not matched (GICP/ICP)
  double vgicp_resolution = 1.0;             // m; VGICP voxel edge
  double ndt_resolution = 2.0;               // m; NDT cell edge (1.0 failed on real re-scans)
  double ndt_step_size = 0.1;                // m; NDT More-Thuente maximum step
  // PCL ICP/GICP: bound on the squared change of the transform between iterations, not a norm.
  double pcl_transformation_epsilon = 1e-8;
  // PCL NDT: at 0.1 it stops after one iteration 0.4 m off (measured); must stay <= 1e-4.
  double ndt_transformation_epsilon = 1e-4;
  int threads = 0;  // 0 = hardware concurrency
  RobustKernel robust_kernel = RobustKernel::kNone;  // on point-to-distribution residuals
  double robust_kernel_width = 1.0;                  // m

  template <class V>
  void visit(V& v) {
    v("method", method, "scan matcher; gicp = our fast multithreaded GICP (Table I: FAST_GICP)");
    v("max_iterations", max_iterations, "maximum iterations (Table I)", at_least(1));
    v("transformation_epsilon", transformation_epsilon,
      "our solvers stop when the update is below this in rad and m (fast_gicp meaning; Table I)", positive());
    v("num_neighbors", num_neighbors, "k nearest neighbours per point covariance", at_least(3));
    v("max_correspondence_distance", max_correspondence_distance, "m; farther pairs are not matched",
      positive());
    v("vgicp_resolution", vgicp_resolution, "m; VGICP voxel edge", positive());
    v("ndt_resolution", ndt_resolution, "m; NDT cell edge (1.0 failed on real re-scans)", positive());
    v("ndt_step_size", ndt_step_size, "m; NDT line search maximum step", positive());
    v("pcl_transformation_epsilon", pcl_transformation_epsilon,
      "PCL ICP/GICP: bound on the squared change of the transform", positive());
    v("ndt_transformation_epsilon", ndt_transformation_epsilon,
      "PCL NDT epsilon; above 1e-4 PCL NDT stops after one iteration", above_up_to(0.0, 1e-4));
    v("threads", threads, "worker threads; 0 = hardware concurrency", between(0, 1024));
    v("robust_kernel", robust_kernel, "robust kernel on the matching residuals");
    v("robust_kernel_width", robust_kernel_width, "m; robust kernel width", positive());
  }
};

// Scan-to-keyframe odometry and keyframe selection.
struct TrackerConfig {
  // A scan becomes a keyframe once it moved, turned or aged this much since the last keyframe.
  double keyframe_delta_trans = 5.0;   // m; Table I
  double keyframe_delta_angle = 0.25;  // rad; Table I
  double keyframe_delta_time = 1.0;    // s; Table I
  TrackerGuess guess = TrackerGuess::kPretracker;
  // With a trusted guess (pre-tracker or external odometry), scans that cannot become keyframes are
  // not matched at all (paper §II-D). Off by default: measured on KITTI raw 0013, skipping doubles the
  // speed but leaves non-keyframe poses at the coarse pre-tracker's accuracy (frame RPE 0.087 m vs 0.060 m).
  bool skip_non_keyframes = false;
  double max_fitness = 2.0;     // m²; above: registration failed/degraded, fall back to the motion guess
  double max_jump_trans = 5.0;  // m per scan; larger steps are rejected as implausible
  double max_jump_angle = 1.0;  // rad per scan; likewise

  template <class V>
  void visit(V& v) {
    v("keyframe_delta_trans", keyframe_delta_trans, "m moved since the last keyframe that makes one (Table I)",
      at_least(0.0));
    v("keyframe_delta_angle", keyframe_delta_angle, "rad turned since the last keyframe that makes one (Table I)",
      at_least(0.0));
    v("keyframe_delta_time", keyframe_delta_time, "s elapsed since the last keyframe that makes one (Table I)",
      at_least(0.0));
    v("guess", guess, "source of the initial guess for scan matching");
    v("skip_non_keyframes", skip_non_keyframes,
      "with a trusted guess, do not match scans that cannot become keyframes (paper; faster, coarser)");
    v("max_fitness", max_fitness, "m²; above: registration treated as failed, use the motion guess",
      positive());
    v("max_jump_trans", max_jump_trans, "m per scan; larger steps are rejected as implausible", positive());
    v("max_jump_angle", max_jump_angle, "rad per scan; larger turns are rejected as implausible",
      above_up_to(0.0, std::numbers::pi));
  }
};

// Ground plane detection, giving floor constraints to the graph.
struct FloorConfig {
  bool enabled = true;
  double tilt_deg = 0.0;          // deg; sensor pitch on its mount, undone before fitting
  double sensor_height = 1.73;    // m above ground (KITTI HDL-64E: ~1.73)
  double height_clip_range = 1.0;  // m; only points within this of the expected ground are fitted
  int min_points = 512;           // fewer candidate points: no floor for this keyframe
  bool normal_filter = true;      // keep only points whose normal is near vertical
  double normal_filter_angle_deg = 20.0;  // deg from vertical
  double ransac_distance = 0.1;           // m; plane inlier distance
  int ransac_max_iterations = 1000;
  double max_floor_tilt_deg = 10.0;   // deg; steeper planes are rejected (walls, ramps)
  double rough_terrain_radius = 5.0;  // m; least-squares plane over this radius when RANSAC fails
  double slope_change_deg = 3.0;      // deg; the graph builder starts a new floor plane beyond this
  // ...or when a keyframe's height over the current plane differs from the one it measured by more than
  // this: ground that curves (hills) leaves a plane long before its slope has turned slope_change_deg.
  double height_change = 0.05;  // m

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "detect the ground plane");
    v("tilt_deg", tilt_deg, "deg; sensor pitch on its mount, undone before fitting", between(-90.0, 90.0));
    v("sensor_height", sensor_height, "m above ground (KITTI HDL-64E: ~1.73)", positive());
    v("height_clip_range", height_clip_range, "m; only points this close to the expected ground are fitted",
      positive());
    v("min_points", min_points, "fewer candidate points: no floor for this keyframe", at_least(3));
    v("normal_filter", normal_filter, "keep only points whose normal is near vertical");
    v("normal_filter_angle_deg", normal_filter_angle_deg, "deg from vertical for the normal filter",
      above_up_to(0.0, 90.0));
    v("ransac_distance", ransac_distance, "m; plane inlier distance", positive());
    v("ransac_max_iterations", ransac_max_iterations, "RANSAC iterations", at_least(1));
    v("max_floor_tilt_deg", max_floor_tilt_deg, "deg; steeper planes are rejected", above_up_to(0.0, 90.0));
    v("rough_terrain_radius", rough_terrain_radius,
      "m; least-squares plane over this radius when RANSAC finds none", positive());
    v("slope_change_deg", slope_change_deg, "deg; the graph builder starts a new floor plane beyond this",
      at_least(0.0));
    v("height_change", height_change, "m; the graph builder starts a new floor plane when heights disagree by more",
      positive());
  }
};

// Scan Context place recognition, used to propose loop candidates.
struct ScanContextConfig {
  int rings = 20;                   // radial bins
  int sectors = 60;                 // azimuth bins
  double max_range = 80.0;          // m; descriptor extent
  int top_k = 10;                   // candidates taken from the ring-key search
  double distance_threshold = 0.4;  // Scan Context distance (0 = same, 1 = unrelated) to accept
  // A revisit driven the other way is one or two lanes aside, which the polar grid does not forgive; the
  // query is also described from roots this far to its left and right (0: only from the sensor).
  double lateral_shift = 6.0;  // m

  template <class V>
  void visit(V& v) {
    v("rings", rings, "radial bins", at_least(1));
    v("sectors", sectors, "azimuth bins", at_least(1));
    v("max_range", max_range, "m; descriptor extent", positive());
    v("top_k", top_k, "candidates taken from the ring-key search", at_least(1));
    v("distance_threshold", distance_threshold, "Scan Context distance to accept (0 same .. 1 unrelated)",
      above_up_to(0.0, 1.0));
    v("lateral_shift", lateral_shift, "m; the query is also described from roots this far left and right", at_least(0.0));
  }
};

// Placing a session in the map its earlier sessions built (issue 17; core/loop/relocalizer.hpp). A candidate
// from Scan Context over every map keyframe is registered against the map's submap around it; it places the
// session only when the next searched keyframe, predicted there by the odometry, registers where predicted.
struct RelocalizationConfig {
  bool enabled = true;
  double submap_radius = 30.0;  // m; map keyframes this close to a candidate make its submap...
  int submap_keyframes = 6;     // ...at most this many, nearest first
  // Share of the query's points that must pair with the submap (within registration.max_correspondence_distance).
  // Higher than loop.min_overlap: the submap surrounds the query, so a right placement pairs nearly all of it
  // (what changed between the drives aside), while one slid along a street that looks alike leaves its cross
  // streets, poles and trees unpaired.
  double min_overlap = 0.9;
  double max_disagreement = 1.0;      // m; the confirming registration against the prediction
  double max_disagreement_deg = 3.0;  // deg

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "place sessions in the map of earlier sessions and close loops across them (with loop.enabled)");
    v("submap_radius", submap_radius, "m; map keyframes this close to a candidate make its submap", positive());
    v("submap_keyframes", submap_keyframes, "at most this many keyframes in a submap", between(1, 64));
    v("min_overlap", min_overlap, "share of the query's points paired with the submap to accept", between(0.0, 1.0));
    v("max_disagreement", max_disagreement, "m; a confirming registration must land this close to its prediction",
      positive());
    v("max_disagreement_deg", max_disagreement_deg, "deg; and turned at most this much from it", above_up_to(0.0, 180.0));
  }
};

struct LoopConfig {
  bool enabled = true;
  double min_accum_distance = 25.0;  // m travelled between a loop's keyframes beyond the line joining them; Table I
  double search_radius = 40.0;       // m; candidates farther than this are not tried; Table I
  double min_interval = 5.0;         // m travelled between two loop searches
  ScanContextConfig scan_context;
  double fitness_threshold = 0.5;  // m²; a loop is accepted below this registration fitness
  // ...and when this share of the query's points has a partner within registration.max_correspondence_distance:
  // a registration slid along a street matches the walls but leaves poles, trees and corners unpaired.
  double min_overlap = 0.75;
  // A loop whose relative heading disagrees with the odometry's by more than this is refused: symmetric
  // streets fool the descriptor (a 180° flip registers well), while heading drift between revisits is small.
  double max_heading_disagreement_deg = 30.0;
  RobustKernel robust_kernel = RobustKernel::kCauchy;  // on loop edges, against false loops
  double robust_kernel_width = 1.0;                    // normalised residual (standard deviations)
  RelocalizationConfig relocalization;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "detect loop closures");
    v("min_accum_distance", min_accum_distance, "m travelled between the two keyframes of a loop (Table I)",
      at_least(0.0));
    v("search_radius", search_radius, "m; farther candidates are not tried (Table I)", positive());
    v("min_interval", min_interval, "m travelled between two loop searches", at_least(0.0));
    v.section("scan_context", scan_context, "Scan Context place recognition");
    v("max_heading_disagreement_deg", max_heading_disagreement_deg,
      "deg; loops turning this much away from the odometry's relative heading are refused", above_up_to(0.0, 180.0));
    v("fitness_threshold", fitness_threshold, "m²; a loop is accepted below this registration fitness",
      positive());
    v("min_overlap", min_overlap,
      "share of the query's points paired within registration.max_correspondence_distance to accept", between(0.0, 1.0));
    v("robust_kernel", robust_kernel, "robust kernel on loop edges, against false loops");
    v("robust_kernel_width", robust_kernel_width, "robust kernel width, in standard deviations", positive());
    v.section("relocalization", relocalization, "placing a session in the map of earlier sessions");
  }
};

// Pose graph construction and optimisation.
// The map-level pose graph (core/graph/map_graph.hpp): when a session joins a map, it and the keyframes of
// earlier sessions around it are optimised together; the rest of the map holds still.
struct MapGraphConfig {
  bool enabled = true;
  double window_radius = 100.0;   // m; earlier sessions' keyframes this close to the joining session move with it
  int max_free_keyframes = 3000;  // at most this many keyframes of earlier sessions, nearest first

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "optimise a map's sessions together when one joins (cross-session loops)");
    v("window_radius", window_radius, "m; earlier sessions' keyframes this close to the joining one are optimised",
      positive());
    v("max_free_keyframes", max_free_keyframes, "at most this many earlier keyframes optimised, nearest first",
      at_least(0));
  }
};

struct GraphConfig {
  int optimize_every_keyframes = 10;        // optimise after this many new keyframes
  int max_iterations = 50;                  // solver iterations per optimisation
  // Edge weights from the registrations themselves (core/graph/edge_information.hpp): covariance = scale ·
  // (Hessian / reduced χ²)⁻¹ + floor², per edge type. docs/backend-information.md has the measurements.
  double odometry_noise_scale = 10.0;         // covariance multiplier: the pairs' errors are correlated
  double odometry_min_stddev_rotation = 1e-4;  // rad; floor per keyframe-to-keyframe edge
  double odometry_min_stddev_translation = 0.005;  // m; likewise
  double odometry_stddev_rotation = 0.005;     // rad; an edge no registration measured (the motion guess)
  double odometry_stddev_translation = 0.05;   // m; likewise
  double loop_noise_scale = 10.0;              // loops: registered from farther apart
  double loop_min_stddev_rotation = 2e-4;      // rad
  double loop_min_stddev_translation = 0.01;   // m
  bool fix_first_node = true;               // anchor the first keyframe (no GPS: gauge freedom)
  bool use_floor = false;  // off: on the simulated town drives the floor edges cost accuracy (docs/backend-loops-floor.md)
  double floor_stddev_height = 0.1;  // m; floor plane distance
  double floor_stddev_angle = 0.05;  // rad; floor plane normal
  bool use_gps = true;
  double gps_stddev_xy = 2.5;  // m; for fixes that carry no covariance
  double gps_stddev_z = 5.0;   // m; likewise
  RobustKernel gps_robust_kernel = RobustKernel::kHuber;
  double gps_robust_width = 1.0;  // normalised residual (standard deviations)
  double gps_max_jump = 100.0;    // m from the predicted position; farther fixes are dropped
  double gps_max_time_gap = 0.5;  // s; a keyframe takes a GPS position only between fixes this close in time
  // m; slowly drifting receiver error (Gauss-Markov), 0 = fixes independent. Off by default: with the odometry
  // weighted by its registrations the map no longer follows a slow wander, and the chain took part of the
  // drive-mean error away from the map (docs/backend-information.md).
  double gps_bias_stddev = 0.0;
  double gps_bias_tau = 60.0;     // s; its correlation time
  double gps_align_min_distance = 20.0;  // m of travel spanned by fixes before the odometry is turned into ENU
  bool use_imu = true;
  double imu_stddev_tilt = 0.01;  // rad; roll and pitch of the INS orientation (gravity makes them good)
  double imu_stddev_yaw = 0.05;   // rad; its heading (a magnetometer or a GNSS-aided filter)
  // rad; prior of the INS's mounting error against the LiDAR calibration, estimated by the graph (one constant
  // rotation), so a calibration a little off does not bend the map; 0 = the calibration is taken as exact.
  double imu_misalignment_stddev = 0.02;
  // GPS noise estimated from its agreement with the LiDAR (variance components, horizontal and vertical apart):
  // a receiver worse than it says is down-weighted, so loops and odometry win. Never trusted beyond its word.
  bool gps_estimate_noise = true;
  double gps_noise_max_scale = 1e4;  // largest variance multiplier the estimate may reach
  MapGraphConfig map_graph;

  template <class V>
  void visit(V& v) {
    v("optimize_every_keyframes", optimize_every_keyframes, "optimise after this many new keyframes",
      at_least(1));
    v("max_iterations", max_iterations, "solver iterations per optimisation", at_least(1));
    v("odometry_noise_scale", odometry_noise_scale, "covariance multiplier of registration-weighted odometry edges",
      positive());
    v("odometry_min_stddev_rotation", odometry_min_stddev_rotation, "rad; floor of an odometry edge's rotation sigma",
      at_least(0.0));
    v("odometry_min_stddev_translation", odometry_min_stddev_translation,
      "m; floor of an odometry edge's translation sigma", at_least(0.0));
    v("odometry_stddev_rotation", odometry_stddev_rotation, "rad; odometry edge without a usable registration",
      positive());
    v("odometry_stddev_translation", odometry_stddev_translation, "m; odometry edge without a usable registration",
      positive());
    v("loop_noise_scale", loop_noise_scale, "covariance multiplier of loop edges", positive());
    v("loop_min_stddev_rotation", loop_min_stddev_rotation, "rad; floor of a loop edge's rotation sigma",
      at_least(0.0));
    v("loop_min_stddev_translation", loop_min_stddev_translation, "m; floor of a loop edge's translation sigma",
      at_least(0.0));
    v("fix_first_node", fix_first_node, "anchor the first keyframe");
    v("use_floor", use_floor, "add floor plane constraints");
    v("floor_stddev_height", floor_stddev_height, "m; floor constraint, plane distance", positive());
    v("floor_stddev_angle", floor_stddev_angle, "rad; floor constraint, plane normal", positive());
    v("use_gps", use_gps, "add GPS position constraints");
    v("gps_stddev_xy", gps_stddev_xy, "m; horizontal, for fixes without covariance", positive());
    v("gps_stddev_z", gps_stddev_z, "m; vertical, for fixes without covariance", positive());
    v("gps_robust_kernel", gps_robust_kernel, "robust kernel on GPS edges");
    v("gps_robust_width", gps_robust_width, "GPS robust kernel width, in standard deviations", positive());
    v("gps_max_jump", gps_max_jump, "m from the predicted position; farther fixes are dropped", positive());
    v("gps_max_time_gap", gps_max_time_gap, "s; fixes around a keyframe must be closer than this", positive());
    v("gps_bias_stddev", gps_bias_stddev, "m; slowly drifting GPS error, 0 = fixes independent", at_least(0.0));
    v("gps_bias_tau", gps_bias_tau, "s; correlation time of the GPS bias", positive());
    v("gps_align_min_distance", gps_align_min_distance, "m of travel before odometry is aligned to ENU",
      positive());
    v("use_imu", use_imu, "add IMU orientation constraints");
    v("imu_stddev_tilt", imu_stddev_tilt, "rad; IMU roll/pitch constraint", positive());
    v("imu_stddev_yaw", imu_stddev_yaw, "rad; IMU heading constraint", positive());
    v("imu_misalignment_stddev", imu_misalignment_stddev, "rad; prior of the estimated INS mounting error, 0 = none",
      at_least(0.0));
    v("gps_estimate_noise", gps_estimate_noise, "estimate the GPS noise from its agreement with the LiDAR");
    v("gps_noise_max_scale", gps_noise_max_scale, "largest GPS variance multiplier the estimate may reach",
      at_least(1.0));
    v.section("map_graph", map_graph, "the map-level graph over a map's sessions");
  }
};

struct MapConfig {
  double voxel_resolution = 0.1;     // m; voxel grid of the exported point cloud map
  double octomap_resolution = 0.2;   // m; octomap leaf size
  double octomap_max_range = 50.0;   // m; rays are cut here: free up to it, no occupied end beyond
  bool write_octomap = true;         // map.bt; the ray casting is the slowest product (~0.15 s a keyframe)

  template <class V>
  void visit(V& v) {
    v("voxel_resolution", voxel_resolution, "m; voxel grid of the exported point cloud map", positive());
    v("octomap_resolution", octomap_resolution, "m; octomap leaf size", positive());
    v("octomap_max_range", octomap_max_range, "m; octomap rays cut here (free up to it, no occupied end)",
      positive());
    v("write_octomap", write_octomap, "write map.bt (ray casting, ~0.15 s per HDL-64 keyframe)");
  }
};

struct RunConfig {
  bool threaded = true;  // modules run in their own threads; false: one scan at a time, in order

  template <class V>
  void visit(V& v) {
    v("threaded", threaded, "modules in their own threads; false = sequential, deterministic");
  }
};

struct SlamConfig {
  PrefilterConfig prefilter;
  PretrackerConfig pretracker;
  RegistrationConfig registration;
  TrackerConfig tracker;
  FloorConfig floor;
  LoopConfig loop;
  GraphConfig graph;
  MapConfig map;
  RunConfig run;

  template <class V>
  void visit(V& v) {
    v.section("prefilter", prefilter, "range crop, downsampling and outlier removal of each scan");
    v.section("pretracker", pretracker, "coarse registration giving the tracker its initial guess");
    v.section("registration", registration, "scan matching, used by the tracker and the loop detector");
    v.section("tracker", tracker, "scan-to-keyframe odometry and keyframe selection");
    v.section("floor", floor, "ground plane detection");
    v.section("loop", loop, "loop closure detection");
    v.section("graph", graph, "pose graph construction and optimisation");
    v.section("map", map, "map export");
    v.section("run", run, "execution mode");
  }
};

}  // namespace artslam
