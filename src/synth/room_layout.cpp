#include "pose6d/synth/room_layout.hpp"

#include <cmath>
#include <string>

#include "geometry2d.hpp"
#include "placement.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/rotation.hpp"
#include "random.hpp"
#include "require.hpp"

namespace pose6d::synth {

namespace {


using detail::require;

void require_range(const char* min_field, const char* max_field, double min, double max) {
  require_param(std::isfinite(min) && min > 0.0, min_field, "finite and > 0", min);
  if (!(std::isfinite(max) && max >= min)) {
    throw_bad_param(max_field, std::string("finite and >= ") + min_field + " = " + param_value_text(min), param_value_text(max));
  }
}

void require_non_negative(bool ok_finite, double value, const char* field) {
  require_param(ok_finite && std::isfinite(value) && value >= 0.0, field, "finite and >= 0", value);
}

Eigen::Isometry3d pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// A piece of clutter in its own frame: origin on the floor at the centre of its footprint, z up.
struct Piece {
  std::string kind;
  std::vector<RoomBox> boxes;  // T_world_box relative to the piece's frame
  double half_x = 0, half_y = 0;  // its footprint
};

void add_box(Piece& p, double x, double y, double z, double sx, double sy, double sz) {
  RoomBox b;
  b.part = RoomPart::clutter;
  b.kind = p.kind;
  b.T_world_box = pose(x, y, z, 0.0);
  b.size_m = Eigen::Vector3d(sx, sy, sz);
  p.boxes.push_back(b);
}

// A top of l x w x t whose upper surface is at height h, on four legs of side `leg` set in by `inset`.
void add_table(Piece& p, double l, double w, double h, double t, double leg, double inset) {
  add_box(p, 0, 0, h - 0.5 * t, l, w, t);
  const double lx = 0.5 * l - inset - 0.5 * leg, ly = 0.5 * w - inset - 0.5 * leg, lh = h - t;
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) add_box(p, sx * lx, sy * ly, 0.5 * lh, leg, leg, lh);
  }
  p.half_x = 0.5 * l, p.half_y = 0.5 * w;
}

// Furniture-sized shapes, sizes of ordinary furniture (metres).
Piece make_piece(int kind, detail::Rng& rng) {
  Piece p;
  switch (kind) {
    case 0: {  // a cardboard box
      p.kind = "box";
      const double sx = rng.uniform(0.2, 0.6), sy = rng.uniform(0.2, 0.6), sz = rng.uniform(0.15, 0.6);
      add_box(p, 0, 0, 0.5 * sz, sx, sy, sz);
      p.half_x = 0.5 * sx, p.half_y = 0.5 * sy;
      break;
    }
    case 1: {  // another table
      p.kind = "table";
      add_table(p, rng.uniform(0.6, 1.2), rng.uniform(0.5, 0.8), rng.uniform(0.70, 0.78), 0.03, 0.05, 0.03);
      break;
    }
    case 2: {  // a chair: a seat on four legs and a back on its +y side
      p.kind = "chair";
      const double s = rng.uniform(0.40, 0.48), h = rng.uniform(0.42, 0.48), back = rng.uniform(0.40, 0.50);
      add_table(p, s, s, h, 0.03, 0.035, 0.0);
      add_box(p, 0, 0.5 * s - 0.015, h + 0.5 * back, s, 0.03, back);
      break;
    }
    default: {  // a shelf: two sides, a back panel and boards
      p.kind = "shelf";
      const double w = rng.uniform(0.6, 1.0), d = rng.uniform(0.28, 0.40), h = rng.uniform(1.2, 1.8);
      const int boards = 3 + static_cast<int>(rng.below(3));
      for (const double sx : {-1.0, 1.0}) add_box(p, sx * (0.5 * w - 0.01), 0, 0.5 * h, 0.02, d, h);
      add_box(p, 0, 0.5 * d - 0.005, 0.5 * h, w - 0.04, 0.01, h);
      for (int k = 0; k < boards; ++k) {
        const double z = 0.01 + (h - 0.02) * k / (boards - 1.0);
        add_box(p, 0, -0.005, z, w - 0.04, d - 0.01, 0.02);
      }
      p.half_x = 0.5 * w, p.half_y = 0.5 * d;
      break;
    }
  }
  return p;
}

detail::Polygon rectangle(double half_x, double half_y, double yaw) {
  const Eigen::Rotation2Dd R(yaw);
  return {R * Eigen::Vector2d(-half_x, -half_y), R * Eigen::Vector2d(half_x, -half_y), R * Eigen::Vector2d(half_x, half_y),
          R * Eigen::Vector2d(-half_x, half_y)};
}

}  // namespace

