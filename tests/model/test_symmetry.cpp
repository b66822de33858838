// The symmetry transformations of bop_toolkit_lib/misc.py get_symmetry_transformations.
#include <gtest/gtest.h>

#include <cmath>

#include "pose6d/core/error.hpp"
#include "pose6d/model/symmetry.hpp"
#include "pose6d/io/bop.hpp"
#include "test_support.hpp"

namespace pose6d::model {
namespace {

Eigen::Isometry3d rotation_about(const Eigen::Vector3d& axis, double angle) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return T;
}

TEST(Symmetry, NoSymmetryIsTheIdentityAlone) {
  const auto S = symmetry_transformations(io::ModelInfo{});
  ASSERT_EQ(S.size(), 1u);
  EXPECT_TRUE(S[0].matrix().isIdentity(0.0));
}

TEST(Symmetry, DiscreteSymmetriesFollowTheIdentityInFileOrder) {
  io::ModelInfo info;
  info.symmetries_discrete = {rotation_about(Eigen::Vector3d::UnitZ(), M_PI),
                              rotation_about(Eigen::Vector3d::UnitX(), M_PI)};
  info.symmetries_discrete[1].translation() = Eigen::Vector3d(0.001, 0.0, 0.0);
  const auto S = symmetry_transformations(info);
  ASSERT_EQ(S.size(), 3u);
  EXPECT_TRUE(S[0].matrix().isIdentity(0.0));
  EXPECT_EQ(S[1].matrix(), info.symmetries_discrete[0].matrix());
  EXPECT_EQ(S[2].matrix(), info.symmetries_discrete[1].matrix());
}

TEST(Symmetry, ContinuousSymmetryIs315RotationsAboutTheAxisThroughTheOffset) {
  // ceil(pi / 0.01) = 315 steps of 2 pi / 315 (the toolkit's default max_sym_disc_step).
  io::ModelInfo info;
  info.symmetries_continuous.push_back({Eigen::Vector3d(0.0, 0.0, 2.0), Eigen::Vector3d(0.01, 0.02, 0.0)});
  const auto S = symmetry_transformations(info);
  ASSERT_EQ(S.size(), 315u);
  EXPECT_TRUE(S[0].matrix().isIdentity(0.0));  // angle 0: exactly the identity
  const Eigen::Vector3d offset(0.01, 0.02, 0.0);
  for (std::size_t k : {1u, 100u, 314u}) {
    const double angle = k * 2.0 * M_PI / 315.0;
    EXPECT_TRUE(S[k].linear().isApprox(rotation_about(Eigen::Vector3d::UnitZ(), angle).linear(), 1e-14)) << k;
    // Points on the axis stay where they are: t = o - R o.
    EXPECT_LT((S[k] * offset - offset).norm(), 1e-16) << k;
    EXPECT_LT((S[k] * Eigen::Vector3d(0.01, 0.02, 0.3) - Eigen::Vector3d(0.01, 0.02, 0.3)).norm(), 1e-16) << k;
  }
  // A coarser step: ceil(pi / 0.5) = 7.
  EXPECT_EQ(symmetry_transformations(info, 0.5).size(), 7u);
}

TEST(Symmetry, ContinuousComposedWithEveryDiscreteOneDiscreteOuter) {
  // A cylinder: continuous about z, and a flip about x. The toolkit composes C * D with the
  // discrete symmetries in the outer loop.
  io::ModelInfo info;
  info.symmetries_discrete = {rotation_about(Eigen::Vector3d::UnitX(), M_PI)};
  info.symmetries_continuous.push_back({Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero()});
  const auto S = symmetry_transformations(info, 0.5);
  ASSERT_EQ(S.size(), 14u);
  const Eigen::Isometry3d C1 = rotation_about(Eigen::Vector3d::UnitZ(), 2.0 * M_PI / 7.0);
  EXPECT_TRUE(S[1].linear().isApprox(C1.linear(), 1e-14));                                         // C1 * I
  EXPECT_TRUE(S[7].linear().isApprox(info.symmetries_discrete[0].linear(), 1e-14));                // C0 * D
  EXPECT_TRUE(S[8].linear().isApprox(C1.linear() * info.symmetries_discrete[0].linear(), 1e-14));  // C1 * D
}

TEST(Symmetry, BadParametersAreNamedErrors) {
  io::ModelInfo info;
  test::expect_error<InvalidArgument>([&] { symmetry_transformations(info, 0.0); }, {"max_step"});
  test::expect_error<InvalidArgument>([&] { symmetry_transformations(info, std::nan("")); }, {"max_step"});
  info.symmetries_continuous.push_back({Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  test::expect_error<InvalidArgument>([&] { symmetry_transformations(info); }, {"axis"});
}

TEST(Symmetry, LmoEggboxAndGlueDeclareOneDiscreteSymmetryEach) {
  POSE6D_REQUIRE_DATA();
  const auto infos = io::read_models_info(test::shared_data("lmo/models_eval/models_info.json"));
  for (const auto& [obj_id, info] : infos) {
    EXPECT_EQ(symmetry_transformations(info).size(), obj_id == 10 || obj_id == 11 ? 2u : 1u) << obj_id;
  }
}

}  // namespace
}  // namespace pose6d::model
