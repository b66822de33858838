// The room layout: a table on a floor, furniture around it, objects on the top, a camera in front.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/core/mesh.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/io/json_file.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/room_layout.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "synth_fixtures.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::synth;
using pose6d::test::expect_error;

namespace {

using pose6d::kPi;

std::vector<Eigen::Vector2d> xy_of(const std::vector<Eigen::Vector3d>& pts) {
  std::vector<Eigen::Vector2d> out;
  for (const Eigen::Vector3d& p : pts) out.push_back(p.head<2>());
  return out;
}

std::vector<Eigen::Vector3d> corners(const RoomBox& b) {
  std::vector<Eigen::Vector3d> c;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d s((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
    c.push_back(b.T_world_box * s.cwiseProduct(b.size_m));
  }
  return c;
}

std::vector<Eigen::Vector3d> world_vertices(const SynthObject& m, const Eigen::Isometry3d& T) {
  std::vector<Eigen::Vector3d> v;
  for (const Eigen::Vector3f& p : m.model->mesh.vertices) v.push_back(T * p.cast<double>());
  return v;
}

// The widest gap between two point sets' projections over 14,400 directions in the plane (a brute
// force lower bound of the distance between their convex hulls; negative when they overlap).
double gap_2d(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  double best = -INFINITY;
  for (int k = 0; k < 14400; ++k) {
    const double t = kPi * k / 14400.0;
    const Eigen::Vector2d u(std::cos(t), std::sin(t));
    double a_lo = INFINITY, a_hi = -INFINITY, b_lo = INFINITY, b_hi = -INFINITY;
    for (const auto& p : a) a_lo = std::min(a_lo, u.dot(p)), a_hi = std::max(a_hi, u.dot(p));
    for (const auto& p : b) b_lo = std::min(b_lo, u.dot(p)), b_hi = std::max(b_hi, u.dot(p));
    best = std::max({best, b_lo - a_hi, a_lo - b_hi});
  }
  return best;
}

}  // namespace

TEST(Room, TableObjectsLegsClutterAndWallsWhereTheyBelong) {
  const RoomParams params;
  int objects = 0, clutter = 0, walls = 0;
  for (int scene_id = 0; scene_id < 20; ++scene_id) {
    const RoomScene s = make_room_scene(test::primitive_models(3), params, 5, scene_id);
    const RoomTable& t = s.table;
    EXPECT_GE(t.length_m, params.table_length_min_m);
    EXPECT_LE(t.length_m, params.table_length_max_m);
    EXPECT_GE(t.width_m, params.table_width_min_m);
    EXPECT_LE(t.width_m, params.table_width_max_m);
    EXPECT_GE(t.height_m, params.table_height_min_m);
    EXPECT_LE(t.height_m, params.table_height_max_m);
    EXPECT_EQ(static_cast<int>(s.objects.size()) + s.left_out, params.objects);
    objects += static_cast<int>(s.objects.size());

    // Objects: resting on the top (lowest vertex at z = 0), inside its edges less the margin, apart.
    std::vector<std::vector<Eigen::Vector2d>> outlines;
    for (const PlacedObject& o : s.objects) {
      EXPECT_TRUE(is_rotation(o.T_world_obj.linear(), 1e-9));
      const std::vector<Eigen::Vector3d> v = world_vertices(test::primitive_models(3)[o.model], o.T_world_obj);
      double lowest = INFINITY;
      for (const Eigen::Vector3d& p : v) {
        lowest = std::min(lowest, p.z());
        EXPECT_LE(std::abs(p.x()), 0.5 * t.length_m - params.edge_margin_m + 1e-9);
        EXPECT_LE(std::abs(p.y()), 0.5 * t.width_m - params.edge_margin_m + 1e-9);
      }
      EXPECT_NEAR(lowest, 0.0, 1e-9);
      outlines.push_back(xy_of(v));
    }
    for (std::size_t i = 0; i < outlines.size(); ++i) {
      for (std::size_t j = i + 1; j < outlines.size(); ++j) EXPECT_GE(gap_2d(outlines[i], outlines[j]), params.min_gap_m - 1e-3);
    }

    // The table's boxes: the top's upper face at z = 0, four legs under it from the floor to the top.
    const std::vector<Eigen::Vector2d> top = {{-0.5 * t.length_m, -0.5 * t.width_m}, {0.5 * t.length_m, -0.5 * t.width_m},
                                              {0.5 * t.length_m, 0.5 * t.width_m}, {-0.5 * t.length_m, 0.5 * t.width_m}};
    int tops = 0, legs = 0;
    double wall_y = INFINITY, wall_x = -INFINITY;
    std::vector<std::vector<Eigen::Vector2d>> pieces;
    for (const RoomBox& b : s.boxes) {
      const std::vector<Eigen::Vector3d> c = corners(b);
      double z_lo = INFINITY, z_hi = -INFINITY;
      for (const Eigen::Vector3d& p : c) z_lo = std::min(z_lo, p.z()), z_hi = std::max(z_hi, p.z());
      if (b.part == RoomPart::table_top) {
        ++tops;
        EXPECT_NEAR(z_hi, 0.0, 1e-9);
        EXPECT_NEAR(z_hi - z_lo, t.thickness_m, 1e-9);
        EXPECT_NEAR(b.size_m.x(), t.length_m, 1e-12);
        EXPECT_NEAR(b.size_m.y(), t.width_m, 1e-12);
      } else if (b.part == RoomPart::table_leg) {
        ++legs;
        EXPECT_NEAR(z_lo, -t.height_m, 1e-9);
        EXPECT_NEAR(z_hi, -t.thickness_m, 1e-9);
        for (const Eigen::Vector3d& p : c) {
          EXPECT_LT(std::abs(p.x()), 0.5 * t.length_m);
          EXPECT_LT(std::abs(p.y()), 0.5 * t.width_m);
        }
      } else if (b.part == RoomPart::wall) {
        ++walls;
        EXPECT_NEAR(z_lo, -t.height_m, 1e-9);
        if (b.item == 0) {
          double y = INFINITY;
          for (const Eigen::Vector3d& p : c) y = std::min(y, p.y());
          EXPECT_GE(y, 0.5 * t.width_m + params.wall_distance_min_m - 1e-9);
          wall_y = y;
        } else {
          double x = -INFINITY;
          for (const Eigen::Vector3d& p : c) x = std::max(x, p.x());
          EXPECT_LE(x, -0.5 * t.length_m - params.wall_distance_min_m + 1e-9);
          wall_x = x;
        }
      } else {
        EXPECT_GE(z_lo, -t.height_m - 1e-9);  // on or above the floor
        if (static_cast<int>(pieces.size()) <= b.item) pieces.resize(static_cast<std::size_t>(b.item) + 1);
        for (const Eigen::Vector3d& p : c) pieces[static_cast<std::size_t>(b.item)].push_back(p.head<2>());
      }
    }
    EXPECT_EQ(tops, 1);
    EXPECT_EQ(legs, 4);
    EXPECT_EQ(static_cast<int>(pieces.size()), s.clutter_pieces);
    EXPECT_EQ(s.clutter_pieces + s.clutter_left_out >= params.clutter_min, true);
    clutter += s.clutter_pieces;
    // Clutter: off the table by the clearance, apart, in front of the walls, not before the table.
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      EXPECT_GE(gap_2d(pieces[i], top), params.clutter_clearance_m - 1e-3) << "scene " << scene_id << " piece " << i;
      for (std::size_t j = i + 1; j < pieces.size(); ++j) EXPECT_GE(gap_2d(pieces[i], pieces[j]), params.clutter_clearance_m - 1e-3);
      for (const Eigen::Vector2d& p : pieces[i]) {
        EXPECT_LT(p.y(), wall_y);
        EXPECT_GT(p.x(), wall_x);
        EXPECT_GT(p.y(), -0.5 * t.width_m);
      }
    }
  }
  EXPECT_GE(objects, 90);  // of 100: five primitives fit on a 0.6 x 0.5 m top nearly always
  EXPECT_GE(clutter, 40);  // 2 to 6 per scene
  EXPECT_GE(walls, 15);    // 70 % of 40
}

