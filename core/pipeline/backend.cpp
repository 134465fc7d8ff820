#include "core/pipeline/backend.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/geo/enu_alignment.hpp"
#include "core/geo/gps_interpolation.hpp"
#include "core/graph/edge_information.hpp"

namespace artslam {

namespace {

double ms_since(std::chrono::steady_clock::time_point begin) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
}


// The GPS noise is estimated once this many priors stand in the graph (fewer say little about a variance).
constexpr std::size_t kMinPriorsForNoise = 10;
// Median of a χ²₁ variable: the median of normalised squared errors over it estimates the variance factor
// robustly (a few outliers and the Huber kernel's victims do not move it).
constexpr double kChi2OneMedian = 0.454936;

// Appends the samples `keep` accepts, keeping `all` in stamp order: in order (the pipeline's way) an append,
// otherwise the new ones are merged in.
template <class T, class Keep>
void add_in_stamp_order(std::vector<T>& all, const std::vector<T>& samples, Keep keep) {
  const std::size_t old = all.size();
  for (const auto& s : samples)
    if (keep(s)) all.push_back(s);
  const auto by_stamp = [](const T& a, const T& b) { return a.stamp < b.stamp; };
  const auto first_new = all.begin() + static_cast<std::ptrdiff_t>(old);
  if (!std::is_sorted(first_new, all.end(), by_stamp)) std::stable_sort(first_new, all.end(), by_stamp);
  if (old > 0 && first_new != all.end() && by_stamp(*first_new, *std::prev(first_new)))
    std::inplace_merge(all.begin(), first_new, all.end(), by_stamp);
}


}  // namespace

BackEnd::BackEnd(const SlamConfig& config, const Eigen::Isometry3d& T_lidar_imu, std::optional<GeoPoint> map_origin,
                 PriorMapConstPtr prior_map)
    : config_(config),
      T_lidar_imu_(T_lidar_imu),
      map_origin_(map_origin),
      loop_detector_(config.loop, config.registration, config.floor.sensor_height),
      use_gps_(config.graph.use_gps) {
  if (map_origin_) enu_.emplace(*map_origin_);
  // Placements are loop closures too: loop.enabled off means none of either kind.
  if (!prior_map || prior_map->keyframes.empty() || !config.loop.enabled || !config.loop.relocalization.enabled) return;
  prior_map_ = std::move(prior_map);
  // A map built without GPS has its first session's frame: fixes cannot tell where that is.
  if (use_gps_ && !map_georeferenced()) use_gps_ = false, gps_usage_.ignored_for_map_frame = true;
  std::vector<ScanContext> contexts;
  contexts.reserve(prior_map_->keyframes.size());
  for (std::size_t i = 0; i < prior_map_->keyframes.size(); ++i) {
    const MapKeyframe& m = prior_map_->keyframes[i];
    auto kf = std::make_shared<Keyframe>();
    kf->id = kMapNodeBase + i;
    kf->stamp = m.stamp;
    kf->odom = m.pose;
    kf->cloud = m.cloud;
    contexts.push_back(make_scan_context(*m.cloud, config.loop.scan_context, config.floor.sensor_height));
    loop_detector_.add_map_keyframe(kf, m.pose, contexts.back());
  }
  relocalizer_ = std::make_unique<Relocalizer>(config.loop, config.registration, config.floor.sensor_height, prior_map_,
                                               std::move(contexts), config.prefilter.downsample_resolution);
  placement_search_ = std::make_unique<PlacementSearch>(*relocalizer_, config.loop.min_interval);
  map_node_added_.assign(prior_map_->keyframes.size(), 0);
  placed_ = false;
}

void BackEnd::add_gps(const std::vector<GpsFix>& fixes) {
  if (!use_gps_ || fixes.empty()) return;
  add_in_stamp_order(fixes_, fixes, [](const GpsFix&) { return true; });
  if (!enu_) enu_.emplace(GeoPoint{fixes_.front().latitude, fixes_.front().longitude, fixes_.front().altitude});
  associate_pending(false);
  if (since_alignment_optimization_) optimize();
}

void BackEnd::add_imu(const std::vector<ImuSample>& samples) {
  if (!config_.graph.use_imu) return;
  add_in_stamp_order(imu_, samples, [](const ImuSample& s) { return s.orientation.has_value(); });
}

