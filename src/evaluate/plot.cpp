#include "pose6d/evaluate/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pose6d/core/error.hpp"

namespace pose6d::evaluate {

namespace {

constexpr int kPanelWidth = 640;
constexpr int kPanelHeight = 480;
// Plot area inside a panel: room for the title above, tick labels and axis labels left and below.
constexpr int kLeft = 70, kRight = 20, kTop = 40, kBottom = 55;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kBlack(0, 0, 0), kGrey(200, 200, 200), kWhite(255, 255, 255);

// Ten distinguishable colours (matplotlib's "tab10", BGR); series cycle through them.
const std::array<cv::Scalar, 10> kPalette = {
    cv::Scalar(180, 119, 31),  cv::Scalar(14, 127, 255), cv::Scalar(44, 160, 44),   cv::Scalar(40, 39, 214),
    cv::Scalar(189, 103, 148), cv::Scalar(75, 86, 140),  cv::Scalar(194, 119, 227), cv::Scalar(127, 127, 127),
    cv::Scalar(34, 189, 188),  cv::Scalar(207, 190, 23)};

// A "nice" tick step giving about `count` ticks over `range` (1, 2 or 5 times a power of ten).
double tick_step(double range, int count) {
  const double raw = range / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (raw <= m * power) return m * power;
  }
  return 10.0 * power;
}

std::string tick_label(double v, double step) {
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%.*f", decimals, v + 0.0);  // + 0.0: no "-0"
  return text.data();
}

void put_text(cv::Mat& image, const std::string& text, cv::Point origin, double scale, const cv::Scalar& color,
              int thickness = 1) {
  cv::putText(image, text, origin, kFont, scale, color, thickness, cv::LINE_AA);
}

cv::Size text_size(const std::string& text, double scale, int thickness = 1) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, thickness, &baseline);
}

// Text turned 90 degrees anticlockwise, centred at `centre` (the y-axis label).
void put_vertical_text(cv::Mat& image, const std::string& text, cv::Point centre, double scale) {
  const cv::Size size = text_size(text, scale);
  cv::Mat strip(size.height + 8, size.width + 4, image.type(), kWhite);
  put_text(strip, text, {2, size.height + 2}, scale, kBlack);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect where(centre.x - turned.cols / 2, centre.y - turned.rows / 2, turned.cols, turned.rows);
  const cv::Rect inside = where & cv::Rect(0, 0, image.cols, image.rows);
  turned(cv::Rect(inside.x - where.x, inside.y - where.y, inside.width, inside.height)).copyTo(image(inside));
}

