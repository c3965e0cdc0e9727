// The analyze stage on the examples that show each observation, and its invariance.
#include <cmath>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

#include "mechfab_support/sim_support.hpp"

namespace mechfab {
namespace {

using test::example;

bool has_pair(const std::vector<NodePair>& v, NodeId a, NodeId b) {
  return std::any_of(v.begin(), v.end(), [&](const NodePair& p) { return p.a == std::min(a, b) && p.b == std::max(a, b); });
}

TEST(Observe, GearPairJointsAndContact) {
  const Observations& o = example("gear-pair.phn").observations;
  EXPECT_TRUE(has_pair(o.joints, kChassisNode, 5));
  EXPECT_TRUE(has_pair(o.joints, kChassisNode, 6));
  EXPECT_TRUE(has_pair(o.contacts, 5, 6));
  EXPECT_FALSE(has_pair(o.overlaps, 5, 6));
  EXPECT_TRUE(o.invariant_violations.empty());
  EXPECT_TRUE(o.free_assemblies.empty());
}

// Parts on different collision layers that never overlap or touch, but pass closer than the
// clearance (eagle's legs P9 and P13 come within 0.004 mm of the body P16 with the bulges
// around their axles): near passes, in O so that the layout keeps them apart.
TEST(Observe, PartsPassingCloserThanTheClearanceInteract) {
  const Observations& o = example("eagle.phn").observations;
  for (const NodeId leg : {9, 13}) {
    EXPECT_TRUE(has_pair(o.near_passes, leg, 16)) << "P" << leg;
    EXPECT_TRUE(has_pair(o.overlaps, leg, 16)) << "P" << leg;
    EXPECT_FALSE(has_pair(o.contacts, leg, 16)) << "P" << leg;
  }
  // Gears that touch are contacts, not near passes.
  const Observations& g = example("gear-pair.phn").observations;
  EXPECT_TRUE(has_pair(g.contacts, 5, 6));
  EXPECT_FALSE(has_pair(g.near_passes, 5, 6));
  EXPECT_TRUE(o.invariant_violations.empty());
}

// Two parts that push each other, apart in the first frame, that later pass 0.1 mm apart
// (print scale) without touching: a near pass, in C. Two_Legs.phz's leg P262 and body P348
// came within 0.071 mm and failed the verification: the near passes of colliding pairs were
// only looked for when the pair was near in the first frame.
TEST(Observe, CollidingPartsApartAtRestThatLaterPassNearInteract) {
  Scene scene;
  scene.geoms.resize(2);
  for (std::size_t k = 0; k < 2; ++k) {
    Geom& g = scene.geoms[k];
    g.id = static_cast<GeomId>(5 + k);
    g.kind = ShapeKind::Circle;
    g.radius_m = 0.010;
    g.body = g.id;
    g.collide_set = 1;
  }
  Trajectory traj;
  traj.geoms = {5, 6};
  for (const double gap_m : {0.050, 0.0001, 0.050}) {
    traj.frames.push_back(Frame{});
    traj.frames.back().time_s = 0.1 * static_cast<double>(traj.frames.size() - 1);
    traj.frames.back().poses = {Pose2{0.0, 0.0, 0.0}, Pose2{0.020 + gap_m, 0.0, 0.0}};
  }
  AnalyzeOptions opt;  // 1000 mm per metre: the clearance is 0.4 mm
  Diagnostics d;
  auto o = observe(scene, traj, opt, d);
  ASSERT_TRUE(o.has_value()) << o.error().message;
  EXPECT_TRUE(has_pair(o->near_passes, 5, 6));
  EXPECT_TRUE(has_pair(o->contacts, 5, 6));
  EXPECT_FALSE(has_pair(o->overlaps, 5, 6));
}

TEST(Observe, EraseAErasesB) {
  const Observations& o = example("erase.phn").observations;
  ASSERT_EQ(o.erasures.size(), 1u);
  EXPECT_EQ(o.erasures[0].eraser, 5);
  EXPECT_EQ(o.erasures[0].erased, 6);
}

TEST(Observe, DetachADetachesBAndC) {
  const Observations& o = example("detach.phn").observations;
  const bool found = std::any_of(o.detachments.begin(), o.detachments.end(), [](const Detachment& d) {
    return d.detacher == 5 && d.a == 6 && d.b == 7;
  });
  EXPECT_TRUE(found);
  EXPECT_TRUE(o.erasures.empty());
}

TEST(Observe, RackSliderHasOneFreeAssembly) {
  const Observations& o = example("rack-slider.phn").observations;
  ASSERT_EQ(o.free_assemblies.size(), 1u);
  EXPECT_EQ(o.free_assemblies[0], std::vector<NodeId>{8});
  EXPECT_TRUE(has_pair(o.contacts, kChassisNode, 8)) << "the slider slides on its guides";
}

bool detaches(const Observations& o, NodeId by, NodeId a, NodeId b) {
  return std::any_of(o.detachments.begin(), o.detachments.end(), [&](const Detachment& d) {
    return d.detacher == by && d.a == std::min(a, b) && d.b == std::max(a, b);
  });
}

// Figure 6: bars A (5) and B (6) welded at the mesh point of gears C (7, on A) and D (8,
// on B): both gears cut the weld, B passes over C's hinge, and the gears mesh.
TEST(Observe, FourBarsGearsCutTheWeldAndMesh) {
  const Observations& o = example("four-bars.phn").observations;
  EXPECT_TRUE(detaches(o, 7, 5, 6));
  EXPECT_TRUE(detaches(o, 8, 5, 6));
  EXPECT_TRUE(detaches(o, 6, 5, 7));
  EXPECT_TRUE(has_pair(o.contacts, 7, 8));
  EXPECT_FALSE(has_pair(o.overlaps, 7, 8));
  EXPECT_FALSE(detaches(o, 7, kChassisNode, 5)) << "C stays clear of A's background axle";
  EXPECT_FALSE(detaches(o, 8, kChassisNode, 5)) << "D stays clear of A's background axle";
}

TEST(Observe, ScissorIsAFreeAssemblyOnceDriversAreExcluded) {
  const auto& s = example("scissor.phn");
  ASSERT_EQ(s.observations.free_assemblies.size(), 1u);
  EXPECT_EQ(s.observations.free_assemblies[0].size(), 6u);
  for (const NodePair& h : s.observations.joints) EXPECT_NE(h.a, kChassisNode) << "no joint to the background";
}

// Sets of pairs without the frame numbers.
struct Sets {
  std::set<std::pair<NodeId, NodeId>> h, o, c;
  std::set<std::pair<NodeId, NodeId>> e;
  std::set<std::tuple<NodeId, NodeId, NodeId>> d;
  std::vector<std::vector<NodeId>> f;
  bool operator==(const Sets&) const = default;
};

Sets sets(const Observations& obs) {
  Sets s;
  for (const NodePair& p : obs.joints) s.h.insert({p.a, p.b});
  for (const NodePair& p : obs.overlaps) s.o.insert({p.a, p.b});
  for (const NodePair& p : obs.contacts) s.c.insert({p.a, p.b});
  for (const Erasure& e : obs.erasures) s.e.insert({e.eraser, e.erased});
  for (const Detachment& d : obs.detachments) s.d.insert({d.detacher, d.a, d.b});
  s.f = obs.free_assemblies;
  return s;
}

Scene moved(Scene s, double angle, Vec2 shift) {
  const Pose2 m{shift.x, shift.y, angle};
  for (Geom& g : s.geoms) {
    const Vec2 p = apply(m, g.pos_m);
    g.pos_m = p;
    g.angle_rad += angle;
  }
  for (Hinge& h : s.hinges) {
    if (h.geom0 == kBackgroundGeom) h.anchor0_m = apply(m, h.anchor0_m);
    if (h.geom1 == kBackgroundGeom) h.anchor1_m = apply(m, h.anchor1_m);
  }
  for (FixJoint& j : s.fixjoints) {
    if (j.geom0 == kBackgroundGeom) j.anchor0_m = apply(m, j.anchor0_m);
    if (j.geom1 == kBackgroundGeom) j.anchor1_m = apply(m, j.anchor1_m);
  }
  for (Plane& p : s.planes) {
    p.pos_m = apply(m, p.pos_m);
    p.angle_rad += angle;
  }
  s.gravity_m_s2 = apply(Pose2{0, 0, angle}, s.gravity_m_s2);  // the world turns with the scene
  return s;
}

class Invariance : public ::testing::TestWithParam<const char*> {};

TEST_P(Invariance, TranslatingOrRotatingTheSceneChangesNoObservation) {
  const auto& base = example(GetParam());
  const Sets expected = sets(base.observations);
  for (const auto& [angle, shift] : {std::pair{0.0, Vec2{37.5, -12.25}}, std::pair{0.7, Vec2{-3.0, 4.0}}}) {
    const auto other = test::run_scene(moved(base.scene, angle, shift), base.summary);
    EXPECT_TRUE(sets(other->observations) == expected) << GetParam() << " rotated by " << angle;
  }
}

INSTANTIATE_TEST_SUITE_P(Examples, Invariance, ::testing::Values("gear-pair.phn", "erase.phn", "detach.phn", "wheel.phn"),
                         [](const auto& p) {
                           std::string n = p.param;
                           return n.substr(0, n.find('.')) == "gear-pair" ? std::string("gear_pair") : n.substr(0, n.find('.'));
                         });

}  // namespace
}  // namespace mechfab