void BackEnd::add(const KeyframeConstPtr& kf) {
  if (keyframes_.empty()) {
    graph_.add_node(kf->id, kf->odom);
    if (config_.graph.fix_first_node) graph_.set_fixed(kf->id);
  } else {
    const KeyframeConstPtr& prev = keyframes_.back();
    const Eigen::Isometry3d measured = prev->odom.inverse() * kf->odom;
    // New nodes start where the corrected graph puts them, not where raw odometry drifted to.
    graph_.add_node(kf->id, graph_.pose(prev->id) * measured);
    const Matrix6d info = odometry_information(*kf);
    graph_.add_relative(prev->id, kf->id, measured, info);
    new_edges_.push_back(relative_edge(EdgeKind::kOdometry, prev->id, kf->id, measured, info));
  }
  keyframes_.push_back(kf);
  pending_.push_back(Pending{kf, std::nullopt});
  associate_pending(false);
  add_floor_edge(*kf);

  const auto begin = std::chrono::steady_clock::now();
  const auto loop = loop_detector_.add(kf, graph_.pose(kf->id));
  if (!placed_) relocalize(*kf);
  loop_ms_.push_back(ms_since(begin));
  if (loop) {
    add_loop(*loop);
    constrained_ = true;
    optimize();
  } else if (since_alignment_optimization_ ||
             ++since_optimization_ >= static_cast<std::size_t>(config_.graph.optimize_every_keyframes)) {
    optimize();
  }
}

// Searches the map every loop.min_interval metres until a proposal is confirmed (relocalizer.hpp).
void BackEnd::relocalize(const Keyframe& kf) {
  std::optional<Eigen::Isometry3d> estimate;
  if (map_georeferenced() && gps_usage_.aligned) estimate = graph_.pose(kf.id);
  if (const auto placed = placement_search_->add(kf, kf.accum_distance, [this](std::uint64_t id) { return graph_.pose(id); },
                                                 estimate))
    place(placed->first, placed->second);
}

void BackEnd::place(const Placement& proposed, const Placement& confirmed) {
  if (!(map_georeferenced() && gps_usage_.aligned)) {
    // The session's frame into the map's; the map keyframes hold the gauge from now on.
    const Eigen::Isometry3d T = proposed.pose * graph_.pose(proposed.query).inverse();
    for (const auto& k : keyframes_) graph_.set_pose(k->id, T * graph_.pose(k->id));
    graph_.set_fixed(keyframes_.front()->id, false);
  }
  for (const Placement* p : {&proposed, &confirmed}) {
    LoopClosure loop;
    loop.from = kMapNodeBase + p->map_keyframe;
    loop.to = p->query;
    loop.relative = p->relative;
    loop.information = p->information;
    loop.fitness = p->fitness;
    loop.scan_context_distance = p->scan_context_distance;
    loop.overlap = p->overlap;
    add_loop(loop);
  }
  placed_ = true;
  placement_ = SessionPlacement{proposed, confirmed, relocalizer_->searches()};
  loop_detector_.set_map_search(true);
  // In a georeferenced map the map frame is ENU: the session's own fixes and INS attitudes now apply directly.
  if (map_georeferenced() && use_gps_ && !gps_usage_.aligned) {
    gps_usage_.aligned = true;
    gps_usage_.aligned_at = keyframes_.back()->id;
  }
  constrained_ = true;
  optimize();
  associate_pending(false);
}

void BackEnd::add_loop(const LoopClosure& loop) {
  if (is_map_node(loop.from)) {
    const std::size_t i = map_index(loop.from);
    if (!map_node_added_[i]) {
      graph_.add_node(loop.from, prior_map_->keyframes[i].pose);
      graph_.set_fixed(loop.from);
      map_node_added_[i] = 1;
    }
  }
  loops_.push_back(loop);
  const Matrix6d info = loop_information(loop);
  graph_.add_relative(loop.from, loop.to, loop.relative, info, config_.loop.robust_kernel,
                      config_.loop.robust_kernel_width, EdgeKind::kLoop);
  new_edges_.push_back(relative_edge(EdgeKind::kLoop, loop.from, loop.to, loop.relative, info, loop.fitness));
}

void BackEnd::finish() {
  associate_pending(true);
  if (constrained_) optimize();
  const bool bias_scaled = config_.graph.gps_bias_stddev > 0 && gps_usage_.bias_noise_scale != Eigen::Vector3d::Ones();
  if (gps_usage_.noise_scale != Eigen::Vector3d::Ones() || bias_scaled) {
    const Eigen::Matrix3d inv_scale = gps_usage_.noise_scale.cwiseInverse().cwiseSqrt().asDiagonal();
    for (GraphEdge e : gps_edges_) {
      e.information = inv_scale * e.information * inv_scale;
      if (bias_scaled)
        for (int i = 0; i < 3; ++i) e.measurement.push_back(gps_usage_.bias_noise_scale[i]);
      new_edges_.push_back(std::move(e));
    }
  }
}

