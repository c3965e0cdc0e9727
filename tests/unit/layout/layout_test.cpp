// The layout stage: orientation, proven-optimal depths, the checker, conflicts.
#include <functional>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "mechfab_support/sim_support.hpp"
#include "mechfab/layout.hpp"
#include "mechfab/stage_io.hpp"

namespace mechfab {
namespace {

LayoutResult layout_of(const char* example) {
  auto r = layout_mechanism(test::example(example).observations, SolveOptions{});
  if (!r) throw std::runtime_error(to_string(r.error()));
  return *r;
}

int count(const Orientation& o, RuleKind k) {
  return static_cast<int>(std::count_if(o.rules.begin(), o.rules.end(), [&](const Rule& r) { return r.kind == k; }));
}

bool includes(const Orientation& o, NodeId a, NodeId b) {
  return std::any_of(o.rules.begin(), o.rules.end(),
                     [&](const Rule& r) { return r.kind == RuleKind::Include && r.a == a && r.b == b; });
}

// No joint and no overlap of eagle is layered. The crank P17 and the pins P19 and P20
// glued onto it are one Algodoo body, and each pin lies over the other's weld and over the
// crank's background hinge: no one of them can include another, so they are fused (on
// common or adjacent levels), where they were once layered apart inside the crank.
TEST(Layout, EagleLayersNoJointAndNoOverlap) {
  const LayoutResult r = layout_of("eagle.phn");
  EXPECT_EQ(r.layout.status, LayoutStatus::Optimal);
  EXPECT_EQ(count(r.orientation, RuleKind::LayerHinge), 0);
  EXPECT_EQ(count(r.orientation, RuleKind::LayerOverlap), 0);
  std::set<NodeId> fused;
  for (const Rule& x : r.orientation.rules)
    if (x.kind == RuleKind::Fuse) {
      EXPECT_EQ(x.a, 17) << describe(x);
      fused.insert(x.b);
      const Interval a = r.layout.intervals.at(x.a), b = r.layout.intervals.at(x.b);
      EXPECT_TRUE(a.l <= b.h + 1 && b.l <= a.h + 1) << describe(x);
    }
  EXPECT_EQ(fused, (std::set<NodeId>{19, 20}));
  EXPECT_FALSE(check_layout(r.orientation, r.layout).has_value());
}

TEST(Layout, GearTrainLayersTheCycle) {
  const LayoutResult r = layout_of("gear-train.phn");
  EXPECT_EQ(r.layout.status, LayoutStatus::Optimal);
  const bool cycle_layered = std::any_of(r.orientation.rules.begin(), r.orientation.rules.end(), [](const Rule& x) {
    return (x.kind == RuleKind::LayerOverlap || x.kind == RuleKind::LayerHinge) && x.a >= 5 && x.b <= 8;
  });
  EXPECT_TRUE(cycle_layered);
}

TEST(Layout, ThreeLegBecomesACrankshaft) {
  const LayoutResult r = layout_of("three-leg.phn");
  ASSERT_EQ(r.layout.status, LayoutStatus::Optimal);
  for (const NodeId leg : {6, 8, 10}) EXPECT_TRUE(includes(r.orientation, 5, leg)) << "crank includes leg " << leg;
}

// Figure 6: the gears must mesh in one plane, yet each sits next to its own carrier bar on
// opposite sides of the weld. The explanation is a minimal set that names the parts.
TEST(Layout, FourBarsIsInfeasibleAndExplained) {
  const LayoutResult r = layout_of("four-bars.phn");
  ASSERT_EQ(r.layout.status, LayoutStatus::Infeasible);
  ASSERT_FALSE(r.layout.conflict.empty());
  // The gear mesh is part of the conflict, even relaxed to any common level (the paper's
  // own relaxation of its ends rule, tried when nothing else resolves a conflict).
  EXPECT_TRUE(std::any_of(r.layout.conflict.begin(), r.layout.conflict.end(), [](const Rule& x) {
    return x.kind == RuleKind::ShareLevel && x.a == 7 && x.b == 8;
  })) << "the gear mesh is part of the conflict";
  // Minimal: dropping any one rule of the conflict makes the rest solvable.
  for (std::size_t k = 0; k < r.layout.conflict.size(); ++k) {
    std::vector<Rule> rest = r.layout.conflict;
    rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(k));
    Orientation o = r.orientation;
    o.rules = rest;
    auto s = solve_depths(o, SolveOptions{});
    ASSERT_TRUE(s.has_value());
    EXPECT_NE(s->status, LayoutStatus::Infeasible) << "without rule " << k;
  }
}

// Issue 18, item 2: an infeasible layout comes with the design changes that make one exist.
// four-bars' conflict is undone by any one of four changes (its legs no longer passing over
// each other, P8's path clear of the hinge of P5 and P6, or the gear mesh gone); each is
// checked here by solving the layout of the changed observations independently.
TEST(Layout, AnInfeasibleLayoutNamesTheChangesThatMakeOneExist) {
  const Observations obs = test::example("four-bars.phn").observations;
  const LayoutResult r = layout_of("four-bars.phn");
  ASSERT_EQ(r.layout.status, LayoutStatus::Infeasible);
  auto repairs = layout_repairs(obs, r.layout, SolveOptions{});
  ASSERT_TRUE(repairs.has_value()) << repairs.error().message;
  EXPECT_FALSE(repairs->stopped);
  EXPECT_EQ(repairs->tried, static_cast<int>(repairs->candidates.size()));
  ASSERT_FALSE(repairs->repairs.empty());
  const DesignChange mesh{DesignChange::Kind::NoContact, 7, 8, 0};
  const DesignChange legs{DesignChange::Kind::NoOverlap, 6, 7, 0};
  bool has_mesh = false, has_legs = false;
  for (const auto& set : repairs->repairs) {
    ASSERT_EQ(set.size(), 1u) << "single changes suffice: no pair is reported";
    has_mesh |= set[0] == mesh;
    has_legs |= set[0] == legs;
  }
  EXPECT_TRUE(has_mesh && has_legs);
  // Overlaps are offered before contacts (a contact is often what drives the motion).
  EXPECT_EQ(repairs->repairs.front()[0].kind, DesignChange::Kind::NoOverlap);
  Observations no_mesh = obs;
  std::erase_if(no_mesh.contacts, [](const NodePair& c) { return c.a == 7 && c.b == 8; });
  auto solved = layout_mechanism(no_mesh, SolveOptions{});
  ASSERT_TRUE(solved.has_value());
  EXPECT_NE(solved->layout.status, LayoutStatus::Infeasible);
  EXPECT_FALSE(check_layout(solved->orientation, solved->layout).has_value());
  // A candidate that is not a repair leaves the layout infeasible.
  for (const DesignChange& c : repairs->candidates) {
    if (c.kind != DesignChange::Kind::NoContact) continue;
    const bool repair = std::any_of(repairs->repairs.begin(), repairs->repairs.end(), [&](const auto& s) { return s[0] == c; });
    Observations o = obs;
    std::erase_if(o.contacts, [&](const NodePair& p) { return p.a == std::min(c.a, c.b) && p.b == std::max(c.a, c.b); });
    auto t = layout_mechanism(o, SolveOptions{});
    ASSERT_TRUE(t.has_value());
    EXPECT_EQ(t->layout.status != LayoutStatus::Infeasible, repair) << describe(c);
  }
  EXPECT_NE(describe(mesh).find("P7 and P8 no longer touch"), std::string::npos);
}

TEST(Layout, EveryExampleIsCheckedAndProvenOptimal) {
  for (const char* name : {"gear-pair.phn", "erase.phn", "detach.phn", "wheel.phn", "rack-slider.phn", "scissor.phn",
                           "frogger.phn"}) {
    const LayoutResult r = layout_of(name);
    EXPECT_EQ(r.layout.status, LayoutStatus::Optimal) << name;
    EXPECT_EQ(r.layout.bound, r.layout.objective) << name;
    EXPECT_FALSE(check_layout(r.orientation, r.layout).has_value()) << name;
  }
}

Orientation tiny(std::vector<Rule> rules) {
  Orientation o;
  std::set<NodeId> nodes;
  for (const Rule& r : rules) {
    nodes.insert({r.a, r.b});
    if (r.kind == RuleKind::SameSide) nodes.insert(r.pivot);
  }
  o.nodes.assign(nodes.begin(), nodes.end());
  o.rules = std::move(rules);
  return o;
}

// Two parts crossing the background hinge of part 1, each layered with it: on one side.
TEST(Layout, SameSideKeepsBothPartsOnOneSideOfThePivot) {
  const Rule side{RuleKind::SameSide, 2, 3, "t", false, 1};
  for (const DepthSolver solver : {DepthSolver::Z3, DepthSolver::Cbc}) {
    const SolveOptions opt{10.0, solver, {}};
    // Both beside 1 by hinge (adjacent levels) and apart from each other: only possible on
    // opposite sides of 1, so the side rule makes it infeasible.
    const std::vector<Rule> adjacent = {{RuleKind::LayerHinge, 1, 2, "t"}, {RuleKind::LayerHinge, 1, 3, "t"},
                                        {RuleKind::LayerOverlap, 2, 3, "t"}};
    auto free = solve_depths(tiny(adjacent), opt);
    ASSERT_TRUE(free.has_value());
    EXPECT_NE(free->status, LayoutStatus::Infeasible);
    auto rules = adjacent;
    rules.push_back(side);
    auto held = solve_depths(tiny(rules), opt);
    ASSERT_TRUE(held.has_value());
    EXPECT_EQ(held->status, LayoutStatus::Infeasible);
    // Layered by overlap, they fit on one side, and the answer keeps them there.
    const Orientation o = tiny({{RuleKind::LayerOverlap, 1, 2, "t"}, {RuleKind::LayerOverlap, 1, 3, "t"},
                                {RuleKind::LayerOverlap, 2, 3, "t"}, {RuleKind::Include, 4, 1, "t"},
                                {RuleKind::Include, 4, 2, "t"}, {RuleKind::Include, 4, 3, "t"}, side});
    auto one_side = solve_depths(o, opt);
    ASSERT_TRUE(one_side.has_value());
    ASSERT_EQ(one_side->status, LayoutStatus::Optimal);
    EXPECT_FALSE(check_layout(o, *one_side).has_value());
    const Interval p = one_side->intervals.at(1), a = one_side->intervals.at(2), b = one_side->intervals.at(3);
    EXPECT_TRUE((a.h < p.l && b.h < p.l) || (a.l > p.h && b.l > p.h));
  }
  // The checker rejects opposite sides.
  const Orientation o = tiny({side});
  Layout wrong;
  wrong.intervals = {{1, {2, 2}}, {2, {0, 0}}, {3, {4, 4}}};
  const auto why = check_layout(o, wrong);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("on one side of P1"), std::string::npos) << *why;
}

