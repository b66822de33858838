#pragma once
// Synthetic RGB-D datasets with exact ground truth, in the BOP format
// (docs/bop_datasets_format.md of the BOP toolkit):
//
//   DIR/camera.json                          the camera (BOP keys, image size, depth_scale)
//   DIR/models/obj_NNNNNN.ply                the models, millimetres (binary PLY, normals, colours)
//   DIR/models/models_info.json              diameter, bounding box, symmetries (mm)
//   DIR/models/primitives.json               (primitives only) kind and sizes of each obj_id
//   DIR/test_targets_bop19.json              instances with visib_fract >= 0.1, per image and object
//   DIR/<split>/<scene>/scene_camera.json    cam_K, depth_scale, cam_R_w2c / cam_t_w2c (T_cam_world)
//   DIR/<split>/<scene>/scene_gt.json        cam_R_m2c / cam_t_m2c per instance
//   DIR/<split>/<scene>/scene_gt_info.json   gt_info.hpp
//   DIR/<split>/<scene>/depth/NNNNNN.png     16-bit depth, raw * depth_scale = mm
//   DIR/<split>/<scene>/rgb/NNNNNN.png       the shaded colour image
//   DIR/<split>/<scene>/mask/NNNNNN_KKKKKK.png, mask_visib/...   8-bit, 0 / 255
//   DIR/<split>/<scene>/scene_room.json      (room only) the table (mm), its top plane in the world
//                                            frame, and every box of the scenery (room_layout.hpp)
//
// Scene and image ids start at 0. Tabletop: one arrangement of objects per scene, one camera per
// image (scene_layout.hpp); single: one object per image, the models taken in turn (image i of scene
// s shows model (s * images + i) mod models), world = camera frame; room: a table on a floor with
// furniture around it (room_layout.hpp), one arrangement per scene, one camera per image, the world
// frame on the table top (z up), scene_gt holding only the objects on the table; clutter: LM-O-like
// groups of touching objects on a table (clutter_layout.hpp), one arrangement per scene, one camera
// per image, scene_gt holding the targets only (not the distractors).
//
// Determinism: the same models, parameters and seed give byte-identical files, whatever else runs;
// every random choice comes from a stream keyed by (seed, purpose, scene, image).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/shard.hpp"
#include "pose6d/synth/clutter_layout.hpp"
#include "pose6d/synth/gt_info.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "pose6d/synth/renderer.hpp"
#include "pose6d/synth/room_layout.hpp"
#include "pose6d/synth/scene_layout.hpp"
#include "pose6d/synth/sensor.hpp"

namespace pose6d::synth {

enum class LayoutKind { tabletop, single, room, clutter };
const char* layout_name(LayoutKind kind);  // "tabletop", "single", "room", "clutter"

struct SynthParams {
  int scenes = 1;            // >= 1
  int images_per_scene = 10;  // >= 1
  LayoutKind layout = LayoutKind::tabletop;
  SensorParams sensor;        // default: none (exact depth)
  std::uint64_t seed = 0;
  CameraIntrinsics camera;    // default: RealSense D435 640x480 ([PlaneIso]); width, height > 0
  TabletopParams tabletop;
  SingleParams single;
  RoomParams room;
  ClutterParams clutter;
  GtInfoParams gt_info;
  RenderParams render;        // shade = false: no rgb/ images
  std::string split = "test";  // the folder of the scenes
  bool write_masks = true;     // mask/ and mask_visib/
  double target_min_visib_fract = 0.1;  // BOP19 targets: instances at least 10 % visible
  // Which scenes this run writes (io/shard.hpp: scene s belongs to shard (s mod N) + 1; default
  // 1/1, all). Scene ids, image ids and every random stream are the whole run's, so the N shards
  // write, between them, exactly the files of one whole run (write_synthetic_dataset).
  io::Shard shard;

