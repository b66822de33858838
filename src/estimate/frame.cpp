#include "pose6d/estimate/frame.hpp"

#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"

namespace pose6d::estimate {

namespace {
std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

void check_image(const LabelImage& image, const char* what, int width, int height) {
  if (image.width != width || image.height != height || image.channels != 1) {
    throw InvalidArgument(std::string("region: the ") + what + " is " + size_text(image.width, image.height) +
                          (image.channels != 1 ? " with " + std::to_string(image.channels) + " channels" : "") +
                          " but the frame is " + size_text(width, height));
  }
}
}  // namespace

void Region::validate(int width, int height) const {
  if (roi && ((*roi)[2] < 0 || (*roi)[3] < 0)) {
    throw InvalidArgument("region: the ROI's width and height must be >= 0, got " + std::to_string((*roi)[2]) + "x" +
                          std::to_string((*roi)[3]));
  }
  if (mask) check_image(*mask, "mask", width, height);
  if (labels) check_image(*labels, "label image", width, height);
}

bool Region::contains(int u, int v) const {
  if (roi) {
    const Eigen::Vector4i& r = *roi;
    if (u < r[0] || v < r[1] || u >= r[0] + r[2] || v >= r[1] + r[3]) return false;
  }
  return !mask || mask->data[static_cast<std::size_t>(v) * static_cast<std::size_t>(mask->width) + static_cast<std::size_t>(u)] != 0;
}

void Frame::validate() const {
  const std::string who = name.empty() ? std::string("frame") : name;
  if (!has_depth() && !has_cloud()) throw InvalidArgument(who + ": the frame has neither a depth image nor a point cloud");
  if (has_depth() && depth.channels != 1) {
    throw InvalidArgument(who + ": the depth image has " + std::to_string(depth.channels) + " channels, not 1");
  }
  if (color && (color->width != width() || color->height != height())) {
    throw InvalidArgument(who + ": the colour image is " + size_text(color->width, color->height) + " but the frame is " +
                          size_text(width(), height()));
  }
  if (!region.empty()) {
    if (!is_organised()) {
      throw InvalidArgument(who + ": a region (ROI, mask or labels) needs an organised frame; this is an unorganised cloud of " +
                            std::to_string(cloud.size()) + " points");
    }
    region.validate(width(), height());
  }
  if (T_world_cam && (!T_world_cam->matrix().allFinite() || !is_rotation(T_world_cam->linear(), 1e-4))) {
    throw InvalidArgument(who + ": T_world_cam is not a rigid transform (its rotation part is not orthonormal with "
                                "determinant +1 within 1e-4, or it holds NaN/Inf)");
  }
}

}  // namespace pose6d::estimate
