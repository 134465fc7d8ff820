#include "storage/backup.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace artslam::storage {

namespace {

void fsync_path(const std::filesystem::path& path, bool directory) {
  const int fd = ::open(path.empty() ? "." : path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

void backup_database(Database& source, const std::filesystem::path& target) {
  std::error_code ec;
  if (std::filesystem::exists(target, ec))
    throw StoreError("backup target '" + target.string() + "' exists; choose a new path", StoreErrc::kConflict);
  const std::filesystem::path temp = target.string() + ".partial-" + std::to_string(::getpid());
  std::filesystem::remove(temp, ec);
  sqlite3* dest = nullptr;
  auto fail = [&](const std::string& why) {
    sqlite3_close(dest);
    std::filesystem::remove(temp, ec);
    throw StoreError("backup of '" + source.path() + "' to '" + target.string() + "' failed: " + why);
  };
  if (sqlite3_open_v2(temp.c_str(), &dest, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK)
    fail(dest ? sqlite3_errmsg(dest) : "out of memory");
  sqlite3_backup* b = sqlite3_backup_init(dest, "main", source.handle(), "main");
  if (!b) fail(sqlite3_errmsg(dest));
  int rc;
  while ((rc = sqlite3_backup_step(b, -1)) == SQLITE_BUSY || rc == SQLITE_LOCKED) sqlite3_sleep(10);
  sqlite3_backup_finish(b);
  if (rc != SQLITE_DONE) fail(sqlite3_errstr(rc));
  if (sqlite3_close(dest) != SQLITE_OK) fail("closing the copy");
  dest = nullptr;
  fsync_path(temp, false);
  const bool linked = ::link(temp.c_str(), target.c_str()) == 0;
  const int link_errno = errno;
  std::filesystem::remove(temp, ec);
  if (!linked) {
    if (link_errno == EEXIST)
      throw StoreError("backup target '" + target.string() + "' appeared meanwhile; not overwritten",
                       StoreErrc::kConflict);
    throw StoreError("backup to '" + target.string() + "' failed: " + std::strerror(link_errno));
  }
  fsync_path(target.parent_path(), true);
}

std::string integrity_check(Database& db) {
  auto q = db.prepare("PRAGMA integrity_check");
  std::string out;
  while (q.step()) out += (out.empty() ? "" : "\n") + q.column_text(0);
  return out;
}

}  // namespace artslam::storage
