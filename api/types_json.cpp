#include <stdexcept>

#include "api/json_codec.hpp"
#include "api/json_fields.hpp"
#include "core/types/sensor_checks.hpp"

// JSON of the maps, sessions, uploads and queries (docs/api.md).

namespace artslam::api {

namespace jf = json_fields;

namespace {
template <class T>
nlohmann::json optional_json(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json();
}

// "config": one YAML text or a list of them.
std::vector<std::string> config_layers(const nlohmann::json& j, const std::string& what) {
  std::vector<std::string> out;
  if (!j.contains("config") || j["config"].is_null()) return out;
  const auto& c = j["config"];
  if (c.is_string()) {
    out.push_back(c.get<std::string>());
  } else if (c.is_array()) {
    for (const auto& layer : c) {
      if (!layer.is_string()) throw std::invalid_argument(what + ": field 'config' must hold YAML texts (strings)");
      out.push_back(layer.get<std::string>());
    }
  } else {
    throw std::invalid_argument(what + ": field 'config' must be a YAML text or a list of them");
  }
  return out;
}

void check_expected_scans(const std::optional<std::uint64_t>& n, const std::string& what) {
  if (n && *n > kMaxScansPerSession)
    throw std::invalid_argument(what + ": field 'expected_scans' " + std::to_string(*n) + " is beyond the most a session may hold (" +
                                std::to_string(kMaxScansPerSession) + ")");
}
}  // namespace

nlohmann::json to_json(const MapView& m) {
  return {{"id", m.id},
          {"name", m.name},
          {"origin", m.origin ? geo_point_to_json(*m.origin) : nlohmann::json()},
          {"created_at", m.created_at},
          {"sessions", m.sessions},
          {"keyframes", m.keyframes},
          {"bounds", m.bounds ? to_json(*m.bounds) : nlohmann::json()}};
}

MapView map_view_from_json(const nlohmann::json& j) {
  const std::string what = "map";
  jf::require_object(j, what);
  MapView m;
  m.id = static_cast<std::int64_t>(jf::count(j, "id", what));
  m.name = jf::text(j, "name", what);
  if (j.contains("origin") && !j["origin"].is_null()) m.origin = geo_point_from_json(j["origin"], "map origin");
  m.created_at = jf::optional_number(j, "created_at", what).value_or(0);
  m.sessions = jf::optional_count(j, "sessions", what).value_or(0);
  m.keyframes = jf::optional_count(j, "keyframes", what).value_or(0);
  if (j.contains("bounds") && !j["bounds"].is_null()) {
    const auto& b = j["bounds"];
    jf::require_object(b, "map bounds");
    EnuBox box;
    for (const char* key : {"min", "max"}) {
      const bool ok = b.contains(key) && b[key].is_array() && b[key].size() == 3 && b[key][0].is_number() &&
                      b[key][1].is_number() && b[key][2].is_number();
      if (!ok) throw std::invalid_argument(std::string("map bounds: field '") + key + "' must be 3 numbers");
      Eigen::Vector3d& corner = std::string(key) == "min" ? box.min : box.max;
      for (int a = 0; a < 3; ++a) corner[a] = b[key][a].get<double>();
    }
    m.bounds = box;
  }
  return m;
}

nlohmann::json to_json(const CreateMapRequest& r) {
  nlohmann::json j = {{"name", r.name}};
  if (r.origin) j["origin"] = geo_point_to_json(*r.origin);
  return j;
}

CreateMapRequest create_map_from_json(const nlohmann::json& j) {
  const std::string what = "new map";
  jf::require_object(j, what);
  CreateMapRequest r;
  r.name = jf::text(j, "name", what);
  if (j.contains("origin") && !j["origin"].is_null()) r.origin = geo_point_from_json(j["origin"], "new map: origin");
  return r;
}

nlohmann::json to_json(const SessionPlacementView& p) {
  return {{"method", p.method},
          {"keyframe_id", optional_json(p.keyframe_id)},
          {"confirmed_keyframe_id", optional_json(p.confirmed_keyframe_id)},
          {"map_session_id", optional_json(p.map_session_id)},
          {"map_keyframe_id", optional_json(p.map_keyframe_id)},
          {"fitness", optional_json(p.fitness)},
          {"overlap", optional_json(p.overlap)},
          {"searches", optional_json(p.searches)},
          {"placed_at", p.placed_at}};
}

nlohmann::json to_json(const SessionStatus& s) {
  return {{"id", s.id},
          {"map_id", s.map_id},
          {"map", s.map},
          {"name", s.name},
          {"state", s.state},
          {"mode", s.mode},
          {"expected_scans", optional_json(s.expected_scans)},
          {"scans_received", s.scans_received},
          {"scans_processed", s.scans_processed},
          {"keyframes", s.keyframes},
          {"loops", s.loops},
          {"gps_fixes", s.gps_fixes},
          {"imu_samples", s.imu_samples},
          {"ground_truth", s.ground_truth},
          {"cross_session_loops", s.cross_session_loops},
          {"placement", s.placement ? to_json(*s.placement) : nlohmann::json()},
          {"trajectory_version", s.trajectory_version},
          {"scans_per_s", s.scans_per_s},
          {"error", s.error},
          {"created_at", s.created_at},
          {"updated_at", s.updated_at}};
}

SessionStatus session_status_from_json(const nlohmann::json& j) {
  const std::string what = "session";
  jf::require_object(j, what);
  SessionStatus s;
  s.id = static_cast<std::int64_t>(jf::count(j, "id", what));
  s.map_id = static_cast<std::int64_t>(jf::count(j, "map_id", what));
  s.map = jf::optional_text(j, "map", what).value_or("");
  s.name = jf::text(j, "name", what);
  s.state = jf::text(j, "state", what);
  s.mode = jf::optional_text(j, "mode", what).value_or("map");
  s.expected_scans = jf::optional_count(j, "expected_scans", what);
  s.scans_received = jf::optional_count(j, "scans_received", what).value_or(0);
  s.scans_processed = jf::optional_count(j, "scans_processed", what).value_or(0);
  s.keyframes = jf::optional_count(j, "keyframes", what).value_or(0);
  s.loops = jf::optional_count(j, "loops", what).value_or(0);
  s.gps_fixes = jf::optional_count(j, "gps_fixes", what).value_or(0);
  s.imu_samples = jf::optional_count(j, "imu_samples", what).value_or(0);
  s.ground_truth = jf::optional_count(j, "ground_truth", what).value_or(0);
  s.cross_session_loops = jf::optional_count(j, "cross_session_loops", what).value_or(0);
  s.trajectory_version = jf::optional_count(j, "trajectory_version", what).value_or(0);
  if (j.contains("placement") && !j["placement"].is_null()) {
    const nlohmann::json& p = j["placement"];
    const std::string pw = what + ".placement";
    jf::require_object(p, pw);
    SessionPlacementView v;
    v.method = jf::text(p, "method", pw);
    v.keyframe_id = jf::optional_count(p, "keyframe_id", pw);
    v.confirmed_keyframe_id = jf::optional_count(p, "confirmed_keyframe_id", pw);
    if (const auto m = jf::optional_count(p, "map_session_id", pw)) v.map_session_id = static_cast<std::int64_t>(*m);
    v.map_keyframe_id = jf::optional_count(p, "map_keyframe_id", pw);
    v.fitness = jf::optional_number(p, "fitness", pw);
    v.overlap = jf::optional_number(p, "overlap", pw);
    v.searches = jf::optional_count(p, "searches", pw);
    v.placed_at = jf::optional_number(p, "placed_at", pw).value_or(0);
    s.placement = v;
  }
  s.scans_per_s = jf::optional_number(j, "scans_per_s", what).value_or(0);
  s.error = jf::optional_text(j, "error", what).value_or("");
  s.created_at = jf::optional_number(j, "created_at", what).value_or(0);
  s.updated_at = jf::optional_number(j, "updated_at", what).value_or(0);
  return s;
}

nlohmann::json to_json(const CreateSessionRequest& r) {
  nlohmann::json j = {{"name", r.name}, {"config", r.config}};
  try {
    j["dataset"] = nlohmann::json::parse(r.dataset);
  } catch (const nlohmann::json::exception&) {
    j["dataset"] = nlohmann::json::object();
  }
  if (r.keep_raw) j["keep_raw"] = *r.keep_raw;
  if (r.expected_scans) j["expected_scans"] = *r.expected_scans;
  if (r.mode != "map") j["mode"] = r.mode;
  return j;
}

CreateSessionRequest create_session_from_json(const nlohmann::json& j) {
  const std::string what = "new session";
  jf::require_object(j, what);
  CreateSessionRequest r;
  r.name = jf::text(j, "name", what);
  r.config = config_layers(j, what);
  if (j.contains("dataset") && !j["dataset"].is_null()) {
    if (!j["dataset"].is_object()) throw std::invalid_argument(what + ": field 'dataset' must be a JSON object");
    r.dataset = j["dataset"].dump();
  }
  r.keep_raw = jf::optional_flag(j, "keep_raw", what);
  r.expected_scans = jf::optional_count(j, "expected_scans", what);
  check_expected_scans(r.expected_scans, what);
  r.mode = jf::optional_text(j, "mode", what).value_or("map");
  if (r.mode != "map" && r.mode != "localize")
    throw std::invalid_argument(what + ": field 'mode' must be \"map\" or \"localize\", not \"" + r.mode + "\"");
  return r;
}

nlohmann::json to_json(const FinishRequest& r) {
  nlohmann::json j = nlohmann::json::object();
  if (r.expected_scans) j["expected_scans"] = *r.expected_scans;
  return j;
}

FinishRequest finish_from_json(const nlohmann::json& j) {
  FinishRequest r;
  if (j.is_null()) return r;  // an empty body
  jf::require_object(j, "finish");
  r.expected_scans = jf::optional_count(j, "expected_scans", "finish");
  check_expected_scans(r.expected_scans, "finish");
  return r;
}

nlohmann::json to_json(const ReprocessRequest& r) { return {{"config", r.config}}; }

ReprocessRequest reprocess_from_json(const nlohmann::json& j) {
  ReprocessRequest r;
  if (j.is_null()) return r;  // an empty body: the session's config as it is
  jf::require_object(j, "reprocess");
  r.config = config_layers(j, "reprocess");
  return r;
}

nlohmann::json to_json(const ScanInventory& inv) {
  nlohmann::json ranges = nlohmann::json::array();
  for (const auto& r : inv.missing) ranges.push_back({r.first, r.last});
  return {{"received", inv.received}, {"expected", optional_json(inv.expected)}, {"missing_count", inv.missing_count},
          {"missing", ranges}, {"more", inv.more}};
}

ScanInventory scan_inventory_from_json(const nlohmann::json& j) {
  const std::string what = "scan inventory";
  jf::require_object(j, what);
  ScanInventory inv;
  inv.received = jf::count(j, "received", what);
  inv.expected = jf::optional_count(j, "expected", what);
  inv.missing_count = jf::count(j, "missing_count", what);
  inv.more = jf::optional_flag(j, "more", what).value_or(false);
  if (!j.contains("missing") || !j["missing"].is_array())
    throw std::invalid_argument(what + ": field 'missing' must be an array of [first, last] seq ranges");
  for (const auto& r : j["missing"]) {
    if (!r.is_array() || r.size() != 2 || !r[0].is_number_unsigned() || !r[1].is_number_unsigned() ||
        r[0].get<std::uint64_t>() > r[1].get<std::uint64_t>())
      throw std::invalid_argument(what + ": field 'missing' holds something other than a [first, last] range");
    inv.missing.push_back({r[0].get<std::uint64_t>(), r[1].get<std::uint64_t>()});
  }
  return inv;
}

nlohmann::json to_json(const PutScanResult& r) { return {{"seq", r.seq}, {"stored", r.stored}}; }

nlohmann::json gps_batch_to_json(const std::vector<GpsFix>& fixes) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& f : fixes) list.push_back(gps_fix_to_json(f));
  return {{"fixes", list}};
}

