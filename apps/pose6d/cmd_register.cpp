// pose6d register: known objects (models) in one frame by registration, any orientation.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/estimate/register_method.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/cloud_io.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/overlay.hpp"
#include "pose6d/registration/register_frame.hpp"

namespace pose6d::cli {

namespace {

struct RegisterOptions {
  std::string depth, cloud, camera, models, rgb, overlay;
  estimate::ParamValues params;  // the register method's parameters by name
  int im_id = -1;
  double scale = 0.001;
  bool json = false, no_cache = false;
};

nlohmann::json matrix4(const Eigen::Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T.matrix()(r, 0), T.matrix()(r, 1), T.matrix()(r, 2), T.matrix()(r, 3)});
  return rows;
}

nlohmann::json matrix6(const Eigen::Matrix<double, 6, 6>& C) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 6; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 6; ++c) row.push_back(C(r, c));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json to_json(double load_ms, const registration::PreparedModels& models, const registration::FrameRegistration& r) {
  nlohmann::json objects = nlohmann::json::array();
  for (const registration::FoundPose& f : r.found) {
    const refine::IcpResult& icp = f.pose.icp;
    objects.push_back({{"obj_id", f.obj_id},
                       {"T_cam_obj", matrix4(f.pose.T_cam_obj)},
                       {"score", f.pose.score},
                       {"hypothesis", registration::to_string(f.pose.source)},
                       {"votes", f.pose.votes},
                       {"covariance", icp.has_covariance ? matrix6(icp.covariance) : nlohmann::json(nullptr)},
                       {"icp",
                        {{"status", refine::icp_status_name(icp.status)},
                         {"iterations", icp.iterations},
                         {"rms_m", icp.rms_m},
                         {"inlier_fraction", icp.inlier_fraction},
                         {"pairs", icp.pairs}}}});
  }
  nlohmann::json searched = nlohmann::json::array();
  double match = 0, refine = 0, verify = 0, ppf_scene = 0;
  for (std::size_t k = 0; k < r.searches.size(); ++k) {
    const registration::ObjectSearch& s = r.searches[k];
    const registration::CachedModelReport& c = models.reports[k];
    match += s.stats.match_ms, refine += s.stats.refine_ms, verify += s.stats.verify_ms, ppf_scene += s.stats.scene_ms;
    searched.push_back({{"obj_id", s.obj_id},
                        {"model", {{"cache", registration::to_string(c.outcome)}, {"ms", c.ms}, {"warning", c.warning}}},
                        {"hypotheses", s.stats.hypotheses},
                        {"sift_hypotheses", s.stats.sift_hypotheses},
                        {"sift_matches", s.stats.sift.matches},
                        {"timings_ms",
                         {{"scene", s.stats.scene_ms},
                          {"sift", s.stats.sift_ms},
                          {"match", s.stats.match_ms},
                          {"refine", s.stats.refine_ms},
                          {"verify", s.stats.verify_ms},
                          {"total", s.total_ms}}}});
  }
  return {{"objects", objects},
          {"searched", searched},
          {"timings_ms",
           {{"model_files", load_ms},  // reading the models folder
            {"models", models.ms},     // loading (cache) or building every model's table
            {"scene", r.scene_ms + ppf_scene},
            {"match", match},
            {"refine", refine},
            {"verify", verify},
            {"total", load_ms + models.ms + r.total_ms}}}};
}

void print_table(double load_ms, const registration::PreparedModels& models, const registration::FrameRegistration& r) {
  if (r.found.empty()) {
    std::printf("no object found (no hypothesis refined, or every pose scored below --min-score)\n");
  } else {
    std::printf("%-6s %-6s %-28s %-9s %-7s %-7s\n", "obj_id", "score", "t_cam_obj (m)", "turn deg", "rms mm", "inliers");
    for (const registration::FoundPose& f : r.found) {
      const Eigen::Vector3d t = f.pose.T_cam_obj.translation();
      const double turn = Eigen::AngleAxisd(f.pose.T_cam_obj.linear()).angle() * 180.0 / M_PI;
      std::printf("%-6d %-6.3f %+8.4f %+8.4f %+8.4f    %-9.2f %-7.2f %-7.3f\n", f.obj_id, f.pose.score, t.x(), t.y(), t.z(),
                  turn, f.pose.icp.rms_m * 1e3, f.pose.icp.inlier_fraction);
    }
  }
  int loaded = 0, built = 0;
  for (const registration::CachedModelReport& c : models.reports) (c.outcome == registration::CacheOutcome::loaded ? loaded : built)++;
  double match = 0, refine = 0, verify = 0, ppf_scene = 0;
  for (const registration::ObjectSearch& s : r.searches)
    match += s.stats.match_ms, refine += s.stats.refine_ms, verify += s.stats.verify_ms, ppf_scene += s.stats.scene_ms;
  std::printf("timings (ms): model files %.1f, tables %.1f (%d loaded from the cache, %d built), scene %.1f, match %.1f, "
              "refine %.1f, verify %.1f, total %.1f\n",
              load_ms, models.ms, loaded, built, r.scene_ms + ppf_scene, match, refine, verify, load_ms + models.ms + r.total_ms);
}

