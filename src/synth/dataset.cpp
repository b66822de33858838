#include "pose6d/synth/dataset.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/json_file.hpp"
#include "pose6d/io/ply.hpp"
#include "random.hpp"
#include "require.hpp"

namespace pose6d::synth {

namespace fs = std::filesystem;

namespace {

using detail::require;

void validate(const std::vector<SynthObject>& models, const SynthParams& p) {
  require(!models.empty(), "synth: no object models");
  p.validate();
  for (const SynthObject& m : models) require(m.model && m.obj_id() >= 1, "synth: model obj_id must be >= 1");
}

TriangleMesh in_millimetres(const TriangleMesh& mesh) {
  TriangleMesh mm = mesh;
  for (Eigen::Vector3f& v : mm.vertices) v *= 1000.0f;
  return mm;
}

// A new or empty folder for a whole run (so that no file of an older dataset stays beside the new
// ones). A shard shares the folder with the other shards of its run: only its own scene folders
// must be new or empty.
io::BopDataset prepare_out_dir(const std::string& out_dir, const SynthParams& params) {
  std::error_code ec;
  const auto require_empty = [&](const std::string& dir, const std::string& why) {
    if (!fs::exists(dir, ec)) return;
    require(fs::is_directory(dir, ec), "synth: " + dir + " exists and is not a folder");
    require(fs::directory_iterator(dir, ec) == fs::directory_iterator(), "synth: " + dir + " is not empty " + why);
  };
  if (params.shard.whole()) require_empty(out_dir, "(write a dataset into a new or empty folder)");
  fs::create_directories(out_dir, ec);
  if (ec) throw IoError(out_dir, "cannot create folder: " + ec.message());
  const io::BopDataset dataset(out_dir);
  if (!params.shard.whole()) {
    for (int s = 0; s < params.scenes; ++s) {
      if (params.shard.holds(static_cast<std::size_t>(s))) {
        require_empty(dataset.scene_dir(params.split, s),
                      "(shard " + params.shard.text() + " writes this scene: give the shards of one run a new folder)");
      }
    }
  }
  return dataset;
}

// Writes `path` through a temporary file in the same folder, renamed into place, so that another
// shard reading the folder sees the whole file or none. The temporary's name holds the shard: two
// shards writing the same file never share one.
void write_by_rename(const std::string& path, const io::Shard& shard, const std::function<void(const std::string&)>& write) {
  const std::string part = path + ".part" + std::to_string(shard.index) + "of" + std::to_string(shard.count);
  write(part);
  std::error_code ec;
  fs::rename(part, path, ec);
  if (ec) throw IoError(path, "cannot move " + part + " into place: " + ec.message());
}

// models/, models_eval/, primitives.json and camera.json: the same for every scene.
void write_models_and_camera(const io::BopDataset& dataset, const std::vector<SynthObject>& models, const SynthParams& params) {
  std::error_code ec;
  fs::create_directories(dataset.models_dir(), ec);
  if (ec) throw IoError(dataset.models_dir(), "cannot create folder: " + ec.message());
  std::map<int, io::ModelInfo> infos;
  nlohmann::json primitives = nlohmann::json::object();
  for (const SynthObject& m : models) {
    io::write_ply(dataset.model_path(m.obj_id()), in_millimetres(m.model->mesh));
    infos[m.obj_id()] = model::model_info(*m.model);
    if (m.primitive) {
      nlohmann::json parts = nlohmann::json::array();
      for (const PrimitivePart& p : m.primitive->parts) {
        parts.push_back({{"type", p.type == PrimitivePart::Type::box ? "box" : "cylinder"},
                         {"centre_mm", {p.centre_m.x() * 1e3, p.centre_m.y() * 1e3, p.centre_m.z() * 1e3}},
                         {"size_mm", {p.size_m.x() * 1e3, p.size_m.y() * 1e3, p.size_m.z() * 1e3}}});
      }
      primitives[std::to_string(m.obj_id())] = {
          {"kind", primitive_name(m.primitive->kind)}, {"description", m.primitive->describe()}, {"parts", parts}};
    }
  }
  io::write_models_info(dataset.models_info_path(), infos);
  // models_eval/: what the BOP toolkit (and pose6d eval) scores with. BOP ships resampled meshes
  // there; ours are exact already, so the same files.
  fs::create_directories(dataset.models_dir(true), ec);
  if (ec) throw IoError(dataset.models_dir(true), "cannot create folder: " + ec.message());
  for (const SynthObject& m : models) {
    fs::copy_file(dataset.model_path(m.obj_id()), dataset.model_path(m.obj_id(), true), fs::copy_options::overwrite_existing, ec);
    if (ec) throw IoError(dataset.model_path(m.obj_id(), true), "cannot write: " + ec.message());
  }
  io::write_models_info(dataset.models_info_path(true), infos);
  if (!primitives.empty()) io::write_json_file((fs::path(dataset.models_dir()) / "primitives.json").string(), primitives);
  io::write_camera_json(dataset.camera_path(), params.camera);
}

// test_targets_bop19.json needs every scene's visibilities, so it is made from the scene files on
// disk once all of them are there: by the whole run, or by whichever shard finishes last (a shard
// that finds a scene missing leaves it to that one; two finishing together write the same bytes).
// Per image, in image order: each object with instances at least target_min_visib_fract visible,
// in obj_id order, with their count. The files hold visib_fract as the shortest decimal that reads
// back to the same double, so this is the choice made on the frames in memory. Returns whether it
// wrote the file.
bool write_targets_when_complete(const io::BopDataset& dataset, const SynthParams& params) {
  for (int s = 0; s < params.scenes; ++s) {
    if (!fs::is_regular_file(dataset.scene_gt_info_path(params.split, s))) return false;
  }
  std::vector<io::Target> targets;
  for (int s = 0; s < params.scenes; ++s) {
    const auto gts = io::read_scene_gt(dataset.scene_gt_path(params.split, s));
    const auto infos = io::read_scene_gt_info(dataset.scene_gt_info_path(params.split, s));
    for (const auto& [im_id, gt] : gts) {
      const auto info = infos.find(im_id);
      if (info == infos.end() || info->second.size() != gt.size()) {
        throw FormatError(dataset.scene_gt_info_path(params.split, s),
                          "image " + std::to_string(im_id) + " does not match " + dataset.scene_gt_path(params.split, s));
      }
      std::map<int, int> visible_per_object;
      for (std::size_t k = 0; k < gt.size(); ++k) {
        if (info->second[k].visib_fract >= params.target_min_visib_fract) ++visible_per_object[gt[k].obj_id];
      }
      for (const auto& [obj_id, count] : visible_per_object) targets.push_back({s, im_id, obj_id, count});
    }
  }
  write_by_rename(dataset.targets_path(), params.shard, [&](const std::string& path) { io::write_targets(path, targets); });
  return true;
}

// scene_room.json: the table in millimetres, its top as the world plane z = 0 (n, d with n . x + d = 0,
// mm), and each box of the scenery (R row-major, t and size in mm), as BOP writes poses.
nlohmann::json room_json(const RoomScene& room) {
  nlohmann::json boxes = nlohmann::json::array();
  for (const RoomBox& b : room.boxes) {
    const Eigen::Matrix3d& R = b.T_world_box.linear();
    const Eigen::Vector3d t = b.T_world_box.translation() * 1e3;
    boxes.push_back({{"part", room_part_name(b.part)},
                     {"item", b.item},
                     {"kind", b.kind},
                     {"R_w2b", {R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)}},
                     {"t_w2b_mm", {t.x(), t.y(), t.z()}},
                     {"size_mm", {b.size_m.x() * 1e3, b.size_m.y() * 1e3, b.size_m.z() * 1e3}}});
  }
  return {{"table",
           {{"length_mm", room.table.length_m * 1e3},
            {"width_mm", room.table.width_m * 1e3},
            {"height_mm", room.table.height_m * 1e3},
            {"thickness_mm", room.table.thickness_m * 1e3}}},
          {"table_top_plane_world", {{"normal", {0.0, 0.0, 1.0}}, {"d_mm", 0.0}}},
          {"floor_plane_world", {{"normal", {0.0, 0.0, 1.0}}, {"d_mm", room.table.height_m * 1e3}}},
          {"objects_left_out", room.left_out},
          {"clutter_pieces", room.clutter_pieces},
          {"boxes", boxes}};
}

}  // namespace

