// Verification by rendering (registration/verify.hpp): the pixel classes on frames whose answer is
// known by construction (a flat square before a flat wall), and the score on rendered frames of the
// LM-O models: the true pose, the pose moved towards the camera, a true pose mostly hidden, a point
// model, a mask; bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "pose6d/core/error.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/registration/verify.hpp"
#include "pose6d/synth/renderer.hpp"
#include "pose6d/synth/room_layout.hpp"
#include "test_support.hpp"

namespace pose6d::registration {
namespace {

using test::expect_error;

const model::ModelDatabase& lmo() {
  static const model::ModelDatabase db = model::load_bop_models(test::shared_data("lmo"));
  return db;
}

CameraIntrinsics camera640() {
  CameraIntrinsics c;  // D435 640x480
  c.depth_scale = 0.1;  // 0.1 mm units: the quantisation stays far below the tolerance
  return c;
}

// Metres to raw depth units (0 where nothing was drawn).
DepthImage to_raw(const Image<float>& z, const CameraIntrinsics& camera) {
  DepthImage d(z.width, z.height);
  for (std::size_t i = 0; i < z.data.size(); ++i) {
    d.data[i] = z.data[i] > 0.0f ? static_cast<std::uint16_t>(std::lround(z.data[i] / camera.metres_per_unit())) : 0;
  }
  return d;
}

// A 10 cm square in the model's z = 0 plane, facing the camera, as a two-triangle model.
model::ObjectModel square_model() {
  TriangleMesh m;
  m.vertices = {{-0.05f, -0.05f, 0.0f}, {0.05f, -0.05f, 0.0f}, {0.05f, 0.05f, 0.0f}, {-0.05f, 0.05f, 0.0f}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  return model::make_object_model(1, "square", m);
}

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// A wall at z = `wall_m` everywhere, and columns u < split_u at `near_m` (0: none).
DepthImage wall(const CameraIntrinsics& c, double wall_m, int split_u = 0, double near_m = 0.0) {
  Image<float> z(c.width, c.height, 1, static_cast<float>(wall_m));
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < split_u; ++u) z.at(u, v) = static_cast<float>(near_m);
  }
  return to_raw(z, c);
}

// The square's pixels, counted here from the pinhole projection of its corners (pixel centres
// inside the projected square; the renderer's top-left rule decides only pixels on its edges).
int square_pixels(const CameraIntrinsics& c, double z, int u_below = 1 << 30) {
  const double u0 = c.fx * -0.05 / z + c.cx, u1 = c.fx * 0.05 / z + c.cx;
  const double v0 = c.fy * -0.05 / z + c.cy, v1 = c.fy * 0.05 / z + c.cy;
  int n = 0;
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width && u < u_below; ++u) n += (u > u0 && u < u1 && v > v0 && v < v1) ? 1 : 0;
  }
  return n;
}

TEST(VerifyPixels, ASquareOnTheWallAgreesEverywhere) {
  const CameraIntrinsics c = camera640();
  const VerifyResult r = verify_pose(c, wall(c, 0.8), square_model(), at(0, 0, 0.8));
  const int expected = square_pixels(c, 0.8);
  EXPECT_NEAR(r.drawn_pixels, expected, 0.03 * expected);
  EXPECT_EQ(r.measured_pixels, r.drawn_pixels);
  EXPECT_EQ(r.agree_pixels, r.drawn_pixels);
  EXPECT_EQ(r.violation_pixels, 0);
  EXPECT_EQ(r.occluded_pixels, 0);
  EXPECT_DOUBLE_EQ(r.agree_fraction, 1.0);
  EXPECT_GT(r.score, 0.99);  // exact depth, up to 0.05 mm quantisation
  // The crop holds the square and little else: its bounding rectangle with a pixel of margin.
  EXPECT_LE(r.crop.width * r.crop.height, 1.2 * expected);
}

TEST(VerifyPixels, ASquareInFrontOfTheWallViolatesFreeSpace) {
  const CameraIntrinsics c = camera640();
  const VerifyResult r = verify_pose(c, wall(c, 0.8), square_model(), at(0, 0, 0.78));
  EXPECT_EQ(r.violation_pixels, r.drawn_pixels);
  EXPECT_DOUBLE_EQ(r.violation_fraction, 1.0);
  EXPECT_EQ(r.score, 0.0);
}

