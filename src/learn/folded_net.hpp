#pragma once
// The networks in their inference form: every point layer (1 x 1 convolution + batch norm) and every
// fully connected layer with its batch norm folded into one affine map y = x W + b, run on the points
// as rows ([B * N, C]), one matrix product and one ReLU per layer. Private to the learn stage.
//
// Why: in evaluation mode batch norm is affine, y = gamma (x - mean) / sqrt(var + eps) + beta, so
// it folds into the layer before it and the network computes the same function (to float rounding).
// On one object the torch modules' path spends most of its time in per-operator overhead (a
// convolution, a batch norm and a ReLU dispatch per layer on 256 x 16 tensors), not in arithmetic:
// docs/learn.md "Inference time" has the figures. The pose networks' one-hot class input
// ([PointNetGrasp] Fig. 3.4) is folded too: its columns of the first layer's weights are a bias per
// class, added per object instead of concatenating K constant channels to every point.
//
// A folded network is a copy: the trainers change the modules' weights, and the classifier and
// regressor fold again when they see that (folded_version).
#include <torch/torch.h>

#include <vector>

#include "pointnet_net.hpp"
#include "pose_net.hpp"

namespace pose6d::learn::detail {

struct AffineLayer {
  torch::Tensor weight;  // [in, out]: acts on row vectors, y = x W + b
  torch::Tensor bias;    // [out]
};

// A residual block (pose_net.hpp) folded: relu(second(relu(first(x))) + x).
struct FoldedResidual {
  AffineLayer first, second;
};

// A point layer or a residual block, in order.
struct FoldedStep {
  AffineLayer layer;
  bool residual = false;
  FoldedResidual block;  // when residual
};

struct FoldedTNet {
  int k = 0;
  std::vector<FoldedStep> points;
  AffineLayer fc1, fc2, out;  // out: no batch norm, no ReLU
};

struct FoldedClassifier {
  bool size_feature = false;
  FoldedTNet input_transform, feature_transform;
  std::vector<FoldedStep> mlp1, mlp2;
  AffineLayer fc1, fc2, out;
};

struct FoldedPoseNet {
  PoseTask task = PoseTask::translation;
  AffineLayer first_xyz;      // the first layer's weights on the three coordinates
  torch::Tensor class_bias;   // [K, out]: the first layer's bias with class k's one-hot column added
  std::vector<FoldedStep> mlp1_rest, mlp2;  // mlp1 after its first layer
  bool has_feature_transform = false;
  FoldedTNet feature_transform;
  AffineLayer fc1, fc2, out;
};

// Copies of the networks' weights with the batch norms folded in (their running statistics: the
// evaluation-mode function).
FoldedClassifier fold(PointNetClassifierNetImpl& net);
FoldedPoseNet fold(PoseNetImpl& net);

// points [B, N, 3] (point_rows), radius [B, 1]: log-probabilities [B, classes], equal to the module's
// forward in evaluation mode.
torch::Tensor log_probabilities(const FoldedClassifier& net, const torch::Tensor& points, const torch::Tensor& radius);
// points [B, N, 3], labels [B] in [0, K): the outputs [B, 3] or [B, 1], equal to the module's forward
// on with_one_hot(points, labels) in evaluation mode.
torch::Tensor pose_values(const FoldedPoseNet& net, const torch::Tensor& points, const std::vector<int>& labels);

// A number that changes whenever a parameter or buffer of `net` is changed in place (the sum of
// their version counters, which only grow): a folded copy made at one value is current while it stays.
std::int64_t folded_version(const torch::nn::Module& net);

}  // namespace pose6d::learn::detail
