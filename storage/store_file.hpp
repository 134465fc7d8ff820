#pragma once
#include <cstdint>
#include <filesystem>

namespace artslam::storage {

// What the first 100 bytes of an SQLite file say (https://sqlite.org/fileformat.html §1.3).
struct SqliteHeader {
  std::uint32_t page_size = 0;
  std::uint32_t pages = 0;  // the in-header database size; 0 when the header does not vouch for it
  std::uint32_t application_id = 0;
  std::uint32_t user_version = 0;  // may lag the WAL; the authoritative value is PRAGMA user_version
  bool wal = false;                // file format version bytes say WAL
};

// Looks at an existing file before SQLite is allowed near it, reading only: an empty file, a file too
// short for the header, one without the SQLite magic, or one shorter than its header says (truncated,
// when no WAL file is beside it to hold the missing pages) is refused with StoreError(kBadFile) naming
// the file and what is wrong. Nothing is written.
SqliteHeader check_sqlite_file(const std::filesystem::path& path);

}  // namespace artslam::storage
