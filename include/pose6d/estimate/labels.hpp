#pragma once
// The label image of a result: which pixel (or point) went where.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "pose6d/core/image.hpp"
#include "pose6d/estimate/detection.hpp"

namespace pose6d::estimate {

// Labels per point of a frame of `points` points: 0 nothing, 1 the support plane, k + 2 detection k
// (in the reported order; 65535 for detection 65533 and beyond). A pixel index outside the frame is
// an InvalidArgument.
std::vector<std::uint16_t> point_labels(const EstimateResult& result, std::size_t points);
// The same as a width x height image (organised frames).
LabelImage label_image(const EstimateResult& result, int width, int height);

}  // namespace pose6d::estimate
