// pose6d locate: objects standing on a plane, from one depth frame or cloud (the fast path), or
// from every depth frame of a folder with the moving-average pose filter ([Deep3DPose]).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "progress.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/cloud_io.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/overlay.hpp"
#include "pose6d/io/pose_json.hpp"
#include "pose6d/refine/pose_filter.hpp"

namespace fs = std::filesystem;

namespace pose6d::cli {

using geometry::depth_to_cloud;

std::vector<double> parse_numbers(const std::string& text, std::size_t n, const char* option) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      values.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InvalidArgument(std::string(option) + ": '" + item + "' is not a number");
    }
  }
  if (n > 0 && values.size() != n) {
    throw InvalidArgument(std::string(option) + ": expected " + std::to_string(n) + " comma-separated numbers, got '" +
                          text + "'");
  }
  if (values.empty()) throw InvalidArgument(std::string(option) + ": expected comma-separated numbers, got '" + text + "'");
  return values;
}

void add_locator_options(CLI::App* cmd, LocatorOptions& o) {
  cmd->add_option("--preset", o.preset,
                  "speed/accuracy trade-off (docs/benchmarks.md): fast (every 4th pixel, small RANSAC), standard,\n"
                  "accurate (every pixel, more hypotheses, refit on all inliers)")
      ->check(CLI::IsMember({"fast", "standard", "accurate"}))
      ->capture_default_str();
  cmd->add_option("--size", o.size, "approximate length,width of the object in metres: use [PlaneIso]'s yaw sweep");
  cmd->add_option("--plane-threshold", o.plane_threshold, "RANSAC inlier distance and plane band, metres [preset: 0.01]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--iterations", o.iterations, "RANSAC hypotheses at most; adaptive stopping may use fewer [preset: 1000, fast 200]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--eps", o.eps, "DBSCAN neighbourhood radius, metres [preset: 0.02]")->check(CLI::PositiveNumber);
  cmd->add_option("--min-points", o.min_points, "smallest cluster reported as an object, full-resolution points [preset: 50]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--decimation", o.decimation,
                  "segment every N-th pixel of each row and column; poses use every pixel [preset: 2, fast 4, accurate 1]")
      ->check(CLI::Range(1, 16));
  cmd->add_option("--threads", o.threads, "threads for the segment stages (the answer is the same for any count)")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  cmd->add_option("--seed", o.seed, "RANSAC seed (same seed and input, same answer)")->capture_default_str();
}

LocateParams locator_params(const LocatorOptions& o) {
  LocateParams params = o.preset == "fast"       ? LocateParams::fast()
                        : o.preset == "accurate" ? LocateParams::accurate()
                                                 : LocateParams::standard();
  if (o.plane_threshold) {
    params.plane.distance_threshold_m = *o.plane_threshold;
    params.removal.distance_m = *o.plane_threshold;
  }
  if (o.iterations) params.plane.max_iterations = *o.iterations;
  if (o.eps) params.cluster.eps_m = *o.eps;
  if (o.min_points) params.min_object_points = static_cast<std::size_t>(*o.min_points);
  if (o.decimation) params.decimation = *o.decimation;
  params.threads = o.threads;
  params.plane.seed = o.seed;
  if (!o.size.empty()) {
    const auto s = parse_numbers(o.size, 2, "--size");
    params.size_m = Eigen::Vector2f(static_cast<float>(s[0]), static_cast<float>(s[1]));
  }
  return params;
}

namespace {

struct LocateOptions {
  std::string depth, cloud, camera = "d435", world_from_camera, roi, mask, labels, rgb, overlay, views;
  LocatorOptions locator;
  int im_id = -1;
  int filter_window = 15;
  bool json = false, quiet = false;
};

nlohmann::json matrix_json(const Eigen::Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T.matrix()(r, 0), T.matrix()(r, 1), T.matrix()(r, 2), T.matrix()(r, 3)});
  return rows;
}

