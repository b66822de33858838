#include "pose6d/evaluate/report.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "pose6d/evaluate/plot.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/io/json_file.hpp"

namespace pose6d::evaluate {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A number, or null for NaN and infinities (JSON has neither).
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json numbers(const std::vector<double>& values) {
  json a = json::array();
  for (double v : values) a.push_back(number(v));
  return a;
}

json scores_json(const Scores& s) {
  json j;
  j["obj_id"] = s.obj_id;
  j["targets"] = s.targets;
  j["estimates"] = s.estimates;
  j["average_recall_mssd"] = number(s.mssd.average_recall());
  j["recalls_mssd"] = numbers(s.mssd.recalls());
  j["average_recall_mspd"] = number(s.mspd.average_recall());
  j["recalls_mspd"] = numbers(s.mspd.recalls());
  if (!s.vsd.thresholds.empty()) {
    j["average_recall_vsd"] = number(s.vsd.average_recall());
    j["recalls_vsd"] = numbers(s.vsd.recalls());
  }
  j["add_s_accuracy"] = number(s.add_s_accuracy);
  j["add_s_curve_recalls"] = numbers(s.add_s.recalls());
  j["cm_deg_accuracy"] = number(s.cm_deg_accuracy);
  j["adds_auc"] = number(s.adds_auc);
  j["median_rotation_error_deg"] = number(s.median_rotation_deg);
  j["median_translation_error_m"] = number(s.median_translation_m);
  return j;
}

json parameters_json(const EvaluationParams& p) {
  json j;
  j["split"] = p.split;
  j["targets_path"] = p.targets_path;
  j["visib_gt_min"] = p.visib_gt_min;
  j["shard"] = p.shard.text();  // "1/1": every target
  j["max_symmetry_step"] = p.max_symmetry_step;
  j["mssd_thresholds"] = numbers(p.mssd_thresholds);
  j["mspd_thresholds_px"] = numbers(p.mspd_thresholds_px);
  j["vsd_delta_m"] = p.vsd.delta_m;
  j["vsd_taus"] = numbers(p.vsd.taus);
  j["vsd_thresholds"] = numbers(p.vsd_thresholds);
  j["add_s_threshold"] = p.add_s_threshold;
  j["add_s_curve_thresholds"] = numbers(p.add_s_curve);
  j["adds_auc_max_m"] = p.adds_auc_max_m;
  j["cm_deg_max_translation_m"] = p.cm_deg.max_translation_m;
  j["cm_deg_max_rotation_deg"] = p.cm_deg.max_rotation_deg;
  return j;
}

json outcome_json(const TargetOutcome& o) {
  json j;
  j["scene_id"] = o.scene_id;
  j["im_id"] = o.im_id;
  j["obj_id"] = o.obj_id;
  j["gt_index"] = o.gt_index;
  j["visib_fract"] = o.visib_fract;
  j["line"] = o.line == 0 ? json(nullptr) : json(o.line);
  j["mssd_m"] = number(o.mssd_m);
  j["mspd_px"] = number(o.mspd_px);
  j["add_s_m"] = number(o.add_s_m);
  j["adds_m"] = number(o.adds_m);
  j["rotation_error_deg"] = number(o.rotation_deg);
  j["translation_error_m"] = number(o.translation_m);
  j["cm_deg"] = o.cm_deg;
  return j;
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  std::array<char, 48> text{};
  std::snprintf(text.data(), text.size(), "%.*f", decimals, v);
  return text.data();
}

std::string object_name(int obj_id) { return obj_id == 0 ? "all" : "obj " + std::to_string(obj_id); }

// The rows of the per-object table: the objects with targets, then all.
std::vector<const Scores*> table_rows(const Evaluation& ev) {
  std::vector<const Scores*> rows;
  for (const Scores& s : ev.per_object) {
    if (s.targets > 0) rows.push_back(&s);
  }
  rows.push_back(&ev.overall);
  return rows;
}

// Curve points (0, 0) and then (threshold, recall): with errors >= 0 and "strictly below", nothing
// is correct at threshold 0.
PlotSeries curve_series(const Scores& s, const RecallCurve& curve, double x_scale) {
  PlotSeries series;
  series.label = object_name(s.obj_id);
  series.emphasised = s.obj_id == 0;
  series.x.push_back(0.0);
  series.y.push_back(0.0);
  const std::vector<double> recalls = curve.recalls();
  for (std::size_t k = 0; k < recalls.size(); ++k) {
    series.x.push_back(curve.thresholds[k] * x_scale);
    series.y.push_back(recalls[k]);
  }
  return series;
}

// Per-object series in the table's order (objects with targets, then all).
template <class Make>
std::vector<PlotSeries> per_object_series(const Evaluation& ev, Make make) {
  std::vector<PlotSeries> series;
  for (const Scores* s : table_rows(ev)) series.push_back(make(*s));
  return series;
}

std::vector<double> outcome_values(const Evaluation& ev, int obj_id, double TargetOutcome::*field) {
  std::vector<double> values;
  for (const TargetOutcome& o : ev.outcomes) {
    if (obj_id == 0 || o.obj_id == obj_id) values.push_back(o.*field);
  }
  return values;
}

// Counts of the finite values in bins [k w, (k + 1) w), the last bin also holding everything beyond.
PlotSeries histogram(const std::vector<double>& values, double width, int bins, double scale) {
  PlotSeries series;
  series.label = "all";
  std::vector<double> counts(static_cast<std::size_t>(bins), 0.0);
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    const int k = std::min(bins - 1, static_cast<int>(std::floor(v * scale / width)));
    counts[static_cast<std::size_t>(std::max(k, 0))] += 1.0;
  }
  for (int k = 0; k < bins; ++k) {
    series.x.push_back(k * width);
    series.y.push_back(counts[static_cast<std::size_t>(k)]);
  }
  return series;
}

