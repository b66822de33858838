// The estimator interface: methods by name, named parameters, the plane locator behind it, the
// label image, the BOP rows of a frame, and the frame's own checks.
#include "pose6d/estimate/estimator.hpp"

#include <gtest/gtest.h>

#include <limits>

#include <numeric>

#include "pose6d/core/error.hpp"
#include "pose6d/core/transform.hpp"
#include "pose6d/estimate/bop_runner.hpp"
#include "pose6d/estimate/labels.hpp"
#include "pose6d/estimate/locate_method.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::estimate;
using pose6d::test::expect_error;

namespace {
Frame box_frame() {
  const synth::BoxSceneParams p;
  const synth::BoxScene scene = synth::make_box_scene(p);
  Frame f;
  f.name = "box.png";
  f.depth = scene.depth;
  f.camera = p.camera;
  f.T_world_cam = scene.T_world_cam;
  return f;
}
}  // namespace

TEST(Estimator, MethodsAreFoundByNameAndListTheirParameters) {
  ASSERT_FALSE(methods().empty());
  const MethodInfo& locate = find_method("locate");
  EXPECT_EQ(locate.name, "locate");
  EXPECT_FALSE(locate.needs_models);
  for (const char* p : {"preset", "size", "plane_threshold", "max_iterations", "eps", "min_object_points", "decimation",
                        "radius_filter", "surface_breaks", "colour_join", "occlusion_merge", "containers", "ray_smoothing",
                        "threads", "seed"}) {
    EXPECT_TRUE(std::any_of(locate.params.begin(), locate.params.end(), [&](const ParamSpec& s) { return s.name == p; })) << p;
  }
  expect_error<InvalidArgument>([] { find_method("icp"); }, {"unknown method 'icp'", "locate"});
  expect_error<InvalidArgument>([] { make_estimator("locate", {{"epsilon", "0.01"}}); },
                                {"locate: unknown parameter 'epsilon'", "eps"});
  EXPECT_EQ(make_estimator("locate")->name(), "locate");
}

// A later stage's method joins the registry at start-up (the learn stage's pointnet does so).
TEST(Estimator, ALaterStagesMethodIsRegisteredOnceAndMadeByName) {
  class Constant : public Estimator {
   public:
    const std::string& name() const override { return name_; }
    EstimateResult estimate(const Frame&) override {
      EstimateResult r;
      r.detections.emplace_back().obj_id = 7;
      return r;
    }
   private:
    std::string name_ = "constant_test";
  };
  MethodInfo m;
  m.name = "constant_test";
  m.summary = "one detection of obj 7";
  m.params = {{"unused", "a parameter", "", {}}};
  m.make = [](const ParamValues&, std::shared_ptr<const model::ModelDatabase>) { return std::make_unique<Constant>(); };
  const std::size_t before = methods().size();
  add_method(m);
  EXPECT_EQ(methods().size(), before + 1);
  EXPECT_EQ(methods().front().name, "locate");  // the stage's own stay first
  EXPECT_EQ(make_estimator("constant_test", {{"unused", "1"}})->estimate(box_frame()).detections.at(0).obj_id, 7);
  expect_error<InvalidArgument>([&] { add_method(m); }, {"'constant_test' is registered already"});
  MethodInfo no_make;
  no_make.name = "no_make_test";
  expect_error<InvalidArgument>([&] { add_method(no_make); }, {"'no_make_test' has no make function"});
}

