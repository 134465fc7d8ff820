#include "storage/scan_inbox.hpp"

#include <algorithm>
#include <limits>

#include "storage/cloud_codec.hpp"
#include "storage/unix_time.hpp"

namespace artslam::storage {

namespace {

Scan read_scan(SqlStatement& q, SessionId session) {
  Scan scan;
  scan.seq = static_cast<std::uint64_t>(q.column_int(0));
  scan.stamp = q.column_double(1);
  const std::string what = "scan " + std::to_string(scan.seq) + " of session " + std::to_string(session);
  scan.cloud = std::make_shared<const PointCloud>(decode_cloud(q.column_blob_view(2), what.c_str()));
  return scan;
}

}  // namespace

bool insert_scan(SqlConnection& db, SessionId session, std::uint64_t seq, double stamp, std::size_t points,
                 const std::vector<std::uint8_t>& cloud_blob) {
  auto q = db.cached(
      "INSERT INTO scans (session_id, seq, stamp, points, cloud, received_at) VALUES (?, ?, ?, ?, ?, ?) "
      "ON CONFLICT (session_id, seq) DO NOTHING");
  q->bind(1, session).bind(2, static_cast<std::int64_t>(seq)).bind(3, stamp);
  q->bind(4, static_cast<std::int64_t>(points)).bind_blob(5, cloud_blob).bind(6, unix_now());
  q->run();
  if (db.changes() == 0) return false;
  auto count = db.cached("UPDATE sessions SET scans_received = scans_received + 1, updated_at = ? WHERE id = ?");
  count->bind(1, unix_now()).bind(2, session);
  count->run();
  return true;
}

bool scan_exists(SqlConnection& db, SessionId session, std::uint64_t seq) {
  auto q = db.cached("SELECT 1 FROM scans WHERE session_id = ? AND seq = ?");
  q->bind(1, session).bind(2, static_cast<std::int64_t>(seq));
  return q->step();
}

std::optional<Scan> select_scan(SqlConnection& db, SessionId session, std::uint64_t seq) {
  auto q = db.cached("SELECT seq, stamp, cloud FROM scans WHERE session_id = ? AND seq = ?");
  q->bind(1, session).bind(2, static_cast<std::int64_t>(seq));
  if (!q->step()) return std::nullopt;
  return read_scan(*q, session);
}

MissingScans select_missing_seqs(SqlConnection& db, SessionId session, std::optional<std::uint64_t> expected,
                                 std::uint64_t from, std::size_t limit) {
  // A scan counts as received while in the inbox or once it has a pose (the inbox empties when done).
  const char* received_sql =
      "SELECT seq FROM scans WHERE session_id = ?1 UNION SELECT seq FROM frame_poses WHERE session_id = ?1";
  auto highest = db.cached(std::string("SELECT MAX(seq), COUNT(*) FROM (") + received_sql + ") AS received");
  highest->bind(1, session);
  highest->step();
  const bool any = highest->column_int(1) > 0;
  const std::uint64_t end =
      expected ? *expected : (any ? static_cast<std::uint64_t>(highest->column_int(0)) + 1 : 0);
  auto below = db.cached(std::string("SELECT COUNT(*) FROM (") + received_sql + ") AS received WHERE seq < ?2");
  below->bind(1, session).bind(2, static_cast<std::int64_t>(std::min<std::uint64_t>(end, std::numeric_limits<std::int64_t>::max())));
  below->step();
  MissingScans out;
  if (any) out.highest_received = static_cast<std::uint64_t>(highest->column_int(0));
  out.count = end - static_cast<std::uint64_t>(below->column_int(0));

  auto q = db.cached(std::string("SELECT seq FROM (") + received_sql + ") AS received WHERE seq >= ?2 ORDER BY seq");
  q->bind(1, session).bind(2, static_cast<std::int64_t>(std::min<std::uint64_t>(from, std::numeric_limits<std::int64_t>::max())));
  std::uint64_t next = from;
  const auto gap = [&](std::uint64_t until) {  // [next, until) is missing
    if (next >= until) return true;
    if (out.ranges.size() == limit) {
      out.more = true;
      return false;
    }
    out.ranges.push_back({next, until - 1});
    return true;
  };
  while (next < end && q->step()) {
    const auto seq = static_cast<std::uint64_t>(q->column_int(0));
    if (!gap(std::min(seq, end))) return out;
    next = seq + 1;
  }
  gap(end);
  return out;
}

std::vector<Scan> select_pending_scans(SqlConnection& db, SessionId session, std::size_t limit) {
  auto q = db.cached(
      "SELECT s.seq, s.stamp, s.cloud FROM scans s WHERE s.session_id = ?1 AND NOT EXISTS "
      "(SELECT 1 FROM frame_poses f WHERE f.session_id = ?1 AND f.seq = s.seq) ORDER BY s.seq LIMIT ?2");
  q->bind(1, session).bind(2, static_cast<std::int64_t>(std::min<std::size_t>(limit, std::numeric_limits<std::int64_t>::max())));
  std::vector<Scan> out;
  while (q->step()) out.push_back(read_scan(*q, session));
  return out;
}

}  // namespace artslam::storage
