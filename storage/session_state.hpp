#pragma once
#include <string_view>

namespace artslam::storage {

// A session's life (DESIGN §6):
//   receiving ──► processing ──► done
//       │             │
//       └──► failed ◄─┘          done | failed ──► processing (reprocess or resume after a failure)
// receiving: scans are uploaded (the pipeline may already consume them); processing: no more uploads,
// the pipeline finishes; done: results final, raw scans dropped unless keep_raw; failed: error text set.
enum class SessionState { kReceiving, kProcessing, kDone, kFailed };

std::string_view to_string(SessionState state);
// Throws StoreError(kInvalid) naming the text.
SessionState parse_session_state(std::string_view text);
bool transition_allowed(SessionState from, SessionState to);

}  // namespace artslam::storage
