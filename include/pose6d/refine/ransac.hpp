#pragma once
// A rigid motion from 3D-3D correspondences of which many are wrong: [RANSAC] around the [Kabsch]
// fit (rigid_fit.hpp). Two methods behind one call, chosen by RansacParams::method:
//
//   standard    [RANSAC]: draw a minimal sample (3 pairs), fit, count the pairs within
//               inlier_threshold_m; keep the best; stop once
//                   N = log(1 - confidence) / log(1 - w^3)
//               samples have been drawn, w the best hypothesis' inlier fraction so far (the number
//               of draws after which an all-inlier sample has been seen with that confidence).
//   preemptive  [DGLL] sec. III-D, after [Nister05]: generate a fixed number of
//               hypotheses first, then score all survivors on a growing batch of the (shuffled)
//               correspondences, preemptive_batch more each round, and drop the worse half each
//               round until one is left. The cost is fixed in advance (about 2 x hypotheses x batch
//               residuals), which suits a frame-rate budget.
//
// Both then refit the winner on all its inliers, and again on the inliers of the refit pose until
// that set stops changing (at most refit_rounds fits), and report the inliers of the final pose.
//
// Samples are screened before they are fitted, as [DGLL] screens theirs: the three source points
// must be at least min_sample_distance_m apart (and the fit refuses collinear ones), and a rigid
// motion keeps distances, so each pair's source distance must match its target distance within
// 2 inlier_threshold_m (our choice: it rejects most samples holding an outlier for three
// subtractions, before any fit). A screened-out draw still counts as a draw in N.
//
// Determinism: hypothesis i's sample comes from its own random stream, seeded by (seed, i), and
// hypotheses are scored in blocks of a fixed size whatever the thread count, the best chosen by
// (inlier count, then the lower sum of squared inlier residuals, then the lower i). The same input,
// parameters and seed give the same pose, bit for bit, for any `threads`.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "pose6d/refine/rigid_fit.hpp"

namespace pose6d::refine {

enum class RansacMethod { standard, preemptive };
const char* ransac_method_name(RansacMethod method);  // "standard", "preemptive"

struct RansacParams {
  RansacMethod method = RansacMethod::standard;
  // A pair is an inlier when |T s - d| <= this, metres. 1 cm: [DGLL]'s sample spacing, and a few
  // times the Kinect's depth noise at 1 m plus a LINEMOD model's offset. > 0.
  double inlier_threshold_m = 0.01;
  // Sample screening: the three source points at least this far apart, metres ([DGLL]: 1 cm). >= 0.
  double min_sample_distance_m = 0.01;
  std::uint64_t seed = 1;  // the same seed gives the same result
  int threads = 1;         // worker threads scoring hypotheses; 1..256 (the result does not depend on it)

  // standard
  int max_iterations = 10000;  // samples drawn at most (screened-out ones included); >= 1
  // The probability of having drawn one all-inlier sample when the adaptive stop ends the search, in
  // (0, 1). 0.999: 6905 draws at 90 % outliers, 52 at 50 %.
  double confidence = 0.999;

  // preemptive ([DGLL]: 100 hypotheses, 100 more correspondences scored each round)
  int preemptive_hypotheses = 100;  // hypotheses generated; >= 1
  int preemptive_batch = 100;       // correspondences added to the scored set each round; >= 1
  // Draws spent looking for the hypotheses (screened-out ones included), a multiple of
  // preemptive_hypotheses; fewer hypotheses survive the screening when this runs out. >= 1.
  int preemptive_max_draws_factor = 100;

  int refit_rounds = 5;  // least-squares refits on the inliers at most; 0..100 (0 = the sample's pose)
  RigidFitParams fit;    // the collinearity tolerance of every fit

  // Throws InvalidArgument naming RansacParams, the field and its allowed range.
  void validate() const;
};

struct RansacResult {
  bool found = false;  // false: fewer than 3 pairs, or no sample passed the screening and the fit
  std::string reason;  // why not found, in words ("" when found)
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // T_target_source
  std::vector<std::uint32_t> inliers;  // indices of the pairs within the threshold of T, ascending
  double inlier_fraction = 0.0;        // inliers / pairs
  double inlier_rms_m = 0.0;           // RMS of |T s - d| over the inliers, metres
  int samples_drawn = 0;               // draws made, screened-out ones included
  int hypotheses_scored = 0;           // samples that were fitted and scored
  int refits = 0;                      // refits on inliers made
};

// The motion T_target_source of the correspondences source[i] <-> target[i]. Throws
// InvalidArgument for sizes that differ, a non-finite point (naming its index) or bad params.
RansacResult ransac_rigid(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                          const RansacParams& params = {});

// [RANSAC]'s number of draws for a sample of `sample_size` with inlier fraction w to hold an
// all-inlier sample with probability `confidence`: ceil(log(1 - confidence) / log(1 - w^n)),
// capped at `cap`: 1 for w >= 1, cap for w <= 0 (or when w^n underflows).
long long ransac_required_draws(double inlier_fraction, int sample_size, double confidence, long long cap);

}  // namespace pose6d::refine