void run_register(const RegisterOptions& o) {
  if (o.depth.empty() == o.cloud.empty()) throw InvalidArgument("register: give exactly one of --depth and --cloud");
  if (!o.depth.empty() && o.camera.empty()) throw InvalidArgument("register: --depth needs --camera (camera.json or a scene_camera.json)");
  if (!o.cloud.empty() && !o.overlay.empty()) throw InvalidArgument("--overlay needs --depth and --camera (a cloud has no image)");
  estimate::RegisterMethodParams params = estimate::register_params(given_values(o.params));
  if (o.no_cache) {
    params.cache.dir.clear();
  } else if (params.cache.dir.empty()) {
    params.cache.dir = registration::default_model_cache_dir(o.models);
    if (params.cache.dir.empty()) {
      std::fprintf(stderr, "pose6d register: warning: %s is read-only, so the model tables are built on every run "
                           "(give --cache DIR to keep them)\n", o.models.c_str());
    }
  }
  Stopwatch load;
  const model::ModelDatabase database = registration::load_models_folder(o.models, o.scale);
  const double load_ms = load.ms();
  const bool sift = params.search.hypotheses != registration::HypothesisSource::ppf;
  if (sift && o.rgb.empty()) {
    throw InvalidArgument(std::string("register: --hypotheses ") + registration::to_string(params.search.hypotheses) +
                          " needs the frame's colour image: give --rgb");
  }
  if (sift && !o.cloud.empty()) throw InvalidArgument("register: --hypotheses sift and both need --depth (a cloud has no image)");
  const registration::PreparedModels models = registration::prepare_models(database, params.objects, params.model,
                                                                           params.cache, sift ? &params.sift_model : nullptr);
  for (const auto* reports : {&models.reports, &models.sift_reports})
    for (const registration::CachedModelReport& c : *reports) {
      if (!c.warning.empty()) std::fprintf(stderr, "pose6d register: warning: %s\n", c.warning.c_str());
    }
  registration::RegisterFrameParams frame_params;
  frame_params.scene = params.scene;
  frame_params.search = params.search;
  frame_params.sift = params.sift_frame;

  registration::FrameRegistration result;
  CameraIntrinsics camera;
  DepthImage depth;
  if (!o.depth.empty()) {
    camera = io::read_camera(o.camera, o.im_id >= 0 ? std::optional<int>(o.im_id) : std::nullopt);
    depth = io::read_depth(o.depth);
    if (camera.width == 0) camera.width = depth.width;
    if (camera.height == 0) camera.height = depth.height;
    std::optional<ColorImage> color;
    if (!o.rgb.empty()) color = io::read_color(o.rgb);
    result = registration::register_frame(models, depth, camera, frame_params, sift ? &*color : nullptr);
  } else {
    result = registration::register_frame(models, io::read_point_cloud(o.cloud), frame_params);
  }

  if (!o.overlay.empty()) {
    ColorImage image = o.rgb.empty() ? io::depth_to_grey(depth) : io::read_color(o.rgb);
    if (image.width != camera.width || image.height != camera.height) {
      throw InvalidArgument("--rgb " + o.rgb + ": the colour image is " + std::to_string(image.width) + "x" +
                            std::to_string(image.height) + " but the depth " + std::to_string(camera.width) + "x" +
                            std::to_string(camera.height));
    }
    registration::draw_pose_outlines(image, camera, database, result.found);
    io::write_color(o.overlay, image);
  }
  if (o.json) {
    std::printf("%s\n", to_json(load_ms, models, result).dump(2).c_str());
  } else {
    print_table(load_ms, models, result);
  }
}

}  // namespace