// A scotch yoke: the motor turns the crank 5 on the background, its pin 6 (welded) runs in
// the yoke 7, which slides on the chassis' rails and over the crank's pivot. Laid out for a
// handle on 5, the yoke's path stays below the crank, so the shaft of 5 has its way up to
// the top wall; without a drive the layout is the paper's.
TEST(Layout, APathAcrossAMotorsPivotStaysBelowTheDrivenPart) {
  Observations obs;
  obs.parts = {5, 6, 7};
  obs.joints = {{kChassisNode, 5, 0}, {5, 6, 0}};
  obs.overlaps = {{5, 6, 0}, {5, 7, 0}};
  obs.contacts = {{kChassisNode, 7, 64}, {6, 7, 40}};
  obs.detachments = {{7, kChassisNode, 5, 0, 112}};
  obs.free_assemblies = {{7}};
  auto plain = layout_mechanism(obs, SolveOptions{});
  ASSERT_TRUE(plain.has_value());
  ASSERT_EQ(plain->layout.status, LayoutStatus::Optimal);
  EXPECT_TRUE(plain->drives_cleared.empty());
  auto driven = layout_mechanism(obs, SolveOptions{}, LayoutMode::Inclusion, {}, {5});
  ASSERT_TRUE(driven.has_value());
  ASSERT_EQ(driven->layout.status, LayoutStatus::Optimal);
  EXPECT_FALSE(check_layout(driven->orientation, driven->layout).has_value());
  const Interval crank = driven->layout.intervals.at(5), yoke = driven->layout.intervals.at(7);
  EXPECT_LT(yoke.h, crank.l);
  // The paper's layout has the yoke on the crank's top side (the zoo's scotch-yoke did).
  ASSERT_GE(plain->layout.intervals.at(7).h, plain->layout.intervals.at(5).l);
  EXPECT_EQ(driven->drives_cleared, std::vector<NodeId>{5});
  EXPECT_TRUE(driven->drives_blocked.empty());
  EXPECT_TRUE(std::any_of(driven->orientation.rules.begin(), driven->orientation.rules.end(), [](const Rule& r) {
    return r.kind == RuleKind::Below && r.a == 7 && r.b == 5 && r.reason.find("top wall") != std::string::npos;
  }));
  // Where the crank must include the crossing part (forced here), nothing of it can be
  // below the crank: the first layout stays, and the drive is said to be blocked.
  Observations nested;
  nested.parts = {5, 7};
  nested.joints = {{kChassisNode, 5, 0}};
  nested.overlaps = {{5, 7, 0}};
  nested.detachments = {{7, kChassisNode, 5, 0, 10}};
  const std::vector<ForcedRule> forced{{ForcedRule::Kind::Include, 5, 7, "test"}};
  auto blocked = layout_mechanism(nested, SolveOptions{}, LayoutMode::Inclusion, forced, {5});
  ASSERT_TRUE(blocked.has_value());
  ASSERT_NE(blocked->layout.status, LayoutStatus::Infeasible);
  EXPECT_EQ(blocked->drives_blocked, std::vector<NodeId>{5});
  EXPECT_TRUE(blocked->drives_cleared.empty());
  EXPECT_GT(blocked->layout.intervals.at(7).l, blocked->layout.intervals.at(5).l);
  // The checker knows the rule.
  const Orientation o = tiny({{RuleKind::Below, 7, 5, "t"}});
  Layout wrong;
  wrong.intervals = {{5, {1, 1}}, {7, {1, 2}}};
  wrong.objective = 1;
  const auto why = check_layout(o, wrong);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("P7 below P5"), std::string::npos) << *why;
}

