#pragma once
// Line charts and bar charts as PNG files, for the evaluation report and the learn stage's learning
// curves (OpenCV draws them, inside plot.cpp only: this header is OpenCV-free).
#include <string>
#include <vector>

namespace pose6d::evaluate {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  bool emphasised = false;  // drawn thick and black (e.g. "all objects")
};

struct PlotPanel {
  enum class Kind { lines, bars };
  Kind kind = Kind::lines;
  std::string title;
  std::string x_label;
  std::string y_label;
  double x_min = 0.0, x_max = 1.0;
  double y_min = 0.0, y_max = 1.0;
  // Bars: each series' x are the left edges of equal-width bins of width bar_width, y the heights.
  double bar_width = 1.0;
  std::vector<PlotSeries> series;
};

// Draws the panels side by side (640 x 480 pixels each) and writes a PNG. Throws IoError when the
// file cannot be written.
void write_plot_png(const std::string& path, const std::vector<PlotPanel>& panels);

}  // namespace pose6d::evaluate
