#include "pose6d/geometry/kdtree.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include "pose6d/core/error.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::geometry;

TEST(KdTree, NearestAndRadiusMatchBruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  PointCloud c;
  for (int i = 0; i < 2000; ++i) {
    c.x.push_back(i % 10 == 0 ? NAN : u(rng));  // invalid points must never be returned
    c.y.push_back(u(rng));
    c.z.push_back(u(rng));
  }
  c.width = 2000;
  const KdTree tree(c);
  EXPECT_EQ(tree.size(), 1800u);
  for (int q = 0; q < 50; ++q) {
    const Eigen::Vector3f query(u(rng), u(rng), u(rng));
    float best = 1e9f;
    std::uint32_t best_i = 0;
    int inside = 0;
    for (std::uint32_t i = 0; i < c.size(); ++i) {
      if (!c.valid(i)) continue;
      const float d = (Eigen::Vector3f(c.x[i], c.y[i], c.z[i]) - query).norm();
      if (d < best) best = d, best_i = i;
      inside += d <= 0.3f;
    }
    const KdTree::Neighbour n = tree.nearest(query);
    EXPECT_EQ(n.index, best_i);
    EXPECT_NEAR(n.distance, best, 1e-6);
    const auto near = tree.within(query, 0.3f);
    EXPECT_EQ(static_cast<int>(near.size()), inside);
    for (std::size_t k = 1; k < near.size(); ++k) EXPECT_LE(near[k - 1].distance, near[k].distance);
  }
}

TEST(KdTree, EmptyTreeIsAnError) {
  const KdTree tree(std::vector<Eigen::Vector3f>{});
  EXPECT_THROW(tree.nearest(Eigen::Vector3f::Zero()), InvalidArgument);
  EXPECT_TRUE(tree.within(Eigen::Vector3f::Zero(), 1.0f).empty());
}

namespace {

// Brute force, in double and independent of the tree: every finite point, sorted by distance and
// then by index (the order KdTree promises).
struct Expected {
  std::uint32_t index;
  double distance;
};
std::vector<Expected> brute_force(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& q) {
  std::vector<Expected> all;
  for (std::uint32_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    all.push_back({i, (points[i].cast<double>() - q.cast<double>()).norm()});
  }
  std::sort(all.begin(), all.end(), [](const Expected& a, const Expected& b) {
    return a.distance < b.distance || (a.distance == b.distance && a.index < b.index);
  });
  return all;
}

void expect_same(const std::vector<KdTree::Neighbour>& got, const std::vector<Expected>& want, std::size_t n) {
  ASSERT_EQ(got.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(got[i].index, want[i].index) << "answer " << i;
    EXPECT_NEAR(got[i].distance, want[i].distance, 1e-6) << "answer " << i;
  }
}

std::vector<Eigen::Vector3f> random_points(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Eigen::Vector3f> points(n);
  for (auto& p : points) p = Eigen::Vector3f(u(rng), u(rng), u(rng));
  return points;
}

}  // namespace

TEST(KdTree, KnnMatchesBruteForceOnRandomPoints) {
  std::vector<Eigen::Vector3f> points = random_points(3000, 5);
  points[17] = Eigen::Vector3f(NAN, 0.0f, 0.0f);  // skipped, never returned
  const KdTree tree(points);
  EXPECT_EQ(tree.size(), 2999u);
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> u(-1.2f, 1.2f);
  for (int q = 0; q < 100; ++q) {
    const Eigen::Vector3f query(u(rng), u(rng), u(rng));
    const std::vector<Expected> want = brute_force(points, query);
    for (std::size_t k : {1u, 7u, 30u}) expect_same(tree.knn(query, k), want, k);
    const KdTree::Neighbour n = tree.nearest(query);
    EXPECT_EQ(n.index, want[0].index);
  }
}

TEST(KdTree, RadiusSearchMatchesBruteForceWithAndWithoutMaxCount) {
  const std::vector<Eigen::Vector3f> points = random_points(3000, 8);
  const KdTree tree(points);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const float radius = 0.2f;
  for (int q = 0; q < 100; ++q) {
    const Eigen::Vector3f query(u(rng), u(rng), u(rng));
    const std::vector<Expected> want = brute_force(points, query);
    std::size_t inside = 0;
    while (inside < want.size() && want[inside].distance <= radius) ++inside;
    // No random point lies within float rounding (about 1e-7 m here) of the sphere, which would make
    // its side ambiguous.
    ASSERT_TRUE(inside == want.size() || want[inside].distance > radius + 1e-6);
    ASSERT_TRUE(inside == 0 || want[inside - 1].distance < radius - 1e-6);
    expect_same(tree.within(query, radius), want, inside);
    expect_same(tree.within(query, radius, 5), want, std::min<std::size_t>(inside, 5));
    expect_same(tree.within(query, radius, 100000), want, inside);
  }
}

