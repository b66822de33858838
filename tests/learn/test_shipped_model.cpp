// The shipped model (models/pointnet, docs/learn.md "The shipped model") loads, takes what it says,
// and on fresh samples of every class (a seed its training never used) reaches the accuracy,
// translation error, rotation error and sign accuracy docs/learn.md states for it, within a small
// margin. The errors are computed here from the samples' ground truth with this file's own formulas
// (the angle of R_est^T R_gt S minimised over the model's symmetry transforms; psi of Rx Ry Rz), not
// by the training code.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "pose6d/learn/pointnet_method.hpp"
#include "pose6d/learn/primitive_samples.hpp"

using namespace pose6d::learn;

namespace {
// docs/learn.md "The shipped model": measured on the training seed's test splits (700 frames for
// the classifier, 350 for the pose networks).
constexpr double kDocumentedAccuracy = 0.944;  // the classifier of per-point width 32
constexpr double kDocumentedTranslationError_m = 0.01047;
constexpr double kDocumentedRotationError_deg = 19.05;  // psi's sign from the truth; the rotation network of per-point width 24
constexpr double kDocumentedSignAccuracy = 0.872;  // the sign network of per-point width 16
// 350 fresh samples (50 a class). Margins of about three standard errors of each figure there:
// the accuracy's is about 0.013 (at 0.94); the mean translation error's about 0.04 cm (errors of about 0.8 cm
// spread); the mean rotation error's about 1.2 degrees (spread about 22 degrees); the sign
// accuracy's about 0.022 at 0.86 (some 250 samples with a defined sign; the margin is 2.7 of them,
// which the sign network of width 8, 0.804 here, does not reach).
constexpr double kAccuracyMargin = 0.04;
constexpr double kTranslationMargin_m = 0.0015;
constexpr double kRotationMargin_deg = 4.0;
constexpr double kSignMargin = 0.06;
constexpr int kFrames = 350;

double degrees(double rad) { return rad * 180.0 / M_PI; }

// The smallest angle between R_est and R_gt S over the model's symmetry transforms S.
double symmetric_angle_deg(const Eigen::Matrix3d& R_est, const Eigen::Matrix3d& R_gt, const pose6d::model::ObjectModel& m) {
  double best = M_PI;
  for (const Eigen::Isometry3d& S : m.symmetry_transforms) {
    const Eigen::Matrix3d D = R_est.transpose() * R_gt * S.linear();
    const double c = std::clamp((D.trace() - 1.0) / 2.0, -1.0, 1.0);
    best = std::min(best, std::acos(c));
  }
  return degrees(best);
}
}  // namespace

TEST(ShippedModel, LoadsAndReachesItsDocumentedFiguresOnFreshSamplesOfEveryClass) {
  const PointNetModel model = PointNetModel::load(default_model_dir());
  ASSERT_EQ(model.points(), 128);
  ASSERT_EQ(model.classifier.config().classes, 7);
  ASSERT_EQ(model.rotation.config().rotation_head, RotationHead::euler);
  SampleSourceParams data;
  data.points = model.points();
  data.seed = 20261218;  // not a seed of the training (1) or of its splits
  const SampleSet set = make_primitive_samples(data, Split::test, kFrames);
  ASSERT_GE(set.samples.size(), static_cast<std::size_t>(kFrames - 10));
  std::vector<ObjectPoints> objects;
  std::vector<int> truth;
  for (const PrimitiveSample& s : set.samples) {
    objects.push_back(s.points);
    truth.push_back(s.label);
  }
  const std::vector<ClassPrediction> predicted = model.classifier.classify(objects);
  // The pose networks with the true class, as their documented figures are measured.
  const std::vector<PoseOutput> translation = model.translation.predict(objects, truth);
  const std::vector<PoseOutput> rotation = model.rotation.predict(objects, truth);
  const std::vector<PoseOutput> sign = model.sign.predict(objects, truth);
  std::array<int, 7> seen{}, right{};
  double correct = 0, error_m = 0, error_deg = 0, sign_right = 0, sign_defined = 0;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const PrimitiveSample& s = set.samples[i];
    const auto c = static_cast<std::size_t>(truth[i]);
    ++seen[c];
    if (predicted[i].label == truth[i]) ++right[c], correct += 1;
    error_m += (translation[i].translation_m - s.T_cam_obj.translation()).norm();
    // psi of R = Rx(phi) Ry(theta) Rz(psi): R(0,1) = -cos(theta) sin(psi), R(0,0) = cos(theta) cos(psi).
    const Eigen::Matrix3d R_world_obj = s.T_world_obj().linear();
    const double psi = std::atan2(-R_world_obj(0, 1), R_world_obj(0, 0));
    // The rotation network's (phi, theta, |psi|) with psi's true sign, in the world of the samples.
    const Eigen::Vector3d e = rotation[i].euler_rad;
    const double psi_est = std::copysign(std::abs(e.z()), psi);
    const Eigen::Matrix3d R_est = (Eigen::AngleAxisd(e.x(), Eigen::Vector3d::UnitX()) *
                                   Eigen::AngleAxisd(e.y(), Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(psi_est, Eigen::Vector3d::UnitZ()))
                                      .toRotationMatrix();
    error_deg += symmetric_angle_deg(R_est, R_world_obj, *s.model);
    // The sign means something only without a continuous symmetry (the cylinders have one).
    const bool defined = s.model->symmetries.continuous.empty();
    if (defined) {
      sign_defined += 1;
      if ((sign[i].psi_positive >= 0.5) == (psi > 0)) sign_right += 1;
    }
  }
  for (std::size_t c = 0; c < seen.size(); ++c) {
    EXPECT_GE(seen[c], 45) << "class " << c;     // every class is in the fresh set
    EXPECT_GT(right[c], 0) << "class " << c;     // and recognised at least sometimes
  }
  const auto n = static_cast<double>(objects.size());
  EXPECT_GE(correct / n, kDocumentedAccuracy - kAccuracyMargin) << "accuracy";
  EXPECT_LE(error_m / n, kDocumentedTranslationError_m + kTranslationMargin_m) << "translation error, m";
  EXPECT_LE(error_deg / n, kDocumentedRotationError_deg + kRotationMargin_deg) << "rotation error, degrees";
  EXPECT_GE(sign_right / sign_defined, kDocumentedSignAccuracy - kSignMargin) << "sign accuracy";
  RecordProperty("accuracy", std::to_string(correct / n));
  RecordProperty("translation_cm", std::to_string(100.0 * error_m / n));
  RecordProperty("rotation_deg", std::to_string(error_deg / n));
  RecordProperty("sign_accuracy", std::to_string(sign_right / sign_defined));
  std::printf("shipped model on %zu fresh samples: accuracy %.4f, translation %.3f cm, rotation %.2f deg, sign %.4f\n",
              objects.size(), correct / n, 100.0 * error_m / n, error_deg / n, sign_right / sign_defined);
}
