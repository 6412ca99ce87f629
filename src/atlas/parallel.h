// The atlas stage's one parallel loop: parameterisation of the charts of a round and the packer's
// trial packings both go through it.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace radatlas::atlas {

/// Threads for `requested` (0: the machine's hardware threads, at most `cap`), at least 1.
inline unsigned threadCount(unsigned requested, unsigned cap) {
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  return requested ? requested : std::min(cap, hw);
}

/// Runs fn(i) for every i in [0, n) on up to `threads` threads (the calling one among them), each
/// index exactly once, in no fixed order: fn must write its results per index. The first exception
/// thrown by fn stops the hand-out of further indices and is rethrown here after every thread ends.
template <class Fn> void parallelFor(size_t n, unsigned threads, Fn&& fn) {
  if (n == 0) return;
  threads = std::max(1u, std::min<unsigned>(threads, unsigned(std::min<size_t>(n, 1u << 16))));
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex m;
  auto body = [&] {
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

}  // namespace radatlas::atlas