namespace {
const nlohmann::json& batch_list(const nlohmann::json& j, const char* key, const std::string& what) {
  jf::require_object(j, what);
  if (!j.contains(key) || !j[key].is_array())
    throw std::invalid_argument(what + ": field '" + key + "' must be an array");
  return j[key];
}
}  // namespace

std::vector<GpsFix> gps_batch_from_json(const nlohmann::json& j) {
  std::vector<GpsFix> out;
  const auto& list = batch_list(j, "fixes", "gps batch");
  for (std::size_t i = 0; i < list.size(); ++i) {
    try {
      out.push_back(gps_fix_from_json(list[i]));
      if (const auto problem = gps_fix_problem(out.back())) throw std::invalid_argument(*problem);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("fixes[" + std::to_string(i) + "]: " + e.what());
    }
  }
  return out;
}

nlohmann::json imu_batch_to_json(const std::vector<ImuSample>& samples) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& s : samples) list.push_back(imu_sample_to_json(s));
  return {{"samples", list}};
}

std::vector<ImuSample> imu_batch_from_json(const nlohmann::json& j) {
  std::vector<ImuSample> out;
  const auto& list = batch_list(j, "samples", "imu batch");
  for (std::size_t i = 0; i < list.size(); ++i) {
    try {
      out.push_back(imu_sample_from_json(list[i]));
      if (const auto problem = imu_sample_problem(out.back())) throw std::invalid_argument(*problem);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("samples[" + std::to_string(i) + "]: " + e.what());
    }
  }
  return out;
}

