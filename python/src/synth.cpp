// pose6d synth: the demo's box-on-a-floor frame and synthetic BOP datasets (as `pose6d synth`).
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "numpy_convert.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"

namespace pose6d::python {

namespace {

using namespace pose6d::synth;

template <typename Kind>
Kind kind_named(const std::string& option, const std::string& value, std::initializer_list<std::pair<const char*, Kind>> kinds) {
  std::string names;
  for (const auto& [name, kind] : kinds) {
    if (value == name) return kind;
    names += (names.empty() ? "" : ", ") + std::string(name);
  }
  throw InvalidArgument(option + " must be one of " + names + ", got '" + value + "'");
}

}  // namespace

void bind_synth(py::module_& m) {
  py::class_<BoxSceneParams> box(m, "BoxSceneParams", "The demo's scene: one box on a floor, seen by a pinhole camera.");
  def_keyword_init<BoxSceneParams>(box);
  box.def_readwrite("length_m", &BoxSceneParams::length_m).def_readwrite("width_m", &BoxSceneParams::width_m)
      .def_readwrite("height_m", &BoxSceneParams::height_m).def_readwrite("box_x_m", &BoxSceneParams::box_x_m)
      .def_readwrite("box_y_m", &BoxSceneParams::box_y_m).def_readwrite("box_yaw_rad", &BoxSceneParams::box_yaw_rad)
      .def_readwrite("camera_distance_m", &BoxSceneParams::camera_distance_m)
      .def_readwrite("camera_pitch_rad", &BoxSceneParams::camera_pitch_rad)
      .def_readwrite("camera_azimuth_rad", &BoxSceneParams::camera_azimuth_rad)
      .def_readwrite("camera", &BoxSceneParams::camera);
  m.def(
      "make_box_scene",
      [](const py::object& params, const py::kwargs& kwargs) {
        const BoxSceneParams p = params.is_none() ? py::type::of<BoxSceneParams>()(**kwargs).cast<BoxSceneParams>()
                                                  : params.cast<BoxSceneParams>();
        BoxScene scene = make_box_scene(p);
        py::dict d;
        d["depth"] = image_to_numpy(std::move(scene.depth));
        d["camera"] = p.camera;
        d["T_world_cam"] = pose_to_numpy(scene.T_world_cam);
        d["T_world_box"] = pose_to_numpy(scene.T_world_box);
        d["T_cam_box"] = pose_to_numpy(scene.T_cam_box);
        d["box_pixels"] = scene.box_pixels;
        return d;
      },
      py::arg("params") = py::none(),
      "The demo's exact frame (BoxSceneParams or its fields as keywords): {depth uint16 (H, W), camera, T_world_cam, "
      "T_world_box (bottom-face centre), T_cam_box, box_pixels}.");

  m.def(
      "synthesize",
      [](const std::string& out_dir, int scenes, int images, const std::string& layout, const std::string& sensor,
         std::uint64_t seed, int objects_per_scene, int distractors, int variants, const std::string& objects,
         double model_scale, const std::optional<CameraIntrinsics>& camera, bool rgb,
         const std::function<void(int, int)>& progress) {
        SynthParams params;
        params.scenes = scenes;
        params.images_per_scene = images;
        params.layout = kind_named<LayoutKind>("layout", layout,
                                               {{"tabletop", LayoutKind::tabletop}, {"single", LayoutKind::single},
                                                {"room", LayoutKind::room}, {"clutter", LayoutKind::clutter}});
        params.sensor.kind = kind_named<SensorKind>(
            "sensor", sensor, {{"none", SensorKind::none}, {"d435", SensorKind::d435}, {"kinect", SensorKind::kinect}});
        params.seed = seed;
        // As `pose6d synth`: --objects-per-scene sets the tabletop's and the room's count, --distractors the
        // clutter layout's non-target primitives.
        params.tabletop.objects = objects_per_scene;
        params.room.objects = objects_per_scene;
        params.clutter.distractors = distractors;
        params.render.shade = rgb;
        if (camera) params.camera = *camera;
        std::function<void(const SynthProgress&)> call_back;
        if (progress) {
          call_back = [&progress](const SynthProgress& p) {
            py::gil_scoped_acquire acquire;
            progress(p.images_done, p.images_total);
          };
        }
        SynthSummary s;
        {
          py::gil_scoped_release release;
          std::vector<SynthObject> models;
          if (objects == "primitives") {
            PrimitiveSetParams primitives;
            primitives.variants = variants;
            models = make_primitive_objects(seed, primitives);
          } else {
            model::ModelDatabaseParams dir;
            dir.scale = model_scale;
            models = make_synth_objects(model::load_model_directory(objects, dir));
          }
          s = write_synthetic_dataset(out_dir, models, params, call_back);
        }
        py::dict d;
        d["root"] = s.root;
        d["scenes"] = s.scenes;
        d["images"] = s.images;
        d["models"] = s.models;
        d["instances"] = s.instances;
        d["targets"] = s.targets;
        d["files"] = s.files;
        d["seconds"] = s.seconds;
        return d;
      },
      py::arg("out_dir"), py::arg("scenes") = 1, py::arg("images") = 10, py::arg("layout") = "tabletop",
      py::arg("sensor") = "none", py::arg("seed") = 0, py::arg("objects_per_scene") = 5, py::arg("distractors") = 0, py::arg("variants") = 1, py::arg("objects") = "primitives",
      py::arg("model_scale") = 0.001, py::arg("camera") = py::none(), py::arg("rgb") = true, py::arg("progress") = nullptr,
      "Writes a synthetic BOP dataset as `pose6d synth` does, the same options giving the same files: layout tabletop, "
      "single, room (a table on a floor among furniture) or clutter (LM-O-like groups; distractors = non-target "
      "primitives per scene), sensor none / d435 / kinect, objects 'primitives' or a folder of PLY/OBJ (model_scale metres per "
      "unit). progress(done, total) after each image. Returns a summary dict.");
}

}  // namespace pose6d::python
