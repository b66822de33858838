// core's Stopwatch against a steady_clock reading taken around it and a known sleep.
#include "pose6d/core/stopwatch.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

using namespace pose6d;

TEST(Stopwatch, MeasuresTheTimeSinceItStarted) {
  const auto outer_start = std::chrono::steady_clock::now();
  const Stopwatch watch;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // sleeps at least 20 ms
  const double ms = watch.ms();
  const double outer_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - outer_start).count();
  EXPECT_GE(ms, 20.0);
  EXPECT_LE(ms, outer_ms);  // the stopwatch started after, and was read before, the outer clock
  EXPECT_NEAR(watch.seconds(), watch.ms() / 1000.0, 1e-3);
}

TEST(Stopwatch, RestartStartsFromZero) {
  Stopwatch watch;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const double before = watch.ms();
  watch.restart();
  const double after = watch.ms();
  EXPECT_GE(before, 20.0);
  EXPECT_GE(after, 0.0);
  EXPECT_LT(after, before);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_GE(watch.ms(), 5.0);
}