std::vector<GraphEdge> BackEnd::take_edges() {
  std::vector<GraphEdge> out;
  out.swap(new_edges_);
  return out;
}

void BackEnd::associate_pending(bool final) {
  if (!use_gps_) {
    pending_.clear();
    return;
  }
  // Decide each keyframe's fix once the fixes reach past it (more may still come, unless final).
  for (auto& p : pending_) {
    if (p.decided) continue;
    if (!final && (fixes_.empty() || p.keyframe->stamp > fixes_.back().stamp)) break;
    p.fix = interpolate_gps(fixes_, p.keyframe->stamp, config_.graph.gps_max_time_gap);
    p.decided = true;
    if (!p.fix) ++gps_usage_.no_fix;
  }
  if (!gps_usage_.aligned) try_align();
  if (!gps_usage_.aligned) {
    if (final) pending_.clear();  // never placed on the Earth: the map stays in the odometry frame
    return;
  }
  std::size_t done = 0;
  for (; done < pending_.size() && pending_[done].decided; ++done) {
    if (pending_[done].fix) add_gps_prior(pending_[done].keyframe, *pending_[done].fix);
    add_imu_prior(pending_[done].keyframe);
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(done));
}

void BackEnd::try_align() {
  const Eigen::Vector3d lever = T_lidar_imu_.translation();
  std::vector<Eigen::Vector3d> odom, enu;
  std::optional<Eigen::Isometry3d> T_enu_odom;
  for (const auto& p : pending_) {
    if (!p.fix) continue;
    const Eigen::Isometry3d pose = graph_.pose(p.keyframe->id);
    const Eigen::Vector3d antenna = enu_->to_enu(GeoPoint{p.fix->latitude, p.fix->longitude, p.fix->altitude});
    // An INS orientation places the odometry frame at once, from a single fix.
    if (const auto R_enu_lidar = lidar_orientation_at(p.keyframe->stamp)) {
      Eigen::Isometry3d T_enu_lidar = Eigen::Isometry3d::Identity();
      T_enu_lidar.linear() = *R_enu_lidar;
      T_enu_lidar.translation() = antenna - T_enu_lidar.linear() * lever;
      T_enu_odom = T_enu_lidar * pose.inverse();
      break;
    }
    odom.push_back(pose * lever);
    enu.push_back(antenna);
  }
  if (!T_enu_odom) T_enu_odom = align_yaw_translation(odom, enu, config_.graph.gps_align_min_distance);
  if (!T_enu_odom) return;
  for (const auto& kf : keyframes_) graph_.set_pose(kf->id, *T_enu_odom * graph_.pose(kf->id));
  graph_.set_fixed(keyframes_.front()->id, false);  // GPS holds the map now
  loop_detector_.update_poses([this](std::uint64_t id) { return graph_.pose(id); });
  gps_usage_.aligned = true;
  gps_usage_.aligned_at = keyframes_.back()->id;
  constrained_ = true;
  since_alignment_optimization_ = true;
}

void BackEnd::add_gps_prior(const KeyframeConstPtr& kf, const GpsFix& fix) {
  const Eigen::Vector3d lever = T_lidar_imu_.translation();
  const Eigen::Vector3d position = enu_->to_enu(GeoPoint{fix.latitude, fix.longitude, fix.altitude});
  Eigen::Matrix3d covariance = fix.covariance;
  if (!covariance.allFinite() || covariance.llt().info() != Eigen::Success) {
    const double xy = config_.graph.gps_stddev_xy, z = config_.graph.gps_stddev_z;
    covariance = Eigen::Vector3d(xy * xy, xy * xy, z * z).asDiagonal();
  }
  if ((graph_.pose(kf->id) * lever - position).norm() > config_.graph.gps_max_jump) {
    ++gps_usage_.gated;
    return;
  }
  std::optional<std::uint64_t> bias;
  if (config_.graph.gps_bias_stddev > 0) {
    const double sigma = config_.graph.gps_bias_stddev, tau = config_.graph.gps_bias_tau;
    if (last_bias_)
      graph_.add_bias(kf->id, sigma, tau, last_bias_->first, std::max(0.0, kf->stamp - last_bias_->second));
    else
      graph_.add_bias(kf->id, sigma, tau);
    last_bias_ = std::make_pair(kf->id, kf->stamp);
    bias = kf->id;
  }
  graph_.add_position_prior(kf->id, position, covariance, lever, config_.graph.gps_robust_kernel,
                            config_.graph.gps_robust_width, bias);
  ++gps_usage_.priors;
  GraphEdge edge{EdgeKind::kGps, kf->id, std::nullopt, {position.x(), position.y(), position.z(), lever.x(), lever.y(), lever.z()},
                 Eigen::MatrixXd(covariance.inverse()), std::nullopt};
  new_edges_.push_back(edge);
  gps_edges_.push_back(std::move(edge));
}

