#pragma once
// The classifier's private state: its config and the torch network (pointnet_net.hpp).
#include <string>
#include <vector>

#include "pointnet_net.hpp"
#include "pose6d/learn/classifier.hpp"

namespace pose6d::learn {

struct PointNetClassifier::Impl {
  ClassifierConfig config;
  detail::PointNetClassifierNet net{nullptr};
};

}  // namespace pose6d::learn
