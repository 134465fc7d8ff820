#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <latch>
#include <mutex>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/dispatch/dispatch_queue.hpp"
#include "core/dispatch/executor.hpp"
#include "core/dispatch/notifier.hpp"
#include "core/dispatch/stage.hpp"

using namespace artslam;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

namespace {

std::shared_ptr<const int> item(int value) { return std::make_shared<const int>(value); }

std::vector<int> iota(int n) {
  std::vector<int> v(static_cast<std::size_t>(n));
  std::iota(v.begin(), v.end(), 0);
  return v;
}

// Polls until pred() holds; false after `limit`. Lets a broken build fail instead of hanging.
template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds limit = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

}  // namespace

// --- DispatchQueue -------------------------------------------------------------------------------

TEST(Dispatch, QueueIsFifoAndPopEndsOnceClosedAndDrained) {
  DispatchQueue<int> queue;
  EXPECT_FALSE(queue.try_pop().has_value());
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(queue.push(item(i)));
  EXPECT_EQ(queue.size(), 3u);
  queue.close();
  EXPECT_FALSE(queue.push(item(3)));  // closed: refused, not silently dropped
  for (int i = 0; i < 3; ++i) {
    auto popped = queue.pop();
    ASSERT_TRUE(popped.has_value());
    EXPECT_EQ(**popped, i);
  }
  EXPECT_FALSE(queue.pop().has_value());
  EXPECT_EQ(queue.max_depth(), 3u);
}

// --- FIFO order ----------------------------------------------------------------------------------

void expect_fifo(ExecutionMode mode) {
  Executor executor(mode);
  std::vector<int> seen;  // one worker: only one core call at a time
  Stage<int> stage(executor, "fifo", 1, [&](const auto& x) { seen.push_back(*x); });
  for (int i = 0; i < 10000; ++i) stage.push(item(i));
  executor.drain();
  EXPECT_EQ(seen, iota(10000));
}

TEST(Dispatch, FifoOrderKeptWithOneWorker) { expect_fifo(ExecutionMode::kThreaded); }

TEST(Dispatch, FifoOrderKeptInSequentialMode) { expect_fifo(ExecutionMode::kSequential); }

// --- Nothing lost --------------------------------------------------------------------------------

void expect_nothing_lost(std::size_t capacity) {
  constexpr int kProducers = 4;
  constexpr int kPerProducer = 25000;
  constexpr int kTotal = kProducers * kPerProducer;
  Executor executor(ExecutionMode::kThreaded);
  std::vector<std::atomic<int>> times_seen(kTotal);
  std::atomic<std::int64_t> checksum{0};
  Stage<int> stage(
      executor, "bursty", 3,
      [&](const auto& x) {
        times_seen[static_cast<std::size_t>(*x)].fetch_add(1);
        checksum.fetch_add(*x);
      },
      capacity);

  std::vector<std::thread> producers;
  for (int p = 0; p < kProducers; ++p) {
    producers.emplace_back([&stage, p] {
      std::mt19937 rng(static_cast<unsigned>(p));
      std::uniform_int_distribution<int> burst(1, 3000);
      std::uniform_int_distribution<int> pause_us(0, 2000);
      for (int i = 0; i < kPerProducer;) {
        for (int n = burst(rng); n > 0 && i < kPerProducer; --n, ++i) stage.push(item(p * kPerProducer + i));
        std::this_thread::sleep_for(std::chrono::microseconds(pause_us(rng)));
      }
    });
  }
  for (auto& producer : producers) producer.join();
  executor.drain();

  int wrong = 0;
  for (const auto& n : times_seen) wrong += n.load() != 1;
  EXPECT_EQ(wrong, 0) << "items not processed exactly once";
  EXPECT_EQ(checksum.load(), std::int64_t{kTotal} * (kTotal - 1) / 2);
  EXPECT_EQ(stage.stats().processed, static_cast<std::uint64_t>(kTotal));
  if (capacity > 0) {
    EXPECT_LE(stage.stats().max_queue_depth, capacity);
  }
}