// A part that slides on background geoms (C) and passes over another background geom in
// a layer it does not collide with (O): the chassis includes it. Every background geom
// stands at every level between the chassis' walls, so inclusion keeps the contact; the
// contact used to forbid the inclusion the overlap needs, and lock.phz, See-Saw_vs._Gears
// and Two_Scissor_… had no layout. A part that only touches the chassis keeps its rule.
TEST(Layout, APartSlidingOnRailsAndPassingOverTheBackgroundIsIncluded) {
  Observations obs;
  obs.parts = {6, 7};
  obs.joints = {{kChassisNode, 7, 0}};
  obs.overlaps = {{kChassisNode, 6, 0}, {kChassisNode, 7, 0}};
  obs.contacts = {{kChassisNode, 6, 3}};
  Observations only_touching = obs;
  only_touching.overlaps = {{kChassisNode, 7, 0}};
  auto r = layout_mechanism(obs, SolveOptions{});
  ASSERT_TRUE(r.has_value()) << r.error().message;
  ASSERT_EQ(r->layout.status, LayoutStatus::Optimal);
  EXPECT_TRUE(includes(r->orientation, kChassisNode, 6));
  EXPECT_FALSE(std::any_of(r->orientation.rules.begin(), r->orientation.rules.end(), [](const Rule& x) {
    return x.kind == RuleKind::Interact && x.b == 6;
  }));
  const Interval c = r->layout.intervals.at(kChassisNode), p = r->layout.intervals.at(6);
  EXPECT_TRUE(c.l < p.l && p.h < c.h);
  EXPECT_FALSE(check_layout(r->orientation, r->layout).has_value());
  auto t = layout_mechanism(only_touching, SolveOptions{});
  ASSERT_TRUE(t.has_value()) << t.error().message;
  EXPECT_EQ(count(t->orientation, RuleKind::Interact), 1);
  EXPECT_FALSE(includes(t->orientation, kChassisNode, 6));
}

