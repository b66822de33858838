#include "pose6d/model/surface_sampling.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "pose6d/core/error.hpp"

namespace pose6d::model {

namespace {

// SplitMix64 (Steele, Lea and Flood 2014): a small generator whose output is fixed by its definition,
// so the samples are the same on every platform and standard library.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1): the top 53 bits as a double's mantissa.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

}  // namespace

PointCloud sample_surface(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed) {
  PointCloud cloud;
  if (count == 0) return cloud;
  if (mesh.faces.empty()) throw InvalidArgument("sample_surface: the mesh has no faces");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!mesh.vertices[i].allFinite())
      throw InvalidArgument("sample_surface: vertex " + std::to_string(i) + " is not finite");
  }
  // Cumulative face areas (twice the area: the factor cancels), double so that millions of small
  // faces still add up exactly enough.
  std::vector<double> cumulative(mesh.faces.size());
  double total = 0.0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    for (std::uint32_t i : mesh.faces[f]) {
      if (i >= mesh.vertices.size())
        throw InvalidArgument("sample_surface: face " + std::to_string(f) + " has a vertex index out of range");
    }
    const Eigen::Vector3d a = mesh.vertices[mesh.faces[f][0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[mesh.faces[f][1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[mesh.faces[f][2]].cast<double>();
    total += (b - a).cross(c - a).norm();
    cumulative[f] = total;
  }
  if (!(total > 0.0)) throw InvalidArgument("sample_surface: the mesh has zero area");

  cloud.x.resize(count);
  cloud.y.resize(count);
  cloud.z.resize(count);
  cloud.nx.resize(count);
  cloud.ny.resize(count);
  cloud.nz.resize(count);
  cloud.width = static_cast<std::uint32_t>(count);
  cloud.height = 1;
  SplitMix64 rng(seed);
  for (std::size_t k = 0; k < count; ++k) {
    // The first face whose cumulative area exceeds r: zero-area faces are never picked.
    const double r = rng.uniform() * total;
    const std::size_t f = std::min<std::size_t>(
        static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin()),
        cumulative.size() - 1);
    const Eigen::Vector3d a = mesh.vertices[mesh.faces[f][0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[mesh.faces[f][1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[mesh.faces[f][2]].cast<double>();
    // Uniform on the triangle (Osada et al. 2002, "Shape distributions", eq. 1).
    const double su = std::sqrt(rng.uniform());
    const double v = rng.uniform();
    const Eigen::Vector3d p = (1.0 - su) * a + su * (1.0 - v) * b + su * v * c;
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    cloud.x[k] = static_cast<float>(p.x());
    cloud.y[k] = static_cast<float>(p.y());
    cloud.z[k] = static_cast<float>(p.z());
    cloud.nx[k] = static_cast<float>(n.x());
    cloud.ny[k] = static_cast<float>(n.y());
    cloud.nz[k] = static_cast<float>(n.z());
  }
  return cloud;
}

}  // namespace pose6d::model
