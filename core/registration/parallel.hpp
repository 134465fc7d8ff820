#pragma once
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstddef>
#include <thread>
#include <utility>

namespace artslam {

// Runs f with at most `threads` workers (0 or more than the machine has = hardware concurrency).
// Isolated, so a thread that waits inside never picks up unrelated outer tasks (which could
// re-enter a lazy initialisation).
template <class F>
decltype(auto) run_with_threads(int threads, F&& f) {
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int n = threads > 0 ? std::min(threads, hardware) : hardware;
  tbb::task_arena arena(n);
  return arena.execute([&]() -> decltype(auto) { return tbb::this_task_arena::isolate(std::forward<F>(f)); });
}

// Chunk size of the deterministic reductions: the split points depend on the range only, never on
// the thread count, so the sums (and the registration results) are bitwise the same with 1 or N threads.
inline constexpr std::size_t kReductionGrain = 256;

// Σ over i in [0, n) of per_item(i, acc), acc starting at `zero`; Acc needs operator+=.
template <class Acc, class PerItem>
Acc deterministic_sum(std::size_t n, const Acc& zero, const PerItem& per_item) {
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, n, kReductionGrain), zero,
      [&](const tbb::blocked_range<std::size_t>& r, Acc acc) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) per_item(i, acc);
        return acc;
      },
      [](Acc a, const Acc& b) {
        a += b;
        return a;
      });
}

}  // namespace artslam
