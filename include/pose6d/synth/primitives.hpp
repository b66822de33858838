#pragma once
// The seven workpieces of [PointNetGrasp] (section 3.6, Appendix C): cube, cuboid, cylinder, I-beam, two
// cuboids, two cylinders, cuboid + cylinder, as analytic shapes, as triangle meshes in the BOP model
// convention, with their symmetries and Table C.1's sizes and Table C.2's rotation ranges.
//
// The model frame (what [PointNetGrasp] leaves open, decided here):
// - The origin is the grasp point, which [PointNetGrasp] puts at [0 0 0] with Euler angles [0 0 0] for every
//   workpiece without saying where on the part it is. We take the centre of the shape's axis-aligned
//   bounding box: for the cube, cuboid, cylinder and I-beam it is also the centre of mass and of
//   symmetry; for the combinations it lies on their vertical symmetry axis, halfway up, which is
//   where a parallel gripper closing across the part would hold it. BOP's own models are centred on
//   their bounding box too, and the symmetry axes then pass through the origin (offset 0).
// - z is "up" in the part's natural upright pose, x its length, y its width:
//   cube, cuboid: edges along x (length), y (width), z (height);
//   cylinder: axis along z;
//   I-beam: extruded along x (its length), flanges horizontal (the beam's width along y, its
//     height along z), the web vertical in the x-z plane;
//   two cuboids: Table C.1's "cuboid 2" (the larger) at the bottom, "cuboid 1" standing centred on
//     its top face, edges parallel (every row of Table C.1 has cuboid 1's footprint inside cuboid 2's);
//   two cylinders: "cylinder 2" (the larger) at the bottom, "cylinder 1" coaxial on top (a stepped shaft);
//   cuboid + cylinder: the cuboid at the bottom, the cylinder standing centred on its top face.
//   A combination is the union of its parts; the meshes keep each part closed (the hidden faces where
//   parts touch stay in), which changes neither the rendered images nor the volume.
// - Units: metres here; the BOP writer stores models in millimetres.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pose6d/core/mesh.hpp"
#include "pose6d/model/symmetry.hpp"

namespace pose6d::synth {

enum class PrimitiveKind { cube, cuboid, cylinder, i_beam, two_cuboids, two_cylinders, cuboid_cylinder };
inline constexpr std::array<PrimitiveKind, 7> kPrimitiveKinds = {
    PrimitiveKind::cube,        PrimitiveKind::cuboid,        PrimitiveKind::cylinder,       PrimitiveKind::i_beam,
    PrimitiveKind::two_cuboids, PrimitiveKind::two_cylinders, PrimitiveKind::cuboid_cylinder};

// "cube", "cuboid", "cylinder", "i_beam", "two_cuboids", "two_cylinders", "cuboid_cylinder".
const char* primitive_name(PrimitiveKind kind);

// One solid part of a shape, axis-aligned in the model frame: a box with edges along x, y, z, or a
// cylinder with its axis along z.
struct PrimitivePart {
  enum class Type { box, cylinder } type = Type::box;
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  // box: extents along x, y, z; cylinder: 2r, 2r, height
};

struct PrimitiveShape {
  PrimitiveKind kind = PrimitiveKind::cube;
  std::vector<PrimitivePart> parts;  // model frame, origin at the bounding-box centre (the grasp point)