void draw_panel(cv::Mat& image, const cv::Rect& panel, const PlotPanel& spec) {
  const cv::Rect area(panel.x + kLeft, panel.y + kTop, panel.width - kLeft - kRight, panel.height - kTop - kBottom);
  const auto to_px = [&](double x, double y) {
    const double fx = (x - spec.x_min) / (spec.x_max - spec.x_min);
    const double fy = (y - spec.y_min) / (spec.y_max - spec.y_min);
    return cv::Point2d(area.x + fx * area.width, area.y + area.height - fy * area.height);
  };

  // Grid, ticks and tick labels.
  const double xs = tick_step(spec.x_max - spec.x_min, 8);
  for (double x = std::ceil(spec.x_min / xs - 1e-9) * xs; x <= spec.x_max + 1e-9 * xs; x += xs) {
    const cv::Point top = to_px(x, spec.y_max), bottom = to_px(x, spec.y_min);
    cv::line(image, top, bottom, kGrey, 1, cv::LINE_AA);
    const std::string label = tick_label(x, xs);
    put_text(image, label, {bottom.x - text_size(label, 0.4).width / 2, bottom.y + 18}, 0.4, kBlack);
  }
  const double ys = tick_step(spec.y_max - spec.y_min, 5);
  for (double y = std::ceil(spec.y_min / ys - 1e-9) * ys; y <= spec.y_max + 1e-9 * ys; y += ys) {
    const cv::Point left = to_px(spec.x_min, y), right = to_px(spec.x_max, y);
    cv::line(image, left, right, kGrey, 1, cv::LINE_AA);
    const std::string label = tick_label(y, ys);
    put_text(image, label, {left.x - text_size(label, 0.4).width - 6, left.y + 5}, 0.4, kBlack);
  }
  cv::rectangle(image, area, kBlack, 1);

  // Data, clipped to the plot area.
  cv::Mat view = image(area);
  const cv::Point2d offset(area.x, area.y);
  for (std::size_t s = 0; s < spec.series.size(); ++s) {
    const PlotSeries& series = spec.series[s];
    const cv::Scalar color = series.emphasised ? kBlack : kPalette[s % kPalette.size()];
    if (spec.kind == PlotPanel::Kind::bars) {
      for (std::size_t i = 0; i < series.x.size(); ++i) {
        const cv::Point2d a = to_px(series.x[i], spec.y_min) - offset;
        const cv::Point2d b = to_px(series.x[i] + spec.bar_width, std::min(series.y[i], spec.y_max)) - offset;
        cv::rectangle(view, cv::Point(a + cv::Point2d(1, 0)), cv::Point(b - cv::Point2d(1, 0)), color, cv::FILLED);
      }
      continue;
    }
    std::vector<cv::Point> polyline;
    for (std::size_t i = 0; i < series.x.size(); ++i) polyline.emplace_back(to_px(series.x[i], series.y[i]) - offset);
    cv::polylines(view, polyline, false, color, series.emphasised ? 3 : 2, cv::LINE_AA);
  }

  // Title, axis labels, legend.
  put_text(image, spec.title, {panel.x + (panel.width - text_size(spec.title, 0.55, 1).width) / 2, panel.y + 26}, 0.55,
           kBlack, 1);
  put_text(image, spec.x_label,
           {area.x + (area.width - text_size(spec.x_label, 0.45).width) / 2, panel.y + panel.height - 12}, 0.45,
           kBlack);
  put_vertical_text(image, spec.y_label, {panel.x + 16, area.y + area.height / 2}, 0.45);
  std::size_t widest = 0;
  for (const PlotSeries& series : spec.series)
    widest = std::max<std::size_t>(widest, text_size(series.label, 0.4).width);
  if (spec.series.size() < 2) return;
  const int row = 17;
  const cv::Rect box(area.x + area.width - static_cast<int>(widest) - 46,
                     area.y + area.height - row * static_cast<int>(spec.series.size()) - 10,
                     static_cast<int>(widest) + 40, row * static_cast<int>(spec.series.size()) + 6);
  cv::rectangle(image, box, kWhite, cv::FILLED);
  cv::rectangle(image, box, kBlack, 1);
  for (std::size_t s = 0; s < spec.series.size(); ++s) {
    const cv::Scalar color = spec.series[s].emphasised ? kBlack : kPalette[s % kPalette.size()];
    const int y = box.y + 14 + row * static_cast<int>(s);
    cv::line(image, {box.x + 6, y - 4}, {box.x + 28, y - 4}, color, spec.series[s].emphasised ? 3 : 2, cv::LINE_AA);
    put_text(image, spec.series[s].label, {box.x + 34, y}, 0.4, kBlack);
  }
}

}  // namespace

void write_plot_png(const std::string& path, const std::vector<PlotPanel>& panels) {
  cv::Mat image(kPanelHeight, kPanelWidth * static_cast<int>(std::max<std::size_t>(panels.size(), 1)), CV_8UC3, kWhite);
  for (std::size_t i = 0; i < panels.size(); ++i) {
    draw_panel(image, cv::Rect(kPanelWidth * static_cast<int>(i), 0, kPanelWidth, kPanelHeight), panels[i]);
  }
  bool written = false;
  try {
    written = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw IoError(path, std::string("cannot write the PNG: ") + e.what());
  }
  if (!written) throw IoError(path, "cannot write the PNG");
}

}  // namespace pose6d::evaluate
