#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "storage/sql.hpp"

struct pg_conn;
struct pg_result;

namespace artslam::storage {

class PgConnection;
struct PgStream;

// A server-side prepared statement (libpq). Values go to the server as text (numbers as the shortest text that
// reads back the same double) or, for blobs, as binary; the server infers each parameter's type from where it
// is used. Results come back in binary and are read by their column types (integers, floats, text, bytea).
class PgStatement final : public SqlStatement {
 public:
  PgStatement(PgConnection& connection, std::string name, std::string sql);
  ~PgStatement() override;
  PgStatement(const PgStatement&) = delete;
  PgStatement& operator=(const PgStatement&) = delete;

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
  struct Param {
    std::string bytes;
    bool null = true;
    bool binary = false;
  };
  friend class PgConnection;
  Param& param(int index);
  void execute();
  pg_result* next_result();
  // Reads the rest of this statement's rows off the wire, so another statement can run on the connection
  // while this one is still being stepped (a SELECT stepped once, then another query).
  void buffer_rest();
  const char* value(int index, unsigned& type, int& length) const;

  PgConnection& connection_;
  std::string name_, sql_;
  std::vector<Param> params_;
  pg_result* result_ = nullptr;  // the current row (single-row mode)
  std::unique_ptr<PgStream> stream_;
  std::uint64_t prepared_generation_ = 0;  // the connection's generation it was prepared on (0: not yet)
  int param_count_ = 0;
  bool executed_ = false, streaming_ = false, done_ = false;
};

// One libpq connection, opened from a PostgreSQL URL (postgresql://user:password@host:port/db?options) with the
// project's settings: synchronous_commit on (an acknowledged commit is on the server's disk), UTF-8, the
// application name `artslam`. `read_only` connections refuse writes (default_transaction_read_only).
// A connection the server dropped is reset before its next statement (the statements are prepared again).
class PgConnection final : public SqlConnection {
 public:
  PgConnection(const std::string& url, bool read_only = false);
  ~PgConnection() override;
  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;

  SqlDialect dialect() const override { return SqlDialect::kPostgres; }
  CachedStatement cached(std::string_view sql) override;
  void exec_script(std::string_view sql) override;
  int changes() const override { return changes_; }
  void begin(bool write) override;
  void commit() override;
  void rollback() noexcept override;

  // Where this connection goes, without its password (for messages).
  const std::string& location() const { return location_; }

  // The StoreError for a failed result (the SQLSTATE chooses the StoreErrc); fail() also clears it and throws.
  StoreError error_of(pg_result* result, std::string_view what) const;
  [[noreturn]] void fail(pg_result* result, std::string_view what) const;

 private:
  friend class PgStatement;
  void connect();
  void ensure_open();
  void detach_active();
  pg_conn* conn_ = nullptr;
  std::string url_, location_;
  bool read_only_ = false, reading_ = false;
  int changes_ = 0;
  std::uint64_t next_statement_ = 0, generation_ = 0;
  PgStatement* active_ = nullptr;  // the statement whose rows are on the wire
  std::unordered_map<std::string, std::unique_ptr<PgStatement>> cache_;
};

// `?` and `?N` placeholders as PostgreSQL's `$N` (outside quoted text); `params` is the highest number.
std::string postgres_placeholders(std::string_view sql, int& params);

}  // namespace artslam::storage
