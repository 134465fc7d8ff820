#pragma once
#include <cstddef>
#include <functional>
#include <memory>

#include "storage/session_processor.hpp"

namespace artslam::server {

// What the worker pool drives for one session: storage::SessionProcessor (DESIGN §2, the recorder), or
// in tests a stand-in. Not thread safe: the pool gives a runner to one worker at a time.
class SessionRunner {
 public:
  virtual ~SessionRunner() = default;
  virtual std::size_t step(std::size_t max_scans) = 0;  // scans processed (0: nothing contiguous pending)
  virtual bool ready_to_finish() const = 0;
  virtual void finish() = 0;  // final optimisation, map products; the session done (or failed, rethrown)
  virtual storage::SessionProgress progress() const = 0;
};

// Builds the runner of a session (loading what was processed before: a resume). May throw: the session
// is then failed with the message.
using RunnerFactory = std::function<std::unique_ptr<SessionRunner>(storage::SessionId)>;

// Runners on storage::SessionProcessor; each finished session's map products go to
// products_root / "session-<id>" (a folder named by the server, never by a request). Their writes are fenced by
// `lease_owner`'s session leases (storage::ResultBatch::lease_owner).
RunnerFactory processor_runners(storage::MapStore& store, const std::filesystem::path& products_root,
                                const std::string& lease_owner = "");

}  // namespace artslam::server
