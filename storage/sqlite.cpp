#include "storage/sqlite.hpp"

#include <sqlite3.h>

#include <utility>

namespace artslam::storage {

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db), sql_(sql) {
  if (sqlite3_prepare_v2(db_, sql_.c_str(), static_cast<int>(sql_.size()), &stmt_, nullptr) != SQLITE_OK)
    fail("prepare");
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), stmt_(std::exchange(other.stmt_, nullptr)), sql_(std::move(other.sql_)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    db_ = other.db_;
    stmt_ = std::exchange(other.stmt_, nullptr);
    sql_ = std::move(other.sql_);
  }
  return *this;
}

void Statement::fail(const char* what) const {
  throw StoreError(std::string("sqlite ") + what + " failed: " + sqlite3_errmsg(db_) + " [" + sql_ + "]");
}

SqlStatement& Statement::bind(int index, std::int64_t value) {
  if (sqlite3_bind_int64(stmt_, index, value) != SQLITE_OK) fail("bind");
  return *this;
}
SqlStatement& Statement::bind(int index, double value) {
  if (sqlite3_bind_double(stmt_, index, value) != SQLITE_OK) fail("bind");
  return *this;
}
SqlStatement& Statement::bind(int index, std::string_view text) {
  if (sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT) != SQLITE_OK)
    fail("bind");
  return *this;
}
SqlStatement& Statement::bind_blob(int index, const void* data, std::size_t bytes) {
  // A null pointer would bind NULL; an empty blob is a blob of zero bytes.
  const int rc = bytes == 0 ? sqlite3_bind_zeroblob(stmt_, index, 0)
                            : sqlite3_bind_blob64(stmt_, index, data, bytes, SQLITE_TRANSIENT);
  if (rc != SQLITE_OK) fail("bind");
  return *this;
}
SqlStatement& Statement::bind_null(int index) {
  if (sqlite3_bind_null(stmt_, index) != SQLITE_OK) fail("bind");
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail("step");
}

void Statement::run() {
  while (step()) {
  }
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::int64_t Statement::column_int(int index) const { return sqlite3_column_int64(stmt_, index); }
double Statement::column_double(int index) const { return sqlite3_column_double(stmt_, index); }
std::string Statement::column_text(int index) const {
  const auto* text = sqlite3_column_text(stmt_, index);
  return text ? std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(sqlite3_column_bytes(stmt_, index)))
              : std::string();
}
std::span<const std::uint8_t> Statement::column_blob_view(int index) const {
  const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, index));
  const auto bytes = static_cast<std::size_t>(sqlite3_column_bytes(stmt_, index));
  return data ? std::span<const std::uint8_t>(data, bytes) : std::span<const std::uint8_t>();
}
bool Statement::column_is_null(int index) const { return sqlite3_column_type(stmt_, index) == SQLITE_NULL; }

Database::Database(const std::string& path, OpenMode mode, int busy_timeout_ms) : path_(path) {
  int flags = SQLITE_OPEN_FULLMUTEX;
  if (mode == OpenMode::kReadOnly) flags |= SQLITE_OPEN_READONLY;
  else flags |= SQLITE_OPEN_READWRITE;
  if (mode == OpenMode::kCreate) flags |= SQLITE_OPEN_CREATE;
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw StoreError("cannot open store '" + path + "': " + message);
  }
  sqlite3_busy_timeout(db_, busy_timeout_ms);
  sqlite3_extended_result_codes(db_, 1);
  if (mode != OpenMode::kReadOnly)
    exec_script("PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON;");
}

Database::~Database() {
  cache_.clear();  // statements first: close_v2 would otherwise defer the close
  sqlite3_close_v2(db_);
}

CachedStatement Database::cached(std::string_view sql) {
  auto it = cache_.find(std::string(sql));
  if (it == cache_.end()) it = cache_.emplace(std::string(sql), std::make_unique<Statement>(db_, sql)).first;
  return CachedStatement(*it->second);
}

void Database::exec_script(std::string_view sql) {
  char* error = nullptr;
  const std::string text(sql);
  if (sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : sqlite3_errmsg(db_);
    sqlite3_free(error);
    throw StoreError("store '" + path_ + "': " + message);
  }
}

std::int64_t Database::query_int(std::string_view sql) {
  Statement s(db_, sql);
  return s.step() ? s.column_int(0) : 0;
}

int Database::changes() const { return sqlite3_changes(db_); }

void Database::begin(bool write) {
  exec_script(write ? "BEGIN IMMEDIATE" : "BEGIN DEFERRED");
  writing_ = write;
}

void Database::commit() {
  exec_script("COMMIT");
  writing_ = false;
}

void Database::rollback() noexcept {
  writing_ = false;
  try {
    exec_script("ROLLBACK");
  } catch (...) {
    // No transaction left to end (SQLite rolled back on an error itself), or the connection ends it on close.
  }
}

}  // namespace artslam::storage