std::string describe_pose(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d t = T.translation();
  const EulerXYZ e = euler_xyz_from_rotation(T.linear());
  char text[160];
  std::snprintf(text, sizeof text, "t = (%+.4f, %+.4f, %+.4f) m, Euler XYZ = (%+.2f, %+.2f, %+.2f) deg", t.x(), t.y(),
                t.z(), e.phi * 180 / M_PI, e.theta * 180 / M_PI, e.psi * 180 / M_PI);
  return text;
}

void print_human(const LocateResult& r) {
  std::printf("plane: n = (%+.4f, %+.4f, %+.4f), d = %.4f m, %zu points\n", r.plane.normal.x(), r.plane.normal.y(),
              r.plane.normal.z(), r.plane.d, r.plane_indices.size());
  for (std::size_t k = 0; k < r.objects.size(); ++k) {
    const LocatedObject& o = r.objects[k];
    std::printf("object %zu: %zu points, %.1f x %.1f x %.1f mm\n", k + 1, o.points, o.length * 1e3, o.width * 1e3,
                o.height * 1e3);
    std::printf("  camera: %s\n", describe_pose(o.T_cam_obj).c_str());
    if (o.T_world_obj) std::printf("  world:  %s\n", describe_pose(*o.T_world_obj).c_str());
  }
  const LocateTimings& t = r.timings;
  std::printf("timings (ms): deproject %.2f, plane %.2f, removal %.2f, cluster %.2f, pose %.2f, total %.2f\n",
              t.deproject_ms, t.plane_ms, t.removal_ms, t.cluster_ms, t.pose_ms, t.total_ms);
}

nlohmann::json to_json(const LocateResult& r) {
  nlohmann::json objects = nlohmann::json::array();
  for (const LocatedObject& o : r.objects) {
    nlohmann::json j = {{"points", o.points},
                        {"length_m", o.length},
                        {"width_m", o.width},
                        {"height_m", o.height},
                        {"T_cam_obj", matrix_json(o.T_cam_obj)}};
    if (o.T_world_obj) j["T_world_obj"] = matrix_json(*o.T_world_obj);
    objects.push_back(j);
  }
  const LocateTimings& t = r.timings;
  return {{"status", r.ok() ? "ok" : segment::to_string(r.reason)},
          {"message", r.message},
          {"plane", {{"normal", {r.plane.normal.x(), r.plane.normal.y(), r.plane.normal.z()}}, {"d_m", r.plane.d},
                     {"points", r.plane_indices.size()}}},
          {"objects", objects},
          {"timings_ms", {{"deproject", t.deproject_ms}, {"plane", t.plane_ms}, {"removal", t.removal_ms},
                          {"cluster", t.cluster_ms}, {"pose", t.pose_ms}, {"total", t.total_ms}}}};
}

// 0 = nothing, 1 = plane, k + 1 = object k in the reported order (the --labels image).
std::vector<std::uint16_t> point_labels(const LocateResult& r, std::size_t points) {
  std::vector<std::uint16_t> labels(points, 0);
  for (std::uint32_t i : r.plane_indices) labels[i] = 1;
  for (std::size_t k = 0; k < r.objects.size(); ++k)
    for (std::uint32_t i : r.objects[k].indices) labels[i] = static_cast<std::uint16_t>(std::min<std::size_t>(k + 2, 65535));
  return labels;
}

std::vector<io::OverlayBox> boxes_of(const LocateResult& r) {
  std::vector<io::OverlayBox> boxes;
  for (const LocatedObject& o : r.objects) boxes.push_back({o.T_cam_obj, Eigen::Vector3d(o.length, o.width, o.height)});
  return boxes;
}

// One frame's input, as read from files.
struct Frame {
  std::string name;           // the input file
  DepthImage depth;           // depth input
  PointCloud cloud;           // --cloud input
  std::optional<ColorImage> rgb;
  bool is_depth() const { return !depth.empty(); }
  int width() const { return is_depth() ? depth.width : static_cast<int>(cloud.width); }
  int height() const { return is_depth() ? depth.height : static_cast<int>(cloud.height); }
};

// Where one frame's pictures and labels go (empty: not written).
struct FrameOutputs {
  std::string labels, overlay, views_prefix;
};

