// pose6d locate: objects standing on a plane, from one depth frame or cloud (the fast path), or
// from every depth frame of a folder with the moving-average pose filter ([Deep3DPose]).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "progress.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/statistics.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/estimate/estimator.hpp"
#include "pose6d/estimate/labels.hpp"
#include "pose6d/estimate/locate_method.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/io/bop_frames.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/cloud_io.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/overlay.hpp"
#include "pose6d/io/pcd.hpp"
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

void add_method_options(CLI::App* cmd, const std::vector<estimate::MethodInfo>& methods, estimate::ParamValues& values) {
  // One option per parameter name; a name several methods share (--threads) says what it does in each.
  std::vector<std::string> names;
  std::map<std::string, std::vector<std::pair<const estimate::MethodInfo*, const estimate::ParamSpec*>>> uses;
  for (const estimate::MethodInfo& m : methods) {
    for (const estimate::ParamSpec& p : m.params) {
      if (uses[p.name].empty()) names.push_back(p.name);
      uses[p.name].emplace_back(&m, &p);
    }
  }
  const auto described = [](const estimate::ParamSpec& p) {
    return p.default_value.empty() ? p.help : p.help + " (default " + p.default_value + ")";
  };
  for (const std::string& name : names) {
    const auto& use = uses[name];
    std::string option = "--" + name;
    std::replace(option.begin(), option.end(), '_', '-');
    std::string help;
    std::set<std::string> choices;
    for (const auto& [m, p] : use) {
      if (methods.size() > 1) help += (help.empty() ? "[" : "; [") + m->name + "] ";
      help += described(*p);
      choices.insert(p->choices.begin(), p->choices.end());
    }
    CLI::Option* o = cmd->add_option(option, values[name], help);
    // A value is checked against the choices when every method that takes it has a fixed set.
    const bool all_fixed = std::all_of(use.begin(), use.end(), [](const auto& u) { return !u.second->choices.empty(); });
    if (all_fixed) o->check(CLI::IsMember(std::vector<std::string>(choices.begin(), choices.end())));
  }
}

estimate::ParamValues given_values(const estimate::ParamValues& values) {
  estimate::ParamValues given;
  for (const auto& [name, value] : values)
    if (!value.empty()) given.emplace(name, value);
  return given;
}