TEST(Estimator, NamedValuesSetTheFieldsTheyName) {
  const LocateParams p = locate_params({{"preset", "fast"}, {"eps", "0.015"}, {"min_object_points", "80"},
                                        {"max_iterations", "300"}, {"plane_threshold", "0.008"}, {"size", "0.2,0.12"},
                                        {"radius_filter", "on"}, {"occlusion_merge", "off"}, {"decimation", "3"},
                                        {"threads", "2"}, {"seed", "9"}, {"containers", "off"}, {"colour_join", "off"}});
  const LocateParams fast = LocateParams::fast();
  EXPECT_EQ(p.segment.plane.sample_size, fast.segment.plane.sample_size);  // the preset underneath
  EXPECT_DOUBLE_EQ(p.segment.dbscan.eps_m, 0.015);
  EXPECT_EQ(p.segment.dbscan.min_points, fast.segment.dbscan.min_points);  // not what min_object_points sets
  EXPECT_EQ(p.min_object_points, 80u);
  EXPECT_EQ(p.segment.plane.max_iterations, 300);
  EXPECT_DOUBLE_EQ(p.segment.plane.distance_threshold_m, 0.008);
  EXPECT_DOUBLE_EQ(p.segment.removal.distance_m, 0.008);
  ASSERT_TRUE(p.size_m.has_value());
  EXPECT_FLOAT_EQ(p.size_m->x(), 0.2f);
  EXPECT_TRUE(p.segment.use_radius_filter);
  EXPECT_FALSE(p.segment.use_occlusion_merge);
  EXPECT_EQ(p.decimation, 3);
  EXPECT_EQ(p.threads, 2);
  EXPECT_EQ(p.segment.seed, 9u);
  EXPECT_FALSE(p.containers.enabled);
  EXPECT_FALSE(p.segment.breaks.join_same_colour);
  // The defaults: the standard preset, with the occlusion merge on and the radius filter off.
  const LocateParams d = locate_params({});
  EXPECT_EQ(d.decimation, 2);
  EXPECT_TRUE(d.segment.use_occlusion_merge);
  EXPECT_FALSE(d.segment.use_radius_filter);
  EXPECT_TRUE(d.containers.enabled);
  EXPECT_TRUE(d.segment.breaks.join_same_colour);  // only where a colour image is given
  EXPECT_FALSE(d.segment.breaks.use_colour);
  EXPECT_FALSE(d.segment.use_clip);

  expect_error<InvalidArgument>([] { locate_params({{"eps", "-1"}}); }, {"locate: eps must be > 0"});
  expect_error<InvalidArgument>([] { locate_params({{"eps", "two"}}); }, {"locate: eps must be a number, got 'two'"});
  expect_error<InvalidArgument>([] { locate_params({{"size", "0.2"}}); },
                                {"size must be 2 comma-separated numbers, got '0.2'"});
  expect_error<InvalidArgument>([] { locate_params({{"decimation", "17"}}); }, {"decimation must be in [1, 16], got 17"});
  expect_error<InvalidArgument>([] { locate_params({{"radius_filter", "maybe"}}); }, {"radius_filter must be on or off"});
  expect_error<InvalidArgument>([] { locate_params({{"preset", "quick"}}); }, {"unknown preset 'quick'"});
  expect_error<InvalidArgument>([] { locate_params({{"max_iterations", "2.5"}}); },
                                {"max_iterations must be an integer, got '2.5'"});
}

// The pose's point budget by name: 0 = every point.
TEST(Estimator, NamedPosePointBudgetSetsItsField) {
  EXPECT_EQ(locate_params({}).max_pose_points, 8000u);
  EXPECT_EQ(locate_params({{"max_pose_points", "3000"}}).max_pose_points, 3000u);
  EXPECT_EQ(locate_params({{"max_pose_points", "0"}}).max_pose_points, 0u);
  EXPECT_EQ(locate_params({{"preset", "accurate"}}).max_pose_points, 0u);
  expect_error<InvalidArgument>([] { locate_params({{"max_pose_points", "-5"}}); }, {"max_pose_points must be in [0,", "-5"});
}

// The support count's grid by name: 0 = every point.
TEST(Estimator, NamedChoiceGridSetsItsField) {
  const LocateParams d = locate_params({});
  EXPECT_EQ(d.segment.workspace.choice_grid_width, 160);
  const LocateParams p = locate_params({{"choice_grid", "0"}});
  EXPECT_EQ(p.segment.workspace.choice_grid_width, std::numeric_limits<int>::max());
  EXPECT_EQ(locate_params({{"choice_grid", "80"}}).segment.workspace.choice_grid_width, 80);
  expect_error<InvalidArgument>([] { locate_params({{"choice_grid", "-1"}}); }, {"locate: choice_grid must be in [0,", "-1"});
  expect_error<InvalidArgument>([] { locate_params({{"choice_grid", "x"}}); }, {"choice_grid must be an integer, got 'x'"});
}

TEST(Estimator, LocateThroughTheInterfaceIsThePlaneLocator) {
  Frame f = box_frame();
  PlaneLocator direct;
  const LocateResult expected = direct.locate(f.depth, f.camera, f.T_world_cam);
  ASSERT_TRUE(expected.ok());
  auto estimator = make_estimator("locate");
  const EstimateResult r = estimator->estimate(f);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.detections.size(), expected.objects.size());
  double score_sum = 0;
  for (std::size_t k = 0; k < r.detections.size(); ++k) {
    const Detection& d = r.detections[k];
    const LocatedObject& o = expected.objects[k];
    EXPECT_EQ(d.obj_id, 0);
    EXPECT_TRUE(d.T_cam_obj.isApprox(o.T_cam_obj, 0.0));  // bit-identical
    ASSERT_TRUE(d.T_world_obj.has_value());
    EXPECT_TRUE(d.T_world_obj->isApprox(*o.T_world_obj, 0.0));
    EXPECT_EQ(d.extents_m, Eigen::Vector3d(o.length, o.width, o.height));
    EXPECT_EQ(d.point_count, o.point_count);
    EXPECT_EQ(d.pixels, o.indices);
    EXPECT_GT(d.score, 0.0);
    EXPECT_LE(d.score, 1.0);
    score_sum += d.score;
  }
  EXPECT_NEAR(score_sum, 1.0, 1e-12);  // each object's share of the located points
  ASSERT_TRUE(r.plane.has_value());
  EXPECT_EQ(r.plane->pixels, expected.plane_indices);
  EXPECT_EQ(r.timings.stages.size(), 7u);  // deproject plane choose removal workspace cluster pose
  EXPECT_GT(r.timings.total_ms, 0.0);

  // The label image: 1 on the plane's pixels, 2 on the first object's, 0 elsewhere.
  const LabelImage labels = label_image(r, f.width(), f.height());
  std::size_t plane = 0, object = 0;
  for (std::uint16_t v : labels.data) plane += v == 1, object += v == 2;
  EXPECT_EQ(plane, r.plane->pixels.size());
  EXPECT_EQ(object, r.detections[0].pixels.size());
  expect_error<InvalidArgument>([&] { point_labels(r, 100); }, {"point_labels: pixel", "outside the frame of 100 points"});
}