const char* layout_name(LayoutKind kind) {
  switch (kind) {
    case LayoutKind::tabletop: return "tabletop";
    case LayoutKind::single: return "single";
    case LayoutKind::room: return "room";
    case LayoutKind::clutter: return "clutter";
  }
  return "?";
}

void SynthParams::validate() const {
  require_param(scenes >= 1, "SynthParams.scenes", ">= 1", scenes);
  require_param(images_per_scene >= 1, "SynthParams.images_per_scene", ">= 1", images_per_scene);
  require_param(layout == LayoutKind::tabletop || layout == LayoutKind::single || layout == LayoutKind::room ||
                    layout == LayoutKind::clutter,
                "SynthParams.layout", "tabletop, single, room or clutter",
                static_cast<int>(layout));
  camera.validate();
  require_param(camera.width > 0, "SynthParams.camera.width", "> 0 (the image size)", camera.width);
  require_param(camera.height > 0, "SynthParams.camera.height", "> 0 (the image size)", camera.height);
  if (split.empty() || split.find('/') != std::string::npos || split == "." || split == "..") {
    throw_bad_param("SynthParams.split", "a plain folder name", "'" + split + "'");
  }
  require_param(target_min_visib_fract >= 0.0 && target_min_visib_fract <= 1.0, "SynthParams.target_min_visib_fract",
                "in [0, 1]", target_min_visib_fract);
  sensor.validate();
  tabletop.validate();
  single.validate();
  room.validate();
  clutter.validate();
  gt_info.validate();
  render.validate();
  shard.validate();
}

