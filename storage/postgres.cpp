#include "storage/postgres.hpp"

#include <endian.h>
#include <libpq-fe.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <stdexcept>

#include "storage/open_map_store.hpp"

namespace artslam::storage {

namespace {

// Type OIDs of the built-in types read here (pg_type.h; fixed since PostgreSQL 7).
constexpr Oid kBool = 16, kBytea = 17, kName = 19, kInt8 = 20, kInt2 = 21, kInt4 = 23, kText = 25, kFloat4 = 700,
              kFloat8 = 701, kBpchar = 1042, kVarchar = 1043;

template <typename T>
T load(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

std::string exact_text(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  // The shortest text that reads back as the same double (the server's float8in is exact), whatever the locale.
  char text[64];
  const auto end = std::to_chars(text, text + sizeof text, v).ptr;
  return std::string(text, end);
}

StoreErrc code_of(const char* sqlstate) {
  const std::string s = sqlstate ? sqlstate : "";
  if (s == "23505") return StoreErrc::kConflict;  // unique_violation
  if (s == "23503") return StoreErrc::kNotFound;  // foreign_key_violation
  if (s == "23514" || s == "23502" || s.rfind("22", 0) == 0) return StoreErrc::kInvalid;  // check, not null, data
  if (s == "P0001") return StoreErrc::kConflict;  // RAISE EXCEPTION: the session state machine's trigger
  return StoreErrc::kSqlite;
}

std::string trimmed(const char* message) {
  std::string m = message ? message : "";
  while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
  return m;
}

}  // namespace

std::string postgres_placeholders(std::string_view sql, int& params) {
  std::string out;
  out.reserve(sql.size() + 16);
  params = 0;
  char quote = 0;
  for (std::size_t i = 0; i < sql.size(); ++i) {
    const char c = sql[i];
    if (quote) {
      out += c;
      if (c == quote) quote = 0;  // a doubled quote closes and reopens: the same text
      continue;
    }
    if (c == '\'' || c == '"') {
      quote = c;
      out += c;
      continue;
    }
    if (c != '?') {
      out += c;
      continue;
    }
    int n = 0;
    std::size_t j = i + 1;
    while (j < sql.size() && sql[j] >= '0' && sql[j] <= '9') n = 10 * n + (sql[j++] - '0');
    if (j == i + 1) n = params + 1;  // a bare `?` is one more than the highest so far, as in SQLite
    params = std::max(params, n);
    out += '$' + std::to_string(n);
    i = j - 1;
  }
  return out;
}

// --- Statement -------------------------------------------------------------------------------------

struct PgStream {
  std::deque<PGresult*> buffered;  // rows read off the wire early, when another statement needed it
};

PgStatement::PgStatement(PgConnection& connection, std::string name, std::string sql)
    : connection_(connection), name_(std::move(name)), sql_(std::move(sql)) {}

PgStatement::~PgStatement() {
  reset();
  PQclear(result_);
}

PgStatement::Param& PgStatement::param(int index) {
  if (index < 1) throw StoreError("parameter index " + std::to_string(index) + " of [" + sql_ + "]", StoreErrc::kInvalid);
  if (params_.size() < static_cast<std::size_t>(index)) params_.resize(static_cast<std::size_t>(index));
  return params_[static_cast<std::size_t>(index - 1)];
}

SqlStatement& PgStatement::bind(int index, std::int64_t value) {
  param(index) = Param{std::to_string(value), false, false};
  return *this;
}
SqlStatement& PgStatement::bind(int index, double value) {
  param(index) = Param{exact_text(value), false, false};
  return *this;
}
SqlStatement& PgStatement::bind(int index, std::string_view text) {
  if (text.find('\0') != std::string_view::npos)
    throw StoreError("a text value with a NUL character [" + sql_ + "]", StoreErrc::kInvalid);
  param(index) = Param{std::string(text), false, false};
  return *this;
}
SqlStatement& PgStatement::bind_blob(int index, const void* data, std::size_t bytes) {
  param(index) = Param{std::string(static_cast<const char*>(data), bytes), false, true};
  return *this;
}
SqlStatement& PgStatement::bind_null(int index) {
  param(index) = Param{};
  return *this;
}

void PgStatement::execute() {
  connection_.ensure_open();
  connection_.detach_active();
  if (prepared_generation_ != connection_.generation_) {
    int count = 0;
    const std::string text = postgres_placeholders(sql_, count);
    PGresult* r = PQprepare(connection_.conn_, name_.c_str(), text.c_str(), 0, nullptr);
    if (PQresultStatus(r) != PGRES_COMMAND_OK) connection_.fail(r, "prepare [" + sql_ + "]");
    PQclear(r);
    param_count_ = count;
    prepared_generation_ = connection_.generation_;
  }
  if (params_.size() > static_cast<std::size_t>(param_count_))
    throw StoreError("parameter " + std::to_string(params_.size()) + " bound; [" + sql_ + "] has " +
                         std::to_string(param_count_),
                     StoreErrc::kInvalid);
  params_.resize(static_cast<std::size_t>(param_count_));
  std::vector<const char*> values(params_.size());
  std::vector<int> lengths(params_.size()), formats(params_.size());
  for (std::size_t i = 0; i < params_.size(); ++i) {
    const Param& p = params_[i];
    values[i] = p.null ? nullptr : p.bytes.c_str();
    lengths[i] = static_cast<int>(p.bytes.size());
    formats[i] = p.binary ? 1 : 0;
  }
  if (!PQsendQueryPrepared(connection_.conn_, name_.c_str(), param_count_, values.data(), lengths.data(),
                           formats.data(), 1))
    connection_.fail(nullptr, "sending [" + sql_ + "]");
  PQsetSingleRowMode(connection_.conn_);  // rows stream one by one: a whole map's clouds are never one result
  executed_ = true;
  streaming_ = true;
  connection_.active_ = this;
}

PGresult* PgStatement::next_result() {
  if (streaming_) {
    PGresult* r = PQgetResult(connection_.conn_);
    if (!r) {
      streaming_ = false;
      connection_.active_ = nullptr;
    }
    return r;
  }
  if (!stream_ || stream_->buffered.empty()) return nullptr;
  PGresult* r = stream_->buffered.front();
  stream_->buffered.pop_front();
  return r;
}

void PgStatement::buffer_rest() {
  if (!stream_) stream_ = std::make_unique<PgStream>();
  while (PGresult* r = PQgetResult(connection_.conn_)) stream_->buffered.push_back(r);
  streaming_ = false;
}

bool PgStatement::step() {
  if (!executed_) execute();
  if (done_) return false;
  PQclear(result_);
  result_ = nullptr;
  PGresult* r = next_result();
  if (!r) {
    done_ = true;
    return false;
  }
  const ExecStatusType status = PQresultStatus(r);
  if (status == PGRES_SINGLE_TUPLE) {
    result_ = r;
    return true;
  }
  if (status == PGRES_TUPLES_OK || status == PGRES_COMMAND_OK) {
    const char* n = PQcmdTuples(r);
    connection_.changes_ = n && *n ? std::atoi(n) : 0;
    PQclear(r);
    while (PGresult* rest = next_result()) PQclear(rest);
    done_ = true;
    return false;
  }
  const StoreError error = connection_.error_of(r, "[" + sql_ + "]");
  PQclear(r);
  while (PGresult* rest = next_result()) PQclear(rest);
  done_ = true;
  throw error;
}

void PgStatement::run() {
  while (step()) {
  }
}

void PgStatement::reset() {
  PQclear(result_);
  result_ = nullptr;
  if (streaming_) {
    while (PGresult* r = PQgetResult(connection_.conn_)) PQclear(r);
    streaming_ = false;
    connection_.active_ = nullptr;
  }
  if (stream_) {
    for (PGresult* r : stream_->buffered) PQclear(r);
    stream_->buffered.clear();
  }
  executed_ = done_ = false;
  params_.clear();
}

const char* PgStatement::value(int index, unsigned& type, int& length) const {
  if (!result_ || index < 0 || index >= PQnfields(result_))
    throw StoreError("no column " + std::to_string(index) + " in a row of [" + sql_ + "]", StoreErrc::kInvalid);
  if (PQgetisnull(result_, 0, index)) return nullptr;
  type = PQftype(result_, index);
  length = PQgetlength(result_, 0, index);
  return PQgetvalue(result_, 0, index);
}

std::int64_t PgStatement::column_int(int index) const {
  unsigned type = 0;
  int length = 0;
  const char* v = value(index, type, length);
  if (!v) return 0;
  switch (type) {
    case kInt8: return static_cast<std::int64_t>(be64toh(load<std::uint64_t>(v)));
    case kInt4: return static_cast<std::int32_t>(be32toh(load<std::uint32_t>(v)));
    case kInt2: return static_cast<std::int16_t>(be16toh(load<std::uint16_t>(v)));
    case kBool: return v[0] != 0;
    case kFloat8:
    case kFloat4: return static_cast<std::int64_t>(column_double(index));
    default:
      throw StoreError("column " + std::to_string(index) + " of [" + sql_ + "] is not an integer (type " +
                       std::to_string(type) + ")");
  }
}

double PgStatement::column_double(int index) const {
  unsigned type = 0;
  int length = 0;
  const char* v = value(index, type, length);
  if (!v) return 0.0;
  switch (type) {
    case kFloat8: {
      const std::uint64_t bits = be64toh(load<std::uint64_t>(v));
      return load<double>(reinterpret_cast<const char*>(&bits));
    }
    case kFloat4: {
      const std::uint32_t bits = be32toh(load<std::uint32_t>(v));
      return load<float>(reinterpret_cast<const char*>(&bits));
    }
    case kInt8:
    case kInt4:
    case kInt2: return static_cast<double>(column_int(index));
    default:
      throw StoreError("column " + std::to_string(index) + " of [" + sql_ + "] is not a number (type " +
                       std::to_string(type) + ")");
  }
}

std::string PgStatement::column_text(int index) const {
  unsigned type = 0;
  int length = 0;
  const char* v = value(index, type, length);
  if (!v) return {};
  if (type != kText && type != kVarchar && type != kName && type != kBpchar && type != kBytea)
    throw StoreError("column " + std::to_string(index) + " of [" + sql_ + "] is not text (type " +
                     std::to_string(type) + ")");
  return std::string(v, static_cast<std::size_t>(length));
}

std::span<const std::uint8_t> PgStatement::column_blob_view(int index) const {
  unsigned type = 0;
  int length = 0;
  const char* v = value(index, type, length);
  if (!v) return {};
  if (type != kBytea && type != kText)
    throw StoreError("column " + std::to_string(index) + " of [" + sql_ + "] is not bytes (type " +
                     std::to_string(type) + ")");
  return {reinterpret_cast<const std::uint8_t*>(v), static_cast<std::size_t>(length)};
}

bool PgStatement::column_is_null(int index) const {
  if (!result_ || index < 0 || index >= PQnfields(result_))
    throw StoreError("no column " + std::to_string(index) + " in a row of [" + sql_ + "]", StoreErrc::kInvalid);
  return PQgetisnull(result_, 0, index) != 0;
}

// --- Connection ------------------------------------------------------------------------------------

PgConnection::PgConnection(const std::string& url, bool read_only)
    : url_(url), location_(redacted_location(url)), read_only_(read_only) {
  connect();
}

PgConnection::~PgConnection() {
  cache_.clear();
  PQfinish(conn_);
}

void PgConnection::connect() {
  PQfinish(conn_);
  conn_ = PQconnectdb(url_.c_str());
  if (!conn_ || PQstatus(conn_) != CONNECTION_OK) {
    const std::string message = conn_ ? trimmed(PQerrorMessage(conn_)) : "out of memory";
    PQfinish(conn_);
    conn_ = nullptr;
    throw StoreError("cannot connect to store '" + location_ + "': " + message);
  }
  PQsetNoticeProcessor(conn_, [](void*, const char*) {}, nullptr);  // "already exists, skipping" and the like
  ++generation_;  // statements prepare themselves again on this session
  exec_script(
      "SET synchronous_commit TO on; SET client_encoding TO 'UTF8'; SET application_name TO 'artslam'; "
      "SET client_min_messages TO warning");
  if (read_only_) exec_script("SET default_transaction_read_only TO on");
}

void PgConnection::ensure_open() {
  if (conn_ && PQstatus(conn_) == CONNECTION_OK) return;
  if (writing_ || reading_)
    throw StoreError("store '" + location_ + "': the connection was lost inside a transaction");
  active_ = nullptr;
  connect();
}

void PgConnection::detach_active() {
  if (!active_) return;
  active_->buffer_rest();
  active_ = nullptr;
}

CachedStatement PgConnection::cached(std::string_view sql) {
  auto it = cache_.find(std::string(sql));
  if (it == cache_.end())
    it = cache_
             .emplace(std::string(sql),
                      std::make_unique<PgStatement>(*this, "artslam_" + std::to_string(next_statement_++), std::string(sql)))
             .first;
  return CachedStatement(*it->second);
}

StoreError PgConnection::error_of(PGresult* result, std::string_view what) const {
  const std::string message = trimmed(result ? PQresultErrorMessage(result) : PQerrorMessage(conn_));
  const char* sqlstate = result ? PQresultErrorField(result, PG_DIAG_SQLSTATE) : nullptr;
  return StoreError("store '" + location_ + "': " + message + " " + std::string(what), code_of(sqlstate));
}

void PgConnection::fail(PGresult* result, std::string_view what) const {
  StoreError error = error_of(result, what);
  PQclear(result);
  throw error;
}

void PgConnection::exec_script(std::string_view sql) {
  ensure_open();
  detach_active();
  const std::string text(sql);
  PGresult* r = PQexec(conn_, text.c_str());
  const ExecStatusType status = PQresultStatus(r);
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) fail(r, "[" + text + "]");
  const char* n = PQcmdTuples(r);
  changes_ = n && *n ? std::atoi(n) : 0;
  PQclear(r);
}

void PgConnection::begin(bool write) {
  // A writer locks the rows it checks (the session's, FOR UPDATE) and commits what it checked: READ COMMITTED
  // with those locks is serial per session. A reader gets one snapshot for all its SELECTs.
  exec_script(write ? "BEGIN ISOLATION LEVEL READ COMMITTED" : "BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY");
  writing_ = write;
  reading_ = !write;
}

void PgConnection::commit() {
  writing_ = reading_ = false;
  exec_script("COMMIT");
}

void PgConnection::rollback() noexcept {
  writing_ = reading_ = false;
  try {
    if (conn_ && PQstatus(conn_) == CONNECTION_OK) exec_script("ROLLBACK");
  } catch (...) {
    // Ending a transaction that failed: the server has rolled it back already, or the session is gone.
  }
}

}  // namespace artslam::storage
