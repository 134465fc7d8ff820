#pragma once
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "core/types/scan.hpp"
#include "storage/records.hpp"
#include "storage/sql.hpp"

// The scan inbox: raw uploads, encoded clouds (storage/cloud_codec.hpp). Functions on one connection.

namespace artslam::storage {

// Inserts the scan unless its seq is stored already; true if inserted (and scans_received counted).
bool insert_scan(SqlConnection& db, SessionId session, std::uint64_t seq, double stamp, std::size_t points,
                 const std::vector<std::uint8_t>& cloud_blob);
bool scan_exists(SqlConnection& db, SessionId session, std::uint64_t seq);
std::optional<Scan> select_scan(SqlConnection& db, SessionId session, std::uint64_t seq);
// The seqs not received below the end (expected, or the highest received + 1), as ranges: never one entry per
// seq (a session may expect 10⁸ scans and hold one). Ranges ending before `from` are skipped, the first is
// clipped to start there; at most `limit` of them.
MissingScans select_missing_seqs(SqlConnection& db, SessionId session, std::optional<std::uint64_t> expected,
                                 std::uint64_t from = 0, std::size_t limit = std::numeric_limits<std::size_t>::max());
std::vector<Scan> select_pending_scans(SqlConnection& db, SessionId session, std::size_t limit);

}  // namespace artslam::storage