// A part that only touches the background (a planet rolling in a ring glued to it) may share
// a wall's level, where its path cuts the wall. When the chassis comes out in pieces that way,
// the build forces the chassis to hold the part strictly between its walls: the inclusion is
// kept (an edge made for it), and the contact needs no end-level rule of its own then.
TEST(Layout, AForcedInclusionOfAPartTouchingTheChassisHoldsItBetweenTheWalls) {
  Observations obs;
  obs.parts = {6, 7};
  obs.joints = {{kChassisNode, 7, 0}, {6, 7, 0}};
  obs.contacts = {{kChassisNode, 6, 3}};
  auto free = layout_mechanism(obs, SolveOptions{});
  ASSERT_TRUE(free.has_value()) << free.error().message;
  ASSERT_EQ(free->layout.status, LayoutStatus::Optimal);
  EXPECT_EQ(count(free->orientation, RuleKind::Interact), 1);
  const std::vector<ForcedRule> forced{{ForcedRule::Kind::Include, kChassisNode, 6, "test"}};
  auto r = layout_mechanism(obs, SolveOptions{}, LayoutMode::Inclusion, forced);
  ASSERT_TRUE(r.has_value()) << r.error().message;
  ASSERT_EQ(r->layout.status, LayoutStatus::Optimal);
  EXPECT_TRUE(r->orientation.broken_forced.empty());
  EXPECT_TRUE(includes(r->orientation, kChassisNode, 6));
  EXPECT_EQ(count(r->orientation, RuleKind::Interact), 0);
  const Interval c = r->layout.intervals.at(kChassisNode), p = r->layout.intervals.at(6);
  EXPECT_TRUE(c.l < p.l && p.h < c.h);
  EXPECT_FALSE(check_layout(r->orientation, r->layout).has_value());
}

// Issue 14, item 4: the paper's contact rule (meet at an end level of both, its §4.4) is
// stricter than the 3D result needs. Part 5 pushes parts 6 and 7, which erase each other
// (so they are layered apart, both inside the chassis), and the chassis: no interval of 5
// has an end at both 6's and 7's levels and at the chassis'. Relaxed to sharing any level,
// the contacts in the conflict hold (Ellipse_mechanism_almost_working's P15566 was such a
// part); the others keep the ends rule.
TEST(Layout, AContactThatCannotMeetAtAnEndLevelSharesAnyLevel) {
  Observations obs;
  obs.parts = {5, 6, 7};
  obs.overlaps = {{kChassisNode, 6, 0}, {kChassisNode, 7, 0}, {6, 7, 0}};
  obs.erasures = {{6, 7}, {7, 6}};
  obs.contacts = {{kChassisNode, 5, 3}, {5, 6, 4}, {5, 7, 5}};
  auto r = layout_mechanism(obs, SolveOptions{});
  ASSERT_TRUE(r.has_value()) << r.error().message;
  ASSERT_NE(r->layout.status, LayoutStatus::Infeasible);
  EXPECT_FALSE(check_layout(r->orientation, r->layout).has_value());
  EXPECT_GE(r->retries, 1);
  EXPECT_GE(count(r->orientation, RuleKind::ShareLevel), 1);
  const auto& iv = r->layout.intervals;
  const Interval c = iv.at(kChassisNode), a = iv.at(5), b6 = iv.at(6), b7 = iv.at(7);
  EXPECT_TRUE(c.l < b6.l && b6.h < c.h && c.l < b7.l && b7.h < c.h);
  EXPECT_TRUE(b6.l > b7.h + 1 || b7.l > b6.h + 1) << "6 and 7 layered apart";
  for (const Interval& o : {c, b6, b7}) EXPECT_TRUE(a.l <= o.h && o.l <= a.h) << "5 shares a level with each";
  // Without the chassis contact the ends rule holds: nothing is relaxed.
  obs.contacts.erase(obs.contacts.begin());
  auto strict = layout_mechanism(obs, SolveOptions{});
  ASSERT_TRUE(strict.has_value()) << strict.error().message;
  EXPECT_NE(strict->layout.status, LayoutStatus::Infeasible);
  EXPECT_EQ(count(strict->orientation, RuleKind::ShareLevel), 0);
  EXPECT_EQ(count(strict->orientation, RuleKind::Interact), 2);
}

