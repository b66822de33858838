#include "pose6d/io/overlay.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "pose6d/core/error.hpp"
#include "test_support.hpp"

using namespace pose6d;

namespace {

io::Rgb pixel_at(const ColorImage& image, int u, int v) { return {image.at(u, v, 0), image.at(u, v, 1), image.at(u, v, 2)}; }

bool is_black(const io::Rgb& c) { return c[0] == 0 && c[1] == 0 && c[2] == 0; }

Eigen::Vector2d project(const CameraIntrinsics& c, const Eigen::Vector3d& p) {
  return {c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy};
}

// A 200 x 120 x 80 mm box 0.8 m in front of the camera, turned so that all 8 corners show apart.
io::OverlayBox test_box() {
  io::OverlayBox box;
  box.T_cam_obj.linear() =
      (Eigen::AngleAxisd(-2.0, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  box.T_cam_obj.translation() = Eigen::Vector3d(0.05, -0.02, 0.8);
  box.size_m = Eigen::Vector3d(0.2, 0.12, 0.08);
  return box;
}

std::size_t count_colour(const ColorImage& image, const io::Rgb& c) {
  std::size_t n = 0;
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) n += pixel_at(image, u, v) == c;
  return n;
}

}  // namespace

TEST(Overlay, BoxCornersFollowTheBitOrder) {
  io::OverlayBox box;
  box.size_m = Eigen::Vector3d(2, 4, 6);
  box.T_cam_obj.translation() = Eigen::Vector3d(10, 0, 0);
  const auto c = io::box_corners(box);
  EXPECT_TRUE(c[0].isApprox(Eigen::Vector3d(9, -2, -3)));
  EXPECT_TRUE(c[7].isApprox(Eigen::Vector3d(11, 2, 3)));
  EXPECT_TRUE(c[5].isApprox(Eigen::Vector3d(11, -2, 3)));  // bits 0 and 2
}

TEST(Overlay, ProjectedBoxCornersAreColouredAndTheRestUntouched) {
  const CameraIntrinsics camera;
  ColorImage image(camera.width, camera.height, 3, 0);
  const io::OverlayBox box = test_box();
  io::draw_boxes(image, camera, {box});
  const io::Rgb colour = io::object_colour(0);
  for (const Eigen::Vector3d& corner : io::box_corners(box)) {
    const Eigen::Vector2d p = project(camera, corner);
    const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
    ASSERT_TRUE(u >= 0 && v >= 0 && u < image.width && v < image.height);
    EXPECT_EQ(pixel_at(image, u, v), colour) << "corner at " << u << "," << v;
  }
  // The x axis ends in red, 0.75 x the length from the centre.
  const Eigen::Vector3d x_end = box.T_cam_obj * Eigen::Vector3d(0.75 * 0.2, 0, 0);
  const Eigen::Vector2d px = project(camera, x_end);
  const io::Rgb red{255, 0, 0};
  EXPECT_EQ(pixel_at(image, static_cast<int>(std::lround(px.x())), static_cast<int>(std::lround(px.y()))), red);
  // Far from the box nothing changed.
  EXPECT_TRUE(is_black(pixel_at(image, 5, 5)));
  EXPECT_TRUE(is_black(pixel_at(image, 630, 470)));
  // A second box gets the second colour.
  io::OverlayBox second = box;
  second.T_cam_obj.translation().x() -= 0.3;
  ColorImage two(camera.width, camera.height, 3, 0);
  io::draw_boxes(two, camera, {box, second});
  EXPECT_GT(count_colour(two, io::object_colour(1)), 100u);
  EXPECT_NE(io::object_colour(0), io::object_colour(1));
}

TEST(Overlay, BoxesBehindOrAcrossTheCameraAreClippedNotDrawnWrong) {
  const CameraIntrinsics camera;
  ColorImage image(camera.width, camera.height, 3, 0);
  io::OverlayBox behind = test_box();
  behind.T_cam_obj.translation().z() = -0.8;
  io::OverlayStyle style;
  style.number_boxes = false;
  io::draw_boxes(image, camera, {behind}, style);
  EXPECT_EQ(count_colour(image, {0, 0, 0}), static_cast<std::size_t>(camera.width) * camera.height);
  io::OverlayBox across = test_box();
  across.T_cam_obj.translation().z() = 0.0;  // straddles the camera plane
  io::draw_boxes(image, camera, {across}, style);
  EXPECT_GT(count_colour(image, io::object_colour(0)), 0u);
}

TEST(Overlay, DrawBoxesRejectsImagesThatDoNotMatchTheCamera) {
  const CameraIntrinsics camera;
  ColorImage small(320, 240, 3, 0);
  test::expect_error<InvalidArgument>([&] { io::draw_boxes(small, camera, {test_box()}); }, {"320x240", "640x480"});
  ColorImage grey(640, 480, 1, 0);
  test::expect_error<InvalidArgument>([&] { io::draw_boxes(grey, camera, {}); }, {"3-channel"});
  io::OverlayBox bad = test_box();
  bad.size_m.x() = std::nan("");
  ColorImage image(640, 480, 3, 0);
  test::expect_error<InvalidArgument>([&] { io::draw_boxes(image, camera, {bad}); }, {"box 0"});
}

TEST(Overlay, DepthToGreyIsBrightNearDarkFarBlackWhereUnmeasured) {
  DepthImage depth(4, 1, 1, 0);
  depth.data = {0, 500, 1000, 1500};
  const ColorImage grey = io::depth_to_grey(depth);
  ASSERT_EQ(grey.channels, 3);
  EXPECT_TRUE(is_black(pixel_at(grey, 0, 0)));
  EXPECT_GT(grey.at(1, 0), grey.at(2, 0));
  EXPECT_GT(grey.at(2, 0), grey.at(3, 0));
  EXPECT_GT(grey.at(3, 0), 0);
  EXPECT_EQ(grey.at(2, 0, 0), grey.at(2, 0, 2));
}

TEST(Overlay, ViewFrameHasZAlongTheNormalAndTheCameraAboveItsOrigin) {
  // A floor 0.6 m below a level camera: n = (0, -1, 0) (towards the camera), d = 0.6.
  const Eigen::Isometry3d T = io::view_frame_from_plane(Eigen::Vector3d(0, -1, 0), 0.6);
  EXPECT_TRUE((T * Eigen::Vector3d::Zero()).isApprox(Eigen::Vector3d(0, 0, 0.6)));
  EXPECT_NEAR((T * Eigen::Vector3d(0.3, 0.6, 2.0)).z(), 0.0, 1e-12);         // on the floor
  EXPECT_TRUE((T.linear() * Eigen::Vector3d(0, 0, 1)).isApprox(Eigen::Vector3d(0, 1, 0)));  // forward = y
  EXPECT_TRUE((T.linear() * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
  test::expect_error<InvalidArgument>([] { io::view_frame_from_plane(Eigen::Vector3d::Zero(), 1.0); }, {"normal"});
}

TEST(Overlay, CloudViewsShowPlaneObjectAndBoxAtTheRequestedSize) {
  // A floor grid 0.6 m below the camera and a 10 cm cube of points standing on it, right of centre.
  PointCloud cloud;
  std::vector<std::uint16_t> labels;
  const auto add = [&](double x, double y, double z, std::uint16_t l) {
    cloud.x.push_back(static_cast<float>(x));
    cloud.y.push_back(static_cast<float>(y));
    cloud.z.push_back(static_cast<float>(z));
    labels.push_back(l);
  };
  for (double x = -0.5; x <= 0.5; x += 0.01)
    for (double z = 0.8; z <= 1.6; z += 0.01) add(x, 0.6, z, 1);
  for (double a = -0.05; a <= 0.05; a += 0.005)
    for (double b = -0.05; b <= 0.05; b += 0.005) {
      add(0.3 + a, 0.5 + b, 1.15, 2);   // front face
      add(0.3 + a, 0.5, 1.2 + b, 2);    // top face
    }
  add(std::nan(""), 0, 0, 0);  // invalid points are skipped
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  io::OverlayBox box;
  box.T_cam_obj.linear() = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished();  // z up (-y_cam)
  box.T_cam_obj.translation() = Eigen::Vector3d(0.3, 0.55, 1.2);
  box.size_m = Eigen::Vector3d(0.1, 0.1, 0.1);

  io::CloudViewParams params;
  params.width = 400;
  params.height = 300;
  params.T_view_cam = io::view_frame_from_plane(Eigen::Vector3d(0, -1, 0), 0.6);
  for (const io::CloudView view : {io::CloudView::top, io::CloudView::side}) {
    const ColorImage image = io::render_cloud_view(cloud, labels, {box}, view, params);
    EXPECT_EQ(image.width, 400);
    EXPECT_EQ(image.height, 300);
    EXPECT_GT(count_colour(image, params.plane), view == io::CloudView::top ? 5000u : 60u);  // side: one row, a dot per 1 cm
    EXPECT_GT(count_colour(image, io::object_colour(0)), 20u);
    EXPECT_GT(count_colour(image, params.box), 20u);
    // The cube is right of the picture's centre in the top view, in the middle of the floor's depth
    // range in the side view; either way its pixels sit where the box is drawn.
    double u_sum = 0, n = 0;
    for (int v = 0; v < image.height; ++v)
        for (int u = 0; u < image.width; ++u)
        if (pixel_at(image, u, v) == io::object_colour(0)) u_sum += u, ++n;
    ASSERT_GT(n, 0);
    if (view == io::CloudView::top) {
      EXPECT_GT(u_sum / n, 0.7 * image.width);
    } else {
      EXPECT_NEAR(u_sum / n, 0.5 * image.width, 0.1 * image.width);
    }
  }
  std::vector<std::uint16_t> short_labels(3, 0);
  test::expect_error<InvalidArgument>([&] { io::render_cloud_view(cloud, short_labels, {}, io::CloudView::top); },
                                      {"3 labels"});
  params.width = 10;
  test::expect_error<InvalidArgument>([&] { io::render_cloud_view(cloud, labels, {}, io::CloudView::top, params); },
                                      {"margins"});
}

TEST(Overlay, CloudViewParamsNameTheBadField) {
  EXPECT_NO_THROW(io::CloudViewParams().validate());
  io::CloudViewParams p;
  p.margin_px = -1;
  test::expect_error<InvalidArgument>([&] { p.validate(); }, {"CloudViewParams.margin_px must be >= 0, got -1"});
  p = io::CloudViewParams();
  p.height = 49;  // margins of 24 px leave no pixel
  test::expect_error<InvalidArgument>([&] { p.validate(); }, {"CloudViewParams.height must be > 2 margin_px + 1 = 49", "got 49"});
  p = io::CloudViewParams();
  p.object_point_px = 0;
  test::expect_error<InvalidArgument>([&] { p.validate(); }, {"CloudViewParams.object_point_px must be >= 1, got 0"});
  p = io::CloudViewParams();
  p.T_view_cam.translation().x() = std::nan("");
  test::expect_error<InvalidArgument>([&] { io::render_cloud_view(PointCloud(), {}, {}, io::CloudView::side, p); },
                                      {"CloudViewParams.T_view_cam must be finite"});
}
