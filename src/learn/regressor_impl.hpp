#pragma once
// The pose network's private state: its config, the torch network (pose_net.hpp) and its folded
// inference copy (folded_net.hpp), made again when the network's weights changed.
#include <mutex>
#include <optional>

#include "folded_net.hpp"
#include "pose6d/learn/pose_regressor.hpp"
#include "pose_net.hpp"

namespace pose6d::learn {

struct PointNetRegressor::Impl {
  RegressorConfig config;
  detail::PoseNet net{nullptr};
  std::mutex fold_mutex;  // predict is const and may be called from several threads
  std::optional<detail::FoldedPoseNet> folded;
  std::int64_t folded_at = -1;  // detail::folded_version(*net) when `folded` was made
  const detail::FoldedPoseNet& inference_net() {
    const std::int64_t version = detail::folded_version(*net);
    if (!folded || version != folded_at) {
      folded = detail::fold(*net);
      folded_at = version;
    }
    return *folded;
  }
};

}  // namespace pose6d::learn
