#include "storage/open_map_store.hpp"

#include "storage/pg_map_store.hpp"
#include "storage/sqlite_map_store.hpp"

namespace artslam::storage {

namespace {
bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }
}  // namespace

std::string redacted_location(const std::string& location) {
  const auto scheme = location.find("://");
  if (scheme == std::string::npos) return location;
  const auto at = location.find('@', scheme + 3);
  const auto slash = location.find('/', scheme + 3);
  if (at == std::string::npos || (slash != std::string::npos && slash < at)) return location;
  const auto colon = location.find(':', scheme + 3);
  if (colon == std::string::npos || colon > at) return location;
  return location.substr(0, colon + 1) + "***" + location.substr(at);
}

std::unique_ptr<MapStore> open_map_store(const std::string& location, StoreOptions options) {
  if (location.empty()) throw StoreError("no store given (a SQLite file, sqlite:FILE, or postgresql://…)", StoreErrc::kInvalid);
  if (starts_with(location, "postgresql://") || starts_with(location, "postgres://"))
    return std::make_unique<PgMapStore>(location, options);
  if (starts_with(location, "sqlite:")) {
    std::string file = location.substr(7);
    if (starts_with(file, "//")) file = file.substr(2);  // sqlite://FILE as well
    if (file.empty()) throw StoreError("store '" + location + "': no file after sqlite:", StoreErrc::kInvalid);
    return std::make_unique<SqliteMapStore>(file, options);
  }
  if (location.find("://") != std::string::npos)
    throw StoreError("store '" + redacted_location(location) + "': unknown kind (a SQLite file, sqlite:FILE, or postgresql://…)",
                     StoreErrc::kInvalid);
  return std::make_unique<SqliteMapStore>(location, options);
}

}  // namespace artslam::storage
