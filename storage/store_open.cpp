#include "storage/store_open.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "storage/store_file.hpp"

namespace artslam::storage {

namespace {

int newest(std::span<const Migration> migrations) { return migrations.empty() ? 0 : migrations.back().version; }

[[noreturn]] void refuse(const std::filesystem::path& path, const std::string& why) {
  throw StoreError("'" + path.string() + "' is not a usable store: " + why, StoreErrc::kBadFile);
}

std::string hex(std::uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08X", v);
  return text;
}

// Makes a rename or link durable: the directory entry is on disk once this returns.
void sync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

void remove_with_sidecars(const std::filesystem::path& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(path.string() + suffix, ec);
}

void create_store(const std::filesystem::path& path, int busy_timeout_ms, std::span<const Migration> migrations) {
  const std::filesystem::path temp = path.string() + ".creating-" + std::to_string(::getpid());
  remove_with_sidecars(temp);
  try {
    Database db(temp.string(), OpenMode::kCreate, busy_timeout_ms);
    // While the file is empty (VACUUM makes it take; on a full store it would rewrite everything): freed
    // pages can be given back to the file system (MapStore::reclaim_space).
    db.exec_script("PRAGMA auto_vacuum = INCREMENTAL; VACUUM;");
    db.exec_script("PRAGMA application_id = " + std::to_string(kApplicationId));  // a constant of ours
    migrate(db, migrations);
    db.exec_script("PRAGMA wal_checkpoint(TRUNCATE)");  // everything in the main file before it is linked
  } catch (...) {
    remove_with_sidecars(temp);
    throw;
  }
  // link() fails if `path` appeared meanwhile (another creator): theirs stands, ours goes.
  const bool linked = ::link(temp.c_str(), path.c_str()) == 0;
  const int link_errno = errno;
  remove_with_sidecars(temp);
  if (!linked && link_errno != EEXIST)
    throw StoreError("cannot create store '" + path.string() + "': " + std::strerror(link_errno));
  sync_directory(path.parent_path());
}

}  // namespace

int migrate(Database& db, std::span<const Migration> migrations) {
  int version = static_cast<int>(db.query_int("PRAGMA user_version"));
  for (const Migration& m : migrations) {
    if (m.version <= version) continue;
    Transaction tx(db);
    // Another process may have migrated between our read and our lock.
    version = static_cast<int>(db.query_int("PRAGMA user_version"));
    if (m.version <= version) continue;
    if (m.version != version + 1)
      throw StoreError("store '" + db.path() + "': no migration from schema version " + std::to_string(version),
                       StoreErrc::kBadFile);
    try {
      db.exec_script(m.sql);
    } catch (const StoreError& e) {
      throw StoreError("store '" + db.path() + "': migration to schema version " + std::to_string(m.version) +
                       " failed: " + e.what());
    }
    db.exec_script("PRAGMA user_version = " + std::to_string(m.version));  // an integer of ours, not user text
    tx.commit();
    version = m.version;
  }
  return version;
}

int inspect_store(const std::filesystem::path& path, std::span<const Migration> migrations) {
  check_sqlite_file(path);
  std::uint32_t application_id = 0;
  int version = 0;
  std::string tables;
  try {
    Database db(path.string(), OpenMode::kReadOnly);
    application_id = static_cast<std::uint32_t>(db.query_int("PRAGMA application_id"));
    version = static_cast<int>(db.query_int("PRAGMA user_version"));
    if (application_id != kApplicationId) {
      auto q = db.prepare("SELECT name FROM sqlite_schema WHERE type = 'table' ORDER BY name LIMIT 6");
      while (q.step()) tables += (tables.empty() ? "" : ", ") + q.column_text(0);
    }
  } catch (const StoreError& e) {
    refuse(path, std::string("SQLite cannot read it (") + e.what() + ")");
  }
  if (application_id != kApplicationId)
    refuse(path, "an SQLite database of another application (application_id " + hex(application_id) +
                     ", not artslam's " + hex(kApplicationId) + "; tables: " + (tables.empty() ? "none" : tables) +
                     ")");
  if (version > newest(migrations))
    refuse(path, "its schema version " + std::to_string(version) + " is newer than this build's (" +
                     std::to_string(newest(migrations)) + "); open it with a newer artslam");
  return version;
}

std::unique_ptr<Database> open_store(const std::filesystem::path& path, bool create_if_missing,
                                     int busy_timeout_ms, std::span<const Migration> migrations) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    if (!create_if_missing) throw StoreError("no store at '" + path.string() + "'", StoreErrc::kNotFound);
    create_store(path, busy_timeout_ms, migrations);
  }
  inspect_store(path, migrations);
  auto db = std::make_unique<Database>(path.string(), OpenMode::kExisting, busy_timeout_ms);
  migrate(*db, migrations);
  return db;
}

}  // namespace artslam::storage
