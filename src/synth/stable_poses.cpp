#include "pose6d/synth/stable_poses.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "geometry2d.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"

namespace pose6d::synth {

namespace {

// ---------------------------------------------------------------------------------------------
// Quickhull

struct HullFace {
  std::array<int, 3> v{};   // point indices, counter-clockwise from outside
  std::array<int, 3> nb{};  // nb[k]: the face across edge v[k] -> v[(k + 1) % 3]
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit, outward
  double offset = 0.0;                               // plane: normal . x = offset
  std::vector<int> outside;                          // points above this face, assigned to it
  bool alive = true;
  int visit = -1;  // iteration of the last visibility search that marked it visible
};

class Quickhull {
 public:
  Quickhull(const std::vector<Eigen::Vector3d>& points, double tolerance) : p_(points), eps_(tolerance) {}

  ConvexHull run() {
    initial_simplex();
    int iteration = 0;
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      // New faces are appended, so this scan visits them too; a face's outside set only shrinks to
      // empty when it dies or its farthest point becomes a corner.
      while (faces_[f].alive && !faces_[f].outside.empty()) add_point(static_cast<int>(f), iteration++);
    }
    return collect();
  }

 private:
  double distance(const HullFace& f, int i) const { return f.normal.dot(p_[static_cast<std::size_t>(i)]) - f.offset; }

  int make_face(int a, int b, int c) {
    HullFace f;
    f.v = {a, b, c};
    const Eigen::Vector3d& pa = p_[static_cast<std::size_t>(a)];
    const Eigen::Vector3d n = (p_[static_cast<std::size_t>(b)] - pa).cross(p_[static_cast<std::size_t>(c)] - pa);
    f.normal = n.normalized();
    f.offset = f.normal.dot(pa);
    faces_.push_back(std::move(f));
    return static_cast<int>(faces_.size()) - 1;
  }

  void initial_simplex() {
    const int n = static_cast<int>(p_.size());
    if (n < 4) throw InvalidArgument("convex_hull: need at least 4 points, got " + std::to_string(n));
    for (const Eigen::Vector3d& q : p_) {
      if (!q.allFinite()) throw InvalidArgument("convex_hull: a point is not finite");
    }
    // The two farthest apart of the six axis extremes, the point farthest from their line, the point
    // farthest from the plane of the three.
    std::array<int, 6> extremes{};
    for (int axis = 0; axis < 3; ++axis) {
      for (int i = 0; i < n; ++i) {
        if (p_[static_cast<std::size_t>(i)][axis] < p_[static_cast<std::size_t>(extremes[2 * axis])][axis]) extremes[2 * axis] = i;
        if (p_[static_cast<std::size_t>(i)][axis] > p_[static_cast<std::size_t>(extremes[2 * axis + 1])][axis]) extremes[2 * axis + 1] = i;
      }
    }
    int a = extremes[0], b = extremes[1];
    double best = -1.0;
    for (int i : extremes) {
      for (int j : extremes) {
        const double d = (p_[static_cast<std::size_t>(i)] - p_[static_cast<std::size_t>(j)]).squaredNorm();
        if (d > best) best = d, a = i, b = j;
      }
    }
    const Eigen::Vector3d& pa = p_[static_cast<std::size_t>(a)];
    const Eigen::Vector3d ab = (p_[static_cast<std::size_t>(b)] - pa).normalized();
    int c = -1;
    best = eps_;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d d = p_[static_cast<std::size_t>(i)] - pa;
      const double off_line = (d - d.dot(ab) * ab).norm();
      if (off_line > best) best = off_line, c = i;
    }
    if (c < 0) throw InvalidArgument("convex_hull: the points lie on a line");
    const Eigen::Vector3d normal = ab.cross(p_[static_cast<std::size_t>(c)] - pa).normalized();
    int d = -1;
    best = eps_;
    double side = 0.0;
    for (int i = 0; i < n; ++i) {
      const double h = normal.dot(p_[static_cast<std::size_t>(i)] - pa);
      if (std::abs(h) > best) best = std::abs(h), d = i, side = h;
    }
    if (d < 0) throw InvalidArgument("convex_hull: the points lie on a plane");
    // Orient the four faces outward: with d above the plane (a, b, c) the base must face away from it.
    if (side > 0) std::swap(b, c);
    const int f0 = make_face(a, b, c);  // base
    const int f1 = make_face(a, d, b);
    const int f2 = make_face(b, d, c);
    const int f3 = make_face(c, d, a);
    // Neighbours across each edge: base edges a->b, b->c, c->a border f1, f2, f3.
    faces_[static_cast<std::size_t>(f0)].nb = {f1, f2, f3};
    faces_[static_cast<std::size_t>(f1)].nb = {f3, f2, f0};  // a->d | d->b | b->a
    faces_[static_cast<std::size_t>(f2)].nb = {f1, f3, f0};  // b->d | d->c | c->b
    faces_[static_cast<std::size_t>(f3)].nb = {f2, f1, f0};  // c->d | d->a | a->c
    std::vector<int> all(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
    assign(all, {f0, f1, f2, f3});
  }