void require_organised(const Frame& f, const char* option) {
  if (f.height() <= 1) {
    throw InvalidArgument(std::string(option) + " needs an organised input (a depth frame or an organised PCD); " + f.name +
                          " is an unorganised cloud of " + std::to_string(f.cloud.size()) + " points");
  }
}

// --overlay: the boxes and axes on the colour image, or on the depth in grey.
void write_overlay(const std::string& path, const Frame& f, const CameraIntrinsics& camera, const LocateResult& r) {
  require_organised(f, "--overlay");
  ColorImage image;
  if (f.rgb) {
    image = *f.rgb;
  } else if (f.is_depth()) {
    image = io::depth_to_grey(f.depth);
  } else {  // an organised cloud: its z as millimetres
    DepthImage z(f.width(), f.height(), 1, 0);
    for (std::size_t i = 0; i < f.cloud.size(); ++i) {
      if (f.cloud.valid(i) && f.cloud.z[i] > 0) z.data[i] = static_cast<std::uint16_t>(std::min(f.cloud.z[i] * 1e3f, 65535.0f));
    }
    image = io::depth_to_grey(z);
  }
  CameraIntrinsics cam = camera;
  if (cam.width == 0 || cam.height == 0) cam.width = image.width, cam.height = image.height;
  if (cam.width != image.width || cam.height != image.height) {
    throw InvalidArgument("--overlay: " + f.name + " is " + std::to_string(image.width) + "x" +
                          std::to_string(image.height) + " but the camera is " + std::to_string(cam.width) + "x" +
                          std::to_string(cam.height) + " (give the camera with --camera)");
  }
  io::draw_boxes(image, cam, boxes_of(r));
  io::write_color(path, image);
}

// --views: PREFIX_side.png and PREFIX_top.png, in the frame of the found plane.
void write_views(const std::string& prefix, const PointCloud& cloud, const LocateResult& r) {
  io::CloudViewParams params;
  if (!r.plane_indices.empty()) {
    params.T_view_cam = io::view_frame_from_plane(r.plane.normal.cast<double>(), r.plane.d);
  } else {  // no plane: level with the camera, z = up = -y_cam
    params.T_view_cam.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  }
  const std::vector<std::uint16_t> labels = point_labels(r, cloud.size());
  const auto boxes = boxes_of(r);
  io::write_color(prefix + "_side.png", io::render_cloud_view(cloud, labels, boxes, io::CloudView::side, params));
  io::write_color(prefix + "_top.png", io::render_cloud_view(cloud, labels, boxes, io::CloudView::top, params));
}

void write_outputs(const FrameOutputs& out, const Frame& f, const CameraIntrinsics& camera, const LocateParams& params,
                   const LocateResult& r) {
  if (!out.labels.empty()) {
    require_organised(f, "--labels");
    LabelImage labels(f.width(), f.height(), 1, 0);
    labels.data = point_labels(r, labels.data.size());
    io::write_png16(out.labels, labels);
  }
  if (!out.overlay.empty()) write_overlay(out.overlay, f, camera, r);
  if (!out.views_prefix.empty()) {
    if (f.is_depth()) {
      write_views(out.views_prefix, depth_to_cloud(f.depth, camera, params.depth), r);
    } else {
      write_views(out.views_prefix, f.cloud, r);
    }
  }
}

CameraIntrinsics read_camera_option(const LocateOptions& o) {
  return o.camera == "d435" ? CameraIntrinsics::realsense_d435()
                            : io::read_camera(o.camera, o.im_id >= 0 ? std::optional<int>(o.im_id) : std::nullopt);
}

std::optional<ColorImage> read_rgb(const std::string& path, const Frame& f) {
  if (path.empty()) return std::nullopt;
  ColorImage rgb = io::read_color(path);
  if (rgb.width != f.width() || rgb.height != f.height()) {
    throw InvalidArgument("--rgb " + path + ": the colour image is " + std::to_string(rgb.width) + "x" +
                          std::to_string(rgb.height) + " but " + f.name + " is " + std::to_string(f.width()) + "x" +
                          std::to_string(f.height()));
  }
  return rgb;
}

struct Region {
  SearchRegion region;
  DepthImage mask;
};

