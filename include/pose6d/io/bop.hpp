#pragma once
// The BOP dataset files (https://bop.felk.cvut.cz, docs/bop_datasets_format.md of the BOP toolkit).
// Units: BOP files hold millimetres; these structs hold metres (converted at this boundary), except
// BopResult, which keeps the CSV's own values so that a file reads and writes back unchanged.
// The conversion shifts the decimal point: 161.68945982 mm reads as the double nearest to
// 0.16168945982 m and writes back as 161.68945982, so a JSON file read and written is unchanged.
//
// Errors: IoError when a file cannot be opened or written, FormatError naming the file and the
// offending entry (image id, 0-based instance index as in BOP's mask names, object id, key, CSV
// line) for malformed content.
// Each reader has a *_from_memory twin that parses the file's text held in memory, with `source`
// in place of the path in its messages. JSON inputs are bounded as json_file.hpp says (128 MiB,
// 10^6 objects and arrays, 10^7 values, 64 levels): beyond that a FormatError, not an exhausted memory.
// Writers produce the layout of the BOP toolkit's save_json (one id per line, ids as string keys,
// keys sorted) with numbers that read back to the same double.
#include <Eigen/Geometry>
#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pose6d/core/camera.hpp"

namespace pose6d::io {

// Rotations in BOP files (cam_R_m2c, cam_R_w2c, symmetry rotations) are accepted when
// max |R^T R - I| <= this and det R > 0. It is loose on purpose: the LM-O ground truth is not
// orthonormal to its 8 decimals, its rotations carry a scale of up to 0.47 % (max |R^T R - I| =
// 0.0094 for the can, object 5), and the BOP toolkit evaluates them as they are. The matrices are
// therefore kept exactly as in the file, not re-orthonormalised (so T.inverse(), which transposes,
// is only as exact as the file).
inline constexpr double kBopRotationTolerance = 0.02;

// scene_camera.json, one entry per image id.
struct SceneCamera {
  CameraIntrinsics camera;                       // from cam_K and depth_scale (width/height 0)
  std::optional<Eigen::Isometry3d> T_cam_world;  // from cam_R_w2c, cam_t_w2c (metres), if present
  std::optional<int> view_level;                 // viewpoint subdivision level of rendered views
};
std::map<int, SceneCamera> read_scene_camera(const std::string& path);
std::map<int, SceneCamera> read_scene_camera_from_memory(std::string_view json_text, const std::string& source);
void write_scene_camera(const std::string& path, const std::map<int, SceneCamera>& cameras);

// scene_gt.json: per image id, the annotated instances in file order.
struct GtPose {
  int obj_id = 0;
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();  // metres
};
std::map<int, std::vector<GtPose>> read_scene_gt(const std::string& path);
std::map<int, std::vector<GtPose>> read_scene_gt_from_memory(std::string_view json_text, const std::string& source);
void write_scene_gt(const std::string& path, const std::map<int, std::vector<GtPose>>& gt);

// scene_gt_info.json: per image id, one entry per scene_gt instance (same order).
struct GtInfo {
  std::array<int, 4> bbox_obj{-1, -1, -1, -1};  // x, y, w, h in pixels (BOP: -1 when empty)
  std::array<int, 4> bbox_visib{-1, -1, -1, -1};
  int px_count_all = 0;      // pixels of the object's silhouette
  int px_count_valid = 0;    // of those, pixels with a depth measurement
  int px_count_visib = 0;    // pixels of the visible part of the silhouette
  double visib_fract = 0.0;  // px_count_visib / px_count_all
};
std::map<int, std::vector<GtInfo>> read_scene_gt_info(const std::string& path);
std::map<int, std::vector<GtInfo>> read_scene_gt_info_from_memory(std::string_view json_text,
                                                                  const std::string& source);
void write_scene_gt_info(const std::string& path, const std::map<int, std::vector<GtInfo>>& info);

// models_info.json: per object id.
struct ContinuousSymmetry {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // as in the file (BOP's are unit vectors)
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // a point on the axis, metres
};
struct ModelInfo {
  double diameter = 0.0;                               // metres
  Eigen::Vector3d min = Eigen::Vector3d::Zero();       // bounding box corner, metres
  Eigen::Vector3d size = Eigen::Vector3d::Zero();      // bounding box extent, metres
  std::vector<Eigen::Isometry3d> symmetries_discrete;  // model-frame transforms, metres
  std::vector<ContinuousSymmetry> symmetries_continuous;
};
std::map<int, ModelInfo> read_models_info(const std::string& path);
std::map<int, ModelInfo> read_models_info_from_memory(std::string_view json_text, const std::string& source);
void write_models_info(const std::string& path, const std::map<int, ModelInfo>& info);

// test_targets_bop19.json: the instances a method is evaluated on, in file order.
struct Target {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;
  int inst_count = 0;  // how many instances of obj_id in that image are targets
};
std::vector<Target> read_targets(const std::string& path);
std::vector<Target> read_targets_from_memory(std::string_view json_text, const std::string& source);
void write_targets(const std::string& path, const std::vector<Target>& targets);

// One row of a BOP results CSV: scene_id,im_id,obj_id,score,R,t,time (R row-major, t in mm,
// time in seconds per image, -1 when unknown).
struct BopResult {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;
  double score = 1.0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_mm = Eigen::Vector3d::Zero();
  double time_s = -1.0;

