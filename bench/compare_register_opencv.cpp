// pose6d's registration beside OpenCV 4.6 contrib's point-pair features (cv::ppf_match_3d:
// PPF3DDetector + its ICP, Drost et al.'s method), on the same frames and the same scene points.
//
// Frames: the first --frames of the cluttered synthetic benchmark (bench/clutter_frames.hpp, seed 7
// by default) and, unless --no-lmo, the real LM-O scene 2 image 3 (../shared/data/lmo, depth only).
// Both methods get the same input: the scene points with normals that pose6d's point-pair features
// sample (registration::RegistrationScene::normals_cloud: every 2nd pixel, organised normals); each
// method thins it on its own grid. OpenCV's model: the 2048 surface samples with their face normals
// that pose6d's ICP fits (model::ObjectModel::surface), or --model-points N sampled on the mesh
// (model::sample_surface; pose6d's table takes 20000): OpenCV's training pairs every sampled model
// point with every other and chains equal features in its hash table, and with 20000 points it had
// not trained the first model (the ape) after 2 CPU minutes. pose6d's table: its defaults.
// OpenCV with its sample's parameters (modules/surface_matching/samples/ppf_load_match.cpp):
// PPF3DDetector(0.025, 0.05) (sampling and distance steps, fractions of the diameter, 30 angle
// bins), match(scene, 1/40, 0.05) (every 40th sampled scene point a reference, the scene sampled at
// 0.05 d), ICP(100, 0.005, 2.5, 8) on the 2 poses with the most votes, the first one kept (the pose
// the sample writes out). pose6d: registration::register_object with the register method's
// defaults, one voting thread.
// Found: ADD(-S) < 0.1 d (evaluate::add_s_error against the ground truth); targets more than half
// visible. Times: the process's CPU time per object (all threads: OpenCV's own parallel loops are
// set to one thread, cv::setNumThreads(1), but counted in full either way), the model training
// (once per model) and the scene preparation (once per frame) apart.
//
// Usage: OMP_NUM_THREADS=1 build/bench/compare_register_opencv [--frames 10] [--seed 7] [--no-lmo]
//            [--model-points N] [--sampling 0.025]
// --sampling: PPF3DDetector's relativeSamplingStep (the model's sampling, a fraction of its size).
// Prints one line per target, a summary per frame set, and one JSON line.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <time.h>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/surface_matching.hpp>
#include <opencv2/surface_matching/ppf_helpers.hpp>

#include "bench_stats.hpp"
#include "clutter_frames.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/model/surface_sampling.hpp"
#include "pose6d/registration/register_object.hpp"

using namespace pose6d;

namespace {

double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

// N x 6 CV_32F rows (x, y, z, nx, ny, nz): OpenCV's point cloud with normals, of the valid points
// with finite normals.
cv::Mat to_opencv(const PointCloud& cloud) {
  std::vector<int> keep;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.valid(i) && std::isfinite(cloud.nx[i]) && std::isfinite(cloud.ny[i]) && std::isfinite(cloud.nz[i]))
      keep.push_back(static_cast<int>(i));
  cv::Mat out(static_cast<int>(keep.size()), 6, CV_32F);
  for (int r = 0; r < out.rows; ++r) {
    const std::size_t i = static_cast<std::size_t>(keep[static_cast<std::size_t>(r)]);
    float* row = out.ptr<float>(r);
    row[0] = cloud.x[i], row[1] = cloud.y[i], row[2] = cloud.z[i];
    row[3] = cloud.nx[i], row[4] = cloud.ny[i], row[5] = cloud.nz[i];
  }
  return out;
}

// One object's model for OpenCV: its training points and the trained detector.
struct OpenCvModel {
  cv::Mat points;
  std::unique_ptr<cv::ppf_match_3d::PPF3DDetector> detector;
};

