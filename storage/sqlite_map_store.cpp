#include "storage/sqlite_map_store.hpp"

#include "storage/backup.hpp"
#include "storage/store_open.hpp"

namespace artslam::storage {

namespace {

ConnectionPool::Opener sqlite_reader(const std::filesystem::path& path, int timeout) {
  return [path, timeout]() -> std::unique_ptr<SqlConnection> {
    auto db = std::make_unique<Database>(path.string(), OpenMode::kExisting, timeout);
    db->exec_script("PRAGMA query_only = ON");
    return db;
  };
}

Database& sqlite(SqlConnection& c) { return static_cast<Database&>(c); }  // this store's pool holds only these

}  // namespace

SqliteMapStore::SqliteMapStore(const std::filesystem::path& path, StoreOptions options)
    : SqlMapStore(options, open_store(path, options.create_if_missing, options.busy_timeout_ms),
                  sqlite_reader(path, options.busy_timeout_ms), path.string()),
      path_(path) {}

void SqliteMapStore::backup(const std::filesystem::path& target) const {
  auto r = pool().reader();
  backup_database(sqlite(r.db()), target);
}

void SqliteMapStore::reclaim_space() {
  auto w = pool().writer();
  w->exec_script("PRAGMA incremental_vacuum");
}

std::string SqliteMapStore::integrity_check() const {
  auto r = pool().reader();
  return storage::integrity_check(sqlite(r.db()));
}

}  // namespace artslam::storage
