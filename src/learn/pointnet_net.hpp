#pragma once
// The PointNet classifier as torch modules ([PointNet] Fig. 2, as [PointNetGrasp] section 3.4.1
// uses it): an input T-Net aligns the points (3 x 3), a shared MLP lifts them, a feature T-Net
// aligns the features (c x c), a second shared MLP widens them to the global feature, max pooling
// makes it independent of the point order, and a fully connected head gives log-probabilities
// (log-softmax, eq. 3.5). Private to the learn stage: only its sources see torch.
//
// Widths: [PointNet] uses 64, 64 | 64, 128, 1024 for the MLPs, 512, 256 for the head and the same
// inside the T-Nets. Here they follow the global feature width g and the per-point width p
// (p, p | p, 2p, g | g / 2, g / 4; ClassifierConfig::point_features, by default p = g / 16), so
// g = 1024 is the paper's network and a smaller g a thinner one (the cost of a step grows about
// with p * g per point).
#include <torch/torch.h>

#include "pose6d/learn/classifier.hpp"

namespace pose6d::learn::detail {

// A shared MLP layer over points: 1 x 1 convolution, batch norm, ReLU. Input and output [B, C, N].
struct PointLayerImpl : torch::nn::Module {
  PointLayerImpl(int in, int out);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv1d conv{nullptr};
  torch::nn::BatchNorm1d norm{nullptr};
};
TORCH_MODULE(PointLayer);

// Predicts a k x k transform from a point set [B, k, N] ([PointNet] section 4.2): point layers
// k -> p -> 2p -> g, max pooling, g -> g / 2 -> g / 4 -> k * k. The last layer starts at zero and
// the identity is added, so training starts from "no transform".
struct TNetImpl : torch::nn::Module {
  TNetImpl(int k, int point_features, int global_features);
  torch::Tensor forward(const torch::Tensor& x);  // [B, k, k]
  int k;
  torch::nn::Sequential points{nullptr};
  torch::nn::Linear fc1{nullptr}, fc2{nullptr}, out{nullptr};
  torch::nn::BatchNorm1d norm1{nullptr}, norm2{nullptr};
};
TORCH_MODULE(TNet);

struct ClassifierOutput {
  torch::Tensor log_probabilities;  // [B, classes]
  torch::Tensor feature_transform;  // [B, c, c]: the A of the regulariser, eq. 3.4
};

struct PointNetClassifierNetImpl : torch::nn::Module {
  explicit PointNetClassifierNetImpl(const ClassifierConfig& config);
  // points [B, 3, N]; radius [B, 1] (radius_feature, see ClassifierConfig::size_feature), ignored
  // (and may be undefined) without the size feature.
  ClassifierOutput forward(const torch::Tensor& points, const torch::Tensor& radius = {});
  bool size_feature = false;
  TNet input_transform{nullptr}, feature_transform{nullptr};
  torch::nn::Sequential mlp1{nullptr}, mlp2{nullptr};
  torch::nn::Linear fc1{nullptr}, fc2{nullptr}, out{nullptr};
  torch::nn::BatchNorm1d norm1{nullptr}, norm2{nullptr};
  torch::nn::Dropout dropout{nullptr};
};
TORCH_MODULE(PointNetClassifierNet);

// ||I - A A^T||_F^2 averaged over the batch ([PointNetGrasp] eq. 3.4): 0 exactly when every A is
// orthogonal, which keeps the feature transform from losing information.
torch::Tensor orthogonality_penalty(const torch::Tensor& transforms);

// Objects (N x 3 each, in order) as rows [B, N, 3] (the inference form, folded_net.hpp). Throws
// InvalidArgument naming the object whose point count is not `points`.
torch::Tensor point_rows(const std::vector<ObjectPoints>& objects, int points);
// The same as the modules' input [B, 3, N].
torch::Tensor points_tensor(const std::vector<ObjectPoints>& objects, int points);

// The size feature [B, 1]: each object's radius r of eq. 3.8 in units of kRadiusUnit_m, which puts the
// primitives' radii (about 3-9 cm) near the range of the global feature's entries.
inline constexpr double kRadiusUnit_m = 0.1;
torch::Tensor radius_tensor(const std::vector<ObjectPoints>& objects);

}  // namespace pose6d::learn::detail
