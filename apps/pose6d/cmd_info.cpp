// pose6d info: what a file or a BOP dataset holds.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "commands.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/geometry/cloud_stats.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/cloud_io.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/json_file.hpp"
#include "pose6d/io/ply.hpp"

namespace pose6d::cli {

using geometry::CloudStats;
using geometry::cloud_stats;
using geometry::DepthStats;
using geometry::depth_stats;

namespace {

namespace fs = std::filesystem;

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

void print_cloud(const std::string& path, const PointCloud& cloud) {
  const CloudStats s = cloud_stats(cloud);
  std::printf("%s: point cloud, %zu points (%zu valid), %s\n", path.c_str(), s.points, s.valid,
              cloud.is_organised() ? ("organised " + std::to_string(cloud.width) + "x" + std::to_string(cloud.height)).c_str()
                                   : "unorganised");
  std::string fields = "x y z";
  if (cloud.has_color()) fields += " rgb";
  if (cloud.has_normals()) fields += " normal";
  if (cloud.has_labels()) fields += " label";
  std::printf("  fields: %s\n", fields.c_str());
  if (s.valid > 0) {
    std::printf("  x [%.4f, %.4f]  y [%.4f, %.4f]  z [%.4f, %.4f]  (file units; metres for pose6d)\n", s.min.x(),
                s.max.x(), s.min.y(), s.max.y(), s.min.z(), s.max.z());
  }
  if (cloud.has_labels()) {
    std::map<std::uint32_t, std::size_t> counts;
    for (std::uint32_t l : cloud.label) ++counts[l];
    std::printf("  labels (%zu distinct):", counts.size());
    int shown = 0;
    for (const auto& [label, n] : counts) {
      if (shown++ == 12) {
        std::printf(" ...");
        break;
      }
      std::printf(" %u:%zu", label, n);
    }
    std::printf("\n");
  }
}

void print_mesh(const std::string& path, const TriangleMesh& mesh) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = -lo;
  for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  std::printf("%s: mesh, %zu vertices, %zu triangles%s%s\n", path.c_str(), mesh.vertices.size(), mesh.faces.size(),
              mesh.has_normals() ? ", normals" : "", mesh.has_colors() ? ", colours" : "");
  if (!mesh.vertices.empty()) {
    std::printf("  bounding box size %.4f x %.4f x %.4f (file units), min (%.4f, %.4f, %.4f)\n", hi.x() - lo.x(),
                hi.y() - lo.y(), hi.z() - lo.z(), lo.x(), lo.y(), lo.z());
  }
}

void print_image(const std::string& path) {
  try {
    const DepthImage d = io::read_depth(path);
    const DepthStats s = depth_stats(d);
    std::printf("%s: 16-bit depth image %dx%d, %zu valid pixels (%.1f %%)\n", path.c_str(), d.width, d.height, s.valid,
                100.0 * static_cast<double>(s.valid) / static_cast<double>(s.pixels));
    if (s.valid > 0) {
      std::printf("  raw values min %u, median %u, max %u (x depth_scale = mm; BOP depth_scale is usually 1)\n", s.min,
                  s.median, s.max);
    }
  } catch (const FormatError&) {
    const ColorImage c = io::read_color(path);  // not 16-bit single-channel: try as colour
    std::printf("%s: colour image %dx%d, 3 channels\n", path.c_str(), c.width, c.height);
  }
}

void print_json(const std::string& path) {
  const nlohmann::json j = io::read_json_file(path);
  const std::string name = fs::path(path).filename().string();
  if (j.is_object() && (j.contains("fx") || j.contains("cam_K"))) {
    const CameraIntrinsics c = io::read_camera_json(path);
    std::printf("%s: camera intrinsics fx %.4f fy %.4f cx %.4f cy %.4f, %dx%d, depth_scale %.4g mm/unit\n", path.c_str(),
                c.fx, c.fy, c.cx, c.cy, c.width, c.height, c.depth_scale);
  } else if (name.rfind("scene_gt_info", 0) == 0) {
    const auto info = io::read_scene_gt_info(path);
    std::size_t n = 0, low = 0;
    for (const auto& [im, entries] : info)
      for (const auto& e : entries) n++, low += e.visib_fract < 0.1;
    std::printf("%s: BOP scene_gt_info, %zu images, %zu instances (%zu with visib_fract < 0.1)\n", path.c_str(),
                info.size(), n, low);
  } else if (name.rfind("scene_gt", 0) == 0) {
    const auto gt = io::read_scene_gt(path);
    std::map<int, std::size_t> per_object;
    std::size_t n = 0;
    for (const auto& [im, poses] : gt)
      for (const auto& p : poses) n++, per_object[p.obj_id]++;
    std::printf("%s: BOP scene_gt, %zu images, %zu instances of %zu objects\n", path.c_str(), gt.size(), n,
                per_object.size());
    for (const auto& [obj, count] : per_object) std::printf("  obj %d: %zu instances\n", obj, count);
  } else if (name.rfind("scene_camera", 0) == 0) {
    const auto cams = io::read_scene_camera(path);
    std::size_t with_pose = 0;
    for (const auto& [im, c] : cams) with_pose += c.T_cam_world.has_value();
    std::printf("%s: BOP scene_camera, %zu images (%zu with camera pose)\n", path.c_str(), cams.size(), with_pose);
  } else if (name.rfind("models_info", 0) == 0) {
    const auto models = io::read_models_info(path);
    std::printf("%s: BOP models_info, %zu objects\n", path.c_str(), models.size());
    for (const auto& [id, m] : models) {
      std::printf("  obj %d: diameter %.1f mm, size %.1f x %.1f x %.1f mm, %zu discrete / %zu continuous symmetries\n", id,
                  m.diameter * 1e3, m.size.x() * 1e3, m.size.y() * 1e3, m.size.z() * 1e3, m.symmetries_discrete.size(),
                  m.symmetries_continuous.size());
    }
  } else if (j.is_array() && !j.empty() && j[0].is_object() && j[0].contains("inst_count")) {
    const auto targets = io::read_targets(path);
    std::size_t instances = 0;
    std::set<std::pair<int, int>> images;
    for (const auto& t : targets) instances += t.inst_count, images.insert({t.scene_id, t.im_id});
    std::printf("%s: BOP test targets, %zu entries, %zu instances in %zu images\n", path.c_str(), targets.size(),
                instances, images.size());
  } else {
    std::printf("%s: JSON %s with %zu entries (not a file pose6d recognises)\n", path.c_str(),
                j.is_array() ? "array" : "object", j.size());
  }
}

void print_results(const std::string& path) {
  const auto rows = io::read_results_csv(path);
  std::set<std::pair<int, int>> images;
  std::set<int> objects;
  double lo = 1e300, hi = -1e300;
  for (const auto& r : rows) {
    images.insert({r.scene_id, r.im_id});
    objects.insert(r.obj_id);
    lo = std::min(lo, r.score);
    hi = std::max(hi, r.score);
  }
  std::printf("%s: BOP results, %zu estimates in %zu images, %zu objects", path.c_str(), rows.size(), images.size(),
              objects.size());
  if (!rows.empty()) std::printf(", scores [%.4g, %.4g]", lo, hi);
  std::printf("\n");
}

void print_dataset(const std::string& path) {
  const io::BopDataset ds(path);
  std::printf("%s: BOP dataset\n", path.c_str());
  if (fs::is_regular_file(ds.camera_path())) {
    const CameraIntrinsics c = io::read_camera_json(ds.camera_path());
    std::printf("  camera: fx %.4f fy %.4f cx %.4f cy %.4f, %dx%d\n", c.fx, c.fy, c.cx, c.cy, c.width, c.height);
  }
  for (bool eval : {false, true}) {
    const auto ids = ds.model_ids(eval);
    if (ids.empty()) continue;
    std::printf("  %s: %zu objects:", eval ? "models_eval" : "models", ids.size());
    for (int id : ids) std::printf(" %d", id);
    std::printf("\n");
  }
  for (const std::string& split : ds.splits()) {
    const auto scenes = ds.scene_ids(split);
    std::printf("  split %s: %zu scene(s)\n", split.c_str(), scenes.size());
    for (int scene : scenes) {
      const std::string gt_path = ds.scene_dir(split, scene) + "/scene_gt.json";
      std::size_t images = 0, instances = 0;
      if (fs::is_regular_file(gt_path)) {
        const auto gt = io::read_scene_gt(gt_path);
        images = gt.size();
        for (const auto& [im, poses] : gt) instances += poses.size();
      }
      std::size_t depth_files = 0;
      const fs::path depth_dir = fs::path(ds.scene_dir(split, scene)) / "depth";
      if (fs::is_directory(depth_dir))
        for ([[maybe_unused]] const auto& e : fs::directory_iterator(depth_dir)) ++depth_files;
      std::printf("    scene %d: %zu annotated images, %zu instances, %zu depth images\n", scene, images, instances,
                  depth_files);
    }
  }
}

void run_info(const std::string& path) {
  if (!fs::exists(path)) throw IoError(path, "no such file or folder");
  if (fs::is_directory(path)) return print_dataset(path);
  const std::string ext = lower_extension(path);
  if (ext == ".pcd") return print_cloud(path, io::read_point_cloud(path));
  if (ext == ".ply") {
    const TriangleMesh mesh = io::read_ply_mesh(path);
    if (!mesh.faces.empty()) return print_mesh(path, mesh);
    return print_cloud(path, io::read_ply_cloud(path));
  }
  if (ext == ".obj") return print_mesh(path, io::read_mesh(path));
  if (ext == ".png" || ext == ".tif" || ext == ".tiff" || ext == ".jpg" || ext == ".jpeg") return print_image(path);
  if (ext == ".json") return print_json(path);
  if (ext == ".csv") return print_results(path);
  throw InvalidArgument(path + ": unknown file type '" + ext +
                        "' (pose6d reads .pcd .ply .obj .png .tif .jpg .json .csv and BOP dataset folders)");
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "info",
      "What a file or a BOP dataset holds: clouds and meshes (.pcd .ply .obj: size, organisation, valid points,\n"
      "fields, value ranges, labels), images (.png .tif .jpg: size, bit depth, valid depth and its range),\n"
      "BOP files (camera, scene_camera, scene_gt, scene_gt_info, models_info, test targets, results .csv)\n"
      "and BOP dataset folders (camera, objects, splits, scenes, images).\n"
      "Example: pose6d info ../shared/data/mosd/test/test0.pcd");
  cmd->add_option("PATH", *path, "a file or a BOP dataset folder")->required();
  cmd->callback([path] { run_info(*path); });
}

}  // namespace pose6d::cli
