// pose6d track: a known object through a folder of depth frames, from a first pose, by
// registration::Tracker (ICP from the last pose, detection when the score drops).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/io/bop_frames.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/pose_json.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/registration/track.hpp"
#include "progress.hpp"

namespace pose6d::cli {

namespace fs = std::filesystem;

namespace {

struct TrackOptions {
  std::string depth;
  std::string camera;
  std::string models;
  int obj_id = 0;
  std::string init;
  std::string rgb;
  std::string out;
  bool json = false;
  bool velocity = false;
  double min_score = registration::TrackParams{}.min_score;
  bool quiet = false;
};

// A BOP models folder or dataset root (models_info.json there or in models/), else a folder of
// PLY/OBJ meshes in millimetres.
model::ModelDatabase load_models(const std::string& dir) {
  if (fs::exists(fs::path(dir) / "models_info.json") || fs::exists(fs::path(dir) / "models" / "models_info.json")) {
    return model::load_bop_models(dir);
  }
  return model::load_model_directory(dir);
}

std::string pose_text(const Eigen::Isometry3d& T) {
  char buffer[256];
  const Eigen::Matrix3d& R = T.linear();
  const Eigen::Vector3d& t = T.translation();
  std::snprintf(buffer, sizeof buffer, "t %.5f %.5f %.5f  R %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f", t.x(), t.y(),
                t.z(), R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  return buffer;
}

nlohmann::json matrix_json(const Eigen::Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}

void run_track(const TrackOptions& o) {
  const std::vector<std::string> files = io::list_depth_images(o.depth);  // name order; none: an error naming the folder
  if (!o.rgb.empty() && !fs::is_directory(o.rgb)) throw InvalidArgument("--rgb " + o.rgb + ": not a folder");
  const CameraIntrinsics camera = io::read_camera(o.camera);
  const model::ModelDatabase db = load_models(o.models);
  if (!db.contains(o.obj_id)) {
    throw InvalidArgument("--obj " + std::to_string(o.obj_id) + ": no such model in " + o.models);
  }
  const Eigen::Isometry3d T_init = io::read_pose_json(o.init);
  registration::TrackParams params;
  params.constant_velocity = o.velocity;
  params.min_score = o.min_score;
  registration::Tracker tracker(registration::make_registration_model(db.at(o.obj_id)), T_init, params);

  std::ofstream csv;
  if (!o.out.empty()) {
    csv.open(o.out);
    if (!csv) throw IoError(o.out, "cannot write the poses file");
    csv << "frame,file,score,redetected,lost,ms,r11,r12,r13,r21,r22,r23,r31,r32,r33,tx_m,ty_m,tz_m\n";
    csv.precision(9);
  }
  const ProgressBar progress("track", static_cast<int>(files.size()), "frames", !o.quiet);
  int redetections = 0, lost = 0;
  double total_ms = 0.0;
  for (std::size_t n = 0; n < files.size(); ++n) {
    const DepthImage depth = io::read_depth(files[n]);
    if (camera.width != depth.width || camera.height != depth.height) {
      throw InvalidArgument(files[n] + ": the depth image is " + std::to_string(depth.width) + "x" +
                            std::to_string(depth.height) + " but the camera " + o.camera + " is " +
                            std::to_string(camera.width) + "x" + std::to_string(camera.height));
    }
    if (!o.rgb.empty()) {  // the tracker uses depth only; a colour frame must still match its depth frame
      const std::string colour = io::matching_color_image(o.rgb, files[n]);
      const ColorImage rgb = io::read_color(colour);
      if (rgb.width != depth.width || rgb.height != depth.height) {
        throw InvalidArgument(colour + ": the colour image is " + std::to_string(rgb.width) + "x" +
                              std::to_string(rgb.height) + " but its depth frame " + files[n] + " is " +
                              std::to_string(depth.width) + "x" + std::to_string(depth.height));
      }
    }
    const registration::TrackStep s = tracker.step(depth, camera);
    redetections += s.redetected ? 1 : 0;
    lost += s.lost ? 1 : 0;
    total_ms += s.total_ms;
    const std::string name = fs::path(files[n]).filename().string();
    progress.clear();
    if (o.json) {
      const nlohmann::json line{{"frame", s.frame},        {"file", name},          {"T_cam_obj", matrix_json(s.T_cam_obj)},
                                {"score", s.score},        {"redetected", s.redetected}, {"lost", s.lost},
                                {"hidden", s.hidden},      {"icp_status", refine::icp_status_name(s.icp.status)},
                                {"icp_ms", s.icp_ms},      {"detect_ms", s.detect_ms}, {"ms", s.total_ms}};
      std::printf("%s\n", line.dump().c_str());
    } else {
      std::printf("%s  score %.3f  re-detected %s%s  %.2f ms  %s\n", name.c_str(), s.score, s.redetected ? "yes" : "no",
                  s.lost ? (s.hidden ? "  lost (hidden)" : "  lost") : "", s.total_ms, pose_text(s.T_cam_obj).c_str());
    }
    std::fflush(stdout);
    if (csv) {
      const Eigen::Matrix3d& R = s.T_cam_obj.linear();
      const Eigen::Vector3d& t = s.T_cam_obj.translation();
      csv << s.frame << ',' << name << ',' << s.score << ',' << (s.redetected ? 1 : 0) << ',' << (s.lost ? 1 : 0) << ','
          << s.total_ms;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) csv << ',' << R(r, c);
      csv << ',' << t.x() << ',' << t.y() << ',' << t.z() << '\n';
    }
    progress.update(static_cast<int>(n + 1));
  }
  if (!o.quiet) {
    std::fprintf(stderr, "track: %zu frames, %d re-detected, %d lost, %.2f ms a frame on average%s%s\n", files.size(),
                 redetections, lost, total_ms / static_cast<double>(files.size()), o.out.empty() ? "" : "; wrote ",
                 o.out.c_str());
  }
}

}  // namespace

void add_track_command(CLI::App& app) {
  auto o = std::make_shared<TrackOptions>();
  CLI::App* cmd = app.add_subcommand(
      "track",
      "Track a known object through a folder of depth frames (in file-name order) from its pose in the\n"
      "first: each frame point-to-plane ICP from the last pose, scored by rendering the model against\n"
      "the depth; when the score drops (or the ICP fails) the frame is searched again by registration.\n"
      "One line per frame on stdout: the pose T_cam_obj (t in metres, R row-major), the score, whether\n"
      "the frame was re-detected, the time; progress on stderr.\n"
      "Example: pose6d track --depth seq/depth --camera ../shared/data/lmo/camera.json \\\n"
      "           --models ../shared/data/lmo --obj 8 --init first_pose.json --out poses.csv");
  cmd->add_option("--depth", o->depth, "folder of 16-bit depth images (PNG or TIFF), tracked in file-name order")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--camera", o->camera, "intrinsics: a BOP camera.json (its size must be the frames')")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--models", o->models,
                  "models: a BOP dataset root or models folder (models_info.json), or a folder of PLY/OBJ meshes in mm")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--obj", o->obj_id, "the tracked object's id among the models")->required();
  cmd->add_option("--init", o->init,
                  "the object's pose in the first frame, T_cam_obj, a JSON file: {\"matrix\": 4x4} or {\"R\": [9], \"t\": [3]}\n"
                  "in metres, or a BOP scene_gt.json entry {\"cam_R_m2c\": [9], \"cam_t_m2c\": [3]} in millimetres")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--rgb", o->rgb,
                  "folder of colour frames with the same names (checked to match the depth frames; the tracker uses depth)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", o->out, "CSV of the poses: frame, file, score, redetected, lost, ms, R row-major, t (metres)");
  cmd->add_flag("--json", o->json, "one JSON object per frame instead of the text line (T_cam_obj as 4x4, metres)");
  cmd->add_flag("--velocity", o->velocity,
                "start each ICP from the constant-velocity prediction (smooth motion) instead of the last pose");
  cmd->add_option("--min-score", o->min_score, "a pose scoring below this is searched again (default 0.5); [0, 1]")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--quiet", o->quiet, "no progress or summary on stderr");
  cmd->callback([o] { run_track(*o); });
}

}  // namespace pose6d::cli
