// pose6d estimate: run a pose method over the frames of a BOP dataset and write BOP results.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "commands.hpp"
#include "progress.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/units.hpp"

namespace fs = std::filesystem;

namespace pose6d::cli {

namespace {

struct EstimateOptions {
  std::string dataset, method = "locate", split = "test", scenes, images, targets, out;
  int obj_id = 0;  // 0: the targets' objects
  LocatorOptions locator;
  bool quiet = false;
};

std::set<int> parse_ids(const std::string& text, const char* option) {
  std::set<int> ids;
  if (text.empty()) return ids;
  for (double v : parse_numbers(text, 0, option)) {
    if (v < 0 || v != static_cast<double>(static_cast<int>(v))) {
      throw InvalidArgument(std::string(option) + ": '" + text + "' must list non-negative integers");
    }
    ids.insert(static_cast<int>(v));
  }
  return ids;
}

struct FrameTask {
  int scene_id = 0, im_id = 0;
  CameraIntrinsics camera;
  std::string depth_path;
  std::vector<std::pair<int, int>> targets;  // (obj_id, inst_count), in the targets file's order
};

// The frame's depth image (.png, .tif or .tiff); "" when there is none.
std::string depth_path(const io::BopDataset& dataset, const std::string& split, int scene_id, int im_id) {
  for (const char* ext : {".png", ".tif", ".tiff"}) {
    const std::string p = dataset.image_path(split, scene_id, "depth", im_id, ext);
    if (fs::is_regular_file(p)) return p;
  }
  return "";
}

struct FrameList {
  std::vector<FrameTask> frames;
  std::vector<std::string> without_depth;  // selected images whose depth image is missing: skipped
};

// The frames to run on: with a targets file, its images (the BOP protocol); otherwise every image of
// scene_camera.json. --scenes and --images select from those.
// Images without a depth image are left out (and listed): a partial copy of a dataset still runs,
// and eval counts their targets as missed.
FrameList list_frames(const io::BopDataset& dataset, const EstimateOptions& o,
                      const std::optional<std::vector<io::Target>>& targets) {
  const std::vector<int> split_scenes = dataset.scene_ids(o.split);
  if (split_scenes.empty()) throw IoError(dataset.root + "/" + o.split, "no scene folders (6-digit names) in this split");
  const std::set<int> want_scenes = parse_ids(o.scenes, "--scenes");
  const std::set<int> want_images = parse_ids(o.images, "--images");
  for (int s : want_scenes) {
    if (!std::binary_search(split_scenes.begin(), split_scenes.end(), s)) {
      throw InvalidArgument("--scenes: " + dataset.root + " has no scene " + std::to_string(s) + " in split '" + o.split + "'");
    }
  }
  CameraIntrinsics size_source;  // width and height from camera.json when present
  size_source.width = size_source.height = 0;
  if (fs::is_regular_file(dataset.camera_path())) size_source = io::read_camera_json(dataset.camera_path());

  FrameList list;
  for (int scene_id : split_scenes) {
    if (!want_scenes.empty() && want_scenes.count(scene_id) == 0) continue;
    const std::map<int, io::SceneCamera> cameras = io::read_scene_camera(dataset.scene_camera_path(o.split, scene_id));
    std::map<int, std::vector<std::pair<int, int>>> per_image;
    if (targets) {
      for (const io::Target& t : *targets)
        if (t.scene_id == scene_id) per_image[t.im_id].emplace_back(t.obj_id, t.inst_count);
    } else {
      for (const auto& entry : cameras) per_image[entry.first];
    }
    for (const auto& [im_id, image_targets] : per_image) {
      if (!want_images.empty() && want_images.count(im_id) == 0) continue;
      const auto c = cameras.find(im_id);
      if (c == cameras.end()) {
        throw FormatError(dataset.scene_camera_path(o.split, scene_id), "no entry for image " + std::to_string(im_id));
      }
      FrameTask f;
      f.scene_id = scene_id;
      f.im_id = im_id;
      f.camera = c->second.camera;
      f.camera.width = size_source.width;
      f.camera.height = size_source.height;
      f.depth_path = depth_path(dataset, o.split, scene_id, im_id);
      f.targets = image_targets;
      if (f.depth_path.empty()) {
        list.without_depth.push_back(dataset.image_path(o.split, scene_id, "depth", im_id));
      } else {
        list.frames.push_back(std::move(f));
      }
    }
  }
  if (list.frames.empty() && !list.without_depth.empty()) {
    throw IoError(list.without_depth.front(), "no depth image (.png, .tif) for any of the " +
                                                  std::to_string(list.without_depth.size()) + " selected image(s)");
  }
  if (list.frames.empty()) {
    throw InvalidArgument(dataset.root + ": no frames to run on in split '" + o.split + "'" +
                          (o.scenes.empty() ? "" : " with --scenes " + o.scenes) +
                          (o.images.empty() ? "" : " and --images " + o.images) +
                          (targets ? " among the targets" : ""));
  }
  return list;
}

// Bounding-box volume of each model (models_info.json), to match located boxes to target objects.
std::map<int, double> model_volumes(const io::BopDataset& dataset) {
  std::map<int, double> volumes;
  for (bool eval : {false, true}) {
    if (!fs::is_regular_file(dataset.models_info_path(eval))) continue;
    for (const auto& [obj_id, info] : io::read_models_info(dataset.models_info_path(eval)))
      volumes[obj_id] = info.size.prod();
    break;
  }
  return volumes;
}

io::BopResult result_row(const FrameTask& f, int obj_id, const LocatedObject& o, double score, double seconds) {
  io::BopResult row;
  row.scene_id = f.scene_id;
  row.im_id = f.im_id;
  row.obj_id = obj_id;
  row.score = score;
  row.R = o.T_cam_obj.linear();
  const Eigen::Vector3d t = o.T_cam_obj.translation();
  row.t_mm = Eigen::Vector3d(io::millimetres_from_metres(t.x()), io::millimetres_from_metres(t.y()),
                             io::millimetres_from_metres(t.z()));
  row.time_s = seconds;
  return row;
}

// The rows of one frame. Scores: each object's share of the frame's located points.
// --obj-id K: the largest objects (by points) as obj K, as many as the targets ask for K in this
// image (one without a targets file). Otherwise the target instances, largest model first (by
// bounding-box volume in models_info.json; the targets' order without it), get the located boxes
// largest first (by length x width x height), one each.
std::vector<io::BopResult> frame_rows(const FrameTask& f, const LocateResult& r, const EstimateOptions& o, bool have_targets,
                                      const std::map<int, double>& volumes) {
  std::vector<io::BopResult> rows;
  if (!r.ok() || r.objects.empty()) return rows;
  double all_points = 0;
  for (const LocatedObject& obj : r.objects) all_points += static_cast<double>(obj.points);
  const double seconds = r.timings.total_ms / 1000.0;
  const auto score = [&](const LocatedObject& obj) { return static_cast<double>(obj.points) / all_points; };

  if (o.obj_id > 0) {
    std::size_t wanted = have_targets ? 0 : 1;
    for (const auto& [obj_id, count] : f.targets)
      if (obj_id == o.obj_id) wanted += static_cast<std::size_t>(count);
    for (std::size_t k = 0; k < std::min(wanted, r.objects.size()); ++k)
      rows.push_back(result_row(f, o.obj_id, r.objects[k], score(r.objects[k]), seconds));
    return rows;
  }
  std::vector<int> slots;  // one obj_id per target instance
  for (const auto& [obj_id, count] : f.targets) slots.insert(slots.end(), static_cast<std::size_t>(count), obj_id);
  const auto volume_of = [&](int obj_id) {
    const auto v = volumes.find(obj_id);
    return v == volumes.end() ? 0.0 : v->second;
  };
  std::stable_sort(slots.begin(), slots.end(), [&](int a, int b) { return volume_of(a) > volume_of(b); });
  std::vector<std::size_t> order(r.objects.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const auto box_volume = [&](std::size_t k) {
    const LocatedObject& obj = r.objects[k];
    return static_cast<double>(obj.length) * obj.width * obj.height;
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return box_volume(a) > box_volume(b); });
  for (std::size_t k = 0; k < std::min(slots.size(), order.size()); ++k) {
    const LocatedObject& obj = r.objects[order[k]];
    rows.push_back(result_row(f, slots[k], obj, score(obj), seconds));
  }
  return rows;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

void run_estimate(const EstimateOptions& o) {
  if (o.method != "locate") {
    throw InvalidArgument("--method '" + o.method + "': unknown method; the methods are: locate (objects on a plane)");
  }
  const io::BopDataset dataset(o.dataset);
  const std::string targets_path = o.targets.empty() ? dataset.targets_path() : o.targets;
  std::optional<std::vector<io::Target>> targets;
  if (fs::is_regular_file(targets_path)) {
    targets = io::read_targets(targets_path);
  } else if (!o.targets.empty()) {
    throw IoError(o.targets, "no such targets file");
  } else if (o.obj_id <= 0) {
    throw InvalidArgument("estimate: " + targets_path +
                          " is missing, so which object each frame shows is unknown: give --obj-id K (the locator "
                          "reports the largest object as obj K)");
  }
  const FrameList list = list_frames(dataset, o, targets);
  const std::vector<FrameTask>& frames = list.frames;
  if (!list.without_depth.empty()) {
    std::fprintf(stderr, "pose6d estimate: warning: %zu selected image(s) have no depth image and are skipped (first: %s)\n",
                 list.without_depth.size(), list.without_depth.front().c_str());
  }
  const std::map<int, double> volumes = model_volumes(dataset);
  PlaneLocator locator(locator_params(o.locator));

  const ProgressBar progress("estimate", static_cast<int>(frames.size()), "frames", !o.quiet);
  std::vector<io::BopResult> rows;
  std::vector<double> locate_ms, read_ms;
  std::map<std::string, int> reasons;
  std::set<int> scenes;
  int with_object = 0;
  for (std::size_t n = 0; n < frames.size(); ++n) {
    const FrameTask& f = frames[n];
    scenes.insert(f.scene_id);
    const auto start = std::chrono::steady_clock::now();
    const DepthImage depth = io::read_depth(f.depth_path);
    read_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    CameraIntrinsics camera = f.camera;
    if (camera.width == 0 || camera.height == 0) camera.width = depth.width, camera.height = depth.height;
    const LocateResult r = locator.locate(depth, camera);
    locate_ms.push_back(r.timings.total_ms);
    if (r.ok() && !r.objects.empty()) {
      ++with_object;
    } else {
      ++reasons[segment::to_string(r.reason)];
    }
    const auto frame = frame_rows(f, r, o, targets.has_value(), volumes);
    rows.insert(rows.end(), frame.begin(), frame.end());
    progress.update(static_cast<int>(n + 1));
  }
  io::write_results_csv(o.out, rows);

  std::printf("pose6d estimate: method %s on %s (split '%s'): %zu frame(s) of %zu scene(s), %d with an object", o.method.c_str(),
              dataset.root.c_str(), o.split.c_str(), frames.size(), scenes.size(), with_object);
  for (const auto& [reason, count] : reasons) std::printf(", %d %s", count, reason.c_str());
  if (!list.without_depth.empty()) std::printf("; %zu image(s) without depth skipped", list.without_depth.size());
  std::printf("\n  wrote %zu result row(s) to %s (objects as %s)\n", rows.size(), o.out.c_str(),
              o.obj_id > 0 ? ("obj " + std::to_string(o.obj_id)).c_str() : "the targets' objects, largest first");
  std::printf("  median per frame: locate %.2f ms, reading the depth %.2f ms; total %.2f s\n", median(locate_ms),
              median(read_ms), progress.seconds());
}

}  // namespace

void add_estimate_command(CLI::App& app) {
  auto o = std::make_shared<EstimateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "estimate",
      "Run a pose method over the frames of a BOP dataset and write a BOP results CSV\n"
      "(scene_id,im_id,obj_id,score,R,t,time; R row-major, t in mm, time = the frame's locate in seconds)\n"
      "that 'pose6d eval' and the BOP toolkit score.\n"
      "Method 'locate': the plane locator on each depth frame. It does not know object identities: with\n"
      "--obj-id K its largest objects are reported as obj K, as many as the targets file asks for K in that\n"
      "image (one without a targets file); without --obj-id each image's target instances, the largest model\n"
      "first (models_info bounding-box volume), take the located boxes largest first (length x width x height).\n"
      "score = the object's share of the frame's located points.\n"
      "Poses are written as the locator gives them, in its box frame (origin at the box centre, z = plane\n"
      "normal, x along the footprint's longer side), not in the model's frame: right, up to the box's\n"
      "symmetries, for a box-shaped model whose origin is its bounding-box centre (pose6d synth's primitives\n"
      "and BOP models have it there) standing upright with its x along its longer side. A model lying on its\n"
      "side, one whose x is its shorter side (a quarter turn off), or a combined primitive that the locator\n"
      "splits into parts (the largest part's centre is not the model's) gets a rotation or offset error.\n"
      "Example: pose6d estimate --dataset synth_ds --method locate --out synth_ds_locate.csv\n"
      "Example: pose6d estimate --dataset ../shared/data/lmo --method locate --obj-id 1 --scenes 2 --images 3 --out r.csv");
  cmd->add_option("--dataset", o->dataset, "BOP dataset folder (camera.json, <split>/<scene>/scene_camera.json, depth/)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--method", o->method, "the pose method: locate (objects standing on a plane)")->capture_default_str();
  cmd->add_option("--out", o->out, "the results CSV to write")->required();
  cmd->add_option("--obj-id", o->obj_id, "report the located objects as this object id (default: the targets' ids)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--scenes", o->scenes, "comma-separated scene ids (default: every scene of the split)");
  cmd->add_option("--images", o->images, "comma-separated image ids (default: every target image, or every image)");
  cmd->add_option("--split", o->split, "the dataset's split folder")->capture_default_str();
  cmd->add_option("--targets", o->targets,
                  "targets file: which images and objects (default: <dataset>/test_targets_bop19.json when present)");
  add_locator_options(cmd, o->locator);
  cmd->add_flag("-q,--quiet", o->quiet, "no progress bar on stderr");
  cmd->callback([o] { run_estimate(*o); });
}

}  // namespace pose6d::cli
