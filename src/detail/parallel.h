#pragma once
// A deterministic parallel loop for the library's independent per-item work (rays of the SDF,
// torso bins, limb chains). Each call of `fn(i)` must write only item i's outputs; then the
// results never depend on the thread count or on the threads' timing, which keeps the
// library's byte-for-byte determinism.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace skelsym::detail {

/// `threads` as asked (> 0), or all hardware threads for 0 (at least 1).
inline int resolve_threads(int threads) {
  return threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

/// Calls fn(i) for i in [0, n), on up to resolve_threads(threads) threads taking the next item
/// in turn. Rethrows the exception of the lowest failing item, so that what a caller sees
/// does not depend on the timing either. With one thread (or n ≤ 1) everything runs here.
template <class Fn>
void parallel_for(std::size_t n, int threads, Fn&& fn) {
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(resolve_threads(threads)), n);
  if (workers <= 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::size_t error_item = n;
  std::exception_ptr error;
  auto work = [&]() {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        fn(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (i < error_item) error_item = i, error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (std::size_t t = 1; t < workers; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

/// parallel_for over the chunks [begin, end) of [0, n), `chunk` items each (the last one
/// shorter): for cheap items, whose own scheduling would cost more than they do.
template <class Fn>
void parallel_chunks(std::size_t n, std::size_t chunk, int threads, Fn&& fn) {
  chunk = std::max<std::size_t>(1, chunk);
  parallel_for((n + chunk - 1) / chunk, threads,
               [&](std::size_t c) { fn(c * chunk, std::min(n, (c + 1) * chunk)); });
}

}  // namespace skelsym::detail