TEST(Room, CamerasInFrontOfTheTableWithinTheirRanges) {
  const RoomParams params;
  for (int scene_id = 0; scene_id < 5; ++scene_id) {
    const RoomScene s = make_room_scene(test::primitive_models(3), params, 9, scene_id);
    for (int im = 0; im < 10; ++im) {
      const Eigen::Isometry3d T = sample_room_camera(s, params, 9, scene_id, im);
      EXPECT_TRUE(is_rotation(T.linear(), 1e-9));
      const Eigen::Vector3d axis = T.linear().col(2), right = T.linear().col(0);
      const double pitch = std::asin(-axis.z());
      EXPECT_GE(pitch, params.pitch_min_rad - 1e-9);
      EXPECT_LE(pitch, params.pitch_max_rad + 1e-9);
      EXPECT_NEAR(right.z(), 0.0, 1e-12);  // x parallel to the floor
      EXPECT_LT(T.translation().y(), 0.0);  // in front of the table's middle
      EXPECT_GT(axis.y(), 0.0);             // looking towards the back
      // The look-at point on the top lies along the axis at the sampled distance.
      const double along = -T.translation().z() / axis.z();
      EXPECT_GE(along, params.distance_min_m - 1e-9);
      EXPECT_LE(along, params.distance_max_m + 1e-9);
    }
  }
}