  // Gives each point to the first of `targets` it lies above (points above none are inside).
  void assign(const std::vector<int>& points, const std::vector<int>& targets) {
    for (int i : points) {
      for (int f : targets) {
        HullFace& face = faces_[static_cast<std::size_t>(f)];
        if (face.v[0] == i || face.v[1] == i || face.v[2] == i) continue;
        if (distance(face, i) > eps_) {
          face.outside.push_back(i);
          break;
        }
      }
    }
  }

  void add_point(int seed_face, int iteration) {
    HullFace& seed = faces_[static_cast<std::size_t>(seed_face)];
    int apex = seed.outside.front();
    double farthest = distance(seed, apex);
    for (int i : seed.outside) {
      const double d = distance(seed, i);
      if (d > farthest) farthest = d, apex = i;
    }
    // The faces the apex sees, grown from the seed over neighbours (a connected region), and the
    // horizon: the edges between a visible face and a hidden one, as (visible face, edge index).
    std::vector<int> visible = {seed_face};
    faces_[static_cast<std::size_t>(seed_face)].visit = iteration;
    std::vector<std::pair<int, int>> horizon;
    for (std::size_t k = 0; k < visible.size(); ++k) {
      const int f = visible[k];
      for (int e = 0; e < 3; ++e) {
        const int g = faces_[static_cast<std::size_t>(f)].nb[static_cast<std::size_t>(e)];
        HullFace& other = faces_[static_cast<std::size_t>(g)];
        if (other.visit == iteration) continue;
        if (distance(other, apex) > eps_) {
          other.visit = iteration;
          visible.push_back(g);
        } else {
          horizon.emplace_back(f, e);
        }
      }
    }
    // An apex on the line of a horizon edge would make a face without a normal: such a point lies on
    // the hull within the rounding, so it is dropped instead of added.
    const Eigen::Vector3d& pa = p_[static_cast<std::size_t>(apex)];
    for (const auto& [f, e] : horizon) {
      const HullFace& old = faces_[static_cast<std::size_t>(f)];
      const Eigen::Vector3d& pu = p_[static_cast<std::size_t>(old.v[static_cast<std::size_t>(e)])];
      const Eigen::Vector3d& pv = p_[static_cast<std::size_t>(old.v[static_cast<std::size_t>((e + 1) % 3)])];
      if (!((pv - pu).cross(pa - pu).norm() > eps_ * (pv - pu).norm())) {
        std::vector<int>& out = faces_[static_cast<std::size_t>(seed_face)].outside;
        out.erase(std::find(out.begin(), out.end(), apex));
        return;
      }
    }
    // One new face per horizon edge u -> v (as the visible face had it): (u, v, apex). Its side edges
    // v -> apex and apex -> u meet the new faces on the horizon edges starting at v and ending at u.
    std::vector<int> created;
    std::vector<int> starting_at(p_.size(), -1);
    std::vector<int> ending_at(p_.size(), -1);
    for (const auto& [f, e] : horizon) {
      const HullFace& old = faces_[static_cast<std::size_t>(f)];
      const int u = old.v[static_cast<std::size_t>(e)];
      const int v = old.v[static_cast<std::size_t>((e + 1) % 3)];
      const int hidden = old.nb[static_cast<std::size_t>(e)];
      const int nf = make_face(u, v, apex);
      faces_[static_cast<std::size_t>(nf)].nb[0] = hidden;
      HullFace& h = faces_[static_cast<std::size_t>(hidden)];
      for (int k = 0; k < 3; ++k) {
        if (h.nb[static_cast<std::size_t>(k)] == f && h.v[static_cast<std::size_t>(k)] == v) h.nb[static_cast<std::size_t>(k)] = nf;
      }
      starting_at[static_cast<std::size_t>(u)] = nf;
      ending_at[static_cast<std::size_t>(v)] = nf;
      created.push_back(nf);
    }
    for (int nf : created) {
      HullFace& face = faces_[static_cast<std::size_t>(nf)];
      face.nb[1] = starting_at[static_cast<std::size_t>(face.v[1])];
      face.nb[2] = ending_at[static_cast<std::size_t>(face.v[0])];
    }
    std::vector<int> orphans;
    for (int f : visible) {
      HullFace& face = faces_[static_cast<std::size_t>(f)];
      face.alive = false;
      for (int i : face.outside) {
        if (i != apex) orphans.push_back(i);
      }
      face.outside.clear();
      face.outside.shrink_to_fit();
    }
    assign(orphans, created);
  }

