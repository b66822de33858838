#pragma once
// Radius outlier filter ([PointNetGrasp] Algorithm 2, section 3.3.2): a point survives when enough other
// points lie within a radius of it; isolated specks and flying pixels go.
//
// Note on [PointNetGrasp]: its pseudocode adds a point to the output when it has *no* point nearby
// (`if not hasNearbyPoint then filteredPoints.add(p1)`), which would keep exactly the outliers; its
// text and Figure 4.5 remove them. This follows the text: keep points with at least min_neighbours
// other points within radius_m (min_neighbours = 1 is the pseudocode's test, inverted).
#include <cstddef>
#include <string>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/segment/neighbourhood.hpp"
#include "pose6d/segment/types.hpp"

namespace pose6d::segment {

struct RadiusFilterParams {
  double radius_m = 0.01;   // the "radius" of Algorithm 2, metres
  int min_neighbours = 3;   // other points (not counting the point itself) needed within radius_m
  NeighbourhoodParams neighbourhood;  // organised window / unorganised grid (neighbourhood.hpp)
  int threads = 1;          // points are tested in parallel chunks; the output is the same

  // Throws InvalidArgument naming the struct, the field, the allowed range and the value given
  // unless radius_m is finite and > 0, min_neighbours >= 0, neighbourhood is valid
  // (NeighbourhoodParams::validate, reported as "RadiusFilterParams.neighbourhood.<field>") and
  // threads >= 1.
  void validate() const;
  void validate(const std::string& path) const;
};

struct RadiusFilterResult {
  Indices kept;               // in input order
  Indices removed;            // in input order
  Reason reason = Reason::ok; // too_few_points for an empty input, nothing_found when all go
  std::string message;
  bool ok() const { return reason == Reason::ok; }
};

// Filters the given points of `cloud` (neighbours are counted among those points only). Invalid
// points are removed. Throws InvalidArgument when params.validate() does or an index is out of
// range.
void radius_filter(const PointCloud& cloud, const Indices& indices, const RadiusFilterParams& params,
                   RadiusFilterResult& out);
RadiusFilterResult radius_filter(const PointCloud& cloud, const Indices& indices, const RadiusFilterParams& params = {});

}  // namespace pose6d::segment
