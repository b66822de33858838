// The node's conversions and parameter rules on their own (no ROS master): depth encodings,
// camera_info, parameter values as text, and the last good estimator parameters.
#include <gtest/gtest.h>
#include <sensor_msgs/image_encodings.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "frame_from_messages.hpp"
#include "messages_from_result.hpp"
#include "node_params.hpp"
#include "pose6d/core/error.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::ros1;
using pose6d::test::expect_error;

namespace {

sensor_msgs::Image float_image(const std::vector<float>& metres, int width) {
  sensor_msgs::Image m;
  m.width = static_cast<std::uint32_t>(width);
  m.height = static_cast<std::uint32_t>(metres.size() / static_cast<std::size_t>(width));
  m.encoding = sensor_msgs::image_encodings::TYPE_32FC1;
  m.step = m.width * 4;
  m.data.resize(metres.size() * 4);
  std::memcpy(m.data.data(), metres.data(), m.data.size());
  return m;
}

}  // namespace

TEST(RosConversions, FloatMetresRoundToMillimetresAndInvalidIsZero) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const DepthImage d = depth_from_image(float_image({0.5f, 1.2344f, 1.2346f, nan, inf, -1.0f, 0.0f, 70.0f}, 4));
  ASSERT_EQ(d.width, 4);
  ASSERT_EQ(d.height, 2);
  EXPECT_EQ(d.data, (std::vector<std::uint16_t>{500, 1234, 1235, 0, 0, 0, 0, 0}));
  // Every millimetre value written as mm / 1000.0f comes back exactly.
  std::vector<float> all;
  for (int mm = 0; mm < 65536; ++mm) all.push_back(static_cast<float>(mm) / 1000.0f);
  const DepthImage back = depth_from_image(float_image(all, 256));
  for (int mm = 0; mm < 65536; ++mm) ASSERT_EQ(back.data[static_cast<std::size_t>(mm)], mm);
}

TEST(RosConversions, MillimetresAreCopiedHonouringTheStep) {
  sensor_msgs::Image m;
  m.width = 2;
  m.height = 2;
  m.encoding = sensor_msgs::image_encodings::TYPE_16UC1;
  m.step = 6;  // a padded row
  const std::uint16_t rows[6] = {1, 2, 999, 3, 4, 999};
  m.data.resize(12);
  std::memcpy(m.data.data(), rows, 12);
  EXPECT_EQ(depth_from_image(m).data, (std::vector<std::uint16_t>{1, 2, 3, 4}));
  m.data.resize(10);
  expect_error<InvalidArgument>([&] { depth_from_image(m); }, {"depth image", "step"});
  m.encoding = "bgr8";
  expect_error<InvalidArgument>([&] { depth_from_image(m); }, {"depth image: encoding 'bgr8'", "16UC1", "32FC1"});
  m.encoding = sensor_msgs::image_encodings::TYPE_16UC1;
  m.data.resize(12);
  m.is_bigendian = 1;
  expect_error<InvalidArgument>([&] { depth_from_image(m); }, {"big-endian"});
}

TEST(RosConversions, ColourChannelsComeOutRgb) {
  sensor_msgs::Image m;
  m.width = 1;
  m.height = 1;
  m.encoding = sensor_msgs::image_encodings::BGR8;
  m.step = 3;
  m.data = {10, 20, 30};
  const ColorImage c = color_from_image(m);
  EXPECT_EQ(c.data, (std::vector<std::uint8_t>{30, 20, 10}));
  m.encoding = "mono8";
  expect_error<InvalidArgument>([&] { color_from_image(m); }, {"colour image: encoding 'mono8'"});
}

TEST(RosConversions, CameraInfoGivesTheIntrinsicsOrNamesTheField) {
  sensor_msgs::CameraInfo info;
  info.width = 640;
  info.height = 480;
  info.K = {612.9, 0, 322.5, 0, 613.1, 248.2, 0, 0, 1};
  const CameraIntrinsics c = camera_from_info(info);
  EXPECT_EQ(c.fx, 612.9);
  EXPECT_EQ(c.fy, 613.1);
  EXPECT_EQ(c.cx, 322.5);
  EXPECT_EQ(c.cy, 248.2);
  EXPECT_EQ(c.depth_scale, 1.0);
  EXPECT_TRUE(has_zero_distortion(info));
  info.D = {0.1, 0, 0, 0, 0};
  EXPECT_FALSE(has_zero_distortion(info));
  info.K[0] = 0;  // uncalibrated
  expect_error<InvalidArgument>([&] { camera_from_info(info); }, {"camera_info", "K[0] (fx)"});
  info.K[0] = 600;
  info.width = 0;
  expect_error<InvalidArgument>([&] { camera_from_info(info); }, {"camera_info", "width and height"});
}

