#include "server/session_runner.hpp"

namespace artslam::server {

namespace {

class ProcessorRunner : public SessionRunner {
 public:
  ProcessorRunner(storage::MapStore& store, storage::SessionId session, std::filesystem::path products,
                  const std::string& owner)
      : processor_(store, session, owner), products_(std::move(products)) {}
  std::size_t step(std::size_t max_scans) override { return processor_.step(max_scans); }
  bool ready_to_finish() const override { return processor_.ready_to_finish(); }
  void finish() override { processor_.finish(products_); }
  storage::SessionProgress progress() const override { return processor_.progress(); }

 private:
  storage::SessionProcessor processor_;
  std::filesystem::path products_;
};

}  // namespace

RunnerFactory processor_runners(storage::MapStore& store, const std::filesystem::path& products_root,
                                const std::string& lease_owner) {
  return [&store, products_root, lease_owner](storage::SessionId session) -> std::unique_ptr<SessionRunner> {
    return std::make_unique<ProcessorRunner>(store, session, products_root / ("session-" + std::to_string(session)),
                                             lease_owner);
  };
}

}  // namespace artslam::server
