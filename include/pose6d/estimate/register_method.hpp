#pragma once
// Registration as an Estimator: method "register" (known objects by their models, whatever way they
// lie): point-pair-feature hypotheses refined by point-to-plane ICP for every model of the database
// (registration/register_object.hpp).
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "pose6d/estimate/estimator.hpp"
#include "pose6d/registration/ppf_cache.hpp"
#include "pose6d/registration/register_object.hpp"

namespace pose6d::estimate {

struct RegisterMethodParams {
  registration::RegistrationModelParams model;  // the point-pair table's sampling and quantisation
  registration::SceneParams scene;              // the frame's normals, its planes left out of the PPF search
  registration::RegisterParams search;          // voting, clustering, ICP, instances, the hypotheses' source
  // SIFT hypotheses (search.hypotheses sift or both): the textured models' keypoints (cached beside
  // the tables) and the frame's (its colour image).
  registration::SiftModelParams sift_model;
  registration::SiftFrameParams sift_frame;
  std::set<int> objects;                        // the object ids searched; empty = every model
  // The disk cache of the model side (registration/ppf_cache.hpp); "" (the default) = none. `pose6d
  // estimate` and `pose6d register` put it next to the models when that folder is writable.
  registration::ModelCache cache;
  // Throws InvalidArgument naming the struct and field (the parts' own validate()).
  void validate() const;
};

// The method's name, summary and parameters (sampling, distance_step, angle_step, reference_step,
// reference_voxel, peaks, peak_fraction, neighbour_margin, planes, refine_hypotheses, instances,
// min_score, verify, hypotheses, sift_views, sift_ratio, objects, threads, cache).
MethodInfo register_method();

// RegisterMethodParams from named values (defaults for the others). Throws InvalidArgument naming
// the parameter for a bad value.
RegisterMethodParams register_params(const ParamValues& values);

class RegisterEstimator : public Estimator {
 public:
  // Builds every searched model's point-pair table once (or reads it from params.cache, rebuilding
  // a stale or corrupt file: model_reports() says which, with the warnings). Throws InvalidArgument for a null or empty
  // database, an object id of `objects` it does not hold, a point model (no faces) whose normals cannot
  // be had (registration's message names it) or bad params.
  RegisterEstimator(std::shared_ptr<const model::ModelDatabase> models, const RegisterMethodParams& params = {});
  const std::string& name() const override;
  // Every searched object's best pose (or RegisterParams::instances of them) with its score, box
  // (the model's), ICP pairs and covariance; the search region (roi, mask) restricts the
  // point-pair hypotheses' scene points. Timings: "scene" (cloud and normals, and the colour's SIFT
  // keypoints) and "obj_<id>" per object. With hypotheses sift or both, a frame without colour (or
  // a cloud frame) is an InvalidArgument saying so.
  EstimateResult estimate(const Frame& frame) override;
  const RegisterMethodParams& params() const { return params_; }
  // One per searched model: built, loaded from the cache or rebuilt (and why), in milliseconds (the
  // point-pair tables; the SIFT keypoints' reports are in warnings() when they have one).
  const std::vector<registration::CachedModelReport>& model_reports() const { return model_reports_; }
  // The model reports' warnings (a cache file rebuilt, or one that could not be written).
  std::vector<std::string> warnings() const override;
  // True only for hypotheses sift or both: point-pair hypotheses use the depth alone.
  bool reads_color() const override;

 private:
  std::shared_ptr<const model::ModelDatabase> models_;
  RegisterMethodParams params_;
  std::vector<registration::RegistrationModel> registration_models_;
  std::vector<registration::CachedModelReport> model_reports_;
  std::vector<registration::CachedModelReport> sift_reports_;
};

}  // namespace pose6d::estimate
