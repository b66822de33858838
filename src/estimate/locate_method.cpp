#include "pose6d/estimate/locate_method.hpp"

#include <limits>

#include "pose6d/core/error.hpp"

namespace pose6d::estimate {

namespace {
const std::string kName = "locate";
}

MethodInfo locate_method() {
  MethodInfo m;
  m.name = kName;
  m.summary = "objects standing on a plane, each as a box";
  m.needs_models = false;
  m.uses_color = false;  // depth only: the locator segments the geometry
  m.params = {
      {"preset", "speed/accuracy trade-off: fast (every 4th pixel, small RANSAC), standard, accurate (every pixel)",
       "standard", {"fast", "standard", "accurate"}},
      {"size", "approximate length,width of the objects in metres: fit the footprint by the yaw sweep", "", {}},
      {"plane_threshold", "RANSAC inlier distance and plane band, metres [preset: 0.01]", "", {}},
      {"max_iterations", "RANSAC hypotheses at most; adaptive stopping may use fewer [preset: 1000, fast 200]", "", {}},
      {"eps", "DBSCAN neighbourhood radius, metres [preset: 0.02]", "", {}},
      {"min_object_points", "smallest object reported, full-resolution points [preset: 50]", "", {}},
      {"decimation", "segment every N-th pixel of each row and column (1-16); poses use every pixel [preset: 2, fast 4, accurate 1]", "", {}},
      {"radius_filter", "drop points with fewer than 3 others within 1 cm before clustering (on/off) [preset: off]", "", {}},
      {"surface_breaks", "split clusters at concave creases (stacked, touching objects) (on/off) [preset: on, fast off]", "", {}},
      {"colour_breaks", "with a colour image (--rgb), also split clusters at colour edges where the depth breaks a "
                        "little (on/off) [preset: off]", "", {}},
      {"colour_join", "with a colour image (--rgb), join again the parts the surface-break split cut apart when their "
                      "colours either side of the cut agree (one object of one colour, not two stacked) (on/off) "
                      "[preset: on]", "", {}},
      {"occlusion_merge", "join the parts of a surface cut in two by an occluder (on/off) [preset: on, fast off]", "", {}},
      {"containers", "an object whose footprint holds a smaller one standing lower than its rim is a container: "
                     "its pieces joined, the smaller ones reported as held by it (on/off) [preset: on]", "", {}},
      {"plane", "which plane the objects stand on: supporting (most object-like points inside its extent, facing "
                "--world-from-camera's up when given), largest (most inliers), nearest (closest to the camera)",
       "supporting", {"supporting", "largest", "nearest"}},
      {"max_planes", "planes fitted one after another (sequential RANSAC) to choose from [preset: 4]", "", {}},
      {"choice_grid", "count the points standing on each plane, to choose the support, on this many columns of "
                      "the segmented grid (every k-th row and column; 0 = every point) [preset: 160]", "", {}},
      {"workspace", "report only what stands inside the chosen plane's extent, with the heights and footprint "
                    "below (on/off) [preset: on]", "", {}},
      {"min_height", "lowest object reported, metres above the plane [preset: 0.015]", "", {}},
      {"min_footprint", "narrowest footprint side reported, metres [preset: 0.01]", "", {}},
      {"max_height", "highest point of an object, metres above the plane [preset: 0.6]", "", {}},
      {"max_footprint", "longest footprint side reported, metres [preset: 0.6]", "", {}},
      {"workspace_margin", "how far an object may stand past the plane's visible extent, metres [preset: 0.03]", "", {}},
      {"ray_smoothing", "measure each object's extents, centre and height on its points moved along their rays to a "
                        "plane fitted to its own pixels within this many pixels (0-16, 0 = off) [preset: 2]", "", {}},
      {"max_pose_points", "an object's footprint and height use at most this many of its points, evenly strided "
                          "(0 = all) [preset: 8000, accurate 0]", "", {}},
      {"threads", "threads for the segment stages (the answer is the same for any count)", "1", {}},
      {"seed", "RANSAC seed (same seed and input, same answer)", "0", {}},
  };
  m.make = [](const ParamValues& values, std::shared_ptr<const model::ModelDatabase>) -> std::unique_ptr<Estimator> {
    return std::make_unique<LocateEstimator>(locate_params(values));
  };
  return m;
}

LocateParams locate_params(const ParamValues& values) {
  const auto get = [&](const char* name) -> const std::string* {
    const auto it = values.find(name);
    return it == values.end() || it->second.empty() ? nullptr : &it->second;
  };
  const auto positive = [&](const char* name, double v) {
    if (!(v > 0)) throw InvalidArgument(kName + ": " + name + " must be > 0, got " + std::to_string(v));
    return v;
  };
  const auto count = [&](const char* name, long long v, long long lo, long long hi) {
    if (v < lo || v > hi) {
      throw InvalidArgument(kName + ": " + name + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                            "], got " + std::to_string(v));
    }
    return v;
  };
  LocateParams p = LocateParams::preset(get("preset") ? *get("preset") : "standard");
  if (const std::string* v = get("size")) {
    const std::vector<double> s = parse_numbers_param(kName, "size", *v, 2);
    p.size_m = Eigen::Vector2f(static_cast<float>(positive("size", s[0])), static_cast<float>(positive("size", s[1])));
  }
  if (const std::string* v = get("plane_threshold")) {
    const double t = positive("plane_threshold", parse_double_param(kName, "plane_threshold", *v));
    p.segment.plane.distance_threshold_m = t;
    p.segment.removal.distance_m = t;
  }
  if (const std::string* v = get("max_iterations")) {
    p.segment.plane.max_iterations =
        static_cast<int>(count("max_iterations", parse_integer_param(kName, "max_iterations", *v), 1, 100000000));
  }
  if (const std::string* v = get("eps")) p.segment.dbscan.eps_m = positive("eps", parse_double_param(kName, "eps", *v));
  if (const std::string* v = get("min_object_points")) {
    p.min_object_points = static_cast<std::size_t>(
        count("min_object_points", parse_integer_param(kName, "min_object_points", *v), 1, 1000000000));
  }
  if (const std::string* v = get("decimation")) {
    p.decimation = static_cast<int>(count("decimation", parse_integer_param(kName, "decimation", *v), 1, 16));
  }
  if (const std::string* v = get("radius_filter")) p.segment.use_radius_filter = parse_bool_param(kName, "radius_filter", *v);
  if (const std::string* v = get("surface_breaks")) p.segment.use_surface_breaks = parse_bool_param(kName, "surface_breaks", *v);
  if (const std::string* v = get("colour_breaks")) p.segment.breaks.use_colour = parse_bool_param(kName, "colour_breaks", *v);
  if (const std::string* v = get("colour_join")) {
    p.segment.breaks.join_same_colour = parse_bool_param(kName, "colour_join", *v);
  }
  if (const std::string* v = get("occlusion_merge")) p.segment.use_occlusion_merge = parse_bool_param(kName, "occlusion_merge", *v);
  if (const std::string* v = get("containers")) p.containers.enabled = parse_bool_param(kName, "containers", *v);
  const auto non_negative = [&](const char* name, double v) {
    if (!(v >= 0)) throw InvalidArgument(kName + ": " + name + " must be >= 0, got " + std::to_string(v));
    return v;
  };
  segment::WorkspaceParams& w = p.segment.workspace;
  if (const std::string* v = get("plane")) w.choice = segment::plane_choice_from_string(*v, kName + ": plane");
  if (const std::string* v = get("max_planes")) {
    p.segment.planes.max_planes = static_cast<int>(count("max_planes", parse_integer_param(kName, "max_planes", *v), 1, 32));
  }
  if (const std::string* v = get("choice_grid")) {
    const auto columns = count("choice_grid", parse_integer_param(kName, "choice_grid", *v), 0, 1000000);
    w.choice_grid_width = columns == 0 ? std::numeric_limits<int>::max() : static_cast<int>(columns);
  }
  if (const std::string* v = get("workspace")) w.restrict = parse_bool_param(kName, "workspace", *v);
  if (const std::string* v = get("min_height")) w.min_height_m = non_negative("min_height", parse_double_param(kName, "min_height", *v));
  if (const std::string* v = get("max_height")) w.max_height_m = positive("max_height", parse_double_param(kName, "max_height", *v));
  if (const std::string* v = get("min_footprint")) {
    w.min_footprint_m = non_negative("min_footprint", parse_double_param(kName, "min_footprint", *v));
  }
  if (const std::string* v = get("max_footprint")) {
    w.max_footprint_m = positive("max_footprint", parse_double_param(kName, "max_footprint", *v));
  }
  if (const std::string* v = get("workspace_margin")) {
    w.margin_m = non_negative("workspace_margin", parse_double_param(kName, "workspace_margin", *v));
  }
  if (const std::string* v = get("ray_smoothing")) {
    p.ray_smoothing_px = static_cast<int>(count("ray_smoothing", parse_integer_param(kName, "ray_smoothing", *v), 0, 16));
  }
  if (const std::string* v = get("max_pose_points")) {
    p.max_pose_points = static_cast<std::size_t>(
        count("max_pose_points", parse_integer_param(kName, "max_pose_points", *v), 0, 1000000000));
  }
  if (const std::string* v = get("threads")) {
    p.threads = static_cast<int>(count("threads", parse_integer_param(kName, "threads", *v), 1, 256));
  }
  if (const std::string* v = get("seed")) {
    p.segment.seed = static_cast<std::uint64_t>(count("seed", parse_integer_param(kName, "seed", *v), 0, 9223372036854775807LL));
  }
  p.validate();
  return p;
}

EstimateResult to_estimate_result(LocateResult&& r) {
  EstimateResult out;
  out.reason = r.reason;
  out.message = std::move(r.message);
  if (r.reason != segment::Reason::no_plane_found && r.reason != segment::Reason::too_few_points) {
    out.plane = SupportPlane{r.plane.normal, r.plane.d, std::move(r.plane_indices)};
  }
  for (std::size_t k = 0; k < r.planes.size(); ++k) {
    const LocatedPlane& q = r.planes[k];
    out.planes.push_back({q.plane.normal, q.plane.d, q.inliers, q.standing, k == r.support_index});
  }
  out.world_frame = r.world_frame;
  double all_points = 0;
  for (const LocatedObject& o : r.objects) all_points += static_cast<double>(o.point_count);
  for (LocatedObject& o : r.objects) {
    Detection d;
    d.obj_id = 0;
    d.T_cam_obj = o.T_cam_obj;
    d.T_world_obj = o.T_world_obj;
    d.score = static_cast<double>(o.point_count) / all_points;
    d.extents_m = Eigen::Vector3d(o.length, o.width, o.height);
    d.point_count = o.point_count;
    d.pixels = std::move(o.indices);
    d.truncated = o.truncated;
    d.occluded = o.occluded;
    d.contents = std::move(o.contents);
    d.held_by = o.held_by;
    out.detections.push_back(std::move(d));
  }
  const LocateTimings& t = r.timings;
  out.timings.stages = {{"deproject", t.deproject_ms}, {"plane", t.plane_ms},         {"choose", t.choice_ms},
                        {"removal", t.removal_ms},     {"workspace", t.workspace_ms}, {"cluster", t.cluster_ms},
                        {"pose", t.pose_ms}};
  out.timings.total_ms = t.total_ms;
  return out;
}

LocateEstimator::LocateEstimator(const LocateParams& params) : locator_(params) {}

const std::string& LocateEstimator::name() const { return kName; }

EstimateResult LocateEstimator::estimate(const Frame& frame) {
  frame.validate();
  if (frame.has_depth()) {
    locator_.locate(frame.depth, frame.camera, frame.T_world_cam, frame.region,
                    frame.color ? &*frame.color : nullptr, located_);
  } else {
    locator_.locate(frame.cloud, frame.T_world_cam, frame.region, located_);
  }
  return to_estimate_result(std::move(located_));
}

}  // namespace pose6d::estimate
