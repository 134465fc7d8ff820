#include <iostream>

#include "storage/copy_store.hpp"
#include "storage/open_map_store.hpp"
#include "tools/cli/commands.hpp"

// artslam copy-store SRC DST: every map of one store into another (SQLite to PostgreSQL and back).
// artslam migrate STORE: brings a store's schema to this build's version (what every opener does), and says so.

namespace artslam::cli {

namespace {

struct CopyOptions {
  std::string from, to;
};

void run_copy(const CopyOptions& o) {
  storage::StoreOptions existing;
  existing.create_if_missing = false;
  const auto from = storage::open_map_store(o.from, existing);
  const auto to = storage::open_map_store(o.to);
  std::cerr << "copying " << from->location() << " -> " << to->location() << "\n";
  const auto r = storage::copy_store(*from, *to, [](const std::string& what) { std::cerr << "  " << what << "\n"; });
  std::cout << "copied " << r.maps << " maps, " << r.sessions << " sessions: " << r.scans << " raw scans, "
            << r.keyframes << " keyframes, " << r.edges << " edges, " << r.frames << " scan poses, " << r.gps_fixes
            << " GPS fixes, " << r.imu_samples << " IMU samples, " << r.truth_poses << " truth poses, " << r.placements
            << " placements, " << r.cross_session_edges << " loops across sessions\n";
  const std::string check = to->integrity_check();
  if (check != "ok") throw std::runtime_error("the copy's integrity check: " + check);
}

void run_migrate(const std::string& location) {
  storage::StoreOptions existing;
  existing.create_if_missing = false;
  const auto store = storage::open_map_store(location, existing);  // opening migrates, under the store's lock
  std::cout << store->location() << ": schema current, " << store->list_maps().size() << " maps, integrity "
            << store->integrity_check() << "\n";
}

}  // namespace

void add_store_commands(CLI::App& app) {
  auto o = std::make_shared<CopyOptions>();
  auto* copy = app.add_subcommand("copy-store", "Copy every map of a store into another (SQLite <-> PostgreSQL)");
  copy->add_option("from", o->from, "Source store: FILE.db, sqlite:FILE or postgresql://…")->required();
  copy->add_option("to", o->to, "Destination store (created if missing; must not have maps of the same names)")
      ->required();
  copy->callback([o] { run_copy(*o); });

  auto location = std::make_shared<std::string>();
  auto* migrate = app.add_subcommand("migrate", "Bring a store's schema to this build's version");
  migrate->add_option("store", *location, "FILE.db, sqlite:FILE or postgresql://…")->required();
  migrate->callback([location] { run_migrate(*location); });
}

}  // namespace artslam::cli
