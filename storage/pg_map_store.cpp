#include "storage/pg_map_store.hpp"

#include <algorithm>

#include "storage/open_map_store.hpp"
#include "storage/pg_schema.hpp"

namespace artslam::storage {

PgMapStore::PgMapStore(const std::string& url, StoreOptions options)
    : SqlMapStore(options, open_postgres_store(url, options.create_if_missing),
                  [url]() -> std::unique_ptr<SqlConnection> { return std::make_unique<PgConnection>(url, true); },
                  redacted_location(url),
                  [url]() -> std::unique_ptr<SqlConnection> { return std::make_unique<PgConnection>(url); },
                  static_cast<std::size_t>(std::max(1, options.writers))) {}

void PgMapStore::reclaim_space() {
  auto w = pool().writer();
  // VACUUM cannot run inside a transaction block: one statement per table, outside any.
  for (const char* table : {"scans", "keyframe_data", "keyframes", "keyframe_bounds", "edges", "frame_poses",
                            "gps_fixes", "imu_samples", "ground_truth", "frontend_state", "sessions", "maps"})
    w->exec_script(std::string("VACUUM ") + table);  // our table names, not user text
}

std::string PgMapStore::integrity_check() const {
  struct Check {
    const char* finding;
    const char* sql;
  };
  static constexpr Check kChecks[] = {
      {"keyframes without their cloud",
       "SELECT count(*) FROM keyframes k WHERE NOT EXISTS (SELECT 1 FROM keyframe_data d WHERE d.kf = k.kf)"},
      {"keyframes without their index row",
       "SELECT count(*) FROM keyframes k WHERE NOT EXISTS (SELECT 1 FROM keyframe_bounds b WHERE b.kf = k.kf)"},
      {"index rows in another map than their keyframe's",
       "SELECT count(*) FROM keyframe_bounds b JOIN keyframes k ON k.kf = b.kf JOIN sessions s ON s.id = k.session_id "
       "WHERE s.map_id <> b.map_id"},
      {"index rows whose box is not their bounds",
       "SELECT count(*) FROM keyframe_bounds WHERE box IS NULL OR ST_XMin(box) > min_x OR ST_XMax(box) < max_x "
       "OR ST_YMin(box) > min_y OR ST_YMax(box) < max_y"},
      {"sessions counting fewer scans received than they hold",
       "SELECT count(*) FROM sessions s WHERE s.scans_received < (SELECT count(*) FROM scans c WHERE c.session_id = s.id)"},
  };
  auto r = pool().reader();
  ReadTransaction snapshot(r.db());
  std::string findings;
  for (const Check& c : kChecks) {
    auto q = r->cached(c.sql);
    const std::int64_t n = q->step() ? q->column_int(0) : 0;
    if (n > 0) findings += (findings.empty() ? "" : "; ") + std::to_string(n) + " " + c.finding;
  }
  return findings.empty() ? "ok" : findings;
}

}  // namespace artslam::storage
