#pragma once
// The pose network's private state: its config and the torch network (pose_net.hpp).
#include "pose6d/learn/pose_regressor.hpp"
#include "pose_net.hpp"

namespace pose6d::learn {

struct PointNetRegressor::Impl {
  RegressorConfig config;
  detail::PoseNet net{nullptr};
};

}  // namespace pose6d::learn