TEST(Dispatch, BurstyProducersLoseNothing) { expect_nothing_lost(0); }

TEST(Dispatch, BurstyProducersLoseNothingWithBoundedQueue) { expect_nothing_lost(64); }

// --- Parallel workers ----------------------------------------------------------------------------

TEST(Dispatch, ParallelWorkersOverlap) {
  Executor executor(ExecutionMode::kThreaded);
  std::mutex mutex;
  std::condition_variable arrival;
  int arrived = 0;
  std::atomic<int> met{0};
  // Each core waits for a second one to be running at the same time; a lone core gives up after 10 s.
  Stage<int> stage(executor, "parallel", 2, [&](const auto&) {
    std::unique_lock lock(mutex);
    ++arrived;
    arrival.notify_all();
    if (arrival.wait_for(lock, 10s, [&] { return arrived >= 2; })) met.fetch_add(1);
  });
  stage.push(item(0));
  stage.push(item(1));
  executor.drain();
  EXPECT_EQ(met.load(), 2) << "the two cores never ran at the same time";
}

// --- Sequential mode -----------------------------------------------------------------------------

struct Trace {
  std::vector<std::string> calls;
  std::set<std::thread::id> threads;
};

// A fans out to B and C, B feeds C; everything through notifiers, as modules are wired.
Trace run_fan_out(ExecutionMode mode) {
  Trace trace;
  std::mutex mutex;
  auto log = [&](const char* stage, int x) {
    std::lock_guard lock(mutex);
    trace.calls.push_back(stage + std::to_string(x));
    trace.threads.insert(std::this_thread::get_id());
  };
  Executor executor(mode);
  Notifier<int> a_out;
  Notifier<int> b_out;
  Stage<int> a(executor, "A", 2, [&](const auto& x) {
    log("A", *x);
    a_out.notify(x);
  });
  Stage<int> b(executor, "B", 2, [&](const auto& x) {
    log("B", *x);
    b_out.notify(item(*x * 10));
  });
  Stage<int> c(executor, "C", 2, [&](const auto& x) { log("C", *x); });
  Subscription a_to_b = a_out.subscribe([&](const auto& x) { b.push(x); });
  Subscription a_to_c = a_out.subscribe([&](const auto& x) { c.push(x); });
  Subscription b_to_c = b_out.subscribe([&](const auto& x) { c.push(x); });
  for (int i = 1; i <= 50; ++i) a.push(item(i));
  executor.drain();
  return trace;
}

TEST(Dispatch, SequentialModeIsDeterministicAndSingleThreaded) {
  const Trace first = run_fan_out(ExecutionMode::kSequential);
  const Trace second = run_fan_out(ExecutionMode::kSequential);
  ASSERT_EQ(first.calls.size(), 200u);  // per input: A, B, C from A, C from B
  EXPECT_EQ(first.calls, second.calls);
  EXPECT_EQ(first.threads, std::set{std::this_thread::get_id()});
  EXPECT_EQ(second.threads, std::set{std::this_thread::get_id()});
  // Round-robin in registration order: A1, then B1 and C1 it fed, then A2 ...
  EXPECT_THAT(std::vector(first.calls.begin(), first.calls.begin() + 4),
              ::testing::ElementsAre("A1", "B1", "C1", "A2"));

  // The same wiring threaded does the same work, in some order, off the calling thread.
  Trace threaded = run_fan_out(ExecutionMode::kThreaded);
  EXPECT_FALSE(threaded.threads.contains(std::this_thread::get_id()));
  std::vector<std::string> sorted = first.calls;
  std::sort(sorted.begin(), sorted.end());
  std::sort(threaded.calls.begin(), threaded.calls.end());
  EXPECT_EQ(threaded.calls, sorted);
}