  // Throws InvalidArgument naming the field: scenes, images_per_scene >= 1; a valid camera with
  // width, height > 0; split a plain folder name (no '/', not "." or ".."); target_min_visib_fract
  // in [0, 1]; and what the nested structs' validate() (shard's included) reject.
  void validate() const;
};

// One image in memory: what the files of one image hold.
struct SynthFrame {
  int scene_id = 0;
  int im_id = 0;
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  std::vector<io::GtPose> gt;           // T_cam_obj per instance
  RenderedFrame render;                 // exact depth (metres), instance ids, colour
  DepthImage depth;                     // after the sensor model, raw units of camera.depth_scale
  std::vector<io::GtInfo> info;         // empty unless asked for
  std::vector<Image<std::uint8_t>> masks, masks_visib;
};

// Milliseconds spent per stage, summed over the images made.
struct SynthTimings {
  double layout_ms = 0, render_ms = 0, sensor_ms = 0, gt_info_ms = 0, write_ms = 0;
};

// Makes frames one by one; keeps the renderer, the sensor's scratch and the current scene's layout.
// The models must outlive it. Not thread-safe (use one per thread).
class FrameGenerator {
 public:
  // Throws InvalidArgument for no models, bad parameters (see SynthParams, the parameter structs),
  // or a camera without a size.
  FrameGenerator(const std::vector<SynthObject>& models, const SynthParams& params);

  // The frame of (scene_id, im_id), ids >= 0. with_gt_info: also info and masks. Deterministic in
  // (models, params, scene_id, im_id), whatever was made before.
  void make(int scene_id, int im_id, SynthFrame& frame, bool with_gt_info = true);

  const TabletopScene& tabletop_scene(int scene_id);  // the arrangement of a tabletop scene
  const RoomScene& room_scene(int scene_id);          // the arrangement of a room scene
  const ClutterScene& clutter_scene(int scene_id);    // the arrangement of a clutter scene
  const SynthTimings& timings() const { return timings_; }

 private:
  const std::vector<SynthObject>& models_;
  SynthParams params_;
  Renderer renderer_;
  SensorSimulator sensor_;
  GtInfoCalculator gt_info_;
  int scene_cached_ = -1;
  TabletopScene scene_;
  int room_cached_ = -1;
  RoomScene room_;
  std::vector<TriangleMesh> room_meshes_;  // one per box of room_.boxes
  int clutter_cached_ = -1;
  ClutterScene clutter_;
  std::vector<SynthObject> distractor_models_;  // the clutter layout's primitives, made once
  std::vector<RenderObject> objects_;      // the targets (what scene_gt and gt_info hold)
  std::vector<RenderObject> drawn_;        // the targets, then the scenery
  SynthTimings timings_;
};

struct SynthProgress {
  int images_done = 0;
  int images_total = 0;
};

struct SynthSummary {
  std::string root;
  int scenes = 0, images = 0, models = 0;  // written by this run (its shard's scenes)
  int instances = 0;         // scene_gt entries
  int targets = 0;           // instances with visib_fract >= target_min_visib_fract
  bool targets_written = false;  // test_targets_bop19.json written (by a shard: it found every scene done)
  int left_out = 0;          // tabletop / room / clutter objects that found no free place (summed over scenes)
  double mean_visib_fract = 0.0;
  int files = 0;
  std::uintmax_t bytes = 0;
  double seconds = 0.0;
  SynthTimings timings;
};

// Writes the dataset into out_dir, which must not exist or be an empty folder (so that no file of an
// older dataset stays beside the new ones). `progress` is called after each image.
// Sharded (params.shard K/N, N > 1), the N shards of one run share out_dir, each writing its scenes
// (which must be new or empty folders); the shard holding scene 0 writes models/, models_eval/ and
// camera.json, and the one that finds every scene's scene_gt_info.json present when it is done writes
// test_targets_bop19.json from the scene files. Run in any order, at once or one after the other,
// they leave the same files, byte for byte, as the whole run.
// Throws InvalidArgument for bad parameters or a non-empty out_dir, IoError when writing fails.
// The images this run makes: images_per_scene times the number of the shard's scenes.
int shard_image_count(const SynthParams& params);

SynthSummary write_synthetic_dataset(const std::string& out_dir, const std::vector<SynthObject>& models,
                                     const SynthParams& params,
                                     const std::function<void(const SynthProgress&)>& progress = {});

}  // namespace pose6d::synth