// Issue 14, item 4: the geoms of one Algodoo body never move apart, so the joint edges
// between them need neither an inclusion nor a layering on adjacent levels: on common or
// adjacent levels they print as one solid (RuleKind::Fuse). Here the geoms 5, 6 and 7 of
// one body overlap pairwise, and each crosses the pins that the others have with parts 11,
// 12 and 13 and touches those parts, so no one of them can include another and no other
// pair can be layered instead: as three hinges they would lie pairwise on adjacent levels,
// which cannot be. As one body they have a layout.
TEST(Layout, PartsOfOneRigidBodyNeedOnlyTouchOrShareALevel) {
  Observations obs;
  obs.parts = {5, 6, 7, 11, 12, 13};
  obs.joints = {{5, 6, 0}, {5, 7, 0}, {5, 11, 0}, {6, 7, 0}, {6, 12, 0}, {7, 13, 0}};
  obs.overlaps = obs.joints;
  obs.detachments = {{6, 5, 11, 0, 0}, {7, 5, 11, 0, 0}, {5, 6, 12, 1, 0}, {7, 6, 12, 1, 0},
                     {5, 7, 13, 2, 0}, {6, 7, 13, 2, 0}};
  obs.contacts = {{5, 12, 1}, {5, 13, 1}, {6, 11, 1}, {6, 13, 1}, {7, 11, 1}, {7, 12, 1}};
  auto hinged = layout_mechanism(obs, SolveOptions{});
  ASSERT_TRUE(hinged.has_value()) << hinged.error().message;
  EXPECT_EQ(hinged->layout.status, LayoutStatus::Infeasible) << "as three hinges";
  obs.rigid = {{5, 6, 0}, {5, 7, 0}, {6, 7, 0}};
  auto r = layout_mechanism(obs, SolveOptions{});
  ASSERT_TRUE(r.has_value()) << r.error().message;
  ASSERT_NE(r->layout.status, LayoutStatus::Infeasible);
  EXPECT_FALSE(check_layout(r->orientation, r->layout).has_value());
  EXPECT_GE(count(r->orientation, RuleKind::Fuse), 1);
  EXPECT_EQ(count(r->orientation, RuleKind::LayerHinge), 0);
  const auto& iv = r->layout.intervals;
  for (const auto& [a, b] : {std::pair{5, 6}, {5, 7}, {6, 7}}) {
    const Interval x = iv.at(a), y = iv.at(b);
    EXPECT_TRUE(x.l <= y.h + 1 && y.l <= x.h + 1) << "P" << a << " and P" << b << " touch or share a level";
  }
  // The checker holds a Fuse rule: adjacent or common levels pass, a level between fails.
  Orientation one;
  one.nodes = {5, 6};
  one.rules = {{RuleKind::Fuse, 5, 6, "test", false}};
  auto with = [](Interval a, Interval b) {
    Layout l;
    l.status = LayoutStatus::Feasible;
    l.intervals = {{5, a}, {6, b}};
    l.objective = (a.h - a.l) + (b.h - b.l);
    return l;
  };
  EXPECT_FALSE(check_layout(one, with({0, 0}, {1, 1})).has_value());
  EXPECT_FALSE(check_layout(one, with({0, 2}, {1, 1})).has_value());
  EXPECT_TRUE(check_layout(one, with({0, 0}, {2, 2})).has_value());
}

// Two hinges layered by the user, each pair on adjacent levels, and four contacts across
// them (rainingmen.phz's ragdolls, 23215 contacts). Parts 7 and 8 each share a level with
// both 5 and 6, so each spans the boundary between them, and 7 and 8 cannot be adjacent.
// Even with every contact relaxed to sharing any level there is no layout: that is shown on
// the relaxed problem first, in one solve, and the conflict says so in those terms.
TEST(Layout, AConflictAmongContactsIsProvenWithTheContactsRelaxed) {
  Observations obs;
  obs.parts = {5, 6, 7, 8};
  obs.joints = {{5, 6, 0}, {7, 8, 0}};
  obs.overlaps = {{5, 6, 0}, {7, 8, 0}};
  obs.contacts = {{5, 7, 1}, {5, 8, 2}, {6, 7, 3}, {6, 8, 4}};
  const std::vector<ForcedRule> forced{{ForcedRule::Kind::Layer, 5, 6, "test"}, {ForcedRule::Kind::Layer, 7, 8, "test"}};
  auto r = layout_mechanism(obs, SolveOptions{}, LayoutMode::Inclusion, forced);
  ASSERT_TRUE(r.has_value()) << r.error().message;
  ASSERT_EQ(r->layout.status, LayoutStatus::Infeasible);
  EXPECT_EQ(r->retries, 0) << "no round with the paper's contact rule first";
  EXPECT_EQ(r->layout.conflict.size(), 6u);
  int share = 0, hinge = 0;
  for (const Rule& c : r->layout.conflict) {
    share += c.kind == RuleKind::ShareLevel;
    hinge += c.kind == RuleKind::LayerHinge;
    EXPECT_NE(c.kind, RuleKind::Interact) << describe(c);
  }
  EXPECT_EQ(share, 4);
  EXPECT_EQ(hinge, 2);
  // One contact fewer and there is a layout, with the paper's rule for the other three.
  obs.contacts.pop_back();
  auto ok = layout_mechanism(obs, SolveOptions{}, LayoutMode::Inclusion, forced);
  ASSERT_TRUE(ok.has_value()) << ok.error().message;
  ASSERT_NE(ok->layout.status, LayoutStatus::Infeasible);
  EXPECT_FALSE(check_layout(ok->orientation, ok->layout).has_value());
}

