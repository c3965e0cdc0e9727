// What the Algodoo reader keeps of each object, measured facts of FORMAT_NOTES.md included.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "mechfab_support/test_support.hpp"

namespace mechfab {
namespace {

using test::scene_of;

TEST(AlgodooScene, BoxCircleAndCommonFields) {
  const Scene s = scene_of(
      "FileInfo -> { title = \"demo\" };\n"
      "Scene.addBox { geomID := 7; body := 3; pos := [1, 2]; angle := 0.5; size := [0.4, 0.2]; collideSet := 5;\n"
      "  heteroCollide := true; glued := false; density := 3; friction := 0.25; restitution := 0.1;\n"
      "  color := [0.5, 0.25, 1, 1] };\n"
      "Scene.addCircle { geomID := 8; body := 0; glued := true; pos := [0, 0]; radius := 0.3 };");
  EXPECT_EQ(s.title, "demo");
  ASSERT_EQ(s.geoms.size(), 2u);
  const Geom& b = s.geoms[0];
  EXPECT_EQ(b.kind, ShapeKind::Box);
  EXPECT_EQ(b.id, 7);
  EXPECT_EQ(b.body, 3);
  EXPECT_EQ(b.size_m, (Vec2{0.4, 0.2}));  // full size, not half
  EXPECT_EQ(b.collide_set, 5u);
  EXPECT_TRUE(b.hetero_collide);
  EXPECT_DOUBLE_EQ(b.density_kg_m2, 3.0);
  EXPECT_DOUBLE_EQ(b.color[2], 1.0);
  const Geom& c = s.geoms[1];
  EXPECT_EQ(c.kind, ShapeKind::Circle);
  EXPECT_TRUE(is_background(c));
  EXPECT_DOUBLE_EQ(c.radius_m, 0.3);
}

TEST(AlgodooScene, PolygonLoopsPolyTransAndOrientation) {
  // A 2x2 square with a CW hole, mirrored by polyTrans [1, 0, 0, -1] and scaled by 0.5.
  const Scene s = scene_of(
      "Scene.addPolygon { geomID := 1; pos := [0, 0]; body := 1;\n"
      "  surfaces := [[[-1, -1], [1, -1], [1, 1], [-1, 1]], [[-0.5, -0.5], [-0.5, 0.5], [0.5, 0.5], [0.5, -0.5]]];\n"
      "  polyTrans := [0.5, 0, 0, -0.5] };");
  const Geom& g = s.geoms.at(0);
  ASSERT_EQ(g.loops_m.size(), 2u);
  EXPECT_DOUBLE_EQ(signed_area(g.loops_m[0]), 1.0);     // scaled to 1x1, re-oriented CCW
  EXPECT_DOUBLE_EQ(signed_area(g.loops_m[1]), -0.25);   // hole stays CW
  for (const Vec2& p : g.loops_m[0]) EXPECT_DOUBLE_EQ(std::fabs(p.x), 0.5);
}

TEST(AlgodooScene, PhunEraVecsAndCollide) {
  const Scene s = scene_of(
      "Scene.addPolygon { geomID = 2; pos = [5, 5]; vecs = [[4, 4], [6, 4], [6, 6], [4, 6]]; collide = false }");
  const Geom& g = s.geoms.at(0);
  EXPECT_EQ(g.collide_set, 0u);
  // World-coordinate outline with pos = centroid: recentred on the local origin.
  EXPECT_EQ(g.loops_m.at(0).at(0), (Vec2{-1, -1}));
  EXPECT_GT(g.body, 0);  // no body id: its own rigid body
}

TEST(AlgodooScene, HingeMotorSignFromCcw) {
  const Scene s = scene_of(
      "Scene.addCircle { geomID := 1; body := 1; pos := [0, 0]; radius := 1 };\n"
      "Scene.addHinge { geom0 := 1; geom1 := 0; geom0pos := [0, 0]; geom1pos := [0, 0]; motor := true;\n"
      "  motorSpeed := 2; ccw := false; motorTorque := 50; impulseLimit := +inf };\n"
      "Scene.addHinge { geom0 := 1; geom1 := 0; geom0pos := [0.5, 0]; geom1pos := [0.5, 0]; motor := true;\n"
      "  motorSpeed := 2; ccw := true };");
  ASSERT_EQ(s.hinges.size(), 2u);
  EXPECT_DOUBLE_EQ(s.hinges[0].motor_speed_rad_s, -2.0);
  EXPECT_DOUBLE_EQ(s.hinges[0].motor_torque_nm, 50.0);
  EXPECT_TRUE(std::isinf(s.hinges[0].impulse_limit));
  EXPECT_DOUBLE_EQ(s.hinges[1].motor_speed_rad_s, 2.0);
  EXPECT_EQ(s.hinges[1].anchor0_m, (Vec2{0.5, 0}));
}

TEST(AlgodooScene, JointToAPlaneBecomesABackgroundJoint) {
  const Scene s = scene_of(
      "Scene.addPlane { geomID := 9; pos := [0, 1]; angle := 0 };\n"
      "Scene.addBox { geomID := 1; body := 1; pos := [0, 0]; size := [1, 1] };\n"
      "Scene.addFixjoint { geom0 := 1; geom1 := 9; geom0pos := [0, 0]; geom1pos := [0.5, 0.25] };");
  ASSERT_EQ(s.fixjoints.size(), 1u);
  EXPECT_EQ(s.fixjoints[0].geom1, kBackgroundGeom);
  EXPECT_EQ(s.fixjoints[0].anchor1_m, (Vec2{0.5, 1.25}));
  ASSERT_EQ(s.planes.size(), 1u);
}

TEST(AlgodooScene, UnsupportedKindsWarnOncePerKind) {
  Diagnostics d;
  auto s = scene_from_thyme(
      "Scene.addSpring { length := 1 };\nScene.addSpring { length := 2 };\nScene.addWater { vecs := [[0, 0]] };\n"
      "Scene.addThruster { force := 1 };\nScene.addLaserPen { geom := 1 };\nScene.addPen { geom := 1 };\n"
      "Scene.addWidget { x := 1 };\nScene.my.v := 1;\nScene.addFrobnicator { x := 1 };\n"
      "Scene.addBox { geomID := 1; pos := [0, 0]; size := [1, 1]; onClick := (e)=>{ e.this.vel = [0, 9] };\n"
      "  update := (e)=>{} };",
      "t.phn", d);
  ASSERT_TRUE(s.has_value()) << to_string(s.error());
  EXPECT_EQ(s->unsupported.at("spring"), 2);
  for (const char* k : {"water", "thruster", "laser", "pen", "widget"}) EXPECT_EQ(s->unsupported.at(k), 1) << k;
  EXPECT_EQ(s->unsupported.at("script"), 2);  // Scene.my.v and the onClick closure; empty update is not one
  // spring, water, thruster, laser, pen, widget, script, unknown kind: one warning each, at
  // the first object of its kind (springs and the attached kinds once the file is read).
  EXPECT_EQ(d.warnings.size(), 8u);
  const auto springs = std::find_if(d.warnings.begin(), d.warnings.end(),
                                    [](const Warning& w) { return w.message.find("2 springs") != std::string::npos; });
  ASSERT_NE(springs, d.warnings.end());
  EXPECT_EQ(springs->location.line, 1);
}

// Springs, thrusters and pens are named with the geoms they act on, and the warning says
// when the motion depends on them (they act on a moving geom).
TEST(AlgodooScene, AttachedObjectsAreNamedWithTheirGeoms) {
  Diagnostics d;
  auto s = scene_from_thyme(
      "Scene.addBox { geomID := 1; body := 0; pos := [0, 0]; size := [1, 1] };\n"
      "Scene.addBox { geomID := 2; body := 2; pos := [2, 0]; angle := 1.5707963; size := [1, 1] };\n"
      "Scene.addLineEndPoint { entityID := 10; geom := 1; relPoint := [0.5, 0] };\n"
      "Scene.addLineEndPoint { entityID := 11; geom := 2; relPoint := [0.5, 0] };\n"
      "Scene.addSpring { lineEndPoint0 := 10; lineEndPoint1 := 11; length := 1 };\n"
      "Scene.addPen { geom := 1; relPoint := [0, 0] };\n"
      "Scene.addThruster { geom := 1; relPoint := [0, 0] };",
      "a.phn", d);
  ASSERT_TRUE(s.has_value()) << to_string(s.error());
  auto find = [&](std::string_view what) -> std::string {
    for (const Warning& w : d.warnings)
      if (w.message.find(what) != std::string::npos) return w.message;
    return "";
  };
  const std::string spring = find("a spring");
  EXPECT_NE(spring.find("between geom 1 at (0.5, 0) m and geom 2 at (2, 0.5) m"), std::string::npos) << spring;
  EXPECT_NE(spring.find("depends on it: it pulls on moving geom 2"), std::string::npos) << spring;
  const std::string pen = find("a pen");
  EXPECT_NE(pen.find("on geom 1 at (0, 0) m; it does not change the motion"), std::string::npos) << pen;
  const std::string thruster = find("a thruster");
  EXPECT_NE(thruster.find("acts on the background only"), std::string::npos) << thruster;
}

TEST(AlgodooScene, WrongValueTypesAreErrorsWithLocation) {
  Diagnostics d;
  auto s = scene_from_thyme("Scene.addBox {\n  geomID := 1;\n  pos := \"here\";\n  size := [1, 1] };", "w.phn", d);
  ASSERT_FALSE(s.has_value());
  EXPECT_EQ(s.error().code, ErrorCode::BadInput);
  EXPECT_EQ(to_string(s.error().location), "w.phn:3:3");
  EXPECT_NE(s.error().message.find("'pos' must be a list of 2 numbers"), std::string::npos);

  s = scene_from_thyme("Scene.addCircle { geomID := 1.5; pos := [0, 0]; radius := 1 };", "w.phn", d);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("'geomid' must be an integer"), std::string::npos) << s.error().message;

