#include "pointnet_net.hpp"

#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::learn::detail {

PointLayerImpl::PointLayerImpl(int in, int out)
    : conv(register_module("conv", torch::nn::Conv1d(torch::nn::Conv1dOptions(in, out, 1)))),
      norm(register_module("norm", torch::nn::BatchNorm1d(out))) {}

torch::Tensor PointLayerImpl::forward(const torch::Tensor& x) { return torch::relu(norm(conv(x))); }

namespace {
torch::nn::Sequential point_mlp(std::initializer_list<int> widths) {
  torch::nn::Sequential mlp;
  const int* previous = widths.begin();
  for (const int* w = widths.begin() + 1; w != widths.end(); ++w, ++previous) mlp->push_back(PointLayer(*previous, *w));
  return mlp;
}
}  // namespace

TNetImpl::TNetImpl(int k_in, int p, int g)
    : k(k_in),
      points(register_module("points", point_mlp({k_in, p, 2 * p, g}))),
      fc1(register_module("fc1", torch::nn::Linear(g, g / 2))),
      fc2(register_module("fc2", torch::nn::Linear(g / 2, g / 4))),
      out(register_module("out", torch::nn::Linear(g / 4, k_in * k_in))),
      norm1(register_module("norm1", torch::nn::BatchNorm1d(g / 2))),
      norm2(register_module("norm2", torch::nn::BatchNorm1d(g / 4))) {
  // [PointNet] initialises the transform to the identity: zero last layer, identity added below.
  torch::NoGradGuard no_grad;
  out->weight.zero_();
  out->bias.zero_();
}

torch::Tensor TNetImpl::forward(const torch::Tensor& x) {
  torch::Tensor f = std::get<0>(points->forward(x).max(2));  // [B, g]: max pooling over the points
  f = torch::relu(norm1(fc1(f)));
  f = torch::relu(norm2(fc2(f)));
  const torch::Tensor identity = torch::eye(k, x.options()).reshape({1, k, k});
  return out(f).reshape({-1, k, k}) + identity;
}

PointNetClassifierNetImpl::PointNetClassifierNetImpl(const ClassifierConfig& c) : size_feature(c.size_feature) {
  const int g = c.global_features;
  const int p = c.point_width();
  input_transform = register_module("input_transform", TNet(3, p, g));
  mlp1 = register_module("mlp1", point_mlp({3, p, p}));
  feature_transform = register_module("feature_transform", TNet(p, p, g));
  mlp2 = register_module("mlp2", point_mlp({p, 2 * p, g}));
  fc1 = register_module("fc1", torch::nn::Linear(g + (c.size_feature ? 1 : 0), g / 2));
  fc2 = register_module("fc2", torch::nn::Linear(g / 2, g / 4));
  out = register_module("out", torch::nn::Linear(g / 4, c.classes));
  norm1 = register_module("norm1", torch::nn::BatchNorm1d(g / 2));
  norm2 = register_module("norm2", torch::nn::BatchNorm1d(g / 4));
  dropout = register_module("dropout", torch::nn::Dropout(c.dropout));
}

ClassifierOutput PointNetClassifierNetImpl::forward(const torch::Tensor& points, const torch::Tensor& radius) {
  // Transforms act on row vectors (points [B, N, 3] times A), as in [PointNet]'s implementation.
  const torch::Tensor aligned = torch::bmm(input_transform(points).transpose(1, 2), points);  // [B, 3, N]
  torch::Tensor f = mlp1->forward(aligned);
  ClassifierOutput result;
  result.feature_transform = feature_transform(f);
  f = torch::bmm(result.feature_transform.transpose(1, 2), f);
  f = std::get<0>(mlp2->forward(f).max(2));  // the global feature [B, g]
  // Beyond [PointNetGrasp]: eq. 3.8 scales every object to the unit sphere, which erases the size that
  // tells Table C.1's classes apart (a 5 cm cube from a 10 cm one, say); the radius it divided by
  // goes back in beside the global feature.
  if (size_feature) f = torch::cat({f, radius.to(f.dtype())}, 1);
  f = torch::relu(norm1(fc1(f)));
  f = dropout(torch::relu(norm2(fc2(f))));
  result.log_probabilities = torch::log_softmax(out(f), 1);  // eq. 3.5
  return result;
}

torch::Tensor orthogonality_penalty(const torch::Tensor& transforms) {
  const auto k = transforms.size(1);
  const torch::Tensor identity = torch::eye(k, transforms.options()).unsqueeze(0);
  const torch::Tensor residual = identity - torch::bmm(transforms, transforms.transpose(1, 2));
  return residual.pow(2).sum({1, 2}).mean();
}

torch::Tensor point_rows(const std::vector<ObjectPoints>& objects, int points) {
  const auto n = static_cast<std::size_t>(points);
  torch::Tensor batch = torch::empty({static_cast<long>(objects.size()), points, 3}, torch::kFloat32);
  float* data = batch.data_ptr<float>();
  for (std::size_t b = 0; b < objects.size(); ++b) {
    if (objects[b].xyz.size() != 3 * n) {
      throw InvalidArgument("object " + std::to_string(b) + " has " + std::to_string(objects[b].xyz.size() / 3) +
                            " points (" + std::to_string(objects[b].xyz.size()) + " coordinates), the network takes " +
                            std::to_string(points));
    }
    std::copy(objects[b].xyz.begin(), objects[b].xyz.end(), data + b * 3 * n);
  }
  return batch;
}

torch::Tensor points_tensor(const std::vector<ObjectPoints>& objects, int points) {
  return point_rows(objects, points).transpose(1, 2).contiguous();  // [B, 3, N]
}

torch::Tensor radius_tensor(const std::vector<ObjectPoints>& objects) {
  torch::Tensor radius = torch::empty({static_cast<long>(objects.size()), 1}, torch::kFloat32);
  float* data = radius.data_ptr<float>();
  for (std::size_t b = 0; b < objects.size(); ++b) data[b] = static_cast<float>(objects[b].radius_m / kRadiusUnit_m);
  return radius;
}

}  // namespace pose6d::learn::detail
