// The ICP refinement of a primitive's pose (learn/refine_pose.hpp) on freshly synthesised samples of
// every class (learn/primitive_samples.hpp, with their full-resolution clusters): from the truth
// turned by a few degrees and moved by 1 cm it comes back, and a start with psi's sign flipped is
// repaired. The errors are computed here against the samples' ground truth (rotation modulo the
// model's symmetries, pose_metrics.hpp; translation as the distance of the origins), not from the
// refiner's own residuals. Bad input gives a clear error; the pointnet method's `icp` option is
// parsed and checked.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/estimate/estimator.hpp"
#include "pose6d/learn/pointnet_method.hpp"
#include "pose6d/learn/pose_metrics.hpp"
#include "pose6d/learn/primitive_samples.hpp"
#include "pose6d/learn/refine_pose.hpp"
#include "pose6d/synth/scene_layout.hpp"

using namespace pose6d;
using namespace pose6d::learn;

namespace {

constexpr double kDeg = M_PI / 180.0;
const PoseRefineParams kDefaults;  // named: GCC 12 warns (falsely) of a default-argument temporary

// Two frames of each class (frame i shows class i mod 7), with their clusters.
const SampleSet& samples() {
  static const SampleSet set = [] {
    SampleSourceParams p;
    p.points = 128;
    p.seed = 4242;  // not a seed of the shipped model's training (1)
    p.keep_cluster = true;
    p.threads = 2;
    return make_primitive_samples(p, Split::test, 14);
  }();
  return set;
}

double rotation_error_deg(const Eigen::Isometry3d& T, const PrimitiveSample& s) {
  return rotation_error_rad(T.linear(), s.T_cam_obj.linear(), *s.model) / kDeg;
}

double translation_error_m(const Eigen::Isometry3d& T, const PrimitiveSample& s) {
  return (T.translation() - s.T_cam_obj.translation()).norm();
}

PointCloud cloud_of(std::size_t n) {
  PointCloud c;
  c.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    c.x[i] = 0.01f * static_cast<float>(i % 5);
    c.y[i] = 0.01f * static_cast<float>(i / 5);
    c.z[i] = 0.8f;
  }
  return c;
}

}  // namespace

TEST(RefinePose, SamplesKeepTheirWholeClusterWhenAsked) {
  const SampleSet& set = samples();
  ASSERT_EQ(set.samples.size(), 14u);
  for (const PrimitiveSample& s : set.samples) {
    // The cluster is every point the preprocessing kept, more than the 128 the networks take,
    // and it lies around the object: its centroid is the sample's (which FPS's points share).
    EXPECT_GT(s.cluster.size(), 128u);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < s.cluster.size(); ++i) c += Eigen::Vector3d(s.cluster.x[i], s.cluster.y[i], s.cluster.z[i]);
    c /= static_cast<double>(s.cluster.size());
    EXPECT_LT((c - s.T_cam_obj.translation()).norm(), 0.1);
  }
  SampleSourceParams p;
  p.points = 128;
  p.seed = 4242;
  EXPECT_TRUE(make_primitive_samples(p, Split::test, 1).samples.front().cluster.empty());
}