double highest(const PlotSeries& s) {
  double m = 1.0;
  for (double y : s.y) m = std::max(m, y);
  return m * 1.1;
}

std::vector<std::string> write_plots(const Evaluation& ev, const fs::path& dir) {
  const EvaluationParams& p = ev.params;
  std::vector<std::string> files;
  const auto write = [&](const std::string& name, const std::vector<PlotPanel>& panels) {
    const std::string path = (dir / name).string();
    write_plot_png(path, panels);
    files.push_back(path);
  };

  PlotPanel add_s;
  add_s.title = "ADD(-S) accuracy (ADD-S for symmetric objects)";
  add_s.x_label = "threshold / object diameter";
  add_s.y_label = "accuracy (fraction of targets)";
  add_s.x_max = p.add_s_curve.empty() ? 0.5 : p.add_s_curve.back();
  add_s.series = per_object_series(ev, [&](const Scores& s) { return curve_series(s, s.add_s, 1.0); });
  write("accuracy_add_s.png", {add_s});

  if (p.adds_auc) {
    PlotPanel adds;
    adds.title = "ADD-S accuracy, AUC up to " + fixed(100.0 * p.adds_auc_max_m, 0) + " cm";
    adds.x_label = "threshold (cm)";
    adds.y_label = "accuracy (fraction of targets)";
    adds.x_max = 100.0 * p.adds_auc_max_m;
    adds.series = per_object_series(ev, [&](const Scores& s) {
      PlotSeries series;
      series.label = object_name(s.obj_id) + "  AUC " + fixed(s.adds_auc, 3);
      series.emphasised = s.obj_id == 0;
      const std::vector<double> errors = outcome_values(ev, s.obj_id, &TargetOutcome::adds_m);
      for (int k = 0; k <= 100; ++k) {
        const double t = p.adds_auc_max_m * k / 100.0;
        series.x.push_back(100.0 * t);
        series.y.push_back(accuracy_below(errors, t));
      }
      return series;
    });
    write("accuracy_adds_cm.png", {adds});
  }

  PlotPanel mssd;
  mssd.title = "BOP recall, MSSD (AR " + fixed(ev.bop19_average_recall_mssd, 4) + ")";
  mssd.x_label = "threshold / object diameter";
  mssd.y_label = "recall";
  mssd.x_max = p.mssd_thresholds.empty() ? 0.5 : p.mssd_thresholds.back();
  mssd.series = per_object_series(ev, [&](const Scores& s) { return curve_series(s, s.mssd, 1.0); });
  PlotPanel mspd;
  mspd.title = "BOP recall, MSPD (AR " + fixed(ev.bop19_average_recall_mspd, 4) + ")";
  mspd.x_label = "threshold (pixels at image width 640)";
  mspd.y_label = "recall";
  mspd.x_max = p.mspd_thresholds_px.empty() ? 50.0 : p.mspd_thresholds_px.back();
  mspd.series = per_object_series(ev, [&](const Scores& s) { return curve_series(s, s.mspd, 1.0); });
  write("recall_mssd_mspd.png", {mssd, mspd});

  PlotPanel rotation;
  rotation.kind = PlotPanel::Kind::bars;
  rotation.title = "Rotation error of the targets (last bin: 87 deg and more)";
  rotation.x_label = "rotation error (degrees)";
  rotation.y_label = "targets";
  rotation.bar_width = 3.0;
  rotation.x_max = 90.0;
  rotation.series = {histogram(outcome_values(ev, 0, &TargetOutcome::rotation_deg), 3.0, 30, 1.0)};
  rotation.y_max = highest(rotation.series[0]);
  PlotPanel translation;
  translation.kind = PlotPanel::Kind::bars;
  translation.title = "Translation error of the targets (last bin: 96 mm and more)";
  translation.x_label = "translation error (mm)";
  translation.y_label = "targets";
  translation.bar_width = 4.0;
  translation.x_max = 100.0;
  translation.series = {histogram(outcome_values(ev, 0, &TargetOutcome::translation_m), 4.0, 25, 1000.0)};
  translation.y_max = highest(translation.series[0]);
  write("error_histograms.png", {rotation, translation});
  return files;
}

