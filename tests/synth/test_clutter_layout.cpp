// The cluttered tabletop (clutter_layout.hpp): touching groups that rest on the table without
// interpenetrating, some objects on their sides, LM-O's visibility, distractors outside the ground
// truth, determinism per seed, the parameters' messages and `pose6d synth --layout clutter`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/io/json_file.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/synth/clutter_layout.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "synth_fixtures.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::synth;
using pose6d::test::expect_error;

namespace {

const std::vector<SynthObject>& lmo_objects() {
  static const std::vector<SynthObject> models = make_synth_objects(model::load_bop_models(test::shared_data("lmo")));
  return models;
}

// Is p (model frame) inside the primitive's solid, by more than `shrink`? Exact for boxes and
// cylinders, the parts the primitives are made of.
bool inside(const PrimitiveShape& shape, const Eigen::Vector3d& p, double shrink) {
  for (const PrimitivePart& part : shape.parts) {
    const Eigen::Vector3d d = p - part.centre_m;
    const Eigen::Vector3d half = 0.5 * part.size_m - Eigen::Vector3d::Constant(shrink);
    if (part.type == PrimitivePart::Type::box) {
      if (std::abs(d.x()) < half.x() && std::abs(d.y()) < half.y() && std::abs(d.z()) < half.z()) return true;
    } else if (std::hypot(d.x(), d.y()) < half.x() && std::abs(d.z()) < half.z()) {
      return true;
    }
  }
  return false;
}

// Points filling a primitive's solid: a grid over each part.
std::vector<Eigen::Vector3d> fill(const PrimitiveShape& shape, int n) {
  std::vector<Eigen::Vector3d> pts;
  for (const PrimitivePart& part : shape.parts) {
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n; ++j) {
        for (int k = 0; k <= n; ++k) {
          const Eigen::Vector3d t(i / double(n) - 0.5, j / double(n) - 0.5, k / double(n) - 0.5);
          if (part.type == PrimitivePart::Type::box || std::hypot(t.x(), t.y()) <= 0.5) {
            pts.push_back(part.centre_m + part.size_m.cwiseProduct(t));
          }
        }
      }
    }
  }
  return pts;
}