TEST(RosConversions, CovarianceBlocksAreSwappedIntoRosOrder) {
  estimate::Detection d;
  Eigen::Matrix<double, 6, 6> c;
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < 6; ++k) c(r, k) = 10 * r + k;
  d.covariance = c;
  const auto m = pose_with_covariance({}, d);
  // ROS (0) = x = library 3; ROS (3) = rot x = library 0.
  EXPECT_EQ(m.pose.covariance[0], c(3, 3));
  EXPECT_EQ(m.pose.covariance[3 * 6 + 3], c(0, 0));
  EXPECT_EQ(m.pose.covariance[0 * 6 + 3], c(3, 0));
  EXPECT_EQ(m.pose.covariance[5 * 6 + 2], c(2, 5));
}

TEST(RosParams, ValuesBecomeTheTextTheCliTakes) {
  EXPECT_EQ(param_text("preset", XmlRpc::XmlRpcValue("fast")), "fast");
  EXPECT_EQ(param_text("threads", XmlRpc::XmlRpcValue(4)), "4");
  EXPECT_EQ(param_text("eps", XmlRpc::XmlRpcValue(0.1)), "0.10000000000000001");  // reads back as 0.1
  EXPECT_EQ(std::stod(param_text("eps", XmlRpc::XmlRpcValue(0.1))), 0.1);
  EXPECT_EQ(param_text("workspace", XmlRpc::XmlRpcValue(false)), "false");
  XmlRpc::XmlRpcValue size;
  size[0] = 0.25;
  size[1] = 1;
  EXPECT_EQ(param_text("size", size), "0.25,1");
  XmlRpc::XmlRpcValue bad;
  bad[0] = "a";
  expect_error<InvalidArgument>([&] { param_text("size", bad); }, {"~size", "numbers"});
}

TEST(RosParams, NodeParamsNameTheFieldAndRange) {
  NodeParams p;
  EXPECT_NO_THROW(p.validate());
  p.filter_window = -1;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"NodeParams", "filter_window", "[0, 10000]"});
  p = NodeParams{};
  p.color_slop_s = std::nan("");
  expect_error<InvalidArgument>([&] { p.validate(); }, {"NodeParams", "color_slop_s", "[0, 1]"});
}

TEST(RosParams, ABadValueKeepsTheLastGoodOneAndIsReportedOnce) {
  EstimatorParameters e("locate");
  EXPECT_TRUE(e.update("locate", {{"eps", "0.03"}, {"preset", "fast"}}).empty());
  EXPECT_EQ(e.applied(), (estimate::ParamValues{{"eps", "0.03"}, {"preset", "fast"}}));
  // eps goes bad, preset changes: preset is taken, eps stays 0.03, the error names eps.
  const auto errors = e.update("locate", {{"eps", "-1"}, {"preset", "accurate"}});
  ASSERT_EQ(errors.size(), 1u);
  pose6d::test::expect_contains(errors[0], "~eps = '-1'");
  pose6d::test::expect_contains(errors[0], "keeping '0.03'");
  EXPECT_EQ(e.applied(), (estimate::ParamValues{{"eps", "0.03"}, {"preset", "accurate"}}));
  EXPECT_TRUE(e.update("locate", {{"eps", "-1"}, {"preset", "accurate"}}).empty());  // once per change
  // Unset on the server: back to the default.
  EXPECT_TRUE(e.update("locate", {}).empty());
  EXPECT_TRUE(e.applied().empty());
  // An unknown method keeps the one in force.
  const auto method = e.update("nope", {});
  ASSERT_EQ(method.size(), 1u);
  pose6d::test::expect_contains(method[0], "~method = 'nope'");
  EXPECT_EQ(e.method(), "locate");
  EXPECT_EQ(e.estimator().name(), "locate");
}
