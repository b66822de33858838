#include "pose6d/synth/bop_render.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/statistics.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/synth/sensor.hpp"

namespace pose6d::synth {

namespace fs = std::filesystem;

GroundTruthRender render_bop_ground_truth(const std::string& root, const std::string& split, int scene_id, int im_id,
                                          bool eval_models) {
  if (scene_id < 0) throw InvalidArgument("render: scene id must be >= 0, got " + std::to_string(scene_id));
  if (im_id < 0) throw InvalidArgument("render: image id must be >= 0, got " + std::to_string(im_id));
  const io::BopDataset dataset(root);
  GroundTruthRender out;

  const std::string camera_path = dataset.scene_camera_path(split, scene_id);
  const std::map<int, io::SceneCamera> cameras = io::read_scene_camera(camera_path);
  const auto cam = cameras.find(im_id);
  if (cam == cameras.end()) throw FormatError(camera_path, "has no image " + std::to_string(im_id));
  out.camera = cam->second.camera;
  std::error_code ec;
  int width = 0, height = 0;
  if (fs::is_regular_file(dataset.camera_path(), ec)) {
    const CameraIntrinsics base = io::read_camera_json(dataset.camera_path());
    width = base.width;
    height = base.height;
  }
  if (width <= 0 || height <= 0) {
    const std::string depth_path = dataset.image_path(split, scene_id, "depth", im_id);
    if (!fs::is_regular_file(depth_path, ec)) {
      throw IoError(dataset.camera_path(), "gives no image size, and there is no " + depth_path + " to take it from");
    }
    const DepthImage d = io::read_depth(depth_path);
    width = d.width;
    height = d.height;
  }
  out.camera.width = width;
  out.camera.height = height;

  const std::string gt_path = dataset.scene_gt_path(split, scene_id);
  const std::map<int, std::vector<io::GtPose>> gt = io::read_scene_gt(gt_path);
  const auto poses = gt.find(im_id);
  if (poses == gt.end()) throw FormatError(gt_path, "has no image " + std::to_string(im_id));
  out.gt = poses->second;

  std::map<int, TriangleMesh> meshes;
  std::map<int, bool> closed;
  std::vector<RenderObject> objects;
  for (const io::GtPose& g : out.gt) {
    if (meshes.count(g.obj_id) == 0) {
      meshes[g.obj_id] = io::read_ply_mesh(dataset.model_path(g.obj_id, eval_models), 0.001);
      closed[g.obj_id] = is_closed_outward(meshes[g.obj_id]);
    }
  }
  for (const io::GtPose& g : out.gt) {
    RenderObject o;
    o.mesh = &meshes.at(g.obj_id);
    o.closed = closed.at(g.obj_id);
    o.T_cam_obj = g.T_cam_obj;
    objects.push_back(o);
  }
  RenderParams params;
  params.shade = false;
  Renderer renderer(params);
  renderer.render(out.camera, objects, std::nullopt, out.frame);
  quantise_depth(out.frame.depth, out.camera, out.depth);
  return out;
}

DepthComparison compare_depth(const DepthImage& rendered, const DepthImage& measured, double depth_scale,
                              const LabelImage* mask) {
  if (!std::isfinite(depth_scale) || !(depth_scale > 0.0)) throw InvalidArgument("compare_depth: depth_scale must be > 0");
  if (rendered.width != measured.width || rendered.height != measured.height || rendered.channels != 1 ||
      measured.channels != 1) {
    throw InvalidArgument("compare_depth: rendered " + std::to_string(rendered.width) + "x" + std::to_string(rendered.height) +
                          " and measured " + std::to_string(measured.width) + "x" + std::to_string(measured.height) +
                          " differ in size");
  }
  if (mask != nullptr && (mask->width != rendered.width || mask->height != rendered.height)) {
    throw InvalidArgument("compare_depth: mask size differs from the depth's");
  }
  std::vector<double> diffs;
  for (std::size_t i = 0; i < rendered.data.size(); ++i) {
    if (rendered.data[i] == 0 || measured.data[i] == 0) continue;
    if (mask != nullptr && mask->data[i] == 0) continue;
    diffs.push_back(std::abs(static_cast<double>(rendered.data[i]) - measured.data[i]) * depth_scale);
  }
  DepthComparison c;
  c.pixels = diffs.size();
  if (diffs.empty()) return c;
  double sum = 0.0;
  std::size_t within = 0;
  for (double d : diffs) {
    sum += d;
    within += d <= 15.0 ? 1 : 0;
  }
  c.mean_abs_mm = sum / static_cast<double>(diffs.size());
  c.within_15mm = static_cast<double>(within) / static_cast<double>(diffs.size());
  c.median_abs_mm = median(std::move(diffs));
  return c;
}

}  // namespace pose6d::synth
