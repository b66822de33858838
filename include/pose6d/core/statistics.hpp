#pragma once
// Order statistics, one definition for the whole project (library, CLI, benchmarks): a timing's
// median, a depth image's 2 % quantile and an error's 90th percentile all mean the same thing.
#include <vector>

namespace pose6d {

// The median: the middle value for an odd count, the mean of the two middle values for an even one
// (the same as quantile(values, 0.5)). Takes a copy, which it partially sorts (O(n)). Throws
// InvalidArgument for no values ("median of no values") or a NaN among them (NaN has no rank).
double median(std::vector<double> values);

// The q-quantile by linear interpolation between order statistics: with the values sorted
// x[0] <= ... <= x[n-1], h = (n - 1) q and quantile = x[floor h] + (h - floor h) (x[floor h + 1] -
// x[floor h]). This is definition 7 of Hyndman & Fan, "Sample quantiles in statistical packages"
// (The American Statistician 50(4), 1996), the default of NumPy and R: q = 0 is the minimum, q = 1
// the maximum, q = 0.5 the median above. O(n). Throws InvalidArgument for no values, a NaN among
// them, or q outside [0, 1].
double quantile(std::vector<double> values, double q);

}  // namespace pose6d
