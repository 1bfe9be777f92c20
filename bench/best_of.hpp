// The wall-clock timing of the --convert and --maths rows: the best of a few runs of a call.
#pragma once

#include <algorithm>
#include <chrono>
#include <functional>

namespace bench {

// Seconds on the steady clock.
inline double seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The shortest of `reps` timings of f, in seconds.
inline double best(int reps, const std::function<void()>& f) {
  double t = 1e30;
  for (int r = 0; r < reps; ++r) {
    const double s = seconds();
    f();
    t = std::min(t, seconds() - s);
  }
  return t;
}

}  // namespace bench
