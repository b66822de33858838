#pragma once
// The classifier's private state: its config, the torch network (pointnet_net.hpp) and its folded
// inference copy (folded_net.hpp), made again when the network's weights changed.
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "folded_net.hpp"
#include "pointnet_net.hpp"
#include "pose6d/learn/classifier.hpp"

namespace pose6d::learn {

struct PointNetClassifier::Impl {
  ClassifierConfig config;
  detail::PointNetClassifierNet net{nullptr};
  std::mutex fold_mutex;  // classify is const and may be called from several threads
  std::optional<detail::FoldedClassifier> folded;
  std::int64_t folded_at = -1;  // detail::folded_version(*net) when `folded` was made
  // The folded copy of the current weights (made on first use and after training changed them).
  const detail::FoldedClassifier& inference_net() {
    const std::int64_t version = detail::folded_version(*net);
    if (!folded || version != folded_at) {
      folded = detail::fold(*net);
      folded_at = version;
    }
    return *folded;
  }
};

}  // namespace pose6d::learn