void add_register_command(CLI::App& app) {
  auto o = std::make_shared<RegisterOptions>();
  CLI::App* cmd = app.add_subcommand(
      "register",
      "Known objects in one frame by their models, whatever way they lie: point-pair features vote for poses\n"
      "([Drost10], with [Vidal18]'s sampling; the frame's dominant planes left out), the best are refined by point-to-plane ICP\n"
      "([MixedDL]'s refinement) and scored; each object's best pose is printed (or --instances K of them).\n"
      "--hypotheses sift (or both) takes poses from the colour image (--rgb) instead of (or besides) the point pairs, as\n"
      "[MixedDL] does: SIFT keypoints lifted to 3D with the depth, matched to each textured model's keypoints (found once\n"
      "on --sift-views views of the coloured model rendered by our renderer, cached beside the tables), a rigid motion by\n"
      "RANSAC on the 3D-3D matches; a model without vertex colours gets no SIFT hypotheses.\n"
      "Models: a BOP dataset or models folder (models_info.json + obj_NNNNNN.ply, millimetres), or a folder of\n"
      "meshes or point clouds (PLY/OBJ/PCD at --scale metres per unit; a cloud without faces is a point model,\n"
      "its normals the file's or estimated from the points). The model side (the point-pair table) is built once\n"
      "and cached on disk next to the models (pose6d_cache/, versioned and checksummed: a stale or damaged file\n"
      "is rebuilt with a warning), or in --cache DIR when the models folder is read-only.\n"
      "The score, in [0, 1], on a depth frame: the share of the model's points (those facing the camera, not hidden\n"
      "by a nearer surface nor at a depth edge) that the camera did not see through, to the 8th power, times the\n"
      "ICP term (the share of the visible model points ICP matched within its last distance, times 1 - its RMS /\n"
      "that distance), times the square root of the pose's point-pair votes over the object's best cluster's (on a\n"
      "--cloud: the ICP term alone; with --verify on: the rendered model's agreement with the depth). On the\n"
      "cluttered synthetic frames it tells right from wrong poses with a ROC AUC of about 0.9, but on the example\n"
      "frame the wrong poses of objects 1, 10 and 11 still score as high as the right ones of 5, 6, 8, 9 and 12: a\n"
      "score ranks one object's poses, it is not a probability (--min-score drops poses below it). T_cam_obj is in\n"
      "metres; the covariance (6x6: turn about the object's origin in rad, then its move in m, camera axes) comes\n"
      "from the final ICP system.\n"
      "Depth in any BOP depth_scale (the camera's, e.g. 0.1 mm units).\n"
      "Example: pose6d register --depth ../shared/data/lmo/test/000002/depth/000003.png \\\n"
      "           --camera ../shared/data/lmo/test/000002/scene_camera.json --im-id 3 \\\n"
      "           --models ../shared/data/lmo --cache /tmp/lmo_cache --objects 5,6,8 --overlay poses.png");
  cmd->add_option("--depth", o->depth, "16-bit depth image (PNG/TIFF)")->check(CLI::ExistingFile);
  cmd->add_option("--cloud", o->cloud, "a point cloud in the camera frame, metres (.pcd/.ply) instead of --depth")
      ->check(CLI::ExistingFile);
  cmd->add_option("--camera", o->camera, "intrinsics for --depth: camera.json or a BOP scene_camera.json (with --im-id)");
  cmd->add_option("--im-id", o->im_id, "with a whole BOP scene_camera.json as --camera: the image id")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--models", o->models, "models folder (see above)")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--scale", o->scale, "metres per unit of a folder of meshes or clouds (BOP folders: always mm)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--rgb", o->rgb, "colour image registered to the depth: --hypotheses sift/both find keypoints in it,\n"
                  "--overlay draws on it")->check(CLI::ExistingFile);
  cmd->add_option("--overlay", o->overlay,
                  "write a PNG with each found model's outline (rendered at its pose) and origin on the --rgb image,\n"
                  "or on the depth in grey; one colour per found pose, in the table's order");
  add_method_options(cmd, {estimate::register_method()}, o->params);
  cmd->add_flag("--no-cache", o->no_cache, "build the model tables without reading or writing a cache");
  cmd->add_flag("--json", o->json,
                "print per found object obj_id, T_cam_obj (4x4, metres), score, votes, covariance (6x6 or null),\n"
                "icp {status, iterations, rms_m, inlier_fraction, pairs}; per searched object its model's cache\n"
                "outcome and timings; and timings_ms {model_files, models (the tables), scene, match, refine, verify, total}");
  cmd->callback([o] { run_register(*o); });
}

}  // namespace pose6d::cli