  ConvexHull collect() const {
    ConvexHull hull;
    std::vector<int> index(p_.size(), -1);
    for (const HullFace& f : faces_) {
      if (!f.alive) continue;
      std::array<int, 3> tri{};
      for (int k = 0; k < 3; ++k) {
        const int i = f.v[static_cast<std::size_t>(k)];
        if (index[static_cast<std::size_t>(i)] < 0) {
          index[static_cast<std::size_t>(i)] = static_cast<int>(hull.vertices.size());
          hull.vertices.push_back(p_[static_cast<std::size_t>(i)]);
        }
        tri[static_cast<std::size_t>(k)] = index[static_cast<std::size_t>(i)];
      }
      hull.faces.push_back(tri);
    }
    return hull;
  }

  const std::vector<Eigen::Vector3d>& p_;
  double eps_;
  std::vector<HullFace> faces_;
};

// ---------------------------------------------------------------------------------------------
// 2D helpers for the stability test

using detail::cross2;
using detail::hull_2d;

// Signed distance from q to the boundary of a counter-clockwise convex polygon, positive inside.
double inside_margin(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& q) {
  if (poly.size() < 3) return -INFINITY;
  double margin = INFINITY;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
    const double len = (b - a).norm();
    if (len == 0.0) continue;
    margin = std::min(margin, cross2(a, b, q) / len);
  }
  return margin;
}

// Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom & Strackee, IEEE T-BME 30(2), 1983).
double solid_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double numerator = std::abs(a.dot(b.cross(c)));
  const double denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  return 2.0 * std::atan2(numerator, denominator);
}

std::vector<Eigen::Vector3d> vertices_of(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(mesh.vertices.size());
  for (const Eigen::Vector3f& v : mesh.vertices) points.push_back(v.cast<double>());
  return points;
}