namespace {

struct LocateOptions {
  std::string depth, cloud, camera = "d435", world_from_camera, roi, mask, segments, labels, rgb, overlay, views;
  estimate::ParamValues params;  // the locate method's parameters by name
  int im_id = -1;
  int filter_window = 15;
  bool json = false, quiet = false;
  bool classify = false;   // --classify given
  std::string model_dir;   // its value; empty: the shipped model
};

ClassifyObjects& classify_objects() {
  static ClassifyObjects f;
  return f;
}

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

void print_human(const estimate::EstimateResult& r) {
  if (r.plane) {
    std::printf("plane: n = (%+.4f, %+.4f, %+.4f), d = %.4f m, %zu points\n", r.plane->normal.x(), r.plane->normal.y(),
                r.plane->normal.z(), r.plane->d, r.plane->pixels.size());
  }
  if (r.planes.size() > 1) {
    for (std::size_t k = 0; k < r.planes.size(); ++k) {
      const estimate::FramePlane& q = r.planes[k];
      std::printf("  plane %zu%s: n = (%+.4f, %+.4f, %+.4f), d = %.4f m, %zu inliers, %zu standing\n", k + 1,
                  q.support ? " (support)" : "", q.normal.x(), q.normal.y(), q.normal.z(), q.d, q.inliers, q.standing);
    }
  }
  for (std::size_t k = 0; k < r.detections.size(); ++k) {
    const estimate::Detection& o = r.detections[k];
    std::string held;  // objects numbered from 1, as printed
    if (o.held_by) held += ", in object " + std::to_string(*o.held_by + 1);
    for (std::size_t i = 0; i < o.contents.size(); ++i) held += (i == 0 ? ", holds object " : ", ") + std::to_string(o.contents[i] + 1);
    std::printf("object %zu: %zu points, %.1f x %.1f x %.1f mm%s%s%s\n", k + 1, o.point_count, o.extents_m.x() * 1e3,
                o.extents_m.y() * 1e3, o.extents_m.z() * 1e3, o.truncated ? ", truncated" : "",
                o.occluded ? ", occluded" : "", held.c_str());
    if (!o.class_name.empty()) std::printf("  class: %s (probability %.3f)\n", o.class_name.c_str(), o.class_probability);
    if (!o.class_note.empty()) std::printf("  %s\n", o.class_note.c_str());
    std::printf("  camera: %s\n", describe_pose(o.T_cam_obj).c_str());
    if (o.T_world_obj) std::printf("  world:  %s\n", describe_pose(*o.T_world_obj).c_str());
  }
  std::printf("timings (ms):");
  for (const auto& [stage, ms] : r.timings.stages) std::printf(" %s %.2f,", stage.c_str(), ms);
  std::printf(" total %.2f\n", r.timings.total_ms);
}

nlohmann::json to_json(const estimate::EstimateResult& r) {
  nlohmann::json objects = nlohmann::json::array();
  for (const estimate::Detection& o : r.detections) {
    nlohmann::json j = {{"obj_id", o.obj_id},
                        {"score", o.score},
                        {"points", o.point_count},
                        {"length_m", static_cast<float>(o.extents_m.x())},
                        {"width_m", static_cast<float>(o.extents_m.y())},
                        {"height_m", static_cast<float>(o.extents_m.z())},
                        {"truncated", o.truncated},
                        {"occluded", o.occluded},
                        {"contents", o.contents},
                        {"held_by", o.held_by ? nlohmann::json(*o.held_by) : nlohmann::json(nullptr)},
                        {"T_cam_obj", matrix_json(o.T_cam_obj)}};
    if (o.T_world_obj) j["T_world_obj"] = matrix_json(*o.T_world_obj);
    if (!o.class_name.empty()) {
      j["class"] = o.class_name;
      j["class_probability"] = o.class_probability;
    }
    if (!o.class_note.empty()) j["class_note"] = o.class_note;
    objects.push_back(j);
  }
  nlohmann::json timings = nlohmann::json::object();
  for (const auto& [stage, ms] : r.timings.stages) timings[stage] = ms;
  timings["total"] = r.timings.total_ms;
  nlohmann::json plane = nullptr;
  if (r.plane) {
    plane = {{"normal", {r.plane->normal.x(), r.plane->normal.y(), r.plane->normal.z()}},
             {"d_m", r.plane->d},
             {"points", r.plane->pixels.size()}};
  }
  nlohmann::json planes = nlohmann::json::array();
  for (const estimate::FramePlane& q : r.planes) {
    planes.push_back({{"normal", {q.normal.x(), q.normal.y(), q.normal.z()}},
                      {"d_m", q.d},
                      {"inliers", q.inliers},
                      {"standing", q.standing},
                      {"support", q.support}});
  }
  nlohmann::json j = {{"status", r.ok() ? "ok" : segment::to_string(r.reason)},
                      {"message", r.message},
                      {"plane", plane},
                      {"planes", planes},
                      {"objects", objects},
                      {"timings_ms", timings}};
  // Without --world-from-camera: the found plane's world frame, in which T_world_obj is given.
  if (r.world_frame) {
    j["camera_on_plane"] = {{"height_m", r.world_frame->height_m},
                            {"pitch_deg", r.world_frame->pitch_rad * 180 / M_PI},
                            {"roll_deg", r.world_frame->roll_rad * 180 / M_PI},
                            {"T_world_cam", matrix_json(r.world_frame->T_world_cam)}};
  }
  return j;
}

std::vector<io::OverlayBox> boxes_of(const estimate::EstimateResult& r) {
  std::vector<io::OverlayBox> boxes;
  for (const estimate::Detection& o : r.detections) boxes.push_back({o.T_cam_obj, o.extents_m, o.truncated || o.occluded});
  return boxes;
}

// Where one frame's pictures and labels go (empty: not written).
struct FrameOutputs {
  std::string labels, overlay, views_prefix;
};

void require_organised(const estimate::Frame& f, const char* option) {
  if (!f.is_organised()) {
    throw InvalidArgument(std::string(option) + " needs an organised input (a depth frame or an organised PCD); " + f.name +
                          " is an unorganised cloud of " + std::to_string(f.cloud.size()) + " points");
  }
}

// --overlay: the boxes and axes on the colour image, or on the depth in grey.
void write_overlay(const std::string& path, const estimate::Frame& f, const estimate::EstimateResult& r) {
  require_organised(f, "--overlay");
  ColorImage image;
  if (f.color) {
    image = *f.color;
  } else if (f.has_depth()) {
    image = io::depth_to_grey(f.depth);
  } else {  // an organised cloud: its z as millimetres
    DepthImage z(f.width(), f.height(), 1, 0);
    for (std::size_t i = 0; i < f.cloud.size(); ++i) {
      if (f.cloud.valid(i) && f.cloud.z[i] > 0) z.data[i] = static_cast<std::uint16_t>(std::min(f.cloud.z[i] * 1e3f, 65535.0f));
    }
    image = io::depth_to_grey(z);
  }
  CameraIntrinsics cam = f.camera;
  if (cam.width == 0 || cam.height == 0) cam.width = image.width, cam.height = image.height;
  if (cam.width != image.width || cam.height != image.height) {
    throw InvalidArgument("--overlay: " + f.name + " is " + std::to_string(image.width) + "x" +
                          std::to_string(image.height) + " but the camera is " + std::to_string(cam.width) + "x" +
                          std::to_string(cam.height) + " (give the camera with --camera)");
  }
  io::OverlayStyle style;
  for (const estimate::Detection& o : r.detections) {  // --classify: the class and its probability
    char caption[96] = "";
    if (!o.class_name.empty()) std::snprintf(caption, sizeof caption, "%s %.2f", o.class_name.c_str(), o.class_probability);
    style.captions.emplace_back(caption);
  }
  io::draw_boxes(image, cam, boxes_of(r), style);
  io::write_color(path, image);
}

// --views: PREFIX_side.png and PREFIX_top.png, in the frame of the found plane.
void write_views(const std::string& prefix, const PointCloud& cloud, const estimate::EstimateResult& r) {
  io::CloudViewParams params;
  if (r.plane && !r.plane->pixels.empty()) {
    params.T_view_cam = io::view_frame_from_plane(r.plane->normal.cast<double>(), r.plane->d);
  } else {  // no plane: level with the camera, z = up = -y_cam
    params.T_view_cam.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  }
  const std::vector<std::uint16_t> labels = estimate::point_labels(r, cloud.size());
  const auto boxes = boxes_of(r);
  io::write_color(prefix + "_side.png", io::render_cloud_view(cloud, labels, boxes, io::CloudView::side, params));
  io::write_color(prefix + "_top.png", io::render_cloud_view(cloud, labels, boxes, io::CloudView::top, params));
}

// --labels: a 16-bit PNG for organised frames; for an unorganised cloud, the cloud itself as PCD
// with a `label` field (one label per point, in the input's order).
void write_labels(const std::string& path, const estimate::Frame& f, const estimate::EstimateResult& r) {
  if (f.is_organised()) {
    io::write_png16(path, estimate::label_image(r, f.width(), f.height()));
    return;
  }
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".pcd") {
    throw InvalidArgument("--labels " + path + ": " + f.name +
                          " is an unorganised cloud, so its labels are written per point as a PCD with a label field: "
                          "give a .pcd path");
  }
  PointCloud labelled = f.cloud;
  labelled.label.resize(labelled.size());
  const std::vector<std::uint16_t> labels = estimate::point_labels(r, labelled.size());
  std::copy(labels.begin(), labels.end(), labelled.label.begin());
  io::write_pcd(path, labelled, io::PcdEncoding::binary);
}

