// The geometry's plan as a value (issue 17, item 4): plan_parts says what each part is made
// of and what carves it, build_solids makes the solids from that alone, and the plan is
// dumped in geometry.json and read back whole.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "mechfab_support/built_support.hpp"
#include "scenes/hand_scenes.hpp"
#include "mechfab/stage_io.hpp"

namespace mechfab {
namespace {

const PartPlan& planned(const GeometryPlan& plan, NodeId n) {
  for (const PartPlan& p : plan.parts)
    if (p.node == n) return p;
  throw std::runtime_error("no part " + node_name(n) + " in the plan");
}

const PartSolid& solid(const Geometry& g, NodeId n) {
  for (const PartSolid& p : g.parts)
    if (p.node == n) return p;
  throw std::runtime_error("no part " + node_name(n));
}

// The plan of an example as `build` makes it, with the layout the build uses.
struct Planned {
  const test::Simulated* sim = nullptr;
  const test::Built* built = nullptr;
  GeometryPlan plan;
};

Planned plan_of(const std::string& example) {
  Planned p;
  p.sim = &test::example(example);
  p.built = &test::built_example(example, test::Through::Geometry);
  auto plan = plan_parts(p.sim->scene, p.sim->trajectory, p.sim->observations, p.built->layout.orientation,
                         p.built->layout.layout, p.built->options.geometry);
  if (!plan) throw std::runtime_error(to_string(plan.error()));
  p.plan = std::move(*plan);
  return p;
}

// A hand-made scene's plan; those scenes are drawn at 1 mm per mm (1000 mm per metre).
GeometryOptions hand_options() {
  GeometryOptions o;
  o.scale_mm_per_m = 1000.0;
  return o;
}
Result<GeometryPlan> plan_of(const test::HandScene& h, const GeometryOptions& o) {
  return plan_parts(h.scene, h.trajectory, h.observations, h.orientation, h.layout, o);
}

// A point of the world at rest in a part's frame, mm.
Vec2 in_frame(const PartSolid& s, Vec2 world) { return apply(inverse(s.rest_mm), world); }

bool near(Vec2 a, Vec2 b, double tol) { return std::hypot(a.x - b.x, a.y - b.y) <= tol; }

// gear-pair: two gears on the background, meshing. Each turns on the chassis' axle through a
// clearance hole over its own levels; each is carved by the other's path over the other's
// levels and the spacing, and the two are in contact (each keeps half the clearance).
TEST(GeometryPlan, MeshingGearsTurnInClearanceHolesAndCarveEachOther) {
  const Planned p = plan_of("gear-pair.phn");
  const GeometryOptions& o = p.built->options.geometry;
  ASSERT_EQ(p.plan.parts.size(), 2u);
  const NodeId a = p.plan.parts[0].node, b = p.plan.parts[1].node;
  EXPECT_EQ(p.plan.contacts, (std::vector<std::pair<NodeId, NodeId>>{{std::min(a, b), std::max(a, b)}}));
  for (const PartPlan& gear : p.plan.parts) {
    const PartPlan& other = planned(p.plan, gear.node == a ? b : a);
    ASSERT_EQ(gear.holes.size(), 1u) << node_name(gear.node);
    const PlannedRound& h = gear.holes.front();
    EXPECT_DOUBLE_EQ(h.r0_mm, 0.5 * o.axle_mm + o.clearance_mm);
    EXPECT_DOUBLE_EQ(h.r1_mm, h.r0_mm);
    EXPECT_LT(h.z0_mm, level_bottom_mm(gear.levels.l, o));  // through the whole part
    EXPECT_GT(h.z1_mm, level_top_mm(gear.levels.h, o));
    EXPECT_TRUE(gear.discs.empty());
    ASSERT_EQ(gear.cuts.size(), 1u);
    const PlannedCut& c = gear.cuts.front();
    EXPECT_EQ(c.by, other.node);
    EXPECT_FALSE(c.exact);
    EXPECT_DOUBLE_EQ(c.z0_mm, level_bottom_mm(other.levels.l, o) - o.spacing_mm);
    EXPECT_DOUBLE_EQ(c.z1_mm, level_top_mm(other.levels.h, o) + o.spacing_mm);
  }
  // The joints are the chassis' axles, one per gear, where its hole is.
  ASSERT_EQ(p.plan.joints.size(), 2u);
  for (const BuiltJoint& j : p.plan.joints) {
    EXPECT_EQ(j.kind, JointKind::Background);
    EXPECT_EQ(j.owner, kChassisNode);
    const PartSolid& s = solid(p.built->geometry, j.other);
    EXPECT_TRUE(near(in_frame(s, j.world_mm), planned(p.plan, j.other).holes.front().centre_mm, 1e-9));
  }
}

// Three parts on one pin, the outer one including both others: one pin of the includer at the
// hinge point over both other parts' levels (with the spacing), a clearance hole in each of
// them, and the includer's outline grown where it is narrower than the pin needs.
TEST(GeometryPlan, AnIncluderOwnsThePinThroughTheHolesOfThePartsItIncludes) {
  // A 4 mm wide: narrower than a 5 mm pin's bulge needs.
  const test::HandScene h = test::three_parts_on_one_pin(0.004, 0.0, 20);
  const GeometryOptions o = hand_options();
  auto plan = plan_of(h, o);
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  const double r = 0.5 * o.axle_mm;
  const PartPlan &pa = planned(*plan, 5), &pb = planned(*plan, 6), &pc = planned(*plan, 7);
  // A's pin: one disc per part it passes through, each over that part's levels and the spacing.
  ASSERT_EQ(pa.discs.size(), 2u);
  for (const PartPlan* through : {&pb, &pc}) {
    const auto d = std::find_if(pa.discs.begin(), pa.discs.end(), [&](const PlannedRound& x) {
      return std::fabs(x.z0_mm - (level_bottom_mm(through->levels.l, o) - o.spacing_mm)) < 1e-9;
    });
    ASSERT_NE(d, pa.discs.end()) << node_name(through->node);
    EXPECT_TRUE(near(d->centre_mm, {0, 0}, 1e-9));
    EXPECT_DOUBLE_EQ(d->r0_mm, r);
    EXPECT_DOUBLE_EQ(d->z1_mm, level_top_mm(through->levels.h, o) + o.spacing_mm);
    ASSERT_EQ(through->holes.size(), 1u) << node_name(through->node);
    EXPECT_DOUBLE_EQ(through->holes.front().r0_mm, r + o.clearance_mm);
  }
  EXPECT_TRUE(pa.holes.empty());
  // The includer carves nothing: it is carved by the paths of the parts it includes, which
  // overlap it, over their levels.
  std::set<NodeId> cut_by;
  for (const PlannedCut& c : pa.cuts) cut_by.insert(c.by);
  EXPECT_EQ(cut_by, (std::set<NodeId>{6, 7}));
  EXPECT_EQ(plan->includes, (std::vector<std::pair<NodeId, NodeId>>{{5, 6}, {5, 7}, {6, 7}}));
  // A is 4 mm wide: its pin of 5 mm needs a wall round it, so it bulges there, for C's hinge.
  ASSERT_FALSE(pa.bulges.empty());
  EXPECT_TRUE(near(pa.bulges.front().centre_mm, {0, 0}, 1e-9));
  EXPECT_DOUBLE_EQ(pa.bulges.front().radius_mm, r + o.min_wall_mm);
  EXPECT_GT(region_area(pa.bulges.front().added), 1.0);
  EXPECT_LT(region_area(difference(Region{circle({0, 0}, r + o.min_wall_mm - 0.05, 32)}, pa.outline)), 1e-6);
  EXPECT_TRUE(pa.problems.empty());
}

// Two hinges of one part 1.5 mm apart (at print) are two pins, each in the hole of its own
// part: "one spot" is within the clearance. They were one pin when within half an axle, the
// second part's hole left where its hinge is, 1.5 mm off the pin
// (Two_Scissor_Mechanisms_...phz: "its hole does not leave the clearance"). Their holes
// in the part between are then too close, and said so with the fix.
TEST(GeometryPlan, HingesApartByMoreThanTheClearanceAreTwoPinsEachInItsHole) {
  const test::HandScene h = test::three_parts_on_one_pin(0.012, 0.0015, 20);
  const GeometryOptions o = hand_options();
  auto plan = plan_of(h, o);
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  // Where a part's feature is in the world at rest (this scene does not turn its parts at frame 0).
  auto world = [&](NodeId n, Vec2 local_mm) {
    const auto k = static_cast<std::size_t>(std::find(h.trajectory.geoms.begin(), h.trajectory.geoms.end(), n) -
                                            h.trajectory.geoms.begin());
    const Pose2& at = h.trajectory.frames.front().poses.at(k);
    return Vec2{local_mm.x + at.x_m * o.scale_mm_per_m, local_mm.y + at.y_m * o.scale_mm_per_m};
  };
  ASSERT_EQ(plan->joints.size(), 2u);
  std::set<std::pair<double, double>> pins;
  for (const BuiltJoint& j : plan->joints) {
    ASSERT_EQ(j.kind, JointKind::IncludedHinge);
    pins.insert({std::round(j.world_mm.x * 1e6), std::round(j.world_mm.y * 1e6)});
    const PartPlan &owner = planned(*plan, j.owner), &other = planned(*plan, j.other);
    const bool has_pin = std::any_of(owner.discs.begin(), owner.discs.end(),
                                     [&](const PlannedRound& d) { return near(world(owner.node, d.centre_mm), j.world_mm, 1e-6); });
    const bool has_hole = std::any_of(other.holes.begin(), other.holes.end(),
                                      [&](const PlannedRound& d) { return near(world(other.node, d.centre_mm), j.world_mm, 1e-6); });
    EXPECT_TRUE(has_pin) << node_name(j.owner) << " has no pin at its hinge with " << node_name(j.other);
    EXPECT_TRUE(has_hole) << node_name(j.other) << " has no hole round the pin of " << node_name(j.owner);
  }
  EXPECT_EQ(pins.size(), 2u);  // two places, 1.5 mm apart
  const PartPlan& c = planned(*plan, 7);
  ASSERT_EQ(c.holes.size(), 2u);
  ASSERT_EQ(c.problems.size(), 1u);
  EXPECT_NE(c.problems.front().find("1.5 mm apart, too close for 5.0 mm axles"), std::string::npos) << c.problems.front();
  // 0.2 mm apart (within the clearance): one spot, one pin.
  const test::HandScene spot = test::three_parts_on_one_pin(0.012, 0.0002, 20);
  auto one = plan_of(spot, o);
  ASSERT_TRUE(one.has_value()) << one.error().message;
  for (const BuiltJoint& j : one->joints) EXPECT_EQ(j.owner, 5);
}

// The solids come from the plan alone: the plan read back from geometry.json builds the same
// solids, slab for slab, as the build that made it; and what is taken out of a plan is not
// in its solids.
TEST(GeometryPlan, ThePlanReadBackBuildsTheSameSolids) {
  for (const char* name : {"gear-pair.phn", "rack-slider.phn", "three-leg.phn"}) {
    SCOPED_TRACE(name);
    const test::Simulated& s = test::example(name);
    const test::Built& b = test::built_example(name, test::Through::Geometry);
    const Geometry& g = b.geometry;
    auto back = geometry_from_json(geometry_to_json(g));
    ASSERT_TRUE(back.has_value()) << back.error().message;
    EXPECT_TRUE(back->plan == g.plan);
    EXPECT_FALSE(g.plan.parts.empty());
    auto again = build_solids(back->plan, s.scene, s.trajectory, b.options.geometry);
    ASSERT_TRUE(again.has_value()) << again.error().message;
    ASSERT_EQ(again->parts.size(), g.parts.size());
    for (std::size_t k = 0; k < g.parts.size(); ++k) {
      EXPECT_EQ(again->parts[k].node, g.parts[k].node);
      EXPECT_TRUE(again->parts[k].slabs == g.parts[k].slabs) << g.parts[k].name;
      EXPECT_EQ(again->parts[k].problems, g.parts[k].problems) << g.parts[k].name;
    }
    EXPECT_EQ(again->warnings, g.warnings);
    EXPECT_TRUE(again->joints == g.joints);
  }
  // rack-slider's slider has a fin: planned, and built only while it is in the plan.
  const test::Simulated& s = test::example("rack-slider.phn");
  const test::Built& b = test::built_example("rack-slider.phn", test::Through::Geometry);
  GeometryPlan plan = b.geometry.plan;
  auto finned = std::find_if(plan.parts.begin(), plan.parts.end(), [](const PartPlan& p) { return !p.fin.empty(); });
  ASSERT_NE(finned, plan.parts.end());
  EXPECT_TRUE(solid(b.geometry, finned->node).has_fins);
  finned->fin.clear();
  auto without = build_solids(plan, s.scene, s.trajectory, b.options.geometry);
  ASSERT_TRUE(without.has_value()) << without.error().message;
  EXPECT_FALSE(solid(*without, finned->node).has_fins);
  EXPECT_LT(solid(*without, finned->node).volume_mm3, solid(b.geometry, finned->node).volume_mm3 - 1.0);
}

// A fin holds a sliding part at its depth only where it is joined to the part: every piece of
// a planned fin touches the part's outline. rack-pinion's slider had two pieces (0.3 and
// 2.0 mm²) that the paths had cut off from it; they printed as nothing (its holes took them)
// but the chassis cut grooves for them, and at --size-mm 130 --axle-mm 4 one printed loose
// ("carving splits it into 2 pieces").
TEST(GeometryPlan, EveryPieceOfAFinTouchesItsPart) {
  int fins = 0;
  for (const char* name : {"rack-slider.phn", "zoo/rack-pinion.phn"}) {
    SCOPED_TRACE(name);
    const GeometryPlan& plan = test::built_example(name, test::Through::Geometry).geometry.plan;
    for (const PartPlan& p : plan.parts)
      for (const PlannedRegion& fin : p.fin) {
        ++fins;
        for (const Region& piece : region_pieces(fin.region))
          EXPECT_GT(region_area(intersection(offset(piece, 1e-3, 0.01), p.outline)), 1e-9)
              << node_name(p.node) << ": a piece of " << region_area(piece) << " mm² stands apart";
      }
  }
  EXPECT_GE(fins, 2);
}

// A plan whose parts are not the scene's is the caller's mistake, said as such.
TEST(GeometryPlan, APlanOfAnotherSceneIsAnInternalError) {
  const test::Simulated& s = test::example("gear-pair.phn");
  const test::Built& b = test::built_example("gear-pair.phn", test::Through::Geometry);
  GeometryPlan plan = b.geometry.plan;
  plan.parts.front().node = 9999;
  auto g = build_solids(plan, s.scene, s.trajectory, b.options.geometry);
  ASSERT_FALSE(g.has_value());
  EXPECT_EQ(g.error().code, ErrorCode::Internal);
  EXPECT_NE(g.error().message.find("P9999"), std::string::npos) << g.error().message;
}

}  // namespace
}  // namespace mechfab
