#include "pose6d/synth/primitives.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/rotation.hpp"
#include "random.hpp"

namespace pose6d::synth {

namespace {

constexpr double kDeg = kPi / 180.0;
// Two parts are the same when centres and sizes agree to this (metres): far below any size here,
// far above the rounding of the arithmetic that produced them.
constexpr double kMatchTolerance_m = 1e-9;

void require_size(double value, const char* name) {
  if (!std::isfinite(value) || !(value > 0.0)) {
    throw InvalidArgument(std::string("primitive: ") + name + " must be finite and > 0, got " + std::to_string(value));
  }
}

void require_sizes(const Eigen::Vector3d& lwh, const char* name) {
  const char* axes[3] = {"length", "width", "height"};
  for (int i = 0; i < 3; ++i) {
    require_size(lwh[i], (std::string(name) + " " + axes[i]).c_str());
  }
}

PrimitivePart box_part(const Eigen::Vector3d& centre, const Eigen::Vector3d& size) {
  return {PrimitivePart::Type::box, centre, size};
}

PrimitivePart cylinder_part(const Eigen::Vector3d& centre, double radius, double height) {
  return {PrimitivePart::Type::cylinder, centre, Eigen::Vector3d(2.0 * radius, 2.0 * radius, height)};
}

// Part `bottom_height` high at the bottom, `top_height` on top: the two centres' z, with the
// bounding box centred on the origin.
std::pair<double, double> stacked_centres(double bottom_height, double top_height) {
  const double total = bottom_height + top_height;
  return {-0.5 * total + 0.5 * bottom_height, 0.5 * total - 0.5 * top_height};
}

double round_to_tenth_mm(double metres) { return std::round(metres * 1e4) / 1e4; }

// ---------------------------------------------------------------------------------------------
// Meshes

void append_box(const PrimitivePart& part, TriangleMesh& mesh) {
  const Eigen::Vector3d half = 0.5 * part.size_m;
  for (int axis = 0; axis < 3; ++axis) {
    const int a1 = (axis + 1) % 3;
    const int a2 = (axis + 2) % 3;
    for (int sign : {+1, -1}) {
      // Corners in counter-clockwise order seen from outside: e_a1 x e_a2 = e_axis, so the order
      // (-,-), (+,-), (+,+), (-,+) in (a1, a2) faces +axis; reversed for the -axis face.
      const double s1[4] = {-1, +1, +1, -1};
      const double s2[4] = {-1, -1, +1, +1};
      const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
      for (int k = 0; k < 4; ++k) {
        const int j = sign > 0 ? k : 3 - k;
        Eigen::Vector3d p = part.centre_m;
        p[axis] += sign * half[axis];
        p[a1] += s1[j] * half[a1];
        p[a2] += s2[j] * half[a2];
        mesh.vertices.push_back(p.cast<float>());
        Eigen::Vector3f n = Eigen::Vector3f::Zero();
        n[axis] = static_cast<float>(sign);
        mesh.normals.push_back(n);
      }
      mesh.faces.push_back({base, base + 1, base + 2});
      mesh.faces.push_back({base, base + 2, base + 3});
    }
  }
}

// cos and sin of 2 pi k / n for k = 0 .. n - 1, n a multiple of 4, exactly symmetric: the values of
// one quadrant are computed, the others are the same numbers rotated by 90 degrees, so that a
// rotation of the shape by a multiple of 90 degrees (or a mirror through x) maps ring vertices exactly
// onto ring vertices.
std::vector<std::pair<double, double>> unit_circle(int n) {
  const int quarter = n / 4;
  std::vector<std::pair<double, double>> cs(static_cast<std::size_t>(n));
  for (int k = 0; k <= quarter; ++k) {
    const double c = std::cos(2.0 * kPi * k / n);
    const double s = std::cos(2.0 * kPi * (quarter - k) / n);  // = sin(2 pi k / n), mirrored exactly
    cs[static_cast<std::size_t>(k)] = {k == quarter ? 0.0 : c, k == 0 ? 0.0 : s};
  }
  for (int k = quarter + 1; k < n; ++k) {
    const auto& prev = cs[static_cast<std::size_t>(k - quarter)];
    cs[static_cast<std::size_t>(k)] = {-prev.second, prev.first};  // rotated by 90 degrees
  }
  return cs;
}

void append_cylinder(const PrimitivePart& part, int segments, TriangleMesh& mesh) {
  const double r = 0.5 * part.size_m.x();
  const double hh = 0.5 * part.size_m.z();
  const Eigen::Vector3d& c = part.centre_m;
  const auto ring = unit_circle(segments);
  const auto n = static_cast<std::uint32_t>(segments);

  // Side: bottom ring then top ring, radial normals.
  const auto side = static_cast<std::uint32_t>(mesh.vertices.size());
  for (double z : {-hh, +hh}) {
    for (const auto& [cs, sn] : ring) {
      mesh.vertices.push_back(Eigen::Vector3d(c.x() + r * cs, c.y() + r * sn, c.z() + z).cast<float>());
      mesh.normals.emplace_back(static_cast<float>(cs), static_cast<float>(sn), 0.0f);
    }
  }
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::uint32_t k1 = (k + 1) % n;
    mesh.faces.push_back({side + k, side + k1, side + n + k1});
    mesh.faces.push_back({side + k, side + n + k1, side + n + k});
  }
  // Caps: a centre vertex and a ring each, flat normals.
  for (int sign : {-1, +1}) {
    const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
    const Eigen::Vector3f normal(0.0f, 0.0f, static_cast<float>(sign));
    mesh.vertices.push_back(Eigen::Vector3d(c.x(), c.y(), c.z() + sign * hh).cast<float>());
    mesh.normals.push_back(normal);
    for (const auto& [cs, sn] : ring) {
      mesh.vertices.push_back(Eigen::Vector3d(c.x() + r * cs, c.y() + r * sn, c.z() + sign * hh).cast<float>());
      mesh.normals.push_back(normal);
    }
    for (std::uint32_t k = 0; k < n; ++k) {
      const std::uint32_t a = base + 1 + k;
      const std::uint32_t b = base + 1 + (k + 1) % n;
      if (sign > 0) {
        mesh.faces.push_back({base, a, b});
      } else {
        mesh.faces.push_back({base, b, a});
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Symmetries

// The 24 rotations of the cube group: signed permutation matrices of determinant +1, the identity
// first, then 180 degrees about x (so that it is the one found first where it applies).
std::vector<Eigen::Matrix3d> cube_group() {
  std::vector<Eigen::Matrix3d> group;
  group.push_back(Eigen::Matrix3d::Identity());
  group.push_back(Eigen::Vector3d(1, -1, -1).asDiagonal());
  std::array<int, 3> perm = {0, 1, 2};
  do {
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
      for (int row = 0; row < 3; ++row) R(row, perm[static_cast<std::size_t>(row)]) = (signs >> row) & 1 ? -1.0 : 1.0;
      if (R.determinant() < 0.0) continue;
      const bool seen = std::any_of(group.begin(), group.end(), [&R](const Eigen::Matrix3d& G) { return G == R; });
      if (!seen) group.push_back(R);
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return group;
}

bool same_part(const PrimitivePart& a, const PrimitivePart& b) {
  return a.type == b.type && (a.centre_m - b.centre_m).cwiseAbs().maxCoeff() <= kMatchTolerance_m &&
         (a.size_m - b.size_m).cwiseAbs().maxCoeff() <= kMatchTolerance_m;
}

bool maps_onto_itself(const PrimitiveShape& shape, const Eigen::Matrix3d& R) {
  for (const PrimitivePart& p : shape.parts) {
    // A cylinder's axis must stay vertical: its size (2r, 2r, h) would also match after z -> x when
    // h = 2r, but the solid would not.
    if (p.type == PrimitivePart::Type::cylinder && std::abs(R(2, 2)) != 1.0) return false;
    PrimitivePart image = p;
    image.centre_m = R * p.centre_m;
    image.size_m = R.cwiseAbs() * p.size_m;
    const bool found = std::any_of(shape.parts.begin(), shape.parts.end(),
                                   [&image](const PrimitivePart& q) { return same_part(image, q); });
    if (!found) return false;
  }
  return true;
}

Eigen::Isometry3d rotation_only(const Eigen::Matrix3d& R) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  return T;
}

}  // namespace

const char* primitive_name(PrimitiveKind kind) {
  switch (kind) {
    case PrimitiveKind::cube: return "cube";
    case PrimitiveKind::cuboid: return "cuboid";
    case PrimitiveKind::cylinder: return "cylinder";
    case PrimitiveKind::i_beam: return "i_beam";
    case PrimitiveKind::two_cuboids: return "two_cuboids";
    case PrimitiveKind::two_cylinders: return "two_cylinders";
    case PrimitiveKind::cuboid_cylinder: return "cuboid_cylinder";
  }
  return "unknown";
}

std::string PrimitiveShape::describe() const {
  auto box = [](const PrimitivePart& p) {
    char text[96];
    std::snprintf(text, sizeof text, "%.1f x %.1f x %.1f", p.size_m.x() * 1e3, p.size_m.y() * 1e3, p.size_m.z() * 1e3);
    return std::string(text);
  };
  auto cylinder = [](const PrimitivePart& p) {
    char text[96];
    std::snprintf(text, sizeof text, "r %.1f h %.1f", p.size_m.x() * 0.5e3, p.size_m.z() * 1e3);
    return std::string(text);
  };
  std::string text = primitive_name(kind);
  text += " ";
  if (kind == PrimitiveKind::i_beam && parts.size() == 3) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "length %.1f width %.1f height %.1f web %.1f flange %.1f", parts[0].size_m.x() * 1e3,
                  parts[0].size_m.y() * 1e3, bbox_size_m().z() * 1e3, parts[2].size_m.y() * 1e3,
                  parts[0].size_m.z() * 1e3);
    text += buf;
  } else if (parts.size() == 2) {  // combinations: parts[0] is the top one
    text += (parts[0].type == PrimitivePart::Type::box ? box(parts[0]) : cylinder(parts[0])) + " on " +
            (parts[1].type == PrimitivePart::Type::box ? box(parts[1]) : cylinder(parts[1]));
  } else if (!parts.empty()) {
    text += parts[0].type == PrimitivePart::Type::box ? box(parts[0]) : cylinder(parts[0]);
  }
  return text + " mm";
}

Eigen::Vector3d PrimitiveShape::bbox_size_m() const {
  if (parts.empty()) return Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-INFINITY);
  for (const PrimitivePart& p : parts) {
    lo = lo.cwiseMin(p.centre_m - 0.5 * p.size_m);
    hi = hi.cwiseMax(p.centre_m + 0.5 * p.size_m);
  }
  return hi - lo;
}

double PrimitiveShape::volume_m3() const {
  double v = 0.0;
  for (const PrimitivePart& p : parts) {
    v += p.type == PrimitivePart::Type::box ? p.size_m.prod() : kPi * 0.25 * p.size_m.x() * p.size_m.x() * p.size_m.z();
  }
  return v;
}

PrimitiveShape make_cube(double side_m) {
  require_size(side_m, "cube side");
  return {PrimitiveKind::cube, {box_part(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(side_m))}};
}

PrimitiveShape make_cuboid(double length_m, double width_m, double height_m) {
  require_size(length_m, "cuboid length");
  require_size(width_m, "cuboid width");
  require_size(height_m, "cuboid height");
  return {PrimitiveKind::cuboid, {box_part(Eigen::Vector3d::Zero(), Eigen::Vector3d(length_m, width_m, height_m))}};
}

PrimitiveShape make_cylinder(double radius_m, double height_m) {
  require_size(radius_m, "cylinder radius");
  require_size(height_m, "cylinder height");
  return {PrimitiveKind::cylinder, {cylinder_part(Eigen::Vector3d::Zero(), radius_m, height_m)}};
}

PrimitiveShape make_i_beam(double length_m, double width_m, double height_m, double web_m, double flange_m) {
  require_size(length_m, "i_beam length");
  require_size(width_m, "i_beam width");
  require_size(height_m, "i_beam height");
  require_size(web_m, "i_beam web");
  require_size(flange_m, "i_beam flange");
  if (!(web_m < width_m)) throw InvalidArgument("primitive: i_beam web must be thinner than the width");
  if (!(2.0 * flange_m < height_m)) throw InvalidArgument("primitive: i_beam flange must be thinner than half the height");
  const double z = 0.5 * height_m - 0.5 * flange_m;
  return {PrimitiveKind::i_beam,
          {box_part(Eigen::Vector3d(0, 0, z), Eigen::Vector3d(length_m, width_m, flange_m)),
           box_part(Eigen::Vector3d(0, 0, -z), Eigen::Vector3d(length_m, width_m, flange_m)),
           box_part(Eigen::Vector3d::Zero(), Eigen::Vector3d(length_m, web_m, height_m - 2.0 * flange_m))}};
}

PrimitiveShape make_two_cuboids(const Eigen::Vector3d& top_lwh_m, const Eigen::Vector3d& bottom_lwh_m) {
  require_sizes(top_lwh_m, "two_cuboids top cuboid");
  require_sizes(bottom_lwh_m, "two_cuboids bottom cuboid");
  const auto [zb, zt] = stacked_centres(bottom_lwh_m.z(), top_lwh_m.z());
  return {PrimitiveKind::two_cuboids,
          {box_part(Eigen::Vector3d(0, 0, zt), top_lwh_m), box_part(Eigen::Vector3d(0, 0, zb), bottom_lwh_m)}};
}

PrimitiveShape make_two_cylinders(double top_radius_m, double top_height_m, double bottom_radius_m,
                                  double bottom_height_m) {
  require_size(top_radius_m, "two_cylinders top radius");
  require_size(top_height_m, "two_cylinders top height");
  require_size(bottom_radius_m, "two_cylinders bottom radius");
  require_size(bottom_height_m, "two_cylinders bottom height");
  const auto [zb, zt] = stacked_centres(bottom_height_m, top_height_m);
  return {PrimitiveKind::two_cylinders,
          {cylinder_part(Eigen::Vector3d(0, 0, zt), top_radius_m, top_height_m),
           cylinder_part(Eigen::Vector3d(0, 0, zb), bottom_radius_m, bottom_height_m)}};
}

PrimitiveShape make_cuboid_cylinder(double cylinder_radius_m, double cylinder_height_m,
                                    const Eigen::Vector3d& cuboid_lwh_m) {
  require_size(cylinder_radius_m, "cuboid_cylinder cylinder radius");
  require_size(cylinder_height_m, "cuboid_cylinder cylinder height");
  require_sizes(cuboid_lwh_m, "cuboid_cylinder cuboid");
  const auto [zb, zt] = stacked_centres(cuboid_lwh_m.z(), cylinder_height_m);
  return {PrimitiveKind::cuboid_cylinder,
          {cylinder_part(Eigen::Vector3d(0, 0, zt), cylinder_radius_m, cylinder_height_m),
           box_part(Eigen::Vector3d(0, 0, zb), cuboid_lwh_m)}};
}

std::vector<PrimitiveShape> combination_rows(PrimitiveKind kind) {
  const Eigen::Vector3d cm3(0.01, 0.01, 0.01);
  switch (kind) {
    case PrimitiveKind::two_cuboids:
      return {make_two_cuboids(Eigen::Vector3d(3, 8, 5).cwiseProduct(cm3), Eigen::Vector3d(8, 10, 8).cwiseProduct(cm3)),
              make_two_cuboids(Eigen::Vector3d(4, 6, 8).cwiseProduct(cm3), Eigen::Vector3d(7, 9, 9).cwiseProduct(cm3)),
              make_two_cuboids(Eigen::Vector3d(2, 7, 3).cwiseProduct(cm3), Eigen::Vector3d(10, 7, 9).cwiseProduct(cm3))};
    case PrimitiveKind::two_cylinders:
      return {make_two_cylinders(2 * 0.01, 7 * 0.01, 4 * 0.01, 8 * 0.01),
              make_two_cylinders(3 * 0.01, 6 * 0.01, 5 * 0.01, 10 * 0.01)};
    case PrimitiveKind::cuboid_cylinder:
      return {make_cuboid_cylinder(2 * 0.01, 7 * 0.01, Eigen::Vector3d(8, 10, 8).cwiseProduct(cm3)),
              make_cuboid_cylinder(3 * 0.01, 6 * 0.01, Eigen::Vector3d(7, 9, 9).cwiseProduct(cm3))};
    default: return {};
  }
}

PrimitiveShape sample_primitive(PrimitiveKind kind, std::uint64_t seed) {
  detail::Rng rng(detail::stream_seed(seed, detail::kPurposeModels, static_cast<std::uint64_t>(kind)));
  auto cm = [&rng](double lo, double hi) { return round_to_tenth_mm(rng.uniform(lo, hi) * 0.01); };
  switch (kind) {
    case PrimitiveKind::cube: return make_cube(cm(5, 10));
    case PrimitiveKind::cuboid: {
      const double l = cm(3, 5), w = cm(6, 10), h = cm(4, 8);
      return make_cuboid(l, w, h);
    }
    case PrimitiveKind::cylinder: {
      const double r = cm(2, 4), h = cm(4, 8);
      return make_cylinder(r, h);
    }
    case PrimitiveKind::i_beam: {
      const double width = cm(8, 10), height = cm(8, 10), web = cm(1, 3), flange = cm(1, 3), length = cm(8, 10);
      return make_i_beam(length, width, height, web, flange);
    }
    case PrimitiveKind::two_cuboids:
    case PrimitiveKind::two_cylinders:
    case PrimitiveKind::cuboid_cylinder: {
      const std::vector<PrimitiveShape> rows = combination_rows(kind);
      return rows[rng.below(rows.size())];
    }
  }
  throw InvalidArgument("sample_primitive: unknown kind");
}

void PrimitiveMeshParams::validate() const {
  require_param(cylinder_segments >= 8 && cylinder_segments % 4 == 0, "PrimitiveMeshParams.cylinder_segments",
                "a multiple of 4 and >= 8", cylinder_segments);
}

TriangleMesh primitive_mesh(const PrimitiveShape& shape, const PrimitiveMeshParams& params) {
  params.validate();
  if (shape.parts.empty()) throw InvalidArgument("primitive_mesh: shape has no parts");
  TriangleMesh mesh;
  for (const PrimitivePart& part : shape.parts) {
    if (part.type == PrimitivePart::Type::box) {
      append_box(part, mesh);
    } else {
      append_cylinder(part, params.cylinder_segments, mesh);
    }
  }
  if (params.color) mesh.colors.assign(mesh.vertices.size(), *params.color);
  return mesh;
}

model::Symmetries primitive_symmetries(const PrimitiveShape& shape) {
  model::Symmetries result;
  const bool all_axial_cylinders = !shape.parts.empty() && std::all_of(shape.parts.begin(), shape.parts.end(), [](const PrimitivePart& p) {
    return p.type == PrimitivePart::Type::cylinder && std::abs(p.centre_m.x()) <= kMatchTolerance_m &&
           std::abs(p.centre_m.y()) <= kMatchTolerance_m;
  });
  const std::vector<Eigen::Matrix3d> group = cube_group();
  if (all_axial_cylinders) {
    result.continuous.push_back({Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero()});
    // The continuous rotations about z are covered; an upside-down flip is the only other kind, and
    // one of them (180 degrees about x, group[1]) generates the rest together with the rotations.
    if (maps_onto_itself(shape, group[1])) result.discrete.push_back(rotation_only(group[1]));
    return result;
  }
  for (std::size_t i = 1; i < group.size(); ++i) {
    if (maps_onto_itself(shape, group[i])) result.discrete.push_back(rotation_only(group[i]));
  }
  return result;
}

EulerRange table_c2_rotation_range(PrimitiveKind kind) {
  switch (kind) {
    case PrimitiveKind::cube: return {-45 * kDeg, 45 * kDeg, -45 * kDeg, 45 * kDeg, -45 * kDeg, 45 * kDeg};
    case PrimitiveKind::cylinder: return {0.0, 0.0, -45 * kDeg, 45 * kDeg, -45 * kDeg, 45 * kDeg};
    case PrimitiveKind::cuboid:
    case PrimitiveKind::i_beam:
    case PrimitiveKind::two_cuboids:
    case PrimitiveKind::two_cylinders:
    case PrimitiveKind::cuboid_cylinder: return {-90 * kDeg, 90 * kDeg, -45 * kDeg, 45 * kDeg, -45 * kDeg, 45 * kDeg};
  }
  throw InvalidArgument("table_c2_rotation_range: unknown kind");
}

}  // namespace pose6d::synth
