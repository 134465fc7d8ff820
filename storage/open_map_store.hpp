#pragma once
#include <memory>
#include <string>

#include "storage/map_store.hpp"

namespace artslam::storage {

// The map store at `location`, the implementation chosen by its form:
//   FILE, sqlite:FILE        a SQLite file (the embedded default; created when missing and
//                            options.create_if_missing)
//   postgresql://…, postgres://…   a PostgreSQL database with PostGIS (pg_map_store.hpp), shared by several
//                            server processes; its tables are created when missing and options.create_if_missing
// Anything else with a scheme (`name://`) is kInvalid naming the location.
std::unique_ptr<MapStore> open_map_store(const std::string& location, StoreOptions options = {});

// The location with any password in a URL's user part replaced by "***", for messages and logs.
std::string redacted_location(const std::string& location);

}  // namespace artslam::storage
