// The one rule for which images belong to a frame, and the frames of a BOP dataset.
#include "pose6d/io/bop_frames.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "pose6d/core/error.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "test_support.hpp"

using namespace pose6d;
using pose6d::test::expect_error;
using pose6d::test::TempDir;

namespace fs = std::filesystem;

namespace {
// A dataset of one scene (id 3) with images 0, 1, 2: image 0 has a .png depth, image 1 a .tif
// depth and a .jpg colour image, image 2 no depth at all.
void make_dataset(const std::string& root) {
  fs::create_directories(root);
  const io::BopDataset d(root);
  fs::create_directories(d.scene_dir("test", 3) + "/depth");
  fs::create_directories(d.scene_dir("test", 3) + "/rgb");
  CameraIntrinsics camera = CameraIntrinsics::realsense_d435();
  io::write_camera_json(d.camera_path(), camera);
  test::write_text(d.scene_camera_path("test", 3),
                   R"({"0": {"cam_K": [617.3, 0, 323, 0, 617.3, 237.1, 0, 0, 1], "depth_scale": 1.0},
                       "1": {"cam_K": [617.3, 0, 323, 0, 617.3, 237.1, 0, 0, 1], "depth_scale": 0.1},
                       "2": {"cam_K": [617.3, 0, 323, 0, 617.3, 237.1, 0, 0, 1], "depth_scale": 1.0}})");
  const DepthImage depth(8, 6, 1, 500);
  io::write_png16(d.image_path("test", 3, "depth", 0, ".png"), depth);
  io::write_png16(d.image_path("test", 3, "depth", 1, ".tif"), depth);
  io::write_color(d.image_path("test", 3, "rgb", 1, ".jpg"), ColorImage(8, 6, 3, 100));
}
}  // namespace

TEST(BopFrames, OneRuleForDepthAndColourFiles) {
  TempDir dir;
  make_dataset(dir.file("ds"));
  const io::BopDataset d(dir.file("ds"));
  EXPECT_EQ(io::find_depth_image(d, "test", 3, 0), d.image_path("test", 3, "depth", 0, ".png"));
  EXPECT_EQ(io::find_depth_image(d, "test", 3, 1), d.image_path("test", 3, "depth", 1, ".tif"));
  EXPECT_EQ(io::find_depth_image(d, "test", 3, 2), "");
  EXPECT_EQ(io::find_color_image(d, "test", 3, 1), d.image_path("test", 3, "rgb", 1, ".jpg"));
  EXPECT_EQ(io::find_color_image(d, "test", 3, 0), "");

  const io::BopFrameList all = io::list_bop_frames(d, {});
  ASSERT_EQ(all.frames.size(), 2u);  // image 2 has no depth: skipped and listed
  EXPECT_EQ(all.frames[0].im_id, 0);
  EXPECT_EQ(all.frames[1].im_id, 1);
  EXPECT_DOUBLE_EQ(all.frames[1].camera.depth_scale, 0.1);
  EXPECT_EQ(all.frames[1].camera.width, 640);  // from camera.json
  ASSERT_EQ(all.skipped.size(), 1u);
  EXPECT_EQ(all.skipped[0], d.image_path("test", 3, "depth", 2));

  io::BopFrameSelection targets;
  targets.targets = std::vector<io::Target>{{3, 1, 5, 2}};
  const io::BopFrameList listed = io::list_bop_frames(d, targets);
  ASSERT_EQ(listed.frames.size(), 1u);
  EXPECT_EQ(listed.frames[0].im_id, 1);
  ASSERT_EQ(listed.frames[0].targets.size(), 1u);
  EXPECT_EQ(listed.frames[0].targets[0], std::make_pair(5, 2));

  io::BopFrameSelection wrong_scene;
  wrong_scene.scenes = {4};
  expect_error<InvalidArgument>([&] { io::list_bop_frames(d, wrong_scene); }, {"has no scene 4 in split 'test'"});
  io::BopFrameSelection only_two;
  only_two.images = {2};
  expect_error<IoError>([&] { io::list_bop_frames(d, only_two); }, {"000002.png", "no depth image"});
}

TEST(BopFrames, LooseFoldersOfFrames) {
  TempDir dir;
  fs::create_directories(dir.file("depth"));
  fs::create_directories(dir.file("rgb"));
  io::write_png16(dir.file("depth/b.png"), DepthImage(4, 4, 1, 1));
  io::write_png16(dir.file("depth/a.TIF"), DepthImage(4, 4, 1, 1));
  test::write_text(dir.file("depth/notes.txt"), "not an image");
  const std::vector<std::string> files = io::list_depth_images(dir.file("depth"));
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(fs::path(files[0]).filename(), "a.TIF");
  EXPECT_EQ(fs::path(files[1]).filename(), "b.png");
  io::write_color(dir.file("rgb/b.jpg"), ColorImage(4, 4, 3, 0));
  EXPECT_EQ(io::matching_color_image(dir.file("rgb"), files[1]), dir.file("rgb/b.jpg"));
  expect_error<IoError>([&] { io::matching_color_image(dir.file("rgb"), files[0]); }, {"no colour image for depth frame"});
  expect_error<InvalidArgument>([&] { io::list_depth_images(dir.file("rgb")); }, {"holds no depth images"});
}
