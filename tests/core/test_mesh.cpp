// is_closed_outward: the test that lets the renderer skip back faces (RenderObject::closed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "pose6d/core/mesh.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/synth/primitives.hpp"
#include "test_support.hpp"

using namespace pose6d;
using pose6d::test::shared_data;

namespace {

TriangleMesh cube(double side_m = 0.05) { return synth::primitive_mesh(synth::make_cube(side_m)); }

// Two meshes as one: b's vertices after a's, moved by `offset`.
TriangleMesh joined(const TriangleMesh& a, const TriangleMesh& b, const Eigen::Vector3f& offset) {
  TriangleMesh m = a;
  const auto base = static_cast<std::uint32_t>(a.vertices.size());
  for (const Eigen::Vector3f& v : b.vertices) m.vertices.push_back(v + offset);
  for (auto f : b.faces) {
    for (auto& i : f) i += base;
    m.faces.push_back(f);
  }
  return m;
}

TriangleMesh inside_out(TriangleMesh m) {
  for (auto& f : m.faces) std::swap(f[1], f[2]);
  return m;
}

}  // namespace

TEST(MeshClosed, ClosedOutwardSolidsPass) {
  EXPECT_TRUE(is_closed_outward(cube()));
  // Two parts, apart or overlapping: each is closed and outward.
  EXPECT_TRUE(is_closed_outward(joined(cube(), cube(0.02), Eigen::Vector3f(0.2f, 0.0f, 0.0f))));
  EXPECT_TRUE(is_closed_outward(joined(cube(), cube(0.02), Eigen::Vector3f(0.01f, 0.0f, 0.0f))));
  // Two shells touching at a corner (welded: the primitives copy corners) are two parts.
  const Eigen::Vector3f touch(0.035f, 0.035f, 0.035f);  // the small cube's corner on the big one's
  EXPECT_TRUE(is_closed_outward(joined(cube(), cube(0.02), touch)));
  // Far from the origin (the volume is summed about a corner of the mesh).
  TriangleMesh far = cube(0.001);
  for (Eigen::Vector3f& v : far.vertices) v += Eigen::Vector3f(1000.0f, -2000.0f, 500.0f);
  EXPECT_TRUE(is_closed_outward(far));
  // A vertex no face uses does not matter.
  TriangleMesh extra = cube();
  extra.vertices.emplace_back(1.0f, 1.0f, 1.0f);
  EXPECT_TRUE(is_closed_outward(extra));
}

TEST(MeshClosed, EverySeedPrimitiveIsClosedOutward) {
  for (const synth::PrimitiveKind kind : synth::kPrimitiveKinds) {
    for (std::uint64_t seed = 0; seed < 3; ++seed) {
      EXPECT_TRUE(is_closed_outward(synth::primitive_mesh(synth::sample_primitive(kind, seed))))
          << synth::primitive_name(kind) << " seed " << seed;
    }
  }
}

TEST(MeshClosed, OpenInsideOutOrBrokenMeshesFail) {
  EXPECT_FALSE(is_closed_outward(TriangleMesh{}));
  EXPECT_FALSE(is_closed_outward(inside_out(cube())));
  // One part inside out beside a good one.
  EXPECT_FALSE(is_closed_outward(joined(cube(), inside_out(cube(0.02)), Eigen::Vector3f(0.2f, 0.0f, 0.0f))));
  // ... also when it touches the good one at a corner: its volume must not hide in the other's.
  EXPECT_FALSE(is_closed_outward(joined(cube(), inside_out(cube(0.02)), Eigen::Vector3f(0.035f, 0.035f, 0.035f))));
  TriangleMesh open = cube();
  open.faces.pop_back();  // a hole
  EXPECT_FALSE(is_closed_outward(open));
  TriangleMesh nan = cube();
  nan.vertices[0].x() = std::nanf("");
  EXPECT_FALSE(is_closed_outward(nan));
  TriangleMesh flipped = cube();
  std::swap(flipped.faces[0][1], flipped.faces[0][2]);  // one face wound the wrong way
  EXPECT_FALSE(is_closed_outward(flipped));
  TriangleMesh doubled = cube();
  doubled.faces.push_back(doubled.faces[0]);  // an edge walked twice the same way
  EXPECT_FALSE(is_closed_outward(doubled));
  TriangleMesh bad_index = cube();
  bad_index.faces[0][0] = 1000;
  EXPECT_FALSE(is_closed_outward(bad_index));
  TriangleMesh degenerate = cube();
  degenerate.faces[0][1] = degenerate.faces[0][0];
  EXPECT_FALSE(is_closed_outward(degenerate));
  // Flat: a closed surface of zero volume (a triangle's two sides).
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  flat.faces = {{0, 1, 2}, {0, 2, 1}};
  EXPECT_FALSE(is_closed_outward(flat));
}

// The LM-O models (real scans): six of the eight are closed; in the can (5) and the eggbox (10), 17
// and 44 edges are walked twice the same way.
TEST(MeshClosed, LmoModels) {
  POSE6D_REQUIRE_DATA();
  for (const auto& [id, closed] : std::vector<std::pair<int, bool>>{
           {1, true}, {5, false}, {6, true}, {8, true}, {9, true}, {10, false}, {11, true}, {12, true}}) {
    char name[64];
    std::snprintf(name, sizeof name, "lmo/models/obj_%06d.ply", id);
    EXPECT_EQ(is_closed_outward(io::read_ply_mesh(shared_data(name), 0.001)), closed) << name;
  }
}
