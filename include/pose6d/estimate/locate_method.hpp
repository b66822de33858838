#pragma once
// The plane locator as an Estimator: method "locate" (objects standing on a plane, [PlaneIso]).
#include <memory>
#include <string>

#include "pose6d/estimate/estimator.hpp"
#include "pose6d/estimate/plane_locator.hpp"

namespace pose6d::estimate {

// The method's name, summary and parameters (preset, size, plane_threshold, max_iterations, eps,
// min_object_points, decimation, radius_filter, surface_breaks, occlusion_merge, plane, max_planes,
// workspace, min_height, max_height, min_footprint, max_footprint, workspace_margin, threads, seed).
MethodInfo locate_method();

// LocateParams from named values: the preset first, then each given parameter on top of it.
// Throws InvalidArgument naming the parameter for a bad value or an unknown name.
LocateParams locate_params(const ParamValues& values);

// A LocateResult as the estimator interface reports it: one Detection per object (obj_id 0,
// extents = length, width, height; score = the object's share of all located points), the plane
// with its pixels, every plane found, the stage timings (deproject, plane, choose, removal,
// workspace, cluster, pose).
EstimateResult to_estimate_result(LocateResult&& located);

class LocateEstimator : public Estimator {
 public:
  explicit LocateEstimator(const LocateParams& params = {});
  const std::string& name() const override;
  EstimateResult estimate(const Frame& frame) override;
  const LocateParams& params() const { return locator_.params(); }

 private:
  PlaneLocator locator_;
  LocateResult located_;  // reused between frames
};

}  // namespace pose6d::estimate
