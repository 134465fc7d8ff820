#include "server/session_runner.hpp"

#include <stdexcept>

namespace artslam::server {

#ifdef ARTSLAM_HAVE_SESSION_PROCESSOR

namespace {

class ProcessorRunner : public SessionRunner {
 public:
  ProcessorRunner(storage::MapStore& store, storage::SessionId session, std::filesystem::path products)
      : processor_(store, session), products_(std::move(products)) {}
  std::size_t step(std::size_t max_scans) override { return processor_.step(max_scans); }
  bool ready_to_finish() const override { return processor_.ready_to_finish(); }
  void finish() override { processor_.finish(products_); }
  storage::SessionProgress progress() const override { return processor_.progress(); }

 private:
  storage::SessionProcessor processor_;
  std::filesystem::path products_;
};

}  // namespace

RunnerFactory processor_runners(storage::MapStore& store, const std::filesystem::path& products_root) {
  return [&store, products_root](storage::SessionId session) -> std::unique_ptr<SessionRunner> {
    return std::make_unique<ProcessorRunner>(store, session, products_root / ("session-" + std::to_string(session)));
  };
}

#else

// Built before storage::SessionProcessor has an implementation: sessions are stored but not processed.
RunnerFactory processor_runners(storage::MapStore&, const std::filesystem::path&) {
  return [](storage::SessionId) -> std::unique_ptr<SessionRunner> {
    throw std::runtime_error("this build has no session processor (storage/session_processor.cpp is missing)");
  };
}

#endif

}  // namespace artslam::server