  // e.g. "cuboid 41.2 x 77.0 x 55.3 mm", "two_cylinders r 20.0 h 70.0 on r 40.0 h 80.0 mm"
  std::string describe() const;
  Eigen::Vector3d bbox_size_m() const;  // extents of the axis-aligned bounding box
  double volume_m3() const;             // exact (true cylinders), parts do not overlap
};

// The constructors take the sizes of Table C.1 in metres (its order: length, width, height for a
// cuboid; radius, height for a cylinder) and throw InvalidArgument naming the parameter for a size
// that is not finite and > 0, an I-beam web not thinner than its width or flanges not thinner than
// half its height.
PrimitiveShape make_cube(double side_m);
PrimitiveShape make_cuboid(double length_m, double width_m, double height_m);
PrimitiveShape make_cylinder(double radius_m, double height_m);
PrimitiveShape make_i_beam(double length_m, double width_m, double height_m, double web_m, double flange_m);
PrimitiveShape make_two_cuboids(const Eigen::Vector3d& top_lwh_m, const Eigen::Vector3d& bottom_lwh_m);
PrimitiveShape make_two_cylinders(double top_radius_m, double top_height_m, double bottom_radius_m,
                                  double bottom_height_m);
PrimitiveShape make_cuboid_cylinder(double cylinder_radius_m, double cylinder_height_m,
                                    const Eigen::Vector3d& cuboid_lwh_m);

// Table C.1 of [PointNetGrasp] (cm there), sampled with the given seed:
// - cube: side uniform in [5, 10] cm; cuboid: length [3, 5], width [6, 10], height [4, 8] cm;
//   cylinder: radius [2, 4], height [4, 8] cm;
// - I-beam: width [8, 10], height [8, 10], web [1, 3], flange [1, 3] cm; Table C.1 gives no length,
//   we draw it from [8, 10] cm like the width, so the beam stays within the other parts' size;
// - combinations: one of Table C.1's rows, equally likely: two cuboids (3,8,5)+(8,10,8),
//   (4,6,8)+(7,9,9), (2,7,3)+(10,7,9); two cylinders (2,7)+(4,8), (3,6)+(5,10); cuboid + cylinder
//   cylinder (2,7) + cuboid (8,10,8), cylinder (3,6) + cuboid (7,9,9).
// Continuous sizes are rounded to 0.1 mm so that the model files read well.
PrimitiveShape sample_primitive(PrimitiveKind kind, std::uint64_t seed);

// Table C.1's rows of a combination (two cuboids: 3, two cylinders: 2, cuboid + cylinder: 2), in
// the table's order, as sample_primitive draws them; empty for a single part (its sizes are ranges).
std::vector<PrimitiveShape> combination_rows(PrimitiveKind kind);

struct PrimitiveMeshParams {
  int cylinder_segments = 64;  // sides of the polygon approximating a circle (>= 8, a multiple of 4
                               // so that the mesh keeps the 90-degree symmetries of its shape);
                               // 64 puts the polygon within r (1 - cos(pi/64)) = 0.12 % r of the circle
  std::optional<std::array<std::uint8_t, 3>> color;  // per-vertex colour; unset = none

  // Throws InvalidArgument unless cylinder_segments is a multiple of 4 and >= 8.
  void validate() const;
};

// A closed triangle mesh (counter-clockwise seen from outside), flat normals on the box faces and
// the cylinder caps, smooth radial normals on the cylinder sides. Box faces have their own four
// vertices each (so each face keeps its normal). Throws InvalidArgument for a bad segment count.
TriangleMesh primitive_mesh(const PrimitiveShape& shape, const PrimitiveMeshParams& params = {});

// The shape's symmetries, as BOP declares them in models_info.json (model-frame transforms, the
// identity not listed; bop_toolkit_lib/misc.py get_symmetry_transformations combines them):
// - a shape made only of cylinders on the z axis has the continuous symmetry about z (offset 0),
//   plus, when flipping it upside down maps it onto itself (a single cylinder), one discrete
//   symmetry: 180 degrees about x;
// - any other shape: every rotation of the cube group (the 24 rotations mapping the axes onto
//   the axes) except the identity that maps each part onto a part of the same type and size. A cube
//   has 23, a cuboid or an I-beam 3 (180 degrees about x, y and z), the combinations 1 (180 degrees
//   about z), more when sizes happen to coincide.
// These are all the symmetries of such shapes: a symmetry maps the bounding box onto itself, and
// every rotation that does so is in the cube group (or, with a continuous axis, in O(2) about it).
model::Symmetries primitive_symmetries(const PrimitiveShape& shape);

// Table C.2 of [PointNetGrasp]: the rotation ranges of the single-object dataset, Euler X-Y-Z
// (R = Rx(phi) Ry(theta) Rz(psi), [PointNetGrasp] eq. 2.5), radians.
//   cube            phi [-45, 45]  theta [-45, 45]  psi [-45, 45]  (degrees)
//   cuboid          phi [-90, 90]  theta [-45, 45]  psi [-45, 45]
//   cylinder        phi 0          theta [-45, 45]  psi [-45, 45]
//   I-beam, two cuboids, two cylinders: as the cuboid.
// Table C.2 has no row for the cuboid + cylinder; we give it the other combinations' ranges.
struct EulerRange {
  double phi_min = 0, phi_max = 0, theta_min = 0, theta_max = 0, psi_min = 0, psi_max = 0;
};
EulerRange table_c2_rotation_range(PrimitiveKind kind);

}  // namespace pose6d::synth
