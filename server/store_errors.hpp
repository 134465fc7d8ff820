#pragma once
#include <utility>

#include "api/errors.hpp"
#include "core/config/config_error.hpp"
#include "core/io/io_error.hpp"
#include "storage/sqlite.hpp"

namespace artslam::server {

// The store's errors as API answers: not found 404, conflict 409, invalid 400, SQLite failures 503 (busy,
// locked: with a Retry-After) or 500, a bad file 500.
api::ApiError to_api_error(const storage::StoreError& e);

// Runs f, answering the errors of the layers below as ApiError (bad configs and inputs are 400).
template <class F>
decltype(auto) answer_errors(F&& f) {
  try {
    return std::forward<F>(f)();
  } catch (const storage::StoreError& e) {
    throw to_api_error(e);
  } catch (const ConfigError& e) {
    throw api::bad_request(e.what());
  } catch (const IoError& e) {
    throw api::bad_request(e.what());
  }
}

}  // namespace artslam::server
