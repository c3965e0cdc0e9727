// The geometry stage on whole examples: closed single solids, clearance over the motion,
// the crankshaft of three-leg, fins on the slider; and on a hand-made part.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <set>

#include "mechfab_support/built_support.hpp"
#include "scenes/hand_scenes.hpp"
#include "mechfab/mesh_io.hpp"
#include "mechfab/stage_io.hpp"

namespace mechfab {
namespace {

using test::box_geom;
using test::Built;

const Built& built(const std::string& name) { return test::built_example(name, test::Through::Geometry); }

const PartSolid& part(const Geometry& g, NodeId n) {
  for (const PartSolid& p : g.parts)
    if (p.node == n) return p;
  throw std::runtime_error("no part " + node_name(n));
}

// Two frames of a scene that does not move: every geom where it was drawn (hand-made
// geometry cases, where only the parts' shapes and joints matter).
Trajectory at_rest(const Scene& scene) {
  Trajectory traj;
  for (const Geom& g : scene.geoms) traj.geoms.push_back(g.id);
  for (int k = 0; k < 2; ++k) {
    traj.frames.push_back(Frame{});
    traj.frames.back().time_s = 0.01 * k;
    for (const Geom& g : scene.geoms) traj.frames.back().poses.push_back(Pose2{g.pos_m.x, g.pos_m.y, g.angle_rad});
  }
  return traj;
}

const char* const kBuildable[] = {"gear-pair.phn", "gear-train.phn", "erase.phn",   "detach.phn",  "wheel.phn",
                                  "three-leg.phn", "rack-slider.phn", "scissor.phn", "eagle.phn", "frogger.phn"};

// Issue 16, item 3: the sweeps (the geometry's and the chassis') run on the machine's
// cores, each on its own, merged in a fixed order: one thread and two give the same solids,
// byte for byte (the dump without its timings, every part's mesh and the chassis').
TEST(Geometry, OneThreadAndTwoGiveTheSameSolids) {
  const auto& s = test::example("gear-train.phn");
  const auto b = test::build_through(s, test::Through::Layout);
  auto solids = [&](unsigned threads) {
    GeometryOptions o = b->options.geometry;
    o.threads = threads;
    Diagnostics d;
    auto g = build_geometry(s.scene, s.trajectory, s.observations, b->layout.orientation, b->layout.layout, o, d);
    if (!g) throw std::runtime_error(to_string(g.error()));
    ChassisOptions co = b->options;
    co.geometry = o;
    auto c = build_chassis(s.scene, s.trajectory, s.observations, b->layout.layout, *g, co, d);
    if (!c) throw std::runtime_error(to_string(c.error()));
    g->sweeps_ms = g->solids_ms = g->meshes_ms = 0.0;
    std::string bytes = geometry_to_json(*g);
    for (const PartSolid& p : g->parts) bytes += stl_binary(p.mesh, p.name);
    return bytes + stl_binary(c->mesh, "chassis");
  };
  const std::string one = solids(1), two = solids(2);
  EXPECT_GT(one.size(), 1000u);
  EXPECT_TRUE(one == two) << "the solids differ between one thread and two";
}

TEST(Geometry, PartWithNothingToCarveIsItsAreaTimesItsHeight) {
  Scene scene;
  Geom box;
  box.id = 5;
  box.kind = ShapeKind::Box;
  box.size_m = {0.10, 0.05};
  box.body = 1;
  box.pos_m = {0.3, 0.2};
  box.angle_rad = 0.4;
  scene.geoms.push_back(box);
  Trajectory traj;
  traj.geoms = {5};
  Frame f;
  f.poses = {Pose2{0.3, 0.2, 0.4}};
  traj.frames = {f};
  Observations obs;
  obs.parts = {5};
  Layout layout;
  layout.intervals[5] = {1, 2};
  GeometryOptions o;
  o.scale_mm_per_m = 100.0;  // 10 mm x 5 mm
  Diagnostics d;
  auto g = build_geometry(scene, traj, obs, Orientation{}, layout, o, d);
  ASSERT_TRUE(g.has_value()) << g.error().message;
  const PartSolid& p = part(*g, 5);
  const double height = level_top_mm(2, o) - level_bottom_mm(1, o);
  EXPECT_NEAR(height, 2 * 2.0 + 0.4, 1e-12);
  EXPECT_NEAR(p.volume_mm3, 50.0 * height, 1e-6);
  EXPECT_TRUE(p.closed_manifold);
  EXPECT_EQ(p.components, 1);
  EXPECT_TRUE(p.problems.empty());
}

// Every part in one piece with no problem (each named when not).
void expect_whole_and_printable(const Geometry& g) {
  for (const PartSolid& p : g.parts) {
    EXPECT_TRUE(p.problems.empty()) << p.name << ": " << (p.problems.empty() ? "" : p.problems[0]);
    EXPECT_EQ(p.components, 1) << p.name;
  }
}

// Rigid partners fused by the layout (RuleKind::Fuse) print as one solid: on common levels
// the one on fewer levels gives way to the other's outline (faces touch), a partner wholly
// inside another there is printed as part of it, and one on the level above is bridged.
// One Algodoo body of four geoms: a bar 5 on levels 0-1, a crossing bar 6 on level 1, a
// small block 7 inside 5 on level 0, and a plate 8 on level 2 over 5's end.
TEST(Geometry, FusedRigidPartnersPrintAsOneSolid) {
  Scene scene;
  auto box = [&](GeomId id, Vec2 size_m, Vec2 pos_m) { scene.geoms.push_back(box_geom(id, size_m, pos_m, 40)); };
  box(5, {0.040, 0.008}, {0.0, 0.0});
  box(6, {0.008, 0.040}, {0.0, 0.0});
  box(7, {0.004, 0.004}, {-0.012, 0.0});
  box(8, {0.010, 0.010}, {0.018, 0.0});
  Trajectory traj;
  traj.geoms = {5, 6, 7, 8};
  for (int k = 0; k <= 10; ++k) {
    traj.frames.push_back(Frame{});
    traj.frames.back().time_s = 0.01 * k;
    traj.frames.back().poses = {Pose2{0, 0, 0}, Pose2{0, 0, 0}, Pose2{-0.012, 0, 0}, Pose2{0.018, 0, 0}};
  }
  Observations obs;
  obs.parts = {5, 6, 7, 8};
  obs.joints = {{5, 6, 0}, {5, 7, 0}, {5, 8, 0}};
  obs.overlaps = obs.joints;
  obs.rigid = obs.joints;
  Orientation orient;
  orient.nodes = {5, 6, 7, 8};
  for (const NodeId n : {6, 7, 8}) orient.rules.push_back(Rule{RuleKind::Fuse, 5, n, "test", false, 0});
  Layout layout;
  layout.intervals = {{5, {0, 1}}, {6, {1, 1}}, {7, {0, 0}}, {8, {2, 2}}};
  layout.objective = 1;
  ASSERT_FALSE(check_layout(orient, layout).has_value());
  GeometryOptions o;
  o.scale_mm_per_m = 1000.0;
  Diagnostics d;
  auto g = build_geometry(scene, traj, obs, orient, layout, o, d);
  ASSERT_TRUE(g.has_value()) << g.error().message;
  for (const PartSolid& p : g->parts) EXPECT_TRUE(p.problems.empty()) << p.name << ": " << p.problems.front();
  EXPECT_EQ(part(*g, 7).absorbed_into, 5) << "7 lies inside 5 at its level";
  // 6 gives way to 5 on level 1: its two arms beside the bar, the bar's width cut out.
  EXPECT_NEAR(part(*g, 6).volume_mm3, (40.0 - 8.0) * 8.0 * o.thickness_mm, 1.0);
  EXPECT_NEAR(part(*g, 5).volume_mm3, 40.0 * 8.0 * (2 * o.thickness_mm + o.spacing_mm), 1.0);
  // The body prints as one connected solid (8 bridged down onto 5 across the gap).
  VerifyOptions vo;
  vo.geometry = o;
  auto v = verify(scene, traj, obs, *g, nullptr, vo);
  ASSERT_TRUE(v.has_value()) << v.error().message;
  EXPECT_EQ(v->bodies_in_pieces, 0);
  EXPECT_EQ(v->collisions, 0);
}

// Three parts on one pin, drawn as two hinges on one spot (A-C and B-C), with A including
// B and B including C: A's pin is the axle of both. It goes through a hole in C and one in
// B over their levels, so that it reaches A's own material at the levels below and above
// them. Scissor_Mechanism.phz's sliders got the pin over the middle bar's level only (an
// island inside the other bar's sweep: "carving splits it into 2 pieces"), and the bar B
// that had owned the second hinge got neither a pin nor a hole.
TEST(Geometry, ThreePartsOnOnePinTurnOnTheIncludersAxle) {
  // B's hinge with C 0.2 mm off C's with A.
  const test::HandScene hand = test::three_parts_on_one_pin(0.012, 0.0002, 60);
  const Scene& scene = hand.scene;
  const Trajectory& traj = hand.trajectory;
  const Observations& obs = hand.observations;
  GeometryOptions o;
  o.scale_mm_per_m = 1000.0;
  Diagnostics d;
  auto g = build_geometry(scene, traj, obs, hand.orientation, hand.layout, o, d);
  ASSERT_TRUE(g.has_value()) << g.error().message;
  expect_whole_and_printable(*g);
  // One pin, A's, at A's hinge point, through C and through B.
  ASSERT_EQ(g->joints.size(), 2u);
  std::set<NodeId> through;
  for (const BuiltJoint& j : g->joints) {
    EXPECT_EQ(j.kind, JointKind::IncludedHinge);
    EXPECT_EQ(j.owner, 5);
    EXPECT_NEAR(j.world_mm.x, 0.0, 1e-9);
    EXPECT_NEAR(j.world_mm.y, 0.0, 1e-9);
    through.insert(j.other);
  }
  EXPECT_EQ(through, (std::set<NodeId>{6, 7}));
  // A's pin stands at every level between its caps: B's levels included.
  const PartSolid& a = part(*g, 5);
  const double r = 0.5 * o.axle_mm;
  for (int level = 1; level <= 3; ++level) {
    const double z = 0.5 * (level_bottom_mm(level, o) + level_top_mm(level, o));
    const Slab* s = nullptr;
    for (const Slab& x : a.slabs)
      if (z > x.z0_mm && z < x.z1_mm) s = &x;
    ASSERT_NE(s, nullptr) << level;
    EXPECT_LT(region_area(difference(Region{circle({0, 0}, 0.95 * r, 32)}, s->bottom)), 1e-6) << level;
  }
  // And verified over the motion: every hinge held, nothing colliding.
  VerifyOptions vo;
  vo.geometry = o;
  auto v = verify(scene, traj, obs, *g, nullptr, vo);
  ASSERT_TRUE(v.has_value()) << v.error().message;
  for (const HingeCheck& h : v->hinges) EXPECT_TRUE(h.ok()) << node_name(h.other) << " on " << node_name(h.owner);
  EXPECT_EQ(v->collisions, 0);
}

// A part's end cut off by another part's path, so small that nothing holds it (no other
// level, no axle, no partner): a crumb, cut off, not "carving splits it into 2 pieces".
// jansen-leg's P10 kept two such grains (0.5 and 0.8 mm²) beside a pin.
TEST(Geometry, ACrumbThatCarvingLeavesApartIsCutOff) {
  Scene scene;
  Geom bar;  // 20 x 1.2 mm, along x
  bar.id = 5, bar.kind = ShapeKind::Box, bar.size_m = {0.020, 0.0012}, bar.body = 5;
  Geom pusher = bar;  // 0.4 x 3 mm, crossing the bar 8 mm from its centre
  pusher.id = 6, pusher.size_m = {0.0004, 0.003}, pusher.body = 6, pusher.pos_m = {0.008, -0.004};
  scene.geoms = {bar, pusher};
  Trajectory traj;
  traj.geoms = {5, 6};
  for (int k = 0; k <= 80; ++k) {
    traj.frames.push_back(Frame{});
    traj.frames.back().time_s = 0.01 * k;
    traj.frames.back().poses = {Pose2{0, 0, 0}, Pose2{0.008, -0.004 + 0.0001 * k, 0}};
  }
  Observations obs;
  obs.parts = {5, 6};
  obs.contacts = {{5, 6, 0}};
  Layout layout;
  layout.intervals = {{5, {1, 1}}, {6, {1, 1}}};
  GeometryOptions o;
  o.scale_mm_per_m = 1000.0;
  Diagnostics d;
  auto g = build_geometry(scene, traj, obs, Orientation{}, layout, o, d);
  ASSERT_TRUE(g.has_value()) << g.error().message;
  const PartSolid& p = part(*g, 5);
  EXPECT_TRUE(p.problems.empty()) << (p.problems.empty() ? "" : p.problems[0]);
  EXPECT_EQ(p.components, 1);
  ASSERT_FALSE(p.slabs.empty());
  const Box2 kept = bounds(p.slabs.front().bottom);
  EXPECT_NEAR(kept.min.x, -10.0, 1e-3);  // the bar itself stays
  EXPECT_LT(kept.max.x, 8.0);            // the end past the path is gone
}

// A bar drawn 0.5 mm wide (thinner than --min-wall-mm 0.8) with a long part sliding 0.75 mm
// above it, on the same level, and, when `both_sides`, another one 0.75 mm below it: just
// clear of the bar once dilated by the clearance and the sweep's allowance (0.71 mm).
struct ThinBar {
  Scene scene;
  Trajectory traj;
  Observations obs;
  Layout layout;
  GeometryOptions o;
  explicit ThinBar(bool both_sides) {
    Geom bar;  // 20 x 0.5 mm, along x
    bar.id = 5, bar.kind = ShapeKind::Box, bar.size_m = {0.020, 0.0005}, bar.body = 5;
    Geom above = bar;  // 30 x 3 mm, its lower edge 0.75 mm above the bar's upper one
    above.id = 6, above.size_m = {0.030, 0.003}, above.body = 6, above.pos_m = {0.0, 0.00025 + 0.00075 + 0.0015};
    Geom below = above;
    below.id = 7, below.body = 7, below.pos_m = {0.0, -above.pos_m.y};
    scene.geoms = {bar, above};
    traj.geoms = {5, 6};
    obs.parts = {5, 6};
    layout.intervals = {{5, {1, 1}}, {6, {1, 1}}};
    if (both_sides) {
      scene.geoms.push_back(below);
      traj.geoms.push_back(7);
      obs.parts.push_back(7);
      layout.intervals[7] = {1, 1};
    }
    for (int k = 0; k <= 40; ++k) {  // the sliders go 2 mm along the bar and back
      const double x = 0.002 * std::sin(2.0 * std::numbers::pi * k / 40.0);
      traj.frames.push_back(Frame{});
      traj.frames.back().time_s = 0.01 * k;
      traj.frames.back().poses = {Pose2{0, 0, 0}, Pose2{x, above.pos_m.y, 0}};
      if (both_sides) traj.frames.back().poses.push_back(Pose2{x, below.pos_m.y, 0});
    }
    o.scale_mm_per_m = 1000.0;
  }
};

// Item 2 of issue 14: a wall drawn thinner than a wall is grown into the free space the
// motion leaves beside it (here only below it), and says so; the slider above keeps its
// clearance in every frame.
TEST(Geometry, AWallDrawnThinIsThickenedIntoTheFreeSpaceBesideIt) {
  ThinBar t(false);
  Diagnostics d;
  auto g = build_geometry(t.scene, t.traj, t.obs, Orientation{}, t.layout, t.o, d);
  ASSERT_TRUE(g.has_value()) << g.error().message;
  const PartSolid& p = part(*g, 5);
  EXPECT_TRUE(p.problems.empty()) << (p.problems.empty() ? "" : p.problems[0]);
  ASSERT_EQ(p.thickened.size(), 1u);
  EXPECT_NEAR(p.thickened[0].thinnest_mm, 0.5, 0.01);
  EXPECT_NEAR(p.thickened[0].z0_mm, level_bottom_mm(1, t.o), 1e-9);
  EXPECT_NEAR(p.thickened[0].z1_mm, level_top_mm(1, t.o), 1e-9);
  ASSERT_EQ(p.slabs.size(), 1u);
  const Region& bar = p.slabs[0].bottom;
  // No feature thinner than a wall is left (the verification's test) ...
  EXPECT_FALSE(has_feature_thinner_than(bar, t.o.min_wall_mm - 0.01, 0.75 * t.o.min_wall_mm * t.o.min_wall_mm));
  // ... it grew downwards only, away from the slider ...
  const Box2 b = bounds(bar);
  EXPECT_LT(b.max.y, 0.25 + 0.75 - t.o.clearance_mm - sweep_allowance_mm(t.o) + 1e-3);
  EXPECT_LT(b.min.y, 0.25 - t.o.min_wall_mm);
  EXPECT_NEAR(p.thickened[0].grown_mm, -0.25 - b.min.y, 0.02);
  EXPECT_NEAR(p.thickened[0].added_mm2, region_area(bar) - 20.0 * 0.5, 1e-6);
  // ... and the slider passes it with the clearance in every frame.
  const PartSolid& slider = part(*g, 6);
  for (const Frame& f : t.traj.frames) {
    const Pose2 at{1000.0 * f.poses[1].x_m, 1000.0 * f.poses[1].y_m, 0.0};
    const Region placed = transformed(slider.slabs[0].bottom, at);
    EXPECT_LT(region_area(intersection(offset(bar, t.o.clearance_mm - 0.01, 0.01), placed)), 1e-9) << f.time_s;
  }
  EXPECT_TRUE(std::any_of(g->warnings.begin(), g->warnings.end(),
                          [](const std::string& w) { return w.find("P5 had features thinner") != std::string::npos; }));
}

// With a slider on each side, 0.75 mm off, there is no room: the bar stays as drawn and the
// wall check refuses it (the refusal's advice says the fix).
TEST(Geometry, AWallDrawnThinWithNoRoomBesideItStaysAndIsRefused) {
  ThinBar t(true);
  Diagnostics d;
  auto g = build_geometry(t.scene, t.traj, t.obs, Orientation{}, t.layout, t.o, d);
  ASSERT_TRUE(g.has_value()) << g.error().message;
  const PartSolid& p = part(*g, 5);
  EXPECT_TRUE(p.thickened.empty());
  ASSERT_EQ(p.problems.size(), 1u);
  EXPECT_NE(p.problems[0].find("a wall thinner than 0.8 mm"), std::string::npos) << p.problems[0];
  EXPECT_NEAR(p.min_wall_mm, 0.5, 0.01);
  EXPECT_NEAR(region_area(p.slabs.at(0).bottom), 20.0 * 0.5, 1e-6);
}

// Issue 14, item 5: two layered hinges on one lower part, 2.6 mm apart, each cut a conical
// hole for its pin's head: the cones (8 mm across at the bottom) overlap, their loops crossed
// and the part's mesh did not close (See-Saw_vs._Gears' P53, P58, P59). Now the second cone
// is not cut, the mesh closes, and the part is refused naming the cause and the fix.
TEST(Geometry, TwoConicalHolesThatOverlapAreRefusedNotMeshedOpen) {
  Scene scene;
  Geom base;  // 40 x 12 mm
  base.id = 5, base.kind = ShapeKind::Box, base.size_m = {0.040, 0.012}, base.body = 5;
  Geom left = base, right = base;  // 20 x 6 mm bars, each hinged to the base at its inner end
  left.id = 6, left.body = 6, left.size_m = {0.020, 0.006}, left.pos_m = {-0.0113, 0.0};
  right.id = 7, right.body = 7, right.size_m = {0.020, 0.006}, right.pos_m = {0.0113, 0.0};
  scene.geoms = {base, left, right};
  scene.hinges.resize(2);
  scene.hinges[0].geom0 = 6, scene.hinges[0].geom1 = 5, scene.hinges[0].anchor0_m = {0.010, 0};
  scene.hinges[0].anchor1_m = {-0.0013, 0};
  scene.hinges[1].geom0 = 7, scene.hinges[1].geom1 = 5, scene.hinges[1].anchor0_m = {-0.010, 0};
  scene.hinges[1].anchor1_m = {0.0013, 0};
  const Trajectory traj = at_rest(scene);
  Observations obs;
  obs.parts = {5, 6, 7};
  obs.joints = {{5, 6, 0}, {5, 7, 0}};
  Orientation orient;
  orient.nodes = {5, 6, 7};
  orient.rules = {Rule{RuleKind::LayerHinge, 5, 6, "test", false, 0}, Rule{RuleKind::LayerHinge, 5, 7, "test", false, 0}};
  Layout layout;
  layout.intervals = {{5, {1, 1}}, {6, {2, 2}}, {7, {2, 2}}};
  GeometryOptions o;
  o.scale_mm_per_m = 1000.0;
  Diagnostics d;
  auto g = build_geometry(scene, traj, obs, orient, layout, o, d);
  ASSERT_TRUE(g.has_value()) << g.error().message;
  const PartSolid& p = part(*g, 5);
  EXPECT_TRUE(p.closed_manifold);
  ASSERT_FALSE(p.problems.empty());
  EXPECT_TRUE(std::any_of(p.problems.begin(), p.problems.end(), [](const std::string& w) {
    return w.find("two joints 2.6 mm apart have conical ends") != std::string::npos &&
           w.find("move the joints apart in Algodoo") != std::string::npos;
  })) << p.problems[0];
}

// A bar hinged to two parts at points 4 mm apart (both include it): with 5 mm axles its two
// holes (3.1 mm each) cut into each other. Refused with the fix, and with the thinner axle
// it names the two fit.
TEST(Geometry, TwoJointsTooCloseForTheAxleAreRefusedWithTheAxleThatFits) {
  auto run = [](double axle_mm) {
    Scene scene;
    Geom a, bar, c;
    a.id = 5, a.kind = ShapeKind::Box, a.size_m = {0.020, 0.012}, a.pos_m = {-0.008, 0.0}, a.body = 5;
    bar.id = 6, bar.kind = ShapeKind::Box, bar.size_m = {0.030, 0.008}, bar.pos_m = {0.002, 0.0}, bar.body = 6;
    c.id = 7, c.kind = ShapeKind::Box, c.size_m = {0.020, 0.012}, c.pos_m = {0.012, 0.0}, c.body = 7;
    scene.geoms = {a, bar, c};
    scene.hinges.resize(2);
    scene.hinges[0].geom0 = 6, scene.hinges[0].geom1 = 5, scene.hinges[0].anchor0_m = {-0.002, 0};
    scene.hinges[0].anchor1_m = {0.008, 0};
    scene.hinges[1].geom0 = 6, scene.hinges[1].geom1 = 7, scene.hinges[1].anchor0_m = {0.002, 0};
    scene.hinges[1].anchor1_m = {-0.008, 0};
    const Trajectory traj = at_rest(scene);
    Observations obs;
    obs.parts = {5, 6, 7};
    obs.joints = {{5, 6, 0}, {6, 7, 0}};
    obs.overlaps = {{5, 6, 0}, {6, 7, 0}};
    Orientation orient;
    orient.nodes = {5, 6, 7};
    orient.rules = {Rule{RuleKind::Include, 5, 6, "test", false, 0}, Rule{RuleKind::Include, 7, 6, "test", false, 0}};
    Layout layout;
    layout.intervals = {{5, {0, 2}}, {6, {1, 1}}, {7, {0, 2}}};
    GeometryOptions o;
    o.scale_mm_per_m = 1000.0;
    o.axle_mm = axle_mm;
    Diagnostics d;
    auto g = build_geometry(scene, traj, obs, orient, layout, o, d);
    if (!g) throw std::runtime_error(g.error().message);
    return part(*g, 6).problems;
  };
  const std::vector<std::string> wide = run(5.0);
  const auto crowded = std::find_if(wide.begin(), wide.end(), [](const std::string& w) {
    return w.find("its joints with P5 and P7 are 4.0 mm apart, too close for 5.0 mm axles") != std::string::npos;
  });
  ASSERT_NE(crowded, wide.end()) << (wide.empty() ? std::string("no problem") : wide.front());
  EXPECT_NE(crowded->find("move them apart in Algodoo, or build with --axle-mm "), std::string::npos) << *crowded;
  const double fits = std::stod(crowded->substr(crowded->find("--axle-mm ") + 10));
  EXPECT_GE(fits, 1.5);
  EXPECT_LE(fits, 4.0 - 0.8 - 2 * 0.4 + 1e-9) << "two holes of axle + 2 x clearance and a wall in 4 mm";
  const std::vector<std::string> thin = run(fits);
  EXPECT_TRUE(std::none_of(thin.begin(), thin.end(), [](const std::string& w) { return w.find("too close") != std::string::npos; }))
      << thin.front();
}

// A layered pin's cone needs room in the part at the end of the stack it points to. Here
// the lower part, a bar, is cut back beside the pin by the path of a block at its level, so
// the cone at its bottom would not be inside it: the pin is turned, owned by the bar and
// pointing up, with its cone in a conical hole at the top of the wide disc above. Without
// the block the pin points down as before. Either way the hinge verifies as held.
TEST(Geometry, ALayeredPinTurnsUpWhenTheLowerPartHasNoRoomForItsCone) {
  auto run = [](bool block) {
    Scene scene;
    Geom disc, bar, cube;
    disc.id = 5, disc.kind = ShapeKind::Circle, disc.radius_m = 0.015, disc.body = 5;
    bar.id = 6, bar.kind = ShapeKind::Box, bar.size_m = {0.030, 0.005}, bar.pos_m = {0.0125, 0.0}, bar.body = 6;
    cube.id = 7, cube.kind = ShapeKind::Box, cube.size_m = {0.006, 0.006}, cube.pos_m = {0.0, 0.0069}, cube.body = 7;
    scene.geoms = {disc, bar};
    if (block) scene.geoms.push_back(cube);  // its edge 3.9 mm from the pin: the cone's hole reaches 4.07 mm
    scene.hinges.resize(1);
    scene.hinges[0].geom0 = 6, scene.hinges[0].geom1 = 5, scene.hinges[0].anchor0_m = {-0.0125, 0};
    const Trajectory traj = at_rest(scene);
    Observations obs;
    obs.parts = {5, 6};
    obs.joints = {{5, 6, 0}};
    obs.overlaps = {{5, 6, 0}};
    Orientation orient;
    orient.nodes = {5, 6};
    orient.rules = {Rule{RuleKind::LayerHinge, 5, 6, "test", false, 0}};
    Layout layout;
    layout.intervals = {{5, {2, 2}}, {6, {1, 1}}};
    if (block) {
      obs.parts.push_back(7);
      obs.contacts = {{6, 7, 0}};
      orient.nodes.push_back(7);
      orient.rules.push_back(Rule{RuleKind::Interact, 6, 7, "test", false, 0});
      layout.intervals[7] = {1, 1};
    }
    GeometryOptions o;
    o.scale_mm_per_m = 1000.0;
    Diagnostics d;
    auto g = build_geometry(scene, traj, obs, orient, layout, o, d);
    if (!g) throw std::runtime_error(g.error().message);
    VerifyOptions vo;
    vo.geometry = o;
    auto v = verify(scene, traj, obs, *g, nullptr, vo);
    if (!v) throw std::runtime_error(v.error().message);
    return std::pair{std::move(*g), std::move(*v)};
  };
  const GeometryOptions o;
  for (const bool block : {false, true}) {
    SCOPED_TRACE(block ? "a block beside the pin, at the bar's level" : "nothing beside the pin");
    const auto [g, v] = run(block);
    for (const PartSolid& p : g.parts) EXPECT_TRUE(p.problems.empty()) << p.name << ": " << p.problems.front();
    const auto j = std::find_if(g.joints.begin(), g.joints.end(), [](const BuiltJoint& x) { return x.kind == JointKind::LayeredHinge; });
    ASSERT_NE(j, g.joints.end());
    if (block) {  // up from the bar's top through the disc to the disc's top
      EXPECT_EQ(j->owner, 6);
      EXPECT_EQ(j->other, 5);
      EXPECT_NEAR(j->z0_mm, level_top_mm(1, o), 1e-9);
      EXPECT_NEAR(j->z1_mm, level_top_mm(2, o), 1e-9);
    } else {  // down from the disc's bottom through the bar to the bar's bottom
      EXPECT_EQ(j->owner, 5);
      EXPECT_EQ(j->other, 6);
      EXPECT_NEAR(j->z0_mm, level_bottom_mm(1, o), 1e-9);
      EXPECT_NEAR(j->z1_mm, level_bottom_mm(2, o), 1e-9);
    }
    const auto h = std::find_if(v.hinges.begin(), v.hinges.end(), [](const HingeCheck& x) { return x.kind == JointKind::LayeredHinge; });
    ASSERT_NE(h, v.hinges.end());
    EXPECT_TRUE(h->axle);
    EXPECT_TRUE(h->attached);
    EXPECT_TRUE(h->hole_clear);
    EXPECT_EQ(h->steep_faces, 0);
    EXPECT_GT(h->cone_faces, 0) << "the axle's head holds it along z";
    EXPECT_TRUE(h->ok());
  }
}

// A bar hinged to the background at two points 4 mm apart: its two holes crowd each other,
// and the refusal says "its two joints with chassis" (it said "joints with chassis and
// chassis").
TEST(Geometry, TwoBackgroundJointsTooCloseAreTheTwoJointsWithTheChassis) {
  Scene scene;
  scene.geoms.resize(1);
  scene.geoms[0].id = 6, scene.geoms[0].kind = ShapeKind::Box, scene.geoms[0].size_m = {0.030, 0.010};
  scene.geoms[0].body = 6;
  scene.hinges.resize(2);
  scene.hinges[0].geom0 = 6, scene.hinges[0].geom1 = 0, scene.hinges[0].anchor0_m = {-0.002, 0}, scene.hinges[0].anchor1_m = {-0.002, 0};
  scene.hinges[1].geom0 = 6, scene.hinges[1].geom1 = 0, scene.hinges[1].anchor0_m = {0.002, 0}, scene.hinges[1].anchor1_m = {0.002, 0};
  const Trajectory traj = at_rest(scene);
  Observations obs;
  obs.parts = {6};
  obs.joints = {{kChassisNode, 6, 0}};
  obs.overlaps = {{kChassisNode, 6, 0}};
  Orientation orient;
  orient.nodes = {kChassisNode, 6};
  orient.rules = {Rule{RuleKind::Include, kChassisNode, 6, "test", false, 0}};
  Layout layout;
  layout.intervals = {{kChassisNode, {0, 2}}, {6, {1, 1}}};
  GeometryOptions o;
  o.scale_mm_per_m = 1000.0;
  Diagnostics d;
  auto g = build_geometry(scene, traj, obs, orient, layout, o, d);
  ASSERT_TRUE(g.has_value()) << g.error().message;
  const std::vector<std::string>& problems = part(*g, 6).problems;
  EXPECT_TRUE(std::any_of(problems.begin(), problems.end(), [](const std::string& w) {
    return w.starts_with("its two joints with chassis are 4.0 mm apart, too close for 5.0 mm axles");
  })) << (problems.empty() ? std::string("no problem") : problems.front());
}

// A ratchet wheel and its lever on one background axle, also hinged to each other there,
// on adjacent levels: both turn on the chassis' axle through a hole each. A layered pin of
// the upper one stood where the chassis' axle is, cut by its hole into a loose disc
// (Shitty_Ratchet_Gear.phz's wheel P130, once laid out apart from its lever P25603).
TEST(Geometry, PartsLayeredOnOneBackgroundAxleBothTurnOnIt) {
  Scene scene;
  scene.geoms.resize(2);
  scene.geoms[0].id = 5, scene.geoms[0].kind = ShapeKind::Circle, scene.geoms[0].radius_m = 0.015, scene.geoms[0].body = 5;
  scene.geoms[1].id = 6, scene.geoms[1].kind = ShapeKind::Box, scene.geoms[1].size_m = {0.030, 0.008};
  scene.geoms[1].body = 6, scene.geoms[1].pos_m = {0.010, 0.0};
  scene.hinges.resize(3);
  scene.hinges[0].geom0 = 5, scene.hinges[0].geom1 = 0, scene.hinges[0].anchor0_m = {0, 0}, scene.hinges[0].anchor1_m = {0, 0};
  scene.hinges[1].geom0 = 6, scene.hinges[1].geom1 = 0, scene.hinges[1].anchor0_m = {-0.010, 0}, scene.hinges[1].anchor1_m = {0, 0};
  scene.hinges[2].geom0 = 5, scene.hinges[2].geom1 = 6, scene.hinges[2].anchor0_m = {0, 0}, scene.hinges[2].anchor1_m = {-0.010, 0};
  Trajectory traj;
  traj.geoms = {5, 6};
  for (int k = 0; k <= 60; ++k) {
    const double a = 0.1 * k, b = 0.3 * std::sin(0.2 * k);
    traj.frames.push_back(Frame{});
    traj.frames.back().time_s = 0.01 * k;
    traj.frames.back().poses = {Pose2{0, 0, a}, Pose2{0.010 * std::cos(b), 0.010 * std::sin(b), b}};
  }
  Observations obs;
  obs.parts = {5, 6};
  obs.joints = {{kChassisNode, 5, 0}, {kChassisNode, 6, 0}, {5, 6, 0}};
  obs.overlaps = {{kChassisNode, 5, 0}, {kChassisNode, 6, 0}, {5, 6, 0}};
  Orientation orient;
  orient.nodes = {kChassisNode, 5, 6};
  orient.rules = {Rule{RuleKind::Include, kChassisNode, 5, "test", false, 0},
                  Rule{RuleKind::Include, kChassisNode, 6, "test", false, 0},
                  Rule{RuleKind::LayerHinge, 5, 6, "test", false, 0}};
  Layout layout;
  layout.intervals = {{kChassisNode, {0, 3}}, {5, {2, 2}}, {6, {1, 1}}};
  GeometryOptions o;
  o.scale_mm_per_m = 1000.0;
  Diagnostics d;
  auto g = build_geometry(scene, traj, obs, orient, layout, o, d);
  ASSERT_TRUE(g.has_value()) << g.error().message;
  expect_whole_and_printable(*g);
  std::set<NodeId> on_axle;
  for (const BuiltJoint& j : g->joints) {
    EXPECT_EQ(j.kind, JointKind::Background) << node_name(j.owner) << " " << node_name(j.other);
    on_axle.insert(j.other);
  }
  EXPECT_EQ(on_axle, (std::set<NodeId>{5, 6}));
  // With the wheel including the lever instead, the lever's path sweeps the wheel's middle
  // level away: split, and the lever's path is named as the cause, over that level, with
  // the frames it crosses the wheel in.
  orient.rules[2] = Rule{RuleKind::Include, 5, 6, "test", false, 0};
  layout.intervals = {{kChassisNode, {0, 4}}, {5, {1, 3}}, {6, {2, 2}}};
  auto split = build_geometry(scene, traj, obs, orient, layout, o, d);
  ASSERT_TRUE(split.has_value()) << split.error().message;
  const PartSolid& wheel = part(*split, 5);
  EXPECT_EQ(wheel.components, 2);
  ASSERT_EQ(wheel.split_by.size(), 1u);
  const SplitCause& c = wheel.split_by[0];
  EXPECT_EQ(c.by, 6);
  EXPECT_TRUE(c.included);
  EXPECT_NEAR(c.z0_mm, level_bottom_mm(2, o), 1e-9);
  EXPECT_NEAR(c.z1_mm, level_top_mm(2, o), 1e-9);
  EXPECT_EQ(c.first_frame, 0);
  EXPECT_EQ(c.last_frame, 60);
  ASSERT_FALSE(wheel.problems.empty());
  EXPECT_NE(wheel.problems[0].find("the path of P6 cuts it at z = "), std::string::npos) << wheel.problems[0];
}

// A hinged pair whose joint the simulation stretches (the anchors 1 mm apart under load):
// printed, the part turns about the pin, so the includer is carved by the sweep pinned at
// the hinge, as the verification replays the pair. Carved at the stretched poses instead,
// the cut was 1 mm off where the verification looked (Scissor_Mechanism.phz: 0.248 mm).
TEST(Geometry, AStretchedJointIsCarvedAsTheVerificationReplaysIt) {
  Scene scene;
  scene.geoms.resize(2);
  scene.geoms[0].id = 5, scene.geoms[0].kind = ShapeKind::Box, scene.geoms[0].size_m = {0.040, 0.012};
  scene.geoms[0].body = 5;
  scene.geoms[1].id = 6, scene.geoms[1].kind = ShapeKind::Box, scene.geoms[1].size_m = {0.020, 0.004};
  scene.geoms[1].body = 6, scene.geoms[1].pos_m = {0.008, 0.0};
  scene.hinges.resize(1);
  scene.hinges[0].geom0 = 5, scene.hinges[0].geom1 = 6, scene.hinges[0].anchor0_m = {0, 0};
  scene.hinges[0].anchor1_m = {-0.008, 0};
  Trajectory traj;
  traj.geoms = {5, 6};
  for (int k = 0; k <= 120; ++k) {
    const double a = 0.6 * std::sin(0.1 * k), drift_m = 0.001 * std::min(1.0, k / 20.0);  // up to 1 mm
    traj.frames.push_back(Frame{});
    traj.frames.back().time_s = 0.01 * k;
    traj.frames.back().poses = {Pose2{0, 0, 0}, Pose2{0.008 * std::cos(a), 0.008 * std::sin(a) + drift_m, a}};
  }
  Observations obs;
  obs.parts = {5, 6};
  obs.joints = {{5, 6, 0}};
  obs.overlaps = {{5, 6, 0}};
  Orientation orient;
  orient.nodes = {5, 6};
  orient.rules = {Rule{RuleKind::Include, 5, 6, "test", false, 0}};
  Layout layout;
  layout.intervals = {{5, {0, 2}}, {6, {1, 1}}};
  GeometryOptions o;
  o.scale_mm_per_m = 1000.0;
  Diagnostics d;
  auto g = build_geometry(scene, traj, obs, orient, layout, o, d);
  ASSERT_TRUE(g.has_value()) << g.error().message;
  for (const PartSolid& p : g->parts) EXPECT_TRUE(p.problems.empty()) << p.name << ": " << (p.problems.empty() ? "" : p.problems[0]);
  VerifyOptions vo;
  vo.geometry = o;
  auto v = verify(scene, traj, obs, *g, nullptr, vo);
  ASSERT_TRUE(v.has_value()) << v.error().message;
  EXPECT_TRUE(v->ok()) << (v->failures.empty() ? "" : v->failures[0]);
  EXPECT_GE(v->min_clearance_mm, o.clearance_mm - vo.clearance_tolerance_mm);
}

bool rigid(const Scene& scene, NodeId a, NodeId b);

TEST(Geometry, EveryExampleGivesClosedSingleSolids) {
  for (const char* name : kBuildable) {
    const Built& b = built(name);
    const Geometry& g = b.geometry;
    ASSERT_FALSE(g.parts.empty()) << name;
    for (const PartSolid& p : g.parts) {
      EXPECT_TRUE(p.problems.empty()) << name << " " << p.name << ": " << (p.problems.empty() ? "" : p.problems[0]);
      if (p.absorbed_into != 0) continue;
      EXPECT_TRUE(p.closed_manifold) << name << " " << p.name;
      // A part inside a rigid partner is cut by it: its pieces each touch that partner.
      const bool fused = std::any_of(b.layout.orientation.rules.begin(), b.layout.orientation.rules.end(),
                                     [&](const Rule& r) {
                                       return r.kind == RuleKind::Include && r.b == p.node && r.a != kChassisNode &&
                                              rigid(test::example(name).scene, r.a, r.b);
                                     });
      if (fused) {
        EXPECT_GE(p.components, 1) << name << " " << p.name;
      } else {
        EXPECT_EQ(p.components, 1) << name << " " << p.name;
      }
      EXPECT_GT(p.volume_mm3, 0.0) << name << " " << p.name;
      EXPECT_FALSE(mesh_self_intersects(p.mesh)) << name << " " << p.name;
    }
  }
}

TEST(Geometry, ThreeLegCrankIsOneConnectedCrankshaft) {
  const Built& b = built("three-leg.phn");
  const PartSolid& crank = part(b.geometry, 5);
  EXPECT_EQ(crank.components, 1);
  EXPECT_TRUE(crank.closed_manifold);
  EXPECT_EQ(crank.lo, b.layout.layout.intervals.at(5).l);
  EXPECT_EQ(crank.hi, b.layout.layout.intervals.at(5).h);
  EXPECT_GE(crank.hi - crank.lo, 6) << "the crank spans the three legs";
  int axles = 0;
  for (const BuiltJoint& j : b.geometry.joints) axles += j.kind == JointKind::IncludedHinge && j.owner == 5;
  EXPECT_EQ(axles, 3) << "one axle of the crank through each leg";
}

TEST(Geometry, RackSliderHasFins) {
  const Built& b = built("rack-slider.phn");
  const PartSolid& slider = part(b.geometry, 8);
  EXPECT_TRUE(slider.has_fins);
  EXPECT_GT(region_area(slider.fin), 1.0);
  EXPECT_GT(slider.fin_z0_mm, level_bottom_mm(slider.lo, b.options.geometry));
  EXPECT_LT(slider.fin_z1_mm, level_top_mm(slider.hi, b.options.geometry));
  // The fin stands out of the slider's outline at mid-depth only.
  const auto& s = test::example("rack-slider.phn");
  const Geom& g = *std::find_if(s.scene.geoms.begin(), s.scene.geoms.end(), [](const Geom& x) { return x.id == 8; });
  Region outline;
  for (const Loop& l : local_outline(g, 96)) {
    Loop m;
    for (const Vec2& p : l) m.push_back({p.x * b.options.geometry.scale_mm_per_m, p.y * b.options.geometry.scale_mm_per_m});
    outline.push_back(m);
  }
  for (const Slab& sl : slider.slabs) {
    const double zm = 0.5 * (sl.z0_mm + sl.z1_mm);
    const double outside = region_area(difference(sl.bottom, offset(outline, 0.01, 0.01)));
    if (zm > slider.fin_z0_mm && zm < slider.fin_z1_mm) {
      EXPECT_GT(outside, 1.0) << "z " << zm;
    } else {
      EXPECT_LT(outside, 1e-6) << "z " << zm;
    }
  }
  for (const PartSolid& p : b.geometry.parts) {
    if (p.node != 8) {
      EXPECT_FALSE(p.has_fins) << p.name << " is held by its joints";
    }
  }
}

// The material of a solid at height z, in its own frame (empty where it has none).
const Region* material_at(const PartSolid& p, double z) {
  for (const Slab& s : p.slabs)
    if (z > s.z0_mm && z < s.z1_mm) return &s.bottom;
  return nullptr;
}

bool rigid(const Scene& scene, NodeId a, NodeId b) {
  auto body = [&](NodeId n) {
    return std::find_if(scene.geoms.begin(), scene.geoms.end(), [&](const Geom& g) { return g.id == n; })->body;
  };
  return body(a) == body(b);
}

// For every example and every frame: an included part, posed as simulated and grown by
// nearly the clearance, never meets its includer's material at any height they share.
TEST(Geometry, IncludedPartsKeepTheirClearanceInEveryFrame) {
  for (const char* name : kBuildable) {
    const Built& b = built(name);
    const auto& s = test::example(name);
    std::map<GeomId, std::size_t> at;
    for (std::size_t k = 0; k < s.trajectory.geoms.size(); ++k) at[s.trajectory.geoms[k]] = k;
    int checked = 0;
    for (const Rule& r : b.layout.orientation.rules) {
      if (r.kind != RuleKind::Include || r.a == kChassisNode || rigid(s.scene, r.a, r.b)) continue;
      const PartSolid &host = part(b.geometry, r.a), &mover = part(b.geometry, r.b);
      // Heights shared by both, one per slab of the mover.
      std::vector<std::pair<const Region*, const Region*>> shared;
      for (const Slab& sl : mover.slabs) {
        const double zm = 0.5 * (sl.z0_mm + sl.z1_mm);
        if (const Region* h = material_at(host, zm)) shared.push_back({h, &sl.bottom});
      }
      std::map<const Region*, Region> grown;
      for (const auto& [h, m] : shared)
        if (!grown.count(m)) grown[m] = offset(*m, 0.9 * b.options.geometry.clearance_mm, 0.01);
      const double k = b.options.geometry.scale_mm_per_m;
      for (std::size_t f = 0; f < s.trajectory.frames.size(); ++f) {
        Pose2 ph = s.trajectory.frames[f].poses[at.at(r.a)], pm = s.trajectory.frames[f].poses[at.at(r.b)];
        ph.x_m *= k, ph.y_m *= k, pm.x_m *= k, pm.y_m *= k;
        const Pose2 rel = compose(inverse(ph), pm);
        for (const auto& [h, m] : shared) {
          const Region placed = transformed(grown.at(m), rel);
          const Box2 a = bounds(placed), c = bounds(*h);
          if (a.max.x < c.min.x || a.min.x > c.max.x || a.max.y < c.min.y || a.min.y > c.max.y) continue;
          const double overlap = region_area(intersection(placed, *h));
          ASSERT_LT(overlap, 1e-4) << name << ": " << mover.name << " meets " << host.name << " at frame " << f;
          ++checked;
        }
      }
    }
    if (std::string(name) == "three-leg.phn" || std::string(name) == "frogger.phn") {
      EXPECT_GT(checked, 1000) << name;
    }
  }
}

}  // namespace
}  // namespace mechfab

// The 45° joints of layered hinges (no face inside looking down flatter) are checked by the
// verify stage on the meshes: Verify.JointOverhangsAreCheckedAndAFlatCeilingIsCaught.
