#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>

#include "core/temp_dir.hpp"
#include "storage/pg_map_store.hpp"
#include "storage/sqlite_map_store.hpp"
#include "storage/open_map_store.hpp"
#include "storage/schema.hpp"
#include "storage/store_open.hpp"
#include "store_helpers.hpp"

using artslam::storage::current_schema_version;
using artslam::storage::Database;
using artslam::storage::kApplicationId;
using artslam::storage::MapStore;
using artslam::storage::SqliteMapStore;
using artslam::storage::Migration;
using artslam::storage::open_store;
using artslam::storage::OpenMode;
using artslam::storage::StoreErrc;
using artslam::storage::StoreOptions;
using artslam::test::failure_of;
using artslam::test::file_bytes;
using artslam::test::TempDir;
using artslam::test::write_bytes;

namespace {

// Runs SQL on a file with plain SQLite, as another application would.
void raw_sql(const std::filesystem::path& path, const char* sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  ASSERT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, &error), SQLITE_OK) << (error ? error : "");
  sqlite3_close(db);
}

// Opening `path` as a store fails with kBadFile, names the file and says `why`, and leaves its bytes alone.
void expect_refused_untouched(const std::filesystem::path& path, const std::string& why) {
  const auto before = file_bytes(path);
  const auto f = failure_of([&] { SqliteMapStore store(path); });
  EXPECT_TRUE(f.thrown);
  EXPECT_EQ(f.code, StoreErrc::kBadFile) << f.message;
  EXPECT_NE(f.message.find(path.string()), std::string::npos) << f.message;
  EXPECT_NE(f.message.find(why), std::string::npos) << f.message;
  EXPECT_EQ(file_bytes(path), before) << "the refused file was written to";
}

void make_store_with_data(const std::filesystem::path& path) {
  SqliteMapStore store(path);
  const auto map = store.create_map("m");
  const auto session = store.create_session(map.id, artslam::test::session_named("s"));
  for (std::uint64_t i = 0; i < 20; ++i)
    store.put_scan(session.id, artslam::Scan{i, 0.1 * static_cast<double>(i), artslam::test::random_cloud(2000, i)});
}

}  // namespace

TEST(StoreOpen, CreatesANewStoreInOneStep) {
  TempDir dir;
  const auto path = dir / "new.db";
  { SqliteMapStore store(path); }
  ASSERT_TRUE(std::filesystem::exists(path));
  Database db(path.string(), OpenMode::kReadOnly);
  EXPECT_EQ(static_cast<std::uint32_t>(db.query_int("PRAGMA application_id")), kApplicationId);
  EXPECT_EQ(db.query_int("PRAGMA user_version"), current_schema_version());
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().filename().string().find(".creating"), std::string::npos) << "left over: " << entry.path();
}

TEST(StoreOpen, ReopensAndKeepsData) {
  TempDir dir;
  make_store_with_data(dir / "a.db");
  SqliteMapStore store(dir / "a.db");
  ASSERT_TRUE(store.find_map("m"));
  EXPECT_EQ(store.find_session(store.find_map("m")->id, "s")->scans_received, 20u);
}

TEST(StoreOpen, MissingFileWithoutCreateIsNotFound) {
  TempDir dir;
  StoreOptions options;
  options.create_if_missing = false;
  const auto f = failure_of([&] { SqliteMapStore store(dir / "missing.db", options); });
  EXPECT_EQ(f.code, StoreErrc::kNotFound);
  EXPECT_FALSE(std::filesystem::exists(dir / "missing.db"));
}

TEST(StoreOpen, RefusesATextFileAndLeavesItAlone) {
  TempDir dir;
  const auto path = dir / "notes.db";
  artslam::test::write_text(path, std::string(5000, 'x') + "\nnot a database\n");
  expect_refused_untouched(path, "not an SQLite database");
  EXPECT_FALSE(std::filesystem::exists(path.string() + "-wal"));
}

TEST(StoreOpen, RefusesEmptyAndShortFiles) {
  TempDir dir;
  write_bytes(dir / "empty.db", {});
  expect_refused_untouched(dir / "empty.db", "empty");
  write_bytes(dir / "short.db", std::vector<char>(40, 'S'));
  expect_refused_untouched(dir / "short.db", "too short");
}