TEST(RefinePose, ComesBackFromAFewDegreesAndOneCentimetreForEveryClass) {
  const SampleSet& set = samples();
  // A start this close needs no search: the start alone, its size measured (the default search
  // may pick a near-symmetric alternative instead, a cuboid turned 90 degrees about its length
  // when its width and height nearly agree: docs/learn.md "ICP refinement").
  double sum_t = 0.0;
  // Observed points to the model: from this close start the default model_to_scene pairing moved
  // an I-beam 1.8 cm and a cuboid 8 mm off (image 10 and 8 of this set: the size rounds on a
  // partial pairing; docs/learn.md "Not done yet"), this one stays within the bounds below.
  PoseRefineParams local = kDefaults;
  local.face_starts = false;
  local.start_offset_steps = 0;
  local.association = IcpAssociation::scene_to_model;
  for (const PrimitiveSample& s : set.samples) {
    // 6 degrees about a skew axis, 1 cm along another.
    Eigen::Isometry3d start = s.T_cam_obj;
    start.linear() = s.T_cam_obj.linear() * Eigen::AngleAxisd(6 * kDeg, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix();
    start.translation() += 0.01 * Eigen::Vector3d(2, -1, 1).normalized();
    ASSERT_GT(rotation_error_deg(start, s), 4.0);
    const RefinedPose r = refine_primitive_pose(s.cluster, s.label, {start}, local);
    const std::string what = std::string(synth::primitive_name(synth::kPrimitiveKinds[static_cast<std::size_t>(s.label)])) +
                             " image " + std::to_string(s.image);
    EXPECT_LT(rotation_error_deg(r.T_cam_obj, s), 3.0) << what;
    // The origin comes back nearer than it started; how near depends on the size found for the
    // extents the view hides (the mean below).
    const double t_error = translation_error_m(r.T_cam_obj, s);
    EXPECT_LT(t_error, 0.008) << what;
    sum_t += t_error;
    // The convergence is reported: steps taken, a residual at the sensor's noise, most points fit.
    EXPECT_GT(r.iterations, 0) << what;
    EXPECT_GT(r.rms_m, 0.0) << what;
    EXPECT_LT(r.rms_m, 0.004) << what;
    EXPECT_GT(r.fit_fraction, 0.7) << what;
    EXPECT_GT(r.fits, 1) << what;  // the start's fit, then the size rounds'
  }
  EXPECT_LT(sum_t / static_cast<double>(set.samples.size()), 0.004);
}

TEST(RefinePose, RepairsAStartWithPsisSignFlipped) {
  // Two cuboids: psi's sign is defined (only the half turn about z maps it onto itself).
  const Eigen::Matrix3d R_cam_world = synth::single_top_view_world_from_camera().linear().transpose();
  int tried = 0;
  for (const PrimitiveSample& s : samples().samples) {
    if (synth::kPrimitiveKinds[static_cast<std::size_t>(s.label)] != synth::PrimitiveKind::two_cuboids) continue;
    const EulerXYZ e = euler_xyz_from_rotation(s.T_world_obj().linear());
    if (std::abs(e.psi) < 15 * kDeg) continue;  // a flip of a small psi is no test
    ++tried;
    // pointnet_starts flips psi of the networks' world: its second start is R(phi, theta, -psi).
    const std::vector<Eigen::Isometry3d> starts = pointnet_starts(s.T_cam_obj, R_cam_world, true);
    ASSERT_EQ(starts.size(), 2u);
    const EulerXYZ f = euler_xyz_from_rotation(R_cam_world.transpose() * starts[1].linear());
    EXPECT_NEAR(f.psi, -e.psi, 1e-9);
    EXPECT_NEAR(f.phi, e.phi, 1e-9);
    EXPECT_NEAR(f.theta, e.theta, 1e-9);
    const double flipped_error = rotation_error_deg(starts[1], s);
    ASSERT_GT(flipped_error, 25.0);
    // Only the flipped start given: the multi-start fit finds the right side.
    const RefinedPose r = refine_primitive_pose(s.cluster, s.label, {starts[1]}, kDefaults);
    EXPECT_LT(rotation_error_deg(r.T_cam_obj, s), 3.0) << "from " << flipped_error << " degrees";
    EXPECT_LT(translation_error_m(r.T_cam_obj, s), 0.006);
  }
  EXPECT_GT(tried, 0);
  // No second start where the sign means nothing.
  EXPECT_EQ(pointnet_starts(Eigen::Isometry3d::Identity(), R_cam_world, false).size(), 1u);
  EXPECT_FALSE(primitive_psi_sign_defined(2));  // cylinder
  EXPECT_FALSE(primitive_psi_sign_defined(5));  // two cylinders
  EXPECT_TRUE(primitive_psi_sign_defined(4));   // two cuboids
}

TEST(RefinePose, BadInputGivesAClearError) {
  const PrimitiveSample& s = samples().samples.front();
  const auto message = [](auto&& f) {
    try {
      f();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { refine_primitive_pose(cloud_of(10), 0, {s.T_cam_obj}, kDefaults); }).find("has 10 valid points"),
            std::string::npos);
  EXPECT_NE(message([&] { refine_primitive_pose(s.cluster, 7, {s.T_cam_obj}, kDefaults); }).find("class label 7"), std::string::npos);
  EXPECT_NE(message([&] { refine_primitive_pose(s.cluster, -1, {s.T_cam_obj}, kDefaults); }).find("class label -1"), std::string::npos);
  EXPECT_NE(message([&] { refine_primitive_pose(s.cluster, 0, {}, kDefaults); }).find("no start pose"), std::string::npos);
  Eigen::Isometry3d scaled = s.T_cam_obj;
  scaled.linear() *= 2.0;
  EXPECT_NE(message([&] { refine_primitive_pose(s.cluster, 0, {s.T_cam_obj, scaled}, kDefaults); }).find("start 1 is not a finite rigid"),
            std::string::npos);
  PoseRefineParams p;
  p.finalists = 0;
  EXPECT_NE(message([&] { p.validate(); }).find("PoseRefineParams.finalists"), std::string::npos);
  p = kDefaults;
  p.inlier_distance_m = 0.0;
  EXPECT_NE(message([&] { p.validate(); }).find("PoseRefineParams.inlier_distance_m"), std::string::npos);
  p = kDefaults;
  p.start_offset_steps = 4;
  EXPECT_NE(message([&] { p.validate(); }).find("PoseRefineParams.start_offset_steps"), std::string::npos);
  p = kDefaults;
  p.coarse_icp.levels.clear();
  EXPECT_NE(message([&] { p.validate(); }).find("IcpParams"), std::string::npos);
  EXPECT_NO_THROW(kDefaults.validate());
  EXPECT_NE(message([] { middle_shape(9); }).find("class label 9"), std::string::npos);
}

TEST(RefinePose, ThePointnetMethodsIcpOptionIsParsedAndChecked) {
  register_pointnet_method();
  const estimate::MethodInfo m = pointnet_method();
  bool found = false;
  for (const estimate::ParamSpec& p : m.params) {
    if (p.name != "icp") continue;
    found = true;
    EXPECT_EQ(p.default_value, "on");
    EXPECT_EQ(p.choices, (std::vector<std::string>{"on", "off"}));
  }
  EXPECT_TRUE(found);
  try {
    estimate::make_estimator("pointnet", {{"icp", "maybe"}});
    ADD_FAILURE() << "icp=maybe accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("icp must be on or off, got 'maybe'"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(estimate::make_estimator("pointnet", {{"icp", "off"}}));
  EXPECT_NO_THROW(estimate::make_estimator("pointnet", {{"icp", "on"}}));
  PointNetParams p;
  EXPECT_TRUE(p.icp);  // on by default
  p.refine.max_points = 5;
  EXPECT_THROW(p.validate(), InvalidArgument);
  p.icp = false;  // the refinement's parameters do not matter when it is off
  EXPECT_NO_THROW(p.validate());
}
