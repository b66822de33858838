// The 6D rotation head of [Zhou19] (src/learn/rotation_6d.hpp): Gram-Schmidt gives a rotation for
// any six numbers, and the symmetry-aware loss costs nothing for a pose that looks the same as the
// truth (every symmetry transform of each primitive, the cylinders' discretised turns included) and
// what a 10-degree error costs otherwise (4 (1 - cos 10 degrees), computed here from the angle).
#include <gtest/gtest.h>

#include <cmath>

#include "learn_fixtures.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/learn/pose_metrics.hpp"
#include "pose6d/learn/primitive_samples.hpp"
#include "rotation_6d.hpp"

using namespace pose6d;
using namespace pose6d::learn;
namespace pn = pose6d::learn::detail;

namespace {

torch::Tensor matrix_tensor(const Eigen::Matrix3d& R) {
  torch::Tensor t = torch::empty({3, 3}, torch::kFloat32);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t[r][c] = static_cast<float>(R(r, c));
  }
  return t;
}

// The loss of one sample, its symmetries as training.cpp lays them out (the identity first); squared
// (l2) unless asked.
double loss_of(const Eigen::Matrix3d& R_pred, const Eigen::Matrix3d& R_gt, const LossSymmetries& l,
               bool squared = true) {
  std::vector<torch::Tensor> s;
  for (const Eigen::Matrix3d& S : l.rotations) s.push_back(matrix_tensor(S));
  return pn::symmetric_rotation_loss(matrix_tensor(R_pred).unsqueeze(0), matrix_tensor(R_gt).unsqueeze(0),
                                     torch::stack(s).unsqueeze(0), matrix_tensor(l.compared).unsqueeze(0), squared)
      .item<double>();
}

}  // namespace

TEST(Rotation6d, GramSchmidtGivesARotationForRandomInputs) {
  torch::manual_seed(11);
  const torch::Tensor values = 3.0 * torch::randn({1000, 6}, torch::kFloat64);
  const torch::Tensor R = pn::rotation_from_6d(values);
  ASSERT_EQ(R.sizes(), (std::vector<std::int64_t>{1000, 3, 3}));
  const torch::Tensor eye = torch::eye(3, torch::kFloat64).expand({1000, 3, 3});
  EXPECT_LT((torch::matmul(R.transpose(1, 2), R) - eye).abs().max().item<double>(), 1e-12);
  EXPECT_LT((torch::det(R) - 1.0).abs().max().item<double>(), 1e-12);
  // The z column is a1's direction, the x column lies in the plane of a1 and a2 on a2's side.
  const torch::Tensor a1 = values.slice(1, 0, 3), a2 = values.slice(1, 3, 6);
  const torch::Tensor x = R.select(2, 0), y = R.select(2, 1), z = R.select(2, 2);
  EXPECT_LT((z - a1 / a1.norm(2, 1, true)).abs().max().item<double>(), 1e-12);
  EXPECT_LT((y * a2).sum(1).abs().max().item<double>(), 1e-9);
  EXPECT_GT((x * a2).sum(1).min().item<double>(), 0.0);
  // A rotation's z and x columns give that rotation back.
  const Eigen::Matrix3d Q = rotation_from_euler_xyz({0.3, -0.7, 1.1});
  const torch::Tensor q = torch::tensor({Q(0, 2), Q(1, 2), Q(2, 2), Q(0, 0), Q(1, 0), Q(2, 0)}, torch::kFloat64);
  const torch::Tensor back = pn::rotation_from_6d(q.unsqueeze(0))[0];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(back[r][c].item<double>(), Q(r, c), 1e-12);
  }
  EXPECT_THROW(pn::rotation_from_6d(torch::zeros({2, 3})), InvalidArgument);
}

TEST(Rotation6d, TheLossIsZeroForEverySymmetricPoseAndCostsA10DegreeError) {
  const SampleSet set = make_primitive_samples(test::small(), Split::train, 14);
  std::vector<const PrimitiveSample*> per_class(7, nullptr);
  for (const PrimitiveSample& s : set.samples) {
    if (!per_class[static_cast<std::size_t>(s.label)]) per_class[static_cast<std::size_t>(s.label)] = &s;
  }
  const double ten = 10.0 * M_PI / 180.0;
  const double expected = 4.0 * (1.0 - std::cos(ten));  // ||R - R Rx(10 deg)||_F^2 = 2 (3 - trace)
  for (const PrimitiveSample* s : per_class) {
    ASSERT_NE(s, nullptr);
    ASSERT_TRUE(s->model);
    const model::ObjectModel& m = *s->model;
    SCOPED_TRACE(m.name);
    const LossSymmetries l = loss_symmetries(m);
    const Eigen::Matrix3d R_gt = s->T_world_obj().linear();
    // Every transform the rotation error minimises over (the cylinders' 315 turns about the axis,
    // their flips, the cuboids' half turns, the cube's 24) costs zero, to float rounding.
    ASSERT_GE(m.symmetry_transforms.size(), 1u);
    for (const Eigen::Isometry3d& S : m.symmetry_transforms) {
      ASSERT_LT(loss_of(R_gt * S.linear(), R_gt, l), 1e-5);
    }
    // A tilt of 10 degrees about the model's x axis (which tilts a cylinder's axis too) is no
    // symmetry of any primitive: it costs 4 (1 - cos 10 degrees), the nearest symmetry being the identity.
    const Eigen::Matrix3d off = R_gt * Eigen::AngleAxisd(ten, Eigen::Vector3d::UnitX()).toRotationMatrix();
    EXPECT_NEAR(loss_of(off, R_gt, l), expected, 1e-4);
    EXPECT_GT(loss_of(off, R_gt, l), 0.05);
    // The l1 form is its square root, and still about zero for a symmetric pose.
    EXPECT_NEAR(loss_of(off, R_gt, l, false), std::sqrt(expected), 1e-4);
    EXPECT_LT(loss_of(R_gt * m.symmetry_transforms.back().linear(), R_gt, l, false), 1e-2);
  }
  // The cylinder's turn about its own axis is free even off the discretisation's steps.
  const model::ObjectModel& cylinder = *per_class[2]->model;
  ASSERT_FALSE(cylinder.symmetries.continuous.empty());
  const Eigen::Matrix3d R_gt = per_class[2]->T_world_obj().linear();
  EXPECT_LT(loss_of(R_gt * Eigen::AngleAxisd(0.123, Eigen::Vector3d::UnitZ()).toRotationMatrix(), R_gt,
                    loss_symmetries(cylinder)),
            1e-6);
  // A cube's turn by 90 degrees is free, a cuboid's is not.
  const auto quarter = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT(loss_of(R_gt * quarter, R_gt, loss_symmetries(*per_class[0]->model)), 1e-6);
  EXPECT_NEAR(loss_of(R_gt * quarter, R_gt, loss_symmetries(*per_class[1]->model)), 4.0, 1e-4);
}