TEST(Dispatch, SequentialModeIgnoresCapacity) {
  Executor executor(ExecutionMode::kSequential);
  std::vector<int> seen;
  Stage<int> stage(
      executor, "bounded", 1, [&](const auto& x) { seen.push_back(*x); }, 2);
  std::atomic<int> pushed{0};
  std::thread producer([&] {
    for (int i = 0; i < 10; ++i, ++pushed) stage.push(item(i));
  });
  // With no workers nobody would make room: pushes must not wait for it.
  EXPECT_TRUE(eventually([&] { return pushed.load() == 10; }, 2s));
  while (pushed.load() < 10) {  // a failing build blocks the producer; unblock it to end cleanly
    executor.run_until_idle();
    std::this_thread::sleep_for(1ms);
  }
  producer.join();
  executor.drain();
  EXPECT_EQ(seen, iota(10));
}

// --- Shutdown ------------------------------------------------------------------------------------

TEST(Dispatch, DrainEmptiesEveryQueueOfAChain) {
  constexpr int kItems = 300;
  Executor executor(ExecutionMode::kThreaded);
  std::mutex mutex;
  std::set<int> arrived;
  auto slow = [] { std::this_thread::sleep_for(100us); };
  Stage<int> last(executor, "last", 2, [&](const auto& x) {
    slow();
    std::lock_guard lock(mutex);
    arrived.insert(*x);
  });
  Stage<int> middle(executor, "middle", 2, [&](const auto& x) {
    slow();
    last.push(x);
  });
  Stage<int> first(executor, "first", 2, [&](const auto& x) {
    slow();
    middle.push(x);
  });
  for (int i = 0; i < kItems; ++i) first.push(item(i));
  executor.drain();
  EXPECT_EQ(arrived.size(), static_cast<std::size_t>(kItems));
  for (const auto& stats : executor.stats()) EXPECT_EQ(stats.processed, std::uint64_t{kItems}) << stats.name;
}

TEST(Dispatch, DestructionDrains) {
  std::atomic<int> arrived{0};
  {
    Executor executor(ExecutionMode::kThreaded);
    Stage<int> last(executor, "last", 1, [&](const auto&) {
      std::this_thread::sleep_for(50us);
      arrived.fetch_add(1);
    });
    Stage<int> first(executor, "first", 2, [&](const auto& x) { last.push(x); });
    for (int i = 0; i < 200; ++i) first.push(item(i));
  }  // no drain(): destroying `first` drains everything while `last` is still alive
  EXPECT_EQ(arrived.load(), 200);
}

TEST(Dispatch, PushAfterDrainThrows) {
  Executor executor(ExecutionMode::kThreaded);
  Stage<int> stage(executor, "late", 1, [](const auto&) {});
  executor.drain();
  EXPECT_THROW(stage.push(item(1)), std::logic_error);
  EXPECT_THROW(Stage<int>(executor, "later", 1, [](const auto&) {}), std::logic_error);
}

// --- Errors --------------------------------------------------------------------------------------

TEST(Dispatch, CoreExceptionIsReportedNotSwallowed) {
  Executor executor(ExecutionMode::kThreaded);
  std::atomic<int> done{0};
  Stage<int> stage(executor, "scan_matcher", 2, [&](const auto& x) {
    if (*x == 13 || *x == 42) throw std::runtime_error("bad scan " + std::to_string(*x));
    done.fetch_add(1);
  });
  for (int i = 0; i < 100; ++i) stage.push(item(i));
  try {
    executor.drain();
    ADD_FAILURE() << "drain() did not rethrow the core's exception";
  } catch (const DispatchError& e) {
    EXPECT_EQ(e.stage(), "scan_matcher");
    EXPECT_THAT(e.what(), HasSubstr("scan_matcher"));
    EXPECT_THAT(e.what(), HasSubstr("bad scan"));
  }
  EXPECT_EQ(done.load(), 98);  // the stage kept going after each failure
  const auto errors = executor.errors();
  ASSERT_EQ(errors.size(), 2u);
  for (const auto& error : errors) {
    EXPECT_EQ(error.stage, "scan_matcher");
    EXPECT_THAT(error.message, HasSubstr("bad scan"));
  }
  EXPECT_EQ(stage.stats().processed, 100u);
  EXPECT_EQ(stage.stats().failed, 2u);
}

