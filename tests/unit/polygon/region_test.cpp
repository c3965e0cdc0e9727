// Region measures: the thinnest feature of a section (walls, teeth, spikes); the cheap
// tests the analysis makes before Clipper (regions_meet, region_gap, clipped_area).
#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "mechfab/polygon.hpp"

namespace mechfab {
namespace {

Region rect(double x0, double y0, double x1, double y1) { return {{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}}; }

// What the verification uses with --min-wall-mm 0.8: 3 (0.8/2)² mm² of material uncovered.
constexpr double kArea = 0.48;

TEST(ThinnestFeature, AThickSquareHasNoneUpToTheCap) {
  // Its corners leave 0.2146 (w/2)² each: 0.48 mm² once w > 2.99 mm (2.92 mm: the round
  // joins are chords within 1 % of the radius, so a little more is left uncovered), to
  // within the bisection step of 8 / 128.
  EXPECT_EQ(thinnest_feature(rect(0, 0, 10, 10), 2.0, kArea), 2.0);
  EXPECT_NEAR(thinnest_feature(rect(0, 0, 10, 10), 8.0, kArea), 2.0 * std::sqrt(kArea / (1 - std::numbers::pi / 4)),
              0.03 * 2.99 + 8.0 / 128);
}

TEST(ThinnestFeature, AThinWallOnAThickBlockIsFound) {
  // A 10 mm block with a 0.5 mm wide, 6 mm long wall standing out of it.
  const Region r = union_of({rect(0, 0, 10, 10), rect(4.75, 10, 5.25, 16)});
  EXPECT_NEAR(thinnest_feature(r, 8.0, kArea), 0.5, 8.0 / 128);
  EXPECT_TRUE(has_feature_thinner_than(r, 0.8, kArea));
  EXPECT_FALSE(has_feature_thinner_than(r, 0.45, kArea));
}

TEST(ThinnestFeature, ANeckBetweenTwoBlocksIsFound) {
  const Region r = union_of({rect(0, 0, 5, 5), rect(5, 2.3, 9, 2.7), rect(9, 0, 14, 5)});
  EXPECT_NEAR(thinnest_feature(r, 8.0, kArea), 0.4, 8.0 / 128);
}

TEST(ThinnestFeature, RightAngledCornersAreNotFeatures) {
  // An L of 1.2 mm wide arms: its corners are not thin, its arms are 1.2 mm.
  const Region r = union_of({rect(0, 0, 20, 1.2), rect(0, 0, 1.2, 20)});
  EXPECT_NEAR(thinnest_feature(r, 2.0, kArea), 1.2, 2.0 / 128);
}

TEST(ThinnestFeature, ASharpSpikeIsThin) {
  // A 10° spike 10 mm long on a block: it is thinner than 0.8 mm over its last 4.6 mm.
  const double half = 5.0 * std::numbers::pi / 180.0;
  const double w = 10.0 * std::tan(half);
  const Region spike{{{5 - w, 10}, {5 + w, 10}, {5, 20}}};
  const Region r = union_of({rect(0, 0, 10, 10), spike});
  EXPECT_TRUE(has_feature_thinner_than(r, 0.8, kArea));
}

// A crank disc's sweep: the union of many rotated copies has ~10^5 vertices a micrometre
// apart. Cleaning at 1e-3 mm once came back as a 16-gon 0.45 mm inside the arc (Clipper's
// CleanPolygons drifts on dense curves); no boundary point may move more than the distance.
TEST(Cleaned, ADenseArcStaysWithinTheDistance) {
  const Region disc{circle({0, 0}, 25.568, 96)};
  std::vector<Region> placed;
  for (int k = 0; k < 700; ++k) placed.push_back(transformed(disc, Pose2{0, 0, 6.39 * k / 700}));
  const Region u = union_of(placed);
  const Region c = cleaned(u, 1e-3);
  ASSERT_EQ(c.size(), 1u);
  double inner = 1e300;
  for (const Vec2& q : c.front()) inner = std::min(inner, std::hypot(q.x, q.y));
  // The union's own boundary lies between the 96-gon's edge midpoints and its corners.
  EXPECT_GT(inner, 25.568 * std::cos(std::numbers::pi / 96) - 1e-3);
  EXPECT_NEAR(region_area(c), region_area(u), 1e-3 * 2.0 * std::numbers::pi * 25.568);
}

// A ring (a region with a hole) cut to a box and unioned over many placements is the ring's
// sweep cut to that box: the hole stays open where no placement covers it.
TEST(DistanceToRegion, ZeroInsideTheNearestEdgeOutsideAndInAHole) {
  // A 10 mm square with a 4 mm square hole in its middle.
  const Region ring{Loop{{0, 0}, {10, 0}, {10, 10}, {0, 10}}, Loop{{3, 3}, {3, 7}, {7, 7}, {7, 3}}};
  EXPECT_EQ(distance_to_region({1, 1}, ring), 0.0);
  EXPECT_NEAR(distance_to_region({5, 5}, ring), 2.0, 1e-12);   // in the hole: 2 mm to its walls
  EXPECT_NEAR(distance_to_region({13, 5}, ring), 3.0, 1e-12);  // beside the square
  EXPECT_NEAR(distance_to_region({13, 14}, ring), 5.0, 1e-12); // off the corner (3, 4, 5)
}

TEST(ClippedToBox, ARingsHoleSurvivesAUnionOfClippedPlacements) {
  Loop toothed;
  for (int k = 0; k < 72; ++k) {
    const double a = -2.0 * std::numbers::pi * k / 72, r = k % 2 ? 38.0 : 40.0;  // clockwise: a hole
    toothed.push_back({r * std::cos(a), r * std::sin(a)});
  }
  const Region ring{circle({0, 0}, 50, 64), toothed};
  const Box2 box{{20, -10}, {45, 10}};
  std::vector<Region> clipped, whole;
  for (int k = 0; k < 40; ++k) {
    const Region r = transformed(ring, Pose2{0.5 * std::cos(0.1 * k), 0.5 * std::sin(0.1 * k), 0.05 * k});
    clipped.push_back(clipped_to_box(r, box));
    whole.push_back(r);
  }
  const Region boxed{{box.min, {box.max.x, box.min.y}, box.max, {box.min.x, box.max.y}}};
  const double want = region_area(intersection(union_of(whole), boxed));
  EXPECT_NEAR(region_area(union_of(clipped)), want, 1e-6 * want);
  EXPECT_LT(want, 0.9 * region_area(boxed)) << "the test needs the hole inside the box";
}

// The analysis' cheap paths agree with Clipper: where they say apart, nothing is common;
// where they measure, they measure what `intersection` does.
TEST(CheapTests, RegionsMeetOnlyWhenTheyMayShareAPoint) {
  const Region a = rect(0, 0, 4, 4);
  EXPECT_TRUE(regions_meet(a, rect(3, 3, 6, 6)));    // corners overlap
  EXPECT_TRUE(regions_meet(a, rect(4, 0, 6, 4)));    // edge to edge: touching counts
  EXPECT_TRUE(regions_meet(a, rect(1, 1, 2, 2)));    // wholly inside, no edge crosses
  EXPECT_TRUE(regions_meet(rect(1, 1, 2, 2), a));
  EXPECT_TRUE(regions_meet(rect(-1, 1, 5, 2), a));   // a bar across: edges cross, no vertex inside
  EXPECT_FALSE(regions_meet(a, rect(5, 0, 6, 4)));
  EXPECT_FALSE(regions_meet(a, Region{{{5, 5}, {8, 5}, {5, 8}}}));  // boxes meet, the triangle does not
  // A square in the hole of a frame is apart from it.
  Region frame = rect(0, 0, 10, 10);
  frame.push_back({{3, 3}, {3, 7}, {7, 7}, {7, 3}});  // CW hole
  EXPECT_FALSE(regions_meet(frame, rect(4, 4, 6, 6)));
  EXPECT_TRUE(regions_meet(frame, rect(2, 4, 6, 6)));
}

TEST(CheapTests, RegionGapIsTheDistanceOrZero) {
  const Region a = rect(0, 0, 4, 4);
  EXPECT_DOUBLE_EQ(region_gap(a, rect(5, 0, 6, 4)), 1.0);
  EXPECT_NEAR(region_gap(a, rect(7, 8, 9, 9)), 5.0, 1e-12);     // corner to corner: 3-4-5
  EXPECT_DOUBLE_EQ(region_gap(a, rect(-1, 1, 5, 2)), 0.0);       // crossing, no vertex inside
  EXPECT_DOUBLE_EQ(region_gap(a, rect(1, 1, 2, 2)), 0.0);
  EXPECT_NEAR(region_gap(Region{{{0, 0}, {4, 0}, {2, 1}}}, Region{{{2, 3}, {3, 5}, {1, 5}}}), 2.0, 1e-12);  // vertex to vertex
}

TEST(CheapTests, ClippedAreaIsTheIntersectionsArea) {
  const Loop disc = circle({1.0, 0.5}, 1.3);
  EXPECT_TRUE(is_convex(disc));
  EXPECT_FALSE(is_convex(Loop(disc.rbegin(), disc.rend())));  // clockwise
  // An L (not convex) against the disc, either orientation: Clipper's area.
  const Loop ell{{0, 0}, {3, 0}, {3, 1}, {1, 1}, {1, 3}, {0, 3}};
  EXPECT_FALSE(is_convex(ell));
  const double want = region_area(intersection({ell}, {disc}));
  EXPECT_GT(want, 0.5);
  EXPECT_NEAR(clipped_area(ell, disc), want, 1e-6 * want);
  EXPECT_NEAR(clipped_area(Loop(ell.rbegin(), ell.rend()), disc), want, 1e-6 * want);
  EXPECT_DOUBLE_EQ(clipped_area(ell, circle({10, 10}, 1)), 0.0);
  // A hand-drawn box: collinear wiggles of 1e-9, convex pieces that tile it.
  Loop wiggly;
  for (int k = 0; k <= 10; ++k) wiggly.push_back({0.4 * k, (k % 2) * 1e-9});
  wiggly.push_back({4, 2});
  wiggly.push_back({0, 2});
  EXPECT_FALSE(is_convex(wiggly));
  double tiled = 0.0, clipped = 0.0;
  for (const Loop& piece : convex_decomposition({wiggly}, 8)) {
    EXPECT_TRUE(is_convex(piece));
    tiled += region_area({piece});
    clipped += clipped_area(ell, piece);
  }
  EXPECT_NEAR(tiled, region_area({wiggly}), 1e-9);
  EXPECT_NEAR(clipped, region_area(intersection({ell}, {wiggly})), 1e-6);
}

}  // namespace
}  // namespace mechfab

