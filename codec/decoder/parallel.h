// Splitting a loop over a few threads (the decoder's transforms, motion compensation and
// text formatting are independent per signal, vertex or line).
#pragma once

#include <algorithm>
#include <cstddef>
#include <functional>
#include <thread>
#include <vector>

#include "codec/coverage/coverage.h"

namespace famc::decoder {

// Threads to use for `threads` (0 = one per hardware thread).
inline int thread_count(int threads) {
  if (threads > 0) return threads;
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(std::min(n, 8u));
}

// Calls fn(begin, end) on consecutive pieces of [0, n), at least `grain` items each, on up
// to `threads` threads (the calling one included); returns when all are done.
inline void parallel_for(size_t n, int threads, size_t grain,
                         const std::function<void(size_t, size_t)>& fn) {
  size_t pieces = std::min(static_cast<size_t>(std::max(threads, 1)), grain ? n / grain : n);
  if (pieces <= 1) {
    if (n) fn(0, n);
    return;
  }
  std::vector<std::thread> pool;
  const size_t step = (n + pieces - 1) / pieces;
  // The workers record coverage where their caller does.
  coverage::Recorder* recorder = coverage::active();
  for (size_t b = step; b < n; b += step)
    pool.emplace_back([&fn, recorder, b, e = std::min(n, b + step)] {
      coverage::Scope scope(recorder);
      fn(b, e);
    });
  fn(0, std::min(n, step));
  for (std::thread& t : pool) t.join();
}

}  // namespace famc::decoder