TEST(VerifyPixels, ASquareBehindTheWallIsHiddenAndNotSupported) {
  const CameraIntrinsics c = camera640();
  const VerifyResult r = verify_pose(c, wall(c, 0.8), square_model(), at(0, 0, 0.82));
  EXPECT_EQ(r.occluded_pixels, r.drawn_pixels);
  EXPECT_DOUBLE_EQ(r.occluded_fraction, 1.0);
  EXPECT_EQ(r.support, 0.0);
  EXPECT_EQ(r.score, 0.0);
}

TEST(VerifyPixels, AHalfHiddenSquareScoresOnItsVisibleHalf) {
  const CameraIntrinsics c = camera640();
  const int split = static_cast<int>(c.cx) + 3;  // columns left of the square's centre (and 3 more) are hidden
  const VerifyResult r = verify_pose(c, wall(c, 0.8, split, 0.6), square_model(), at(0, 0, 0.8));
  const double hidden = static_cast<double>(square_pixels(c, 0.8, split)) / square_pixels(c, 0.8);
  EXPECT_NEAR(r.occluded_fraction, hidden, 0.02);
  EXPECT_EQ(r.violation_pixels, 0);
  EXPECT_DOUBLE_EQ(r.support, 1.0);
  EXPECT_GT(r.score, 0.99);
}

TEST(VerifyPixels, MissingDepthIsNeitherForNorAgainst) {
  const CameraIntrinsics c = camera640();
  // The hidden half of the previous test, now unmeasured (0): the square is measured on one half.
  const VerifyResult r = verify_pose(c, wall(c, 0.8, static_cast<int>(c.cx), 0.0), square_model(), at(0, 0, 0.8));
  EXPECT_NEAR(static_cast<double>(r.measured_pixels) / r.drawn_pixels, 0.5, 0.03);
  EXPECT_EQ(r.agree_pixels, r.measured_pixels);
  EXPECT_GT(r.score, 0.99);
}

// One LM-O model rendered alone on a table, exact depth (the renderer's own frame).
struct RenderedScene {
  CameraIntrinsics camera = camera640();
  Eigen::Isometry3d T_cam_obj;
  DepthImage depth;
  Image<std::uint8_t> mask;  // the object's visible pixels
};

RenderedScene render_scene(const model::ObjectModel& m, const Eigen::Isometry3d& T, const TriangleMesh* occluder = nullptr,
                           const Eigen::Isometry3d& T_occluder = Eigen::Isometry3d::Identity()) {
  RenderedScene s;
  s.T_cam_obj = T;
  synth::Renderer renderer;
  std::vector<synth::RenderObject> objects(1);
  objects[0].mesh = &m.mesh;
  objects[0].T_cam_obj = T;
  if (occluder) {
    synth::RenderObject o;
    o.mesh = occluder;
    o.T_cam_obj = T_occluder;
    objects.push_back(o);
  }
  // A table 10 cm behind the object's origin, facing the camera.
  synth::SupportPlane plane;
  plane.normal = Eigen::Vector3d(0, 0, 1);
  plane.offset_m = -(T.translation().z() + 0.1);
  synth::RenderedFrame f;
  renderer.render(s.camera, objects, plane, f);
  s.depth = to_raw(f.depth, s.camera);
  s.mask = Image<std::uint8_t>(s.camera.width, s.camera.height);
  for (std::size_t i = 0; i < f.instance.data.size(); ++i) s.mask.data[i] = f.instance.data[i] == 1 ? 255 : 0;
  return s;
}

Eigen::Isometry3d tilted_pose(double z) {
  Eigen::Isometry3d T = at(0.02, -0.01, z);
  T.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 0.3, 0).normalized()) *
                Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  return T;
}

// The pose moved by `m` metres along the line of sight of its origin, towards the camera.
Eigen::Isometry3d towards_camera(const Eigen::Isometry3d& T, double m) {
  Eigen::Isometry3d out = T;
  out.translation() -= m * T.translation().normalized();
  return out;
}

TEST(VerifyLmo, TrueMeshPosesScoreAboveNinetyOnACleanFrame) {
  POSE6D_REQUIRE_DATA();
  for (const model::ObjectModel& m : lmo()) {
    const RenderedScene s = render_scene(m, tilted_pose(0.8));
    const VerifyResult r = verify_pose(s.camera, s.depth, m, s.T_cam_obj);
    EXPECT_GT(r.score, 0.9) << "obj " << m.obj_id;
    EXPECT_GT(r.drawn_pixels, 1000) << "obj " << m.obj_id;
    EXPECT_LT(r.violation_fraction, 0.02) << "obj " << m.obj_id;
  }
}

