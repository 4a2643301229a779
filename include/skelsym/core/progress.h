#pragma once
/// \file
/// Progress reporting. The library never prints: long steps call a user callback instead, and
/// the tools decide what to show (a line on stderr, nothing under --quiet).

#include <functional>
#include <string_view>

namespace skelsym {

/// Called with a stage name ("repair", "skeleton", "sdf", ...) and the fraction done in [0, 1].
/// A stage is announced with 0 when it starts and 1 when it ends; in between only where cheap.
using ProgressCallback = std::function<void(std::string_view stage, double fraction)>;

/// Calls `cb` if it is set.
inline void report_progress(const ProgressCallback& cb, std::string_view stage, double fraction) {
  if (cb) cb(stage, fraction);
}

}  // namespace skelsym