  s = scene_from_thyme("Scene.addBox { pos := [0, 0]; size := [1, 1] };", "w.phn", d);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("no geomID"), std::string::npos);
}

TEST(AlgodooScene, SelfCrossingOutlineIsFilledLikeAlgodooWhenOnePiece) {
  // The boundary winds twice around [1,3]^2 and crosses itself at (1, 3); filled with the
  // non-zero rule it is the 4x4 square without the notch [0,1]x[3,4]: one piece of area 15.
  Diagnostics d;
  auto s = scene_from_thyme(
      "Scene.addPolygon { geomID := 1; pos := [0, 0]; surfaces := [[[0, 0], [4, 0], [4, 4], [1, 4], [1, 1], "
      "[3, 1], [3, 3], [0, 3]]] };",
      "x.phn", d);
  ASSERT_TRUE(s.has_value()) << to_string(s.error());
  const bool warned = std::any_of(d.warnings.begin(), d.warnings.end(), [](const Warning& w) {
    return w.message.find("self-intersecting") != std::string::npos;
  });
  EXPECT_TRUE(warned);
  ASSERT_EQ(s->geoms.at(0).loops_m.size(), 1u);
  EXPECT_NEAR(signed_area(s->geoms[0].loops_m[0]), 15.0, 1e-6);
  EXPECT_TRUE(validate_scene(*s).has_value()) << "the resolved outline must validate";
}

TEST(AlgodooScene, BowTieIsRefused) {
  Diagnostics d;
  auto s = scene_from_thyme("Scene.addPolygon { geomID := 1; pos := [0, 0]; surfaces := [[[0, 0], [1, 1], [1, 0], [0, 1]]] };",
                            "bow.phn", d);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("2 pieces"), std::string::npos) << s.error().message;
  EXPECT_EQ(s.error().location.line, 1);
}

}  // namespace
}  // namespace mechfab
