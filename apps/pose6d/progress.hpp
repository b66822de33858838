#pragma once
// The CLI's progress bar: "synth [#########.....................]  45/100 images  3.1 s" on one line
// of stderr, redrawn in place, ended with a newline when done. stdout stays free for results.
#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>

#include "pose6d/core/stopwatch.hpp"

namespace pose6d::cli {

class ProgressBar {
 public:
  // label: the command ("synth"); unit: what is counted ("images"). A disabled bar draws nothing.
  ProgressBar(std::string label, int total, std::string unit, bool enabled = true)
      : label_(std::move(label)), unit_(std::move(unit)), total_(total), enabled_(enabled) {}

  // Redraws with `done` of the total finished; the last call (done == total) ends the line. `note`
  // follows the count (train: "loss 0.412").
  void update(int done, const std::string& note = "") const {
    if (!enabled_) return;
    constexpr int kWidth = 30;
    const int filled = total_ > 0 ? kWidth * std::clamp(done, 0, total_) / total_ : kWidth;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.append(static_cast<std::size_t>(kWidth - filled), '.');
    drawn_ = std::fprintf(stderr, "\r%s [%s] %d/%d %s%s%s  %.1f s", label_.c_str(), bar.c_str(), done, total_,
                          unit_.c_str(), note.empty() ? "" : "  ", note.c_str(), seconds()) - 1;
    if (done >= total_) {
      std::fprintf(stderr, "\n");
      drawn_ = 0;
    }
    std::fflush(stderr);
  }

  // Blanks the bar's line, so that a line printed next does not run on after it; update() redraws.
  void clear() const {
    if (!enabled_ || drawn_ == 0) return;
    std::fprintf(stderr, "\r%*s\r", drawn_, "");
    std::fflush(stderr);
  }

  double seconds() const { return watch_.seconds(); }

 private:
  std::string label_, unit_;
  int total_ = 0;
  bool enabled_ = true;
  mutable int drawn_ = 0;  // characters of the bar on the current line
  Stopwatch watch_;  // started with the bar
};

}  // namespace pose6d::cli