nlohmann::json to_json(const EnuBox& box) {
  const auto finite_or_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json min = nlohmann::json::array(), max = nlohmann::json::array();
  for (int k = 0; k < 3; ++k) {
    min.push_back(finite_or_null(box.min[k]));
    max.push_back(finite_or_null(box.max[k]));
  }
  return {{"min", min}, {"max", max}};
}

nlohmann::json to_json(const KeyframeView& k) {
  return {{"session_id", k.session_id}, {"id", k.id},         {"scan_seq", k.scan_seq},      {"stamp", k.stamp},
          {"pose", pose_to_json(k.pose)}, {"points", k.points}, {"bounds", to_json(k.bounds)}};
}

nlohmann::json to_json(const RegionPoints& p) {
  nlohmann::json points = nlohmann::json::array();
  const bool with_i = p.cloud.has_intensity();
  for (std::size_t i = 0; i < p.cloud.size(); ++i) {
    const auto& q = p.cloud.points[i];
    points.push_back({q.x(), q.y(), q.z(), with_i ? p.cloud.intensity[i] : 0.f});
  }
  return {{"frame", "map (ENU at the map origin), metres"},
          {"fields", {"x", "y", "z", "intensity"}},
          {"points", points},
          {"count", p.cloud.size()},
          {"keyframes", p.keyframes},
          {"points_read", p.points_read}};
}

