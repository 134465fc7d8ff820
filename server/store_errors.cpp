#include "server/store_errors.hpp"

#include <string>

namespace artslam::server {

api::ApiError to_api_error(const storage::StoreError& e) {
  switch (e.code()) {
    case storage::StoreErrc::kNotFound: return api::not_found(e.what());
    case storage::StoreErrc::kConflict:
    case storage::StoreErrc::kLeaseLost: return api::conflict(e.what());
    case storage::StoreErrc::kInvalid: return api::bad_request(e.what());
    case storage::StoreErrc::kBadFile: return api::internal_error(e.what());
    case storage::StoreErrc::kSqlite: break;
  }
  const std::string what = e.what();
  if (what.find("locked") != std::string::npos || what.find("busy") != std::string::npos)
    return api::unavailable("the store is busy: " + what, 1);
  return api::internal_error(what);
}

}  // namespace artslam::server
