#pragma once
// Writing an Evaluation out: scores.json (every figure, the BOP ones under the toolkit's names), a
// markdown report, PNG plots, and the summary table the CLI prints.
#include <string>
#include <vector>

#include "pose6d/evaluate/bop_evaluation.hpp"

namespace pose6d::evaluate {

struct ReportFiles {
  std::string scores_json;         // scores.json
  std::string report_md;           // report.md
  std::vector<std::string> plots;  // the PNG files
};

// Creates out_dir if needed and writes into it:
// - scores.json: bop19_average_recall_mssd, bop19_average_recall_mspd, bop19_average_recall_vsd,
//   bop19_average_recall (null without VSD) and bop19_average_time_per_image as the toolkit's
//   scores_bop19.json names them, then the counts, the parameters, "overall" and "per_object"
//   figures (recalls per threshold, accuracies, AUC, medians; metres, pixels, degrees), the
//   per-target outcomes and the warnings. Infinite or NaN values are written as null.
// - report.md: the tables and the plots;
// - accuracy_add_s.png (ADD(-S) accuracy vs threshold / diameter, [Deep3DPose] Figures 4.5-4.6),
//   accuracy_adds_cm.png (ADD-S accuracy vs threshold in cm, its AUC), recall_mssd_mspd.png (BOP
//   recall vs threshold), error_histograms.png (rotation and translation errors of the targets).
// Throws IoError when a file cannot be written.
ReportFiles write_report(const Evaluation& evaluation, const std::string& out_dir);

// A plain-text table of the BOP figures and the per-object accuracies.
std::string summary_table(const Evaluation& evaluation);

}  // namespace pose6d::evaluate
