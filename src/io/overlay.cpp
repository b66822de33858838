#include "pose6d/io/overlay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/statistics.hpp"

namespace pose6d::io {

namespace {

constexpr double kNearClip_m = 0.01;  // edges are cut 1 cm in front of the camera

// The 12 edges of box_corners(): pairs of corners that differ in one bit.
constexpr std::array<std::array<int, 2>, 12> kEdges = {{{0, 1}, {2, 3}, {4, 5}, {6, 7},    // along x
                                                        {0, 2}, {1, 3}, {4, 6}, {5, 7},    // along y
                                                        {0, 4}, {1, 5}, {2, 6}, {3, 7}}};  // along z

cv::Scalar scalar(const Rgb& c) { return cv::Scalar(c[0], c[1], c[2]); }  // the buffers are RGB

cv::Mat wrap(ColorImage& image) { return cv::Mat(image.height, image.width, CV_8UC3, image.data.data()); }

// Liang-Barsky: clips segment a-b to the rectangle [lo, hi]; false when nothing is left.
bool clip_segment(Eigen::Vector2d& a, Eigen::Vector2d& b, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = b - a;
  for (int axis = 0; axis < 2; ++axis) {
    for (const auto& [p, q] : {std::pair<double, double>{-d[axis], a[axis] - lo[axis]},
                               std::pair<double, double>{d[axis], hi[axis] - a[axis]}}) {
      if (p == 0.0) {
        if (q < 0.0) return false;
        continue;
      }
      const double r = q / p;
      if (p < 0.0) {
        if (r > t1) return false;
        t0 = std::max(t0, r);
      } else {
        if (r < t0) return false;
        t1 = std::min(t1, r);
      }
    }
  }
  const Eigen::Vector2d a0 = a;
  a = a0 + t0 * d;
  b = a0 + t1 * d;
  return true;
}

cv::Point pixel(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
}

// Draws a 2D segment given in pixels, first clipped to a generous frame around the image so that
// the integer coordinates cv::line takes stay small. dashed: 6 pixels drawn, 4 left out.
void line2d(cv::Mat& m, Eigen::Vector2d a, Eigen::Vector2d b, const cv::Scalar& colour, int thickness,
            bool dashed = false) {
  if (!a.allFinite() || !b.allFinite()) return;
  const Eigen::Vector2d lo(-m.cols - 16.0, -m.rows - 16.0), hi(2.0 * m.cols + 16.0, 2.0 * m.rows + 16.0);
  if (!clip_segment(a, b, lo, hi)) return;
  if (!dashed) {
    cv::line(m, pixel(a), pixel(b), colour, thickness, cv::LINE_8);
    return;
  }
  constexpr double kOn = 6.0, kPeriod = 10.0;
  const double length = (b - a).norm();
  for (double s = 0.0; s < length; s += kPeriod) {
    const Eigen::Vector2d p = a + (s / length) * (b - a), q = a + (std::min(s + kOn, length) / length) * (b - a);
    cv::line(m, pixel(p), pixel(q), colour, thickness, cv::LINE_8);
  }
}

Eigen::Vector2d project(const CameraIntrinsics& c, const Eigen::Vector3d& p) {
  return {c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy};
}

// A camera-frame segment: cut at the near plane, projected, drawn.
void line3d(cv::Mat& m, const CameraIntrinsics& camera, Eigen::Vector3d a, Eigen::Vector3d b, const cv::Scalar& colour,
            int thickness, bool dashed = false) {
  if (a.z() < kNearClip_m && b.z() < kNearClip_m) return;
  if (a.z() < kNearClip_m || b.z() < kNearClip_m) {
    const double t = (kNearClip_m - a.z()) / (b.z() - a.z());
    const Eigen::Vector3d cut = a + t * (b - a);
    (a.z() < kNearClip_m ? a : b) = cut;
  }
  line2d(m, project(camera, a), project(camera, b), colour, thickness, dashed);
}

double axis_length(const OverlayBox& box, double requested) {
  if (requested > 0.0) return requested;
  return std::max(0.02, 0.75 * box.size_m.maxCoeff());
}

void check_box(const OverlayBox& box, std::size_t k, const char* where) {
  if (!box.size_m.allFinite() || (box.size_m.array() < 0.0).any() || !box.T_cam_obj.matrix().allFinite()) {
    throw InvalidArgument(std::string(where) + ": box " + std::to_string(k) + " has a non-finite pose or a negative size");
  }
}

// Text with a dark outline, so it reads on any background.
void label(cv::Mat& m, const std::string& text, cv::Point at, const cv::Scalar& colour) {
  cv::putText(m, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(m, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv::LINE_AA);
}

// Box numbers: each written above its box, moved further up while it would cover one written before.
class Numbers {
 public:
  void write(cv::Mat& m, const std::string& text, cv::Point at, const cv::Scalar& colour) {
    int baseline = 0;
    const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 0.5, 3, &baseline);
    cv::Rect box(at.x, at.y - size.height, size.width, size.height + baseline);
    for (int tries = 0; tries < 8 && overlaps(box); ++tries) box.y -= size.height + 4;
    placed_.push_back(box);
    label(m, text, {box.x, box.y + size.height}, colour);
  }

 private:
  bool overlaps(const cv::Rect& r) const {
    return std::any_of(placed_.begin(), placed_.end(), [&r](const cv::Rect& p) { return (p & r).area() > 0; });
  }
  std::vector<cv::Rect> placed_;
};

}  // namespace

std::array<Eigen::Vector3d, 8> box_corners(const OverlayBox& box) {
  std::array<Eigen::Vector3d, 8> corners;
  const Eigen::Vector3d h = 0.5 * box.size_m;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d local((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
    corners[static_cast<std::size_t>(i)] = box.T_cam_obj * local;
  }
  return corners;
}

Rgb object_colour(std::size_t k) {
  static constexpr std::array<Rgb, 7> kOkabeIto = {{{230, 159, 0},
                                                    {86, 180, 233},
                                                    {0, 158, 115},
                                                    {240, 228, 66},
                                                    {0, 114, 178},
                                                    {213, 94, 0},
                                                    {204, 121, 167}}};
  if (k < kOkabeIto.size()) return kOkabeIto[k];
  // Golden-ratio hue steps, full saturation, value 0.9 (HSV -> RGB).
  const double hue = std::fmod(0.13 + 0.6180339887498949 * static_cast<double>(k), 1.0) * 6.0;
  const double v = 0.9 * 255.0, f = hue - std::floor(hue);
  const auto c = [](double x) { return static_cast<std::uint8_t>(std::lround(x)); };
  switch (static_cast<int>(hue)) {
    case 0: return {c(v), c(v * f), 0};
    case 1: return {c(v * (1 - f)), c(v), 0};
    case 2: return {0, c(v), c(v * f)};
    case 3: return {0, c(v * (1 - f)), c(v)};
    case 4: return {c(v * f), 0, c(v)};
    default: return {c(v), 0, c(v * (1 - f))};
  }
}

void draw_boxes(ColorImage& image, const CameraIntrinsics& camera, const std::vector<OverlayBox>& boxes,
                const OverlayStyle& style) {
  if (image.channels != 3 || image.empty()) throw InvalidArgument("draw_boxes: need a non-empty 3-channel (RGB) image");
  camera.validate();
  if ((camera.width > 0 && camera.width != image.width) || (camera.height > 0 && camera.height != image.height)) {
    throw InvalidArgument("draw_boxes: the image is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                          " but the camera is " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
  if (style.thickness_px < 1) throw InvalidArgument("draw_boxes: thickness_px must be >= 1");
  cv::Mat m = wrap(image);
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const OverlayBox& box = boxes[k];
    check_box(box, k, "draw_boxes");
    const auto corners = box_corners(box);
    const cv::Scalar colour = scalar(object_colour(k));
    for (const auto& e : kEdges) line3d(m, camera, corners[e[0]], corners[e[1]], colour, style.thickness_px, box.dashed);
  }
  // Axes and numbers after every box, so no box hides another's axes.
  Numbers numbers;
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const OverlayBox& box = boxes[k];
    const Eigen::Vector3d o = box.T_cam_obj.translation();
    const double len = axis_length(box, style.axis_length_m);
    const std::array<cv::Scalar, 3> axis_colours = {cv::Scalar(255, 0, 0), cv::Scalar(0, 255, 0), cv::Scalar(0, 0, 255)};
    for (int a = 0; a < 3; ++a) {
      line3d(m, camera, o, o + len * box.T_cam_obj.linear().col(a), axis_colours[static_cast<std::size_t>(a)],
             style.thickness_px);
    }
    if (!style.number_boxes) continue;
    // Above the box's topmost projected corner, clear of every corner and edge end.
    std::optional<Eigen::Vector2d> top;
    for (const Eigen::Vector3d& c : box_corners(box)) {
      if (c.z() < kNearClip_m) continue;
      const Eigen::Vector2d p = project(camera, c);
      if (!top || p.y() < top->y()) top = p;
    }
    if (top && top->allFinite() && std::abs(top->x()) < 1e6 && std::abs(top->y()) < 1e6) {
      const std::string caption = k < style.captions.size() ? style.captions[k] : "";
      numbers.write(m, std::to_string(k + 1) + (caption.empty() ? "" : " " + caption), pixel(*top + Eigen::Vector2d(-4.0, -6.0 - style.thickness_px)),
                    scalar(object_colour(k)));
    }
  }
}

ColorImage depth_to_grey(const DepthImage& depth) {
  if (depth.channels != 1) throw InvalidArgument("depth_to_grey: need a 1-channel depth image");
  ColorImage grey(depth.width, depth.height, 3, 0);
  std::vector<double> valid;
  valid.reserve(depth.data.size());
  for (std::uint16_t v : depth.data) {
    if (v != 0) valid.push_back(v);
  }
  if (valid.empty()) return grey;
  const double near = quantile(valid, 0.02), far = quantile(std::move(valid), 0.98);
  const double span = std::max(far - near, 1.0);
  for (std::size_t i = 0; i < depth.data.size(); ++i) {
    if (depth.data[i] == 0) continue;
    const double t = std::clamp((static_cast<double>(depth.data[i]) - near) / span, 0.0, 1.0);
    const auto g = static_cast<std::uint8_t>(std::lround(255.0 - 200.0 * t));  // near 255, far 55
    for (int c = 0; c < 3; ++c) grey.data[3 * i + static_cast<std::size_t>(c)] = g;
  }
  return grey;
}

Eigen::Isometry3d view_frame_from_plane(const Eigen::Vector3d& normal, double d) {
  if (!normal.allFinite() || !std::isfinite(d) || normal.norm() < 1e-9) {
    throw InvalidArgument("view_frame_from_plane: the plane normal must be finite and non-zero");
  }
  const Eigen::Vector3d z = normal.normalized();
  const double dist = d / normal.norm();
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - z.x() * z;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitZ() - z.z() * z;
  x.normalize();
  Eigen::Isometry3d T_cam_view = Eigen::Isometry3d::Identity();
  T_cam_view.linear().col(0) = x;
  T_cam_view.linear().col(1) = z.cross(x);
  T_cam_view.linear().col(2) = z;
  T_cam_view.translation() = -dist * z;  // the camera's foot on the plane
  return T_cam_view.inverse();
}

void CloudViewParams::validate() const {
  require_param(margin_px >= 0, "CloudViewParams.margin_px", ">= 0", margin_px);
  const std::string room = "> 2 margin_px + 1 = " + std::to_string(2 * margin_px + 1) + " (the margins and one pixel)";
  if (width <= 2 * margin_px + 1) throw_bad_param("CloudViewParams.width", room, std::to_string(width));
  if (height <= 2 * margin_px + 1) throw_bad_param("CloudViewParams.height", room, std::to_string(height));
  require_param(object_point_px >= 1, "CloudViewParams.object_point_px", ">= 1", object_point_px);
  if (!T_view_cam.matrix().allFinite()) throw_bad_param("CloudViewParams.T_view_cam", "finite", "NaN or Inf");
}

ColorImage render_cloud_view(const PointCloud& cloud, const std::vector<std::uint16_t>& labels,
                             const std::vector<OverlayBox>& boxes, CloudView view, const CloudViewParams& params) {
  if (!labels.empty() && labels.size() != cloud.size()) {
    throw InvalidArgument("render_cloud_view: " + std::to_string(labels.size()) + " labels for " +
                          std::to_string(cloud.size()) + " points");
  }
  params.validate();
  for (std::size_t k = 0; k < boxes.size(); ++k) check_box(boxes[k], k, "render_cloud_view");

  // View coordinates: (right, up, towards the viewer).
  const Eigen::Matrix3d R = params.T_view_cam.linear();
  const Eigen::Vector3d t = params.T_view_cam.translation();
  const auto to_view = [&](const Eigen::Vector3d& p_cam) {
    const Eigen::Vector3d p = R * p_cam + t;
    return view == CloudView::side ? Eigen::Vector3d(p.y(), p.z(), p.x()) : Eigen::Vector3d(p.x(), p.y(), p.z());
  };

  // The extent to fit: labelled points and boxes (every valid point when nothing is labelled).
  bool any_labelled = false;
  for (std::uint16_t l : labels) any_labelled = any_labelled || l != 0;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  const auto extend = [&](const Eigen::Vector3d& v) {
    lo = lo.cwiseMin(v.head<2>());
    hi = hi.cwiseMax(v.head<2>());
  };
  std::vector<Eigen::Vector3d> points(cloud.size(), Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid(i)) continue;
    points[i] = to_view(Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i]));
    if (!any_labelled || labels[i] != 0) extend(points[i]);
  }
  std::vector<std::array<Eigen::Vector3d, 8>> corners;
  for (const OverlayBox& box : boxes) {
    corners.push_back(box_corners(box));
    for (Eigen::Vector3d& c : corners.back()) extend(c = to_view(c));
  }

  ColorImage image(params.width, params.height, 3, 0);
  for (std::size_t i = 0; i < image.data.size(); i += 3) {
    std::copy(params.background.begin(), params.background.end(), image.data.begin() + static_cast<std::ptrdiff_t>(i));
  }
  if (!(lo.array() <= hi.array()).all()) return image;  // nothing to draw

  const Eigen::Vector2d span = (hi - lo).cwiseMax(1e-3);
  const double scale = std::min((params.width - 2.0 * params.margin_px) / span.x(),
                                (params.height - 2.0 * params.margin_px) / span.y());  // pixels per metre
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  const auto to_pixel = [&](const Eigen::Vector3d& v) {
    return Eigen::Vector2d(0.5 * params.width + scale * (v.x() - centre.x()),
                           0.5 * params.height - scale * (v.y() - centre.y()));
  };

  // Points, nearest the viewer wins (a depth buffer of the "towards the viewer" coordinate).
  std::vector<double> nearest(static_cast<std::size_t>(params.width) * params.height,
                              -std::numeric_limits<double>::infinity());
  const auto colour_of = [&](std::uint16_t l) {
    return l == 0 ? params.rest : l == 1 ? params.plane : object_colour(static_cast<std::size_t>(l) - 2);
  };
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    const std::uint16_t l = labels.empty() ? 0 : labels[i];
    const int size = l >= 2 ? params.object_point_px : 1;
    const Eigen::Vector2d p = to_pixel(points[i]);
    const int u0 = static_cast<int>(std::floor(p.x())) - (size - 1) / 2;
    const int v0 = static_cast<int>(std::floor(p.y())) - (size - 1) / 2;
    const Rgb c = colour_of(l);
    for (int v = v0; v < v0 + size; ++v) {
      for (int u = u0; u < u0 + size; ++u) {
        if (u < 0 || v < 0 || u >= params.width || v >= params.height) continue;
        double& z = nearest[static_cast<std::size_t>(v) * params.width + u];
        if (points[i].z() < z) continue;
        z = points[i].z();
        std::copy(c.begin(), c.end(), &image.at(u, v));
      }
    }
  }

  cv::Mat m = wrap(image);
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    for (const auto& e : kEdges) {
      line2d(m, to_pixel(corners[k][static_cast<std::size_t>(e[0])]), to_pixel(corners[k][static_cast<std::size_t>(e[1])]),
             scalar(params.box), 1);
    }
  }
  if (params.draw_axes) {
    for (const OverlayBox& box : boxes) {
      const Eigen::Vector3d o = box.T_cam_obj.translation();
      const double len = axis_length(box, 0.0);
      const std::array<cv::Scalar, 3> axis_colours = {cv::Scalar(255, 0, 0), cv::Scalar(0, 255, 0), cv::Scalar(0, 0, 255)};
      for (int a = 0; a < 3; ++a) {
        line2d(m, to_pixel(to_view(o)), to_pixel(to_view(o + len * box.T_cam_obj.linear().col(a))),
               axis_colours[static_cast<std::size_t>(a)], 2);
      }
    }
  }
  Numbers numbers;
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    Eigen::Vector2d top(0, std::numeric_limits<double>::infinity());
    for (const Eigen::Vector3d& c : corners[k]) {
      const Eigen::Vector2d p = to_pixel(c);
      if (p.y() < top.y()) top = p;
    }
    numbers.write(m, std::to_string(k + 1), pixel(top + Eigen::Vector2d(-4.0, -6.0)), scalar(object_colour(k)));
  }
  if (params.scale_bar) {
    // The longest of 1 cm, 5 cm, 10 cm, 50 cm, 1 m, 5 m that takes at most a quarter of the width.
    double bar_m = 0.01;
    for (double candidate : {0.05, 0.1, 0.5, 1.0, 5.0}) {
      if (candidate * scale <= 0.25 * params.width) bar_m = candidate;
    }
    const int y = params.height - params.margin_px / 2 - 2, x0 = params.margin_px / 2 + 2;
    const int x1 = x0 + static_cast<int>(std::lround(bar_m * scale));
    cv::line(m, {x0, y}, {x1, y}, cv::Scalar(255, 255, 255), 2, cv::LINE_8);
    const std::string text = bar_m < 1.0 ? std::to_string(static_cast<int>(std::lround(bar_m * 100))) + " cm"
                                         : std::to_string(static_cast<int>(std::lround(bar_m))) + " m";
    label(m, text + (view == CloudView::side ? "  side view" : "  top view"), {x1 + 8, y + 4}, cv::Scalar(255, 255, 255));
  }
  return image;
}

}  // namespace pose6d::io
