// Every known object in one frame (register_frame.hpp): models folder, model side through the
// disk cache, the scene once, each object registered in it; and the outlines of what was found.
#include "pose6d/registration/register_frame.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/io/overlay.hpp"
#include "pose6d/synth/renderer.hpp"

namespace fs = std::filesystem;

namespace pose6d::registration {

model::ModelDatabase load_models_folder(const std::string& dir, double scale) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw IoError(dir, "not a folder of models");
  if (fs::is_directory(fs::path(dir) / "models", ec) || fs::is_regular_file(fs::path(dir) / "models_info.json", ec)) {
    return model::load_bop_models(dir);
  }
  model::ModelDatabaseParams p;
  p.scale = scale;
  return model::load_model_directory(dir, p);
}

std::string default_model_cache_dir(const std::string& models_dir) {
  std::error_code ec;
  fs::path base = models_dir;
  if (fs::is_directory(base / "models", ec)) base /= "models";  // a BOP dataset root: beside its meshes
  // A folder without write permission is read-only by intent (../shared/data), even to root, who
  // could write there anyway: the permission bits decide, then whether a file can be made.
  const fs::perms perms = fs::status(base, ec).permissions();
  if (ec || (perms & fs::perms::owner_write) == fs::perms::none) return "";
  const fs::path cache = base / "pose6d_cache";
  if (fs::exists(cache, ec) && (fs::status(cache, ec).permissions() & fs::perms::owner_write) == fs::perms::none) return "";
  fs::create_directories(cache, ec);
  if (ec || !fs::is_directory(cache, ec)) return "";
  // Writable? A folder that exists may still refuse files (a read-only share).
  const fs::path probe = cache / ".write_probe";
  {
    std::ofstream f(probe);
    if (!f) return "";
  }
  fs::remove(probe, ec);
  return cache.string();
}

PreparedModels prepare_models(const model::ModelDatabase& database, const std::set<int>& objects,
                              const RegistrationModelParams& params, const ModelCache& cache, const SiftModelParams* sift) {
  params.validate();
  if (sift) sift->validate();
  for (int id : objects) database.at(id);  // throws naming the id and the known ones
  PreparedModels out;
  Stopwatch watch;
  for (const model::ObjectModel& m : database) {
    if (!objects.empty() && objects.count(m.obj_id) == 0) continue;
    CachedModelReport report;
    out.models.push_back(cached_registration_model(m, params, cache, &report));
    out.reports.push_back(std::move(report));
    if (!sift) continue;
    CachedModelReport sift_report;
    if (m.mesh.faces.empty() || !m.mesh.has_colors()) {
      sift_report.warning = "model " + std::to_string(m.obj_id) +
                            " has no faces or no vertex colours: no SIFT keypoints, so no SIFT hypotheses for it";
    } else {
      out.models.back().sift = std::make_shared<const SiftModel>(cached_sift_model(m, *sift, cache, &sift_report));
    }
    out.sift_reports.push_back(std::move(sift_report));
  }
  out.ms = watch.ms();
  return out;
}

void RegisterFrameParams::validate() const {
  scene.validate();
  search.validate();
  sift.validate();
}

namespace {

FrameRegistration register_in(const PreparedModels& models, const RegistrationScene& scene, const RegisterParams& search,
                              double scene_ms) {
  FrameRegistration out;
  out.scene_ms = scene_ms;
  Stopwatch total;
  for (const RegistrationModel& rm : models.models) {
    Stopwatch watch;
    ObjectSearch s;
    s.obj_id = rm.obj_id;
    for (ObjectPose& pose : register_object(rm, scene, search, &s.stats)) out.found.push_back({rm.obj_id, std::move(pose)});
    s.total_ms = watch.ms();
    out.searches.push_back(s);
  }
  std::stable_sort(out.found.begin(), out.found.end(),
                   [](const FoundPose& a, const FoundPose& b) { return a.pose.score > b.pose.score; });
  out.total_ms = scene_ms + total.ms();
  return out;
}

}  // namespace

FrameRegistration register_frame(const PreparedModels& models, const DepthImage& depth, const CameraIntrinsics& camera,
                                 const RegisterFrameParams& params, const ColorImage* color) {
  params.validate();
  Stopwatch watch;
  CameraIntrinsics cam = camera;
  if (cam.width == 0) cam.width = depth.width;
  if (cam.height == 0) cam.height = depth.height;
  RegistrationScene scene = make_registration_scene(depth, cam, nullptr, params.scene);
  if (params.search.hypotheses != HypothesisSource::ppf) {
    if (!color) {
      throw InvalidArgument(std::string("register_frame: hypotheses '") + to_string(params.search.hypotheses) +
                            "' need the frame's colour image, and none was given");
    }
    add_frame_sift(scene, *color, params.sift);
  }
  return register_in(models, scene, params.search, watch.ms());
}