void read_region(const LocateOptions& o, Region& r) {
  if (!o.roi.empty()) {
    const auto v = parse_numbers(o.roi, 4, "--roi");
    r.region.roi = Eigen::Vector4i(static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]), static_cast<int>(v[3]));
  }
  if (!o.mask.empty()) {
    r.mask = io::read_depth(o.mask);  // any 16-bit single-channel image; non-zero = search here
    r.region.mask = &r.mask;
  }
}

void locate_one(const LocateOptions& o) {
  PlaneLocator locator(locator_params(o.locator));
  std::optional<Eigen::Isometry3d> T_world_cam;
  if (!o.world_from_camera.empty()) T_world_cam = io::read_pose_json(o.world_from_camera);
  Region region;
  read_region(o, region);

  Frame f;
  CameraIntrinsics camera = read_camera_option(o);
  LocateResult result;
  if (!o.depth.empty()) {
    f.name = o.depth;
    f.depth = io::read_depth(o.depth);
    f.rgb = read_rgb(o.rgb, f);
    result = locator.locate(f.depth, camera, T_world_cam, region.region);
  } else {
    f.name = o.cloud;
    f.cloud = io::read_point_cloud(o.cloud);
    if (!o.overlay.empty()) require_organised(f, "--overlay");  // before the work
    if (!o.labels.empty()) require_organised(f, "--labels");
    f.rgb = read_rgb(o.rgb, f);
    result = locator.locate(f.cloud, T_world_cam, region.region);
  }
  write_outputs({o.labels, o.overlay, o.views}, f, camera, locator.params(), result);
  if (o.json) {
    std::printf("%s\n", to_json(result).dump(2).c_str());
  } else if (result.ok()) {
    print_human(result);
  } else {
    std::printf("%s: %s\n", segment::to_string(result.reason), result.message.c_str());
  }
}

// The depth images of a folder, sorted by name.
std::vector<fs::path> depth_files(const std::string& dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (entry.is_regular_file() && (ext == ".png" || ext == ".tif" || ext == ".tiff")) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InvalidArgument("--depth " + dir + ": the folder holds no depth images (.png, .tif, .tiff)");
  return files;
}

// The colour image of a depth frame: the same name in the --rgb folder, or the same stem as .png,
// .jpg or .jpeg.
std::string rgb_file(const std::string& rgb_dir, const fs::path& depth) {
  const fs::path same = fs::path(rgb_dir) / depth.filename();
  if (fs::is_regular_file(same)) return same.string();
  for (const char* ext : {".png", ".jpg", ".jpeg"}) {
    const fs::path p = fs::path(rgb_dir) / (depth.stem().string() + ext);
    if (fs::is_regular_file(p)) return p.string();
  }
  throw IoError(same.string(), "no colour image for depth frame " + depth.string() + " in --rgb " + rgb_dir);
}

// A box looks the same turned half a turn about its z axis (the locator reports yaw in [0, pi)):
// of the two equivalent rotations, the one nearer the reference, so that a yaw near 0 / pi does
// not flip between frames and average to a quarter turn.
Eigen::Isometry3d nearer_box_symmetry(const Eigen::Isometry3d& pose, const Eigen::Isometry3d& reference) {
  Eigen::Isometry3d turned = pose;
  turned.linear() = pose.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return rotation_angle_between(turned.linear(), reference.linear()) < rotation_angle_between(pose.linear(), reference.linear())
             ? turned
             : pose;
}

std::string output_in(const std::string& dir, const fs::path& frame, const std::string& suffix) {
  if (dir.empty()) return "";
  return (fs::path(dir) / (frame.stem().string() + suffix)).string();
}

void make_folder(const std::string& dir, const char* option) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw IoError(dir, std::string("cannot create the ") + option + " folder" + (ec ? ": " + ec.message() : ""));
  }
}