nlohmann::json to_json(const Health& h) {
  return {{"status", h.status}, {"version", h.version}, {"uptime_s", h.uptime_s}, {"store", h.store}, {"scan_types", h.scan_types}};
}

nlohmann::json to_json(const MapOptimizationView& o) {
  return {{"id", o.id},
          {"session_id", o.session_id},
          {"session", o.session},
          {"state", o.state},
          {"sessions", o.sessions},
          {"free_keyframes", o.free_keyframes},
          {"fixed_keyframes", o.fixed_keyframes},
          {"edges", o.edges},
          {"iterations", o.iterations},
          {"links", o.links},
          {"ms", o.ms},
          {"max_shift_m", o.max_shift_m},
          {"requested_at", o.requested_at},
          {"finished_at", optional_json(o.finished_at)},
          {"error", o.error}};
}

nlohmann::json to_json(const LoopView& l) {
  const auto xyz = [](const Eigen::Vector3d& p) { return nlohmann::json{p.x(), p.y(), p.z()}; };
  return {{"session_id", l.session_id},
          {"from_session_id", optional_json(l.from_session_id)},
          {"from", l.from},
          {"to", l.to},
          {"from_scan", l.from_scan},
          {"to_scan", l.to_scan},
          {"from_position", xyz(l.from_position)},
          {"to_position", xyz(l.to_position)},
          {"fitness", l.fitness ? nlohmann::json(*l.fitness) : nlohmann::json()}};
}

nlohmann::json to_json(const AccuracyReport& r) {
  const auto xy = [](const std::vector<Eigen::Vector2d>& points) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& p : points) list.push_back({p.x(), p.y()});
    return list;
  };
  return {{"session_id", r.session_id},
          {"state", r.state},
          {"frames_compared", r.frames_compared},
          {"evaluation", nlohmann::json::parse(r.evaluation)},
          {"plots", r.plots},
          {"series", {{"distance_m", r.distance_m}, {"ate_m", r.ate_m}}},
          {"xy", {{"estimate", xy(r.estimate_xy)}, {"truth", xy(r.truth_xy)}}}};
}

}  // namespace artslam::api