FrameGenerator::FrameGenerator(const std::vector<SynthObject>& models, const SynthParams& params)
    : models_(models), params_(params), renderer_(params.render), sensor_(params.sensor), gt_info_(params.gt_info, params.render) {
  validate(models_, params_);
  if (params_.layout == LayoutKind::clutter && params_.clutter.distractors > 0) {
    // [PointNetGrasp]'s primitives, sizes of their own stream: the same for every scene of the run.
    distractor_models_ = make_primitive_objects(detail::stream_seed(params_.seed, detail::kPurposeDistractors));
  }
}

const ClutterScene& FrameGenerator::clutter_scene(int scene_id) {
  require(scene_id >= 0, "synth: scene_id must be >= 0");
  if (clutter_cached_ != scene_id) {
    clutter_ = make_clutter_scene(models_, distractor_models_, params_.clutter, params_.seed, scene_id);
    clutter_cached_ = scene_id;
  }
  return clutter_;
}

const TabletopScene& FrameGenerator::tabletop_scene(int scene_id) {
  require(scene_id >= 0, "synth: scene_id must be >= 0");
  if (scene_cached_ != scene_id) {
    scene_ = make_tabletop_scene(models_, params_.tabletop, params_.seed, scene_id);
    scene_cached_ = scene_id;
  }
  return scene_;
}

const RoomScene& FrameGenerator::room_scene(int scene_id) {
  require(scene_id >= 0, "synth: scene_id must be >= 0");
  if (room_cached_ != scene_id) {
    room_ = make_room_scene(models_, params_.room, params_.seed, scene_id);
    room_meshes_.clear();
    for (const RoomBox& b : room_.boxes) room_meshes_.push_back(box_mesh(b.size_m));
    room_cached_ = scene_id;
  }
  return room_;
}

namespace {

// The scenery's colours: wood, darker legs, pale walls, a hue per kind of clutter.
Rgb room_color(const RoomBox& b) {
  switch (b.part) {
    case RoomPart::table_top: return {156, 112, 72};
    case RoomPart::table_leg: return {96, 72, 52};
    case RoomPart::wall: return {205, 200, 188};
    case RoomPart::clutter: break;
  }
  if (b.kind == "box") return {170, 140, 95};
  if (b.kind == "chair") return {70, 90, 120};
  if (b.kind == "shelf") return {185, 175, 160};
  return {120, 95, 70};  // another table
}

}  // namespace

