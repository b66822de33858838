#include "pose6d/core/mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>
#include <vector>
#include <tuple>
#include <utility>

namespace pose6d {

namespace {

// Union-find over face indices: the connected parts of the mesh.
struct Parts {
  std::vector<std::uint32_t> parent;
  explicit Parts(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t root(std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];  // path halving
    return i;
  }
  void join(std::uint32_t a, std::uint32_t b) { parent[root(a)] = root(b); }
};

// Each vertex's index among the distinct positions: corners at exactly the same place are one
// corner (meshes keep copies of a corner for per-face normals or colours).
std::vector<std::uint32_t> welded_indices(const std::vector<Eigen::Vector3f>& vertices) {
  std::vector<std::uint32_t> order(vertices.size());
  std::iota(order.begin(), order.end(), 0u);
  const auto less = [&vertices](std::uint32_t a, std::uint32_t b) {
    const Eigen::Vector3f& p = vertices[a];
    const Eigen::Vector3f& q = vertices[b];
    return std::tie(p.x(), p.y(), p.z()) < std::tie(q.x(), q.y(), q.z());
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<std::uint32_t> welded(vertices.size());
  std::uint32_t id = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (k > 0 && less(order[k - 1], order[k])) ++id;
    welded[order[k]] = id;
  }
  return welded;
}

// The test of is_closed_outward with vertex i standing for corner[i] (< vertices.size()).
bool closed_outward(const TriangleMesh& mesh, const std::vector<std::uint32_t>& corner) {
  const std::size_t faces = mesh.faces.size();
  // Every directed edge (a, b) once, and its reverse (b, a) once: sorted, each directed edge must be
  // unique and find its twin. The face that walks it comes along, to join the two faces of a twin.
  struct Edge {
    std::uint32_t a, b, face;
    bool operator<(const Edge& o) const { return a != o.a ? a < o.a : b < o.b; }
  };
  std::vector<Edge> edges;
  edges.reserve(3 * faces);
  for (std::size_t f = 0; f < faces; ++f) {
    for (std::size_t k = 0; k < 3; ++k) {
      const std::uint32_t a = corner[mesh.faces[f][k]];
      const std::uint32_t b = corner[mesh.faces[f][(k + 1) % 3]];
      if (a == b) return false;
      edges.push_back({a, b, static_cast<std::uint32_t>(f)});
    }
  }
  std::sort(edges.begin(), edges.end());
  const auto same = [](const Edge& x, const Edge& y) { return x.a == y.a && x.b == y.b; };
  if (std::adjacent_find(edges.begin(), edges.end(), same) != edges.end()) return false;
  // Parts are faces joined across their shared edges (not at shared corners: two shells touching
  // at a vertex are two parts, and each must enclose volume on its own).
  Parts parts(faces);
  for (const Edge& e : edges) {
    const auto twin = std::lower_bound(edges.begin(), edges.end(), Edge{e.b, e.a, 0});
    if (twin == edges.end() || twin->a != e.b || twin->b != e.a) return false;
    parts.join(e.face, twin->face);
  }
  // Signed volume per part: the sum over its faces of p0 . (p1 x p2) / 6 (divergence theorem), > 0
  // when the fronts (counter-clockwise sides) face outwards. The volume of a closed surface does
  // not depend on the origin; one of its corners as the origin keeps the products small for a
  // model far from 0.
  const Eigen::Vector3d origin = mesh.vertices[mesh.faces.front()[0]].cast<double>();
  std::vector<double> volume(faces, 0.0);
  for (std::size_t f = 0; f < faces; ++f) {
    const auto& face = mesh.faces[f];
    const Eigen::Vector3d p0 = mesh.vertices[face[0]].cast<double>() - origin;
    const Eigen::Vector3d p1 = mesh.vertices[face[1]].cast<double>() - origin;
    const Eigen::Vector3d p2 = mesh.vertices[face[2]].cast<double>() - origin;
    volume[parts.root(static_cast<std::uint32_t>(f))] += p0.dot(p1.cross(p2));
  }
  for (std::size_t f = 0; f < faces; ++f) {
    if (parts.root(static_cast<std::uint32_t>(f)) == f && !(volume[f] > 0.0)) return false;  // inside out, flat, or not finite
  }
  return true;
}

}  // namespace

bool is_closed_outward(const TriangleMesh& mesh) {
  const std::size_t n = mesh.vertices.size();
  if (mesh.faces.empty()) return false;
  for (const auto& f : mesh.faces) {
    for (const std::uint32_t i : f) {
      if (i >= n) return false;
    }
  }
  for (const Eigen::Vector3f& v : mesh.vertices) {
    if (!v.allFinite()) return false;
  }
  // As indexed (a scan may hold two vertices at one place: welding them would pinch its surface),
  // else with copies of a corner as one (per-face normals).
  std::vector<std::uint32_t> corner(n);
  std::iota(corner.begin(), corner.end(), 0u);
  return closed_outward(mesh, corner) || closed_outward(mesh, welded_indices(mesh.vertices));
}

}  // namespace pose6d
