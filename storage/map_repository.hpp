#pragma once
#include <optional>
#include <string>
#include <vector>

#include "storage/records.hpp"
#include "storage/sql.hpp"

// The maps table. Functions on one connection; the caller holds the lease and any transaction.

namespace artslam::storage {

MapId insert_map(SqlConnection& db, const std::string& name, const std::optional<GeoPoint>& origin);
std::optional<MapInfo> select_map(SqlConnection& db, MapId map);
std::optional<MapInfo> select_map(SqlConnection& db, const std::string& name);
std::vector<MapInfo> select_maps(SqlConnection& db);
// kNotFound naming the map id.
MapInfo require_map(SqlConnection& db, MapId map);
bool update_map_origin(SqlConnection& db, MapId map, const GeoPoint& origin);
void delete_map_row(SqlConnection& db, MapId map);

}  // namespace artslam::storage
