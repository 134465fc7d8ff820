#pragma once
#include <string>

#include "storage/sql_map_store.hpp"

namespace artslam::storage {

// The map store on a PostgreSQL 15 server with PostGIS, shared by several processes (docs/deployment.md): the
// same tables as SQLite's (storage/pg_schema.cpp), keyframe bounds under a GiST index, the session state
// machine in a trigger. Acknowledged means committed with synchronous_commit on. Writers lock the session
// row they write (FOR UPDATE), so processes writing one session take turns; readers use snapshots
// (REPEATABLE READ) and never wait.
class PgMapStore final : public SqlMapStore {
 public:
  // `url`: postgresql://[user[:password]@][host][:port]/database[?param=value…] (libpq's URI).
  explicit PgMapStore(const std::string& url, StoreOptions options = {});

  // VACUUM of the store's tables: dead rows' space is reused; the files shrink only with VACUUM FULL, which
  // locks the tables (an operator's choice, docs/deployment.md).
  void reclaim_space() override;
  // The store's own invariants (every keyframe has its data and index row, index rows sit in their keyframe's
  // map, edges join stored keyframes): "ok", or the findings. The server's checksums and amcheck are the
  // operator's tools for the files themselves.
  std::string integrity_check() const override;
};

}  // namespace artslam::storage