TEST(StoreOpen, RefusesATruncatedStoreAndLeavesItAlone) {
  TempDir dir;
  const auto path = dir / "cut.db";
  make_store_with_data(path);
  ASSERT_FALSE(std::filesystem::exists(path.string() + "-wal")) << "closing checkpoints and removes the WAL";
  auto bytes = file_bytes(path);
  ASSERT_GT(bytes.size(), 16u * 4096u);
  // Cut at a page boundary: the header's page count gives it away.
  write_bytes(path, std::vector<char>(bytes.begin(), bytes.begin() + 8 * 4096));
  expect_refused_untouched(path, "truncated");
  // Cut mid-page.
  write_bytes(path, std::vector<char>(bytes.begin(), bytes.begin() + 8 * 4096 + 1000));
  expect_refused_untouched(path, "truncated");
}

TEST(StoreOpen, RefusesAnotherApplicationsDatabaseAndLeavesItAlone) {
  TempDir dir;
  const auto path = dir / "other.db";
  raw_sql(path, "CREATE TABLE invoices (id INTEGER PRIMARY KEY, total REAL); INSERT INTO invoices VALUES (1, 9.5);");
  expect_refused_untouched(path, "another application");
  expect_refused_untouched(path, "invoices");
  // An empty SQLite database is not a store either.
  const auto blank = dir / "blank.db";
  raw_sql(blank, "PRAGMA user_version = 0; CREATE TABLE t (x); DROP TABLE t;");
  expect_refused_untouched(blank, "another application");
}

TEST(StoreOpen, RefusesANewerSchemaAndLeavesItAlone) {
  TempDir dir;
  const auto path = dir / "future.db";
  { SqliteMapStore store(path); }
  raw_sql(path, "PRAGMA user_version = 99;");
  expect_refused_untouched(path, "newer than this build");
}

TEST(StoreOpen, MigratesForwardKeepingData) {
  TempDir dir;
  const auto path = dir / "old.db";
  { SqliteMapStore store(path); store.create_map("kept"); }
  // A future build's migrations: today's, then one more that adds a column.
  const int next = current_schema_version() + 1;
  std::vector<Migration> future(artslam::storage::schema_migrations().begin(), artslam::storage::schema_migrations().end());
  future.push_back({next, "ALTER TABLE maps ADD COLUMN note TEXT NOT NULL DEFAULT 'v2';"});
  {
    auto db = open_store(path, false, 1000, future);
    EXPECT_EQ(db->query_int("PRAGMA user_version"), next);
    auto q = db->prepare("SELECT name, note FROM maps");
    ASSERT_TRUE(q.step());
    EXPECT_EQ(q.column_text(0), "kept");
    EXPECT_EQ(q.column_text(1), "v2");
  }
  // Today's build now meets a newer file.
  expect_refused_untouched(path, "newer than this build");
}

// A store mapped before schema v5 (issue 17): its done sessions learn how they are in their map's frame, so a new
// session of the map is placed among them.
TEST(StoreOpen, TheV5MigrationPlacesSessionsMappedBefore) {
  TempDir dir;
  const auto path = dir / "v4.db";
  const std::vector<Migration> v4(artslam::storage::schema_migrations().begin(), artslam::storage::schema_migrations().begin() + 4);
  { auto db = open_store(path, true, 1000, v4); }
  raw_sql(path,
          "INSERT INTO maps (id, name, origin_latitude, origin_longitude, origin_altitude, created_at) VALUES "
          "(1, 'gps', 45.0, 9.0, 100.0, 0), (2, 'plain', NULL, NULL, NULL, 0);"
          "INSERT INTO sessions (id, map_id, name, state, created_at, updated_at) VALUES "
          "(1, 1, 'with-gps', 'done', 0, 5), (2, 1, 'without', 'done', 0, 6), (3, 2, 'a', 'done', 0, 7), "
          "(4, 2, 'b', 'done', 0, 8), (5, 2, 'c', 'processing', 0, 9);"
          "INSERT INTO keyframes (kf, session_id, keyframe_id, scan_seq, stamp, accum_distance, odom, optimized, points, "
          "min_x, min_y, min_z, max_x, max_y, max_z) VALUES (1, 1, 0, 0, 0, 0, x'00', x'00', 0, 0, 0, 0, 0, 0, 0);"
          "INSERT INTO edges (session_id, type, from_keyframe, measurement, information) VALUES (1, 'gps', 0, x'00', x'00');");
  SqliteMapStore store(path);
  ASSERT_TRUE(store.get_placement(1));
  EXPECT_EQ(store.get_placement(1)->method, artslam::storage::PlacementMethod::kGps);
  EXPECT_DOUBLE_EQ(store.get_placement(1)->placed_at, 5.0);
  EXPECT_FALSE(store.get_placement(2)) << "no GPS edges: its own frame";
  ASSERT_TRUE(store.get_placement(3));
  EXPECT_EQ(store.get_placement(3)->method, artslam::storage::PlacementMethod::kFirst);
  EXPECT_FALSE(store.get_placement(4));
  EXPECT_FALSE(store.get_placement(5));
  EXPECT_EQ(store.placed_sessions(2, 0), std::vector<artslam::storage::SessionId>{3});
}

