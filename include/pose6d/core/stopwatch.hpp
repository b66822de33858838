#pragma once
// The one timer of the project: per-stage timings, benchmark loops and the CLI's progress bar all
// measure wall-clock time the same way, with the monotonic std::chrono::steady_clock (a system clock
// set back during a run would make a time negative).
#include <chrono>

namespace pose6d {

class Stopwatch {
 public:
  // Starts running at construction.
  Stopwatch() : start_(Clock::now()) {}

  // Starts again from zero.
  void restart() { start_ = Clock::now(); }

  // Time since construction or the last restart(): milliseconds and seconds.
  double ms() const { return std::chrono::duration<double, std::milli>(Clock::now() - start_).count(); }
  double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

}  // namespace pose6d