void write_outputs(const FrameOutputs& out, const estimate::Frame& f, const geometry::DeprojectParams& range,
                   const estimate::EstimateResult& r) {
  if (!out.labels.empty()) write_labels(out.labels, f, r);
  if (!out.overlay.empty()) write_overlay(out.overlay, f, r);
  if (!out.views_prefix.empty()) {
    if (f.has_depth()) {
      write_views(out.views_prefix, depth_to_cloud(f.depth, f.camera, range), r);
    } else {
      write_views(out.views_prefix, f.cloud, r);
    }
  }
}

CameraIntrinsics read_camera_option(const LocateOptions& o) {
  return o.camera == "d435" ? CameraIntrinsics::realsense_d435()
                            : io::read_camera(o.camera, o.im_id >= 0 ? std::optional<int>(o.im_id) : std::nullopt);
}

std::optional<ColorImage> read_rgb(const std::string& path, const estimate::Frame& f) {
  if (path.empty()) return std::nullopt;
  ColorImage rgb = io::read_color(path);
  if (rgb.width != f.width() || rgb.height != f.height()) {
    throw InvalidArgument("--rgb " + path + ": the colour image is " + std::to_string(rgb.width) + "x" +
                          std::to_string(rgb.height) + " but " + f.name + " is " + std::to_string(f.width()) + "x" +
                          std::to_string(f.height()));
  }
  return rgb;
}