TEST(VerifyLmo, APoseTwoCentimetresTowardsTheCameraViolatesFreeSpace) {
  POSE6D_REQUIRE_DATA();
  int tested = 0;
  for (const model::ObjectModel& m : lmo()) {
    // 2 cm is a wrong pose by ADD(-S) (> 0.1 d) for the objects under 20 cm, six of the eight; the
    // can and the driller forgive it (VerifyParams::tolerance_diameter_fraction).
    if (0.1 * m.diameter_m >= 0.02) continue;
    ++tested;
    const RenderedScene s = render_scene(m, tilted_pose(0.8));
    const VerifyResult r = verify_pose(s.camera, s.depth, m, towards_camera(s.T_cam_obj, 0.02));
    EXPECT_GT(r.violation_fraction, 0.8) << "obj " << m.obj_id;
    EXPECT_LT(r.score, 0.2) << "obj " << m.obj_id;
  }
  EXPECT_EQ(tested, 6);
}

TEST(VerifyLmo, AMostlyHiddenTruePoseScoresOnItsVisiblePart) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = lmo().at(5);  // the watering can, 20 cm
  const Eigen::Isometry3d T = tilted_pose(0.9);
  // A board 20 cm in front of the object hiding all of it but the right edge.
  const TriangleMesh board = synth::box_mesh(Eigen::Vector3d(0.4, 0.4, 0.01));
  const double board_z = 0.7;
  const Eigen::Isometry3d T_board = at((0.02 + 0.03) * board_z / 0.9 - 0.2, 0.0, board_z);
  const RenderedScene s = render_scene(m, T, &board, T_board);
  // The hidden share, counted here: the object's silhouette alone against its visible mask.
  const RenderedScene alone = render_scene(m, T);
  int all = 0, seen = 0;
  for (std::size_t i = 0; i < alone.mask.data.size(); ++i) {
    all += alone.mask.data[i] != 0;
    seen += s.mask.data[i] != 0;
  }
  const double hidden = 1.0 - static_cast<double>(seen) / all;
  ASSERT_GT(hidden, 0.6);  // the set-up hides most of it
  ASSERT_LT(hidden, 0.9);
  const VerifyResult r = verify_pose(s.camera, s.depth, m, T);
  EXPECT_NEAR(r.occluded_fraction, hidden, 0.02);
  EXPECT_GT(r.score, 0.9);
  // ... and moved 3 cm (0.15 d, a wrong pose) towards the camera it fails on that visible part.
  EXPECT_LT(verify_pose(s.camera, s.depth, m, towards_camera(T, 0.03)).score, 0.2);
}

TEST(VerifyLmo, APointModelIsDrawnAsSplats) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& mesh_model = lmo().at(6);
  TriangleMesh points;
  points.vertices = mesh_model.mesh.vertices;  // no faces: a scanned point set
  const model::ObjectModel cloud = model::make_object_model(6, "points", points, mesh_model.eval_points,
                                                            mesh_model.diameter_m, {});
  const RenderedScene s = render_scene(mesh_model, tilted_pose(0.8));
  const VerifyResult r = verify_pose(s.camera, s.depth, cloud, s.T_cam_obj);
  const VerifyResult by_mesh = verify_pose(s.camera, s.depth, mesh_model, s.T_cam_obj);
  // Splats blur the silhouette by up to half a splat: the pixels past the mesh's edge see the
  // table behind, free-space violations of a true pose (7 % of the visible pixels here).
  EXPECT_GT(r.score, 0.8);
  // The splats cover about the silhouette the mesh covers.
  EXPECT_NEAR(r.drawn_pixels, by_mesh.drawn_pixels, 0.15 * by_mesh.drawn_pixels);
  EXPECT_LT(verify_pose(s.camera, s.depth, cloud, towards_camera(s.T_cam_obj, 0.02)).score, 0.2);
}

TEST(VerifyLmo, TheMaskIsComparedWithTheVisibleSilhouette) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = lmo().at(9);
  const RenderedScene s = render_scene(m, tilted_pose(0.8));
  const VerifyResult right = verify_pose(s.camera, s.depth, m, s.T_cam_obj, {}, &s.mask);
  EXPECT_TRUE(right.has_mask);
  EXPECT_GT(right.silhouette_iou, 0.97);
  EXPECT_GT(right.score, 0.9);
  // The mask of the object 8 cm to the right: the depth agrees (the object is there), the mask not.
  const RenderedScene other = render_scene(m, at(0.08, 0, 0) * tilted_pose(0.8));
  const VerifyResult wrong = verify_pose(s.camera, s.depth, m, s.T_cam_obj, {}, &other.mask);
  EXPECT_LT(wrong.silhouette_iou, 0.3);
  EXPECT_LT(wrong.score, 0.3);
}