void locate_sequence(const LocateOptions& o) {
  const std::vector<fs::path> files = depth_files(o.depth);
  if (!o.rgb.empty() && !fs::is_directory(o.rgb)) {
    throw InvalidArgument("--rgb " + o.rgb + ": with a folder as --depth, --rgb must be a folder of colour images too");
  }
  make_folder(o.labels, "--labels");
  make_folder(o.overlay, "--overlay");
  make_folder(o.views, "--views");
  PlaneLocator locator(locator_params(o.locator));
  std::optional<Eigen::Isometry3d> T_world_cam;
  if (!o.world_from_camera.empty()) T_world_cam = io::read_pose_json(o.world_from_camera);
  Region region;
  read_region(o, region);
  const CameraIntrinsics camera = read_camera_option(o);
  PoseFilterParams filter_params;
  filter_params.window = static_cast<std::size_t>(std::max(o.filter_window, 1));
  MovingAveragePoseFilter filter(filter_params);
  std::optional<Eigen::Isometry3d> filtered;  // the latest filtered pose of the first object

  const ProgressBar progress("locate", static_cast<int>(files.size()), "frames", !o.quiet);
  nlohmann::json frames = nlohmann::json::array();
  std::vector<double> total_ms;
  int with_object = 0;
  for (std::size_t n = 0; n < files.size(); ++n) {
    Frame f;
    f.name = files[n].string();
    f.depth = io::read_depth(f.name);
    if (!o.rgb.empty() && !o.overlay.empty()) f.rgb = read_rgb(rgb_file(o.rgb, files[n]), f);
    const LocateResult r = locator.locate(f.depth, camera, T_world_cam, region.region);
    write_outputs({output_in(o.labels, files[n], ".png"), output_in(o.overlay, files[n], ".png"),
                   output_in(o.views, files[n], "")},
                  f, camera, locator.params(), r);
    total_ms.push_back(r.timings.total_ms);

    // Only frames with an object feed the filter: a frame without a plane neither resets nor moves it.
    std::optional<Eigen::Isometry3d> raw, smoothed;
    progress.clear();  // the frame's line goes where the bar was
    if (r.ok() && !r.objects.empty()) {
      ++with_object;
      raw = r.objects.front().T_cam_obj;
      if (filter_params.window == 1) {
        smoothed = raw;  // no filter: the pose as located (not even re-orthonormalised by the quaternion mean)
      } else {
        smoothed = filtered = filter.add(filtered ? nearer_box_symmetry(*raw, *filtered) : *raw);
      }
    }
    const std::string name = files[n].filename().string();
    if (o.json) {
      nlohmann::json j = to_json(r);
      j["frame"] = f.name;
      const auto pose_json = [&](const std::optional<Eigen::Isometry3d>& T) {
        if (!T) return nlohmann::json(nullptr);
        nlohmann::json p = {{"T_cam_obj", matrix_json(*T)}};
        if (T_world_cam) p["T_world_obj"] = matrix_json(*T_world_cam * *T);
        return p;
      };
      j["raw"] = pose_json(raw);
      j["filtered"] = pose_json(smoothed);
      frames.push_back(std::move(j));
    } else if (raw) {
      std::printf("%s: %zu object(s); first %s; filtered %s; %.2f ms\n", name.c_str(), r.objects.size(),
                  describe_pose(*raw).c_str(), describe_pose(*smoothed).c_str(), r.timings.total_ms);
    } else {
      std::printf("%s: %s: %s; %.2f ms\n", name.c_str(), segment::to_string(r.reason), r.message.c_str(),
                  r.timings.total_ms);
    }
    std::fflush(stdout);
    progress.update(static_cast<int>(n + 1));
  }

  std::vector<double> sorted = total_ms;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t mid = sorted.size() / 2;
  const double median = sorted.size() % 2 == 1 ? sorted[mid] : 0.5 * (sorted[mid - 1] + sorted[mid]);
  char summary[256];
  std::snprintf(summary, sizeof summary,
                "pose6d locate: %zu frames, %d with an object, median %.2f ms per frame (locate), filter window %zu%s",
                files.size(), with_object, median, filter_params.window, filter_params.window == 1 ? " (off)" : "");
  if (o.json) {
    std::printf("%s\n", frames.dump(2).c_str());
    std::fflush(stdout);
    if (!o.quiet) std::fprintf(stderr, "%s\n", summary);  // stdout holds only the JSON
  } else {
    std::printf("%s\n", summary);
  }
}