// The frame's settings that every frame of a run shares: camera, T_world_cam, region.
estimate::Frame frame_template(const LocateOptions& o) {
  estimate::Frame f;
  f.camera = read_camera_option(o);
  if (!o.world_from_camera.empty()) f.T_world_cam = io::read_pose_json(o.world_from_camera);
  if (!o.roi.empty()) {
    const auto v = parse_numbers(o.roi, 4, "--roi");
    f.region.roi = Eigen::Vector4i(static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]), static_cast<int>(v[3]));
  }
  if (!o.mask.empty()) f.region.mask = io::read_depth(o.mask);  // any 16-bit single-channel image; non-zero = search
  if (!o.segments.empty()) f.region.labels = io::read_depth(o.segments);
  return f;
}

void locate_one(const LocateOptions& o) {
  // The options are the method's own parameters (add_method_options), parsed once.
  estimate::LocateEstimator estimator(estimate::locate_params(given_values(o.params)));
  const estimate::LocateParams& params = estimator.params();
  estimate::Frame f = frame_template(o);
  if (!o.depth.empty()) {
    f.name = o.depth;
    f.depth = io::read_depth(o.depth);
  } else {
    f.name = o.cloud;
    f.cloud = io::read_point_cloud(o.cloud);
    if (!o.overlay.empty()) require_organised(f, "--overlay");  // before the work
  }
  f.color = read_rgb(o.rgb, f);
  estimate::EstimateResult result = estimator.estimate(f);
  if (o.classify && result.ok()) {
    // pose6d hands a --classify command line to pose6d-learn, which sets the hook (learn_program.cpp).
    if (!classify_objects()) throw InvalidArgument("locate --classify: this program has no learn stage (run pose6d-learn)");
    classify_objects()(o.model_dir, f, params.depth, params.threads, params.segment.seed, result);
  }
  write_outputs({o.labels, o.overlay, o.views}, f, params.depth, result);
  if (o.json) {
    std::printf("%s\n", to_json(result).dump(2).c_str());
  } else if (result.ok()) {
    if (const auto& w = result.world_frame) {
      std::printf("camera above the plane: height %.4f m, pitch %.2f deg (below the horizontal), roll %.2f deg; "
                  "world: z up the normal, origin under the camera, x forward\n",
                  w->height_m, w->pitch_rad * 180 / M_PI, w->roll_rad * 180 / M_PI);
    }
    print_human(result);
  } else {
    std::printf("%s: %s\n", segment::to_string(result.reason), result.message.c_str());
  }
}

