// Accuracy and speed of the plane locator on synthetic tabletop frames (the locator's accuracy
// targets and its preset trade-off table).
//
// Frames: one box of [PointNetGrasp]'s sizes (Table C.1: a cube or a cuboid, alternately, new sizes every
// frame) resting on a table in one of its stable poses at a random position and yaw, seen by a
// 640x480 D435 from 0.5 to 1.5 m at a pitch of 30 to 89 degrees, with the D435 noise model (axial
// noise growing with depth squared, lateral noise, edge and grazing-angle holes, flying pixels,
// quantisation; synth/sensor.hpp). Per frame and per preset (fast, standard, accurate), with and
// without the box's length and width given:
//   centre error   |t_est - t_gt|, the box centre (the primitives' model origin is their bounding
//                  box centre, primitives.hpp)
//   yaw error      the angle between the estimated x axis and the true footprint's length axis on
//                  the plane, modulo the footprint's symmetry (a half turn; a quarter turn for a
//                  square footprint, the cube)
//   normal error   the angle between the fitted plane's normal and the table's (world z)
//   time           LocateResult::timings.total_ms, the second and later frames of one PlaneLocator
//                  (its buffers warm), wall clock: run it on an idle core (taskset -c 1)
// A frame where the locator returns no object counts as a miss (its errors are left out and the
// misses reported).
//
// Usage: build/bench/eval_locate_synthetic [--frames 200] [--seed 1] [--sensor d435|kinect|none]
//        [--max-pose-points N]
// --max-pose-points: LocateParams::max_pose_points of the fast and standard presets (accurate keeps
// every point). Prints a Markdown table, then one JSON line with every figure.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_stats.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/evaluate/box_error.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "pose6d/synth/primitives.hpp"

using namespace pose6d;
using namespace pose6d::estimate;
using namespace pose6d::evaluate;

namespace {

using pose6d::bench::median_or_nan;
using pose6d::bench::quantile_or_nan;

constexpr double kDeg = 180.0 / M_PI;

struct Errors {
  std::vector<double> centre_mm, vertical_mm, planar_mm, yaw_deg, normal_deg, time_ms;
  int misses = 0;
};

struct Method {
  const char* name;
  LocateParams params;
  bool with_size;
};

}  // namespace

