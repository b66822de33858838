// pose6d cloud: a depth frame (+ colour) to a point cloud file in metres.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/geometry/voxel_grid.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/cloud_io.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/pcd.hpp"
#include "pose6d/io/ply.hpp"

namespace pose6d::cli {

using geometry::DeprojectParams;
using geometry::depth_to_cloud;
using geometry::voxel_downsample;

namespace {

struct CloudOptions {
  std::string depth;
  std::string camera;
  int im_id = -1;  // -1 = the camera file is not a whole scene_camera.json
  std::string rgb;
  std::string out;
  double depth_scale = 0.0;  // 0 = from the camera file
  double min_depth = 0.0;
  double max_depth = 0.0;    // 0 = no limit
  double voxel = 0.0;        // 0 = no downsampling
  bool dense = false;
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void run_cloud(const CloudOptions& o) {
  if (!ends_with(o.out, ".ply") && !ends_with(o.out, ".pcd")) {
    throw InvalidArgument("--out " + o.out + ": the cloud file must end in .ply or .pcd");
  }
  CameraIntrinsics camera = o.camera == "d435" ? CameraIntrinsics::realsense_d435()
                            : io::read_camera(o.camera, o.im_id >= 0 ? std::optional<int>(o.im_id) : std::nullopt);
  if (o.depth_scale > 0) camera.depth_scale = o.depth_scale;
  const DepthImage depth = io::read_depth(o.depth);
  if ((camera.width > 0 && camera.width != depth.width) || (camera.height > 0 && camera.height != depth.height)) {
    throw InvalidArgument(o.depth + ": depth image is " + std::to_string(depth.width) + "x" +
                          std::to_string(depth.height) + " but camera " + o.camera + " is " +
                          std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
  DeprojectParams params;
  params.min_depth_m = o.min_depth;
  if (o.max_depth > 0) params.max_depth_m = o.max_depth;

  const Stopwatch watch;
  PointCloud cloud;
  if (o.rgb.empty()) {
    cloud = depth_to_cloud(depth, camera, params);
  } else {
    const ColorImage rgb = io::read_color(o.rgb);
    if (rgb.width != depth.width || rgb.height != depth.height) {
      throw InvalidArgument(o.rgb + ": colour image is " + std::to_string(rgb.width) + "x" + std::to_string(rgb.height) +
                            " but depth " + o.depth + " is " + std::to_string(depth.width) + "x" +
                            std::to_string(depth.height));
    }
    cloud = depth_to_cloud(depth, rgb, camera, params);
  }
  if (o.voxel > 0) cloud = voxel_downsample(cloud, o.voxel);
  const double ms = watch.ms();

  const std::size_t valid = cloud.count_valid();
  if (ends_with(o.out, ".pcd") && o.dense) {
    // Keep only valid points: an unorganised cloud.
    PointCloud dense;
    dense.rgba.reserve(cloud.has_color() ? valid : 0);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (!cloud.valid(i)) continue;
      dense.x.push_back(cloud.x[i]);
      dense.y.push_back(cloud.y[i]);
      dense.z.push_back(cloud.z[i]);
      if (cloud.has_color()) dense.rgba.push_back(cloud.rgba[i]);
    }
    dense.width = static_cast<std::uint32_t>(dense.size());
    cloud = std::move(dense);
  }
  io::write_point_cloud(o.out, cloud);
  std::printf("%s: %zu valid points of %ux%u pixels (%s), %.2f ms; wrote %s\n", o.depth.c_str(), valid, depth.width,
              depth.height, cloud.has_color() ? "with colour" : "no colour", ms, o.out.c_str());
}

}  // namespace

void add_cloud_command(CLI::App& app) {
  auto o = std::make_shared<CloudOptions>();
  CLI::App* cmd = app.add_subcommand(
      "cloud",
      "Depth frame (+ colour) to a point cloud in metres (PLY or PCD).\n"
      "Example: pose6d cloud --depth ../shared/data/lmo/test/000002/depth/000003.png \\\n"
      "           --camera ../shared/data/lmo/camera.json --out scene.ply");
  cmd->add_option("--depth", o->depth, "16-bit depth image (PNG or TIFF); 0 = no measurement")->required()->check(CLI::ExistingFile);
  cmd->add_option("--camera", o->camera,
                  "intrinsics: a BOP camera.json, one scene_camera.json entry ({\"cam_K\":[...]}), or 'd435' for the\n"
                  "built-in RealSense D435 640x480 defaults (fx = fy = 617.3, cx = 323.0, cy = 237.1)")
      ->required();
  cmd->add_option("--im-id", o->im_id, "with a whole BOP scene_camera.json as --camera: the image id whose entry to use")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--rgb", o->rgb, "colour image registered to the depth frame (PNG/JPEG/TIFF); adds rgb to the cloud")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output cloud: .ply (valid points only) or .pcd (organised, NaN for invalid pixels)")
      ->required();
  cmd->add_option("--depth-scale", o->depth_scale,
                  "millimetres per depth unit, overriding the camera file (BOP/RealSense 1.0, TUM 0.2)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--min-depth", o->min_depth, "metres; nearer measurements are dropped (default 0)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-depth", o->max_depth, "metres; farther measurements are dropped (default: no limit)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--voxel", o->voxel, "metres; voxel-grid downsampling to one centroid per voxel (default: off)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--dense", o->dense, "for .pcd: write only valid points (unorganised) instead of the full grid");
  cmd->callback([o] { run_cloud(*o); });
}

}  // namespace pose6d::cli
