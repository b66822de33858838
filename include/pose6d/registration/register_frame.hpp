#pragma once
// Every known object in one frame, from a models folder: what `pose6d register` does, in the
// library so that the CLI only parses, calls and prints. The model side of each object is built
// once (or read from the disk cache, ppf_cache.hpp), the scene side once per frame, and every
// object is registered in it (register_object.hpp).
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/core/point_cloud.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/registration/ppf_cache.hpp"
#include "pose6d/registration/register_object.hpp"
#include "pose6d/registration/sift_cache.hpp"

namespace pose6d::registration {

// The models of a folder: a BOP dataset root or models folder (it has models/ or
// models_info.json: model::load_bop_models, millimetres) or a folder of meshes or point clouds
// (PLY/OBJ/PCD: model::load_model_directory at `scale` metres per file unit; point clouds without
// faces are point models, their normals estimated when the file has none). Throws what the
// loaders throw (a folder with no readable model names it, a bad file names the file).
model::ModelDatabase load_models_folder(const std::string& dir, double scale = 0.001);

// Where the disk cache of a models folder goes by default: `<models folder>/pose6d_cache` (for a
// BOP dataset root, `<root>/models/pose6d_cache`) when it exists or can be created and written;
// "" when the folder is read-only: without its owner's write permission (e.g. ../shared/data, which
// even root must not write into: give a cache folder of your own), or where no file can be made.
std::string default_model_cache_dir(const std::string& models_dir);

// The model side of the searched objects, built or loaded once.
struct PreparedModels {
  std::vector<RegistrationModel> models;     // in id order
  std::vector<CachedModelReport> reports;    // one per model: built, loaded, rebuilt (with its warning)
  // One per model when SIFT keypoints were asked for (prepare_models' `sift`): their cache's outcome;
  // a model without vertex colours is not_cached with a warning that it gets no SIFT hypotheses.
  std::vector<CachedModelReport> sift_reports;
  double ms = 0.0;                           // all of them, milliseconds
};

// The registration models of `database`'s objects (only `objects` when not empty: an id it does
// not hold is an InvalidArgument naming the id and the known ones), through `cache`; with `sift`,
// also each textured model's SIFT keypoints (cached_sift_model, the same cache folder). Throws what
// cached_registration_model and cached_sift_model throw.
PreparedModels prepare_models(const model::ModelDatabase& database, const std::set<int>& objects,
                              const RegistrationModelParams& params, const ModelCache& cache = {},
                              const SiftModelParams* sift = nullptr);

struct RegisterFrameParams {
  SceneParams scene;       // the frame's normals
  RegisterParams search;   // voting, clustering, ICP, instances, min_score, the hypotheses' source
  SiftFrameParams sift;    // the frame's SIFT keypoints (with a colour image)
  // Throws InvalidArgument naming the struct and field (the parts' own validate()).
  void validate() const;
};

// One object's search in the frame.
struct ObjectSearch {
  int obj_id = 0;
  RegisterStats stats;    // PPF scene, match, refine, verify times and counts
  double total_ms = 0.0;  // register_object for this object
};

struct FoundPose {
  int obj_id = 0;
  ObjectPose pose;  // T_cam_obj, score, votes, ICP report with covariance
};

struct FrameRegistration {
  std::vector<FoundPose> found;        // every object's kept poses, highest score first
  std::vector<ObjectSearch> searches;  // one per model, in id order
  double scene_ms = 0.0;               // the frame's cloud and normals (make_registration_scene), its SIFT keypoints
  double total_ms = 0.0;               // scene and every object
};

// Every prepared model registered in a depth frame (raw units, camera.depth_scale millimetres per
// unit: any BOP depth_scale, 0.1 mm included), or in a cloud (camera frame, metres). `color` (the
// frame's colour registered to the depth) is needed for search.hypotheses sift or both; its SIFT
// keypoints are found once for every object. Throws InvalidArgument for bad params, an empty depth
// or one not of the camera's size, a cloud without a valid point, a colour image not of the depth's
// size, and SIFT hypotheses without a colour image (naming it).
FrameRegistration register_frame(const PreparedModels& models, const DepthImage& depth, const CameraIntrinsics& camera,
                                 const RegisterFrameParams& params = {}, const ColorImage* color = nullptr);
FrameRegistration register_frame(const PreparedModels& models, const PointCloud& cloud,
                                 const RegisterFrameParams& params = {});

// The found poses' outlines drawn on `image` (the frame's colour, or io::depth_to_grey of its depth;
// the camera's size): each model rendered alone at its pose by the synth stage's renderer (a point
// model: its points projected, 3x3 pixels each), the silhouette's border 2 px wide in
// io::object_colour(k) for the k-th found pose, and its origin marked. Throws InvalidArgument for an
// image not of the camera's size or a found object the database does not hold.
void draw_pose_outlines(ColorImage& image, const CameraIntrinsics& camera, const model::ModelDatabase& database,
                        const std::vector<FoundPose>& found);

}  // namespace pose6d::registration