void FrameGenerator::make(int scene_id, int im_id, SynthFrame& frame, bool with_gt_info) {
  require(scene_id >= 0 && im_id >= 0, "synth: scene and image ids must be >= 0");
  const CameraIntrinsics& camera = params_.camera;
  frame.scene_id = scene_id;
  frame.im_id = im_id;
  frame.gt.clear();
  objects_.clear();
  auto add = [this, &frame](const model::ObjectModel& model, const Eigen::Isometry3d& T_cam_obj) {
    frame.gt.push_back({model.obj_id, T_cam_obj});
    RenderObject o;
    o.mesh = &model.mesh;
    o.T_cam_obj = T_cam_obj;
    o.closed = model.closed;
    // Meshes without colours get a colour per object id, so that the rgb images tell them apart.
    if (!model.mesh.has_colors()) o.color = kPrimitiveColors[static_cast<std::size_t>(model.obj_id - 1) % kPrimitiveColors.size()];
    objects_.push_back(o);
  };

  Stopwatch watch;
  std::optional<SupportPlane> plane;
  if (params_.layout == LayoutKind::tabletop) {
    const TabletopScene& scene = tabletop_scene(scene_id);
    frame.T_world_cam = sample_tabletop_camera(scene, params_.tabletop, params_.seed, scene_id, im_id);
    const Eigen::Isometry3d T_cam_world = frame.T_world_cam.inverse();
    for (const PlacedObject& o : scene.objects) add(*models_[o.model].model, T_cam_world * o.T_world_obj);
    plane = table_in_camera(frame.T_world_cam);
  } else if (params_.layout == LayoutKind::room) {
    const RoomScene& scene = room_scene(scene_id);
    frame.T_world_cam = sample_room_camera(scene, params_.room, params_.seed, scene_id, im_id);
    const Eigen::Isometry3d T_cam_world = frame.T_world_cam.inverse();
    for (const PlacedObject& o : scene.objects) add(*models_[o.model].model, T_cam_world * o.T_world_obj);
    plane = floor_in_camera(scene, frame.T_world_cam);
  } else if (params_.layout == LayoutKind::clutter) {
    const ClutterScene& scene = clutter_scene(scene_id);
    frame.T_world_cam = sample_clutter_camera(scene, params_.clutter, params_.seed, scene_id, im_id);
    const Eigen::Isometry3d T_cam_world = frame.T_world_cam.inverse();
    for (const PlacedObject& o : scene.objects) add(*models_[o.model].model, T_cam_world * o.T_world_obj);
    plane = table_in_camera(frame.T_world_cam);
  } else {
    const std::size_t index = (static_cast<std::size_t>(scene_id) * static_cast<std::size_t>(params_.images_per_scene) +
                               static_cast<std::size_t>(im_id)) %
                              models_.size();
    frame.T_world_cam = params_.single.top_view ? single_top_view_world_from_camera() : Eigen::Isometry3d::Identity();
    add(*models_[index].model, sample_single_pose(models_[index], camera, params_.single, params_.seed, scene_id, im_id));
  }

  // The scenery is drawn after the targets (instance ids past theirs) and is in no ground truth.
  const std::vector<RenderObject>* drawn = &objects_;
  if (params_.layout == LayoutKind::room) {
    drawn_ = objects_;
    for (std::size_t k = 0; k < room_.boxes.size(); ++k) {
      RenderObject o;
      o.mesh = &room_meshes_[k];
      o.T_cam_obj = frame.T_world_cam.inverse() * room_.boxes[k].T_world_box;
      o.color = room_color(room_.boxes[k]);
      o.closed = true;  // box_mesh is closed with its fronts outwards
      drawn_.push_back(o);
    }
    drawn = &drawn_;
  } else if (params_.layout == LayoutKind::clutter && !clutter_.distractors.empty()) {
    // The distractors: drawn, hiding targets like any object, in no ground truth.
    drawn_ = objects_;
    for (const PlacedObject& d : clutter_.distractors) {
      const model::ObjectModel& model = *distractor_models_[d.model].model;
      RenderObject o;
      o.mesh = &model.mesh;
      o.T_cam_obj = frame.T_world_cam.inverse() * d.T_world_obj;
      o.closed = model.closed;
      o.color = kPrimitiveColors[d.model % kPrimitiveColors.size()];
      drawn_.push_back(o);
    }
    drawn = &drawn_;
  }
  timings_.layout_ms += watch.ms();

  watch.restart();
  renderer_.render(camera, *drawn, plane, frame.render);
  timings_.render_ms += watch.ms();

  watch.restart();
  sensor_.simulate(frame.render.depth, camera,
                   detail::stream_seed(params_.seed, detail::kPurposeSensor, static_cast<std::uint64_t>(scene_id),
                                       static_cast<std::uint64_t>(im_id)),
                   frame.depth);
  timings_.sensor_ms += watch.ms();

  frame.info.clear();
  if (!with_gt_info || !params_.write_masks) {
    frame.masks.clear();
    frame.masks_visib.clear();
  }
  if (with_gt_info) {
    watch.restart();
    gt_info_.compute(camera, objects_, frame.depth, frame.info, params_.write_masks ? &frame.masks : nullptr,
                     params_.write_masks ? &frame.masks_visib : nullptr);
    timings_.gt_info_ms += watch.ms();
  }
}

int shard_image_count(const SynthParams& params) {
  int scenes = 0;
  for (int s = 0; s < params.scenes; ++s) scenes += params.shard.holds(static_cast<std::size_t>(s)) ? 1 : 0;
  return scenes * params.images_per_scene;
}

