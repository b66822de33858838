// pose6d io: images, cameras, clouds, BOP files and the dataset's frames, overlays.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "numpy_convert.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/bop_frames.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/cloud_io.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/overlay.hpp"
#include "pose6d/io/pose_json.hpp"
#include "pose6d/io/results_merge.hpp"

namespace pose6d::python {

namespace {

PointCloud cloud_with_colors(const py::handle& points, const py::object& colors) {
  PointCloud cloud = cloud_from_numpy(points, "points");
  if (!colors.is_none()) {
    const ColorImage rgb = color_from_numpy(colors.attr("reshape")(1, -1, 3), "colors");  // N x 3 as a 1 x N image
    if (static_cast<std::size_t>(rgb.width) != cloud.size()) {
      throw InvalidArgument("colors must have one row per point (" + std::to_string(cloud.size()) + "), got " +
                            std::to_string(rgb.width));
    }
    cloud.rgba.resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      cloud.rgba[i] = pack_rgba(rgb.data[3 * i], rgb.data[3 * i + 1], rgb.data[3 * i + 2]);
    }
  }
  return cloud;
}

void bind_bop(py::module_& m) {
  py::class_<io::GtPose>(m, "GtPose", "One ground-truth instance of scene_gt.json (metres).")
      .def_readonly("obj_id", &io::GtPose::obj_id)
      .def_property_readonly("T_cam_obj", [](const io::GtPose& g) { return pose_to_numpy(g.T_cam_obj); });
  py::class_<io::SceneCamera>(m, "SceneCamera", "One entry of scene_camera.json.")
      .def_readonly("camera", &io::SceneCamera::camera)
      .def_property_readonly("T_cam_world", [](const io::SceneCamera& s) -> py::object {
        if (!s.T_cam_world) return py::none();
        return pose_to_numpy(*s.T_cam_world);
      });
  py::class_<io::Target>(m, "Target", "One entry of test_targets_bop19.json.")
      .def_readonly("scene_id", &io::Target::scene_id)
      .def_readonly("im_id", &io::Target::im_id)
      .def_readonly("obj_id", &io::Target::obj_id)
      .def_readonly("inst_count", &io::Target::inst_count);

  py::class_<io::BopResult> result(m, "BopResult",
                                   "One row of a BOP results CSV: R (3x3) and t_mm (millimetres) as the file holds them.");
  def_keyword_init<io::BopResult>(result);
  result.def_readwrite("scene_id", &io::BopResult::scene_id)
      .def_readwrite("im_id", &io::BopResult::im_id)
      .def_readwrite("obj_id", &io::BopResult::obj_id)
      .def_readwrite("score", &io::BopResult::score)
      .def_readwrite("time_s", &io::BopResult::time_s)
      .def_property(
          "R", [](const io::BopResult& r) { return matrix_to_numpy(r.R); },
          [](io::BopResult& r, const py::handle& R) { r.R = matrix3_from_numpy(R, "R"); })
      .def_property(
          "t_mm", [](const io::BopResult& r) { return matrix_to_numpy(r.t_mm).attr("ravel")(); },
          [](io::BopResult& r, const py::handle& t) { r.t_mm = vector3_from_numpy(t, "t_mm"); })
      .def_property_readonly("T_cam_obj", [](const io::BopResult& r) { return pose_to_numpy(r.T_cam_obj()); },
                             "The pose in metres (4x4).")
      // Picklable, so that rows travel between processes (pose6d.dask's workers return them); the
      // doubles as Python floats, so a row arrives bit for bit.
      .def(py::pickle(
          [](const io::BopResult& r) {
            return py::make_tuple(r.scene_id, r.im_id, r.obj_id, r.score,
                                  std::vector<double>(r.R.data(), r.R.data() + 9),
                                  std::vector<double>(r.t_mm.data(), r.t_mm.data() + 3), r.time_s);
          },
          [](const py::tuple& state) {
            if (state.size() != 7) throw InvalidArgument("BopResult: a pickled row has 7 fields, got " + std::to_string(state.size()));
            io::BopResult r;
            r.scene_id = state[0].cast<int>();
            r.im_id = state[1].cast<int>();
            r.obj_id = state[2].cast<int>();
            r.score = state[3].cast<double>();
            const auto R = state[4].cast<std::vector<double>>();
            const auto t = state[5].cast<std::vector<double>>();
            if (R.size() != 9 || t.size() != 3) throw InvalidArgument("BopResult: a pickled row needs 9 R and 3 t values");
            r.R = Eigen::Map<const Eigen::Matrix3d>(R.data());
            r.t_mm = Eigen::Map<const Eigen::Vector3d>(t.data());
            r.time_s = state[6].cast<double>();
            return r;
          }));

  m.def("read_scene_gt", &io::read_scene_gt, py::arg("path"), "scene_gt.json: {im_id: [GtPose, ...]}.");
  m.def("read_scene_camera", &io::read_scene_camera, py::arg("path"), "scene_camera.json: {im_id: SceneCamera}.");
  m.def("read_targets", &io::read_targets, py::arg("path"), "test_targets_bop19.json: [Target, ...].");
  m.def("read_results_csv", &io::read_results_csv, py::arg("path"),
        "A BOP results CSV (scene_id,im_id,obj_id,score,R,t,time): [BopResult, ...]. FormatError names the line.");
  m.def("write_results_csv", &io::write_results_csv, py::arg("path"), py::arg("results"),
        "Writes [BopResult, ...] as a BOP results CSV (the format the CLI's estimate writes).");

  m.def(
      "merge_results",
      [](const std::vector<std::pair<std::string, std::vector<io::BopResult>>>& files) {
        std::vector<io::ResultsFile> in;
        for (const auto& [path, rows] : files) in.push_back({path, rows});
        return io::merge_results(in);
      },
      py::arg("files"),
      "[(name, rows), ...] -> the rows in the single run's order (pose6d merge); InvalidArgument when one "
      "(scene, image, object) has rows in two of them, naming both.");
  m.def("merge_results_csvs", &io::merge_results_csvs, py::arg("paths"),
        "merge_results of the results CSVs at paths (pose6d merge).");

  py::class_<io::BopDataset>(m, "BopDataset", "A BOP dataset folder (camera.json, models/, <split>/<scene>/...).")
      .def(py::init<std::string>(), py::arg("root"), "Raises IoError when root is not a folder.")
      .def_readonly("root", &io::BopDataset::root)
      .def("camera_path", &io::BopDataset::camera_path)
      .def("targets_path", &io::BopDataset::targets_path)
      .def("models_dir", &io::BopDataset::models_dir, py::arg("eval") = false)
      .def("scene_dir", &io::BopDataset::scene_dir, py::arg("split"), py::arg("scene_id"))
      .def("scene_camera_path", &io::BopDataset::scene_camera_path, py::arg("split"), py::arg("scene_id"))
      .def("scene_gt_path", &io::BopDataset::scene_gt_path, py::arg("split"), py::arg("scene_id"))
      .def("splits", &io::BopDataset::splits)
      .def("scene_ids", &io::BopDataset::scene_ids, py::arg("split") = "test")
      .def("model_ids", &io::BopDataset::model_ids, py::arg("eval") = false);

  py::class_<io::BopFrame>(m, "BopFrame", "One image of a dataset to run on: its depth and colour files, its targets.")
      .def_readonly("scene_id", &io::BopFrame::scene_id)
      .def_readonly("im_id", &io::BopFrame::im_id)
      .def_readonly("depth_path", &io::BopFrame::depth_path)
      .def_readonly("color_path", &io::BopFrame::color_path)
      .def_readonly("targets", &io::BopFrame::targets, "[(obj_id, inst_count), ...]")
      .def_readonly("camera", &io::BopFrame::camera);
  m.def(
      "list_bop_frames",
      [](const io::BopDataset& dataset, const std::string& split, const std::set<int>& scenes,
         const std::set<int>& images, const std::optional<std::vector<io::Target>>& targets) {
        io::BopFrameSelection selection;
        selection.split = split;
        selection.scenes = scenes;
        selection.images = images;
        selection.targets = targets;
        const io::BopFrameList list = io::list_bop_frames(dataset, selection);
        return py::make_tuple(list.frames, list.skipped);
      },
      py::arg("dataset"), py::arg("split") = "test", py::arg("scenes") = std::set<int>{},
      py::arg("images") = std::set<int>{}, py::arg("targets") = py::none(),
      "The frames to run on: (frames, skipped depth paths). Empty scenes/images: all (every target image "
      "when targets are given).");
}

}  // namespace