// The convex outline of points seen from above (x, y), counter-clockwise: Andrew's monotone chain.
std::vector<Eigen::Vector2d> outline_of(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// A primitive's outline from above: its parts' box corners, its cylinders' end circles (1/4 degree).
std::vector<Eigen::Vector2d> outline_from_above(const PrimitiveShape& shape, const Eigen::Isometry3d& T) {
  std::vector<Eigen::Vector2d> pts;
  for (const PrimitivePart& part : shape.parts) {
    const Eigen::Vector3d h = 0.5 * part.size_m;
    for (const double z : {-h.z(), h.z()}) {
      if (part.type == PrimitivePart::Type::box) {
        for (const double x : {-h.x(), h.x()}) {
          for (const double y : {-h.y(), h.y()}) pts.push_back((T * (part.centre_m + Eigen::Vector3d(x, y, z))).head<2>());
        }
      } else {
        for (int i = 0; i < 1440; ++i) {
          const double a = i * M_PI / 720.0;
          pts.push_back((T * (part.centre_m + Eigen::Vector3d(h.x() * std::cos(a), h.x() * std::sin(a), z))).head<2>());
        }
      }
    }
  }
  return outline_of(pts);
}

double point_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

// The distance between two convex outlines that do not overlap: the nearest vertex-edge pair.
double outline_distance(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  double best = INFINITY;
  for (int pass = 0; pass < 2; ++pass) {
    const auto& p = pass == 0 ? a : b;
    const auto& q = pass == 0 ? b : a;
    for (const Eigen::Vector2d& v : p) {
      for (std::size_t i = 0; i < q.size(); ++i) best = std::min(best, point_segment(v, q[i], q[(i + 1) % q.size()]));
    }
  }
  return best;
}

TEST(Clutter, GroupsTouchRestOnTheTableAndDoNotInterpenetrate) {
  const std::vector<SynthObject>& models = test::primitive_models(5);
  ClutterParams params;
  params.distractors = 2;
  const std::vector<SynthObject> distractors = make_primitive_objects(11);
  for (int scene = 0; scene < 12; ++scene) {
    const ClutterScene s = make_clutter_scene(models, distractors, params, 7, scene);
    EXPECT_EQ(s.left_out, 0);
    EXPECT_GE(s.objects.size(), 5u);
    EXPECT_LE(s.objects.size(), 8u);
    EXPECT_EQ(s.distractors.size(), 2u);
    struct Solid {
      const SynthObject* model;
      Eigen::Isometry3d T;
    };
    std::vector<Solid> all;
    for (const PlacedObject& o : s.objects) all.push_back({&models[o.model], o.T_world_obj});
    for (const PlacedObject& o : s.distractors) all.push_back({&distractors[o.model], o.T_world_obj});
    for (std::size_t a = 0; a < all.size(); ++a) {
      double lowest = INFINITY;
      for (const Eigen::Vector3f& v : all[a].model->model->mesh.vertices) lowest = std::min(lowest, (all[a].T * v.cast<double>()).z());
      EXPECT_NEAR(lowest, 0.0, 1e-9) << "scene " << scene << " object " << a;
      // No point of another solid within this one (0.1 mm: the meshes are inscribed in the solids).
      for (std::size_t b = 0; b < all.size(); ++b) {
        if (a == b) continue;
        int inside_count = 0;
        const Eigen::Isometry3d b_in_a = all[a].T.inverse() * all[b].T;
        for (const Eigen::Vector3d& p : fill(*all[b].model->primitive, 8)) {
          inside_count += inside(*all[a].model->primitive, b_in_a * p, 1e-4) ? 1 : 0;
        }
        EXPECT_EQ(inside_count, 0) << "scene " << scene << ": object " << b << " in object " << a;
      }
    }
    // Every object touches the group: within 3 mm (the gap, the search step, the meshes' facets) of
    // another seen from above, and so the group is one piece.
    std::vector<std::vector<Eigen::Vector2d>> outlines;
    for (const Solid& o : all) outlines.push_back(outline_from_above(*o.model->primitive, o.T));
    for (std::size_t a = 0; a < all.size(); ++a) {
      double nearest = INFINITY;
      for (std::size_t b = 0; b < all.size(); ++b) {
        if (a != b) nearest = std::min(nearest, outline_distance(outlines[a], outlines[b]));
      }
      EXPECT_LT(nearest, 0.003) << "scene " << scene << " object " << a;
    }
  }
}

TEST(Clutter, SomeObjectsLieOnTheirSides) {
  POSE6D_REQUIRE_DATA();
  const std::vector<SynthObject>& models = lmo_objects();
  ClutterParams params;
  int objects = 0, on_side = 0;
  for (int scene = 0; scene < 30; ++scene) {
    for (const PlacedObject& o : make_clutter_scene(models, {}, params, 3, scene).objects) {
      const SynthObject& m = models[o.model];
      // The stable pose it rests in: the one whose facet faces straight down.
      std::size_t pose = m.stable_poses.size();
      for (std::size_t s = 0; s < m.stable_poses.size(); ++s) {
        if ((o.T_world_obj.linear() * m.stable_poses[s].facet_normal).z() < -0.9999) pose = s;
      }
      ASSERT_LT(pose, m.stable_poses.size()) << "obj " << m.obj_id() << " rests on no stable facet";
      ++objects;
      on_side += pose != 0 ? 1 : 0;
    }
  }
  const double share = static_cast<double>(on_side) / objects;
  std::printf("clutter: %d of %d objects (%.2f) on a facet other than their most probable\n", on_side, objects, share);
  EXPECT_GT(share, 0.2);
  EXPECT_LT(share, 0.5);
}

SynthParams lmo_clutter(std::uint64_t seed) {
  SynthParams p;
  p.layout = LayoutKind::clutter;
  p.sensor.kind = SensorKind::kinect;
  p.seed = seed;
  p.render.shade = false;
  p.write_masks = false;
  return p;
}

TEST(Clutter, MeanVisibilityIsLmoLike) {
  POSE6D_REQUIRE_DATA();
  FrameGenerator generator(lmo_objects(), lmo_clutter(21));
  double visib = 0.0;
  int instances = 0;
  SynthFrame f;
  for (int scene = 0; scene < 4; ++scene) {
    for (int im = 0; im < 5; ++im) {
      generator.make(scene, im, f, true);
      EXPECT_GE(f.gt.size(), 5u);
      EXPECT_LE(f.gt.size(), 8u);
      for (const io::GtInfo& i : f.info) visib += i.visib_fract;
      instances += static_cast<int>(f.info.size());
    }
  }
  const double mean = visib / instances;
  std::printf("clutter: mean visib_fract %.3f over %d instances in 20 frames\n", mean, instances);
  EXPECT_GE(mean, 0.6);
  EXPECT_LE(mean, 0.8);
}

TEST(Clutter, DistractorsAreDrawnButNotInTheGroundTruth) {
  POSE6D_REQUIRE_DATA();
  SynthParams p = lmo_clutter(4);
  p.clutter.distractors = 3;
  FrameGenerator generator(lmo_objects(), p);
  SynthFrame f;
  generator.make(0, 0, f, true);
  const ClutterScene& scene = generator.clutter_scene(0);
  ASSERT_EQ(scene.distractors.size(), 3u);
  EXPECT_EQ(f.gt.size(), scene.objects.size());
  EXPECT_EQ(f.info.size(), scene.objects.size());
  // Instance ids past the targets' are the distractors: in the image, but in no ground truth.
  int distractor_pixels = 0;
  for (std::uint16_t id : f.render.instance.data) {
    distractor_pixels += (id > f.gt.size() && id != kPlaneInstanceId) ? 1 : 0;
  }
  EXPECT_GT(distractor_pixels, 500);
}

TEST(Clutter, DeterministicPerSeed) {
  POSE6D_REQUIRE_DATA();
  FrameGenerator a(lmo_objects(), lmo_clutter(9)), b(lmo_objects(), lmo_clutter(9)), c(lmo_objects(), lmo_clutter(10));
  SynthFrame fa, fb, fc;
  a.make(1, 2, fa, false);
  b.make(0, 0, fb, false);  // made before: no influence
  b.make(1, 2, fb, false);
  c.make(1, 2, fc, false);
  EXPECT_EQ(fa.depth.data, fb.depth.data);
  ASSERT_EQ(fa.gt.size(), fb.gt.size());
  for (std::size_t k = 0; k < fa.gt.size(); ++k) EXPECT_TRUE(fa.gt[k].T_cam_obj.isApprox(fb.gt[k].T_cam_obj, 0.0));
  EXPECT_NE(fa.depth.data, fc.depth.data);
}

TEST(Clutter, BadParametersNameTheField) {
  ClutterParams p;
  p.objects_max = 3;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"ClutterParams.objects_max", ">= objects_min"});
  p = {};
  p.side_probability = 1.5;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"ClutterParams.side_probability", "[0, 1]"});
  p = {};
  p.pitch_max_rad = 2.0;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"ClutterParams.pitch_max_rad"});
  p = {};
  p.distractors = 2;
  expect_error<InvalidArgument>([&] { make_clutter_scene(test::primitive_models(5), {}, p, 0, 0); }, {"2 distractor(s)", "no distractor models"});
  expect_error<InvalidArgument>([&] { make_clutter_scene({}, {}, ClutterParams{}, 0, 0); }, {"no models"});
  SynthParams sp;
  sp.layout = LayoutKind::clutter;
  sp.clutter.gap_m = -1;
  expect_error<InvalidArgument>([&] { sp.validate(); }, {"ClutterParams.gap_m"});
}

TEST(Clutter, CliWritesAClutterDatasetWithoutTheDistractors) {
  POSE6D_REQUIRE_DATA();
  const test::TempDir dir;
  const std::string out = dir.file("ds");
  const test::CliResult r = test::run_cli("synth --out " + out + " --objects " + test::shared_data("lmo/models") +
                                          " --layout clutter --distractors 2 --sensor kinect --scenes 1 --images 2 --no-rgb --seed 5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("layout clutter"), std::string::npos) << r.output;
  const nlohmann::json gt = io::read_json_file(out + "/test/000000/scene_gt.json");
  ASSERT_EQ(gt.size(), 2u);
  for (const auto& [im, objects] : gt.items()) {
    EXPECT_GE(objects.size(), 5u) << im;
    EXPECT_LE(objects.size(), 8u) << im;
    for (const auto& o : objects) {
      const int id = o["obj_id"].get<int>();
      EXPECT_TRUE(id == 1 || (id >= 5 && id <= 12 && id != 7)) << id;  // the LM-O models' ids
    }
  }
}

}  // namespace
