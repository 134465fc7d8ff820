#pragma once
#include <filesystem>

#include "storage/sql_map_store.hpp"

namespace artslam::storage {

// The map store in one SQLite file (the embedded default): an R*Tree of keyframe bounds for region queries,
// the session state machine in triggers, the schema version in PRAGMA user_version (storage/schema.cpp).
// Readers see the last committed state through WAL; the one writer's transactions are BEGIN IMMEDIATE, so
// other processes on the same file wait up to the busy timeout. Commits use synchronous=FULL.
class SqliteMapStore final : public SqlMapStore {
 public:
  explicit SqliteMapStore(const std::filesystem::path& path, StoreOptions options = {});

  const std::filesystem::path& path() const { return path_; }
  void reclaim_space() override;
  std::string integrity_check() const override;

  // A consistent copy of the whole store at `target` while it stays in use (SQLite's online backup API),
  // written to a temporary file beside it and renamed into place. kConflict if `target` exists.
  void backup(const std::filesystem::path& target) const;

 private:
  std::filesystem::path path_;
};

}  // namespace artslam::storage