TEST(Dispatch, CoreExceptionIsReportedInSequentialMode) {
  Executor executor(ExecutionMode::kSequential);
  std::vector<int> done;
  Stage<int> fine(executor, "fine", 1, [&](const auto& x) { done.push_back(*x); });
  Stage<int> flaky(executor, "flaky", 1, [&](const auto& x) {
    if (*x == 3) throw std::runtime_error("broken");
    if (*x == 7) throw 7;  // not a std::exception
    fine.push(x);
  });
  for (int i = 0; i < 10; ++i) flaky.push(item(i));
  try {
    executor.run_until_idle();
    ADD_FAILURE() << "run_until_idle() did not rethrow the core's exception";
  } catch (const DispatchError& e) {
    EXPECT_EQ(e.stage(), "flaky");
    EXPECT_THAT(e.what(), HasSubstr("'flaky'"));
    EXPECT_THAT(e.what(), HasSubstr("broken"));
    EXPECT_THAT(e.what(), HasSubstr("1 more"));
  }
  EXPECT_EQ(done, (std::vector{0, 1, 2, 4, 5, 6, 8, 9}));
  ASSERT_EQ(executor.errors().size(), 2u);
  EXPECT_EQ(executor.errors()[0].message, "broken");
  EXPECT_EQ(executor.errors()[1].message, "unknown exception");
  EXPECT_NO_THROW(executor.drain());  // each error is thrown once
}

// --- Notifier ------------------------------------------------------------------------------------

TEST(Dispatch, NotifierCallsSubscribersInOrder) {
  Notifier<int> notifier;
  std::vector<int> calls;
  Subscription first = notifier.subscribe([&](const auto& x) { calls.push_back(10 + *x); });
  Subscription second = notifier.subscribe([&](const auto& x) { calls.push_back(20 + *x); });
  Subscription third = notifier.subscribe([&](const auto& x) { calls.push_back(30 + *x); });
  notifier.notify(item(1));
  second.reset();
  Subscription fourth = notifier.subscribe([&](const auto& x) { calls.push_back(40 + *x); });
  notifier.notify(item(2));
  EXPECT_EQ(calls, (std::vector{11, 21, 31, 12, 32, 42}));
}

TEST(Dispatch, NotifierUnsubscribesWhenHandleIsDestroyed) {
  Notifier<int> notifier;
  int calls = 0;
  {
    Subscription sub = notifier.subscribe([&](const auto&) { ++calls; });
    notifier.notify(item(0));
    Subscription moved = std::move(sub);  // moving keeps the subscription
    EXPECT_FALSE(sub.active());
    EXPECT_TRUE(moved.active());
    notifier.notify(item(0));
    EXPECT_EQ(notifier.subscriber_count(), 1u);
  }
  EXPECT_EQ(notifier.subscriber_count(), 0u);
  notifier.notify(item(0));
  EXPECT_EQ(calls, 2);
}

TEST(Dispatch, NotifierCallbackMayUnsubscribeItself) {
  Notifier<int> notifier;
  int calls = 0;
  Subscription sub;
  sub = notifier.subscribe([&](const auto&) {
    ++calls;
    sub.reset();
  });
  notifier.notify(item(0));
  notifier.notify(item(0));
  EXPECT_EQ(calls, 1);
}

TEST(Dispatch, NotifierCallsEverySubscriberEvenIfOneThrows) {
  Notifier<int> notifier;
  int calls = 0;
  Subscription bad = notifier.subscribe([](const auto&) { throw std::runtime_error("bad"); });
  Subscription good = notifier.subscribe([&](const auto&) { ++calls; });
  EXPECT_THROW(notifier.notify(item(0)), std::runtime_error);
  EXPECT_EQ(calls, 1);
}

