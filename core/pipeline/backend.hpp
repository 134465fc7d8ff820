#pragma once
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/geo/enu_frame.hpp"
#include "core/graph/graph_edge.hpp"
#include "core/graph/pose_graph.hpp"
#include "core/loop/loop_detector.hpp"
#include "core/loop/relocalizer.hpp"
#include "core/types/prior_map.hpp"
#include "core/types/keyframe.hpp"
#include "core/types/sensors.hpp"

namespace artslam {

// An INS orientation this far in time from a keyframe is not used for it: at a brisk 0.5 rad/s turn it is then
// off by 0.025 rad.
inline constexpr double kImuMaxTimeGap = 0.05;  // s

// How the GPS fixes given to the back end were used.
struct GpsUsage {
  std::size_t priors = 0;        // keyframes that took a GPS position
  std::size_t no_fix = 0;        // keyframes with no fix around them (outage, gap, before the first fix)
  std::size_t gated = 0;         // fixes farther than gps_max_jump from where the graph put the keyframe
  std::size_t imu_priors = 0;    // keyframes that took an IMU orientation
  bool aligned = false;          // the odometry frame was turned into ENU
  std::optional<std::uint64_t> aligned_at;  // the keyframe at which that happened
  // The GPS variance multipliers estimated from its agreement with the LiDAR ([east, north, up]; 1 = as stated):
  // of the fixes' white error (their covariance) and of their slow error (the bias chain).
  Eigen::Vector3d noise_scale = Eigen::Vector3d::Ones();
  Eigen::Vector3d bias_noise_scale = Eigen::Vector3d::Ones();
  // The INS mounting error the graph estimated (angle-axis, rad, LiDAR frame), when it estimated one.
  std::optional<Eigen::Vector3d> imu_misalignment;
  // The map's earlier sessions have no GPS frame (no session of the map had GPS): this session's fixes cannot
  // place it in their frame, so they were not used.
  bool ignored_for_map_frame = false;
};

// How a session was placed in the map of earlier sessions: the match that proposed it and the later keyframe
// that confirmed it where the odometry predicted (both become loop edges to map keyframes).
struct SessionPlacement {
  Placement proposed, confirmed;
  std::size_t searches = 0;  // relocalisation searches it took
};

// The back end (paper §II-G, §II-H): keyframes become pose-graph nodes chained by odometry edges; each new
// keyframe is searched for loops against the current estimate. With GPS, the map frame is ENU at the map
// origin (given, or the first fix): once the fixes span gps_align_min_distance of travel (or at once, when the
// IMU gives an orientation) the odometry so far is turned into ENU, and every keyframe between two fixes takes
// a position prior at the antenna (lever arm from the calibration), robust, through a Gauss-Markov bias chain;
// with an INS orientation, an orientation prior. Without GPS the map frame is the first keyframe's. The graph
// is optimised on every loop, on alignment, and every optimize_every_keyframes keyframes.
//
// In a map with earlier sessions (a PriorMap, issue 17) the session starts unplaced, in its own frame (or in
// ENU by its GPS, when the map is georeferenced), and its keyframes are searched against the whole map
// (core/loop/relocalizer.hpp) until a match is confirmed by a later keyframe; then its graph is moved into the
// map frame (unless GPS put it there), both matches become loop edges to the map keyframes, which stand in the
// graph as fixed nodes, and from then on the loop detector takes map keyframes as candidates too (cross-session
// loops). A session never placed keeps its own frame (or GPS's).
class BackEnd {
 public:
  // gps_lever_arm: the GPS antenna (IMU origin) in the LiDAR frame; T_lidar_imu rotates IMU orientations.
  explicit BackEnd(const SlamConfig& config, const Eigen::Isometry3d& T_lidar_imu = Eigen::Isometry3d::Identity(),
                   std::optional<GeoPoint> map_origin = std::nullopt, PriorMapConstPtr prior_map = nullptr);

  // Screened fixes (core/geo/gps_screen.hpp), appended in stamp order; may come before or after the keyframes
  // they bracket.
  void add_gps(const std::vector<GpsFix>& fixes);
  void add_imu(const std::vector<ImuSample>& samples);  // those with an orientation are used
  void add(const KeyframeConstPtr& keyframe);
  void finish();  // associates what is left, the final optimisation