double hull_tolerance(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  for (const Eigen::Vector3d& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  // Float vertices carry a relative rounding of 6e-8; planes through them are that uncertain.
  return 1e-7 * (hi - lo).norm() + 1e-12;
}

double hull_volume(const ConvexHull& hull) {
  double v = 0.0;
  for (const auto& f : hull.faces) {
    v += hull.vertices[static_cast<std::size_t>(f[0])].dot(
             hull.vertices[static_cast<std::size_t>(f[1])].cross(hull.vertices[static_cast<std::size_t>(f[2])])) /
         6.0;
  }
  return v;
}

}  // namespace

ConvexHull convex_hull(const std::vector<Eigen::Vector3d>& points, double tolerance_m) {
  if (!std::isfinite(tolerance_m) || tolerance_m < 0.0) {
    throw InvalidArgument("convex_hull: tolerance_m must be finite and >= 0");
  }
  return Quickhull(points, tolerance_m).run();
}

double mesh_volume_m3(const TriangleMesh& mesh) {
  double v = 0.0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[f[2]].cast<double>();
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

Eigen::Vector3d mesh_centre_of_mass(const TriangleMesh& mesh) {
  if (mesh.faces.empty()) throw InvalidArgument("mesh_centre_of_mass: mesh has no faces");
  double volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  double area = 0.0;
  Eigen::Vector3d surface = Eigen::Vector3d::Zero();
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[f[2]].cast<double>();
    const double v = a.dot(b.cross(c)) / 6.0;  // tetrahedron (0, a, b, c)
    volume += v;
    moment += v * (a + b + c) / 4.0;
    const double s = 0.5 * (b - a).cross(c - a).norm();
    area += s;
    surface += s * (a + b + c) / 3.0;
  }
  double hull_v = 0.0;
  try {
    const std::vector<Eigen::Vector3d> points = vertices_of(mesh);
    hull_v = hull_volume(convex_hull(points, hull_tolerance(points)));
  } catch (const InvalidArgument&) {
    hull_v = 0.0;  // flat: no volume either way
  }
  if (hull_v > 0.0 && std::abs(volume) >= 0.2 * hull_v) return moment / volume;
  if (!(area > 0.0)) throw InvalidArgument("mesh_centre_of_mass: mesh has zero area");
  return surface / area;
}

void StablePoseParams::validate() const {
  require_param(std::isfinite(min_stability_angle_rad) && min_stability_angle_rad >= 0.0,
                "StablePoseParams.min_stability_angle_rad", "finite and >= 0", min_stability_angle_rad);
  require_param(facet_merge_angle_rad >= 0.0 && facet_merge_angle_rad < 1.5, "StablePoseParams.facet_merge_angle_rad",
                "in [0, 1.5)", facet_merge_angle_rad);
  require_param(std::isfinite(contact_tolerance_m) && contact_tolerance_m > 0.0, "StablePoseParams.contact_tolerance_m",
                "finite and > 0", contact_tolerance_m);
}