TEST(Dispatch, NotifierUnsubscribeConcurrentWithNotifyIsSafe) {
  constexpr int kRounds = 1000;
  Notifier<int> notifier;
  std::vector<std::atomic<bool>> alive(kRounds);
  std::atomic<int> late_calls{0};
  std::atomic<bool> stop{false};
  std::vector<std::thread> notifiers;
  for (int t = 0; t < 2; ++t) {
    notifiers.emplace_back([&] {
      const auto value = item(0);
      while (!stop.load()) notifier.notify(value);
    });
  }
  for (int round = 0; round < kRounds; ++round) {
    std::atomic<bool>& flag = alive[static_cast<std::size_t>(round)];
    flag.store(true);
    std::atomic<int> calls{0};
    Subscription sub = notifier.subscribe([&flag, &calls, &late_calls](const auto&) {
      if (!flag.load()) late_calls.fetch_add(1);
      calls.fetch_add(1);
      std::this_thread::yield();
      if (!flag.load()) late_calls.fetch_add(1);  // still running after reset() returned
    });
    while (calls.load() == 0) std::this_thread::yield();  // the notifiers never stop: this ends
    sub.reset();
    flag.store(false);
  }
  stop.store(true);
  for (auto& thread : notifiers) thread.join();
  EXPECT_EQ(late_calls.load(), 0);
  EXPECT_EQ(notifier.subscriber_count(), 0u);
}

// --- Back-pressure -------------------------------------------------------------------------------

TEST(Dispatch, BoundedQueueBlocksProducerInsteadOfDropping) {
  constexpr std::size_t kCapacity = 4;
  Executor executor(ExecutionMode::kThreaded);
  std::latch gate(1);
  std::vector<int> seen;
  Stage<int> stage(
      executor, "bounded", 1,
      [&](const auto& x) {
        gate.wait();
        seen.push_back(*x);
      },
      kCapacity);
  std::atomic<int> pushed{0};
  std::thread producer([&] {
    for (int i = 0; i < 20; ++i, ++pushed) stage.push(item(i));
  });
  // One item in the (gated) core, four queued: the sixth push must wait.
  EXPECT_TRUE(eventually([&] { return pushed.load() == 5; }));
  std::this_thread::sleep_for(50ms);  // room for a non-blocking queue to run ahead
  EXPECT_EQ(pushed.load(), 5);
  EXPECT_EQ(stage.queue_size(), kCapacity);
  gate.count_down();
  producer.join();
  executor.drain();
  EXPECT_EQ(seen, iota(20));
  EXPECT_EQ(stage.stats().max_queue_depth, kCapacity);
}

// --- Stats ---------------------------------------------------------------------------------------

TEST(Dispatch, StatsCountItemsTimesAndQueueDepth) {
  Executor executor(ExecutionMode::kSequential);
  Stage<int> stage(executor, "timed", 1, [](const auto&) {});
  for (int i = 0; i < 10; ++i) stage.push(item(i));
  executor.run_until_idle();
  const StageStats stats = stage.stats();
  EXPECT_EQ(stats.name, "timed");
  EXPECT_EQ(stats.processed, 10u);
  EXPECT_EQ(stats.failed, 0u);
  EXPECT_EQ(stats.durations_ms.size(), 10u);
  EXPECT_EQ(stats.max_queue_depth, 10u);
  ASSERT_EQ(executor.stats().size(), 1u);
  EXPECT_EQ(executor.stats()[0].name, "timed");

  StageStats synthetic;
  EXPECT_EQ(synthetic.mean_ms(), 0.0);
  EXPECT_EQ(synthetic.percentile_ms(95), 0.0);
  for (int i = 100; i >= 1; --i) synthetic.durations_ms.push_back(i);
  EXPECT_DOUBLE_EQ(synthetic.total_ms(), 5050.0);
  EXPECT_DOUBLE_EQ(synthetic.mean_ms(), 50.5);
  EXPECT_DOUBLE_EQ(synthetic.percentile_ms(95), 95.0);
  EXPECT_DOUBLE_EQ(synthetic.percentile_ms(50), 50.0);
  EXPECT_DOUBLE_EQ(synthetic.percentile_ms(0), 1.0);
  EXPECT_DOUBLE_EQ(synthetic.percentile_ms(100), 100.0);
}
