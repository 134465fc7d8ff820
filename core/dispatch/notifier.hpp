#pragma once
#include <algorithm>
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace artslam {

// RAII handle of one subscription: the callback stays registered while the handle lives.
class Subscription {
 public:
  Subscription() = default;
  explicit Subscription(std::function<void()> cancel) : cancel_(std::move(cancel)) {}
  Subscription(Subscription&& other) noexcept : cancel_(std::exchange(other.cancel_, nullptr)) {}
  Subscription& operator=(Subscription&& other) noexcept {
    if (this != &other) {
      reset();
      cancel_ = std::exchange(other.cancel_, nullptr);
    }
    return *this;
  }
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;
  ~Subscription() { reset(); }

  // Unsubscribes. Once this returns the callback is not running on another thread and is never called
  // again, so whatever it captured may be destroyed.
  void reset() {
    if (auto cancel = std::exchange(cancel_, nullptr)) cancel();
  }
  bool active() const { return static_cast<bool>(cancel_); }

 private:
  std::function<void()> cancel_;
};

// Broadcasts a core's results to every registered module (paper §II-B), in subscription order.
// subscribe(), unsubscribing and notify() may run concurrently from any threads; a callback may be
// called from several notifying threads at once, so it must be thread-safe itself (pushing into a
// Stage is). A callback may unsubscribe itself.
template <class T>
class Notifier {
 public:
  using Callback = std::function<void(const std::shared_ptr<const T>&)>;

  Notifier() = default;
  Notifier(const Notifier&) = delete;
  Notifier& operator=(const Notifier&) = delete;

  [[nodiscard]] Subscription subscribe(Callback callback) {
    auto slot = std::make_shared<Slot>(std::move(callback));
    {
      std::lock_guard lock(state_->mutex);
      state_->slots.push_back(slot);
    }
    // The handle may outlive the notifier, hence the weak reference.
    return Subscription([weak_state = std::weak_ptr<State>(state_), slot] {
      if (auto state = weak_state.lock()) {
        std::lock_guard lock(state->mutex);
        std::erase(state->slots, slot);
      }
      slot->retire();
    });
  }

  // Calls every current subscriber. If callbacks throw, the others are still called (no module misses
  // data) and the first exception is rethrown afterwards.
  void notify(const std::shared_ptr<const T>& value) const {
    std::vector<std::shared_ptr<Slot>> slots;
    {
      std::lock_guard lock(state_->mutex);
      slots = state_->slots;  // call without the lock, so callbacks may (un)subscribe
    }
    std::exception_ptr first_error;
    for (const auto& slot : slots) {
      try {
        slot->call(value);
      } catch (...) {
        if (!first_error) first_error = std::current_exception();
      }
    }
    if (first_error) std::rethrow_exception(first_error);
  }

  std::size_t subscriber_count() const {
    std::lock_guard lock(state_->mutex);
    return state_->slots.size();
  }

 private:
  // One subscriber. It tracks which threads are inside its callback so that retiring can wait for
  // them, except for the retiring thread itself (a callback unsubscribing itself).
  struct Slot {
    explicit Slot(Callback cb) : callback(std::move(cb)) {}

    void call(const std::shared_ptr<const T>& value) {
      const auto self = std::this_thread::get_id();
      {
        std::lock_guard lock(mutex);
        if (retired) return;
        running.push_back(self);
      }
      struct Leave {
        Slot& slot;
        std::thread::id id;
        ~Leave() { slot.leave(id); }
      } leave{*this, self};
      callback(value);
    }

    void leave(std::thread::id id) {
      {
        std::lock_guard lock(mutex);
        running.erase(std::find(running.begin(), running.end(), id));
      }
      idle.notify_all();
    }

    void retire() {
      const auto self = std::this_thread::get_id();
      std::unique_lock lock(mutex);
      retired = true;
      idle.wait(lock, [&] {
        return std::all_of(running.begin(), running.end(), [&](std::thread::id id) { return id == self; });
      });
    }

    const Callback callback;
    std::mutex mutex;
    std::condition_variable idle;
    std::vector<std::thread::id> running;
    bool retired = false;
  };

  struct State {
    std::mutex mutex;
    std::vector<std::shared_ptr<Slot>> slots;
  };

  std::shared_ptr<State> state_ = std::make_shared<State>();
};

}  // namespace artslam