std::vector<StablePose> stable_poses(const TriangleMesh& mesh, const StablePoseParams& params) {
  params.validate();
  const std::vector<Eigen::Vector3d> points = vertices_of(mesh);
  const ConvexHull hull = convex_hull(points, hull_tolerance(points));
  const Eigen::Vector3d com = mesh_centre_of_mass(mesh);

  // Group the hull's triangles into facets. Exactly planar faces (a box side, a cylinder cap) are
  // many triangles of one normal; a scanned flat bottom is many triangles of nearly one normal, none
  // of which alone could hold the object. Greedily, largest triangle first: a facet takes every
  // triangle left whose normal is within facet_merge_angle_rad of the seed's, its normal is their
  // area-weighted mean and its weight their summed solid angle.
  struct Triangle {
    Eigen::Vector3d normal;
    double area = 0.0;
    double solid_angle = 0.0;
    std::array<int, 3> corners{};
  };
  std::vector<Triangle> triangles;
  for (const auto& t : hull.faces) {
    const Eigen::Vector3d& a = hull.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = hull.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = hull.vertices[static_cast<std::size_t>(t[2])];
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double area = 0.5 * cross.norm();
    if (!(area > 0.0)) continue;
    triangles.push_back({cross.normalized(), area, solid_angle(a - com, b - com, c - com), t});
  }
  std::stable_sort(triangles.begin(), triangles.end(), [](const Triangle& x, const Triangle& y) { return x.area > y.area; });
  struct Facet {
    Eigen::Vector3d normal;
    double solid_angle = 0.0;
    std::vector<int> corners;  // hull vertices of its triangles: where it touches the table
  };
  std::vector<Facet> facets;
  std::vector<bool> taken(triangles.size(), false);
  const double cos_merge = std::cos(params.facet_merge_angle_rad);
  for (std::size_t seed = 0; seed < triangles.size(); ++seed) {
    if (taken[seed]) continue;
    Facet facet;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t j = seed; j < triangles.size(); ++j) {
      // A tolerance: triangles of one exact plane always join, whatever the merge angle.
      if (taken[j] || triangles[j].normal.dot(triangles[seed].normal) < std::min(cos_merge, 1.0 - 1e-12)) continue;
      taken[j] = true;
      sum += triangles[j].area * triangles[j].normal;
      facet.solid_angle += triangles[j].solid_angle;
      facet.corners.insert(facet.corners.end(), triangles[j].corners.begin(), triangles[j].corners.end());
    }
    facet.normal = sum.normalized();
    facets.push_back(std::move(facet));
  }
  const double tol = params.contact_tolerance_m;

  // Each facet: its supporting plane, the hull corners on it, the centre of mass projected onto it.
  struct Candidate {
    StablePose pose;
    double solid_angle;
  };
  std::vector<Candidate> candidates;
  for (const Facet& f : facets) {
    double support = -INFINITY;
    for (const Eigen::Vector3d& v : hull.vertices) support = std::max(support, f.normal.dot(v));
    const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(f.normal, -Eigen::Vector3d::UnitZ());
    const Eigen::Matrix3d R = q.toRotationMatrix();
    // The facet's own corners, and any other hull corner as close to the table.
    std::vector<Eigen::Vector2d> contact;
    for (int i : f.corners) contact.push_back((R * hull.vertices[static_cast<std::size_t>(i)]).head<2>());
    for (const Eigen::Vector3d& v : hull.vertices) {
      if (f.normal.dot(v) >= support - tol) contact.push_back((R * v).head<2>());
    }
    const std::vector<Eigen::Vector2d> polygon = hull_2d(contact);
    const double margin = inside_margin(polygon, (R * com).head<2>());
    const double height = support - f.normal.dot(com);  // centre of mass above the facet
    if (!(height > 0.0)) continue;
    Candidate c;
    c.pose.R_rest = R;
    c.pose.facet_normal = f.normal;
    c.pose.stability_angle_rad = std::atan2(margin, height);
    c.solid_angle = f.solid_angle;
    candidates.push_back(c);
  }
  auto select = [&candidates](double min_angle, bool strict) {
    std::vector<Candidate> kept;
    for (const Candidate& c : candidates) {
      if (strict ? c.pose.stability_angle_rad > min_angle : c.pose.stability_angle_rad >= min_angle) kept.push_back(c);
    }
    return kept;
  };
  std::vector<Candidate> kept = select(params.min_stability_angle_rad, false);
  // A finely tessellated round object (a sphere of 100k triangles) has no facet that deep: keep
  // those it rests on at all.
  if (kept.empty()) kept = select(0.0, true);
  double total = 0.0;
  for (const Candidate& c : kept) total += c.solid_angle;
  std::vector<StablePose> poses;
  for (Candidate& c : kept) {
    c.pose.probability = total > 0.0 ? c.solid_angle / total : 1.0 / static_cast<double>(kept.size());
    poses.push_back(c.pose);
  }
  std::stable_sort(poses.begin(), poses.end(),
                   [](const StablePose& a, const StablePose& b) { return a.probability > b.probability; });
  return poses;
}

}  // namespace pose6d::synth
