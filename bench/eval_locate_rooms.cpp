// The plane locator in synthetic rooms: does it pick the table top (not the floor), and report the
// objects on it (not the furniture)?
//
// Frames: one room per frame (synth/room_layout.hpp, its defaults): a table of 0.6-1.2 x 0.5-0.8 m,
// 0.70-0.78 m high, on a floor, walls behind and to the left (70 % each), 2-6 pieces of furniture
// and boxes on the floor, five of [PointNetGrasp]'s primitives on the top, a 640x480 D435 1.2-2.0 m
// from them at a pitch of 25-40 degrees, with the D435 noise model. The locator: the standard preset,
// one thread, no size given, no T_world_cam, the rendered colour image registered to the depth (as a
// D435 gives it; --no-rgb: depth only). Per frame:
//   top found      the locator's plane is the table top: normal within 2 degrees and offset d within
//                  1 cm of the truth (the top z = 0 of the world in the camera frame)
//   precision      reported objects whose box centre is within 2 cm of a true object's centre
//                  (evaluate::match_boxes: the nearest; each true object counts once), of all reported
//   recall         true objects found so, of those at least 10 % visible (BOP19's targets)
//   centre, yaw    of the matched ones (yaw modulo the footprint's symmetry, evaluate/box_error.hpp;
//                  upright cylinders, whose footprint is a disc, have no yaw and are left out)
//   false positives where the unmatched reports stand (below or beside the top, a fragment of an
//                  object found, a centre 2-6 cm off, elsewhere on the top), and the targets
//                  missed with the top chosen or not
//   camera         height above the found plane, pitch and roll (estimate/world_frame.hpp) against
//                  the true camera above the top (all frames with a plane, and those with the top)
//   time           LocateResult::timings.total_ms, wall clock, second and later frames (warm buffers):
//                  run it on an idle core (taskset -c 1)
//
// Usage: build/bench/eval_locate_rooms [--frames 200] [--seed 1] [--verbose] [--no-noise] [--no-rgb]
//        [--param name=value ...]
// --param: a `pose6d locate` parameter by name (estimate::locate_params, e.g. ray_smoothing=0);
// --no-noise: no sensor model (what the geometry alone costs); --no-rgb: no colour image (the
// locator's colour rules off: what the depth alone gives); --verbose: each frame's planes, the
// false positives, the large yaw errors, and the boxes' edges against the true objects' along the
// view, per primitive kind. Prints a Markdown table, then one JSON line with every figure.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "bench_stats.hpp"
#include "pose6d/estimate/locate_method.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/estimate/world_frame.hpp"
#include "pose6d/evaluate/box_error.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"

using namespace pose6d;
using pose6d::bench::median_or_nan;
using pose6d::bench::quantile_or_nan;