const char* room_part_name(RoomPart part) {
  switch (part) {
    case RoomPart::table_top: return "table_top";
    case RoomPart::table_leg: return "table_leg";
    case RoomPart::wall: return "wall";
    case RoomPart::clutter: return "clutter";
  }
  return "?";
}

void RoomParams::validate() const {
  require_param(objects >= 1, "RoomParams.objects", ">= 1", objects);
  require_non_negative(true, min_gap_m, "RoomParams.min_gap_m");
  require_non_negative(true, edge_margin_m, "RoomParams.edge_margin_m");
  require_param(max_tries >= 1, "RoomParams.max_tries", ">= 1", max_tries);
  require_range("RoomParams.table_length_min_m", "RoomParams.table_length_max_m", table_length_min_m, table_length_max_m);
  require_range("RoomParams.table_width_min_m", "RoomParams.table_width_max_m", table_width_min_m, table_width_max_m);
  require_range("RoomParams.table_height_min_m", "RoomParams.table_height_max_m", table_height_min_m, table_height_max_m);
  require_range("RoomParams.table_thickness_min_m", "RoomParams.table_thickness_max_m", table_thickness_min_m,
                table_thickness_max_m);
  if (!(table_thickness_max_m < table_height_min_m)) {
    throw_bad_param("RoomParams.table_thickness_max_m", "< table_height_min_m = " + param_value_text(table_height_min_m),
                    param_value_text(table_thickness_max_m));
  }
  require_param(std::isfinite(leg_size_m) && leg_size_m > 0.0, "RoomParams.leg_size_m", "finite and > 0", leg_size_m);
  require_non_negative(true, leg_inset_m, "RoomParams.leg_inset_m");
  if (!(leg_size_m + leg_inset_m < 0.5 * table_width_min_m)) {
    throw_bad_param("RoomParams.leg_size_m", "such that leg_size_m + leg_inset_m < table_width_min_m / 2 = " +
                    param_value_text(0.5 * table_width_min_m), param_value_text(leg_size_m));
  }
  if (!(edge_margin_m < 0.5 * table_width_min_m)) {
    throw_bad_param("RoomParams.edge_margin_m", "< table_width_min_m / 2 = " + param_value_text(0.5 * table_width_min_m),
                    param_value_text(edge_margin_m));
  }
  require_param(wall_probability >= 0.0 && wall_probability <= 1.0, "RoomParams.wall_probability", "in [0, 1]",
                wall_probability);
  require_range("RoomParams.wall_distance_min_m", "RoomParams.wall_distance_max_m", wall_distance_min_m, wall_distance_max_m);
  require_param(std::isfinite(wall_height_m) && wall_height_m > 0.0, "RoomParams.wall_height_m", "finite and > 0",
                wall_height_m);
  require_param(clutter_min >= 0, "RoomParams.clutter_min", ">= 0", clutter_min);
  if (clutter_max < clutter_min) {
    throw_bad_param("RoomParams.clutter_max", ">= clutter_min = " + std::to_string(clutter_min),
                    param_value_text(static_cast<long long>(clutter_max)));
  }
  require_param(std::isfinite(clutter_range_m) && clutter_range_m > 0.0, "RoomParams.clutter_range_m", "finite and > 0",
                clutter_range_m);
  require_non_negative(true, clutter_clearance_m, "RoomParams.clutter_clearance_m");
  require_range("RoomParams.distance_min_m", "RoomParams.distance_max_m", distance_min_m, distance_max_m);
  require_param(pitch_min_rad > 0.0 && pitch_min_rad < 0.5 * kPi, "RoomParams.pitch_min_rad", "in (0, pi/2)", pitch_min_rad);
  require_param(pitch_max_rad >= pitch_min_rad && pitch_max_rad < 0.5 * kPi, "RoomParams.pitch_max_rad",
                "in [pitch_min_rad, pi/2)", pitch_max_rad);
  require_param(azimuth_spread_rad >= 0.0 && azimuth_spread_rad <= 0.5 * kPi, "RoomParams.azimuth_spread_rad",
                "in [0, pi/2]", azimuth_spread_rad);
  require_non_negative(true, look_at_jitter_m, "RoomParams.look_at_jitter_m");
}

