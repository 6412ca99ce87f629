// The one parallel loop of every stage: the atlas's parameterisation and trial packings, the
// radiosity's hemicubes, direct light and solver blocks, the lightmap's final gather.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace radatlas {

/// Threads for `requested` (0: the machine's hardware threads, at most `cap`), at least 1.
inline unsigned threadCount(unsigned requested, unsigned cap) {
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  return requested ? requested : std::min(cap, hw);
}

/// Runs fn(i) for every i in [0, n) on up to `threads` threads (0: the hardware threads; the
/// calling one among them), each index exactly once, in no fixed order: fn must write its results
/// per index. `init` runs first on every thread that works (e.g. floating-point modes). The first
/// exception thrown by fn stops the hand-out of further indices and is rethrown here after every
/// thread ends. Cost: one atomic increment per index plus the thread starts.
template <class Fn, class Init = void (*)()>
void parallelFor(size_t n, unsigned threads, Fn&& fn, Init init = [] {}) {
  if (n == 0) return;
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::max(1u, std::min<unsigned>(threads, unsigned(std::min<size_t>(n, 1u << 16))));
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex m;
  auto body = [&] {
    init();
    try {
      for (size_t i; (i = next.fetch_add(1)) < n;) fn(i);
    } catch (...) {
      std::lock_guard<std::mutex> l(m);
      if (!error) error = std::current_exception();
      next = n;
    }
  };
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < threads; ++k) pool.emplace_back(body);
  body();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace radatlas
