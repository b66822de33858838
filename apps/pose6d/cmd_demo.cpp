// pose6d demo: the README's main job on an embedded default, no files needed.
//
// --scene tabletop (the default): a synthetic tabletop made by the synth stage (three boxes of seed
// 001's Table C.1 sizes resting on a table, a RealSense D435 640x480 with its noise model, shaded
// colour), written as a BOP dataset and as single files the other commands read; its ground truth
// printed; the plane locator run on it, its estimates printed against the ground truth and drawn
// (overlay on the colour image, side and top views of the cloud, like [PlaneIso]'s figures).
// --scene box: the analytic box on a floor (noise-free) the first demo used.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/core/transform.hpp"
#include "pose6d/estimate/labels.hpp"
#include "pose6d/estimate/locate_method.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/geometry/cloud_stats.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/io/pose_json.hpp"
#include "pose6d/evaluate/box_error.hpp"
#include "pose6d/io/overlay.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "pose6d/synth/primitives.hpp"
#include <nlohmann/json.hpp>
#include <fstream>

namespace pose6d::cli {

using geometry::CloudStats;
using geometry::cloud_stats;
using geometry::depth_to_cloud;

namespace {

void print_pose(const char* name, const Eigen::Isometry3d& T) {
  const EulerXYZ e = euler_xyz_from_rotation(T.linear());
  const Eigen::Vector4d q = quaternion_from_rotation(T.linear());
  const Eigen::Vector3d t = T.translation();
  std::printf("  %-12s t = (%+.4f, %+.4f, %+.4f) m   Euler XYZ = (%+7.2f, %+7.2f, %+7.2f) deg   q(wxyz) = (%.4f, %+.4f, %+.4f, %+.4f)\n",
              name, t.x(), t.y(), t.z(), e.phi * 180 / M_PI, e.theta * 180 / M_PI, e.psi * 180 / M_PI, q[0], q[1], q[2],
              q[3]);
}

void run_box_demo(const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  const synth::BoxSceneParams params;
  const synth::BoxScene scene = synth::make_box_scene(params);

  const auto start = std::chrono::steady_clock::now();
  const PointCloud cloud = depth_to_cloud(scene.depth, params.camera);
  const double deproject_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  const std::string depth_path = out_dir + "/depth.png";
  io::write_png16(depth_path, scene.depth);
  io::write_camera_json(out_dir + "/camera.json", params.camera);
  io::write_pose_json(out_dir + "/T_world_cam.json", scene.T_world_cam);
  io::write_pose_json(out_dir + "/T_cam_box_gt.json", scene.T_cam_box);
  io::write_ply(out_dir + "/cloud.ply", cloud);

  const CloudStats s = cloud_stats(cloud);
  std::printf("pose6d demo: a %.0f x %.0f x %.0f mm box on a floor, RealSense D435 640x480 camera %.2f m away\n",
              params.length_m * 1e3, params.width_m * 1e3, params.height_m * 1e3, params.camera_distance_m);
  std::printf("  depth frame: %u box pixels, %u floor pixels -> cloud of %zu valid points in %.2f ms\n", scene.box_pixels,
              scene.floor_pixels, s.valid, deproject_ms);
  std::printf("ground truth (T_cam_box: frame at the centre of the bottom face; T_world_box: at the box centre):\n");
  print_pose("T_cam_box", scene.T_cam_box);
  Eigen::Isometry3d centre = scene.T_world_box;
  centre.translation() += centre.linear() * Eigen::Vector3d(0, 0, params.height_m / 2);
  print_pose("T_world_box", centre);
  print_pose("T_world_cam", scene.T_world_cam);

  // The fast path ([PlaneIso]): find the floor, cut the box out, fit its footprint; with and without
  // the approximate size the seed's sweep takes.
  for (bool with_size : {false, true}) {
    estimate::LocateParams lp;
    if (with_size) lp.size_m = Eigen::Vector2f(static_cast<float>(params.length_m), static_cast<float>(params.width_m));
    estimate::PlaneLocator locator(lp);
    // A frame loop reuses the locator's buffers: time the third frame, not the first allocation.
    estimate::LocateResult r;
    for (int frame = 0; frame < 3; ++frame) r = locator.locate(scene.depth, params.camera, scene.T_world_cam);
    std::printf("locate (%s): ", with_size ? "approximate size given, yaw sweep" : "no size, minimum-area rectangle");
    if (!r.ok()) {
      std::printf("%s\n", r.message.c_str());
      continue;
    }
    const estimate::LocatedObject& o = r.objects.front();
    Eigen::Isometry3d gt_centre = scene.T_world_box;
    gt_centre.translation() += gt_centre.linear() * Eigen::Vector3d(0, 0, params.height_m / 2);
    // A box is the same after a half turn about its vertical axis: compare yaw modulo pi.
    const double c = std::abs(o.T_world_obj->linear().col(0).dot(gt_centre.linear().col(0)));
    std::printf("%zu object(s) in %.2f ms (warm); largest: %zu points, %.0f x %.0f x %.0f mm\n", r.objects.size(),
                r.timings.total_ms, o.point_count, o.length * 1e3, o.width * 1e3, o.height * 1e3);
    print_pose("estimate", *o.T_world_obj);
    std::printf("  error vs ground truth: centre %.2f mm, yaw %.3f deg\n",
                translation_distance(*o.T_world_obj, gt_centre) * 1e3, std::acos(std::min(1.0, c)) * 180 / M_PI);
  }
  std::printf("wrote %s/{depth.png, camera.json, T_world_cam.json, T_cam_box_gt.json, cloud.ply}\n", out_dir.c_str());
  std::printf("next: pose6d info %s   |   pose6d cloud --depth %s --camera %s/camera.json --out %s/cloud.pcd\n",
              depth_path.c_str(), depth_path.c_str(), out_dir.c_str(), out_dir.c_str());
}

// Three boxes of Table C.1's sizes: a cuboid, a cube, another cuboid.
std::vector<synth::SynthObject> demo_boxes(std::uint64_t seed) {
  std::vector<synth::SynthObject> models;
  const synth::PrimitiveKind kinds[] = {synth::PrimitiveKind::cuboid, synth::PrimitiveKind::cube, synth::PrimitiveKind::cuboid};
  for (int k = 0; k < 3; ++k) {
    const synth::PrimitiveShape shape = synth::sample_primitive(kinds[k], seed * 7919u + static_cast<std::uint64_t>(k));
    synth::PrimitiveMeshParams mesh;
    mesh.color = synth::kPrimitiveColors[k == 1 ? 0 : 1 + static_cast<std::size_t>(k)];
    models.push_back(synth::make_synth_object(model::make_object_model(
        k + 1, synth::primitive_name(kinds[k]), synth::primitive_mesh(shape, mesh), synth::primitive_symmetries(shape))));
  }
  return models;
}

double yaw_on_table_deg(const Eigen::Isometry3d& T_world_obj, const Eigen::Vector3d& size) {
  const evaluate::RestingFootprint f = evaluate::resting_footprint(T_world_obj, size, Eigen::Vector3d::UnitZ());
  double yaw = std::atan2(f.length_axis.y(), f.length_axis.x()) * 180 / M_PI;
  if (yaw < 0) yaw += 180;
  return yaw >= 180 ? yaw - 180 : yaw;
}

void run_tabletop_demo(const std::string& out_dir, std::uint64_t seed) {
  std::filesystem::create_directories(out_dir);
  const std::vector<synth::SynthObject> models = demo_boxes(seed);
  synth::SynthParams sp;
  sp.scenes = 1;
  sp.images_per_scene = 1;
  sp.seed = seed;
  sp.sensor.kind = synth::SensorKind::d435;
  sp.render.shade = true;
  sp.tabletop.objects = 3;
  // 4 cm between the boxes' footprints: the locator's DBSCAN (eps 2 cm) then sees three objects.
  // Touching boxes need the surface-break split, which the mOSD tests exercise.
  sp.tabletop.min_gap_m = 0.04;

  // The same frame twice: in memory for the locator, and as a BOP dataset for `pose6d eval`.
  const auto t_synth = std::chrono::steady_clock::now();
  synth::FrameGenerator generator(models, sp);
  synth::SynthFrame frame;
  generator.make(0, 0, frame, true);
  const double synth_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_synth).count();
  // bop/ is the demo's own sub-folder: a second run replaces it (the writer wants an empty folder).
  std::filesystem::remove_all(out_dir + "/bop");
  synth::write_synthetic_dataset(out_dir + "/bop", models, sp);

