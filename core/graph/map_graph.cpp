#include "core/graph/map_graph.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace artslam {

namespace {

// Node ids: the session's index in the input above bit 40, its keyframe id below.
constexpr int kSessionShift = 40;
std::uint64_t node_id(std::size_t session, std::uint64_t keyframe) {
  return (static_cast<std::uint64_t>(session) << kSessionShift) | keyframe;
}

// Points within `radius` of a set of points: a hash of cells `radius` wide, so each test looks at 27 cells.
class NearTest {
 public:
  NearTest(const std::vector<Eigen::Vector3d>& points, double radius) : radius_(radius) {
    for (const auto& p : points) cells_[key(cell(p))].push_back(p);
  }
  // The distance to the nearest point, if within the radius.
  std::optional<double> distance(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = cell(p);
    double best = radius_;
    bool found = false;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (const auto& q : it->second) {
            const double d = (p - q).norm();
            if (d <= best) best = d, found = true;
          }
        }
    return found ? std::optional<double>(best) : std::nullopt;
  }

 private:
  Eigen::Vector3i cell(const Eigen::Vector3d& p) const { return (p / radius_).array().floor().cast<int>(); }
  static std::uint64_t key(const Eigen::Vector3i& c) {
    const auto part = [](int v) { return static_cast<std::uint64_t>(v) & 0x1FFFFF; };
    return (part(c.x()) << 42) | (part(c.y()) << 21) | part(c.z());
  }
  double radius_;
  std::unordered_map<std::uint64_t, std::vector<Eigen::Vector3d>> cells_;
};

struct Candidate {
  double distance;
  std::size_t session, index;
};

}  // namespace