TEST(Layout, SmallModelsHaveTheirKnownOptimum) {
  // A ⊃ B ⊃ C: |C| = 0, |B| = 2, |A| = 4.
  auto chain = solve_depths(tiny({{RuleKind::Include, 1, 2, "t"}, {RuleKind::Include, 2, 3, "t"}}), {});
  ASSERT_TRUE(chain.has_value());
  EXPECT_EQ(chain->status, LayoutStatus::Optimal);
  EXPECT_EQ(chain->objective, 6);
  // Layered by overlap and both interacting with a third: all thin, total 0.
  auto layered = solve_depths(tiny({{RuleKind::LayerOverlap, 1, 2, "t"}, {RuleKind::Interact, 1, 3, "t"},
                                    {RuleKind::Interact, 2, 3, "t"}}),
                              {});
  ASSERT_TRUE(layered.has_value());
  EXPECT_EQ(layered->status, LayoutStatus::Optimal);
  EXPECT_EQ(layered->objective, 2) << "3 must span from 1's level to 2's (gap of one)";
}

TEST(Layout, ContradictionsAreExplainedByAMinimalConflict) {
  auto r = solve_depths(tiny({{RuleKind::Include, 1, 2, "first"}, {RuleKind::Include, 2, 1, "second"},
                              {RuleKind::Interact, 3, 4, "unrelated"}, {RuleKind::Include, 1, 5, "harmless"}}),
                        {});
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->status, LayoutStatus::Infeasible);
  ASSERT_EQ(r->conflict.size(), 2u);
  EXPECT_EQ(r->conflict[0].reason, "first");
  EXPECT_EQ(r->conflict[1].reason, "second");
}

TEST(Layout, CheckerRejectsAWrongSolution) {
  const Orientation o = tiny({{RuleKind::Include, 1, 2, "t"}, {RuleKind::LayerHinge, 2, 3, "t"}});
  auto good = solve_depths(o, {});
  ASSERT_TRUE(good.has_value());
  EXPECT_FALSE(check_layout(o, *good).has_value());
  Layout bad = *good;
  bad.intervals[2] = bad.intervals[1];  // B as thick as A: not strictly included
  bad.objective = 0;
  for (const auto& [n, i] : bad.intervals) bad.objective += i.h - i.l;
  const auto why = check_layout(o, bad);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("P1 includes P2"), std::string::npos) << *why;
}

}  // namespace
}  // namespace mechfab

namespace mechfab {
namespace {

// Figure 2: with inclusion, more axles are held on both sides than with layering.
TEST(Layout, WheelInclusionSupportsMoreHingesThanLayering) {
  const Observations& obs = test::example("wheel.phn").observations;
  auto inclusion = layout_mechanism(obs, SolveOptions{}, LayoutMode::Inclusion);
  auto layering = layout_mechanism(obs, SolveOptions{}, LayoutMode::Layering);
  ASSERT_TRUE(inclusion && layering);
  ASSERT_EQ(inclusion->layout.status, LayoutStatus::Optimal);
  ASSERT_EQ(layering->layout.status, LayoutStatus::Optimal);
  const HingeSupport a = hinge_support(obs, inclusion->orientation), b = hinge_support(obs, layering->orientation);
  EXPECT_EQ(a.total, b.total);
  EXPECT_GT(a.both_sides, b.both_sides);
  EXPECT_FALSE(check_layout(layering->orientation, layering->layout).has_value());
  for (const Rule& r : layering->orientation.rules) {
    if (r.kind == RuleKind::Include) {
      EXPECT_EQ(r.a, kChassisNode) << "the baseline includes nothing but in the chassis";
    }
  }
}

// The layering baseline of a part that only slides on the background (no joint, no overlap
// with anything: glue.phz, slide.phz at --layout layering): the contact brings the chassis in,
// which holds the part. Its rules named the chassis without giving it an interval, and the
// depth solver's check failed with "map::at" (exit 4).
TEST(Layout, TheLayeringBaselineOfAPartOnlyTouchingTheBackgroundHasTheChassis) {
  Observations obs;
  obs.parts = {5, 6};
  obs.contacts = {{kChassisNode, 5, 3}};
  obs.joints = {{kChassisNode, 6, 0}};
  const Orientation o = layering_baseline(obs);
  EXPECT_NE(std::find(o.nodes.begin(), o.nodes.end(), kChassisNode), o.nodes.end());
  for (const Rule& r : o.rules)
    for (const NodeId n : {r.a, r.b}) EXPECT_NE(std::find(o.nodes.begin(), o.nodes.end(), n), o.nodes.end()) << describe(r);
  auto layering = layout_mechanism(obs, SolveOptions{}, LayoutMode::Layering);
  ASSERT_TRUE(layering) << layering.error().message;
  EXPECT_FALSE(check_layout(layering->orientation, layering->layout).has_value());
  Observations alone;  // only the contact: the chassis still comes in
  alone.parts = {5};
  alone.contacts = {{kChassisNode, 5, 3}};
  auto one = layout_mechanism(alone, SolveOptions{}, LayoutMode::Layering);
  ASSERT_TRUE(one) << one.error().message;
  EXPECT_TRUE(one->layout.intervals.contains(kChassisNode));
}

}  // namespace
}  // namespace mechfab

#include "scenes/synthetic_graphs.hpp"