TEST(StoreOpen, AFailedMigrationChangesNothing) {
  TempDir dir;
  const auto path = dir / "old.db";
  { SqliteMapStore store(path); store.create_map("kept"); }
  const int next = current_schema_version() + 1;
  std::vector<Migration> broken(artslam::storage::schema_migrations().begin(), artslam::storage::schema_migrations().end());
  broken.push_back({next, "ALTER TABLE maps ADD COLUMN note TEXT; ALTER TABLE no_such ADD COLUMN x;"});
  const auto f = failure_of([&] { open_store(path, false, 1000, broken); });
  EXPECT_TRUE(f.thrown);
  EXPECT_NE(f.message.find("migration to schema version " + std::to_string(next)), std::string::npos) << f.message;
  SqliteMapStore store(path);  // still a valid store of today's version, without the half-added column
  EXPECT_TRUE(store.find_map("kept"));
  Database db(path.string(), OpenMode::kReadOnly);
  EXPECT_EQ(db.query_int("PRAGMA user_version"), current_schema_version());
  EXPECT_THROW(db.prepare("SELECT note FROM maps"), artslam::storage::StoreError);
}

// The store's location picks its implementation: a file or sqlite:FILE is SQLite; a PostgreSQL URL is refused
// (not in this build yet) without its password in the message; an unknown scheme names itself.
TEST(OpenMapStore, TheLocationChoosesTheStoreAndBadOnesAreClearErrors) {
  TempDir dir;
  const auto plain = artslam::storage::open_map_store((dir / "a.db").string());
  plain->create_map("a");
  EXPECT_EQ(plain->location(), (dir / "a.db").string());
  const auto prefixed = artslam::storage::open_map_store("sqlite:" + (dir / "a.db").string());
  ASSERT_EQ(prefixed->list_maps().size(), 1u) << "the same file";
  EXPECT_NE(dynamic_cast<SqliteMapStore*>(prefixed.get()), nullptr);

  // A PostgreSQL URL opens a PgMapStore; a server that is not there is a clear error without the password.
  const auto pg = failure_of([] { artslam::storage::open_map_store("postgresql://mapper:s3cret@127.0.0.1:1/maps"); });
  EXPECT_EQ(pg.code, StoreErrc::kSqlite);
  EXPECT_NE(pg.message.find("postgresql://mapper:***@127.0.0.1:1/maps"), std::string::npos) << pg.message;
  EXPECT_EQ(pg.message.find("s3cret"), std::string::npos) << pg.message;
  {
    artslam::test::StoreLocation empty(artslam::test::Engine::kPostgres);
    StoreOptions no_create;
    no_create.create_if_missing = false;
    EXPECT_EQ(failure_of([&] { artslam::storage::open_map_store(empty.location(), no_create); }).code,
              StoreErrc::kNotFound)
        << "a database without a store is not made one unasked";
    const auto store = artslam::storage::open_map_store(empty.location());
    EXPECT_NE(dynamic_cast<artslam::storage::PgMapStore*>(store.get()), nullptr);
    EXPECT_EQ(store->location(), empty.location());
    EXPECT_EQ(store->integrity_check(), "ok");
  }
  const auto other = failure_of([] { artslam::storage::open_map_store("mongodb://host/x"); });
  EXPECT_EQ(other.code, StoreErrc::kInvalid);
  EXPECT_NE(other.message.find("mongodb://host/x"), std::string::npos) << other.message;
  EXPECT_EQ(failure_of([] { artslam::storage::open_map_store("sqlite:"); }).code, StoreErrc::kInvalid);
  StoreOptions no_create;
  no_create.create_if_missing = false;
  EXPECT_EQ(failure_of([&] { artslam::storage::open_map_store("sqlite:" + (dir / "none.db").string(), no_create); }).code,
            StoreErrc::kNotFound);
  EXPECT_FALSE(std::filesystem::exists(dir / "none.db"));
}
