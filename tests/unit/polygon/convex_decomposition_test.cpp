// Convex pieces for the physics engine: convex, at most 8 vertices, covering the polygon.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "mechfab/polygon.hpp"

namespace mechfab {
namespace {

Loop star(int teeth, double r_in, double r_out, int points_per_flank) {
  Loop l;
  for (int t = 0; t < teeth; ++t)
    for (int k = 0; k < 2 * points_per_flank; ++k) {
      const double a = 2 * std::numbers::pi * (t + k / (2.0 * points_per_flank)) / teeth;
      const double r = k < points_per_flank ? r_in : r_out;
      l.push_back({r * std::cos(a), r * std::sin(a)});
    }
  return l;
}

void expect_decomposition(const std::vector<Loop>& loops) {
  const auto pieces = convex_decomposition(loops, 8);
  ASSERT_FALSE(pieces.empty());
  double area = 0;
  std::vector<Region> regions;
  for (const Loop& p : pieces) {
    EXPECT_LE(p.size(), 8u);
    EXPECT_GE(p.size(), 3u);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec2 a = p[i], b = p[(i + 1) % p.size()], c = p[(i + 2) % p.size()];
      EXPECT_GE((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x), -1e-12) << "piece not convex";
    }
    area += signed_area(p);
    regions.push_back({p});
  }
  const double expected = region_area(loops);
  EXPECT_NEAR(area, expected, 1e-9 * std::fabs(expected)) << "pieces must tile the polygon";
  // No overlap between pieces: their union has the same area as their sum.
  EXPECT_NEAR(region_area(union_of(regions)), expected, 1e-6 * std::fabs(expected));
}

TEST(ConvexDecomposition, ConcaveGearLikeStar) { expect_decomposition({star(20, 0.9, 1.0, 4)}); }

TEST(ConvexDecomposition, SquareWithTwoHoles) {
  expect_decomposition({Loop{{-2, -2}, {2, -2}, {2, 2}, {-2, 2}},
                        Loop{{-1.5, -1.5}, {-1.5, -0.5}, {-0.5, -0.5}, {-0.5, -1.5}},
                        Loop{{0.5, 0.5}, {0.5, 1.5}, {1.5, 1.5}, {1.5, 0.5}}});
}

TEST(ConvexDecomposition, LShape) { expect_decomposition({Loop{{0, 0}, {3, 0}, {3, 1}, {1, 1}, {1, 3}, {0, 3}}}); }

// The pieces of a gear stay local (the longest-edge-last ears): a tooth of a meshing gear
// meets the bounds of few pieces, where the first-ear rule fanned long triangles across the
// gear from one vertex and 22 of its 86 pieces' bounds met one tooth tip. Box2D makes a pair
// of every overlap of bounds, and on gear-train that scan took 70 % of the simulation.
TEST(ConvexDecomposition, GearPiecesStayLocal) {
  const Loop gear = star(40, 0.9, 1.0, 4);
  expect_decomposition({gear});
  const auto pieces = convex_decomposition({gear}, 8);
  int meet_tip = 0;
  double box_area = 0;
  for (const Loop& p : pieces) {
    const Box2 b = bounds(Region{p});
    box_area += b.width() * b.height();
    if (b.max.x >= 0.95 && b.min.x <= 1.05 && b.max.y >= -0.05 && b.min.y <= 0.05) ++meet_tip;
  }
  EXPECT_LE(meet_tip, 4);
  EXPECT_LE(box_area, 3.0 * region_area({gear}));
}

TEST(Simplify, KeepsTheOutlineWithinTolerance) {
  const Loop dense = star(10, 0.95, 1.0, 40);
  const Loop s = simplified(dense, 1e-3);
  EXPECT_LT(s.size(), dense.size());
  EXPECT_NEAR(signed_area(s), signed_area(dense), 0.01 * signed_area(dense));
}

}  // namespace
}  // namespace mechfab
