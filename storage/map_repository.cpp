#include "storage/map_repository.hpp"

#include <cmath>

#include "storage/unix_time.hpp"

namespace artslam::storage {

namespace {

constexpr std::string_view kSelect =
    "SELECT m.id, m.name, m.origin_latitude, m.origin_longitude, m.origin_altitude, m.created_at, "
    "(SELECT count(*) FROM sessions s WHERE s.map_id = m.id) FROM maps m ";

MapInfo read_map(SqlStatement& q) {
  MapInfo m;
  m.id = q.column_int(0);
  m.name = q.column_text(1);
  if (!q.column_is_null(2)) m.origin = GeoPoint{q.column_double(2), q.column_double(3), q.column_double(4)};
  m.created_at = q.column_double(5);
  m.sessions = static_cast<std::size_t>(q.column_int(6));
  return m;
}

void check_origin(const GeoPoint& o) {
  if (!std::isfinite(o.latitude) || !std::isfinite(o.longitude) || !std::isfinite(o.altitude) ||
      std::abs(o.latitude) > 90 || std::abs(o.longitude) > 180)
    throw StoreError("invalid map origin (latitude within ±90, longitude within ±180, all finite)", StoreErrc::kInvalid);
}

}  // namespace

MapId insert_map(SqlConnection& db, const std::string& name, const std::optional<GeoPoint>& origin) {
  if (name.empty()) throw StoreError("a map needs a name", StoreErrc::kInvalid);
  if (origin) check_origin(*origin);
  if (select_map(db, name)) throw StoreError("a map named '" + name + "' exists already", StoreErrc::kConflict);
  auto q = db.cached("INSERT INTO maps (name, origin_latitude, origin_longitude, origin_altitude, created_at) "
                     "VALUES (?, ?, ?, ?, ?) RETURNING id");
  q->bind(1, name);
  if (origin) q->bind(2, origin->latitude).bind(3, origin->longitude).bind(4, origin->altitude);
  q->bind(5, unix_now());
  if (!q->step()) throw StoreError("inserting map '" + name + "' returned no row");
  const MapId id = q->column_int(0);
  q->run();  // RETURNING rows are stepped to the end
  return id;
}

std::optional<MapInfo> select_map(SqlConnection& db, MapId map) {
  auto q = db.cached(std::string(kSelect) + "WHERE m.id = ?");
  q->bind(1, map);
  if (!q->step()) return std::nullopt;
  return read_map(*q);
}

std::optional<MapInfo> select_map(SqlConnection& db, const std::string& name) {
  auto q = db.cached(std::string(kSelect) + "WHERE m.name = ?");
  q->bind(1, name);
  if (!q->step()) return std::nullopt;
  return read_map(*q);
}

std::vector<MapInfo> select_maps(SqlConnection& db) {
  auto q = db.cached(std::string(kSelect) + "ORDER BY m.id");
  std::vector<MapInfo> out;
  while (q->step()) out.push_back(read_map(*q));
  return out;
}

MapInfo require_map(SqlConnection& db, MapId map) {
  auto m = select_map(db, map);
  if (!m) throw StoreError("no map with id " + std::to_string(map), StoreErrc::kNotFound);
  return *m;
}

bool update_map_origin(SqlConnection& db, MapId map, const GeoPoint& origin) {
  check_origin(origin);
  const MapInfo m = require_map(db, map);
  if (m.origin) {
    if (m.origin->latitude == origin.latitude && m.origin->longitude == origin.longitude &&
        m.origin->altitude == origin.altitude)
      return false;
    throw StoreError("map '" + m.name + "' has an origin already (moving it would move every stored pose)",
                     StoreErrc::kConflict);
  }
  auto q = db.cached("UPDATE maps SET origin_latitude = ?, origin_longitude = ?, origin_altitude = ? "
                     "WHERE id = ? AND origin_latitude IS NULL");
  q->bind(1, origin.latitude).bind(2, origin.longitude).bind(3, origin.altitude).bind(4, map);
  q->run();
  return db.changes() == 1;
}

void delete_map_row(SqlConnection& db, MapId map) {
  require_map(db, map);
  auto q = db.cached("DELETE FROM maps WHERE id = ?");
  q->bind(1, map);
  q->run();
}

}  // namespace artslam::storage