int main(int argc, char** argv) {
  int frames = 200;
  std::uint64_t seed = 1;
  std::string sensor = "d435";
  long long max_pose_points = -1;  // -1: each preset's own
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (a == "--max-pose-points" && i + 1 < argc) max_pose_points = std::atoll(argv[++i]);
    else if (a == "--seed" && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--sensor" && i + 1 < argc) sensor = argv[++i];
    else {
      std::fprintf(stderr, "usage: %s [--frames N] [--seed S] [--sensor d435|kinect|none] [--max-pose-points N]\n", argv[0]);
      return 2;
    }
  }
  if (frames < 1 || (sensor != "d435" && sensor != "kinect" && sensor != "none")) {
    std::fprintf(stderr, "eval_locate_synthetic: --frames must be >= 1 and --sensor d435, kinect or none\n");
    return 2;
  }

  synth::SynthParams sp;
  sp.layout = synth::LayoutKind::tabletop;
  sp.tabletop.objects = 1;
  sp.tabletop.distance_min_m = 0.5;
  sp.tabletop.distance_max_m = 1.5;
  sp.tabletop.pitch_min_rad = 30.0 / kDeg;
  sp.tabletop.pitch_max_rad = 89.0 / kDeg;
  sp.sensor.kind = sensor == "d435" ? synth::SensorKind::d435 : sensor == "kinect" ? synth::SensorKind::kinect : synth::SensorKind::none;
  sp.render.shade = false;
  sp.seed = seed;

  std::vector<Method> methods;
  for (const char* preset : {"fast", "standard", "accurate"}) {
    LocateParams p = std::strcmp(preset, "fast") == 0       ? LocateParams::fast()
                     : std::strcmp(preset, "accurate") == 0 ? LocateParams::accurate()
                                                            : LocateParams::standard();
    // --max-pose-points: the fast and standard presets' cap (accurate keeps every point).
    if (max_pose_points >= 0 && p.max_pose_points != 0) p.max_pose_points = static_cast<std::size_t>(max_pose_points);
    methods.push_back({preset, p, false});
    methods.push_back({preset, p, true});
  }
  std::vector<Errors> errors(methods.size());
  std::vector<PlaneLocator> locators;
  for (const Method& m : methods) locators.emplace_back(m.params);
  LocateResult r;

  for (int f = 0; f < frames; ++f) {
    // A fresh box every frame: the cube and the cuboid of Table C.1 in turn.
    const synth::PrimitiveKind kind = f % 2 == 0 ? synth::PrimitiveKind::cuboid : synth::PrimitiveKind::cube;
    const synth::PrimitiveShape shape = synth::sample_primitive(kind, seed * 1000003ull + static_cast<std::uint64_t>(f));
    std::vector<synth::SynthObject> models;
    models.push_back(synth::make_synth_object(model::make_object_model(
        1, synth::primitive_name(kind), synth::primitive_mesh(shape), synth::primitive_symmetries(shape))));
    const Eigen::Vector3d size = models[0].model->bbox_size;
    synth::FrameGenerator generator(models, sp);
    synth::SynthFrame frame;
    generator.make(f, 0, frame, false);
    if (frame.gt.empty()) continue;
    const Eigen::Isometry3d& T_cam_obj = frame.gt[0].T_cam_obj;
    const Eigen::Vector3d up = frame.T_world_cam.linear().transpose() * Eigen::Vector3d::UnitZ();  // table normal, camera frame
    const RestingFootprint gt = resting_footprint(T_cam_obj, size, up);

    for (std::size_t k = 0; k < methods.size(); ++k) {
      LocateParams p = methods[k].params;
      if (methods[k].with_size) {
        p.size_m = Eigen::Vector2f(static_cast<float>(gt.length), static_cast<float>(gt.width));
        locators[k] = PlaneLocator(p);  // a new size: buffers start cold, so this frame's time is not kept
      }
      locators[k].locate(frame.depth, sp.camera, frame.T_world_cam, {}, r);
      Errors& e = errors[k];
      if (f > 0 && !methods[k].with_size) e.time_ms.push_back(r.timings.total_ms);
      if (methods[k].with_size) {
        locators[k].locate(frame.depth, sp.camera, frame.T_world_cam, {}, r);  // warm: time this one
        e.time_ms.push_back(r.timings.total_ms);
      }
      if (!r.ok() || r.objects.empty()) {
        ++e.misses;
        continue;
      }
      const LocatedObject& o = r.objects[0];
      const Eigen::Vector3d d = o.T_cam_obj.translation() - T_cam_obj.translation();
      e.centre_mm.push_back(d.norm() * 1000.0);
      e.vertical_mm.push_back(d.dot(up) * 1000.0);
      e.planar_mm.push_back((d - d.dot(up) * up).norm() * 1000.0);
      e.yaw_deg.push_back(footprint_yaw_error_deg(o.T_cam_obj.linear().col(0), gt, up));
      e.normal_deg.push_back(std::acos(std::min(1.0, std::abs(r.plane.normal.cast<double>().dot(up)))) * kDeg);
    }
    if ((f + 1) % 20 == 0) std::fprintf(stderr, "\r%d / %d frames", f + 1, frames);
  }
  std::fprintf(stderr, "\n");

  std::printf("%d synthetic frames, sensor %s, seed %llu\n\n", frames, sensor.c_str(), static_cast<unsigned long long>(seed));
  std::printf("| preset | size given | median ms | centre median / p90 mm | of it: on the plane / height (signed) mm | yaw median / p90 deg | normal median deg | misses |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  std::string json = "{\"frames\": " + std::to_string(frames) + ", \"sensor\": \"" + sensor + "\", \"methods\": [";
  for (std::size_t k = 0; k < methods.size(); ++k) {
    const Errors& e = errors[k];
    const double t = median_or_nan(e.time_ms), c = median_or_nan(e.centre_mm), c90 = quantile_or_nan(e.centre_mm, 0.9);
    const double y = median_or_nan(e.yaw_deg), y90 = quantile_or_nan(e.yaw_deg, 0.9), n = median_or_nan(e.normal_deg);
    std::printf("| %s | %s | %.2f | %.2f / %.2f | %.2f / %+.2f | %.2f / %.2f | %.3f | %d |\n", methods[k].name,
                methods[k].with_size ? "yes" : "no", t, c, c90, median_or_nan(e.planar_mm), median_or_nan(e.vertical_mm), y, y90, n, e.misses);
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "%s{\"preset\": \"%s\", \"size_given\": %s, \"time_ms\": %.4f, \"centre_mm\": %.4f, \"centre_p90_mm\": %.4f, "
                  "\"yaw_deg\": %.4f, \"yaw_p90_deg\": %.4f, \"normal_deg\": %.4f, \"misses\": %d}",
                  k ? ", " : "", methods[k].name, methods[k].with_size ? "true" : "false", t, c, c90, y, y90, n, e.misses);
    json += buf;
  }
  std::printf("\n%s]}\n", json.c_str());
  return 0;
}
