// Slab stacks to meshes: closed, oriented, the right volume; broken stacks are caught.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include "mechfab/geometry.hpp"

namespace mechfab {
namespace {

Loop rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

Loop ngon(Vec2 c, double r, int n, bool cw = false) {
  Loop l;
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * std::numbers::pi * k / n * (cw ? -1.0 : 1.0);
    l.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
  return on_grid(l);
}

Slab prism(double z0, double z1, Region r) { return {z0, z1, r, r}; }

struct Checked {
  Mesh mesh;
  bool manifold = false;
  double volume = 0.0;
  int components = 0;
};

Checked check(const std::vector<Slab>& slabs) {
  auto m = mesh_stack(slabs);
  EXPECT_TRUE(m.has_value()) << (m ? "" : m.error().message);
  Checked c;
  if (!m) return c;
  c.mesh = *m;
  c.manifold = is_closed_manifold(*m);
  c.volume = mesh_volume(*m);
  c.components = mesh_components(*m);
  return c;
}

TEST(StackMesher, BoxIsTwelveTrianglesWithItsVolume) {
  const Checked c = check({prism(0, 2, {rect(0, 0, 10, 5)})});
  EXPECT_EQ(c.mesh.triangles.size(), 12u);
  EXPECT_TRUE(c.manifold);
  EXPECT_NEAR(c.volume, 100.0, 1e-9);
  EXPECT_EQ(c.components, 1);
  EXPECT_FALSE(mesh_self_intersects(c.mesh));
}

// Issue 19, item 3: what a slicer must hold up. A block on the bed needs nothing; lifted
// 5 mm, its underside does (100 mm²); a frustum widening upwards from the bed overhangs by
// its walls (their projection, 400 - 100 mm²) when they slope more than 45° from the
// vertical, and not when they slope less.
TEST(StackMesher, OverhangAreaIsWhatFacesDownAboveTheBed) {
  const Region square{rect(0, 0, 10, 10)};
  EXPECT_NEAR(overhang_area_mm2(check({prism(0, 10, square)}).mesh), 0.0, 1e-9);
  EXPECT_NEAR(overhang_area_mm2(check({prism(5, 10, square)}).mesh), 100.0, 1e-6);
  const Slab flared{0.0, 1.0, Region{rect(5, 5, 15, 15)}, Region{rect(0, 0, 20, 20)}};  // 5 mm out per 1 mm up
  EXPECT_NEAR(overhang_area_mm2(check({flared}).mesh), 300.0, 1e-6);
  const Slab steep{0.0, 10.0, Region{rect(5, 5, 15, 15)}, Region{rect(0, 0, 20, 20)}};  // 0.5 mm out per 1 mm up
  EXPECT_NEAR(overhang_area_mm2(check({steep}).mesh), 0.0, 1e-9);
  EXPECT_NEAR(overhang_area_mm2(check({prism(5, 10, square)}).mesh, 5.0), 0.0, 1e-9) << "a bed at z = 5";
}

TEST(StackMesher, OffsetSlabsShareTheirInterface) {
  const Checked c = check({prism(0, 2, {rect(0, 0, 10, 10)}), prism(2, 4, {rect(5, 5, 15, 15)})});
  EXPECT_TRUE(c.manifold);
  EXPECT_NEAR(c.volume, 400.0, 1e-9);
  EXPECT_EQ(c.components, 1);
  EXPECT_FALSE(mesh_self_intersects(c.mesh));
}

TEST(StackMesher, EnclosedCavityIsOneSolid) {
  const Region holed{rect(0, 0, 10, 10), {{3, 3}, {3, 7}, {7, 7}, {7, 3}}};
  const Checked c = check({prism(0, 2, {rect(0, 0, 10, 10)}), prism(2, 4, holed), prism(4, 6, {rect(0, 0, 10, 10)})});
  EXPECT_TRUE(c.manifold);
  EXPECT_NEAR(c.volume, 600.0 - 32.0, 1e-9);
  EXPECT_EQ(c.components, 1) << "the cavity's shell is inside the solid, not a second piece";
}

TEST(StackMesher, SlabsApartAreTwoPieces) {
  const Checked c = check({prism(0, 2, {rect(0, 0, 10, 10)}), prism(2.4, 4, {rect(0, 0, 10, 10)})});
  EXPECT_TRUE(c.manifold);
  EXPECT_EQ(c.components, 2);
}

TEST(StackMesher, TaperedSlabIsAFrustum) {
  const int n = 64;
  const double r0 = 5.0, r1 = 3.0, h = 2.0;
  const Checked c = check({{0, h, {ngon({0, 0}, r0, n)}, {ngon({0, 0}, r1, n)}}});
  EXPECT_TRUE(c.manifold);
  // Frustum of regular n-gons: h/3 (A0 + A1 + sqrt(A0 A1)).
  const double k = 0.5 * n * std::sin(2.0 * std::numbers::pi / n);
  const double a0 = k * r0 * r0, a1 = k * r1 * r1;
  EXPECT_NEAR(c.volume, h / 3.0 * (a0 + a1 + std::sqrt(a0 * a1)), 1e-6);
  EXPECT_FALSE(mesh_self_intersects(c.mesh));
}

TEST(StackMesher, ConicalHoleInsideAPlate) {
  const Region wide{rect(-10, -10, 10, 10), ngon({0, 0}, 4, 48, true)};
  const Region narrow{rect(-10, -10, 10, 10), ngon({0, 0}, 3, 48, true)};
  const Checked c = check({{0, 1, wide, narrow}, prism(1, 2, narrow)});
  EXPECT_TRUE(c.manifold);
  EXPECT_EQ(c.components, 1);
  EXPECT_GT(c.volume, 0.0);
  EXPECT_FALSE(mesh_self_intersects(c.mesh));
}

TEST(StackMesher, SolidsTouchingAlongAnEdgeAreNotAManifold) {
  const Checked c = check({prism(0, 2, {rect(0, 0, 10, 10)}), prism(2, 4, {rect(10, 0, 20, 10)})});
  EXPECT_FALSE(c.manifold);
}

TEST(StackMesher, MismatchedTaperIsAnError) {
  auto m = mesh_stack({{0, 1, {rect(0, 0, 1, 1)}, {ngon({0, 0}, 1, 5)}}});
  EXPECT_FALSE(m.has_value());
}

TEST(StackMesher, ManifoldCheckRejectsAnOpenMesh) {
  auto m = mesh_stack({prism(0, 2, {rect(0, 0, 10, 5)})});
  ASSERT_TRUE(m.has_value());
  Mesh open = *m;
  open.triangles.pop_back();
  EXPECT_FALSE(is_closed_manifold(open));
}

// A part turned into its place in the assembly can bring two vertices of its closed mesh
// within float32's resolution of each other (rack-slider's P6 wrote 4 collapsed triangles
// into mechanism.stl): written as is, the triangles on the edge between them collapse.
// Welded as float32, they are dropped and the mesh stays closed.
TEST(StackMesher, VerticesThatMeetAsFloat32AreWeldedAndTheirTrianglesDropped) {
  // A tetrahedron near (100, 100) mm with its edge A-B split 1e-6 mm from A: the faces on
  // that edge are two triangles each.
  const Vec3 a{100, 100, 0}, b{110, 100, 0}, c{100, 110, 0}, d{100, 100, 10};
  const Vec3 m{100.000001, 100, 0};
  Mesh split;
  split.vertices = {a, b, c, d, m};
  // Outward faces of the tetrahedron a b c d: a c b, a b d, a d c, b c d; a-b split by m.
  split.triangles = {{0, 2, 4}, {4, 2, 1}, {0, 4, 3}, {4, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  ASSERT_TRUE(is_closed_manifold(split));
  EXPECT_FALSE(is_closed_manifold_as_float32(split)) << "m and a are one float32 point";
  const Mesh welded = welded_as_float32(split);
  EXPECT_EQ(welded.triangles.size(), 4u);
  EXPECT_TRUE(is_closed_manifold(welded));
  EXPECT_TRUE(is_closed_manifold_as_float32(welded));
  EXPECT_NEAR(mesh_volume(welded), 1000.0 / 6.0, 1e-6);
  // A mesh with nothing to weld comes back as it was.
  const Mesh box = *mesh_stack({prism(0, 2, {rect(0, 0, 10, 5)})});
  EXPECT_EQ(welded_as_float32(box).triangles, box.triangles);
}

// A micro-spike (a difference of many sweeps left it in frogger's chassis at --size-mm 100)
// folds into edges used twice when the mesher snaps. The chassis stage cleans each section at
// 1e-4 mm first (chassis.cpp), and then it closes; the mesher's last resort (the prisms
// closed by a micrometre and made strictly simple) closes it as drawn too.
TEST(StackMesher, AMicroSpikeIsCleanedBeforeMeshing) {
  std::ifstream in(std::string(MECHFAB_SOURCE_DIR) + "/tests/fixtures/chassis_micro_spike.json");
  std::stringstream text;
  text << in.rdbuf();
  const auto doc = nlohmann::json::parse(text.str());
  Region r;
  for (const auto& flat : doc.at("loops")) {
    Loop l;
    for (std::size_t k = 0; k + 1 < flat.size(); k += 2) l.push_back({flat[k].get<double>(), flat[k + 1].get<double>()});
    r.push_back(std::move(l));
  }
  ASSERT_EQ(r.size(), 2u);
  double perimeter = 0.0;
  for (const Loop& l : r)
    for (std::size_t k = 0; k < l.size(); ++k)
      perimeter += std::hypot(l[(k + 1) % l.size()].x - l[k].x, l[(k + 1) % l.size()].y - l[k].y);
  const auto raw = mesh_stack({prism(2.0, 4.4, r)});
  ASSERT_TRUE(raw);
  EXPECT_TRUE(is_closed_manifold(*raw));
  EXPECT_TRUE(is_closed_manifold_as_float32(*raw));
  EXPECT_EQ(mesh_components(*raw), 2);
  // The last resort moves the outline by at most a micrometre: the volume by at most that
  // times the perimeter and the height.
  EXPECT_NEAR(mesh_volume(*raw), 2.4 * region_area(r), 1e-3 * perimeter * 2.4);
  const Region clean = cleaned(r, 1e-4, true);
  // Cleaning moves the outline by at most 1e-4 mm: the area by at most that times the perimeter.
  EXPECT_NEAR(region_area(clean), region_area(r), 1e-4 * perimeter);
  const auto fixed = mesh_stack({prism(2.0, 4.4, clean)});
  ASSERT_TRUE(fixed);
  EXPECT_TRUE(is_closed_manifold(*fixed));
  EXPECT_TRUE(is_closed_manifold_as_float32(*fixed));
  EXPECT_EQ(mesh_components(*fixed), 2);
}

// Two holes that touch at a corner (a union of boundaries that nearly coincide leaves such a
// pinch: rack-pinion's slider at --size-mm 100, where its fin runs along its outline): the
// walls at the shared corner would be used twice, whatever the snap. The mesher's last resort
// bridges the pinch by a micrometre, and the plate closes with the holes' volume taken out.
TEST(StackMesher, HolesTouchingAtACornerMeshClosed) {
  const Region r{rect(0, 0, 10, 10), Loop{{2, 2}, {2, 5}, {5, 5}, {5, 2}}, Loop{{5, 5}, {5, 8}, {8, 8}, {8, 5}}};
  ASSERT_NEAR(region_area(r), 100.0 - 18.0, 1e-12);
  const Checked c = check({prism(0, 2, r)});
  EXPECT_TRUE(c.manifold);
  EXPECT_TRUE(is_closed_manifold_as_float32(c.mesh));
  EXPECT_EQ(c.components, 1);
  EXPECT_NEAR(c.volume, 2.0 * 82.0, 2.0 * 1e-3 * 64.0);  // a micrometre round the 64 mm of boundary
  EXPECT_FALSE(mesh_self_intersects(c.mesh));
}

}  // namespace
}  // namespace mechfab