std::string output_in(const std::string& dir, const std::string& frame, const std::string& suffix) {
  if (dir.empty()) return "";
  return (fs::path(dir) / (fs::path(frame).stem().string() + suffix)).string();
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
  if (o.classify) throw InvalidArgument("--classify: one frame at a time (--depth " + o.depth + " is a folder)");
  const std::vector<std::string> files = io::list_depth_images(o.depth);
  if (!o.rgb.empty() && !fs::is_directory(o.rgb)) {
    throw InvalidArgument("--rgb " + o.rgb + ": with a folder as --depth, --rgb must be a folder of colour images too");
  }
  make_folder(o.labels, "--labels");
  make_folder(o.overlay, "--overlay");
  make_folder(o.views, "--views");
  // The options are the method's own parameters (add_method_options), parsed once.
  estimate::LocateEstimator estimator(estimate::locate_params(given_values(o.params)));
  const estimate::LocateParams& params = estimator.params();
  const estimate::Frame shared = frame_template(o);
  refine::PoseFilterParams filter_params;
  filter_params.window = static_cast<std::size_t>(std::max(o.filter_window, 1));
  filter_params.symmetries = refine::box_symmetries();  // the locator reports yaw in [0, pi)
  refine::MovingAveragePoseFilter filter(filter_params);

  const ProgressBar progress("locate", static_cast<int>(files.size()), "frames", !o.quiet);
  nlohmann::json frames = nlohmann::json::array();
  std::vector<double> total_ms;
  int with_object = 0;
  for (std::size_t n = 0; n < files.size(); ++n) {
    estimate::Frame f = shared;
    f.name = files[n];
    f.depth = io::read_depth(f.name);
    if (!o.rgb.empty()) f.color = read_rgb(io::matching_color_image(o.rgb, files[n]), f);
    const estimate::EstimateResult r = estimator.estimate(f);
    write_outputs({output_in(o.labels, files[n], ".png"), output_in(o.overlay, files[n], ".png"),
                   output_in(o.views, files[n], "")},
                  f, params.depth, r);
    total_ms.push_back(r.timings.total_ms);

    // Only frames with an object feed the filter: a frame without a plane neither resets nor moves it.
    std::optional<Eigen::Isometry3d> raw, smoothed;
    progress.clear();  // the frame's line goes where the bar was
    if (r.ok() && !r.detections.empty()) {
      ++with_object;
      raw = r.detections.front().T_cam_obj;
      smoothed = filter.add(*raw);
    }
    const std::string name = fs::path(files[n]).filename().string();
    if (o.json) {
      nlohmann::json j = to_json(r);
      j["frame"] = f.name;
      const auto pose_json = [&](const std::optional<Eigen::Isometry3d>& T) {
        if (!T) return nlohmann::json(nullptr);
        nlohmann::json p = {{"T_cam_obj", matrix_json(*T)}};
        if (f.T_world_cam) {
          p["T_world_obj"] = matrix_json(*f.T_world_cam * *T);
        } else if (r.world_frame) {  // this frame's plane frame
          p["T_world_obj"] = matrix_json(r.world_frame->T_world_cam * *T);
        }
        return p;
      };
      j["raw"] = pose_json(raw);
      j["filtered"] = pose_json(smoothed);
      frames.push_back(std::move(j));
    } else if (raw) {
      std::string camera;
      if (r.world_frame) {
        char text[96];
        std::snprintf(text, sizeof text, "; camera height %.3f m, pitch %.1f, roll %.1f deg", r.world_frame->height_m,
                      r.world_frame->pitch_rad * 180 / M_PI, r.world_frame->roll_rad * 180 / M_PI);
        camera = text;
      }
      std::printf("%s: %zu object(s); first %s; filtered %s%s; %.2f ms\n", name.c_str(), r.detections.size(),
                  describe_pose(*raw).c_str(), describe_pose(*smoothed).c_str(), camera.c_str(), r.timings.total_ms);
    } else {
      std::printf("%s: %s: %s; %.2f ms\n", name.c_str(), segment::to_string(r.reason), r.message.c_str(),
                  r.timings.total_ms);
    }
    std::fflush(stdout);
    progress.update(static_cast<int>(n + 1));
  }

  char summary[256];
  std::snprintf(summary, sizeof summary,
                "pose6d locate: %zu frames, %d with an object, median %.2f ms per frame (locate), filter window %zu%s",
                files.size(), with_object, median(total_ms), filter_params.window, filter_params.window == 1 ? " (off)" : "");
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

void set_classify_objects(ClassifyObjects f) { classify_objects() = std::move(f); }

void add_locate_command(CLI::App& app) {
  auto o = std::make_shared<LocateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "locate",
      "Objects standing on a plane ([PlaneIso]'s fast path): the support plane by RANSAC, what stands on it by\n"
      "DBSCAN, and per object its box: pose in the camera (and world) frame, length, width, height.\n"
      "Object frame: origin at the box centre, z along the plane normal, x along the length.\n"
      "Without --world-from-camera the support plane gives the world: z up its normal, origin under the camera,\n"
      "x forward; the camera's height, pitch and roll are printed and T_world_obj is in that frame.\n"
      "An object is 'occluded' when a nearer measured surface borders its silhouette (missing depth beside it,\n"
      "such as a stereo camera's shadow band, is unknown, not occluded); 'truncated' when it touches the image\n"
      "or the --roi/--mask border. A smaller object standing inside a larger one's footprint, lower than its rim,\n"
      "is that container's piece (joined to it: top within 15 mm of the rim) or its content (printed 'in object\n"
      "N'; the container 'holds object M'; --containers off to keep the split's pieces).\n"
      "With a folder as --depth, every depth image in it (sorted by name) is located, the first (largest)\n"
      "object's pose goes through the moving-average filter ([Deep3DPose]), and one line per frame and a summary\n"
      "are printed; frames without a plane or object are reported and leave the filter as it was.\n"
      "The same method is 'pose6d estimate --method locate' over a BOP dataset; the options below are\n"
      "its parameters (the Python module takes them by the same names, with underscores).\n"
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
                  "T_world_cam as pose JSON ({\"R\":[9],\"t\":[3]} metres): report T_world_obj in that frame;\n"
                  "without it, T_world_obj is in the found plane's frame (z up the normal, origin under the camera,\n"
                  "x along the optical axis on the plane), and the camera's height, pitch and roll above it are\n"
                  "printed (a sequence: per frame, with that frame's plane)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--roi", o->roi, "x,y,w,h in pixels: look for objects only there (the plane uses the whole frame)");
  cmd->add_option("--mask", o->mask, "16-bit PNG, non-zero where to look for objects")->check(CLI::ExistingFile);
  cmd->add_option("--segments", o->segments,
                  "16-bit label PNG of your own segmentation: each non-zero label is one object (instead of DBSCAN);\n"
                  "only its pixels in the chosen plane's workspace count, and its box must pass the workspace's\n"
                  "height and footprint limits, as DBSCAN's clusters do (--workspace off: every label above the plane)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--labels", o->labels,
                  "write the labels: 0 nothing, 1 plane, k+1 object k; a 16-bit PNG for organised inputs, a PCD with\n"
                  "a label field per point for an unorganised cloud (a sequence: a folder, one PNG per frame)");
  cmd->add_option("--overlay", o->overlay,
                  "write a PNG with each object's box (its colour) and axes (x red, y green, z blue) drawn on the\n"
                  "--rgb image, or on the depth in grey; organised inputs only (a sequence: a folder, one per frame)");
  cmd->add_option("--rgb", o->rgb,
                  "colour image registered to the depth, the same size: colour edges help split touching objects\n"
                  "(--colour-breaks) and --overlay draws on it (a sequence: a folder with the depth images' names, or\n"
                  "their stems as .png/.jpg)")
      ->check(CLI::ExistingPath);
  cmd->add_option("--views", o->views,
                  "write PREFIX_side.png and PREFIX_top.png: the cloud seen from the side and from above the plane\n"
                  "(plane grey, objects in their colours, the rest dim) with the boxes ([PlaneIso] Figs. 3, 4);\n"
                  "a sequence: a folder, <frame>_side.png and <frame>_top.png");
  add_method_options(cmd, {estimate::locate_method()}, o->params);
  cmd->add_option("--filter-window", o->filter_window,
                  "a sequence: frames in the moving average of the first object's pose (0 or 1: no filter)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", o->json,
                "print the plane, each object's T_cam_obj / T_world_obj (4x4, metres), extents, points, timings,\n"
                "truncated, occluded, contents / held_by (indices of the objects, from 0), and without\n"
                "--world-from-camera camera_on_plane {height_m, pitch_deg, roll_deg, T_world_cam};\n"
                "a sequence: a JSON array, per frame also its raw and filtered pose (null without an object)");
  CLI::Option* classify =
      cmd->add_option("--classify", o->model_dir,
                      "[MODEL_DIR] run each object's points through the learn stage's PointNet classifier ([PointNetGrasp]\n"
                      "section 3.4): its class and probability are printed, in --json ('class', 'class_probability';\n"
                      "'class_note' for an object with too few points) and beside the box's number in --overlay.\n"
                      "MODEL_DIR: a 'pose6d train --task all' folder (default: the shipped models/pointnet). One frame")
          ->expected(0, 1);
  cmd->add_flag("-q,--quiet", o->quiet, "a sequence: no progress bar, and with --json no summary, on stderr");
  cmd->callback([o, classify] {
    o->classify = classify->count() > 0;
    run_locate(*o);
  });
}

}  // namespace pose6d::cli
