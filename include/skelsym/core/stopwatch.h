#pragma once
/// \file
/// Wall-clock timing for the per-stage timings that result structs carry.

#include <chrono>

namespace skelsym {

/// Measures seconds since construction or the last `restart()`.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  void restart() { start_ = std::chrono::steady_clock::now(); }
  [[nodiscard]] double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace skelsym
