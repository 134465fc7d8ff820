#include "storage/session_state.hpp"

#include <string>

#include "storage/sqlite.hpp"

namespace artslam::storage {

std::string_view to_string(SessionState state) {
  switch (state) {
    case SessionState::kReceiving: return "receiving";
    case SessionState::kProcessing: return "processing";
    case SessionState::kDone: return "done";
    case SessionState::kFailed: return "failed";
  }
  return "unknown";
}

SessionState parse_session_state(std::string_view text) {
  for (auto s : {SessionState::kReceiving, SessionState::kProcessing, SessionState::kDone, SessionState::kFailed})
    if (text == to_string(s)) return s;
  throw StoreError("unknown session state '" + std::string(text) + "' (receiving, processing, done, failed)",
                   StoreErrc::kInvalid);
}

// The same table as the schema's sessions_state_machine trigger.
bool transition_allowed(SessionState from, SessionState to) {
  using S = SessionState;
  switch (from) {
    case S::kReceiving: return to == S::kProcessing || to == S::kFailed;
    case S::kProcessing: return to == S::kDone || to == S::kFailed;
    case S::kDone:
    case S::kFailed: return to == S::kProcessing;
  }
  return false;
}

}  // namespace artslam::storage