  const CameraIntrinsics& camera = sp.camera;
  const Eigen::Vector3d up_cam = frame.T_world_cam.linear().transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d cam_in_world = frame.T_world_cam.translation();
  std::printf("pose6d demo: a synthetic tabletop (seed %llu): %zu boxes of [PointNetGrasp]'s Table C.1 sizes on a table,\n"
              "  seen by a RealSense D435 640x480 with its noise model from %.2f m above the table (rendered in %.1f ms)\n",
              static_cast<unsigned long long>(seed), frame.gt.size(), cam_in_world.z(), synth_ms);
  std::printf("ground truth (world frame on the table, z up; each box's frame at its centre):\n");
  nlohmann::json gt_json = nlohmann::json::array();
  for (std::size_t k = 0; k < frame.gt.size(); ++k) {
    const model::ObjectModel& m = *models[static_cast<std::size_t>(frame.gt[k].obj_id - 1)].model;
    const Eigen::Isometry3d T_world_obj = frame.T_world_cam * frame.gt[k].T_cam_obj;
    const Eigen::Vector3d t = T_world_obj.translation(), size = m.bbox_size;
    const double visib = k < frame.info.size() ? frame.info[k].visib_fract : 0.0;
    const evaluate::RestingFootprint f = evaluate::resting_footprint(T_world_obj, size, Eigen::Vector3d::UnitZ());
    std::printf("  #%zu %-6s %3.0f x %3.0f x %3.0f mm (length x width on the table x height)  at (%+.3f, %+.3f, %+.3f) m"
                "  yaw %5.1f deg  %3.0f %% visible\n",
                k + 1, m.name.c_str(), f.length * 1e3, f.width * 1e3, f.height * 1e3, t.x(), t.y(), t.z(),
                yaw_on_table_deg(T_world_obj, size), visib * 100);
    nlohmann::json T = nlohmann::json::array();
    for (int r = 0; r < 4; ++r) T.push_back({T_world_obj(r, 0), T_world_obj(r, 1), T_world_obj(r, 2), T_world_obj(r, 3)});
    gt_json.push_back({{"obj_id", frame.gt[k].obj_id}, {"name", m.name}, {"size_m", {size.x(), size.y(), size.z()}},
                       {"T_world_obj", T}, {"visib_fract", visib}});
  }