TEST(KdTree, TiesAreOrderedByIndexOnDuplicatesAndGrids) {
  // A 6x6x6 grid of spacing 0.5 (exact in float) holding every point three times: distances from a
  // grid point repeat in large groups, and the answer must still be the lowest indices first.
  std::vector<Eigen::Vector3f> points;
  for (int copy = 0; copy < 3; ++copy)
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        for (int l = 0; l < 6; ++l) points.emplace_back(0.5f * i, 0.5f * j, 0.5f * l);
  const KdTree tree(points);
  for (const Eigen::Vector3f& query : {Eigen::Vector3f(1.0f, 1.0f, 1.0f), Eigen::Vector3f(0.0f, 0.0f, 0.0f),
                                       Eigen::Vector3f(1.25f, 0.5f, 2.0f)}) {
    const std::vector<Expected> want = brute_force(points, query);
    for (std::size_t k : {1u, 2u, 3u, 4u, 10u, 19u, 27u, 81u}) expect_same(tree.knn(query, k), want, k);
    std::size_t inside = 0;
    while (inside < want.size() && want[inside].distance <= 0.5) ++inside;
    expect_same(tree.within(query, 0.5f), want, inside);  // points exactly at the radius count
    expect_same(tree.within(query, 0.5f, 8), want, std::min<std::size_t>(inside, 8));
  }
}

TEST(KdTree, KnnBeyondTheSizeReturnsEveryPoint) {
  const std::vector<Eigen::Vector3f> points = random_points(10, 3);
  const KdTree tree(points);
  const Eigen::Vector3f query(0.1f, 0.2f, 0.3f);
  expect_same(tree.knn(query, 1000), brute_force(points, query), 10);
  const std::vector<Eigen::Vector3f> one{Eigen::Vector3f(1.0f, 2.0f, 3.0f)};
  const KdTree single(one);
  ASSERT_EQ(single.knn(query, 5).size(), 1u);
  EXPECT_NEAR(single.knn(query, 5)[0].distance, (one[0] - query).norm(), 1e-6);
}

TEST(KdTree, BadQueriesAreClearErrors) {
  const KdTree empty(std::vector<Eigen::Vector3f>{});
  EXPECT_EQ(pose6d::test::message_of<InvalidArgument>([&] { empty.knn(Eigen::Vector3f::Zero(), 3); }),
            "KdTree::knn: the tree holds no points");
  const KdTree tree(random_points(100, 1));
  EXPECT_EQ(pose6d::test::message_of<InvalidArgument>([&] { tree.knn(Eigen::Vector3f::Zero(), 0); }), "KdTree::knn: k must be >= 1, got 0");
  EXPECT_EQ(pose6d::test::message_of<InvalidArgument>([&] { tree.knn(Eigen::Vector3f(NAN, 0, 0), 3); }),
            "KdTree::knn: the query point is not finite");
  EXPECT_EQ(pose6d::test::message_of<InvalidArgument>([&] { tree.nearest(Eigen::Vector3f(0, INFINITY, 0)); }),
            "KdTree::nearest: the query point is not finite");
  pose6d::test::expect_contains(pose6d::test::message_of<InvalidArgument>([&] { tree.within(Eigen::Vector3f::Zero(), -1.0f); }),
                                "KdTree::within: radius must be finite and >= 0 metres");
  pose6d::test::expect_contains(pose6d::test::message_of<InvalidArgument>([&] { tree.within(Eigen::Vector3f::Zero(), NAN); }),
                                "KdTree::within: radius must be finite and >= 0 metres");
}

TEST(KdTree, ConstQueriesFromManyThreadsGiveTheSingleThreadAnswers) {
  const std::vector<Eigen::Vector3f> points = random_points(20000, 4);
  const KdTree tree(points);
  const std::vector<Eigen::Vector3f> queries = random_points(2000, 12);
  std::vector<std::vector<KdTree::Neighbour>> serial(queries.size());
  for (std::size_t q = 0; q < queries.size(); ++q) serial[q] = tree.knn(queries[q], 16);
  std::vector<std::vector<KdTree::Neighbour>> parallel(queries.size());
  std::vector<std::thread> pool;
  for (int t = 0; t < 4; ++t) {
    pool.emplace_back([&, t] {
      std::vector<KdTree::Neighbour> scratch;
      for (std::size_t q = static_cast<std::size_t>(t); q < queries.size(); q += 4) {
        tree.knn(queries[q], 16, scratch);
        parallel[q] = scratch;
        (void)tree.within(queries[q], 0.05f);
      }
    });
  }
  for (std::thread& t : pool) t.join();
  for (std::size_t q = 0; q < queries.size(); ++q) {
    ASSERT_EQ(parallel[q].size(), serial[q].size());
    for (std::size_t i = 0; i < serial[q].size(); ++i) {
      EXPECT_EQ(parallel[q][i].index, serial[q][i].index);
      EXPECT_EQ(parallel[q][i].distance, serial[q][i].distance);
    }
  }
}
