// The network's own pieces (src/learn/pointnet_net.hpp): the regulariser of eq. 3.4 and the T-Nets'
// start at the identity.
#include <gtest/gtest.h>

#include <cmath>

#include "pointnet_net.hpp"

namespace pn = pose6d::learn::detail;

TEST(PointNetNet, OrthogonalityPenaltyIsZeroForRotationsAndTheFrobeniusNormOtherwise) {
  // A batch of two rotations (about z by 0.3 rad, about x by 1.2 rad): ||I - A A^T||^2 = 0.
  const double c = std::cos(0.3), s = std::sin(0.3), c2 = std::cos(1.2), s2 = std::sin(1.2);
  const torch::Tensor rotations = torch::tensor({c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0,  //
                                                 1.0, 0.0, 0.0, 0.0, c2, -s2, 0.0, s2, c2},
                                                torch::kFloat64)
                                      .reshape({2, 3, 3});
  EXPECT_NEAR(pn::orthogonality_penalty(rotations).item<double>(), 0.0, 1e-12);
  // 2 I (k = 4): I - 4 I = -3 I, squared Frobenius norm 9 k = 36.
  EXPECT_NEAR(pn::orthogonality_penalty(2 * torch::eye(4, torch::kFloat64).unsqueeze(0)).item<double>(), 36.0, 1e-12);
  const torch::Tensor d = torch::tensor({1.0, 0.0, 0.0, 2.0}, torch::kFloat64).reshape({1, 2, 2});
  const torch::Tensor batch = torch::cat({d, torch::eye(2, torch::kFloat64).unsqueeze(0)});
  // diag(1, 2): residual diag(0, -3), 9; the identity: 0; the batch's mean 4.5.
  EXPECT_NEAR(pn::orthogonality_penalty(batch).item<double>(), 4.5, 1e-12);
}

TEST(PointNetNet, TNetsStartAtTheIdentityAndTheClassifierOutputsLogProbabilities) {
  torch::manual_seed(2);
  pose6d::learn::ClassifierConfig config;
  config.points = 24;
  config.global_features = 64;
  pn::TNet tnet(3, 4, 64);
  tnet->eval();
  const torch::Tensor x = torch::randn({2, 3, 24});
  const torch::Tensor t = tnet(x);
  ASSERT_EQ(t.sizes(), (std::vector<std::int64_t>{2, 3, 3}));
  EXPECT_TRUE(torch::allclose(t, torch::eye(3).expand({2, 3, 3})));
  pn::PointNetClassifierNet net(config);
  net->eval();
  // The size feature: the radius beside the g global features, so fc1 takes g + 1 inputs.
  EXPECT_EQ(net->fc1->weight.size(1), 65);
  const pn::ClassifierOutput out = net->forward(x, torch::full({2, 1}, 0.5));
  ASSERT_EQ(out.log_probabilities.sizes(), (std::vector<std::int64_t>{2, 7}));
  ASSERT_EQ(out.feature_transform.sizes(), (std::vector<std::int64_t>{2, 4, 4}));  // g / 16 = 4 features
  // A stated per-point width p: the feature transform is p x p, the first layers p wide.
  config.point_features = 16;
  pn::PointNetClassifierNet wide(config);
  wide->eval();
  EXPECT_EQ(wide->forward(x, torch::full({2, 1}, 0.5)).feature_transform.sizes(), (std::vector<std::int64_t>{2, 16, 16}));
  EXPECT_TRUE(torch::allclose(out.log_probabilities.exp().sum(1), torch::ones({2}), 1e-5, 1e-5));
}