// OpenCV's pose of the model in the scene, as its sample gets it; false when it found none.
bool opencv_register(OpenCvModel& m, const cv::Mat& scene, Eigen::Isometry3d& T_cam_obj) {
  std::vector<cv::ppf_match_3d::Pose3DPtr> results;
  m.detector->match(scene, results, 1.0 / 40.0, 0.05);
  if (results.empty()) return false;
  std::vector<cv::ppf_match_3d::Pose3DPtr> best(results.begin(), results.begin() + std::min<std::size_t>(2, results.size()));
  cv::ppf_match_3d::ICP icp(100, 0.005f, 2.5f, 8);
  icp.registerModelToScene(m.points, scene, best);
  const cv::Matx44d& P = best[0]->pose;
  T_cam_obj.setIdentity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T_cam_obj.linear()(r, c) = P(r, c);
    T_cam_obj.translation()(r) = P(r, 3);
  }
  return true;
}

struct Side {
  int n = 0, found = 0;
  std::vector<double> ms;
};

struct Frame {
  std::string name;
  DepthImage depth;
  CameraIntrinsics camera;
  std::vector<io::GtPose> gt;
  std::vector<double> visib;
};

}  // namespace

int main(int argc, char** argv) {
  bench::ClutterFrameSet set;
  set.frames = 10;
  bool lmo = true;
  double sampling = 0.025;  // PPF3DDetector's relativeSamplingStep: the sample's
  int model_points = 0;  // 0: the model's 2048 surface samples (model::ObjectModel::surface)
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) set.frames = std::atoi(argv[++i]);
    else if (a == "--seed" && i + 1 < argc) set.seed = static_cast<std::uint64_t>(std::atoll(argv[++i]));
    else if (a == "--no-lmo") lmo = false;
    else if (a == "--sampling" && i + 1 < argc) sampling = std::atof(argv[++i]);
    else if (a == "--model-points" && i + 1 < argc) model_points = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "compare_register_opencv: unknown argument '%s' (see the header of the .cpp)\n", a.c_str());
      return 2;
    }
  }
  cv::setNumThreads(1);
  const model::ModelDatabase db = bench::lmo_models();

  // The models, trained once: OpenCV's detector and pose6d's table from the same kind of samples.
  const registration::RegistrationModelParams model_params;
  std::map<int, OpenCvModel> cv_models;
  std::map<int, registration::RegistrationModel> reg_models;
  std::vector<double> cv_train_ms, reg_train_ms;
  for (const model::ObjectModel& m : db) {
    OpenCvModel& om = cv_models[m.obj_id];
    om.points = model_points > 0 ? to_opencv(model::sample_surface(m.mesh, static_cast<std::size_t>(model_points), model_params.seed))
                                 : to_opencv(m.surface);
    double t0 = process_cpu_ms();
    om.detector = std::make_unique<cv::ppf_match_3d::PPF3DDetector>(sampling, 0.05);
    om.detector->trainModel(om.points);
    cv_train_ms.push_back(process_cpu_ms() - t0);
    t0 = process_cpu_ms();
    reg_models.emplace(m.obj_id, registration::make_registration_model(m, model_params));
    reg_train_ms.push_back(process_cpu_ms() - t0);
    std::fprintf(stderr, "model %d: %d training points, OpenCV %.0f ms, pose6d %.0f ms\n", m.obj_id, om.points.rows,
                 cv_train_ms.back(), reg_train_ms.back());
  }

  // The frames: the clutter benchmark's first ones, then the real one.
  std::vector<Frame> frames;
  {
    const std::vector<synth::SynthObject> objects = synth::make_synth_objects(db);
    const synth::SynthParams sp = bench::clutter_synth_params(set);
    synth::FrameGenerator generator(objects, sp);
    synth::SynthFrame f;
    for (int n = 0; n < set.frames; ++n) {
      generator.make(n / set.images_per_scene, n % set.images_per_scene, f, true);
      Frame fr{"clutter", f.depth, sp.camera, f.gt, {}};
      for (const io::GtInfo& info : f.info) fr.visib.push_back(info.visib_fract);
      frames.push_back(std::move(fr));
    }
  }
  if (lmo) {
    const std::string root = bench::shared_data("lmo");
    Frame fr;
    fr.name = "lmo";
    fr.camera = io::read_camera_json(root + "/camera.json");
    fr.depth = io::read_depth(root + "/test/000002/depth/000003.png");
    fr.gt = io::read_scene_gt(root + "/test/000002/scene_gt.json").at(3);
    for (const io::GtInfo& info : io::read_scene_gt_info(root + "/test/000002/scene_gt_info.json").at(3))
      fr.visib.push_back(info.visib_fract);
    frames.push_back(std::move(fr));
  }

  registration::RegisterParams params;
  params.match.threads = 1;
  std::map<std::string, Side> ours, theirs;
  std::printf("set      frame obj visib  pose6d add/d    ms | opencv add/d     ms\n");
  for (std::size_t n = 0; n < frames.size(); ++n) {
    const Frame& fr = frames[n];
    const registration::RegistrationScene scene = registration::make_registration_scene(fr.depth, fr.camera);
    const cv::Mat cv_scene = to_opencv(scene.normals_cloud);
    for (std::size_t k = 0; k < fr.gt.size(); ++k) {
      if (fr.visib[k] <= 0.5) continue;
      const model::ObjectModel& m = db.at(fr.gt[k].obj_id);
      const Eigen::Isometry3d& T_gt = fr.gt[k].T_cam_obj;
      double t0 = process_cpu_ms();
      const auto poses = registration::register_object(reg_models.at(m.obj_id), scene, params);
      const double our_ms = process_cpu_ms() - t0;
      const double our_err = poses.empty() ? INFINITY : evaluate::add_s_error(poses[0].T_cam_obj, T_gt, m) / m.diameter_m;
      t0 = process_cpu_ms();
      Eigen::Isometry3d T_cv;
      const bool cv_found = opencv_register(cv_models.at(m.obj_id), cv_scene, T_cv);
      const double cv_ms = process_cpu_ms() - t0;
      const double cv_err = cv_found ? evaluate::add_s_error(T_cv, T_gt, m) / m.diameter_m : INFINITY;
      std::printf("%-8s %5zu %3d  %.2f  %12.3f %5.0f | %12.3f %6.0f\n", fr.name.c_str(), n, m.obj_id, fr.visib[k], our_err,
                  our_ms, cv_err, cv_ms);
      std::fflush(stdout);
      for (auto* side : {&ours, &theirs}) ++(*side)[fr.name].n;
      ours[fr.name].found += our_err < 0.1 ? 1 : 0;
      theirs[fr.name].found += cv_err < 0.1 ? 1 : 0;
      ours[fr.name].ms.push_back(our_ms);
      theirs[fr.name].ms.push_back(cv_ms);
    }
  }

  nlohmann::json j = {{"frames", set.frames}, {"seed", set.seed},
                      {"opencv_train_ms_median", bench::median_or_nan(cv_train_ms)},
                      {"pose6d_train_ms_median", bench::median_or_nan(reg_train_ms)}};
  std::printf("\n| frames | targets visib > 0.5 | pose6d found | OpenCV found | pose6d median ms | OpenCV median ms | OpenCV / pose6d time |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const auto& [name, o] : ours) {
    const Side& t = theirs.at(name);
    const double om = bench::median_or_nan(o.ms), tm = bench::median_or_nan(t.ms);
    std::printf("| %s | %d | %d | %d | %.0f | %.0f | %.1f |\n", name.c_str(), o.n, o.found, t.found, om, tm, tm / om);
    j[name] = {{"targets", o.n}, {"pose6d_found", o.found}, {"opencv_found", t.found}, {"pose6d_ms_median", om},
               {"opencv_ms_median", tm}, {"time_ratio", tm / om}};
  }
  std::printf("training per model (median): OpenCV %.0f ms, pose6d %.0f ms\n", bench::median_or_nan(cv_train_ms),
              bench::median_or_nan(reg_train_ms));
  std::printf("%s\n", j.dump().c_str());
  return 0;
}
