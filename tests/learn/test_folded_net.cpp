// The inference form (src/learn/folded_net.hpp): with the batch norms folded into the layers and the
// one-hot class folded into a bias, the networks compute what the torch modules compute in
// evaluation mode. The modules get non-trivial batch-norm statistics and T-Net outputs first (a
// fresh network's running mean 0, variance 1 and identity T-Nets would let a wrong fold pass).
#include <gtest/gtest.h>

#include "folded_net.hpp"
#include "pose6d/core/error.hpp"

namespace pn = pose6d::learn::detail;
using pose6d::learn::PoseTask;

namespace {

// Random batch-norm scales and shifts, random T-Net output layers, then a few training-mode
// forwards on shifted, scaled inputs so that every running mean and variance moves away from 0, 1.
template <typename Net, typename Forward>
void make_non_trivial(Net& net, Forward forward) {
  {
    torch::NoGradGuard no_grad;
    for (auto& item : net->named_parameters()) {
      if (item.key().find("norm") != std::string::npos) item.value().uniform_(0.5, 1.5);
      if (item.key().find("out.weight") != std::string::npos) item.value().normal_(0.0, 0.05);
    }
  }
  net->train();
  for (int i = 0; i < 5; ++i) forward(3.0 * torch::randn({8, 3, 40}) + 0.5);
  net->eval();
}

}  // namespace

TEST(FoldedNet, TheClassifierEqualsTheModulesInEvaluationMode) {
  // The default per-point width (g / 16 = 4) and a stated one.
  for (const int point_features : {0, 24}) {
  torch::manual_seed(5);
  pose6d::learn::ClassifierConfig config;
  config.points = 40;
  config.global_features = 64;
  config.point_features = point_features;
  pn::PointNetClassifierNet net(config);
  const torch::Tensor r = torch::rand({8, 1});
  make_non_trivial(net, [&](const torch::Tensor& x) { net->forward(x, r); });
  const torch::Tensor rows = torch::randn({3, 40, 3});
  const torch::Tensor radius = torch::rand({3, 1});
  torch::NoGradGuard no_grad;
  const torch::Tensor expected = net->forward(rows.transpose(1, 2).contiguous(), radius).log_probabilities;
  const torch::Tensor folded = pn::log_probabilities(pn::fold(*net), rows, radius);
  ASSERT_EQ(folded.sizes(), expected.sizes());
  EXPECT_LT((folded - expected).abs().max().item<double>(), 1e-4) << point_features;
  // Not a constant: the three objects get different outputs.
  EXPECT_GT((expected[0] - expected[1]).abs().max().item<double>(), 1e-3) << point_features;
  }
}

TEST(FoldedNet, EachPoseNetworkEqualsTheModulesOnTheOneHotInput) {
  // The rotation network twice: the 6D head (6 outputs) and the euler head (3).
  using pose6d::learn::RotationHead;
  const std::pair<PoseTask, RotationHead> networks[] = {{PoseTask::translation, RotationHead::six_d},
                                                        {PoseTask::rotation, RotationHead::six_d},
                                                        {PoseTask::rotation, RotationHead::euler},
                                                        {PoseTask::sign, RotationHead::six_d}};
  for (const int point_features : {0, 24}) {
  for (const auto& [task, head] : networks) {
    torch::manual_seed(6);
    pose6d::learn::RegressorConfig config;
    config.task = task;
    config.rotation_head = head;
    config.points = 40;
    config.global_features = 64;
    config.point_features = point_features;
    pn::PoseNet net(config);
    make_non_trivial(net, [&](const torch::Tensor& x) {
      net->forward(pn::with_one_hot(x, {0, 1, 2, 3, 4, 5, 6, 0}, 7));
    });
    const torch::Tensor rows = torch::randn({3, 40, 3});
    const std::vector<int> labels{6, 0, 3};
    torch::NoGradGuard no_grad;
    const torch::Tensor expected = net->forward(pn::with_one_hot(rows.transpose(1, 2).contiguous(), labels, 7)).values;
    const torch::Tensor folded = pn::pose_values(pn::fold(*net), rows, labels);
    ASSERT_EQ(folded.sizes(), expected.sizes()) << pose6d::learn::pose_task_name(task);
    const std::int64_t outputs = task == PoseTask::sign ? 1 : task == PoseTask::rotation && head == RotationHead::six_d ? 6 : 3;
    EXPECT_EQ(folded.size(1), outputs) << pose6d::learn::pose_task_name(task);
    EXPECT_LT((folded - expected).abs().max().item<double>(), 1e-4) << pose6d::learn::pose_task_name(task);
    // The class matters: the same points under another label give another output.
    const torch::Tensor other = pn::pose_values(pn::fold(*net), rows, {5, 0, 3});
    EXPECT_GT((other[0] - folded[0]).abs().max().item<double>(), 1e-4) << pose6d::learn::pose_task_name(task);
    EXPECT_THROW(pn::pose_values(pn::fold(*net), rows, {7, 0, 3}), pose6d::InvalidArgument);
  }
  }
}

TEST(FoldedNet, ANewFoldFollowsChangedWeights) {
  torch::manual_seed(7);
  pose6d::learn::ClassifierConfig config;
  config.points = 40;
  config.global_features = 64;
  pn::PointNetClassifierNet net(config);
  const std::int64_t before = pn::folded_version(*net);
  {
    torch::NoGradGuard no_grad;
    net->fc1->weight.add_(0.1);
  }
  EXPECT_NE(pn::folded_version(*net), before);
}
