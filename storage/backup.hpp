#pragma once
#include <filesystem>
#include <string>

#include "storage/sqlite.hpp"

namespace artslam::storage {

// A consistent copy of `source` at `target` while the store stays in use (SQLite's online backup API, all
// pages in one step, so one read snapshot: writers go on meanwhile). Written to a temporary file beside
// `target`, synced, then linked into place: `target` is either absent or a complete store.
// StoreError kConflict if `target` exists.
void backup_database(Database& source, const std::filesystem::path& target);

// PRAGMA integrity_check: "ok", or SQLite's findings joined by newlines.
std::string integrity_check(Database& db);

}  // namespace artslam::storage
