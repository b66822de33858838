// pose6d estimate: the methods by name, the Estimator on numpy frames, the BOP runner; and the
// model database the methods that need models (and the metrics) take.
#include <mutex>
#include <set>
#include <utility>

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "numpy_convert.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/estimate/bop_runner.hpp"
#include "pose6d/estimate/estimator.hpp"
#include "pose6d/io/shard.hpp"
#include "pose6d/model/model_database.hpp"

namespace pose6d::python {

namespace {

using namespace pose6d::estimate;

// A keyword argument's value as the text the CLI would pass: True/False as true/false, a list or tuple
// as "a,b,c", anything else as str() (Python's str of a float is its shortest exact form).
std::string parameter_text(const py::handle& value) {
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    std::string text;
    for (const py::handle& item : value) text += (text.empty() ? "" : ",") + parameter_text(item);
    return text;
  }
  return py::str(value);
}

// An estimator made by name, with the lock that keeps one estimate() at a time on it (the methods
// keep buffers between frames; with the GIL released two Python threads could otherwise share them).
struct PyEstimator {
  std::unique_ptr<Estimator> impl;
  ParamValues params;
  std::mutex busy;
};

std::unique_ptr<PyEstimator> make_py_estimator(const std::string& name, std::shared_ptr<model::ModelDatabase> models,
                                               const py::kwargs& kwargs) {
  auto e = std::make_unique<PyEstimator>();
  for (const auto& [key, value] : kwargs) e->params[py::str(key)] = parameter_text(value);
  e->impl = make_estimator(name, e->params, std::move(models));
  return e;
}

Frame frame_of(const py::object& depth, const py::object& points, const CameraIntrinsics& camera, const py::object& rgb,
               const py::object& T_world_cam, const py::object& roi, const py::object& mask, const py::object& labels,
               const std::string& name) {
  Frame f;
  f.camera = camera;
  f.name = name.empty() ? "the frame" : name;
  if (!depth.is_none()) f.depth = depth_from_numpy(depth, "depth");
  if (!points.is_none()) f.cloud = cloud_from_numpy(points, "points");
  if (!rgb.is_none()) f.color = color_from_numpy(rgb, "rgb");
  if (!T_world_cam.is_none()) f.T_world_cam = pose_from_numpy(T_world_cam, "T_world_cam");
  if (!roi.is_none()) {
    const auto v = roi.cast<std::vector<int>>();
    if (v.size() != 4) throw InvalidArgument("roi must be 4 integers (x, y, w, h), got " + std::to_string(v.size()));
    f.region.roi = Eigen::Vector4i(v[0], v[1], v[2], v[3]);
  }
  // Masks and labels are 16-bit in the library (a label image); uint8 masks are taken as well.
  const auto label_image = [](const py::object& image, const std::string& what) {
    if (py::isinstance<py::array>(image) && py::reinterpret_borrow<py::array>(image).dtype().is(py::dtype::of<std::uint8_t>())) {
      const Image<std::uint8_t> m8 = mask_from_numpy(image, what);
      LabelImage out(m8.width, m8.height);
      std::copy(m8.data.begin(), m8.data.end(), out.data.begin());
      return out;
    }
    return depth_from_numpy(image, what + " (uint8 or uint16)");
  };
  if (!mask.is_none()) f.region.mask = label_image(mask, "mask");
  if (!labels.is_none()) f.region.labels = label_image(labels, "labels");
  return f;
}

py::dict stats_dict(const BopRunStats& stats) {
  py::dict s;
  s["frames"] = stats.frames;
  s["with_detection"] = stats.with_detection;
  s["reasons"] = stats.reasons;
  s["estimate_ms"] = stats.estimate_ms;
  s["read_ms"] = stats.read_ms;
  s["seconds"] = stats.seconds;
  return s;
}

// estimate_bop's arguments as the library's DatasetRunOptions (paths may be str or os.PathLike).
DatasetRunOptions run_options(const std::string& method, int obj_id, const std::string& split, const std::set<int>& scenes,
                              const std::set<int>& images, const py::object& targets, const py::object& shard,
                              std::shared_ptr<model::ModelDatabase> models, const py::kwargs& params) {
  DatasetRunOptions o;
  o.method = method;
  o.obj_id = obj_id;
  o.split = split;
  o.scenes = scenes;
  o.images = images;
  if (!targets.is_none()) o.targets = py::str(targets);
  if (!shard.is_none()) o.shard = io::parse_shard(py::str(shard), "shard");
  o.models = std::move(models);
  for (const auto& [key, value] : params) o.params[py::str(key)] = parameter_text(value);
  return o;
}

void bind_dataset_run(py::module_& m) {
  m.def(
      "estimate_bop",
      [](const py::object& dataset, const std::string& method, int obj_id, const std::string& split,
         const std::set<int>& scenes, const std::set<int>& images, const py::object& targets, const py::object& shard,
         std::shared_ptr<model::ModelDatabase> models, const std::function<void(std::size_t, std::size_t)>& progress,
         const py::kwargs& params) {
        const DatasetRunOptions o = run_options(method, obj_id, split, scenes, images, targets, shard, std::move(models), params);
        const std::string root = py::str(dataset);
        Progress call_back;
        if (progress) {
          call_back = [&progress](std::size_t done, std::size_t total) {
            py::gil_scoped_acquire acquire;  // Python code needs the GIL the run released
            progress(done, total);
          };
        }
        DatasetRun run;
        {
          py::gil_scoped_release release;
          run = run_dataset(io::BopDataset(root), o, call_back);
        }
        py::dict s = stats_dict(run.stats);
        s["skipped"] = run.plan.skipped;
        return py::make_tuple(run.rows, s);
      },
      py::arg("dataset"), py::arg("method") = "locate", py::arg("obj_id") = 0, py::arg("split") = "test",
      py::arg("scenes") = std::set<int>{}, py::arg("images") = std::set<int>{}, py::arg("targets") = py::none(),
      py::arg("shard") = py::none(), py::arg("models") = nullptr, py::arg("progress") = nullptr,
      "Runs `method` (its parameters as keyword arguments) over a BOP dataset's frames, exactly as `pose6d "
      "estimate` does (one implementation, estimate::run_dataset): (rows, stats). Frames and object ids: the "
      "targets file (default <dataset>/test_targets_bop19.json) when there is one, else every image reported as "
      "obj_id (then required); shard 'K/N' runs frame i of that list when i mod N = K - 1. The colour images are "
      "read when the method uses colour. progress(done, total) is called after each frame.");
  m.def(
      "estimate_bop_frames",
      [](const py::object& dataset, const std::string& method, int obj_id, const std::string& split,
         const std::set<int>& scenes, const std::set<int>& images, const py::object& targets, const py::object& shard) {
        const DatasetRunOptions o = run_options(method, obj_id, split, scenes, images, targets, shard, nullptr, py::kwargs());
        const std::string root = py::str(dataset);
        DatasetRunPlan plan;
        {
          py::gil_scoped_release release;
          plan = plan_dataset_run(io::BopDataset(root), o);
        }
        return py::make_tuple(plan.frames, plan.skipped);
      },
      py::arg("dataset"), py::arg("method") = "locate", py::arg("obj_id") = 0, py::arg("split") = "test",
      py::arg("scenes") = std::set<int>{}, py::arg("images") = std::set<int>{}, py::arg("targets") = py::none(),
      py::arg("shard") = py::none(),
      "The frames estimate_bop with these arguments runs on, without running: (frames, skipped depth paths). "
      "Raises what estimate_bop raises for an unknown method, a dataset without frames or a missing targets file.");
}

void bind_results(py::module_& m) {
  py::class_<Detection>(m, "Detection", "One object found in a frame.")
      .def_readonly("obj_id", &Detection::obj_id, "the model's id; 0 = an unidentified box (the plane locator)")
      .def_property_readonly("T_cam_obj", [](const Detection& d) { return pose_to_numpy(d.T_cam_obj); }, "4x4 float64")
      .def_property_readonly("T_world_obj", [](const Detection& d) -> py::object {
        if (!d.T_world_obj) return py::none();
        return pose_to_numpy(*d.T_world_obj);
      }, "4x4 float64: in the frame's T_world_cam, else in the support plane's world frame (EstimateResult.world_frame); "
         "None when there is neither")
      .def_readonly("score", &Detection::score, "in [0, 1], higher is more certain")
      .def_property_readonly("extents", [](const Detection& d) { return matrix_to_numpy(d.extents_m).attr("ravel")(); },
                             "the box along the object's x, y, z, metres (3,)")
      .def_readonly("point_count", &Detection::point_count)
      .def_readonly("truncated", &Detection::truncated, "its pixels touch the image or search region's border")
      .def_readonly("occluded", &Detection::occluded, "a nearer measured surface hides part of its silhouette")
      .def_readonly("contents", &Detection::contents, "indices of the detections this container holds")
      .def_property_readonly("held_by", [](const Detection& d) -> py::object {
        if (!d.held_by) return py::none();
        return py::int_(*d.held_by);
      }, "index of the detection that holds this one, or None")
      .def_property_readonly("pixels", [](const Detection& d) { return indices_to_numpy(d.pixels); },
                             "uint32 indices of the points used (v * width + u on organised frames)")
      .def_property_readonly("covariance", [](const Detection& d) -> py::object {
        if (!d.covariance) return py::none();
        return matrix_to_numpy(*d.covariance);
      }, "6x6 of (rotation vector, translation), or None");
  py::class_<EstimateResult>(m, "EstimateResult", "What an estimator returns: detections, the plane, timings.")
      .def_readonly("reason", &EstimateResult::reason)
      .def_readonly("message", &EstimateResult::message)
      .def_readonly("detections", &EstimateResult::detections, "best first")
      .def_property_readonly("ok", &EstimateResult::ok)
      .def_property_readonly("plane", [](const EstimateResult& r) -> py::object {
        if (!r.plane) return py::none();
        py::dict d;
        d["normal"] = py::make_tuple(r.plane->normal.x(), r.plane->normal.y(), r.plane->normal.z());
        d["d"] = r.plane->d;
        d["pixels"] = indices_to_numpy(r.plane->pixels);
        return std::move(d);
      }, "{normal, d, pixels} of the support plane, or None")
      .def_property_readonly("world_frame", [](const EstimateResult& r) -> py::object {
        if (!r.world_frame) return py::none();
        py::dict d;
        d["height_m"] = r.world_frame->height_m;
        d["pitch_rad"] = r.world_frame->pitch_rad;
        d["roll_rad"] = r.world_frame->roll_rad;
        d["T_world_cam"] = pose_to_numpy(r.world_frame->T_world_cam);
        return std::move(d);
      }, "without a given T_world_cam: {height_m, pitch_rad, roll_rad, T_world_cam} of the world frame the support "
         "plane defines (z up its normal, origin under the camera, x along the optical axis on the plane), in which "
         "every detection's T_world_obj is; None when T_world_cam was given or there is no plane")
      .def_property_readonly("timings", [](const EstimateResult& r) {
        py::dict d;  // insertion-ordered: the stages in the order they ran
        for (const auto& [stage, ms] : r.timings.stages) d[py::str(stage)] = ms;
        return d;
      }, "milliseconds per stage, in the order they ran")
      .def_property_readonly("total_ms", [](const EstimateResult& r) { return r.timings.total_ms; });
}

void bind_methods(py::module_& m) {
  py::class_<ParamSpec>(m, "ParamSpec", "One parameter of a method: name, help, default (text), choices.")
      .def_readonly("name", &ParamSpec::name)
      .def_readonly("help", &ParamSpec::help)
      .def_readonly("default", &ParamSpec::default_value)
      .def_readonly("choices", &ParamSpec::choices);
  py::class_<MethodInfo>(m, "MethodInfo", "A pose method: name, summary, needs_models, uses_color, params.")
      .def_readonly("name", &MethodInfo::name)
      .def_readonly("summary", &MethodInfo::summary)
      .def_readonly("needs_models", &MethodInfo::needs_models)
      .def_readonly("uses_color", &MethodInfo::uses_color, "dataset runs read the colour images for it")
      .def_readonly("params", &MethodInfo::params);
  m.def("methods", &methods, py::return_value_policy::reference, "Every pose method, in a fixed order.");
  m.def("find_method", &find_method, py::arg("name"), py::return_value_policy::reference,
        "The method called name; InvalidArgument listing the methods when there is none.");
}

void bind_models(py::module_& m) {
  py::class_<model::ModelDatabase, std::shared_ptr<model::ModelDatabase>>(
      m, "ModelDatabase", "Object models by id (mesh, eval points, diameter, symmetries).")
      .def("ids", &model::ModelDatabase::ids)
      .def("__len__", &model::ModelDatabase::size)
      .def("__contains__", &model::ModelDatabase::contains)
      .def("diameter", [](const model::ModelDatabase& db, int id) { return db.at(id).diameter_m; }, py::arg("obj_id"),
           "The model's diameter, metres.")
      .def("symmetric", [](const model::ModelDatabase& db, int id) { return db.at(id).symmetric(); }, py::arg("obj_id"))
      .def("eval_points", [](const model::ModelDatabase& db, int id) {
        const auto& p = db.at(id).eval_points;
        Eigen::MatrixXd out(static_cast<Eigen::Index>(p.size()), 3);
        for (std::size_t i = 0; i < p.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = p[i].transpose();
        return matrix_to_numpy(out);
      }, py::arg("obj_id"), "The points the pose errors are computed on, metres (N, 3) float64.");
  m.def(
      "load_bop_models",
      [](const std::string& path) { return std::make_shared<model::ModelDatabase>(model::load_bop_models(path)); },
      py::arg("path"), "The models of a BOP dataset root or models folder (e.g. <root>/models_eval).");
  m.def(
      "load_model_directory",
      [](const std::string& dir, double scale) {
        model::ModelDatabaseParams params;
        params.scale = scale;
        return std::make_shared<model::ModelDatabase>(model::load_model_directory(dir, params));
      },
      py::arg("dir"), py::arg("scale") = 0.001, "A folder of PLY/OBJ models, scale metres per file unit.");
}

}  // namespace

void bind_estimate(py::module_& m) {
  bind_results(m);
  bind_methods(m);
  bind_models(m);

  py::class_<PyEstimator> estimator_class(m, "Estimator",
                          "A pose method by name, its parameters as keyword arguments with the CLI's names and "
                          "values (pose6d.methods() lists them): Estimator('locate', preset='fast', eps=0.02).");
  estimator_class.def(py::init(&make_py_estimator), py::arg("name"), py::arg("models") = nullptr,
           "Unknown methods or parameters and bad values raise InvalidArgument naming them.")
      .def_property_readonly("name", [](const PyEstimator& e) { return e.impl->name(); })
      .def_property_readonly("params", [](const PyEstimator& e) { return e.params; }, "the given parameters, as text")
      .def(
          "estimate",
          [](PyEstimator& e, const py::object& depth, const CameraIntrinsics& camera, const py::object& rgb,
             const py::object& T_world_cam, const py::object& roi, const py::object& mask, const py::object& labels,
             const py::object& points, const std::string& name) {
            const Frame frame = frame_of(depth, points, camera, rgb, T_world_cam, roi, mask, labels, name);
            py::gil_scoped_release release;  // the estimate runs without the GIL: other threads go on
            const std::lock_guard<std::mutex> lock(e.busy);
            return e.impl->estimate(frame);
          },
          py::arg("depth") = py::none(), py::arg("camera") = CameraIntrinsics::realsense_d435(), py::arg("rgb") = py::none(),
          py::arg("T_world_cam") = py::none(), py::arg("roi") = py::none(), py::arg("mask") = py::none(),
          py::arg("labels") = py::none(), py::arg("points") = py::none(), py::arg("name") = "",
          "Poses in one frame: depth uint16 (H, W) in camera.depth_scale units (or points (N, 3) / (H, W, 3) "
          "metres), optional rgb uint8 (H, W, 3), T_world_cam 4x4, roi (x, y, w, h), mask and labels (H, W).");
  // The C++ side of bench/python_overhead.py: the same call timed from outside the estimator, in C++,
  // on one frame made once, so that the Python wall time of estimate() has a fair baseline (total_ms
  // is the estimator's own timer and leaves out what it does outside it). Private: a bench helper.
  estimator_class.def(
      "_time_calls",
      [](PyEstimator& e, const py::object& depth, const CameraIntrinsics& camera, int repetitions) {
        if (repetitions < 1) throw InvalidArgument("_time_calls: repetitions must be >= 1, got " + std::to_string(repetitions));
        const Frame frame = frame_of(depth, py::none(), camera, py::none(), py::none(), py::none(), py::none(), py::none(), "");
        std::vector<double> ms;
        py::gil_scoped_release release;
        const std::lock_guard<std::mutex> lock(e.busy);
        for (int k = 0; k < repetitions; ++k) {
          const Stopwatch call;
          const EstimateResult r = e.impl->estimate(frame);
          ms.push_back(call.ms());
        }
        return ms;
      },
      py::arg("depth"), py::arg("camera"), py::arg("repetitions"),
      "Wall ms of each of `repetitions` C++ calls of estimate on one frame (bench/python_overhead.py).");
  m.def("make_estimator", &make_py_estimator, py::arg("name"), py::arg("models") = nullptr,
        "Estimator(name, models, **params).");

  py::class_<TargetAssignment> assignment_class(m, "TargetAssignment",
                                          "Which object id each detection is reported as in BOP results.");
  def_keyword_init<TargetAssignment>(assignment_class);
  assignment_class.def_readwrite("obj_id", &TargetAssignment::obj_id, "> 0: every unidentified detection is this object")
      .def_readwrite("model_volumes_m3", &TargetAssignment::model_volumes_m3, "{obj_id: bounding-box volume}")
      .def_readwrite("have_targets", &TargetAssignment::have_targets);
  m.def("model_volumes", &model_volumes, py::arg("dataset"), "{obj_id: bounding-box volume m^3} of a BopDataset.");

  m.def(
      "run_bop",
      [](PyEstimator& e, const std::vector<io::BopFrame>& frames, const TargetAssignment& assignment, bool with_color,
         const std::function<void(std::size_t, std::size_t)>& progress) {
        BopRunStats stats;
        std::vector<io::BopResult> rows;
        Progress call_back;
        if (progress) {
          call_back = [&progress](std::size_t done, std::size_t total) {
            py::gil_scoped_acquire acquire;  // Python code needs the GIL the run released
            progress(done, total);
          };
        }
        {
          py::gil_scoped_release release;
          const std::lock_guard<std::mutex> lock(e.busy);
          rows = run_bop(*e.impl, frames, assignment, stats, with_color, call_back);
        }
        return py::make_tuple(rows, stats_dict(stats));
      },
      py::arg("estimator"), py::arg("frames"), py::arg("assignment"), py::arg("with_color") = false,
      py::arg("progress") = nullptr,
      "Runs the estimator on BopFrames (list_bop_frames): (result rows, stats). progress(done, total) is called "
      "after each frame.");
  bind_dataset_run(m);
}

}  // namespace pose6d::python
