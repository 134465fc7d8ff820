#include <iostream>

#include "storage/copy_store.hpp"
#include "storage/map_optimizer.hpp"
#include "storage/open_map_store.hpp"
#include "tools/cli/commands.hpp"

// artslam copy-store SRC DST: every map of one store into another (SQLite to PostgreSQL and back).
// artslam migrate STORE: brings a store's schema to this build's version (what every opener does), and says so.
// artslam optimize-map STORE: runs the map-level optimisations a store has pending (a server does it by itself; this
// is for a store used without one, or after a crash), or with --map/--session asks for one with that session joining.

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
            << " placements, " << r.cross_session_edges << " loops across sessions, " << r.trajectory_versions
            << " trajectory versions, " << r.pending_map_optimizations << " map optimisations pending\n";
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

struct OptimizeOptions {
  std::string store, map, session;
};

void run_optimize(const OptimizeOptions& o) {
  storage::StoreOptions existing;
  existing.create_if_missing = false;
  const auto store = storage::open_map_store(o.store, existing);
  std::optional<storage::MapId> map;
  if (!o.map.empty()) {
    const auto found = store->find_map(o.map);
    if (!found) throw std::runtime_error("store " + store->location() + " has no map '" + o.map + "'");
    map = found->id;
  }
  if (!o.session.empty()) {
    if (!map) throw std::runtime_error("--session needs --map");
    const auto session = store->find_session(*map, o.session);
    if (!session) throw std::runtime_error("map '" + o.map + "' has no session '" + o.session + "'");
    if (!store->request_map_optimization(session->id) && store->runnable_map_optimizations(map).empty())
      throw std::runtime_error("session '" + o.session + "' cannot join map '" + o.map +
                               "': it is not done, is localisation-only, or has no loops to earlier sessions");
  }
  const auto ran = storage::run_pending_map_optimizations(*store, map);
  for (const auto& r : ran) {
    std::cout << "map " << r.map << ", optimisation " << r.id << " (session " << r.session << " joined): "
              << storage::to_string(r.state);
    if (r.state == storage::MapOptimizationState::kDone)
      std::cout << ", " << r.sessions << " sessions, " << r.free_keyframes << " keyframes optimised, "
                << r.fixed_keyframes << " held, " << r.edges << " edges (" << r.links
                << " new loops to sessions mapped at the same time), " << r.iterations << " iterations, " << r.ms
                << " ms, largest move " << r.max_shift << " m";
    else
      std::cout << ": " << r.error;
    std::cout << "\n";
  }
  if (ran.empty()) std::cout << store->location() << ": no map optimisation pending\n";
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

  auto opt = std::make_shared<OptimizeOptions>();
  auto* optimize = app.add_subcommand("optimize-map", "Run a store's pending map-level optimisations (or one with a session joining)");
  optimize->add_option("store", opt->store, "FILE.db, sqlite:FILE or postgresql://…")->required();
  optimize->add_option("--map", opt->map, "Only this map's");
  optimize->add_option("--session", opt->session, "Ask for one with this done session of --map joining, then run it");
  optimize->callback([opt] { run_optimize(*opt); });
}

}  // namespace artslam::cli