TEST(Estimator, FramesCheckThemselves) {
  Frame empty;
  empty.name = "nothing.png";
  expect_error<InvalidArgument>([&] { empty.validate(); }, {"nothing.png", "neither a depth image nor a point cloud"});
  Frame f = box_frame();
  f.color = ColorImage(10, 10, 3, 0);
  expect_error<InvalidArgument>([&] { make_estimator("locate")->estimate(f); }, {"box.png", "colour image is 10x10"});
  f.color.reset();
  f.region.mask = LabelImage(4, 4, 1, 1);
  expect_error<InvalidArgument>([&] { f.validate(); }, {"the mask is 4x4", "640x480"});
  f.region.mask.reset();
  Eigen::Isometry3d skew = Eigen::Isometry3d::Identity();
  skew.linear()(0, 1) = 0.5;
  f.T_world_cam = skew;
  expect_error<InvalidArgument>([&] { f.validate(); }, {"box.png", "T_world_cam is not a rigid transform"});
  Frame cloud;
  cloud.cloud = test::cloud_of({{0, 0, 1}, {0.1f, 0, 1}});
  cloud.region.roi = Eigen::Vector4i(0, 0, 2, 2);
  expect_error<InvalidArgument>([&] { cloud.validate(); }, {"needs an organised frame", "unorganised cloud of 2 points"});
}

TEST(BopRows, UnidentifiedDetectionsTakeTheTargetsBySize) {
  io::BopFrame frame;
  frame.scene_id = 2;
  frame.im_id = 7;
  frame.targets = {{4, 1}, {9, 2}};  // obj 4 once, obj 9 twice
  EstimateResult r;
  const auto detection = [](double size, double score) {
    Detection d;
    d.extents_m = Eigen::Vector3d(size, size, size);
    d.score = score;
    d.T_cam_obj.translation() = Eigen::Vector3d(size, 0, 1);
    return d;
  };
  r.detections = {detection(0.05, 0.5), detection(0.10, 0.3), detection(0.02, 0.2)};
  Detection known = detection(0.2, 0.9);
  known.obj_id = 12;  // an identified detection keeps its id
  r.detections.push_back(known);

  TargetAssignment by_size;
  by_size.model_volumes_m3 = {{4, 0.001}, {9, 0.0001}};  // obj 4 is the larger model
  const std::vector<io::BopResult> rows = result_rows(frame, r, by_size, 0.25);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].obj_id, 12);
  // Largest model first gets the largest detection: 4 <- 0.10, then 9 <- 0.05 and 9 <- 0.02.
  EXPECT_EQ(rows[1].obj_id, 4);
  EXPECT_DOUBLE_EQ(rows[1].t_mm.x(), 100.0);
  EXPECT_EQ(rows[2].obj_id, 9);
  EXPECT_DOUBLE_EQ(rows[2].t_mm.x(), 50.0);
  EXPECT_EQ(rows[3].obj_id, 9);
  EXPECT_DOUBLE_EQ(rows[3].t_mm.x(), 20.0);
  for (const io::BopResult& row : rows) {
    EXPECT_EQ(row.scene_id, 2);
    EXPECT_EQ(row.im_id, 7);
    EXPECT_DOUBLE_EQ(row.time_s, 0.25);
  }

  TargetAssignment as_nine;
  as_nine.obj_id = 9;  // the best detections as obj 9, as many as the targets ask for 9
  const std::vector<io::BopResult> nines = result_rows(frame, r, as_nine, 0.25);
  ASSERT_EQ(nines.size(), 3u);
  EXPECT_EQ(nines[1].obj_id, 9);
  EXPECT_DOUBLE_EQ(nines[1].score, 0.5);
  EXPECT_DOUBLE_EQ(nines[2].score, 0.3);

  TargetAssignment none;
  none.have_targets = false;
  expect_error<InvalidArgument>([&] { result_rows(frame, r, none, 0.0); }, {"without a targets file", "obj_id"});
}