void bind_io(py::module_& m) {
  m.def("read_depth", [](const std::string& path) { return image_to_numpy(io::read_depth(path)); }, py::arg("path"),
        "A 16-bit depth PNG/TIFF as a uint16 array (H, W), raw units (camera.depth_scale mm each).");
  m.def("read_color", [](const std::string& path) { return image_to_numpy(io::read_color(path)); }, py::arg("path"),
        "A colour PNG/JPEG/TIFF as a uint8 array (H, W, 3), R, G, B order.");
  m.def("write_depth", [](const std::string& path, const py::handle& depth) { io::write_png16(path, depth_from_numpy(depth, "depth")); },
        py::arg("path"), py::arg("depth"), "Writes a uint16 (H, W) array as a 16-bit PNG.");
  m.def("write_color", [](const std::string& path, const py::handle& rgb) { io::write_color(path, color_from_numpy(rgb, "rgb")); },
        py::arg("path"), py::arg("rgb"), "Writes a uint8 (H, W, 3) R, G, B array (PNG/JPEG by extension).");
  m.def("read_camera_json", &io::read_camera_json, py::arg("path"), "A camera.json (BOP keys) as CameraIntrinsics.");
  m.def("read_camera", &io::read_camera, py::arg("path"), py::arg("image_id") = py::none(),
        "camera.json, one scene_camera entry, or with image_id that entry of a whole scene_camera.json.");
  m.def("write_camera_json", &io::write_camera_json, py::arg("path"), py::arg("camera"));
  m.def("read_pose_json", [](const std::string& path) { return pose_to_numpy(io::read_pose_json(path)); }, py::arg("path"),
        "A transform file (as the CLI's --world-from-camera) as a 4x4 float64 array.");

  m.def("read_point_cloud",
        [](const std::string& path, double scale) {
          const PointCloud cloud = io::read_point_cloud(path, scale);
          return py::make_tuple(points_to_numpy(cloud), colors_to_numpy(cloud));
        },
        py::arg("path"), py::arg("scale") = 1.0,
        "A PCD/PLY cloud (points times scale): (points float32 (N, 3), colours uint8 (N, 3) or None). An "
        "organised cloud keeps one row per pixel, NaN where there is no point.");
  m.def("write_point_cloud",
        [](const std::string& path, const py::handle& points, const py::object& colors) {
          io::write_point_cloud(path, cloud_with_colors(points, colors));
        },
        py::arg("path"), py::arg("points"), py::arg("colors") = py::none(),
        "Writes points (N, 3) and optional uint8 colours (N, 3) as PCD or PLY (by extension).");

  bind_bop(m);

  m.def("depth_to_grey", [](const py::handle& depth) { return image_to_numpy(io::depth_to_grey(depth_from_numpy(depth, "depth"))); },
        py::arg("depth"), "A greyscale RGB rendering of raw depth (near bright), uint8 (H, W, 3).");
  m.def(
      "draw_boxes",
      [](const py::handle& image, const CameraIntrinsics& camera, const std::vector<py::handle>& poses,
         const std::vector<py::handle>& extents) {
        ColorImage canvas = color_from_numpy(image, "image");
        if (poses.size() != extents.size()) throw InvalidArgument("draw_boxes: one extents per pose");
        std::vector<io::OverlayBox> boxes;
        for (std::size_t k = 0; k < poses.size(); ++k) {
          boxes.push_back({pose_from_numpy(poses[k], "poses[" + std::to_string(k) + "]"),
                           vector3_from_numpy(extents[k], "extents[" + std::to_string(k) + "]")});
        }
        io::draw_boxes(canvas, camera, boxes);
        return image_to_numpy(std::move(canvas));
      },
      py::arg("image"), py::arg("camera"), py::arg("poses"), py::arg("extents"),
      "A copy of image (uint8 (H, W, 3)) with each box (4x4 T_cam_obj, extents (3,) metres) and its axes drawn.");
}

}  // namespace pose6d::python