TEST(Room, RenderedFrameShowsTopFloorAndObjectsWithConsistentTruth) {
  SynthParams sp;
  sp.layout = LayoutKind::room;
  sp.seed = 3;
  sp.render.shade = false;
  FrameGenerator generator(test::primitive_models(3), sp);
  SynthFrame frame;
  for (int scene_id = 0; scene_id < 20; ++scene_id) {  // the room benchmark's frames, at a small scale
    generator.make(scene_id, 0, frame, true);
    const RoomScene& s = generator.room_scene(scene_id);
    ASSERT_EQ(frame.gt.size(), s.objects.size());  // scene_gt: only the targets
    ASSERT_EQ(frame.info.size(), s.objects.size());
    const std::size_t n = s.objects.size();
    std::size_t top_id = 0;
    for (std::size_t k = 0; k < s.boxes.size(); ++k) {
      if (s.boxes[k].part == RoomPart::table_top) top_id = n + k + 1;
    }
    // Independently of the layout code: deproject the exact depth and move it into the world.
    const CameraIntrinsics& c = sp.camera;
    int top = 0, top_on_plane = 0, floor = 0, floor_on_plane = 0;
    std::vector<int> object_pixels(n, 0);
    for (int v = 0; v < c.height; ++v) {
      for (int u = 0; u < c.width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * c.width + u;
        const double z = frame.render.depth.data[i];
        const std::uint16_t id = frame.render.instance.data[i];
        if (z <= 0) continue;
        const Eigen::Vector3d p_cam((u - c.cx) * z / c.fx, (v - c.cy) * z / c.fy, z);
        const Eigen::Vector3d p = frame.T_world_cam * p_cam;
        if (id == top_id) {  // on the top's slab; most of it the upper face z = 0
          ++top;
          top_on_plane += std::abs(p.z()) < 1e-4;
          EXPECT_TRUE(p.z() < 1e-4 && p.z() > -s.table.thickness_m - 1e-4 && std::abs(p.x()) < 0.5 * s.table.length_m + 1e-4 &&
                      std::abs(p.y()) < 0.5 * s.table.width_m + 1e-4)
              << p.transpose();
        } else if (id == kPlaneInstanceId) {
          ++floor;
          floor_on_plane += std::abs(p.z() + s.table.height_m) < 1e-4;
        } else if (id >= 1 && id <= n) {
          ++object_pixels[id - 1];
          EXPECT_GT(p.z(), -1e-4);  // objects stand on the top
        }
      }
    }
    // Of the 307,200 pixels, these 20 frames show at least 18,961 of the top and 25,454 of the floor.
    EXPECT_GT(top, 15000) << "scene " << scene_id;
    EXPECT_GT(top_on_plane, 0.8 * top);             // the rest: its front edge
    EXPECT_GT(floor, 20000) << "scene " << scene_id;
    EXPECT_EQ(floor_on_plane, floor);
    for (std::size_t k = 0; k < n; ++k) EXPECT_GT(object_pixels[k], 0) << "scene " << scene_id << " object " << k;
    for (std::size_t k = 0; k < n; ++k) {
      EXPECT_TRUE(frame.gt[k].T_cam_obj.isApprox(frame.T_world_cam.inverse() * s.objects[k].T_world_obj, 1e-12));
    }
  }
}