MapGraphResult optimize_map_graph(const std::vector<MapGraphSession>& sessions, const std::vector<MapGraphLink>& links,
                                  std::int64_t joining, const MapGraphConfig& config, int max_iterations) {
  std::unordered_map<std::int64_t, std::size_t> session_index;
  std::vector<std::unordered_map<std::uint64_t, std::size_t>> keyframe_index(sessions.size());
  for (std::size_t s = 0; s < sessions.size(); ++s) {
    if (!session_index.emplace(sessions[s].id, s).second)
      throw std::invalid_argument("map graph: session " + std::to_string(sessions[s].id) + " given twice");
    for (std::size_t i = 0; i < sessions[s].keyframes.size(); ++i) keyframe_index[s][sessions[s].keyframes[i].id] = i;
  }
  const auto joining_it = session_index.find(joining);
  if (joining_it == session_index.end())
    throw std::invalid_argument("map graph: the joining session " + std::to_string(joining) + " is not in the map");
  const std::size_t join = joining_it->second;

  // The window: the joining session, and the nearest keyframes of the others within the radius of it.
  std::vector<std::vector<char>> free(sessions.size());
  for (std::size_t s = 0; s < sessions.size(); ++s) free[s].assign(sessions[s].keyframes.size(), s == join);
  std::vector<Eigen::Vector3d> joining_positions;
  for (const auto& k : sessions[join].keyframes) joining_positions.push_back(k.pose.translation());
  const NearTest near(joining_positions, config.window_radius);
  std::vector<Candidate> candidates;
  for (std::size_t s = 0; s < sessions.size(); ++s) {
    if (s == join) continue;
    for (std::size_t i = 0; i < sessions[s].keyframes.size(); ++i)
      if (const auto d = near.distance(sessions[s].keyframes[i].pose.translation())) candidates.push_back({*d, s, i});
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.distance < b.distance; });
  if (candidates.size() > static_cast<std::size_t>(config.max_free_keyframes))
    candidates.resize(static_cast<std::size_t>(config.max_free_keyframes));
  for (const auto& c : candidates) free[c.session][c.index] = 1;

  MapGraphResult result;
  PoseGraph graph;
  std::vector<std::vector<char>> in_graph(sessions.size());
  for (std::size_t s = 0; s < sessions.size(); ++s) in_graph[s].assign(sessions[s].keyframes.size(), 0);
  const auto include = [&](std::size_t s, std::size_t i) {
    const std::uint64_t id = node_id(s, sessions[s].keyframes[i].id);
    if (!in_graph[s][i]) {
      graph.add_node(id, sessions[s].keyframes[i].pose);
      if (!free[s][i]) graph.set_fixed(id), ++result.fixed_keyframes;
      in_graph[s][i] = 1;
    }
    return id;
  };
  const auto find = [&](std::size_t s, std::uint64_t keyframe) -> std::optional<std::size_t> {
    const auto it = keyframe_index[s].find(keyframe);
    return it == keyframe_index[s].end() ? std::nullopt : std::optional<std::size_t>(it->second);
  };

  // Relative edges with a free end: within sessions, then across them.
  for (std::size_t s = 0; s < sessions.size(); ++s) {
    const LoopConfig& loop = sessions[s].config.loop;
    for (const GraphEdge& e : sessions[s].edges) {
      if (e.kind != EdgeKind::kOdometry && e.kind != EdgeKind::kLoop) continue;
      const auto a = find(s, e.from);
      const auto b = e.to ? find(s, *e.to) : std::nullopt;
      if (!a || !b || !(free[s][*a] || free[s][*b])) continue;
      const bool is_loop = e.kind == EdgeKind::kLoop;
      graph.add_relative(include(s, *a), include(s, *b), relative_measurement(e), e.information,
                         is_loop ? loop.robust_kernel : RobustKernel::kNone, is_loop ? loop.robust_kernel_width : 1.0,
                         e.kind);
    }
  }
  for (const MapGraphLink& l : links) {
    const auto s = session_index.find(l.session), m = session_index.find(l.map_session);
    if (s == session_index.end() || m == session_index.end()) continue;
    const auto a = find(m->second, l.map_keyframe), b = find(s->second, l.keyframe);
    if (!a || !b || !(free[m->second][*a] || free[s->second][*b])) continue;
    const LoopConfig& loop = sessions[s->second].config.loop;
    graph.add_relative(include(m->second, *a), include(s->second, *b), l.relative, l.information, loop.robust_kernel,
                       loop.robust_kernel_width, EdgeKind::kLoop);
  }

  // Absolute edges of the free keyframes, each session with its own bias chain, mounting error and floor planes.
  std::size_t gps_priors = 0;
  for (std::size_t s = 0; s < sessions.size(); ++s) {
    const GraphConfig& g = sessions[s].config.graph;
    std::vector<const GraphEdge*> gps;
    for (const GraphEdge& e : sessions[s].edges)
      if (e.kind == EdgeKind::kGps && find(s, e.from)) gps.push_back(&e);
    std::stable_sort(gps.begin(), gps.end(), [&](const GraphEdge* a, const GraphEdge* b) {
      return sessions[s].keyframes[*find(s, a->from)].stamp < sessions[s].keyframes[*find(s, b->from)].stamp;
    });
    std::optional<std::pair<std::uint64_t, double>> last_bias;  // the chain is cut where the window is
    for (const GraphEdge* e : gps) {
      const std::size_t i = *find(s, e->from);
      if (!free[s][i] || e->measurement.size() < 6) {
        last_bias.reset();
        continue;
      }
      const std::uint64_t id = include(s, i);
      const Eigen::Vector3d position(e->measurement[0], e->measurement[1], e->measurement[2]);
      const Eigen::Vector3d lever(e->measurement[3], e->measurement[4], e->measurement[5]);
      std::optional<std::uint64_t> bias;
      if (g.gps_bias_stddev > 0) {
        Eigen::Vector3d scale = Eigen::Vector3d::Ones();
        if (e->measurement.size() >= 9) scale << e->measurement[6], e->measurement[7], e->measurement[8];
        const double stamp = sessions[s].keyframes[i].stamp;
        if (last_bias)
          graph.add_bias(id, g.gps_bias_stddev, g.gps_bias_tau, last_bias->first,
                         std::max(0.0, stamp - last_bias->second), scale);
        else
          graph.add_bias(id, g.gps_bias_stddev, g.gps_bias_tau, std::nullopt, 0.0, scale);
        last_bias = std::make_pair(id, stamp);
        bias = id;
      }
      graph.add_position_prior(id, position, Eigen::Matrix3d(e->information).inverse(), lever, g.gps_robust_kernel,
                               g.gps_robust_width, bias);
      ++gps_priors;
    }

    std::optional<std::uint64_t> offset;
    std::map<std::uint64_t, std::uint64_t> planes;  // the session's plane ids to the graph's
    for (const GraphEdge& e : sessions[s].edges) {
      const auto i = find(s, e.from);
      if (!i || !free[s][*i]) continue;
      if (e.kind == EdgeKind::kImu && e.measurement.size() == 4) {
        if (!offset && g.imu_misalignment_stddev > 0) offset = graph.add_rotation_offset(g.imu_misalignment_stddev);
        const Eigen::Quaterniond q(e.measurement[3], e.measurement[0], e.measurement[1], e.measurement[2]);
        graph.add_orientation_prior(include(s, *i), q.normalized(), 1 / std::sqrt(e.information(0, 0)),
                                    1 / std::sqrt(e.information(2, 2)), RobustKernel::kHuber, 1.0, offset);
      } else if (e.kind == EdgeKind::kFloor && e.measurement.size() == 5) {
        const Eigen::Vector4d measured(e.measurement[0], e.measurement[1], e.measurement[2], e.measurement[3]);
        const auto plane_id = static_cast<std::uint64_t>(e.measurement[4]);
        auto plane = planes.find(plane_id);
        if (plane == planes.end()) {
          // Seen from the first keyframe of the window that saw it, as the back end began it.
          const Eigen::Isometry3d& pose = sessions[s].keyframes[*i].pose;
          const Eigen::Vector3d normal = pose.linear() * measured.head<3>();
          Eigen::Vector4d initial;
          initial << normal, measured.w() - normal.dot(pose.translation());
          plane = planes.emplace(plane_id, graph.add_plane(initial)).first;
        }
        graph.add_floor(include(s, *i), plane->second, measured, 1 / std::sqrt(e.information(0, 0)),
                        1 / std::sqrt(e.information(3, 3)), RobustKernel::kHuber, 1.0);
      }
    }
  }

  // The gauge, when nothing else holds the map: the first free keyframe of the earliest session.
  if (result.fixed_keyframes == 0 && gps_priors == 0) {
    std::optional<std::size_t> earliest;
    for (std::size_t s = 0; s < sessions.size(); ++s)
      if (!sessions[s].keyframes.empty() && std::find(free[s].begin(), free[s].end(), 1) != free[s].end() &&
          (!earliest || sessions[s].id < sessions[*earliest].id))
        earliest = s;
    if (earliest) {
      const std::size_t i = static_cast<std::size_t>(std::find(free[*earliest].begin(), free[*earliest].end(), 1) -
                                                     free[*earliest].begin());
      graph.set_fixed(include(*earliest, i));
    }
  }

  result.edges = graph.edges();
  result.summary = graph.optimize(max_iterations);
  for (std::size_t s = 0; s < sessions.size(); ++s) {
    bool any = false;
    for (std::size_t i = 0; i < sessions[s].keyframes.size(); ++i) {
      if (!free[s][i]) continue;
      const MapGraphKeyframe& k = sessions[s].keyframes[i];
      // A free keyframe with no edge at all is not in the graph: it stays where it was.
      const Eigen::Isometry3d pose = in_graph[s][i] ? graph.pose(node_id(s, k.id)) : k.pose;
      result.poses.push_back(MapGraphPose{sessions[s].id, k.id, pose});
      result.max_shift = std::max(result.max_shift, (pose.translation() - k.pose.translation()).norm());
      ++result.free_keyframes;
      any = true;
    }
    result.sessions += any;
  }
  return result;
}

}  // namespace artslam
