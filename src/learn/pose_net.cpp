#include "pose_net.hpp"

#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::learn::detail {

ResidualPointBlockImpl::ResidualPointBlockImpl(int width)
    : conv1(register_module("conv1", torch::nn::Conv1d(torch::nn::Conv1dOptions(width, width, 1)))),
      conv2(register_module("conv2", torch::nn::Conv1d(torch::nn::Conv1dOptions(width, width, 1)))),
      norm1(register_module("norm1", torch::nn::BatchNorm1d(width))),
      norm2(register_module("norm2", torch::nn::BatchNorm1d(width))) {}

torch::Tensor ResidualPointBlockImpl::forward(const torch::Tensor& x) {
  const torch::Tensor h = torch::relu(norm1(conv1(x)));
  return torch::relu(norm2(conv2(h)) + x);
}

PoseNetImpl::PoseNetImpl(const RegressorConfig& c) : task(c.task) {
  const int g = c.global_features;
  const int p = c.point_width();
  const int in = 3 + c.classes;
  mlp1 = torch::nn::Sequential();
  mlp2 = torch::nn::Sequential();
  if (task == PoseTask::rotation) {
    mlp1->push_back(PointLayer(in, p));
    mlp1->push_back(PointLayer(p, p));
    feature_transform = register_module("feature_transform", TNet(p, p, g));
    mlp2->push_back(PointLayer(p, 2 * p));
    mlp2->push_back(PointLayer(2 * p, g));
  } else {
    mlp1->push_back(PointLayer(in, p));
    mlp1->push_back(ResidualPointBlock(p));
    mlp2->push_back(PointLayer(p, 2 * p));
    mlp2->push_back(ResidualPointBlock(2 * p));
    mlp2->push_back(PointLayer(2 * p, g));
  }
  register_module("mlp1", mlp1);
  register_module("mlp2", mlp2);
  fc1 = register_module("fc1", torch::nn::Linear(g, g / 2));
  fc2 = register_module("fc2", torch::nn::Linear(g / 2, g / 4));
  // The last layer alone depends on the head: 1 logit (sign), 3 values, or the 6 of the 6D rotation head.
  const int outputs = task == PoseTask::sign                                              ? 1
                      : task == PoseTask::rotation && c.rotation_head == RotationHead::six_d ? 6
                                                                                            : 3;
  out = register_module("out", torch::nn::Linear(g / 4, outputs));
  norm1 = register_module("norm1", torch::nn::BatchNorm1d(g / 2));
  norm2 = register_module("norm2", torch::nn::BatchNorm1d(g / 4));
}

RegressorOutput PoseNetImpl::forward(const torch::Tensor& input) {
  RegressorOutput result;
  torch::Tensor f = mlp1->forward(input);
  if (task == PoseTask::rotation) {
    result.feature_transform = feature_transform(f);
    f = torch::bmm(result.feature_transform.transpose(1, 2), f);
  }
  f = std::get<0>(mlp2->forward(f).max(2));  // the global feature [B, g]
  f = torch::relu(norm1(fc1(f)));
  f = torch::relu(norm2(fc2(f)));
  result.values = out(f);
  return result;
}

torch::Tensor with_one_hot(const torch::Tensor& points, const std::vector<int>& labels, int classes) {
  const std::int64_t b = points.size(0), n = points.size(2);
  if (static_cast<std::int64_t>(labels.size()) != b) {
    throw InvalidArgument("pose network: " + std::to_string(labels.size()) + " class labels for " + std::to_string(b) +
                          " objects");
  }
  torch::Tensor one_hot = torch::zeros({b, classes}, torch::kFloat32);
  float* data = one_hot.data_ptr<float>();
  for (std::int64_t i = 0; i < b; ++i) {
    const int label = labels[static_cast<std::size_t>(i)];
    if (label < 0 || label >= classes) {
      throw InvalidArgument("object " + std::to_string(i) + " has class " + std::to_string(label) +
                            ", the pose network takes classes 0 to " + std::to_string(classes - 1));
    }
    data[i * classes + label] = 1.0f;
  }
  return torch::cat({points, one_hot.unsqueeze(2).expand({b, classes, n})}, 1);
}

}  // namespace pose6d::learn::detail
