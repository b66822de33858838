#pragma once
// From pose errors to scores: the BOP toolkit's greedy matching of estimates to ground truth
// (bop_toolkit_lib/pose_matching.py), recall and its average over thresholds (score.py,
// scripts/eval_bop19_pose.py), and the accuracy statistics of [Deep3DPose] and [DGLL] (accuracy below a
// threshold, accuracy-vs-threshold curves, the area under the ADD-S curve, median errors).
#include <array>
#include <cstddef>
#include <vector>

namespace pose6d::evaluate {

// The error of one estimate against one ground-truth instance: one element for most errors, two
// for the n cm / n degree criterion (rotation, translation). A threshold has the same shape.
using ErrorValue = std::array<double, 2>;
struct MatchThreshold {
  ErrorValue limit{0.0, 0.0};
  int elements = 1;  // 1 or 2: how many elements of ErrorValue count
};

// Greedy matching of the estimates of one object in one image to its ground-truth instances
// (pose_matching.match_poses): the estimates are visited in decreasing score (a stable sort, so
// equal scores keep their given order, as Python's sorted); each takes, among the valid ground truths
// not matched yet, the one with the smallest error whose every element is strictly below the
// threshold (the first in index order on ties). errors[e][g] is estimate e against ground truth g.
// Returns, for each ground truth, the index of the estimate matched to it, or -1.
std::vector<int> match_poses(const std::vector<double>& scores, const std::vector<std::vector<ErrorValue>>& errors,
                             const std::vector<bool>& gt_valid, const MatchThreshold& threshold);

// numpy.mean of float64 values: numpy's pairwise summation (blocks of up to 128 summed with eight
// accumulators, larger arrays split in halves at multiples of 8) divided by the count. The BOP
// toolkit averages recalls with numpy.mean; another order changes the last bits (the MegaPose LM-O
// MSPD recalls: numpy 0.6067128027681661, the toolkit's official value; left to right ...662).
// NaN for no values (numpy warns and returns NaN).
double numpy_mean(const std::vector<double>& values);

// Recall at each threshold of a list: true positives over targets (score.calc_recall: 0 when there
// are no targets).
struct RecallCurve {
  std::vector<double> thresholds;    // in the error's unit (a fraction of the diameter, pixels, ...)
  std::vector<long> true_positives;  // one per threshold
  long targets = 0;

  std::vector<double> recalls() const;
  // The mean of recalls() as numpy.mean takes it: BOP's average recall (AR) of one error type.
  double average_recall() const;
};

// Statistics over one error per target (missing estimates as +infinity):
// - the fraction of targets whose error is strictly below `threshold` ([Deep3DPose] eq. 4.2 - 4.3 counts
//   d <= tau; BOP and [DGLL] count "less than", as here);
double accuracy_below(const std::vector<double>& errors, double threshold);
// - the area under the accuracy-vs-threshold curve from 0 to max_threshold, normalised to [0, 1]
//   (PoseCNN's AUC of ADD-S up to 10 cm), computed exactly: the curve is the fraction of errors
//   below t, so its integral is the mean over targets of max(0, max_threshold - e) / max_threshold;
double area_under_accuracy(const std::vector<double>& errors, double max_threshold);
// - the median of the finite values (numpy.median: the mean of the two middle values for an even
//   count), NaN when there is none ([DGLL] Table IV reports median rotation and translation errors).
double median_of_finite(const std::vector<double>& values);

}  // namespace pose6d::evaluate