  Eigen::Isometry3d pose(std::uint64_t keyframe_id) const { return graph_.pose(keyframe_id); }
  const std::vector<LoopClosure>& loops() const { return loops_; }
  const std::vector<double>& loop_ms() const { return loop_ms_; }    // per keyframe searched
  const std::vector<double>& graph_ms() const { return graph_ms_; }  // per optimisation
  const GpsUsage& gps_usage() const;
  // The weight of the odometry edge from the previous keyframe to `kf`, and of a loop edge: the registration's
  // own information under the configured noise model (core/graph/edge_information.hpp).
  Matrix6d odometry_information(const Keyframe& kf) const;
  Matrix6d loop_information(const LoopClosure& loop) const;
  // χ² per edge kind at the current estimate (after finish(): the final optimisation).
  std::map<EdgeKind, Chi2> chi2() const { return graph_.chi2(); }
  // The edges added since the last call, in the order they were added (GPS edges again at finish() when the
  // noise estimate moved their weight).
  std::vector<GraphEdge> take_edges();
  const std::vector<KeyframeConstPtr>& keyframes() const { return keyframes_; }
  // The ENU frame of the map, once GPS placed it; otherwise the map frame is the first keyframe's.
  const std::optional<EnuFrame>& enu() const { return enu_; }
  // Placed in the map frame: always without earlier sessions; with them, once relocalised.
  bool placed() const { return placed_; }
  const std::optional<SessionPlacement>& placement() const { return placement_; }
  const PriorMapConstPtr& prior_map() const { return prior_map_; }
  std::size_t floor_edges() const { return floor_edges_; }
  std::size_t floor_planes() const { return graph_.planes(); }  // slope segments

 private:
  struct Pending {
    KeyframeConstPtr keyframe;
    std::optional<GpsFix> fix;  // associated, waiting for the alignment
    bool decided = false;       // whether it has a fix is known (the fixes reach past it)
  };
  void associate_pending(bool final);
  void try_align();
  void add_gps_prior(const KeyframeConstPtr& kf, const GpsFix& fix);
  void add_imu_prior(const KeyframeConstPtr& kf);
  // The LiDAR's orientation in ENU from the INS sample nearest `stamp`, if one is within kImuMaxTimeGap.
  std::optional<Eigen::Matrix3d> lidar_orientation_at(double stamp) const;
  void optimize();
  bool estimate_gps_noise();  // true when the scale moved (the graph must be solved again)
  void add_floor_edge(const Keyframe& kf);
  void relocalize(const Keyframe& kf);
  void place(const Placement& proposed, const Placement& confirmed);
  // A loop edge; from a map keyframe, that keyframe's fixed node is added on first use.
  void add_loop(const LoopClosure& loop);
  bool map_georeferenced() const { return prior_map_ && prior_map_->georeferenced && map_origin_.has_value(); }

  SlamConfig config_;
  Eigen::Isometry3d T_lidar_imu_;
  std::optional<GeoPoint> map_origin_;
  std::optional<EnuFrame> enu_;
  PoseGraph graph_;
  LoopDetector loop_detector_;
  std::vector<KeyframeConstPtr> keyframes_;
  std::vector<GpsFix> fixes_;
  std::vector<ImuSample> imu_;
  std::vector<Pending> pending_;  // keyframes not yet associated with GPS, or associated before the alignment
  std::optional<std::pair<std::uint64_t, double>> last_bias_;  // bias node id (= keyframe id) and its stamp
  std::vector<LoopClosure> loops_;
  std::vector<double> loop_ms_, graph_ms_;
  std::size_t since_optimization_ = 0;
  bool since_alignment_optimization_ = false;  // aligned, not optimised since
  bool constrained_ = false;  // anything beyond the odometry chain: then optimising changes something
  mutable GpsUsage gps_usage_;  // imu_misalignment read from the graph when asked
  std::optional<std::uint64_t> imu_offset_;   // the INS mounting error node
  std::optional<std::uint64_t> floor_plane_;  // the current floor plane (slope segment) node
  std::size_t floor_edges_ = 0;
  std::vector<GraphEdge> new_edges_;
  std::vector<GraphEdge> gps_edges_;  // every GPS edge, stated weight, to re-issue under the final noise scale
  bool use_gps_ = false;  // graph.use_gps, unless the map's frame is not GPS's

  // Earlier sessions of the map.
  PriorMapConstPtr prior_map_;
  std::unique_ptr<Relocalizer> relocalizer_;
  bool placed_ = true;
  std::unique_ptr<PlacementSearch> placement_search_;
  std::optional<SessionPlacement> placement_;
  std::vector<char> map_node_added_;      // per map keyframe: its fixed node is in the graph
};

}  // namespace artslam
