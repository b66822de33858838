// pose6d segment: the parameter structs (keyword constructors) and the chain's stages on numpy
// clouds, plus geometry's deprojection that makes an organised cloud from a depth image.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "numpy_convert.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/segment/pipeline.hpp"

namespace pose6d::python {

namespace {

using namespace pose6d::segment;

// The struct to use: `params` when given, else T(**kwargs) (both: InvalidArgument).
template <typename T>
T params_of(const py::object& params, const py::kwargs& kwargs, const char* function) {
  if (!params.is_none()) {
    if (kwargs.size() > 0) throw InvalidArgument(std::string(function) + ": give params or keyword arguments, not both");
    return params.cast<T>();
  }
  return py::type::of<T>()(**kwargs).template cast<T>();
}

py::dict clusters_dict(const Clusters& c) {
  py::list clusters;
  for (const Indices& k : c.clusters) clusters.append(indices_to_numpy(k));
  py::dict d;
  d["clusters"] = clusters;
  d["noise"] = indices_to_numpy(c.noise);
  d["reason"] = c.reason;
  d["message"] = c.message;
  return d;
}

void bind_params(py::module_& m) {
  py::enum_<Reason>(m, "Reason", "Why a stage or an estimator found nothing (ok when it did).")
      .value("ok", Reason::ok)
      .value("too_few_points", Reason::too_few_points)
      .value("no_plane_found", Reason::no_plane_found)
      .value("nothing_found", Reason::nothing_found);

  py::class_<ZClipParams> clip(m, "ZClipParams", "The z-clip: points with z in [min_z_m, max_z_m], in an optional pixel ROI.");
  def_keyword_init<ZClipParams>(clip);
  clip.def_readwrite("min_z_m", &ZClipParams::min_z_m).def_readwrite("max_z_m", &ZClipParams::max_z_m)
      .def_readwrite("roi_u", &ZClipParams::roi_u).def_readwrite("roi_v", &ZClipParams::roi_v)
      .def_readwrite("roi_width", &ZClipParams::roi_width).def_readwrite("roi_height", &ZClipParams::roi_height);

  py::class_<PlaneFitParams> plane(m, "PlaneFitParams", "RANSAC plane on a random subset + least-squares refit ([PlaneIso] Alg. 1).");
  def_keyword_init<PlaneFitParams>(plane);
  plane.def_readwrite("distance_threshold_m", &PlaneFitParams::distance_threshold_m, "inlier distance, metres")
      .def_readwrite("max_iterations", &PlaneFitParams::max_iterations)
      .def_readwrite("confidence", &PlaneFitParams::confidence, "adaptive stopping; >= 1 disables it")
      .def_readwrite("min_iterations", &PlaneFitParams::min_iterations)
      .def_readwrite("sample_size", &PlaneFitParams::sample_size, "scoring subset, points (0 = all)")
      .def_readwrite("refit_sample_size", &PlaneFitParams::refit_sample_size, "refit points (0 = all)")
      .def_readwrite("refit_rounds", &PlaneFitParams::refit_rounds)
      .def_readwrite("min_inlier_fraction", &PlaneFitParams::min_inlier_fraction)
      .def_readwrite("max_axis_angle_rad", &PlaneFitParams::max_axis_angle_rad)
      .def_readwrite("seed", &PlaneFitParams::seed)
      .def_readwrite("threads", &PlaneFitParams::threads);

  py::class_<PlaneRemovalParams> removal(m, "PlaneRemovalParams", "Which points are the plane's, which stand on it.");
  def_keyword_init<PlaneRemovalParams>(removal);
  removal.def_readwrite("distance_m", &PlaneRemovalParams::distance_m)
      .def_readwrite("keep_below", &PlaneRemovalParams::keep_below)
      .def_readwrite("max_height_m", &PlaneRemovalParams::max_height_m)
      .def_readwrite("threads", &PlaneRemovalParams::threads);

  py::class_<NeighbourhoodParams> hood(m, "NeighbourhoodParams", "Neighbour search: organised pixel window or unorganised grid.");
  def_keyword_init<NeighbourhoodParams>(hood);
  hood.def_readwrite("max_window_px", &NeighbourhoodParams::max_window_px)
      .def_readwrite("focal_px", &NeighbourhoodParams::focal_px)
      .def_readwrite("use_organisation", &NeighbourhoodParams::use_organisation);

  py::class_<RadiusFilterParams> filter(m, "RadiusFilterParams", "Radius outlier filter ([PointNetGrasp] Alg. 2).");
  def_keyword_init<RadiusFilterParams>(filter);
  filter.def_readwrite("radius_m", &RadiusFilterParams::radius_m)
      .def_readwrite("min_neighbours", &RadiusFilterParams::min_neighbours)
      .def_readwrite("neighbourhood", &RadiusFilterParams::neighbourhood)
      .def_readwrite("threads", &RadiusFilterParams::threads);

  py::class_<DbscanParams> dbscan(m, "DbscanParams", "DBSCAN ([PointNetGrasp] Alg. 3): eps_m, min_points (the point included).");
  def_keyword_init<DbscanParams>(dbscan);
  dbscan.def_readwrite("eps_m", &DbscanParams::eps_m)
      .def_readwrite("min_points", &DbscanParams::min_points)
      .def_readwrite("min_cluster_points", &DbscanParams::min_cluster_points)
      .def_readwrite("neighbourhood", &DbscanParams::neighbourhood)
      .def_readwrite("threads", &DbscanParams::threads);

  py::class_<SurfaceBreakParams> breaks(m, "SurfaceBreakParams", "Splitting clusters at concave surface breaks ([LCCP]-style).");
  def_keyword_init<SurfaceBreakParams>(breaks);
  breaks.def_readwrite("normal_radius_m", &SurfaceBreakParams::normal_radius_m)
      .def_readwrite("concave_angle_rad", &SurfaceBreakParams::concave_angle_rad)
      .def_readwrite("max_gap_m", &SurfaceBreakParams::max_gap_m)
      .def_readwrite("min_piece_points", &SurfaceBreakParams::min_piece_points)
      .def_readwrite("neighbourhood", &SurfaceBreakParams::neighbourhood)
      .def_readwrite("threads", &SurfaceBreakParams::threads);

  py::class_<OcclusionMergeParams> occlusion(m, "OcclusionMergeParams", "Joining the parts of an object split by an occluder.");
  def_keyword_init<OcclusionMergeParams>(occlusion);
  occlusion.def_readwrite("plane_distance_m", &OcclusionMergeParams::plane_distance_m)
      .def_readwrite("min_plane_points", &OcclusionMergeParams::min_plane_points)
      .def_readwrite("min_plane_fraction", &OcclusionMergeParams::min_plane_fraction)
      .def_readwrite("occluder_margin_m", &OcclusionMergeParams::occluder_margin_m)
      .def_readwrite("min_occluder_pixels", &OcclusionMergeParams::min_occluder_pixels)
      .def_readwrite("neighbourhood", &OcclusionMergeParams::neighbourhood)
      .def_readwrite("seed", &OcclusionMergeParams::seed);

  py::class_<PreprocessParams> pre(m, "PreprocessParams",
                                   "The whole chain: z-clip -> plane -> removal -> [radius filter] -> DBSCAN -> "
                                   "[surface breaks] -> [occlusion merge].");
  def_keyword_init<PreprocessParams>(pre);
  pre.def_readwrite("use_clip", &PreprocessParams::use_clip).def_readwrite("clip", &PreprocessParams::clip)
      .def_readwrite("plane", &PreprocessParams::plane).def_readwrite("removal", &PreprocessParams::removal)
      .def_readwrite("use_radius_filter", &PreprocessParams::use_radius_filter)
      .def_readwrite("filter", &PreprocessParams::filter).def_readwrite("dbscan", &PreprocessParams::dbscan)
      .def_readwrite("use_surface_breaks", &PreprocessParams::use_surface_breaks)
      .def_readwrite("breaks", &PreprocessParams::breaks)
      .def_readwrite("use_occlusion_merge", &PreprocessParams::use_occlusion_merge)
      .def_readwrite("occlusion", &PreprocessParams::occlusion)
      .def_readwrite("min_object_points", &PreprocessParams::min_object_points)
      .def_readwrite("threads", &PreprocessParams::threads).def_readwrite("seed", &PreprocessParams::seed)
      .def_static("standard", &PreprocessParams::standard, "Everything on (real scenes; the default).")
      .def_static("fast", &PreprocessParams::fast, "One object on a plane at frame rate.")
      .def_static("accurate", &PreprocessParams::accurate, "More RANSAC hypotheses, every point in the refit.")
      .def("validate", py::overload_cast<>(&PreprocessParams::validate, py::const_));
}

}  // namespace

void bind_segment(py::module_& m) {
  m.def(
      "depth_to_cloud",
      [](const py::handle& depth, const CameraIntrinsics& camera, double min_depth_m, double max_depth_m) {
        const DepthImage image = depth_from_numpy(depth, "depth");
        geometry::DeprojectParams params;
        params.min_depth_m = min_depth_m;
        params.max_depth_m = max_depth_m;
        return organised_points_to_numpy(geometry::depth_to_cloud(image, camera, params));
      },
      py::arg("depth"), py::arg("camera"), py::arg("min_depth_m") = 0.0,
      py::arg("max_depth_m") = std::numeric_limits<double>::infinity(),
      "Deprojects a uint16 depth (H, W) into an organised cloud, float32 (H, W, 3), NaN without a measurement.");

  bind_params(m);

  m.def(
      "fit_plane",
      [](const py::handle& points, const py::handle& indices, const py::object& params, const py::kwargs& kwargs) {
        const PointCloud cloud = cloud_from_numpy(points, "points");
        const PlaneFitParams p = params_of<PlaneFitParams>(params, kwargs, "fit_plane");
        PlaneFitResult r;
        {
          const Indices selection = indices_from_numpy(indices, cloud.size(), "indices");
          py::gil_scoped_release release;
          r = fit_plane(cloud, selection, p);
        }
        py::dict d;
        d["normal"] = py::make_tuple(r.plane.normal.x(), r.plane.normal.y(), r.plane.normal.z());
        d["d"] = r.plane.d;
        d["reason"] = r.reason;
        d["message"] = r.message;
        d["iterations"] = r.iterations;
        d["inliers"] = r.refit_inliers;
        d["rms_m"] = r.rms_m;
        return d;
      },
      py::arg("points"), py::arg("indices") = py::none(), py::arg("params") = py::none(),
      "RANSAC plane of a cloud (N, 3) or (H, W, 3) ([PlaneIso] Alg. 1), PlaneFitParams or its fields as keywords: "
      "{normal (towards the sensor), d (n . p + d = 0), reason, message, iterations, inliers, rms_m}.");

  m.def(
      "remove_plane",
      [](const py::handle& points, const py::handle& normal, float d, const py::handle& indices, const py::object& params,
         const py::kwargs& kwargs) {
        const PointCloud cloud = cloud_from_numpy(points, "points");
        const PlaneRemovalParams p = params_of<PlaneRemovalParams>(params, kwargs, "remove_plane");
        Plane plane;
        plane.normal = vector3_from_numpy(py::array_t<double, py::array::forcecast>::ensure(normal), "normal").cast<float>();
        plane.d = d;
        const Indices selection = indices_from_numpy(indices, cloud.size(), "indices");
        PlaneRemovalResult r;
        remove_plane(cloud, selection, plane, p, r);
        py::dict out;
        out["plane"] = indices_to_numpy(r.plane);
        out["rest"] = indices_to_numpy(r.rest);
        out["dropped"] = r.dropped;
        out["reason"] = r.reason;
        out["message"] = r.message;
        return out;
      },
      py::arg("points"), py::arg("normal"), py::arg("d"), py::arg("indices") = py::none(), py::arg("params") = py::none(),
      "Splits the points into the plane's (|distance| <= distance_m) and those standing on it: {plane, rest, dropped, "
      "reason, message}, uint32 indices.");

  m.def(
      "dbscan",
      [](const py::handle& points, const py::handle& indices, const py::object& params, const py::kwargs& kwargs) {
        const PointCloud cloud = cloud_from_numpy(points, "points");
        const DbscanParams p = params_of<DbscanParams>(params, kwargs, "dbscan");
        const Indices selection = indices_from_numpy(indices, cloud.size(), "indices");
        Clusters c;
        {
          py::gil_scoped_release release;
          dbscan(cloud, selection, p, c);
        }
        return clusters_dict(c);
      },
      py::arg("points"), py::arg("indices") = py::none(), py::arg("params") = py::none(),
      "DBSCAN ([PointNetGrasp] Alg. 3) over the points: {clusters (largest first, uint32 indices), noise, reason, message}.");

  m.def(
      "preprocess",
      [](const py::handle& points, const py::object& params, const py::kwargs& kwargs) {
        const PointCloud cloud = cloud_from_numpy(points, "points");
        const PreprocessParams p = params_of<PreprocessParams>(params, kwargs, "preprocess");
        PreprocessResult r;
        {
          py::gil_scoped_release release;
          preprocess(cloud, p, r);
        }
        py::dict out = clusters_dict(r.objects);
        out["objects"] = out["clusters"];
        out["plane_normal"] = py::make_tuple(r.plane.plane.normal.x(), r.plane.plane.normal.y(), r.plane.plane.normal.z());
        out["plane_d"] = r.plane.plane.d;
        out["plane_points"] = indices_to_numpy(r.removal.plane);
        out["reason"] = r.reason;
        out["message"] = r.message;
        out["total_ms"] = r.times.total_ms;
        return out;
      },
      py::arg("points"), py::arg("params") = py::none(),
      "The whole segmentation chain on a cloud (N, 3) or (H, W, 3): {objects (uint32 indices, largest first), "
      "plane_normal, plane_d, plane_points, reason, message, total_ms}. PreprocessParams or its fields as keywords.");
}

}  // namespace pose6d::python