TEST(Room, DeterministicPerSeed) {
  const RoomParams params;
  const RoomScene a = make_room_scene(test::primitive_models(3), params, 11, 2), b = make_room_scene(test::primitive_models(3), params, 11, 2);
  const RoomScene c = make_room_scene(test::primitive_models(3), params, 12, 2);
  ASSERT_EQ(a.boxes.size(), b.boxes.size());
  for (std::size_t k = 0; k < a.boxes.size(); ++k) EXPECT_TRUE(a.boxes[k].T_world_box.matrix() == b.boxes[k].T_world_box.matrix());
  EXPECT_NE(a.table.length_m, c.table.length_m);

  SynthParams sp;
  sp.layout = LayoutKind::room;
  sp.sensor.kind = SensorKind::d435;
  sp.seed = 11;
  FrameGenerator g1(test::primitive_models(3), sp), g2(test::primitive_models(3), sp);
  SynthFrame f1, f2, other;
  g1.make(1, 2, f1, false);
  g1.make(0, 0, other, false);  // what was made before changes nothing
  g2.make(1, 2, f2, false);
  EXPECT_TRUE(f1.depth.data == f2.depth.data);
  EXPECT_TRUE(f1.render.color.data == f2.render.color.data);
  EXPECT_TRUE(f1.T_world_cam.matrix() == f2.T_world_cam.matrix());
}

TEST(Room, DatasetWritesSceneRoomJsonAndTheCamera) {
  const test::TempDir dir;
  SynthParams sp;
  sp.layout = LayoutKind::room;
  sp.images_per_scene = 2;
  sp.seed = 4;
  sp.render.shade = false;
  sp.write_masks = false;
  const SynthSummary summary = write_synthetic_dataset(dir.file("ds"), test::primitive_models(3), sp);
  EXPECT_EQ(summary.images, 2);
  const nlohmann::json room = io::read_json_file(dir.file("ds/test/000000/scene_room.json"));
  FrameGenerator generator(test::primitive_models(3), sp);
  const RoomScene& s = generator.room_scene(0);
  EXPECT_NEAR(room["table"]["height_mm"].get<double>(), s.table.height_m * 1e3, 1e-9);
  EXPECT_EQ(room["boxes"].size(), s.boxes.size());
  const nlohmann::json gt = io::read_json_file(dir.file("ds/test/000000/scene_gt.json"));
  EXPECT_EQ(gt["0"].size(), s.objects.size());
  const nlohmann::json cam = io::read_json_file(dir.file("ds/test/000000/scene_camera.json"));
  // cam_t_w2c (mm) is T_cam_world's translation: the camera centre is -R^T t, above the top.
  const Eigen::Isometry3d T_world_cam = sample_room_camera(s, sp.room, sp.seed, 0, 1);
  Eigen::Matrix3d R;
  for (int k = 0; k < 9; ++k) R(k / 3, k % 3) = cam["1"]["cam_R_w2c"][k].get<double>();
  Eigen::Vector3d t;
  for (int k = 0; k < 3; ++k) t[k] = cam["1"]["cam_t_w2c"][k].get<double>() / 1e3;
  EXPECT_LT((-(R.transpose() * t) - T_world_cam.translation()).norm(), 1e-6);
}

TEST(Room, BadParametersNameTheField) {
  RoomParams p;
  p.table_length_min_m = -1;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"RoomParams.table_length_min_m", "> 0", "got -1"});
  p = {};
  p.table_height_max_m = 0.5;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"RoomParams.table_height_max_m", ">= RoomParams.table_height_min_m", "got 0.5"});
  p = {};
  p.wall_probability = 1.5;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"RoomParams.wall_probability", "in [0, 1]", "got 1.5"});
  p = {};
  p.clutter_max = 1;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"RoomParams.clutter_max", ">= clutter_min = 2", "got 1"});
  p = {};
  p.pitch_max_rad = 2.0;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"RoomParams.pitch_max_rad", "got 2"});
  p = {};
  p.objects = 0;
  expect_error<InvalidArgument>([&] { make_room_scene(test::primitive_models(3), p, 0, 0); }, {"RoomParams.objects", ">= 1", "got 0"});
  expect_error<InvalidArgument>([&] { make_room_scene({}, RoomParams{}, 0, 0); }, {"room: no models"});
  SynthParams sp;
  sp.layout = LayoutKind::room;
  sp.room.leg_size_m = 0.3;
  expect_error<InvalidArgument>([&] { sp.validate(); }, {"RoomParams.leg_size_m"});
}

TEST(Room, BoxMeshIsClosedOutwardWithTheGivenExtents) {
  const TriangleMesh m = box_mesh({0.4, 0.2, 0.1});
  EXPECT_TRUE(is_closed_outward(m));
  EXPECT_EQ(m.faces.size(), 12u);
  for (const Eigen::Vector3f& v : m.vertices) {
    EXPECT_FLOAT_EQ(std::abs(v.x()), 0.2f);
    EXPECT_FLOAT_EQ(std::abs(v.y()), 0.1f);
    EXPECT_FLOAT_EQ(std::abs(v.z()), 0.05f);
  }
}
