// Printing a piece flat (issue 19): what a mesh on the bed needs support for, and the face
// lay_flat stands it on.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mechfab/kit.hpp"

namespace mechfab {
namespace {

Loop rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }
Slab prism(double z0, double z1, Region r) { return {z0, z1, r, r}; }

Mesh stack(const std::vector<Slab>& slabs) {
  auto m = mesh_stack(slabs);
  EXPECT_TRUE(m.has_value()) << (m ? "" : m.error().message);
  EXPECT_TRUE(m && is_closed_manifold(*m));
  return m ? *m : Mesh{};
}

double lowest_z(const Mesh& m) {
  double z = 1e300;
  for (const Vec3& v : m.vertices) z = std::min(z, v.z);
  return z;
}

TEST(PrintFlat, ABlockOnTheBedNeedsNothing) {
  const SupportCheck c = check_support(stack({prism(0, 2, {rect(0, 0, 10, 5)})}));
  EXPECT_FALSE(c.needs_support());
  EXPECT_NEAR(c.overhang_area_mm2, 0.0, 1e-12);
  EXPECT_NEAR(c.bed_area_mm2, 50.0, 1e-9);
  EXPECT_EQ(c.bridges, 0);
}

// A 20 × 20 mm cap on a 4 × 4 mm stem: upright, the cap's underside hangs free at its rim
// and needs support (400 - 16 mm²); laid on its largest face, the cap's top, it needs none.
TEST(PrintFlat, AMushroomIsTurnedOntoItsCap) {
  const Mesh m = stack({prism(0, 5, {rect(8, 8, 12, 12)}), prism(5, 7, {rect(0, 0, 20, 20)})});
  const SupportCheck upright = check_support(m);
  EXPECT_TRUE(upright.needs_support());
  EXPECT_NEAR(upright.overhang_area_mm2, 384.0, 1e-6);
  EXPECT_EQ(upright.bridges, 0);
  const LaidFlat laid = lay_flat(m);
  EXPECT_FALSE(laid.support.needs_support()) << laid.support.overhang_area_mm2;
  EXPECT_NEAR(laid.face_area_mm2, 400.0, 1e-6);
  EXPECT_NEAR(laid.support.bed_area_mm2, 400.0, 1e-6);
  EXPECT_NEAR(lowest_z(laid.mesh), 0.0, 1e-12);
  EXPECT_NEAR(mesh_volume(laid.mesh), mesh_volume(m), 1e-6) << "a turn keeps the solid as it is";
  EXPECT_TRUE(is_closed_manifold(laid.mesh));
  // The pose puts the given mesh where the laid one is, and its inverse takes it back.
  const Mesh back = posed(laid.mesh, inverse(laid.pose));
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    EXPECT_NEAR(back.vertices[i].x, m.vertices[i].x, 1e-9);
    EXPECT_NEAR(back.vertices[i].y, m.vertices[i].y, 1e-9);
    EXPECT_NEAR(back.vertices[i].z, m.vertices[i].z, 1e-9);
  }
}

// A plate on two pillars: the ceiling between them is held at both pillars and free at its
// two open sides. 8 mm between the pillars bridges (within the 10 mm rule); 12 mm does not.
TEST(PrintFlat, ACeilingHeldAtBothEndsIsABridgeUpToTheRule) {
  for (const double gap : {8.0, 12.0}) {
    const double w = 3.0, right = w + gap;
    const Mesh m = stack({prism(0, 4, {rect(0, 0, w, 10), rect(right, 0, right + w, 10)}),
                          prism(4, 6, {rect(0, 0, right + w, 10)})});
    const SupportCheck c = check_support(m);
    if (gap < 10.0) {
      EXPECT_FALSE(c.needs_support()) << c.overhang_area_mm2;
      EXPECT_EQ(c.bridges, 1);
      EXPECT_NEAR(c.bridged_area_mm2, gap * 10.0, 1e-6);
      EXPECT_NEAR(c.longest_bridge_mm, gap, 1e-6);
    } else {
      EXPECT_TRUE(c.needs_support());
      EXPECT_NEAR(c.overhang_area_mm2, gap * 10.0, 1e-6);
      EXPECT_EQ(c.bridges, 0);
      const SupportRules longer{.max_bridge_mm = 15.0};
      EXPECT_FALSE(check_support(m, longer).needs_support()) << "the rule is an option";
    }
  }
}

// A ledge held on one side only is not a bridge, however short.
TEST(PrintFlat, ALedgeHeldOnOneSideIsNoBridge) {
  const Mesh m = stack({prism(0, 4, {rect(0, 0, 10, 10)}), prism(4, 6, {rect(0, 0, 12, 10)})});
  const SupportCheck c = check_support(m);
  EXPECT_TRUE(c.needs_support());
  EXPECT_NEAR(c.overhang_area_mm2, 20.0, 1e-6);
}

// Walls sloping at the rule print; sloping further they need support (their projection).
TEST(PrintFlat, SlopesPrintUpToTheOverhangRule) {
  const Slab at45{0.0, 5.0, Region{rect(5, 5, 15, 15)}, Region{rect(0, 0, 20, 20)}};
  EXPECT_FALSE(check_support(stack({at45})).needs_support());
  const Slab flatter{0.0, 2.0, Region{rect(5, 5, 15, 15)}, Region{rect(0, 0, 20, 20)}};
  EXPECT_NEAR(check_support(stack({flatter})).overhang_area_mm2, 300.0, 1e-6);
  // Laid on its wide top instead, it narrows upwards and needs nothing.
  const LaidFlat laid = lay_flat(stack({flatter}));
  EXPECT_FALSE(laid.support.needs_support());
  EXPECT_NEAR(laid.face_area_mm2, 400.0, 1e-6);
}

TEST(PrintFlat, PosesComposeAndInvert) {
  Pose3 turn;  // 90° about z, then up 3 mm
  turn.rotation = {0, -1, 0, 1, 0, 0, 0, 0, 1};
  turn.translation = {0, 0, 3};
  Pose3 flip;  // half a turn about x, then 1 mm along x
  flip.rotation = {1, 0, 0, 0, -1, 0, 0, 0, -1};
  flip.translation = {1, 0, 0};
  const Vec3 p{1, 2, 3};
  const Vec3 a = apply(compose(flip, turn), p), b = apply(flip, apply(turn, p));
  EXPECT_NEAR(a.x, b.x, 1e-12);
  EXPECT_NEAR(a.y, b.y, 1e-12);
  EXPECT_NEAR(a.z, b.z, 1e-12);
  const Vec3 back = apply(inverse(compose(flip, turn)), a);
  EXPECT_NEAR(back.x, p.x, 1e-12);
  EXPECT_NEAR(back.y, p.y, 1e-12);
  EXPECT_NEAR(back.z, p.z, 1e-12);
}

}  // namespace
}  // namespace mechfab
