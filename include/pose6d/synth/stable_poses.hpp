#pragma once
// How a rigid object can rest on a table: the stable faces of its convex hull.
//
// An object dropped on a plane comes to rest on a facet of its convex hull, and it stays there when
// the vertical through its centre of mass meets that facet inside (Goldberg, Mirtich, Zhuang, Craig,
// Carlisle & Canny, "Part pose statistics: estimators and experiments", IEEE T-RA 15(5), 1999). We
// keep the facets where it meets the facet at least `min_stability_angle_rad` inside, i.e. the object
// must be tilted by that angle about the nearest facet edge before it topples, and weight each by the
// solid angle the facet subtends at the centre of mass (the quasi-static estimate of that paper,
// simplified: the share of unstable facets, which roll onto a neighbour, is dropped and the rest
// renormalised). Facets are hull triangles grouped by normal (facet_merge_angle_rad), so that the
// flat side of a scanned model, tessellated into many slightly tilted triangles, is one facet.
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "pose6d/core/mesh.hpp"

namespace pose6d::synth {

struct ConvexHull {
  std::vector<Eigen::Vector3d> vertices;   // the hull's corner points (a subset of the input)
  std::vector<std::array<int, 3>> faces;   // triangles into `vertices`, counter-clockwise from outside
};

// Quickhull (Barber, Dobkin & Huhdanpaa, ACM TOMS 22(4), 1996). Points within `tolerance_m` of a face
// plane count as on it (coplanar points are not corners). Throws InvalidArgument when the points
// span no volume (fewer than 4, all on a plane or a line, or not finite).
ConvexHull convex_hull(const std::vector<Eigen::Vector3d>& points, double tolerance_m = 1e-9);

// Signed volume enclosed by the triangles (divergence theorem; positive for counter-clockwise faces
// seen from outside), cubic metres. Exact for a closed mesh.
double mesh_volume_m3(const TriangleMesh& mesh);

// The centre of mass of the solid, uniform density: the volume centroid. For a mesh that encloses
// less than a fifth of its hull's volume (open or inside-out scans) the area-weighted centroid of its
// surface is used instead. Throws InvalidArgument for a mesh without faces.
Eigen::Vector3d mesh_centre_of_mass(const TriangleMesh& mesh);

struct StablePoseParams {
  double min_stability_angle_rad = 0.035;  // 2 degrees: facets a nudge would topple are not stable
                                           // (a 64-sided cylinder rests on a side facet by 2.8 degrees)
  // Hull triangles whose normals differ by less than this form one facet (a scanned flat bottom is
  // many triangles of nearly one normal). 1 degree: below the 5.6 degrees between the side facets of
  // a 64-sided cylinder, above the waviness of the LM-O and YCB scans' flat faces.
  double facet_merge_angle_rad = 0.0175;
  // A facet touches the table with the corners of its triangles and with any other hull corner
  // within this of its supporting plane; the centre of mass must lie over the polygon they span.
  double contact_tolerance_m = 1e-6;

  // Throws InvalidArgument naming the field: min_stability_angle_rad finite and >= 0,
  // facet_merge_angle_rad in [0, 1.5), contact_tolerance_m finite and > 0.
  void validate() const;
};

struct StablePose {
  // Rotates the model so that the facet faces straight down (the facet's outward normal to -z):
  // the model at R_rest rests on a horizontal plane below it, z up.
  Eigen::Matrix3d R_rest = Eigen::Matrix3d::Identity();
  Eigen::Vector3d facet_normal = -Eigen::Vector3d::UnitZ();  // outward, model frame
  double probability = 0.0;            // share of drops that end on this facet (sums to 1)
  double stability_angle_rad = 0.0;    // tilt needed to topple it
};

// The stable resting poses, most probable first. Empty only when no facet is stable (impossible for
// a closed solid; possible for an open scan whose surface centroid lies outside its hull).
// Throws InvalidArgument for a mesh whose vertices span no volume or for bad parameters.
std::vector<StablePose> stable_poses(const TriangleMesh& mesh, const StablePoseParams& params = {});

}  // namespace pose6d::synth
