#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include "core/types/scan.hpp"
#include "storage/records.hpp"
#include "storage/sqlite.hpp"

// The scan inbox: raw uploads, encoded clouds (storage/cloud_codec.hpp). Functions on one connection.

namespace artslam::storage {

// Inserts the scan unless its seq is stored already; true if inserted (and scans_received counted).
bool insert_scan(Database& db, SessionId session, std::uint64_t seq, double stamp, std::size_t points,
                 const std::vector<std::uint8_t>& cloud_blob);
bool scan_exists(Database& db, SessionId session, std::uint64_t seq);
std::optional<Scan> select_scan(Database& db, SessionId session, std::uint64_t seq);
std::vector<std::uint64_t> select_missing_seqs(Database& db, SessionId session, std::optional<std::uint64_t> expected);
std::vector<Scan> select_pending_scans(Database& db, SessionId session, std::size_t limit);

}  // namespace artslam::storage
