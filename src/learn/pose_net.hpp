#pragma once
// The PointNet-like pose networks of [PointNetGrasp] section 3.5 as torch modules (the public face is
// pose_regressor.hpp). Private to the learn stage.
//
// Input [B, 3 + K, N]: each point's unit-sphere coordinates with the object's one-hot class (K
// classes) concatenated ([PointNetGrasp] Fig. 3.4). Widths as the classifier's (pointnet_net.hpp),
// fixed fractions of the global feature width g:
//   translation, sign (Figs. 3.5, 3.7): 3 + K -> g/16, a residual block at g/16, -> g/8, a residual
//     block at g/8, -> g; max pooling; g/2, g/4, then 3 outputs (translation) or 1 logit (sign).
//     A residual block is two point layers whose output is added to their input ([PointNetGrasp]
//     cites He et al.'s residual learning, against vanishing gradients and degradation).
//   rotation (Fig. C.2): 3 + K -> g/16, g/16, a feature T-Net (g/16 x g/16), -> g/8 -> g; max
//     pooling; g/2, g/4, 3 outputs (phi, theta, |psi|), or 6 with the 6D head (rotation_6d.hpp). No
//     input transform: it would rotate the very points whose rotation is asked for.
#include <torch/torch.h>

#include "pointnet_net.hpp"
#include "pose6d/learn/pose_regressor.hpp"

namespace pose6d::learn::detail {

// Two point layers of the same width whose output is added to their input, then ReLU.
struct ResidualPointBlockImpl : torch::nn::Module {
  explicit ResidualPointBlockImpl(int width);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv1d conv1{nullptr}, conv2{nullptr};
  torch::nn::BatchNorm1d norm1{nullptr}, norm2{nullptr};
};
TORCH_MODULE(ResidualPointBlock);

struct RegressorOutput {
  torch::Tensor values;             // [B, 3] (translation, euler rotation), [B, 6] (6D rotation) or [B, 1] logits (sign)
  torch::Tensor feature_transform;  // rotation: [B, c, c]; undefined otherwise
};

struct PoseNetImpl : torch::nn::Module {
  explicit PoseNetImpl(const RegressorConfig& config);
  RegressorOutput forward(const torch::Tensor& input);  // input [B, 3 + K, N]
  PoseTask task;
  torch::nn::Sequential mlp1{nullptr}, mlp2{nullptr};
  TNet feature_transform{nullptr};  // rotation only
  torch::nn::Linear fc1{nullptr}, fc2{nullptr}, out{nullptr};
  torch::nn::BatchNorm1d norm1{nullptr}, norm2{nullptr};
};
TORCH_MODULE(PoseNet);

// The points [B, 3, N] with each object's one-hot class [B, K] repeated over its points: [B, 3 + K, N].
// Throws InvalidArgument naming the object whose label is outside [0, classes).
torch::Tensor with_one_hot(const torch::Tensor& points, const std::vector<int>& labels, int classes);

}  // namespace pose6d::learn::detail