TriangleMesh box_mesh(const Eigen::Vector3d& size_m) {
  TriangleMesh mesh;
  const Eigen::Vector3f h = (0.5 * size_m).cast<float>();
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  }
  // Two counter-clockwise triangles per face, seen from outside.
  mesh.faces = {{0, 2, 3}, {0, 3, 1},   // z-
                {4, 5, 7}, {4, 7, 6},   // z+
                {0, 1, 5}, {0, 5, 4},   // y-
                {2, 6, 7}, {2, 7, 3},   // y+
                {0, 4, 6}, {0, 6, 2},   // x-
                {1, 3, 7}, {1, 7, 5}};  // x+
  return mesh;
}

RoomScene make_room_scene(const std::vector<SynthObject>& models, const RoomParams& params, std::uint64_t seed,
                          int scene_id) {
  params.validate();
  require(!models.empty(), "room: no models");
  for (const SynthObject& m : models) {
    require(!m.stable_poses.empty() && !m.hull.empty(), "room: model " + std::to_string(m.obj_id()) + " has no stable pose");
  }
  detail::Rng rng(detail::stream_seed(seed, detail::kPurposeRoom, static_cast<std::uint64_t>(scene_id)));
  RoomScene scene;
  RoomTable& t = scene.table;
  t.length_m = rng.uniform(params.table_length_min_m, params.table_length_max_m);
  t.width_m = rng.uniform(params.table_width_min_m, params.table_width_max_m);
  t.height_m = rng.uniform(params.table_height_min_m, params.table_height_max_m);
  t.thickness_m = rng.uniform(params.table_thickness_min_m, params.table_thickness_max_m);

  // The table: its top's upper surface is z = 0, the floor z = -height.
  {
    Piece table;
    table.kind = "table";
    add_table(table, t.length_m, t.width_m, t.height_m, t.thickness_m, params.leg_size_m, params.leg_inset_m);
    for (std::size_t k = 0; k < table.boxes.size(); ++k) {
      RoomBox b = table.boxes[k];
      b.part = k == 0 ? RoomPart::table_top : RoomPart::table_leg;
      b.T_world_box.translation().z() -= t.height_m;
      scene.boxes.push_back(b);
    }
  }

  // Walls: their faces at wall_y (behind) and wall_x (left); "far" when absent.
  double wall_y = INFINITY, wall_x = -INFINITY;
  const double wall_span = 12.0, wall_thick = 0.1;
  for (int w = 0; w < 2; ++w) {
    const bool present = rng.uniform() < params.wall_probability;
    const double distance = rng.uniform(params.wall_distance_min_m, params.wall_distance_max_m);
    if (!present) continue;
    RoomBox b;
    b.part = RoomPart::wall;
    b.item = w;
    b.kind = "wall";
    const double z = 0.5 * params.wall_height_m - t.height_m;
    if (w == 0) {
      wall_y = 0.5 * t.width_m + distance;
      b.T_world_box = pose(0.0, wall_y + 0.5 * wall_thick, z, 0.0);
      b.size_m = Eigen::Vector3d(wall_span, wall_thick, params.wall_height_m);
    } else {
      wall_x = -0.5 * t.length_m - distance;
      b.T_world_box = pose(wall_x - 0.5 * wall_thick, 0.0, z, 0.0);
      b.size_m = Eigen::Vector3d(wall_thick, wall_span, params.wall_height_m);
    }
    scene.boxes.push_back(b);
  }

  // Clutter on the floor, behind or beside the table.
  const int pieces = params.clutter_min + static_cast<int>(rng.below(static_cast<std::uint64_t>(params.clutter_max - params.clutter_min + 1)));
  std::vector<detail::Polygon> taken{rectangle(0.5 * t.length_m, 0.5 * t.width_m, 0.0)};
  std::vector<Eigen::Vector2d> taken_at{Eigen::Vector2d::Zero()};
  for (int k = 0; k < pieces; ++k) {
    const Piece piece = make_piece(static_cast<int>(rng.below(4)), rng);
    bool done = false;
    for (int attempt = 0; attempt < params.max_tries && !done; ++attempt) {
      const double yaw = rng.uniform(0.0, 2.0 * kPi);
      const Eigen::Vector2d at(rng.uniform(-0.5 * t.length_m - params.clutter_range_m, 0.5 * t.length_m + params.clutter_range_m),
                               rng.uniform(-0.5 * t.width_m, 0.5 * t.width_m + params.clutter_range_m));
      const detail::Polygon outline = rectangle(piece.half_x, piece.half_y, yaw);
      bool free = true;
      for (const Eigen::Vector2d& p : outline) {
        // In front of the walls, and nothing nearer the camera than the table's front edge.
        free = free && p.y() + at.y() < wall_y && p.x() + at.x() > wall_x && p.y() + at.y() > -0.5 * t.width_m;
      }
      for (std::size_t j = 0; j < taken.size() && free; ++j) {
        free = detail::separated(outline, at, taken[j], taken_at[j], params.clutter_clearance_m);
      }
      if (!free) continue;
      const Eigen::Isometry3d T_world_piece = pose(at.x(), at.y(), -t.height_m, yaw);
      for (RoomBox b : piece.boxes) {
        b.item = scene.clutter_pieces;
        b.T_world_box = T_world_piece * b.T_world_box;
        scene.boxes.push_back(b);
      }
      taken.push_back(outline);
      taken_at.push_back(at);
      ++scene.clutter_pieces;
      done = true;
    }
    if (!done) ++scene.clutter_left_out;
  }

  // The objects on the top, as the tabletop layout places them, inside the top's edges.
  std::vector<std::vector<Eigen::Vector3d>> hulls;
  for (const SynthObject& model : models) hulls.push_back(model.hull);
  detail::PlacementArea area;
  area.half_x_m = 0.5 * t.length_m - params.edge_margin_m;
  area.half_y_m = 0.5 * t.width_m - params.edge_margin_m;
  area.outline_inside = true;
  area.min_gap_m = params.min_gap_m;
  area.max_tries = params.max_tries;
  scene.left_out = detail::place_resting_objects(models, hulls, params.objects, area, rng, scene.objects);
  return scene;
}

