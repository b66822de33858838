#include "pose6d/io/bop_frames.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>

#include "pose6d/core/error.hpp"
#include "pose6d/io/camera_json.hpp"

namespace pose6d::io {

namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool has_extension(const fs::path& p, const std::vector<std::string>& extensions) {
  const std::string ext = lower(p.extension().string());
  return std::find(extensions.begin(), extensions.end(), ext) != extensions.end();
}

std::string first_existing(const BopDataset& dataset, const std::string& split, int scene_id, int im_id,
                           const std::string& kind, const std::vector<std::string>& extensions) {
  for (const std::string& ext : extensions) {
    const std::string p = dataset.image_path(split, scene_id, kind, im_id, ext);
    if (fs::is_regular_file(p)) return p;
  }
  return "";
}

}  // namespace

const std::vector<std::string>& depth_image_extensions() {
  static const std::vector<std::string> e = {".png", ".tif", ".tiff"};
  return e;
}

const std::vector<std::string>& color_image_extensions() {
  static const std::vector<std::string> e = {".png", ".jpg", ".jpeg", ".tif", ".tiff"};
  return e;
}

std::string find_depth_image(const BopDataset& dataset, const std::string& split, int scene_id, int im_id) {
  return first_existing(dataset, split, scene_id, im_id, "depth", depth_image_extensions());
}

std::string find_color_image(const BopDataset& dataset, const std::string& split, int scene_id, int im_id) {
  std::string p = first_existing(dataset, split, scene_id, im_id, "rgb", color_image_extensions());
  return p.empty() ? first_existing(dataset, split, scene_id, im_id, "gray", color_image_extensions()) : p;
}

std::vector<std::string> list_depth_images(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file() && has_extension(entry.path(), depth_image_extensions())) files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InvalidArgument(dir + ": the folder holds no depth images (.png, .tif, .tiff)");
  return files;
}

std::string matching_color_image(const std::string& color_dir, const std::string& depth_path) {
  const fs::path depth(depth_path);
  const fs::path same = fs::path(color_dir) / depth.filename();
  if (fs::is_regular_file(same)) return same.string();
  for (const std::string& ext : color_image_extensions()) {
    const fs::path p = fs::path(color_dir) / (depth.stem().string() + ext);
    if (fs::is_regular_file(p)) return p.string();
  }
  throw IoError(same.string(), "no colour image for depth frame " + depth_path + " in " + color_dir);
}

BopFrameList list_bop_frames(const BopDataset& dataset, const BopFrameSelection& sel) {
  const std::vector<int> split_scenes = dataset.scene_ids(sel.split);
  if (split_scenes.empty()) throw IoError(dataset.root + "/" + sel.split, "no scene folders (6-digit names) in this split");
  for (int s : sel.scenes) {
    if (!std::binary_search(split_scenes.begin(), split_scenes.end(), s)) {
      throw InvalidArgument(dataset.root + " has no scene " + std::to_string(s) + " in split '" + sel.split + "'");
    }
  }
  CameraIntrinsics size_source;  // width and height from camera.json when present
  size_source.width = size_source.height = 0;
  if (fs::is_regular_file(dataset.camera_path())) size_source = read_camera_json(dataset.camera_path());

  BopFrameList list;
  for (int scene_id : split_scenes) {
    if (!sel.scenes.empty() && sel.scenes.count(scene_id) == 0) continue;
    const std::map<int, SceneCamera> cameras = read_scene_camera(dataset.scene_camera_path(sel.split, scene_id));
    std::map<int, std::vector<std::pair<int, int>>> per_image;
    if (sel.targets) {
      for (const Target& t : *sel.targets)
        if (t.scene_id == scene_id) per_image[t.im_id].emplace_back(t.obj_id, t.inst_count);
    } else {
      for (const auto& entry : cameras) per_image[entry.first];
    }
    for (const auto& [im_id, image_targets] : per_image) {
      if (!sel.images.empty() && sel.images.count(im_id) == 0) continue;
      const auto c = cameras.find(im_id);
      if (c == cameras.end()) {
        throw FormatError(dataset.scene_camera_path(sel.split, scene_id), "no entry for image " + std::to_string(im_id));
      }
      BopFrame f;
      f.scene_id = scene_id;
      f.im_id = im_id;
      f.camera = c->second.camera;
      f.camera.width = size_source.width;
      f.camera.height = size_source.height;
      f.depth_path = find_depth_image(dataset, sel.split, scene_id, im_id);
      f.color_path = find_color_image(dataset, sel.split, scene_id, im_id);
      f.targets = image_targets;
      if (sel.need_depth && f.depth_path.empty()) {
        list.skipped.push_back(dataset.image_path(sel.split, scene_id, "depth", im_id));
      } else {
        list.frames.push_back(std::move(f));
      }
    }
  }
  if (list.frames.empty() && !list.skipped.empty()) {
    throw IoError(list.skipped.front(), "no depth image (.png, .tif, .tiff) for any of the " +
                                            std::to_string(list.skipped.size()) + " selected image(s)");
  }
  if (list.frames.empty()) {
    throw InvalidArgument(dataset.root + ": no frames to run on in split '" + sel.split + "'" +
                          (sel.scenes.empty() ? "" : " in the selected scenes") +
                          (sel.images.empty() ? "" : " and images") + (sel.targets ? " among the targets" : ""));
  }
  // The shard's part of what the whole run processes: frames are numbered after the depth filter.
  list.frames = shard_items(list.frames, sel.shard);
  return list;
}

std::vector<Target> shard_targets(const std::vector<Target>& targets, const Shard& shard) {
  shard.validate();
  std::map<std::pair<int, int>, std::size_t> image_number;  // (scene, image) -> its place in (scene, image) order
  for (const Target& t : targets) image_number.emplace(std::make_pair(t.scene_id, t.im_id), 0);
  std::size_t n = 0;
  for (auto& [image, number] : image_number) number = n++;
  std::vector<Target> kept;
  for (const Target& t : targets) {
    if (shard.holds(image_number.at({t.scene_id, t.im_id}))) kept.push_back(t);
  }
  return kept;
}

}  // namespace pose6d::io