namespace {

constexpr double kDeg = 180.0 / M_PI;

struct CameraErrors {
  std::vector<double> height_mm, pitch_deg, roll_deg;
  void add(const estimate::CameraOnPlane& c, const Eigen::Isometry3d& T_world_cam) {
    const Eigen::Matrix3d& R = T_world_cam.linear();
    height_mm.push_back(std::abs(c.height_m - T_world_cam.translation().z()) * 1e3);
    pitch_deg.push_back(std::abs(c.pitch_rad - std::asin(-R(2, 2))) * kDeg);
    roll_deg.push_back(std::abs(c.roll_rad - std::atan2(-R(2, 0), -R(2, 1))) * kDeg);
  }
};

// The located box's edges against the true object's (its mesh in the camera frame), along the
// camera's forward direction on the top (near, far), across it (left, right) and up (top), and the
// centres' difference along the same axes; "tilt": the true model-box centre against the centre of
// the true object's vertical box (what a box on the plane can at best report).
struct EdgeErrors {
  std::vector<double> e[12];
  void add(const estimate::LocatedObject& o, const TriangleMesh& mesh, const Eigen::Isometry3d& T, const Eigen::Vector3d& up,
           double d) {
    Eigen::Vector3d fwd = Eigen::Vector3d::UnitZ() - up.z() * up;
    fwd.normalize();
    const Eigen::Vector3d lat = up.cross(fwd);
    double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
    for (const Eigen::Vector3f& v : mesh.vertices) {
      const Eigen::Vector3d p = T * v.cast<double>();
      const double c[3] = {p.dot(fwd), p.dot(lat), p.dot(up) + d};
      for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], c[i]), hi[i] = std::max(hi[i], c[i]);
    }
    const Eigen::Matrix3d R = o.T_cam_obj.linear();
    const Eigen::Vector3d c = o.T_cam_obj.translation();
    double half[2];
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d a = i == 0 ? fwd : lat;
      half[i] = 0.5 * (o.length * std::abs(R.col(0).dot(a)) + o.width * std::abs(R.col(1).dot(a)));
    }
    const double cf = c.dot(fwd), cl = c.dot(lat), cu = c.dot(up) + d;
    e[0].push_back((cf - half[0] - lo[0]) * 1e3);
    e[1].push_back((cf + half[0] - hi[0]) * 1e3);
    e[2].push_back((cl - half[1] - lo[1]) * 1e3);
    e[3].push_back((cl + half[1] - hi[1]) * 1e3);
    e[4].push_back((cu + 0.5 * o.height - hi[2]) * 1e3);
    const Eigen::Vector3d t = T.translation();
    e[5].push_back((cf - t.dot(fwd)) * 1e3);
    e[6].push_back((cl - t.dot(lat)) * 1e3);
    e[7].push_back((cu - t.dot(up) - d) * 1e3);
    e[8].push_back((t.dot(fwd) - 0.5 * (lo[0] + hi[0])) * 1e3);
    e[9].push_back((t.dot(up) + d - 0.5 * (lo[2] + hi[2])) * 1e3);
  }
  void print(const char* name) const {
    std::fprintf(stderr, "  %-16s n %4zu:", name, e[0].size());
    for (int i = 0; i < 10; ++i) std::fprintf(stderr, " %6.1f", median_or_nan(e[i]));
    std::fprintf(stderr, "\n");
  }
};

// Whether the object's footprint on the top is a disc, so that it has no yaw: every part a cylinder
// (the cylinder and the coaxial two cylinders) standing on its axis. Any yaw the locator reports for
// it is right, and footprint_yaw_error_deg, which knows only the box's half and quarter turns,
// scored 20-45 degree "errors" for them.
bool round_footprint(const synth::SynthObject& object, const Eigen::Isometry3d& T_cam_obj, const Eigen::Vector3d& up) {
  if (!object.primitive) return false;
  for (const synth::PrimitivePart& p : object.primitive->parts) {
    if (p.type != synth::PrimitivePart::Type::cylinder || std::abs(p.centre_m.x()) + std::abs(p.centre_m.y()) > 1e-9) return false;
  }
  return std::abs(T_cam_obj.linear().col(2).dot(up)) > std::cos(1.0 / kDeg);  // the axis vertical, within a degree
}

// Where a reported object that matches no true object stands: below the top (on the floor: clutter,
// legs), beside it, on it within 6 cm of a true object already matched (a fragment) or not matched
// (a centre 2-6 cm off: a merge or a partial view), or elsewhere on the top.
enum class FalsePositive { below_top, off_top, duplicate, far_centre, on_top };
constexpr int kFalsePositiveKinds = 5;
constexpr const char* kFalsePositiveNames[kFalsePositiveKinds] = {"below the top", "beside the top", "fragment",
                                                                  "centre 2-6 cm off", "elsewhere on the top"};

}  // namespace