Eigen::Isometry3d sample_room_camera(const RoomScene& scene, const RoomParams& params, std::uint64_t seed, int scene_id,
                                     int im_id) {
  params.validate();
  detail::Rng rng(detail::stream_seed(seed, detail::kPurposeRoomCamera, static_cast<std::uint64_t>(scene_id),
                                      static_cast<std::uint64_t>(im_id)));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const PlacedObject& o : scene.objects) mean += o.T_world_obj.translation();
  if (!scene.objects.empty()) mean /= static_cast<double>(scene.objects.size());
  // Draws until the camera stands clear of every piece of scenery (20 cm around each box).
  constexpr int kTries = 100;
  for (int attempt = 0; attempt < kTries; ++attempt) {
    const double jitter_r = params.look_at_jitter_m * std::sqrt(rng.uniform());
    const double jitter_a = rng.uniform(0.0, 2.0 * kPi);
    const Eigen::Vector3d target(mean.x() + jitter_r * std::cos(jitter_a), mean.y() + jitter_r * std::sin(jitter_a), 0.0);
    const double distance = rng.uniform(params.distance_min_m, params.distance_max_m);
    const double pitch = rng.uniform(params.pitch_min_rad, params.pitch_max_rad);
    const double azimuth = -0.5 * kPi + rng.uniform(-params.azimuth_spread_rad, params.azimuth_spread_rad);
    const Eigen::Vector3d centre =
        target + distance * Eigen::Vector3d(std::cos(pitch) * std::cos(azimuth), std::cos(pitch) * std::sin(azimuth), std::sin(pitch));
    bool clear = true;
    for (const RoomBox& b : scene.boxes) {
      const Eigen::Vector3d local = b.T_world_box.inverse() * centre;
      if ((local.cwiseAbs() - 0.5 * b.size_m).maxCoeff() < 0.2) clear = false;
    }
    if (!clear) continue;
    const Eigen::Vector3d forward = (target - centre).normalized();
    const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear().col(0) = right;
    T.linear().col(1) = forward.cross(right);
    T.linear().col(2) = forward;
    T.translation() = centre;
    return T;
  }
  throw InvalidArgument("room: no camera position clear of the furniture after " + std::to_string(kTries) +
                        " draws; move the clutter away (clutter_range_m) or the camera (distance_*_m)");
}

SupportPlane floor_in_camera(const RoomScene& scene, const Eigen::Isometry3d& T_world_cam) {
  // World z = -height: (R^T e_z) . p_cam + t_z + height = 0.
  SupportPlane plane;
  plane.normal = T_world_cam.linear().transpose() * Eigen::Vector3d::UnitZ();
  plane.offset_m = T_world_cam.translation().z() + scene.table.height_m;
  plane.color = {135, 128, 118};
  return plane;
}

}  // namespace pose6d::synth