std::optional<Eigen::Matrix3d> BackEnd::lidar_orientation_at(double stamp) const {
  const auto after = std::lower_bound(imu_.begin(), imu_.end(), stamp,
                                      [](const ImuSample& s, double t) { return s.stamp < t; });
  auto nearest = after;
  if (after == imu_.end() || (after != imu_.begin() && stamp - std::prev(after)->stamp <= after->stamp - stamp))
    nearest = after == imu_.begin() ? after : std::prev(after);
  if (nearest == imu_.end() || std::abs(nearest->stamp - stamp) > kImuMaxTimeGap) return std::nullopt;
  return Eigen::Matrix3d(nearest->orientation->normalized().toRotationMatrix() * T_lidar_imu_.linear().transpose());
}

const GpsUsage& BackEnd::gps_usage() const {
  if (imu_offset_) gps_usage_.imu_misalignment = graph_.rotation_offset(*imu_offset_);
  return gps_usage_;
}

Matrix6d BackEnd::odometry_information(const Keyframe& kf) const {
  const GraphConfig& g = config_.graph;
  if (kf.odom_information) return edge_information(*kf.odom_information, odometry_noise(g));
  return diagonal_information(g.odometry_stddev_rotation, g.odometry_stddev_translation);
}

Matrix6d BackEnd::loop_information(const LoopClosure& loop) const {
  const GraphConfig& g = config_.graph;
  if (loop.information.diagonal().minCoeff() > 0) return edge_information(loop.information, loop_noise(g));
  // A loop whose registration gave no weight of its own: ten times its floor, a weak but real constraint.
  return diagonal_information(10 * std::max(g.loop_min_stddev_rotation, 1e-4),
                              10 * std::max(g.loop_min_stddev_translation, 1e-3));
}

void BackEnd::add_imu_prior(const KeyframeConstPtr& kf) {
  const auto R_enu_lidar = lidar_orientation_at(kf->stamp);
  if (!R_enu_lidar) return;
  // Robust: an INS heading can be off after a long stop or before its filter has settled.
  const double tilt = config_.graph.imu_stddev_tilt, yaw = config_.graph.imu_stddev_yaw;
  const Eigen::Quaterniond q(*R_enu_lidar);
  if (!imu_offset_ && config_.graph.imu_misalignment_stddev > 0)
    imu_offset_ = graph_.add_rotation_offset(config_.graph.imu_misalignment_stddev);
  graph_.add_orientation_prior(kf->id, q, tilt, yaw, RobustKernel::kHuber, 1.0, imu_offset_);
  new_edges_.push_back(GraphEdge{EdgeKind::kImu, kf->id, std::nullopt, {q.x(), q.y(), q.z(), q.w()},
                                 Eigen::Vector3d(1 / (tilt * tilt), 1 / (tilt * tilt), 1 / (yaw * yaw)).asDiagonal().toDenseMatrix(),
                                 std::nullopt});
  ++gps_usage_.imu_priors;
}