FrameRegistration register_frame(const PreparedModels& models, const PointCloud& cloud, const RegisterFrameParams& params) {
  params.validate();
  if (cloud.count_valid() == 0) throw InvalidArgument("register_frame: the cloud has no valid point");
  Stopwatch watch;
  const RegistrationScene scene = make_registration_scene(cloud, params.scene);
  return register_in(models, scene, params.search, watch.ms());
}

void draw_pose_outlines(ColorImage& image, const CameraIntrinsics& camera, const model::ModelDatabase& database,
                        const std::vector<FoundPose>& found) {
  if (image.width != camera.width || image.height != camera.height) {
    throw InvalidArgument("draw_pose_outlines: the image is " + std::to_string(image.width) + "x" +
                          std::to_string(image.height) + " but the camera " + std::to_string(camera.width) + "x" +
                          std::to_string(camera.height));
  }
  synth::RenderParams rp;
  rp.shade = false;
  synth::Renderer renderer(rp);
  Image<float> depth;
  Image<std::uint8_t> inside(image.width, image.height, 1, 0);
  const auto paint = [&](int u, int v, const io::Rgb& c) {
    if (u < 0 || v < 0 || u >= image.width || v >= image.height) return;
    for (int ch = 0; ch < 3; ++ch) image.at(u, v, ch) = c[static_cast<std::size_t>(ch)];
  };
  for (std::size_t k = 0; k < found.size(); ++k) {
    const model::ObjectModel& m = database.at(found[k].obj_id);
    const Eigen::Isometry3d& T = found[k].pose.T_cam_obj;
    std::fill(inside.data.begin(), inside.data.end(), 0);
    if (!m.mesh.faces.empty()) {
      synth::RenderObject object;
      object.mesh = &m.mesh;
      object.T_cam_obj = T;
      object.closed = m.closed;
      renderer.render_depth(camera, object, depth);
      for (std::size_t i = 0; i < depth.data.size(); ++i) inside.data[i] = depth.data[i] > 0.0f ? 1 : 0;
    } else {  // a point model: its points, 3x3 pixels each (the renderer draws faces)
      for (const Eigen::Vector3f& v : m.mesh.vertices) {
        const Eigen::Vector3d p = T * v.cast<double>();
        if (!(p.z() > 0.0)) continue;
        const int u0 = static_cast<int>(std::lround(camera.fx * p.x() / p.z() + camera.cx));
        const int v0 = static_cast<int>(std::lround(camera.fy * p.y() / p.z() + camera.cy));
        for (int dv = -1; dv <= 1; ++dv)
          for (int du = -1; du <= 1; ++du) {
            const int u = u0 + du, vv = v0 + dv;
            if (u >= 0 && vv >= 0 && u < image.width && vv < image.height) inside.at(u, vv) = 1;
          }
      }
    }
    // The border: inside pixels with an outside pixel within 1 (4-neighbours), thickened by one.
    const io::Rgb colour = io::object_colour(k);
    for (int v = 0; v < image.height; ++v) {
      for (int u = 0; u < image.width; ++u) {
        if (!inside.at(u, v)) continue;
        const bool border = u == 0 || v == 0 || u == image.width - 1 || v == image.height - 1 || !inside.at(u - 1, v) ||
                            !inside.at(u + 1, v) || !inside.at(u, v - 1) || !inside.at(u, v + 1);
        if (!border) continue;
        paint(u, v, colour);
        paint(u + 1, v, colour), paint(u - 1, v, colour), paint(u, v + 1, colour), paint(u, v - 1, colour);
      }
    }
    // The model's origin: a small cross.
    const Eigen::Vector3d o = T.translation();
    if (o.z() > 0.0) {
      const int u0 = static_cast<int>(std::lround(camera.fx * o.x() / o.z() + camera.cx));
      const int v0 = static_cast<int>(std::lround(camera.fy * o.y() / o.z() + camera.cy));
      for (int d = -4; d <= 4; ++d) paint(u0 + d, v0, colour), paint(u0, v0 + d, colour);
    }
  }
}

}  // namespace pose6d::registration
