#pragma once
#include <atomic>
#include <chrono>
#include <thread>
#include <memory>

#include "server/session_runner.hpp"
#include "storage/map_store.hpp"

// A stand-in for the SLAM processor: it "processes" a pending scan by storing an identity frame pose for it,
// in seq order, and finishes by moving the session to done. `paused` holds it back (back-pressure tests).

namespace artslam::test {

struct FakeRunnerControl {
  std::atomic<bool> paused{false};
  std::atomic<int> runners_built{0};
  std::atomic<int> step_ms{0};  // each step takes at least this long (a turn caught mid-way)
};

class FakeRunner : public server::SessionRunner {
 public:
  FakeRunner(storage::MapStore& store, storage::SessionId session, FakeRunnerControl& control)
      : store_(store), session_(session), control_(control) {
    const auto frames = store_.get_frame_poses(session_);
    next_ = frames.empty() ? 0 : frames.back().seq + 1;
  }
  std::size_t step(std::size_t max_scans) override {
    if (control_.paused) return 0;
    if (control_.step_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(control_.step_ms.load()));
    std::vector<FramePose> frames;
    for (const auto& scan : store_.pending_scans(session_, max_scans)) {
      if (scan.seq != next_) break;
      FramePose f;
      f.seq = scan.seq;
      f.stamp = scan.stamp;
      frames.push_back(f);
      ++next_;
    }
    if (frames.empty()) return 0;
    store_.put_frame_poses(session_, frames);
    processed_ += frames.size();
    return frames.size();
  }
  bool ready_to_finish() const override {
    return !control_.paused && store_.get_session(session_).state == storage::SessionState::kProcessing &&
           store_.pending_scans(session_, 1).empty() && store_.missing_scans(session_).empty();
  }
  void finish() override { store_.transition(session_, storage::SessionState::kDone); }
  storage::SessionProgress progress() const override {
    storage::SessionProgress p;
    p.scans_processed = processed_;
    p.scans_per_s = 100;
    return p;
  }

 private:
  storage::MapStore& store_;
  storage::SessionId session_;
  FakeRunnerControl& control_;
  std::uint64_t next_ = 0, processed_ = 0;
};

inline server::RunnerFactory fake_runners(storage::MapStore& store, FakeRunnerControl& control) {
  return [&store, &control](storage::SessionId id) -> std::unique_ptr<server::SessionRunner> {
    ++control.runners_built;
    return std::make_unique<FakeRunner>(store, id, control);
  };
}

}  // namespace artslam::test