void run_locate(const LocateOptions& o) {
  if (o.depth.empty() == o.cloud.empty()) throw InvalidArgument("locate: give exactly one of --depth and --cloud");
  if (!o.depth.empty() && fs::is_directory(o.depth)) {
    locate_sequence(o);
  } else {
    locate_one(o);
  }
}

}  // namespace

void add_locate_command(CLI::App& app) {
  auto o = std::make_shared<LocateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "locate",
      "Objects standing on a plane ([PlaneIso]'s fast path): the support plane by RANSAC, what stands on it by\n"
      "DBSCAN, and per object its box: pose in the camera (and world) frame, length, width, height.\n"
      "Object frame: origin at the box centre, z along the plane normal, x along the length.\n"
      "With a folder as --depth, every depth image in it (sorted by name) is located, the first (largest)\n"
      "object's pose goes through the moving-average filter ([Deep3DPose]), and one line per frame and a summary\n"
      "are printed; frames without a plane or object are reported and leave the filter as it was.\n"
      "Example: pose6d locate --depth pose6d_demo/depth.png --camera pose6d_demo/camera.json \\\n"
      "           --world-from-camera pose6d_demo/T_world_cam.json --size 0.2,0.12 --overlay boxes.png --views views\n"
      "Example: pose6d locate --depth synth_ds/test/000000/depth --camera synth_ds/camera.json --filter-window 15");
  cmd->add_option("--depth", o->depth, "16-bit depth image (PNG/TIFF), or a folder of them (a sequence)")
      ->check(CLI::ExistingPath);
  cmd->add_option("--cloud", o->cloud, "a point cloud in the camera frame, metres (.pcd/.ply) instead of --depth")
      ->check(CLI::ExistingFile);
  cmd->add_option("--camera", o->camera, "intrinsics for --depth: camera.json, a scene_camera entry, or 'd435'")
      ->capture_default_str();
  cmd->add_option("--im-id", o->im_id, "with a whole BOP scene_camera.json as --camera: the image id")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--world-from-camera", o->world_from_camera,
                  "T_world_cam as pose JSON ({\"R\":[9],\"t\":[3]} metres): also report T_world_obj")
      ->check(CLI::ExistingFile);
  cmd->add_option("--roi", o->roi, "x,y,w,h in pixels: look for objects only there (the plane uses the whole frame)");
  cmd->add_option("--mask", o->mask, "16-bit PNG, non-zero where to look for objects")->check(CLI::ExistingFile);
  cmd->add_option("--labels", o->labels,
                  "write a 16-bit label PNG: 0 nothing, 1 plane, k+1 object k (a sequence: a folder, one per frame)");
  CLI::Option* overlay =
      cmd->add_option("--overlay", o->overlay,
                      "write a PNG with each object's box (its colour) and axes (x red, y green, z blue) drawn on the\n"
                      "--rgb image, or on the depth in grey; organised inputs only (a sequence: a folder, one per frame)");
  cmd->add_option("--rgb", o->rgb,
                  "colour image registered to the depth, the same size, for --overlay (a sequence: a folder with\n"
                  "the depth images' names, or their stems as .png/.jpg)")
      ->check(CLI::ExistingPath)
      ->needs(overlay);
  cmd->add_option("--views", o->views,
                  "write PREFIX_side.png and PREFIX_top.png: the cloud seen from the side and from above the plane\n"
                  "(plane grey, objects in their colours, the rest dim) with the boxes ([PlaneIso] Figs. 3, 4);\n"
                  "a sequence: a folder, <frame>_side.png and <frame>_top.png");
  add_locator_options(cmd, o->locator);
  cmd->add_option("--filter-window", o->filter_window,
                  "a sequence: frames in the moving average of the first object's pose (0 or 1: no filter)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", o->json,
                "print the plane, each object's T_cam_obj / T_world_obj (4x4, metres), extents, points, timings;\n"
                "a sequence: a JSON array, per frame also its raw and filtered pose (null without an object)");
  cmd->add_flag("-q,--quiet", o->quiet, "a sequence: no progress bar, and with --json no summary, on stderr");
  cmd->callback([o] { run_locate(*o); });
}

}  // namespace pose6d::cli
