// One wall-clock timer for every stage's timings (reports only: never written into outputs that
// must be byte-identical).
#pragma once
#include <chrono>

namespace radatlas {

using Clock = std::chrono::steady_clock;

/// Seconds elapsed since `start` (steady clock). Cost: one clock read.
inline double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

}  // namespace radatlas
