#pragma once
#include <memory>
#include <span>
#include <string>

#include "storage/postgres.hpp"
#include "storage/schema.hpp"

namespace artslam::storage {

// The PostgreSQL schema's migrations (pg_schema.cpp): the same tables as SQLite's, with PostgreSQL's types,
// the keyframe bounds as PostGIS geometry under a GiST index, and the session state machine in a trigger.
// Versions count on their own (PostgreSQL stores began at the SQLite schema's version 3) and are kept in
// the table artslam_store.
std::span<const Migration> postgres_migrations();

// Connects to the store at `url` as its writer and brings its schema to this build's version. The migrations
// run in one transaction under an advisory lock, so processes starting at once migrate once and the others
// wait for it. A database with no store yet gets one when `create_if_missing` (else StoreError kNotFound); a
// store newer than this build is refused (kBadFile). PostGIS is created if missing (that needs a role allowed
// to create it: docs/deployment.md).
std::unique_ptr<PgConnection> open_postgres_store(const std::string& url, bool create_if_missing = true);

}  // namespace artslam::storage