  Eigen::Isometry3d T_cam_obj() const;  // metres, converted exactly in decimal (io/units.hpp)
};
// Like the BOP toolkit's load_bop_results, the header line "scene_id,im_id,obj_id,score,R,t,time"
// is optional: the first non-blank line is skipped when it is the header, is a FormatError when it
// starts with a letter but is not the header, and is a result row otherwise. Blank lines are
// skipped, Windows line ends accepted, fields and values may carry surrounding whitespace.
// R is not checked to be a rotation (the file is a method's output; evaluation judges it).
// Throws FormatError naming the file, the 1-based line and the field of a malformed row (wrong
// field count, wrong number of values, a non-number, a non-finite value).
std::vector<BopResult> read_results_csv(const std::string& path);
std::vector<BopResult> read_results_csv_from_memory(std::string_view csv_text, const std::string& source);
// Writes the header and one row per result. Numbers are written in the shortest form that reads
// back to the same double, so read -> write -> read is exact. Throws InvalidArgument, before
// creating the file, for a result holding a non-finite number.
void write_results_csv(const std::string& path, const std::vector<BopResult>& results);

// A BOP dataset folder: DIR/camera.json, DIR/models[_eval]/, DIR/<split>/<scene 6 digits>/...
// Ids are written with 6-digit zero padding; a negative id is an InvalidArgument.
struct BopDataset {
  std::string root;
  explicit BopDataset(std::string root_dir);  // throws IoError if root is not a folder

  std::string camera_path() const;                                      // root/camera.json
  std::string targets_path() const;                                     // root/test_targets_bop19.json
  std::string models_dir(bool eval = false) const;                      // root/models or root/models_eval
  std::string models_info_path(bool eval = false) const;                // .../models_info.json
  std::string model_path(int obj_id, bool eval = false) const;          // .../obj_000001.ply
  std::string scene_dir(const std::string& split, int scene_id) const;  // root/test/000002
  std::string scene_camera_path(const std::string& split, int scene_id) const;
  std::string scene_gt_path(const std::string& split, int scene_id) const;
  std::string scene_gt_info_path(const std::string& split, int scene_id) const;
  std::string image_path(const std::string& split, int scene_id, const std::string& kind, int im_id,
                         const std::string& ext = ".png") const;  // kind = depth, rgb, gray, ...
  // The mask of instance gt_index (its position in scene_gt.json) of image im_id:
  // .../mask_visib/000003_000001.png (visible part) or .../mask/... (whole silhouette).
  std::string mask_path(const std::string& split, int scene_id, int im_id, int gt_index, bool visible = true) const;

  // Listings, sorted. Throw IoError when the folder listed does not exist.
  std::vector<std::string> splits() const;  // sub-folders of root holding 6-digit scene folders
  std::vector<int> scene_ids(const std::string& split) const;
  std::vector<int> model_ids(bool eval = false) const;  // from the obj_XXXXXX.ply file names
};

}  // namespace pose6d::io
