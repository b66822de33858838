// Renderer throughput, one core, 640x480 (the synth stage's target: >= 100 tabletop frames/s with five
// LM-O-size objects). Scenes:
// - Lmo: the real LM-O models (5.8k-22.8k vertices, 11.7k-45.7k faces) at the ground-truth poses of
//   test scene 2 image 3, through its camera; the first `objects` instances of that image, on a
//   table plane fitted under them, with or without the shaded colour image.
// - Sphere100k: one UV sphere of 100k triangles, 0.1 m radius at 0.7 m (about 24k pixels), D435
//   camera.
// - LmoGtInfo: each of the five objects alone on the 3x padded canvas, as the BOP ground-truth masks
//   (px_count_all, visib_fract) need it.
// The real data is read from $POSE6D_SHARED_DATA, else from ../shared/data beside the checkout.
#include <benchmark/benchmark.h>

#include "bench_data.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "pose6d/core/mesh.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/synth/renderer.hpp"

using namespace pose6d;
using namespace pose6d::synth;

namespace {

using pose6d::bench::shared_data;

// LM-O test scene 2 image 3, loaded once.
struct LmoScene {
  CameraIntrinsics camera;
  std::map<int, TriangleMesh> models;
  std::vector<RenderObject> objects;  // in scene_gt order
  SupportPlane table;

  LmoScene() {
    camera = io::read_camera_json(shared_data("lmo/camera.json"));
    const std::vector<io::GtPose> gt = io::read_scene_gt(shared_data("lmo/test/000002/scene_gt.json")).at(3);
    for (const io::GtPose& g : gt) {
      char name[32];
      std::snprintf(name, sizeof name, "lmo/models/obj_%06d.ply", g.obj_id);
      if (models.count(g.obj_id) == 0) models[g.obj_id] = io::read_ply_mesh(shared_data(name), 0.001);
    }
    // The LM-O objects stand on a table and their models have z up: the table's normal in the camera
    // frame is the mean of the models' z axes, and the plane touches the lowest model point.
    Eigen::Vector3d up = Eigen::Vector3d::Zero();
    for (const io::GtPose& g : gt) {
      RenderObject o;
      o.mesh = &models.at(g.obj_id);
      o.T_cam_obj = g.T_cam_obj;
      o.closed = is_closed_outward(*o.mesh);  // as render_bop_frame and the dataset writer do
      objects.push_back(o);
      up += g.T_cam_obj.linear().col(2);
    }
    up.normalize();
    double lowest = INFINITY;
    for (const RenderObject& o : objects) {
      for (const Eigen::Vector3f& v : o.mesh->vertices) {
        lowest = std::min(lowest, up.dot(o.T_cam_obj * v.cast<double>()));
      }
    }
    table.normal = up;
    table.offset_m = -lowest;
  }

  static const LmoScene* get(benchmark::State& state) {
    static const LmoScene* scene = [] {
      try {
        return new LmoScene();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_render: LM-O data not available: %s\n", e.what());
        return static_cast<LmoScene*>(nullptr);
      }
    }();
    if (scene == nullptr) state.SkipWithError("LM-O data not found (set POSE6D_SHARED_DATA)");
    return scene;
  }
};

std::size_t face_count(const std::vector<RenderObject>& objects) {
  std::size_t n = 0;
  for (const RenderObject& o : objects) n += o.mesh->faces.size();
  return n;
}

void set_counters(benchmark::State& state, std::size_t faces) {
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["faces"] = static_cast<double>(faces);
}

// Args: number of objects, shade (0/1), plane (0/1).
void BM_RenderLmo(benchmark::State& state) {
  const LmoScene* scene = LmoScene::get(state);
  if (scene == nullptr) return;
  const std::vector<RenderObject> objects(scene->objects.begin(), scene->objects.begin() + state.range(0));
  RenderParams params;
  params.shade = state.range(1) != 0;
  const std::optional<SupportPlane> plane =
      state.range(2) != 0 ? std::optional<SupportPlane>(scene->table) : std::nullopt;
  Renderer renderer(params);
  RenderedFrame frame;
  for (auto _ : state) {
    renderer.render(scene->camera, objects, plane, frame);
    benchmark::DoNotOptimize(frame.depth.data.data());
  }
  set_counters(state, face_count(objects));
}
BENCHMARK(BM_RenderLmo)
    ->ArgNames({"objects", "shade", "plane"})
    ->Args({5, 1, 1})
    ->Args({5, 0, 1})
    ->Args({5, 0, 0})
    ->Args({8, 1, 1})
    ->Unit(benchmark::kMillisecond);

// The five objects one by one on the 3x canvas (1920x1440), depth only: the per-object cost of BOP
// ground-truth info on top of a frame.
void BM_RenderLmoGtInfo(benchmark::State& state) {
  const LmoScene* scene = LmoScene::get(state);
  if (scene == nullptr) return;
  const CameraIntrinsics padded = padded_camera(scene->camera, scene->camera.width, scene->camera.height);
  Renderer renderer;
  Image<float> depth;
  for (auto _ : state) {
    for (int k = 0; k < 5; ++k) {
      renderer.render_depth(padded, scene->objects[static_cast<std::size_t>(k)], depth);
      benchmark::DoNotOptimize(depth.data.data());
    }
  }
  set_counters(state, face_count({scene->objects.begin(), scene->objects.begin() + 5}));
}
BENCHMARK(BM_RenderLmoGtInfo)->Unit(benchmark::kMillisecond);

constexpr double kPi = 3.14159265358979323846;

// A UV sphere with `rings` x `segments` quads (two triangles each, poles included as thin ones).
TriangleMesh make_sphere(float radius, std::uint32_t rings, std::uint32_t segments) {
  TriangleMesh m;
  for (std::uint32_t i = 0; i <= rings; ++i) {
    const double theta = kPi * i / rings;
    for (std::uint32_t j = 0; j < segments; ++j) {
      const double phi = 2.0 * kPi * j / segments;
      m.vertices.emplace_back(static_cast<float>(radius * std::sin(theta) * std::cos(phi)),
                              static_cast<float>(radius * std::sin(theta) * std::sin(phi)),
                              static_cast<float>(radius * std::cos(theta)));
    }
  }
  for (std::uint32_t i = 0; i < rings; ++i) {
    for (std::uint32_t j = 0; j < segments; ++j) {
      const std::uint32_t a = i * segments + j, b = i * segments + (j + 1) % segments;
      const std::uint32_t c = a + segments, d = b + segments;
      m.faces.push_back({a, c, b});
      m.faces.push_back({b, c, d});
    }
  }
  return m;
}

void BM_RenderSphere100k(benchmark::State& state) {
  static const TriangleMesh sphere = make_sphere(0.1f, 250, 200);  // 100,000 faces
  RenderObject o;
  o.mesh = &sphere;
  o.T_cam_obj.translation() = Eigen::Vector3d(0.0, 0.0, 0.7);
  RenderParams params;
  params.shade = state.range(0) != 0;
  Renderer renderer(params);
  RenderedFrame frame;
  for (auto _ : state) {
    renderer.render(CameraIntrinsics::realsense_d435(), {o}, std::nullopt, frame);
    benchmark::DoNotOptimize(frame.depth.data.data());
  }
  set_counters(state, sphere.faces.size());
}
BENCHMARK(BM_RenderSphere100k)->ArgName("shade")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