std::string markdown(const Evaluation& ev, const std::vector<std::string>& plots) {
  const EvaluationParams& p = ev.params;
  std::string md = "# Pose evaluation: " + fs::path(ev.results_path).filename().string() + "\n\n";
  md += "- results: `" + ev.results_path + "` (" + std::to_string(ev.rows) +
        " rows: " + std::to_string(ev.rows_evaluated) + " evaluated, " + std::to_string(ev.rows_not_evaluated) +
        " not, being beyond a target's inst_count or not for a target)\n";
  md += "- dataset: `" + ev.dataset_root + "`, split `" + p.split + "`, targets `" +
        (p.targets_path.empty() ? "test_targets_bop19.json" : p.targets_path) + "` (" +
        std::to_string(ev.overall.targets) + " ground-truth instances to find, visib_gt_min " +
        fixed(p.visib_gt_min, 2) + ")\n\n";

  md +=
      "## BOP Challenge 2019 scores\n\nComputed as the BOP toolkit's scripts/eval_bop19_pose.py computes them "
      "(see docs/evaluation.md).\n\n| score | value |\n|---|---|\n";
  const auto optional = [](const std::optional<double>& v) { return v ? fixed(*v, 4) : std::string("not computed"); };
  md += "| bop19_average_recall | " + optional(ev.bop19_average_recall) + " |\n";
  md += "| bop19_average_recall_vsd | " + optional(ev.bop19_average_recall_vsd) + " |\n";
  md += "| bop19_average_recall_mssd | " + fixed(ev.bop19_average_recall_mssd, 4) + " |\n";
  md += "| bop19_average_recall_mspd | " + fixed(ev.bop19_average_recall_mspd, 4) + " |\n";
  md += "| bop19_average_time_per_image | " +
        (ev.bop19_average_time_per_image < 0 ? std::string("unknown")
                                             : fixed(ev.bop19_average_time_per_image, 3) + " s") +
        " |\n\n";
  if (!ev.bop19_average_recall_vsd) md += "VSD not computed: " + ev.vsd_reason + ".\n\n";

  md +=
      "## Per object\n\n"
      "| object | targets | estimates | AR MSSD | AR MSPD | ADD(-S) < " +
      fixed(p.add_s_threshold, 2) + " d | " + fixed(100 * p.cm_deg.max_translation_m, 0) + " cm " +
      fixed(p.cm_deg.max_rotation_deg, 0) + " deg | AUC ADD-S " + fixed(100 * p.adds_auc_max_m, 0) +
      " cm | median rotation (deg) | median translation (mm) |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Scores* s : table_rows(ev)) {
    md += "| " + object_name(s->obj_id) + " | " + std::to_string(s->targets) + " | " + std::to_string(s->estimates) +
          " | " + fixed(s->mssd.average_recall(), 4) + " | " + fixed(s->mspd.average_recall(), 4) + " | " +
          fixed(s->add_s_accuracy, 4) + " | " + fixed(s->cm_deg_accuracy, 4) + " | " + fixed(s->adds_auc, 4) + " | " +
          fixed(s->median_rotation_deg, 2) + " | " + fixed(1000.0 * s->median_translation_m, 1) + " |\n";
  }
  md +=
      "\nAccuracies and recalls count each ground-truth instance to find once (the BOP toolkit's greedy "
      "matching per threshold); the AUC and the medians use the estimate paired with each instance "
      "(the matching without threshold), the medians over the instances that have one.\n\n## Plots\n\n";
  for (const std::string& plot : plots) {
    const std::string name = fs::path(plot).filename().string();
    md += "![" + name + "](" + name + ")\n\n";
  }
  md += "## Warnings\n\n";
  if (ev.warnings.empty()) md += "None.\n";
  for (const std::string& w : ev.warnings) md += "- " + w + "\n";
  return md;
}

}  // namespace