// The inline wrap used per frame by the period search, the sweeps and the verification
// gives std::remainder's answer (to rounding) for angles of many turns, either sign.
TEST(WrappedAngle, AgreesWithRemainderOverManyTurns) {
  for (int k = -20000; k <= 20000; ++k) {
    const double a = 0.0137 * k * k * (k < 0 ? -1.0 : 1.0) / 10000.0;  // up to about +-550 rad
    const double want = std::remainder(a, 2.0 * std::numbers::pi), got = mechfab::wrapped_angle_rad(a);
    // Away from +-pi both agree; at +-pi either end is the same angle.
    if (std::fabs(std::fabs(want) - std::numbers::pi) > 1e-9) {
      EXPECT_NEAR(got, want, 1e-12) << a;
    }
    EXPECT_LE(std::fabs(got), std::numbers::pi + 1e-12) << a;
  }
  EXPECT_EQ(mechfab::wrapped_angle_rad(0.0), 0.0);
  // Beyond what a cast can round (and not a number at all), std::remainder's answer.
  EXPECT_EQ(mechfab::wrapped_angle_rad(1e300), std::remainder(1e300, 6.283185307179586));
  EXPECT_TRUE(std::isnan(mechfab::wrapped_angle_rad(std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(mechfab::wrapped_angle_rad(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_NEAR(mechfab::wrapped_angle_rad(3.0 * std::numbers::pi / 2.0), -std::numbers::pi / 2.0, 1e-15);
}