bool BackEnd::estimate_gps_noise() {
  if (!config_.graph.gps_estimate_noise || gps_usage_.priors < kMinPriorsForNoise) return false;
  // Two variance components per axis group (horizontal, vertical): the white part from the priors' residuals
  // against their stated covariance, the slow part from the bias chain's values against its stated sigma.
  const double bias_var = config_.graph.gps_bias_stddev * config_.graph.gps_bias_stddev;
  std::vector<double> white_h, white_v, bias_h, bias_v;
  for (const auto& r : graph_.position_residuals()) {
    for (int i = 0; i < 2; ++i) white_h.push_back(r.error[i] * r.error[i] / r.covariance(i, i));
    white_v.push_back(r.error[2] * r.error[2] / r.covariance(2, 2));
    if (r.bias && bias_var > 0) {
      for (int i = 0; i < 2; ++i) bias_h.push_back((*r.bias)[i] * (*r.bias)[i] / bias_var);
      bias_v.push_back((*r.bias)[2] * (*r.bias)[2] / bias_var);
    }
  }
  const auto factor = [&](std::vector<double>& u) {
    if (u.empty()) return 1.0;
    std::nth_element(u.begin(), u.begin() + static_cast<std::ptrdiff_t>(u.size() / 2), u.end());
    return std::clamp(u[u.size() / 2] / kChi2OneMedian, 1.0, config_.graph.gps_noise_max_scale);
  };
  const double wh = factor(white_h), wv = factor(white_v), bh = factor(bias_h), bv = factor(bias_v);
  const Eigen::Vector3d white(wh, wh, wv), bias(bh, bh, bv);
  const auto moved = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return ((a.array() / b.array()).log().abs() > std::log(1.2)).any();
  };
  if (!moved(white, gps_usage_.noise_scale) && !moved(bias, gps_usage_.bias_noise_scale)) return false;
  gps_usage_.noise_scale = white;
  gps_usage_.bias_noise_scale = bias;
  graph_.set_position_noise_scale(white, bias);
  return true;
}

// The keyframe's floor against the current floor plane (paper §II-F). Seen from the map, a floor that turned
// more than floor.slope_change_deg away from the current plane is a new slope: it starts a plane of its
// own, so a ramp is not forced into the plane of the street before it. So does a floor whose height under
// the keyframe disagrees with the plane's by floor.height_change: a hill curves away from any one plane
// (1e-3/m of curvature is 0.05 m off the tangent plane 10 m on) well before it has turned 3°.
void BackEnd::add_floor_edge(const Keyframe& kf) {
  if (!config_.graph.use_floor || !kf.floor) return;
  const Eigen::Vector4d& measured = kf.floor->coeffs;
  const double norm = measured.head<3>().norm();
  if (!measured.allFinite() || !(norm > 0)) return;
  const Eigen::Isometry3d pose = graph_.pose(kf.id);
  const Eigen::Vector3d normal = pose.linear() * measured.head<3>() / norm;
  const double cos_change = std::cos(config_.floor.slope_change_deg * M_PI / 180.0);
  const auto leaves = [&](const Eigen::Vector4d& current) {
    const double height_over = current.head<3>().dot(pose.translation()) + current.w();
    return normal.dot(current.head<3>()) < cos_change ||
           std::abs(height_over - measured.w() / norm) > config_.floor.height_change;
  };
  if (!floor_plane_ || leaves(graph_.plane(*floor_plane_))) {
    Eigen::Vector4d plane;
    plane << normal, measured.w() / norm - normal.dot(pose.translation());
    floor_plane_ = graph_.add_plane(plane);
  }
  // Huber: a floor fitted to a car roof or a kerb is a few sigma off; it should not bend the chain.
  const double angle = config_.graph.floor_stddev_angle, height = config_.graph.floor_stddev_height;
  graph_.add_floor(kf.id, *floor_plane_, measured, angle, height, RobustKernel::kHuber, 1.0);
  const Eigen::Vector4d unit = measured / norm;
  new_edges_.push_back(GraphEdge{
      EdgeKind::kFloor, kf.id, std::nullopt,
      {unit[0], unit[1], unit[2], unit[3], static_cast<double>(*floor_plane_)},
      Eigen::Vector4d(1 / (angle * angle), 1 / (angle * angle), 1 / (angle * angle), 1 / (height * height)).asDiagonal().toDenseMatrix(),
      std::nullopt});
  ++floor_edges_;
  constrained_ = true;
}

void BackEnd::optimize() {
  since_optimization_ = 0;
  since_alignment_optimization_ = false;
  if (!constrained_) return;  // an odometry chain alone is already at its optimum
  const auto begin = std::chrono::steady_clock::now();
  graph_.optimize(config_.graph.max_iterations);
  // Variance components: a GPS worse than it says is down-weighted until its residuals agree with its
  // weights. A few rounds reach the fixed point (each moves the scale by the residuals' own verdict).
  for (int round = 0; round < 4 && estimate_gps_noise(); ++round) graph_.optimize(config_.graph.max_iterations);
  graph_ms_.push_back(ms_since(begin));
  loop_detector_.update_poses([this](std::uint64_t id) { return graph_.pose(id); });
}

}  // namespace artslam
