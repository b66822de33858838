#include "folded_net.hpp"

#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::learn::detail {

namespace {

// W x + c followed by evaluation-mode batch norm: scale (W x + c - mean) + beta with
// scale = gamma / sqrt(var + eps), i.e. (scale W) x + scale (c - mean) + beta.
AffineLayer fold_with_norm(const torch::Tensor& weight_out_in, const torch::Tensor& bias,
                           const torch::nn::BatchNorm1d& norm) {
  const torch::Tensor scale = norm->weight / torch::sqrt(norm->running_var + norm->options.eps());
  AffineLayer l;
  l.weight = (weight_out_in * scale.unsqueeze(1)).t().contiguous();
  l.bias = (scale * (bias - norm->running_mean) + norm->bias).contiguous();
  return l;
}

AffineLayer fold_linear(const torch::nn::Linear& fc) { return {fc->weight.t().contiguous(), fc->bias.clone()}; }

AffineLayer fold_linear(const torch::nn::Linear& fc, const torch::nn::BatchNorm1d& norm) {
  return fold_with_norm(fc->weight, fc->bias, norm);
}

AffineLayer fold_conv(const torch::nn::Conv1d& conv, const torch::nn::BatchNorm1d& norm) {
  return fold_with_norm(conv->weight.squeeze(2), conv->bias, norm);
}

std::vector<FoldedStep> fold_mlp(const torch::nn::Sequential& mlp) {
  std::vector<FoldedStep> steps;
  for (const std::shared_ptr<torch::nn::Module>& m : mlp->children()) {
    FoldedStep s;
    if (const auto layer = std::dynamic_pointer_cast<PointLayerImpl>(m)) {
      s.layer = fold_conv(layer->conv, layer->norm);
    } else if (const auto block = std::dynamic_pointer_cast<ResidualPointBlockImpl>(m)) {
      s.residual = true;
      s.block.first = fold_conv(block->conv1, block->norm1);
      s.block.second = fold_conv(block->conv2, block->norm2);
    } else {
      throw InvalidArgument("fold: a shared MLP holds a module that is neither a point layer nor a residual block");
    }
    steps.push_back(std::move(s));
  }
  return steps;
}

FoldedTNet fold_tnet(TNetImpl& t) {
  FoldedTNet f;
  f.k = t.k;
  f.points = fold_mlp(t.points);
  f.fc1 = fold_linear(t.fc1, t.norm1);
  f.fc2 = fold_linear(t.fc2, t.norm2);
  f.out = fold_linear(t.out);
  return f;
}

// x [M, in] -> x W + b, then ReLU when asked: one addmm, one in-place ReLU.
torch::Tensor affine(const AffineLayer& l, const torch::Tensor& x, bool relu) {
  torch::Tensor y = torch::addmm(l.bias, x, l.weight);
  return relu ? y.relu_() : y;
}

// Rows [M, C] through the steps of a shared MLP.
torch::Tensor run_mlp(const std::vector<FoldedStep>& steps, torch::Tensor x) {
  for (const FoldedStep& s : steps) {
    if (!s.residual) {
      x = affine(s.layer, x, true);
    } else {
      const torch::Tensor h = affine(s.block.first, x, true);
      x = torch::addmm(s.block.second.bias, h, s.block.second.weight).add_(x).relu_();
    }
  }
  return x;
}

// Max pooling over each object's N rows: [B * N, C] -> [B, C].
torch::Tensor max_pool(const torch::Tensor& rows, std::int64_t b) { return rows.view({b, -1, rows.size(1)}).amax(1); }

// rows [B * N, k] -> the transform [B, k, k] (TNetImpl::forward).
torch::Tensor tnet(const FoldedTNet& t, const torch::Tensor& rows, std::int64_t b) {
  torch::Tensor f = max_pool(run_mlp(t.points, rows), b);
  f = affine(t.fc2, affine(t.fc1, f, true), true);
  return affine(t.out, f, false).view({b, t.k, t.k}) + torch::eye(t.k, f.options());
}

// Rows [B * N, k] times each object's transform [B, k, k] (row vectors times A, as the modules).
torch::Tensor transform_rows(const torch::Tensor& rows, const torch::Tensor& transforms, std::int64_t b) {
  return torch::bmm(rows.view({b, -1, rows.size(1)}), transforms).view({-1, rows.size(1)});
}

}  // namespace

