#pragma once
// The frames of a BOP dataset that a method runs on, and the one rule for which depth and colour
// files belong to an image: `pose6d estimate`, `pose6d eval` and the Python module enumerate frames
// through this file, so that a dataset one of them reads, the others read too.
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/shard.hpp"

namespace pose6d::io {

// The file extensions tried, in this order, for an image of each kind (lower case; the BOP
// toolkit writes .png depth and .png or .jpg colour; TUM-style and PCL grabber data use .tif).
const std::vector<std::string>& depth_image_extensions();  // .png .tif .tiff
const std::vector<std::string>& color_image_extensions();  // .png .jpg .jpeg .tif .tiff

// The depth (kind "depth") or colour ("rgb", then "gray") image of a frame that exists on disk,
// or "" when there is none.
std::string find_depth_image(const BopDataset& dataset, const std::string& split, int scene_id, int im_id);
std::string find_color_image(const BopDataset& dataset, const std::string& split, int scene_id, int im_id);

// The same rule for a loose folder of frames (`pose6d locate --depth DIR --rgb DIR`): the depth
// images of `dir` sorted by name; and the colour image of a depth frame in `color_dir`, the same
// file name or the same stem with a colour extension. Throws InvalidArgument when `dir` holds no
// depth image, IoError when no colour image matches.
std::vector<std::string> list_depth_images(const std::string& dir);
std::string matching_color_image(const std::string& color_dir, const std::string& depth_path);

struct BopFrame {
  int scene_id = 0, im_id = 0;
  CameraIntrinsics camera;   // the image's K and depth_scale; width/height from camera.json (0 when absent)
  std::string depth_path;    // "" when the frame has no depth image
  std::string color_path;    // "" when the frame has no colour image
  std::vector<std::pair<int, int>> targets;  // (obj_id, inst_count), in the targets file's order
};

struct BopFrameSelection {
  std::string split = "test";
  std::set<int> scenes;  // empty: every scene of the split
  std::set<int> images;  // empty: every target image (or every image without targets)
  // The BOP protocol's targets (test_targets_bop19.json): with them, their images; without, every
  // image of scene_camera.json.
  std::optional<std::vector<Target>> targets;
  bool need_depth = true;  // frames without a depth image are left out (listed in `skipped`)
  // The part of a sharded run (io/shard.hpp): frame i of the whole run's list (after the depth
  // filter) belongs to shard (i mod N) + 1. Default 1/1: every frame. A shard may get no frame.
  Shard shard;
};

struct BopFrameList {
  std::vector<BopFrame> frames;
  std::vector<std::string> skipped;  // the depth image paths that do not exist (need_depth)
};

// The frames to run on, in (scene, image) order. Throws IoError when the split has no scene
// folder or no selected frame has a depth image, InvalidArgument when a selected scene is not in
// the split or nothing is selected, FormatError when a target image has no scene_camera entry.
// `selection.shard` picks its part of them last.
BopFrameList list_bop_frames(const BopDataset& dataset, const BopFrameSelection& selection);

// The targets of a shard's images (`pose6d eval --shard`): the distinct (scene, image) pairs of the
// targets, in (scene, image) order, image i to shard (i mod N) + 1; the targets kept in file order.
// With the targets file as the frame list (every target image with depth, no --scenes/--images),
// shard K of an estimate run and shard K of an eval run cover the same images.
std::vector<Target> shard_targets(const std::vector<Target>& targets, const Shard& shard);

}  // namespace pose6d::io