namespace mechfab {
namespace {

// Two independent back ends must agree on every proven optimum (and pass the checker).
TEST(Layout, Z3AndCbcAgreeOnTheOptimum) {
  std::vector<Orientation> problems;
  for (const char* name : {"gear-pair.phn", "gear-train.phn", "three-leg.phn", "wheel.phn", "eagle.phn"})
    problems.push_back(orient_graph(test::example(name).observations));
  for (const int parts : {10, 25}) problems.push_back(orient_graph(scenes::synthetic_mechanism(parts)));
  for (const Orientation& o : problems) {
    SolveOptions z3, cbc;
    cbc.solver = DepthSolver::Cbc;
    auto a = solve_depths(o, z3);
    auto b = solve_depths(o, cbc);
    ASSERT_TRUE(a && b);
    ASSERT_EQ(a->status, b->status);
    if (a->status == LayoutStatus::Optimal) {
      EXPECT_EQ(a->objective, b->objective);
      EXPECT_FALSE(check_layout(o, *b).has_value());
    }
  }
}

// A component held by one node (the chassis holding every part) is solved group by group,
// conditioned on the holder's width: on random held models its optimum must be the one the
// whole model has, found by the other back end (CBC solves the model at once), and so must
// its infeasibility.
TEST(Layout, AHeldModelSolvedGroupByGroupHasTheWholeModelsOptimum) {
  std::mt19937 rng(11);
  int optimal = 0, infeasible = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 4 + static_cast<int>(rng() % 6);  // parts 2..n+1, the holder 1
    std::vector<Rule> rules;
    for (NodeId p = 2; p <= n + 1; ++p) rules.push_back({RuleKind::Include, 1, p, "held"});
    const int extra = static_cast<int>(rng() % static_cast<unsigned>(n + 2));
    for (int k = 0; k < extra; ++k) {
      const NodeId a = 2 + static_cast<NodeId>(rng() % static_cast<unsigned>(n));
      const NodeId b = 2 + static_cast<NodeId>(rng() % static_cast<unsigned>(n));
      if (a == b) continue;
      const RuleKind kinds[] = {RuleKind::Include, RuleKind::LayerOverlap, RuleKind::LayerHinge, RuleKind::Interact,
                                RuleKind::Below};
      const RuleKind kind = kinds[rng() % 5];
      if (kind == RuleKind::Include && a > b) continue;  // no inclusion cycle by construction
      rules.push_back({kind, a, b, "random"});
    }
    const Orientation o = tiny(rules);
    SolveOptions z3, cbc;
    cbc.solver = DepthSolver::Cbc;
    SolveOptions quiet;  // as the handles' solves ask: no conflict wanted
    quiet.explain = false;
    auto a = solve_depths(o, z3);
    auto b = solve_depths(o, cbc);
    auto c = solve_depths(o, quiet);
    ASSERT_TRUE(a && b && c) << "trial " << trial;
    ASSERT_EQ(a->status, b->status) << "trial " << trial;
    ASSERT_EQ(c->status, b->status) << "trial " << trial;
    if (c->status != LayoutStatus::Infeasible) {
      EXPECT_EQ(c->objective, b->objective) << "trial " << trial;
    }
    if (a->status == LayoutStatus::Infeasible) {
      ++infeasible;
      EXPECT_FALSE(a->conflict.empty()) << "trial " << trial;
      continue;
    }
    ++optimal;
    EXPECT_EQ(a->status, LayoutStatus::Optimal) << "trial " << trial;
    EXPECT_EQ(a->objective, b->objective) << "trial " << trial;
    EXPECT_EQ(a->bound, a->objective) << "trial " << trial;
    EXPECT_FALSE(check_layout(o, *a).has_value()) << "trial " << trial;
  }
  EXPECT_GT(optimal, 10);
  EXPECT_GT(infeasible, 0);
}

// A held model whose parts form one group is solved whole, also when no conflict is asked for:
// the handles' solves (explain off) took "one group" for "no answer", and the oscillating
// engine's flywheel (examples/zoo) lost the handle that this layout gives it.
TEST(Layout, AHeldModelOfOneGroupIsSolvedWholeWithoutAConflictAsked) {
  const NodeId chassis = 1, flywheel = 5, rod = 6, cylinder = 7;
  const Orientation o = tiny({{RuleKind::Include, chassis, flywheel, "held"},
                              {RuleKind::Include, chassis, rod, "held"},
                              {RuleKind::Include, chassis, cylinder, "held"},
                              {RuleKind::LayerOverlap, flywheel, cylinder, "overlap, inclusion blocked"},
                              {RuleKind::LayerHinge, flywheel, rod, "hinge, inclusion blocked"},
                              {RuleKind::Interact, rod, cylinder, "contact"},
                              {RuleKind::Below, rod, flywheel, "handle"},
                              {RuleKind::Below, cylinder, flywheel, "handle"}});
  for (const bool explain : {true, false}) {
    SolveOptions so;
    so.explain = explain;
    auto r = solve_depths(o, so);
    ASSERT_TRUE(r.has_value()) << r.error().message;
    ASSERT_EQ(r->status, LayoutStatus::Optimal) << "explain " << explain;
    EXPECT_EQ(r->objective, 5);  // chassis [0, 4], cylinder [1, 1], rod [1, 2], flywheel [3, 3]
    EXPECT_FALSE(check_layout(o, *r).has_value());
  }
}

// Issue 16, item 5: scripts/bench's mixed-100 (25 gear-and-link units in one chassis), whose
// whole model Z3 could not prove in 30 s (184 against a bound of 156) and CBC neither (182
// against 160), is proven optimal within a few seconds once the chassis' groups are solved
// apart. The fixture is its analysis as `mechfab build --stop-after analyze` dumps it (the
// scene: `mechfab_stagebench gen mixed 100`); 182 is also the best Gecode finds.
TEST(Layout, TheHundredPartMixedMechanismIsProvenOptimal) {
  auto obs = observations_from_json(test::read_text(test::source_dir() / "tests/fixtures/mixed-100.observations.json"));
  ASSERT_TRUE(obs.has_value()) << obs.error().message;
  SolveOptions so;
  so.time_limit_s = 10.0;
  auto r = layout_mechanism(*obs, so);
  ASSERT_TRUE(r.has_value()) << r.error().message;
  EXPECT_EQ(r->layout.status, LayoutStatus::Optimal);
  EXPECT_EQ(r->layout.objective, 182);
  EXPECT_EQ(r->layout.bound, r->layout.objective);
  EXPECT_FALSE(check_layout(r->orientation, r->layout).has_value());
}

}  // namespace
}  // namespace mechfab

