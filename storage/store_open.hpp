#pragma once
#include <filesystem>
#include <memory>
#include <span>

#include "storage/schema.hpp"
#include "storage/sqlite.hpp"

namespace artslam::storage {

// Opens the store at `path` for writing, migrated to the newest of `migrations` (the code's schema).
//  - missing file: created when `create_if_missing` (else StoreError kNotFound). Creation is atomic: the
//    schema is built in a temporary file beside it, which is then linked into place, so `path` is either
//    absent or a complete store (two processes creating at once end with one store).
//  - existing file: checked read-only first (storage/store_file.hpp, then PRAGMA application_id and
//    user_version on a read-only connection); a foreign, damaged, truncated or newer file is refused with
//    StoreError kBadFile naming the file, and nothing is written to it.
//  - older schema: the forward migrations run, each in one transaction with its user_version bump.
std::unique_ptr<Database> open_store(const std::filesystem::path& path, bool create_if_missing = true,
                                     int busy_timeout_ms = 5000,
                                     std::span<const Migration> migrations = schema_migrations());

// The schema version of the store at `path`, checked as above without writing; throws like open_store.
int inspect_store(const std::filesystem::path& path, std::span<const Migration> migrations = schema_migrations());

// Runs the migrations `db` needs; returns the version it ends at.
int migrate(Database& db, std::span<const Migration> migrations);

}  // namespace artslam::storage
