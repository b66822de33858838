#include "learning_curves.hpp"

#include <algorithm>
#include <cmath>

#include "pose6d/evaluate/plot.hpp"

namespace pose6d::learn::detail {

void write_learning_curves(const std::string& path, const std::vector<EpochReport>& epochs, const std::string& metric) {
  if (epochs.empty()) return;
  evaluate::PlotPanel loss;
  loss.title = "loss";
  loss.x_label = "epoch";
  loss.y_label = "mean loss";
  evaluate::PlotSeries train{"train", {}, {}, true}, validation{"validation", {}, {}, false};
  evaluate::PlotSeries train_metric{"train", {}, {}, true}, validation_metric{"validation", {}, {}, false};
  double loss_max = 0, metric_max = 0;
  for (const EpochReport& r : epochs) {
    const double x = r.epoch;
    train.x.push_back(x);
    train.y.push_back(r.train_loss);
    validation.x.push_back(x);
    validation.y.push_back(r.validation_loss);
    loss_max = std::max({loss_max, r.train_loss, r.validation_loss});
    // Accuracy where the task has one (classify, sign), else the validation error (cm, degrees).
    const bool accuracy = !std::isnan(r.validation_accuracy);
    if (accuracy && !std::isnan(r.train_accuracy)) {
      train_metric.x.push_back(x);
      train_metric.y.push_back(r.train_accuracy);
    }
    validation_metric.x.push_back(x);
    validation_metric.y.push_back(accuracy ? r.validation_accuracy : r.validation_error);
    metric_max = std::max(metric_max, accuracy ? 1.0 : r.validation_error);
  }
  loss.x_min = epochs.front().epoch - 1;
  loss.x_max = epochs.back().epoch;
  loss.y_max = loss_max > 0 && std::isfinite(loss_max) ? 1.05 * loss_max : 1.0;
  loss.series = {train, validation};
  evaluate::PlotPanel second = loss;
  second.title = metric;
  second.y_label = metric;
  second.y_max = metric_max > 0 && std::isfinite(metric_max) ? 1.05 * metric_max : 1.0;
  second.series.clear();
  if (!train_metric.x.empty()) second.series.push_back(train_metric);
  second.series.push_back(validation_metric);
  evaluate::write_plot_png(path, {loss, second});
}

}  // namespace pose6d::learn::detail
