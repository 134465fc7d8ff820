#include "storage/scan_inbox.hpp"

#include <limits>

#include "storage/cloud_codec.hpp"
#include "storage/unix_time.hpp"

namespace artslam::storage {

namespace {

Scan read_scan(Statement& q, SessionId session) {
  Scan scan;
  scan.seq = static_cast<std::uint64_t>(q.column_int(0));
  scan.stamp = q.column_double(1);
  const std::string what = "scan " + std::to_string(scan.seq) + " of session " + std::to_string(session);
  scan.cloud = std::make_shared<const PointCloud>(decode_cloud(q.column_blob_view(2), what.c_str()));
  return scan;
}

}  // namespace

bool insert_scan(Database& db, SessionId session, std::uint64_t seq, double stamp, std::size_t points,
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

bool scan_exists(Database& db, SessionId session, std::uint64_t seq) {
  auto q = db.cached("SELECT 1 FROM scans WHERE session_id = ? AND seq = ?");
  q->bind(1, session).bind(2, static_cast<std::int64_t>(seq));
  return q->step();
}

std::optional<Scan> select_scan(Database& db, SessionId session, std::uint64_t seq) {
  auto q = db.cached("SELECT seq, stamp, cloud FROM scans WHERE session_id = ? AND seq = ?");
  q->bind(1, session).bind(2, static_cast<std::int64_t>(seq));
  if (!q->step()) return std::nullopt;
  return read_scan(*q, session);
}

std::vector<std::uint64_t> select_missing_seqs(Database& db, SessionId session, std::optional<std::uint64_t> expected) {
  // A scan counts as received while in the inbox or once it has a pose (the inbox empties when done).
  auto q = db.cached(
      "SELECT seq FROM scans WHERE session_id = ?1 UNION SELECT seq FROM frame_poses WHERE session_id = ?1 "
      "ORDER BY seq");
  q->bind(1, session);
  std::vector<std::uint64_t> missing;
  std::uint64_t next = 0;
  const std::uint64_t end = expected.value_or(std::numeric_limits<std::uint64_t>::max());
  while (q->step()) {
    const auto seq = static_cast<std::uint64_t>(q->column_int(0));
    for (; next < seq && next < end; ++next) missing.push_back(next);
    next = seq + 1;
  }
  if (expected)
    for (; next < *expected; ++next) missing.push_back(next);
  return missing;
}

std::vector<Scan> select_pending_scans(Database& db, SessionId session, std::size_t limit) {
  auto q = db.cached(
      "SELECT s.seq, s.stamp, s.cloud FROM scans s WHERE s.session_id = ?1 AND NOT EXISTS "
      "(SELECT 1 FROM frame_poses f WHERE f.session_id = ?1 AND f.seq = s.seq) ORDER BY s.seq LIMIT ?2");
  q->bind(1, session).bind(2, static_cast<std::int64_t>(std::min<std::size_t>(limit, std::numeric_limits<std::int64_t>::max())));
  std::vector<Scan> out;
  while (q->step()) out.push_back(read_scan(*q, session));
  return out;
}

}  // namespace artslam::storage
