#pragma once
#include <cstdint>
#include <span>
#include <string_view>

namespace artslam::storage {

// A file is an artslam store when its PRAGMA application_id is this ("ASLM"): foreign SQLite files are
// told apart before anything is written to them.
inline constexpr std::uint32_t kApplicationId = 0x41534C4D;

// One step of the schema's history: the SQL that brings a file from version - 1 to `version`.
// Versions are PRAGMA user_version; 0 is a file with no schema yet.
struct Migration {
  int version = 0;
  std::string_view sql;
};

// This build's migrations, in order; the last one's version is the schema this code reads and writes.
std::span<const Migration> schema_migrations();
int current_schema_version();

}  // namespace artslam::storage