  // The fast path ([PlaneIso] + [PointNetGrasp]'s preprocessing), without the sizes: the frame five
  // times through one estimator, as a frame loop would (buffers warm after the first), and the
  // fastest run's timings (a busy machine preempts some runs; the result is the same every time).
  estimate::LocateEstimator locator;
  estimate::Frame input;
  input.name = "the demo frame";
  input.depth = frame.depth;
  input.camera = camera;
  input.T_world_cam = frame.T_world_cam;
  estimate::EstimateResult r;
  estimate::Timings tm;
  for (int i = 0; i < 5; ++i) {
    r = locator.estimate(input);
    if (i == 0 || r.timings.total_ms < tm.total_ms) tm = r.timings;
  }
  std::printf("locate (standard preset, no sizes given; fastest of 5 runs): %.2f ms =", tm.total_ms);
  for (std::size_t k = 0; k < tm.stages.size(); ++k)
    std::printf("%s %s %.2f", k == 0 ? "" : " +", tm.stages[k].first.c_str(), tm.stages[k].second);
  std::printf("\n");
  std::vector<io::OverlayBox> boxes;
  if (!r.ok()) {
    std::printf("  %s\n", r.message.c_str());
  } else {
    std::printf("  table plane: %zu points, normal error %.4f deg\n", r.plane->pixels.size(),
                evaluate::plane_normal_error_deg(r.plane->normal.cast<double>(), up_cam));
    std::vector<evaluate::TruthBox> truth;
    for (const auto& g : frame.gt) truth.push_back({g.T_cam_obj, models[static_cast<std::size_t>(g.obj_id - 1)].model->bbox_size});
    std::vector<Eigen::Isometry3d> located;
    for (const estimate::Detection& o : r.detections) located.push_back(o.T_cam_obj);
    const std::vector<evaluate::BoxMatch> matches = evaluate::match_boxes(located, truth, up_cam);
    for (std::size_t k = 0; k < r.detections.size(); ++k) {
      const estimate::Detection& o = r.detections[k];
      boxes.push_back({o.T_cam_obj, o.extents_m});
      std::printf("  object %zu: %5zu points, %3.0f x %3.0f x %3.0f mm -> ground truth #%zu: centre error %.1f mm, "
                  "yaw error %.2f deg\n",
                  k + 1, o.point_count, o.extents_m.x() * 1e3, o.extents_m.y() * 1e3, o.extents_m.z() * 1e3,
                  matches[k].truth + 1, matches[k].centre_error_m * 1e3, matches[k].yaw_error_deg);
    }
  }

