// pose6d synth: a synthetic RGB-D dataset with exact ground truth, in BOP format.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "progress.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/shard.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/synth/synth_object.hpp"

namespace pose6d::cli {

namespace {

struct SynthOptions {
  std::string out;
  std::string objects = "primitives";
  int scenes = 1;
  int images = 10;
  std::string layout = "tabletop";
  std::string sensor = "none";
  std::uint64_t seed = 0;
  int objects_per_scene = 5;
  int distractors = 0;
  int variants = 1;
  double model_scale = 0.001;
  std::string camera = "d435";
  bool no_rgb = false;
  std::string shard;  // "K/N"; empty: the whole dataset
};

void run_synth(const SynthOptions& o) {
  synth::SynthParams params;
  params.scenes = o.scenes;
  params.images_per_scene = o.images;
  params.layout = o.layout == "single" ? synth::LayoutKind::single
                  : o.layout == "room"  ? synth::LayoutKind::room
                  : o.layout == "clutter" ? synth::LayoutKind::clutter
                                        : synth::LayoutKind::tabletop;
  params.sensor.kind = o.sensor == "d435" ? synth::SensorKind::d435
                       : o.sensor == "kinect" ? synth::SensorKind::kinect
                                              : synth::SensorKind::none;
  params.seed = o.seed;
  params.tabletop.objects = o.objects_per_scene;
  params.room.objects = o.objects_per_scene;
  params.clutter.distractors = o.distractors;
  params.render.shade = !o.no_rgb;
  if (!o.shard.empty()) params.shard = io::parse_shard(o.shard, "--shard");
  if (o.camera != "d435") {
    params.camera = io::read_camera_json(o.camera);
    if (params.camera.width <= 0 || params.camera.height <= 0) {
      throw InvalidArgument("--camera " + o.camera + ": needs width and height");
    }
  }

  std::vector<synth::SynthObject> models;
  if (o.objects == "primitives") {
    synth::PrimitiveSetParams primitives;
    primitives.variants = o.variants;
    models = synth::make_primitive_objects(o.seed, primitives);
  } else {
    model::ModelDatabaseParams dir;
    dir.scale = o.model_scale;
    models = synth::make_synth_objects(model::load_model_directory(o.objects, dir));
  }

  const ProgressBar progress("synth", synth::shard_image_count(params), "images");
  const synth::SynthSummary s = synth::write_synthetic_dataset(
      o.out, models, params, [&progress](const synth::SynthProgress& p) { progress.update(p.images_done); });

  std::printf("pose6d synth: wrote a BOP dataset to %s (split '%s')\n", s.root.c_str(), params.split.c_str());
  if (!params.shard.whole()) {
    std::printf("  shard %s: %d of the %d scenes (scene s when s mod %d = %d); %s\n", params.shard.text().c_str(), s.scenes,
                params.scenes, params.shard.count, params.shard.index - 1,
                s.targets_written ? "every scene is done, wrote test_targets_bop19.json"
                                  : "test_targets_bop19.json is left to the shard that finishes last");
  }
  std::printf("  %d scene(s) x %d image(s), %dx%d, layout %s, sensor %s, seed %llu\n", s.scenes, o.images,
              params.camera.width, params.camera.height, synth::layout_name(params.layout),
              synth::sensor_name(params.sensor.kind), static_cast<unsigned long long>(o.seed));
  std::printf("  %d model(s):\n", s.models);
  for (const synth::SynthObject& m : models) {
    const std::string what = m.primitive ? m.primitive->describe() : m.model->name;
    std::printf("    obj %d  %-58s diameter %.1f mm, %zu stable pose(s), %zu+%zu symmetries\n", m.obj_id(), what.c_str(),
                m.model->diameter_m * 1e3, m.stable_poses.size(), m.model->symmetries.discrete.size(),
                m.model->symmetries.continuous.size());
  }
  std::printf("  %d instance(s), mean visib_fract %.3f, %d target(s) with visib_fract >= %.2f", s.instances,
              s.mean_visib_fract, s.targets, params.target_min_visib_fract);
  if (params.layout != synth::LayoutKind::single) std::printf(", %d object(s) found no free place", s.left_out);
  std::printf("\n");
  const double n = s.images > 0 ? s.images : 1;
  std::printf("  %d files, %.2f MB in %.2f s (%.1f images/s); per image: layout %.2f, render %.2f, sensor %.2f, "
              "gt_info %.2f, write %.2f ms\n",
              s.files, static_cast<double>(s.bytes) / 1e6, s.seconds, s.images / s.seconds, s.timings.layout_ms / n,
              s.timings.render_ms / n, s.timings.sensor_ms / n, s.timings.gt_info_ms / n, s.timings.write_ms / n);
}

}  // namespace

void add_synth_command(CLI::App& app) {
  auto o = std::make_shared<SynthOptions>();
  CLI::App* cmd = app.add_subcommand(
      "synth",
      "Synthetic RGB-D dataset with exact ground truth, in BOP format (camera.json, models/, <split>/<scene>/\n"
      "scene_camera.json, scene_gt.json, scene_gt_info.json, depth/, rgb/, mask/, mask_visib/,\n"
      "test_targets_bop19.json). The same options and seed give byte-identical files.\n"
      "Example: pose6d synth --out synth_ds --scenes 2 --images 5 --sensor d435 --seed 7");
  cmd->add_option("--out", o->out, "folder to create (must not exist or be empty)")->required();
  cmd->add_option("--objects", o->objects,
                  "'primitives' ([PointNetGrasp]'s seven workpieces, sizes from Table C.1) or a folder of .ply/.obj models")
      ->capture_default_str();
  cmd->add_option("--scenes", o->scenes, "number of scenes")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--images", o->images, "images per scene")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--layout", o->layout,
                  "tabletop: objects resting on a table, one arrangement per scene, a camera per image;\n"
                  "single: [PointNetGrasp]'s dataset, one object per image at X, Y in [-0.5, 0.5] m, Z in [0.6, 1.0] m;\n"
                  "room: a table (top 0.6-1.2 x 0.5-0.8 m, 2-4 cm thick, 0.70-0.78 m high, four legs) on the floor\n"
                  "(the infinite plane), walls behind and to the left (70 % each, 1-2 m away), 2-6 boxes, tables,\n"
                  "chairs and shelves on the floor off the table, the objects on the top; a camera in front, 1.2-2.0 m\n"
                  "from the objects at a pitch of 25-40 deg and an azimuth within 35 deg of straight on. World frame\n"
                  "on the table top (z up, origin at its centre); scene_gt holds only the objects on the table;\n"
                  "scene_room.json holds the table, its top plane and the scenery's boxes;\n"
                  "clutter: as LM-O, 5-8 objects in a tight group on a table, touching and hiding one another\n"
                  "(mean visib_fract about 0.7), some on their sides, a camera 0.8-1.2 m\n"
                  "away at a pitch of 5-25 deg; --distractors adds primitives drawn but left out of the ground truth")
      ->check(CLI::IsMember({"tabletop", "single", "room", "clutter"}))
      ->capture_default_str();
  cmd->add_option("--sensor", o->sensor, "depth noise model: none (exact), d435 (active stereo), kinect (Kinect v1)")
      ->check(CLI::IsMember({"none", "d435", "kinect"}))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "random seed (sizes, layouts, cameras, noise)")->capture_default_str();
  cmd->add_option("--objects-per-scene", o->objects_per_scene, "tabletop, room: objects per scene")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--distractors", o->distractors,
                  "clutter: non-target primitives per scene, drawn but not in scene_gt/scene_gt_info/masks/targets")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--variants", o->variants, "primitives: models per kind, each with its own sizes (obj ids 1..7*V)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--model-scale", o->model_scale,
                  "model folder: metres per file unit (0.001 for BOP models in mm, 1 for meshes in metres)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--camera", o->camera, "a BOP camera.json with width and height, or 'd435' (640x480 defaults)")
      ->capture_default_str();
  cmd->add_flag("--no-rgb", o->no_rgb, "skip the shaded rgb/ images (faster)");
  cmd->add_option("--shard", o->shard,
                  "K/N: write only the scenes s with s mod N = K - 1 (1 <= K <= N), into --out shared by the N\n"
                  "shards; together they write the whole run's files byte for byte (the last to finish writes\n"
                  "test_targets_bop19.json)");
  cmd->callback([o] { run_synth(*o); });
}

}  // namespace pose6d::cli
