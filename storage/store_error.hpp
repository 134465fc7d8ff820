#pragma once
#include <stdexcept>
#include <string>

namespace artslam::storage {

// What went wrong, so that callers (the HTTP layer) can choose a status without parsing messages.
enum class StoreErrc {
  kSqlite,     // the database failed (I/O, busy, full disk, ...)
  kNotFound,   // no such map, session, keyframe
  kConflict,   // a name taken, an illegal state transition, an origin already set
  kInvalid,    // a value the store cannot accept (non-finite pose, empty name, ...)
  kBadFile,    // the file is not a store, is damaged, or is newer than this build
  kLeaseLost,  // a fenced write of a process whose session lease is gone (another process maps the session)
};

// A store error, with the statement, file or object it came from.
class StoreError : public std::runtime_error {
 public:
  explicit StoreError(const std::string& message, StoreErrc code = StoreErrc::kSqlite)
      : std::runtime_error(message), code_(code) {}
  StoreErrc code() const { return code_; }

 private:
  StoreErrc code_;
};

}  // namespace artslam::storage
