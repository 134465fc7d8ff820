#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "storage/sql.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace artslam::storage {

// A prepared SQLite statement (storage/sql.hpp says how statements are used).
class Statement final : public SqlStatement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  ~Statement() override;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;

  using SqlStatement::bind;
  using SqlStatement::bind_blob;
  SqlStatement& bind(int index, std::int64_t value) override;
  SqlStatement& bind(int index, double value) override;
  SqlStatement& bind(int index, std::string_view text) override;
  SqlStatement& bind_blob(int index, const void* data, std::size_t bytes) override;
  SqlStatement& bind_null(int index) override;
  bool step() override;
  void run() override;
  void reset() override;
  std::int64_t column_int(int index) const override;
  double column_double(int index) const override;
  std::string column_text(int index) const override;
  std::span<const std::uint8_t> column_blob_view(int index) const override;
  bool column_is_null(int index) const override;

 private:
  [[noreturn]] void fail(const char* what) const;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  std::string sql_;
};

// How a connection opens its file.
enum class OpenMode {
  kCreate,    // read-write, the file created if missing; WAL, synchronous=FULL, foreign keys on
  kExisting,  // the same, but the file must exist
  kReadOnly,  // nothing written (used to look at a file before trusting it)
};

// One connection, opened with the project's durability settings: WAL journal, synchronous=FULL
// (an acknowledged commit survives power loss), foreign keys on, a busy timeout.
// A connection is used by one thread at a time (storage/connection_pool.hpp hands them out).
class Database final : public SqlConnection {
 public:
  explicit Database(const std::string& path, OpenMode mode = OpenMode::kCreate, int busy_timeout_ms = 5000);
  ~Database() override;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  Statement prepare(std::string_view sql) const { return Statement(db_, sql); }
  SqlDialect dialect() const override { return SqlDialect::kSqlite; }
  CachedStatement cached(std::string_view sql) override;
  void exec_script(std::string_view sql) override;
  int changes() const override;
  void begin(bool write) override;
  void commit() override;
  void rollback() noexcept override;
  // The first column of the first row of a fixed query (pragmas), as an integer.
  std::int64_t query_int(std::string_view sql);
  const std::string& path() const { return path_; }
  sqlite3* handle() const { return db_; }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
  std::unordered_map<std::string, std::unique_ptr<Statement>> cache_;
};

}  // namespace artslam::storage
