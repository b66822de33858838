#include "pose6d/estimate/labels.hpp"

#include <algorithm>
#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::estimate {

std::vector<std::uint16_t> point_labels(const EstimateResult& result, std::size_t points) {
  std::vector<std::uint16_t> labels(points, 0);
  const auto set = [&](std::uint32_t i, std::uint16_t label) {
    if (i >= points) {
      throw InvalidArgument("point_labels: pixel " + std::to_string(i) + " is outside the frame of " + std::to_string(points) +
                            " points");
    }
    labels[i] = label;
  };
  if (result.plane)
    for (std::uint32_t i : result.plane->pixels) set(i, 1);
  for (std::size_t k = 0; k < result.detections.size(); ++k) {
    const auto label = static_cast<std::uint16_t>(std::min<std::size_t>(k + 2, 65535));
    for (std::uint32_t i : result.detections[k].pixels) set(i, label);
  }
  return labels;
}

LabelImage label_image(const EstimateResult& result, int width, int height) {
  if (width <= 0 || height <= 0) {
    throw InvalidArgument("label_image: the size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  }
  LabelImage image(width, height, 1, 0);
  image.data = point_labels(result, image.data.size());
  return image;
}

}  // namespace pose6d::estimate