  // Files for the other commands, and the pictures.
  io::write_png16(out_dir + "/depth.png", frame.depth);
  io::write_color(out_dir + "/rgb.png", frame.render.color);
  io::write_camera_json(out_dir + "/camera.json", camera);
  io::write_pose_json(out_dir + "/T_world_cam.json", frame.T_world_cam);
  std::ofstream(out_dir + "/ground_truth.json") << gt_json.dump(2) << "\n";
  const PointCloud cloud = depth_to_cloud(frame.depth, camera);
  io::write_ply(out_dir + "/cloud.ply", cloud);
  ColorImage overlay = frame.render.color;
  io::draw_boxes(overlay, camera, boxes);
  io::write_color(out_dir + "/overlay.png", overlay);
  const std::vector<std::uint16_t> labels = estimate::point_labels(r, cloud.size());
  io::CloudViewParams view;
  view.T_view_cam = frame.T_world_cam;
  io::write_color(out_dir + "/side.png", io::render_cloud_view(cloud, labels, boxes, io::CloudView::side, view));
  io::write_color(out_dir + "/top.png", io::render_cloud_view(cloud, labels, boxes, io::CloudView::top, view));

  std::printf("wrote %s/{rgb.png, depth.png, camera.json, T_world_cam.json, ground_truth.json, cloud.ply,\n"
              "  overlay.png, side.png, top.png} and the same frame as a BOP dataset in %s/bop\n",
              out_dir.c_str(), out_dir.c_str());
  // The learn stage, when the build has it: the located boxes through the shipped PointNet
  // classifier ([PointNetGrasp]; pose6d locate --classify runs in pose6d-learn).
  std::printf("the learn stage's classifier on the located objects (pose6d locate --classify, the shipped model):\n");
  const int classified = run_learn_program_and_wait(
      {"locate", "--depth", out_dir + "/depth.png", "--camera", out_dir + "/camera.json", "--world-from-camera",
       out_dir + "/T_world_cam.json", "--classify", "--overlay", out_dir + "/overlay_classes.png"});
  if (classified < 0) {
    std::printf("  (not built: this build has no learn stage)\n");
  } else if (classified != 0) {
    std::printf("  (no result: pose6d-learn exited %d, the message above)\n", classified);
  } else {
    std::printf("  wrote %s/overlay_classes.png (each box's number, class and probability)\n", out_dir.c_str());
  }
  std::printf("next: pose6d locate --depth %s/depth.png --camera %s/camera.json --world-from-camera %s/T_world_cam.json --json\n",
              out_dir.c_str(), out_dir.c_str(), out_dir.c_str());
  std::printf("      pose6d synth --out my_scenes --scenes 10 --images 20 --sensor d435   (a dataset of your own)\n");
}

}  // namespace

void add_demo_command(CLI::App& app) {
  struct Options {
    std::string out = "pose6d_demo";
    std::string scene = "tabletop";
    std::uint64_t seed = 0;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "Runs pose6d on an embedded synthetic scene (no files needed). Default: three boxes on a table seen by a\n"
      "RealSense D435 with its noise model; prints the ground truth, locates the boxes (the plane locator, [PlaneIso])\n"
      "and prints each estimate's error; writes the frame (rgb, depth, camera, T_world_cam, ground truth, cloud),\n"
      "pictures of the estimates (overlay.png, side.png, top.png) and the frame as a BOP dataset (bop/); with the\n"
      "learn stage, the located boxes through the shipped PointNet classifier (overlay_classes.png: class, probability).\n"
      "Example: pose6d demo --out demo --seed 3");
  cmd->add_option("--out", o->out, "folder for the demo's files")->capture_default_str();
  cmd->add_option("--scene", o->scene, "tabletop: synthetic boxes on a table with D435 noise; box: one noise-free box on a floor")
      ->check(CLI::IsMember({"tabletop", "box"}))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "tabletop: random seed of the boxes' sizes, the layout, the camera and the noise")
      ->capture_default_str();
  cmd->callback([o] {
    if (o->scene == "box") {
      run_box_demo(o->out);
    } else {
      run_tabletop_demo(o->out, o->seed);
    }
  });
}

}  // namespace pose6d::cli