FoldedClassifier fold(PointNetClassifierNetImpl& net) {
  torch::NoGradGuard no_grad;
  FoldedClassifier f;
  f.size_feature = net.size_feature;
  f.input_transform = fold_tnet(*net.input_transform);
  f.feature_transform = fold_tnet(*net.feature_transform);
  f.mlp1 = fold_mlp(net.mlp1);
  f.mlp2 = fold_mlp(net.mlp2);
  f.fc1 = fold_linear(net.fc1, net.norm1);
  f.fc2 = fold_linear(net.fc2, net.norm2);
  f.out = fold_linear(net.out);
  return f;
}

FoldedPoseNet fold(PoseNetImpl& net) {
  torch::NoGradGuard no_grad;
  FoldedPoseNet f;
  f.task = net.task;
  std::vector<FoldedStep> mlp1 = fold_mlp(net.mlp1);
  if (mlp1.empty() || mlp1.front().residual) throw InvalidArgument("fold: a pose network must start with a point layer");
  // The first layer on [xyz, one-hot]: x W = xyz W[0:3] + W[3 + k] for class k.
  const AffineLayer& first = mlp1.front().layer;
  f.first_xyz.weight = first.weight.slice(0, 0, 3).contiguous();
  f.first_xyz.bias = first.bias;
  f.class_bias = (first.weight.slice(0, 3) + first.bias.unsqueeze(0)).contiguous();
  f.mlp1_rest.assign(mlp1.begin() + 1, mlp1.end());
  f.mlp2 = fold_mlp(net.mlp2);
  f.has_feature_transform = !net.feature_transform.is_empty();
  if (f.has_feature_transform) f.feature_transform = fold_tnet(*net.feature_transform);
  f.fc1 = fold_linear(net.fc1, net.norm1);
  f.fc2 = fold_linear(net.fc2, net.norm2);
  f.out = fold_linear(net.out);
  return f;
}

torch::Tensor log_probabilities(const FoldedClassifier& net, const torch::Tensor& points, const torch::Tensor& radius) {
  const std::int64_t b = points.size(0);
  const torch::Tensor xyz = points.reshape({-1, 3});
  torch::Tensor f = run_mlp(net.mlp1, transform_rows(xyz, tnet(net.input_transform, xyz, b), b));
  f = transform_rows(f, tnet(net.feature_transform, f, b), b);
  torch::Tensor global = max_pool(run_mlp(net.mlp2, f), b);
  // The size feature: see PointNetClassifierNetImpl::forward.
  if (net.size_feature) global = torch::cat({global, radius.to(global.dtype())}, 1);
  global = affine(net.fc2, affine(net.fc1, global, true), true);  // dropout is the identity when evaluating
  return torch::log_softmax(affine(net.out, global, false), 1);
}

torch::Tensor pose_values(const FoldedPoseNet& net, const torch::Tensor& points, const std::vector<int>& labels) {
  const std::int64_t b = points.size(0);
  const auto classes = net.class_bias.size(0);
  if (static_cast<std::int64_t>(labels.size()) != b) {
    throw InvalidArgument("pose network: " + std::to_string(labels.size()) + " class labels for " + std::to_string(b) +
                          " objects");
  }
  std::vector<std::int64_t> rows(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] < 0 || labels[i] >= classes) {
      throw InvalidArgument("object " + std::to_string(i) + " has class " + std::to_string(labels[i]) +
                            ", the pose network takes classes 0 to " + std::to_string(classes - 1));
    }
    rows[i] = labels[i];
  }
  const torch::Tensor bias = net.class_bias.index_select(0, torch::tensor(rows, torch::kInt64));  // [B, out]
  // First layer: xyz W + (b + W[3 + class]) per object, then ReLU.
  torch::Tensor f = torch::matmul(points, net.first_xyz.weight).add_(bias.unsqueeze(1)).relu_().view({-1, bias.size(1)});
  f = run_mlp(net.mlp1_rest, f);
  if (net.has_feature_transform) f = transform_rows(f, tnet(net.feature_transform, f, b), b);
  torch::Tensor global = max_pool(run_mlp(net.mlp2, f), b);
  global = affine(net.fc2, affine(net.fc1, global, true), true);
  return affine(net.out, global, false);
}

std::int64_t folded_version(const torch::nn::Module& net) {
  std::int64_t v = 0;
  for (const torch::Tensor& p : net.parameters()) v += p._version();
  for (const torch::Tensor& p : net.buffers()) v += p._version();
  return v;
}

}  // namespace pose6d::learn::detail
