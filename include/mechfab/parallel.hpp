// Work spread over the machine's cores, with answers that do not depend on the thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "mechfab/error.hpp"

namespace mechfab {

/// The threads to use when asked for `requested` (0: the machine's cores, at most 4).
[[nodiscard]] inline unsigned thread_count(unsigned requested = 0) {
  return requested > 0 ? requested : std::clamp(std::thread::hardware_concurrency(), 1u, 4u);
}

/// Runs work(k) for every k in [0, n) on `threads` threads (thread_count's rule), each k
/// once, and returns the first error one of them met (the others then stop taking more).
/// Each k writes only its own results, merged in k's order by the caller: the answer does
/// not depend on which thread ran what, nor on how many there were.
template <class Work>
Result<void> parallel_for(std::size_t n, unsigned threads, Work&& work) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::optional<Error> first;
  std::mutex m;
  auto run = [&] {
    for (std::size_t k; !failed.load() && (k = next.fetch_add(1)) < n;)
      if (Result<void> r = work(k); !r) {
        const std::lock_guard lock(m);
        if (!first) first = r.error();
        failed = true;
      }
  };
  const unsigned t_n = thread_count(threads);
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < t_n && t < n; ++t) pool.emplace_back(run);
  run();
  for (std::thread& t : pool) t.join();
  if (first) return std::unexpected(*first);
  return {};
}

}  // namespace mechfab