namespace mechfab {
namespace {

// Random observation graphs, dense in contradictions: every orientation must keep its own
// rules however many layerings it meets on the way (the walk goes on after a layering
// instead of restarting when that changes nothing, so a missed check would show here).
TEST(Layout, OrientationsOfDenseRandomGraphsKeepEveryRule) {
  int contradictions = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    std::mt19937 rng(seed);
    const int n = 8 + static_cast<int>(seed % 5) * 6;
    auto pick = [&] { return static_cast<NodeId>(1 + rng() % static_cast<unsigned>(n)); };
    Observations o;
    for (int p = 1; p <= n; ++p) o.parts.push_back(p);
    std::set<std::pair<NodeId, NodeId>> used;
    auto fresh = [&](NodeId a, NodeId b) { return a != b && used.insert({std::min(a, b), std::max(a, b)}).second; };
    for (int k = 0; k < n; ++k)
      if (const NodeId a = pick(), b = pick(); fresh(a, b)) o.joints.push_back({std::min(a, b), std::max(a, b), 0});
    for (int k = 0; k < 2 * n; ++k)
      if (const NodeId a = pick(), b = pick(); fresh(a, b)) o.overlaps.push_back({std::min(a, b), std::max(a, b), 0});
    for (int k = 0; k < n; ++k)
      if (const NodeId a = pick(), b = pick(); fresh(a, b)) o.contacts.push_back({std::min(a, b), std::max(a, b), 0});
    for (int k = 0; k < n / 2; ++k) {
      const NodePair& j = o.joints[rng() % o.joints.size()];
      if (const NodeId d = pick(); d != j.a && d != j.b) o.detachments.push_back({d, j.a, j.b, 0, 0});
    }
    const Orientation r = orient_graph(o);
    EXPECT_EQ(r.rules.size(), orient_graph(o).rules.size()) << "seed " << seed;
    contradictions += r.restarts;

    std::map<NodeId, std::set<NodeId>> below;  // descendants through the inclusions
    std::function<const std::set<NodeId>&(NodeId)> reach = [&](NodeId x) -> const std::set<NodeId>& {
      if (const auto it = below.find(x); it != below.end()) return it->second;
      std::set<NodeId> s;
      below[x];  // a cycle would stop here (and fail the first check below)
      for (const Rule& q : r.rules)
        if (q.kind == RuleKind::Include && q.a == x) {
          s.insert(q.b);
          const auto& t = reach(q.b);
          s.insert(t.begin(), t.end());
        }
      return below[x] = std::move(s);
    };
    std::set<std::pair<NodeId, NodeId>> decided;
    for (const Rule& q : r.rules) {
      if (q.kind == RuleKind::Include) {
        EXPECT_FALSE(reach(q.b).contains(q.a)) << "cycle: " << describe(q);
      }
      if (q.kind == RuleKind::LayerOverlap || q.kind == RuleKind::LayerHinge) {
        EXPECT_FALSE(reach(q.a).contains(q.b) || reach(q.b).contains(q.a)) << "nested: " << describe(q);
        for (const NodeId x : reach(q.a)) {
          EXPECT_FALSE(reach(q.b).contains(x)) << "common " << x << ": " << describe(q);
        }
      }
      if (q.kind != RuleKind::Interact && q.kind != RuleKind::SameSide) decided.insert({std::min(q.a, q.b), std::max(q.a, q.b)});
    }
    for (const NodePair& c : o.contacts)
      EXPECT_FALSE(reach(c.a).contains(c.b) || reach(c.b).contains(c.a)) << "seed " << seed << ": interacting " << c.a
                                                                        << " and " << c.b << " on one inclusion path";
    for (const auto& e : {o.joints, o.overlaps})
      for (const NodePair& p : e) {
        EXPECT_TRUE(decided.contains({p.a, p.b})) << "seed " << seed << ": " << p.a << "–" << p.b;
      }
  }
  EXPECT_GT(contradictions, 40);  // the walk did meet layerings
}

}  // namespace
}  // namespace mechfab