SynthSummary write_synthetic_dataset(const std::string& out_dir, const std::vector<SynthObject>& models,
                                     const SynthParams& params,
                                     const std::function<void(const SynthProgress&)>& progress) {
  const Stopwatch run_time;
  validate(models, params);
  require(!out_dir.empty(), "synth: out_dir is empty");
  const io::BopDataset dataset = prepare_out_dir(out_dir, params);

  FrameGenerator generator(models, params);
  SynthSummary summary;
  summary.root = out_dir;
  summary.models = static_cast<int>(models.size());
  double visib_sum = 0.0;
  SynthFrame frame;
  const int total = shard_image_count(params);
  const bool rgb = params.render.shade;
  std::error_code ec;
  for (int s = 0; s < params.scenes; ++s) {
    if (!params.shard.holds(static_cast<std::size_t>(s))) continue;
    ++summary.scenes;
    const std::string scene_dir = dataset.scene_dir(params.split, s);
    for (const char* sub : {"depth", "rgb", "mask", "mask_visib"}) {
      if ((std::string(sub) == "rgb" && !rgb) || (std::string(sub).rfind("mask", 0) == 0 && !params.write_masks)) continue;
      fs::create_directories(fs::path(scene_dir) / sub, ec);
      if (ec) throw IoError(scene_dir, "cannot create folder: " + ec.message());
    }
    std::map<int, io::SceneCamera> cameras;
    std::map<int, std::vector<io::GtPose>> gts;
    std::map<int, std::vector<io::GtInfo>> infos;
    for (int i = 0; i < params.images_per_scene; ++i) {
      generator.make(s, i, frame, true);
      const Stopwatch watch;
      io::write_png16(dataset.image_path(params.split, s, "depth", i), frame.depth);
      if (rgb) io::write_color(dataset.image_path(params.split, s, "rgb", i), frame.render.color);
      if (params.write_masks) {
        for (std::size_t k = 0; k < frame.gt.size(); ++k) {
          io::write_mask_png(dataset.mask_path(params.split, s, i, static_cast<int>(k), false), frame.masks[k]);
          io::write_mask_png(dataset.mask_path(params.split, s, i, static_cast<int>(k), true), frame.masks_visib[k]);
        }
      }
      summary.timings.write_ms += watch.ms();

      io::SceneCamera cam;
      cam.camera = params.camera;
      cam.T_cam_world = frame.T_world_cam.inverse();
      cameras[i] = cam;
      gts[i] = frame.gt;
      infos[i] = frame.info;
      for (std::size_t k = 0; k < frame.gt.size(); ++k) {
        ++summary.instances;
        visib_sum += frame.info[k].visib_fract;
        if (frame.info[k].visib_fract >= params.target_min_visib_fract) ++summary.targets;
      }
      ++summary.images;
      if (progress) progress({summary.images, total});
    }
    if (params.layout == LayoutKind::tabletop) summary.left_out += generator.tabletop_scene(s).left_out;
    if (params.layout == LayoutKind::clutter) summary.left_out += generator.clutter_scene(s).left_out;
    const Stopwatch watch;
    if (params.layout == LayoutKind::room) {
      const RoomScene& room = generator.room_scene(s);
      summary.left_out += room.left_out;
      io::write_json_file((fs::path(scene_dir) / "scene_room.json").string(), room_json(room));
    }
    io::write_scene_camera(dataset.scene_camera_path(params.split, s), cameras);
    io::write_scene_gt(dataset.scene_gt_path(params.split, s), gts);
    // Last, and by a rename: a scene with scene_gt_info.json is complete (see write_targets_when_complete).
    write_by_rename(dataset.scene_gt_info_path(params.split, s), params.shard,
                    [&](const std::string& path) { io::write_scene_gt_info(path, infos); });
    summary.timings.write_ms += watch.ms();
  }

  const Stopwatch watch;
  // What does not depend on the scenes is written once, by the shard that holds scene 0.
  if (params.shard.holds(0)) write_models_and_camera(dataset, models, params);
  summary.targets_written = write_targets_when_complete(dataset, params);
  summary.timings.write_ms += watch.ms();

  const SynthTimings& t = generator.timings();
  summary.timings.layout_ms = t.layout_ms;
  summary.timings.render_ms = t.render_ms;
  summary.timings.sensor_ms = t.sensor_ms;
  summary.timings.gt_info_ms = t.gt_info_ms;
  summary.mean_visib_fract = summary.instances > 0 ? visib_sum / summary.instances : 0.0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(out_dir)) {
    if (e.is_regular_file()) {
      ++summary.files;
      summary.bytes += e.file_size();
    }
  }
  summary.seconds = run_time.seconds();
  return summary;
}

}  // namespace pose6d::synth