int main(int argc, char** argv) {
  int frames = 200;
  std::uint64_t seed = 1;
  bool verbose = false, no_noise = false, no_rgb = false;
  std::map<std::string, std::string> values;  // --param name=value: the locate method's parameters by name
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (a == "--seed" && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--verbose") verbose = true;
    else if (a == "--no-noise") no_noise = true;
    else if (a == "--no-rgb") no_rgb = true;
    else if (a == "--param" && i + 1 < argc) {
      const std::string nv = argv[++i];
      const std::size_t eq = nv.find('=');
      if (eq == std::string::npos) {
        std::fprintf(stderr, "eval_locate_rooms: --param wants name=value, got %s\n", nv.c_str());
        return 2;
      }
      values[nv.substr(0, eq)] = nv.substr(eq + 1);
    }
    else {
      std::fprintf(stderr, "usage: %s [--frames N] [--seed S] [--verbose] [--no-noise] [--no-rgb] [--param name=value]\n",
                   argv[0]);
      return 2;
    }
  }
  if (frames < 1) {
    std::fprintf(stderr, "eval_locate_rooms: --frames must be >= 1\n");
    return 2;
  }

  synth::SynthParams sp;
  sp.layout = synth::LayoutKind::room;
  sp.sensor.kind = no_noise ? synth::SensorKind::none : synth::SensorKind::d435;
  sp.render.shade = !no_rgb;  // the colour image, shaded (renderer.hpp)
  sp.write_masks = false;
  sp.seed = seed;
  const std::vector<synth::SynthObject> models = synth::make_primitive_objects(seed);
  synth::FrameGenerator generator(models, sp);
  estimate::PlaneLocator locator(estimate::locate_params(values));
  estimate::LocateResult r;
  synth::SynthFrame frame;

  int with_plane = 0, top_found = 0, reported = 0, true_positive = 0, targets = 0, found = 0;
  int false_positives[kFalsePositiveKinds] = {}, missed_on_top = 0, missed_off_top = 0, round_matched = 0;
  std::vector<double> centre_mm, yaw_deg, time_ms, normal_deg, offset_mm;
  CameraErrors camera_all, camera_top;
  EdgeErrors edges[8];
  for (int f = 0; f < frames; ++f) {
    generator.make(f, 0, frame, true);  // with gt_info: which objects are targets
    locator.locate(frame.depth, sp.camera, std::nullopt, {}, no_rgb ? nullptr : &frame.render.color, r);
    if (f > 0) time_ms.push_back(r.timings.total_ms);

    // The truth: the top z = 0 in the camera frame (normal towards the camera, which is above it).
    const Eigen::Vector3d up = frame.T_world_cam.linear().transpose() * Eigen::Vector3d::UnitZ();
    const double d_true = frame.T_world_cam.translation().z();
    bool on_top = false;
    if (r.reason != segment::Reason::no_plane_found && r.reason != segment::Reason::too_few_points) {
      ++with_plane;
      const Eigen::Vector3d n = r.plane.normal.cast<double>();
      const double n_err = evaluate::plane_normal_error_deg(n, up), d_err = std::abs(r.plane.d - d_true);
      normal_deg.push_back(n_err);
      offset_mm.push_back(d_err * 1e3);
      on_top = n_err < 2.0 && d_err < 0.01;
      top_found += on_top;
      const estimate::CameraOnPlane c = estimate::camera_on_plane(n, r.plane.d);
      camera_all.add(c, frame.T_world_cam);
      if (on_top) camera_top.add(c, frame.T_world_cam);
    }
    if (verbose) {  // every plane against the top: which one won, and why
      std::fprintf(stderr, "frame %d: %s, %zu objects\n", f, on_top ? "top" : "MISSED", r.objects.size());
      for (std::size_t k = 0; k < r.planes.size(); ++k) {
        const estimate::LocatedPlane& p = r.planes[k];
        std::fprintf(stderr, "  %c plane %zu: normal %.2f deg, d - d_top %+.3f m, inliers %zu, extent %zu (%.2f m2), standing %zu\n",
                     k == r.support_index ? '*' : ' ', k, evaluate::plane_normal_error_deg(p.plane.normal.cast<double>(), up),
                     p.plane.d - d_true, p.inliers, p.extent_points, p.extent_area_m2, p.standing);
      }
    }

    std::vector<evaluate::TruthBox> truth;
    std::vector<bool> is_target, round;
    for (std::size_t k = 0; k < frame.gt.size(); ++k) {
      const synth::SynthObject* m = nullptr;
      for (const synth::SynthObject& s : models) {
        if (s.obj_id() == frame.gt[k].obj_id) m = &s;
      }
      truth.push_back({frame.gt[k].T_cam_obj, m->model->bbox_size});
      round.push_back(round_footprint(*m, frame.gt[k].T_cam_obj, up));
      is_target.push_back(frame.info[k].visib_fract >= sp.target_min_visib_fract);
      targets += is_target.back();
    }
    std::vector<Eigen::Isometry3d> located;
    for (const estimate::LocatedObject& o : r.objects) located.push_back(o.T_cam_obj);
    if (on_top && !located.empty() && !truth.empty()) {  // the box's edges against the true object's, along the view
      const std::vector<evaluate::BoxMatch> near = evaluate::match_boxes(located, truth, up);
      for (std::size_t j = 0; j < near.size(); ++j) {
        if (near[j].centre_error_m >= 0.06) continue;
        const synth::SynthObject* m = nullptr;
        for (const synth::SynthObject& s : models) {
          if (s.obj_id() == frame.gt[near[j].truth].obj_id) m = &s;
        }
        const int kind = (m->obj_id() - 1) % 7;
        edges[kind].add(r.objects[j], m->model->mesh, truth[near[j].truth].T_cam_obj, up, d_true);
        edges[7].add(r.objects[j], m->model->mesh, truth[near[j].truth].T_cam_obj, up, d_true);
      }
    }
    reported += static_cast<int>(located.size());
    std::vector<bool> taken(truth.size(), false);
    if (!located.empty() && !truth.empty()) {
      const std::vector<evaluate::BoxMatch> matches = evaluate::match_boxes(located, truth, up);
      for (std::size_t j = 0; j < matches.size(); ++j) {
        const evaluate::BoxMatch& m = matches[j];
        if (m.centre_error_m >= 0.02 || taken[m.truth]) {
          // A false positive, by where it stands in the room's world frame (the top is z = 0).
          const Eigen::Vector3d c = frame.T_world_cam * located[j].translation();
          const synth::RoomTable& table = generator.room_scene(f).table;
          const double bottom = c.z() - 0.5 * r.objects[j].height;
          FalsePositive kind = FalsePositive::on_top;
          if (bottom < -0.03) kind = FalsePositive::below_top;
          else if (std::abs(c.x()) > 0.5 * table.length_m + 0.03 || std::abs(c.y()) > 0.5 * table.width_m + 0.03)
            kind = FalsePositive::off_top;
          else if (m.centre_error_m < 0.06) kind = taken[m.truth] ? FalsePositive::duplicate : FalsePositive::far_centre;
          ++false_positives[static_cast<int>(kind)];
          if (verbose) {
            std::fprintf(stderr, "  false positive (%s): world (%.3f, %.3f, %.3f) m, %.0f x %.0f x %.0f mm, nearest true (obj %d) %.1f mm\n",
                         kFalsePositiveNames[static_cast<int>(kind)], c.x(), c.y(), c.z(), r.objects[j].length * 1e3,
                         r.objects[j].width * 1e3, r.objects[j].height * 1e3, frame.gt[m.truth].obj_id, m.centre_error_m * 1e3);
          }
          continue;
        }
        taken[m.truth] = true;
        ++true_positive;
        found += is_target[m.truth];
        centre_mm.push_back(m.centre_error_m * 1e3);
        if (round[m.truth]) {
          ++round_matched;
          continue;
        }
        yaw_deg.push_back(m.yaw_error_deg);
        if (verbose && m.yaw_error_deg > 20) {  // which footprints the large yaw errors are
          const evaluate::RestingFootprint fp = evaluate::resting_footprint(truth[m.truth].T_cam_obj, truth[m.truth].size_m, up);
          std::fprintf(stderr, "  yaw %.1f deg: obj %d, footprint %.1f x %.1f mm\n", m.yaw_error_deg,
                       frame.gt[m.truth].obj_id, fp.length * 1e3, fp.width * 1e3);
        }
      }
    }
    for (std::size_t k = 0; k < truth.size(); ++k) {  // the targets missed, and whether the plane was the top
      if (is_target[k] && !taken[k]) ++(on_top ? missed_on_top : missed_off_top);
    }
    if ((f + 1) % 20 == 0) std::fprintf(stderr, "\r%d / %d frames", f + 1, frames);
  }
  std::fprintf(stderr, "\n");

  if (verbose) {
    std::fprintf(stderr, "edge errors (mm, located - true, median), along the view on the top: near far left right top | centre fwd lat up | tilt offset fwd up\n");
    for (int k = 0; k < 8; ++k) edges[k].print(k < 7 ? synth::primitive_name(synth::kPrimitiveKinds[static_cast<std::size_t>(k)]) : "all");
  }
  const double top_fraction = static_cast<double>(top_found) / frames;
  const double precision = reported > 0 ? static_cast<double>(true_positive) / reported : std::nan("");
  const double recall = targets > 0 ? static_cast<double>(found) / targets : std::nan("");
  std::printf("%d synthetic D435 room frames, seed %llu, standard preset, 1 thread, %s\n\n", frames,
              static_cast<unsigned long long>(seed), no_rgb ? "depth only" : "depth and colour");
  std::printf("| figure | value |\n|---|---|\n");
  std::printf("| frames with a plane | %d |\n", with_plane);
  std::printf("| plane is the table top (2 deg, 1 cm) | %d (%.1f %%) |\n", top_found, 100.0 * top_fraction);
  std::printf("| plane normal error median / p95 deg | %.2f / %.2f |\n", median_or_nan(normal_deg), quantile_or_nan(normal_deg, 0.95));
  std::printf("| plane offset error median / p95 mm | %.1f / %.1f |\n", median_or_nan(offset_mm), quantile_or_nan(offset_mm, 0.95));
  std::printf("| objects reported / true positives (2 cm) | %d / %d |\n", reported, true_positive);
  std::printf("| precision | %.3f |\n", precision);
  std::printf("| recall (of %d targets, visib >= 0.1) | %.3f |\n", targets, recall);
  for (int k = 0; k < kFalsePositiveKinds; ++k) {
    std::printf("| false positives: %s | %d |\n", kFalsePositiveNames[k], false_positives[k]);
  }
  std::printf("| targets missed: plane the top / not | %d / %d |\n", missed_on_top, missed_off_top);
  std::printf("| matched centre error median / p95 mm | %.1f / %.1f |\n", median_or_nan(centre_mm), quantile_or_nan(centre_mm, 0.95));
  std::printf("| matched yaw error median / p95 deg (%d round footprints left out) | %.2f / %.2f |\n", round_matched,
              median_or_nan(yaw_deg), quantile_or_nan(yaw_deg, 0.95));
  std::printf("| camera height error median / p95 mm, all planes | %.1f / %.1f |\n", median_or_nan(camera_all.height_mm),
              quantile_or_nan(camera_all.height_mm, 0.95));
  std::printf("| camera height error median / p95 mm, top found | %.1f / %.1f |\n", median_or_nan(camera_top.height_mm),
              quantile_or_nan(camera_top.height_mm, 0.95));
  std::printf("| camera pitch error median / p95 deg, all / top found | %.2f / %.2f, %.3f / %.3f |\n",
              median_or_nan(camera_all.pitch_deg), quantile_or_nan(camera_all.pitch_deg, 0.95),
              median_or_nan(camera_top.pitch_deg), quantile_or_nan(camera_top.pitch_deg, 0.95));
  std::printf("| camera roll error median / p95 deg, all / top found | %.2f / %.2f, %.3f / %.3f |\n",
              median_or_nan(camera_all.roll_deg), quantile_or_nan(camera_all.roll_deg, 0.95),
              median_or_nan(camera_top.roll_deg), quantile_or_nan(camera_top.roll_deg, 0.95));
  std::printf("| time per frame median / p95 ms | %.2f / %.2f |\n", median_or_nan(time_ms), quantile_or_nan(time_ms, 0.95));
  std::printf("\n{\"frames\": %d, \"seed\": %llu, \"with_plane\": %d, \"top_fraction\": %.4f, \"reported\": %d, "
              "\"true_positives\": %d, \"targets\": %d, \"precision\": %.4f, \"recall\": %.4f, \"centre_mm\": %.3f, "
              "\"yaw_deg\": %.3f, \"height_mm_all\": %.3f, \"height_mm_top\": %.3f, \"pitch_deg_top\": %.4f, "
              "\"roll_deg_top\": %.4f, \"time_ms\": %.3f, \"time_p95_ms\": %.3f}\n",
              frames, static_cast<unsigned long long>(seed), with_plane, top_fraction, reported, true_positive, targets,
              precision, recall, median_or_nan(centre_mm), median_or_nan(yaw_deg), median_or_nan(camera_all.height_mm),
              median_or_nan(camera_top.height_mm), median_or_nan(camera_top.pitch_deg), median_or_nan(camera_top.roll_deg),
              median_or_nan(time_ms), quantile_or_nan(time_ms, 0.95));
  return 0;
}