TEST(VerifyBatch, ManyHypothesesOfSeveralObjectsMatchOneByOneOnAnyThreadCount) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& a = lmo().at(1);
  const model::ObjectModel& b = lmo().at(8);
  const RenderedScene s = render_scene(a, tilted_pose(0.8));
  std::vector<PoseHypothesis> hyps;
  for (int k = 0; k < 12; ++k) {
    const model::ObjectModel* m = (k % 2 == 0) ? &a : &b;
    hyps.push_back({m, at(0.004 * k, 0.0, 0.0) * s.T_cam_obj, (k % 3 == 0) ? &s.mask : nullptr});
  }
  PoseVerifier one;
  VerifyParams p;
  p.threads = 3;
  const std::vector<VerifyResult> batch = verify_poses(s.camera, s.depth, hyps, p);
  ASSERT_EQ(batch.size(), hyps.size());
  for (std::size_t k = 0; k < hyps.size(); ++k) {
    const VerifyResult r = one.verify(s.camera, s.depth, *hyps[k].model, hyps[k].T_cam_obj, hyps[k].mask);
    EXPECT_EQ(batch[k].score, r.score) << k;
    EXPECT_EQ(batch[k].agree_pixels, r.agree_pixels) << k;
    EXPECT_EQ(batch[k].has_mask, hyps[k].mask != nullptr) << k;
  }
  EXPECT_GT(batch[0].score, 0.9);                  // the true pose
  EXPECT_LT(batch[1].score, batch[0].score - 0.3);  // the other object at its place
}

TEST(VerifyErrors, BadInputIsAClearError) {
  const CameraIntrinsics c = camera640();
  const DepthImage d = wall(c, 0.8);
  const model::ObjectModel square = square_model();
  expect_error<InvalidArgument>([&] { verify_pose(c, d, square, at(0, 0, -0.5)); },
                                {"model 1 (square)", "behind the camera"});
  const DepthImage small(320, 240);
  expect_error<InvalidArgument>([&] { verify_pose(c, small, square, at(0, 0, 0.8)); },
                                {"depth image is 320x240", "camera 640x480"});
  const Image<std::uint8_t> mask(10, 10);
  expect_error<InvalidArgument>([&] { verify_pose(c, d, square, at(0, 0, 0.8), {}, &mask); }, {"mask is 10x10"});
  model::ObjectModel empty = square;
  empty.mesh = TriangleMesh{};
  expect_error<InvalidArgument>([&] { verify_pose(c, d, empty, at(0, 0, 0.8)); }, {"model 1", "no vertices"});
  Eigen::Isometry3d scaled = at(0, 0, 0.8);
  scaled.linear() *= 1.5;
  expect_error<InvalidArgument>([&] { verify_pose(c, d, square, scaled); }, {"not a rotation"});
  CameraIntrinsics unsized = c;
  unsized.width = 0;
  expect_error<InvalidArgument>([&] { verify_pose(unsized, d, square, at(0, 0, 0.8)); }, {"size is unknown"});
  expect_error<InvalidArgument>([&] { verify_poses(c, d, {{nullptr, at(0, 0, 0.8), nullptr}}); },
                                {"hypothesis 0", "no model"});
  expect_error<InvalidArgument>([&] { verify_poses(c, d, {{&square, at(0, 0, 0.8), nullptr}, {&square, at(0, 0, -1), nullptr}}); },
                                {"hypothesis 1", "behind the camera"});
  // A model off the image is no error: nothing to compare, score 0.
  const VerifyResult off = verify_pose(c, d, square, at(5.0, 0, 0.8));
  EXPECT_EQ(off.drawn_pixels, 0);
  EXPECT_EQ(off.score, 0.0);
}

TEST(VerifyErrors, ParamsNameTheField) {
  VerifyParams p;
  p.tolerance_sigmas = 0;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"VerifyParams.tolerance_sigmas", "> 0"});
  p = {};
  p.min_visible_fraction = 1.5;
  expect_error<InvalidArgument>([&] { PoseVerifier v(p); }, {"VerifyParams.min_visible_fraction", "(0, 1]"});
  p = {};
  p.threads = 0;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"VerifyParams.threads", ">= 1"});
  p = {};
  p.noise_at_1m_m = -1;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"VerifyParams.noise_at_1m_m"});
  p = {};
  p.splat_half_size_m = NAN;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"VerifyParams.splat_half_size_m"});
}

}  // namespace
}  // namespace pose6d::registration