ReportFiles write_report(const Evaluation& ev, const std::string& out_dir) {
  std::error_code error;
  fs::create_directories(out_dir, error);
  if (error || !fs::is_directory(out_dir)) throw IoError(out_dir, "cannot create the output folder");
  const fs::path dir(out_dir);
  ReportFiles files;

  json j;
  j["bop19_average_recall"] = ev.bop19_average_recall ? number(*ev.bop19_average_recall) : json(nullptr);
  j["bop19_average_recall_vsd"] = ev.bop19_average_recall_vsd ? number(*ev.bop19_average_recall_vsd) : json(nullptr);
  j["bop19_average_recall_mssd"] = number(ev.bop19_average_recall_mssd);
  j["bop19_average_recall_mspd"] = number(ev.bop19_average_recall_mspd);
  j["bop19_average_time_per_image"] = ev.bop19_average_time_per_image;
  if (!ev.bop19_average_recall_vsd) j["vsd_not_computed"] = ev.vsd_reason;
  j["dataset"] = ev.dataset_root;
  j["results"] = ev.results_path;
  j["counts"] = {{"rows", ev.rows},
                 {"rows_evaluated", ev.rows_evaluated},
                 {"rows_not_evaluated", ev.rows_not_evaluated},
                 {"targets", ev.overall.targets}};
  j["parameters"] = parameters_json(ev.params);
  j["overall"] = scores_json(ev.overall);
  json per_object = json::object();
  for (const Scores& s : ev.per_object) per_object[std::to_string(s.obj_id)] = scores_json(s);
  j["per_object"] = per_object;
  json targets = json::array();
  for (const TargetOutcome& o : ev.outcomes) targets.push_back(outcome_json(o));
  j["targets"] = targets;
  j["warnings"] = ev.warnings;
  files.scores_json = (dir / "scores.json").string();
  io::write_json_file(files.scores_json, j, 2);

  files.plots = write_plots(ev, dir);
  files.report_md = (dir / "report.md").string();
  std::ofstream md(files.report_md, std::ios::binary);
  md << markdown(ev, files.plots);
  if (!md) throw IoError(files.report_md, "cannot write the report");
  return files;
}

std::string summary_table(const Evaluation& ev) {
  std::string out;
  std::array<char, 256> line{};
  const auto optional = [](const std::optional<double>& v) { return v ? fixed(*v, 4) : std::string("n/a"); };
  std::snprintf(line.data(), line.size(), "rows %ld (evaluated %ld), targets %ld\n", ev.rows, ev.rows_evaluated,
                ev.overall.targets);
  out += line.data();
  out += "bop19_average_recall_mssd    " + fixed(ev.bop19_average_recall_mssd, 4) + "\n";
  out += "bop19_average_recall_mspd    " + fixed(ev.bop19_average_recall_mspd, 4) + "\n";
  out += "bop19_average_recall_vsd     " + optional(ev.bop19_average_recall_vsd) +
         (ev.bop19_average_recall_vsd ? "" : "  (" + ev.vsd_reason + ")") + "\n";
  out += "bop19_average_recall         " + optional(ev.bop19_average_recall) + "\n";
  out += "bop19_average_time_per_image " +
         (ev.bop19_average_time_per_image < 0 ? std::string("unknown")
                                              : fixed(ev.bop19_average_time_per_image, 3) + " s") +
         "\n\n";
  std::snprintf(line.data(), line.size(), "%-8s %7s %7s %7s %7s %8s %8s %8s %8s %8s\n", "object", "targets", "AR_MSSD",
                "AR_MSPD", "ADD(-S)", "cm_deg", "AUC_ADDS", "med_deg", "med_mm", "rows");
  out += line.data();
  for (const Scores* s : table_rows(ev)) {
    std::snprintf(
        line.data(), line.size(), "%-8s %7ld %7s %7s %7s %8s %8s %8s %8s %8ld\n", object_name(s->obj_id).c_str(),
        s->targets, fixed(s->mssd.average_recall(), 4).c_str(), fixed(s->mspd.average_recall(), 4).c_str(),
        fixed(s->add_s_accuracy, 4).c_str(), fixed(s->cm_deg_accuracy, 4).c_str(), fixed(s->adds_auc, 4).c_str(),
        fixed(s->median_rotation_deg, 2).c_str(), fixed(1000.0 * s->median_translation_m, 1).c_str(), s->estimates);
    out += line.data();
  }
  for (const std::string& w : ev.warnings) out += "warning: " + w + "\n";
  return out;
}

}  // namespace pose6d::evaluate
