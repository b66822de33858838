#include "pose6d/io/camera_json.hpp"

#include <gtest/gtest.h>

#include "pose6d/core/error.hpp"
#include "test_support.hpp"

using namespace pose6d;
using pose6d::test::shared_data;
using pose6d::test::TempDir;
using pose6d::test::write_text;

TEST(CameraJson, ReadsTheLmoCameraJson) {
  POSE6D_REQUIRE_DATA();
  const CameraIntrinsics c = io::read_camera_json(shared_data("lmo/camera.json"));
  EXPECT_EQ(c.fx, 572.4114);
  EXPECT_EQ(c.fy, 573.57043);
  EXPECT_EQ(c.cx, 325.2611);
  EXPECT_EQ(c.cy, 242.04899);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_EQ(c.depth_scale, 1.0);
}

TEST(CameraJson, ReadsASceneCameraEntryWithCamK) {
  POSE6D_REQUIRE_DATA();
  const CameraIntrinsics c = io::read_camera_json(shared_data("lmo/sam6d_example_camera.json"));
  EXPECT_EQ(c.fx, 572.4114);
  EXPECT_EQ(c.cy, 242.04899);
  EXPECT_EQ(c.width, 0);  // not in a scene_camera entry: taken from the image
}

TEST(CameraJson, ReadsARealSenseCameraParamsFile) {
  POSE6D_REQUIRE_DATA();
  // The values of /work/shared/data/README.md's uoc section, read off the file by eye.
  const CameraIntrinsics c = io::read_camera_json(shared_data("uoc/camera_params.json"));
  EXPECT_EQ(c.fx, 612.937);
  EXPECT_EQ(c.fy, 613.173);
  EXPECT_EQ(c.cx, 322.549);
  EXPECT_EQ(c.cy, 248.158);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_EQ(c.metres_per_unit(), 1e-3);  // depth in millimetres
}

TEST(CameraJson, ARealSenseFileWithoutItsSizeNamesTheKey) {
  const std::string text = R"({"fx": 600, "fy": 600, "x_offset": 320, "y_offset": 240, "img_width": 640})";
  pose6d::test::expect_error<FormatError>([&] { io::read_camera_json_from_memory(text, "cam_params.json"); },
                                          {"cam_params.json", "img_height"});
}

TEST(CameraJson, WriteReadRoundTrip) {
  TempDir dir;
  CameraIntrinsics c;
  c.fx = 525.123456789;
  c.depth_scale = 0.2;
  io::write_camera_json(dir.file("cam.json"), c);
  const CameraIntrinsics back = io::read_camera_json(dir.file("cam.json"));
  EXPECT_EQ(back.fx, c.fx);
  EXPECT_EQ(back.depth_scale, 0.2);
  EXPECT_EQ(back.width, 640);
}

TEST(CameraJson, BadFilesGiveNamedErrors) {
  TempDir dir;
  auto expect_error = [&](const std::string& name, const std::string& text, const std::string& needle) {
    const std::string path = dir.file(name);
    write_text(path, text);
    try {
      io::read_camera_json(path);
      FAIL() << "accepted " << text;
    } catch (const FormatError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
  };
  expect_error("zero.json", R"({"fx":0,"fy":1,"cx":1,"cy":1,"width":640,"height":480})", "fx");
  expect_error("neg.json", R"({"fx":500,"fy":-1,"cx":1,"cy":1,"width":640,"height":480})", "fy");
  expect_error("string.json", R"({"fx":"NaN","fy":1,"cx":1,"cy":1,"width":640,"height":480})", "fx");
  expect_error("missing.json", R"({"fx":500,"fy":500,"cx":1,"width":640,"height":480})", "'cy'");
  expect_error("malformed.json", R"({"fx":500,)", "malformed JSON");
  expect_error("camk.json", R"({"cam_K":[1,2,3]})", "cam_K");
  expect_error("width.json", R"({"fx":500,"fy":500,"cx":1,"cy":1,"width":64.5,"height":480})", "width");
  expect_error("array.json", R"([1,2,3])", "object");
  EXPECT_THROW(io::read_camera_json(dir.file("absent.json")), IoError);
}

TEST(CameraJson, AFolderIsAnIoError) {
  TempDir dir;
  EXPECT_THROW(io::read_camera_json(dir.path().string()), IoError);
}

TEST(CameraJson, PicksAnEntryOfAWholeSceneCameraFile) {
  POSE6D_REQUIRE_DATA();
  const std::string path = shared_data("lmo/test/000002/scene_camera.json");
  const CameraIntrinsics c = io::read_camera(path, 3);
  EXPECT_EQ(c.fx, 572.4114);
  EXPECT_EQ(c.cx, 325.2611);
  EXPECT_EQ(c.width, 0);
  try {
    io::read_camera(path, 4);  // image 4 is not in LM-O's test subset
    FAIL() << "accepted a missing image id";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("image id 4"), std::string::npos) << e.what();
  }
  // Without an id it must be a single camera, not a whole scene file.
  try {
    io::read_camera(path);
    FAIL() << "accepted a whole scene_camera.json as one camera";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("whole scene_camera.json"), std::string::npos) << e.what();
  }
}
