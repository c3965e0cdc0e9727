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

// A ledge held on one side only is not a bridge, however short; down to a sliver of
// rounding noise, which is left out.
TEST(PrintFlat, ALedgeHeldOnOneSideIsNoBridge) {
  const Mesh m = stack({prism(0, 4, {rect(0, 0, 10, 10)}), prism(4, 6, {rect(0, 0, 12, 10)})});
  const SupportCheck c = check_support(m);
  EXPECT_TRUE(c.needs_support());
  EXPECT_NEAR(c.overhang_area_mm2, 20.0, 1e-6);
  const SupportCheck narrow = check_support(stack({prism(0, 4, {rect(0, 0, 10, 10)}), prism(4, 6, {rect(0, 0, 10.2, 10)})}));
  EXPECT_NEAR(narrow.overhang_area_mm2, 2.0, 1e-6) << "0.2 mm is a ledge";
  const SupportCheck sliver =
      check_support(stack({prism(0, 4, {rect(0, 0, 10, 10)}), prism(4, 6, {rect(0, 0, 10.0001, 10)})}));
  EXPECT_FALSE(sliver.needs_support());
  EXPECT_NEAR(sliver.slivers_mm2, 0.001, 1e-6);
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

namespace mechfab {
namespace {

Loop square_at(double x0, double y0, double side) { return rect(x0, y0, x0 + side, y0 + side); }

Loop disc(Vec2 c, double r, bool cw = false) {
  Loop l;
  for (int k = 0; k < 48; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 48 * (cw ? -1.0 : 1.0);
    l.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
  return on_grid(l);
}

// A dumbbell (wide, narrow, wide) prints neither way whole: it is cut once, where the
// narrow neck meets the upper plate, the lower piece upright and the upper one as it comes.
TEST(KitPlan, ASolidIsCutWhereItStopsPrintingOneWay) {
  const std::vector<Slab> slabs{prism(0, 2, {square_at(0, 0, 20)}), prism(2, 6, {square_at(8, 8, 4)}),
                                prism(6, 8, {square_at(0, 0, 20)})};
  auto pieces = cut_for_flat_print(5, "P5", slabs, Pose2{}, {}, {});
  ASSERT_TRUE(pieces.has_value()) << pieces.error().message;
  ASSERT_EQ(pieces->size(), 2u);
  EXPECT_EQ((*pieces)[0].name, "P5.1");
  EXPECT_EQ((*pieces)[0].last_slab, 1u);
  EXPECT_FALSE((*pieces)[0].flipped);
  EXPECT_EQ((*pieces)[1].name, "P5.2");
  EXPECT_EQ((*pieces)[1].first_slab, 2u);
  EXPECT_NEAR((*pieces)[1].z0_mm, 6.0, 1e-12);
  double volume = 0.0;
  for (const KitPiece& p : *pieces) {
    EXPECT_FALSE(p.support.needs_support()) << p.name;
    EXPECT_NEAR(lowest_z(p.mesh), 0.0, 1e-12) << p.name;
    volume += mesh_volume(p.mesh);
  }
  EXPECT_NEAR(volume, 800.0 + 64.0 + 800.0, 1e-6) << "the pieces are the solid";
  // A mushroom is one piece, on its cap.
  auto mushroom = cut_for_flat_print(6, "P6", {prism(0, 5, {square_at(8, 8, 4)}), prism(5, 7, {square_at(0, 0, 20)})},
                                     Pose2{}, {}, {});
  ASSERT_TRUE(mushroom.has_value());
  ASSERT_EQ(mushroom->size(), 1u);
  EXPECT_EQ(mushroom->front().name, "P6");
  EXPECT_TRUE(mushroom->front().flipped);
  // A cut asked for is kept, even where the solid would print whole.
  auto asked = cut_for_flat_print(6, "P6", {prism(0, 5, {square_at(0, 0, 20)}), prism(5, 7, {square_at(0, 0, 20)})},
                                  Pose2{}, {1}, {});
  ASSERT_TRUE(asked.has_value());
  EXPECT_EQ(asked->size(), 2u);
}

// A bar turning on an axle between the two plates of its holder (an included hinge): the
// holder is cut above the axle, and the kit goes together as holder's plate with its axle,
// the bar over the axle, the holder's upper plate.
TEST(KitPlan, AHolderIsCutOpenForWhatItHolds) {
  const Vec2 axis{10, 10};
  const KitSolid holder{1, "P1",
                        {prism(0, 2, {square_at(0, 0, 20)}), prism(2, 4.4, {disc(axis, 2.5)}),
                         prism(4.4, 6.4, {square_at(0, 0, 20)})},
                        Pose2{}};
  const KitSolid bar{2, "P2", {prism(2.4, 4.4, {rect(5, 5, 40, 15), disc(axis, 2.9, true)})}, Pose2{}};
  auto plan = plan_kit({holder, bar});
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_TRUE(plan->problems.empty());
  ASSERT_EQ(plan->pieces.size(), 3u);
  std::vector<std::string> order;
  for (const std::size_t i : plan->assembly.order) order.push_back(plan->pieces[i].name);
  EXPECT_EQ(order, (std::vector<std::string>{"P1.1", "P2", "P1.2"}));
  for (const KitPiece& p : plan->pieces) EXPECT_FALSE(p.support.needs_support()) << p.name;
  // Moved in the world, the same: the rest poses place the solids.
  const Pose2 moved{100.0, -50.0, 0.7};
  KitSolid h2 = holder, b2 = bar;
  h2.rest_mm = b2.rest_mm = moved;
  auto again = plan_kit({h2, b2});
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->assembly.order, plan->assembly.order);
  // The bar held apart in the plane: it rests on nothing, and the holder's upper plate
  // only on the holder's own lower piece.
  KitSolid far = bar;
  far.rest_mm = Pose2{200.0, 0.0, 0.0};
  auto apart = plan_kit({holder, far});
  ASSERT_TRUE(apart.has_value());
  ASSERT_EQ(apart->pieces.size(), 3u);
  EXPECT_TRUE(apart->assembly.rests_on[2].empty());
  EXPECT_EQ(apart->assembly.rests_on[1], (std::vector<std::size_t>{0}));
}

}  // namespace
}  // namespace mechfab

namespace mechfab {
namespace {

double volume_of(const KitPiece& p) { return mesh_volume(p.mesh); }

// The holder's two pieces are joined by a square peg on its axle's end (the lower piece's
// cut face is up as printed) in a socket in the upper plate: the widest peg whose corner,
// fit and wall fit in the axle (r 2.5 mm: 2.0 mm), as deep as the 2 mm plate leaves a
// 0.8 mm wall beyond (1.0 mm).
TEST(KitPlan, PiecesOfOnePartArePeggedTogether) {
  const Vec2 axis{10, 10};
  const KitSolid holder{1, "P1",
                        {prism(0, 2, {square_at(0, 0, 20)}), prism(2, 4.4, {disc(axis, 2.5)}),
                         prism(4.4, 6.4, {square_at(0, 0, 20)})},
                        Pose2{}};
  const KitOptions o;
  auto plan = plan_kit({holder}, o);
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_TRUE(plan->problems.empty());
  ASSERT_EQ(plan->joints.size(), 1u);
  const KitJoint& j = plan->joints.front();
  EXPECT_EQ(j.kind, PegKind::OnLower);
  EXPECT_NEAR(j.z_mm, 4.4, 1e-12);
  EXPECT_NEAR(j.side_mm, 2.0, 1e-9);
  EXPECT_NEAR(j.depth_mm, 1.0, 1e-9);
  ASSERT_EQ(j.pegs_mm.size(), 1u);
  EXPECT_NEAR(j.pegs_mm[0].x, axis.x, 0.2);
  EXPECT_NEAR(j.pegs_mm[0].y, axis.y, 0.2);
  // The peg adds its volume to the lower piece and the socket takes its own from the upper.
  const double axle = region_area({disc(axis, 2.5)}) * 2.4;
  const double peg = 2.0 * 2.0 * (1.0 - o.peg_fit_mm), socket = 2.2 * 2.2 * 1.0;
  EXPECT_NEAR(volume_of(plan->pieces[j.lower]), 800.0 + axle + peg, 1e-3);
  EXPECT_NEAR(volume_of(plan->pieces[j.upper]), 800.0 - socket, 1e-3);
  for (const KitPiece& p : plan->pieces) EXPECT_FALSE(p.support.needs_support()) << p.name;
}

// A spool on its side: a stem under a wide flange prints only flipped, a narrower flange
// under a stem only upright. Neither cut face is up as printed, so a separate dowel joins
// them, with a socket in each; it stands on the bed and goes in after the lower piece.
TEST(KitPlan, CutFacesBothOnTheBedGetADowel) {
  const KitSolid spool{3, "P3",
                       {prism(0, 2, {square_at(8, 8, 4)}), prism(2, 4, {square_at(0, 0, 20)}),
                        prism(4, 6, {square_at(1, 1, 18)}), prism(6, 8, {square_at(8, 8, 4)})},
                       Pose2{}};
  auto plan = plan_kit({spool});
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_TRUE(plan->problems.empty()) << plan->problems.front();
  ASSERT_EQ(plan->joints.size(), 1u);
  const KitJoint& j = plan->joints.front();
  EXPECT_EQ(j.kind, PegKind::Dowel);
  EXPECT_NEAR(j.side_mm, 2.4, 1e-9);
  ASSERT_EQ(j.dowels.size(), j.pegs_mm.size());
  ASSERT_EQ(plan->pieces.size(), 3u);
  const KitPiece& dowel = plan->pieces[j.dowels.front()];
  EXPECT_EQ(dowel.name, "P3.peg1");
  EXPECT_FALSE(dowel.support.needs_support());
  std::vector<std::string> order;
  for (const std::size_t i : plan->assembly.order) order.push_back(plan->pieces[i].name);
  EXPECT_EQ(order, (std::vector<std::string>{"P3.1", "P3.peg1", "P3.2"}));
}

}  // namespace
}  // namespace mechfab

namespace mechfab {
namespace {

Mesh block_mesh(double w, double h, double t) {
  auto m = mesh_stack({Slab{0, t, {rect(0, 0, w, h)}, {rect(0, 0, w, h)}}});
  EXPECT_TRUE(m.has_value());
  return m ? *m : Mesh{};
}

KitPiece laid_piece(std::string name, Mesh part_mesh, Pose2 rest) {
  KitPiece p;
  p.name = std::move(name);
  p.rest_mm = rest;
  const LaidFlat laid = lay_flat(part_mesh);
  p.print_pose = laid.pose;
  p.mesh = laid.mesh;
  p.support = laid.support;
  p.slabs = {};
  return p;
}

// Pieces go onto plates inside the bed's margins without touching, a new plate when one is
// full; a piece longer than the bed's width one way is turned; the poses take every piece
// from its plate back to where it is assembled.
TEST(KitPack, PiecesArePackedOnPlatesAndGoBackWhereTheyBelong) {
  KitPlan plan;
  const Pose2 rest{30.0, -12.0, 0.4};
  plan.pieces.push_back(laid_piece("P1", block_mesh(150, 60, 2), rest));   // fills most of a plate
  plan.pieces.push_back(laid_piece("P2", block_mesh(150, 60, 2), Pose2{}));
  plan.pieces.push_back(laid_piece("P3", block_mesh(30, 170, 2), Pose2{}));  // turned to lie along x
  plan.pieces.push_back(laid_piece("P4", block_mesh(20, 20, 3), Pose2{}));
  const Kit kit = pack_kit(plan, {200.0, 120.0}, 5.0);
  EXPECT_TRUE(kit.problems.empty());
  ASSERT_EQ(kit.placements.size(), 4u);
  EXPECT_TRUE(kit.placements[2].turned);
  EXPECT_GE(kit.plates, 2);
  struct Box {
    int plate;
    double x0, y0, x1, y1;
  };
  std::vector<Box> boxes;
  for (std::size_t i = 0; i < 4; ++i) {
    const KitPiece& p = kit.plan.pieces[i];
    const Mesh on_plate = posed(posed(p.mesh, inverse(p.print_pose)), plate_pose(p, kit.placements[i]));
    Box b{kit.placements[i].plate, 1e300, 1e300, -1e300, -1e300};
    for (const Vec3& v : on_plate.vertices) {
      b = {b.plate, std::min(b.x0, v.x), std::min(b.y0, v.y), std::max(b.x1, v.x), std::max(b.y1, v.y)};
      EXPECT_GE(v.z, -1e-9);
    }
    EXPECT_GE(b.x0, 5.0 - 1e-9) << p.name;
    EXPECT_GE(b.y0, 5.0 - 1e-9) << p.name;
    EXPECT_LE(b.x1, 195.0 + 1e-9) << p.name;
    EXPECT_LE(b.y1, 115.0 + 1e-9) << p.name;
    boxes.push_back(b);
    // Back from the plate: the part's mesh where the rest pose puts it.
    const Mesh back = posed(on_plate, assembly_pose(p, kit.placements[i]));
    const Mesh part = posed(p.mesh, inverse(p.print_pose));
    ASSERT_EQ(back.vertices.size(), part.vertices.size());
    const double c = std::cos(p.rest_mm.angle_rad), s = std::sin(p.rest_mm.angle_rad);
    for (std::size_t k = 0; k < part.vertices.size(); ++k) {
      const Vec3 v = part.vertices[k];
      EXPECT_NEAR(back.vertices[k].x, c * v.x - s * v.y + p.rest_mm.x_m, 1e-9);
      EXPECT_NEAR(back.vertices[k].y, s * v.x + c * v.y + p.rest_mm.y_m, 1e-9);
      EXPECT_NEAR(back.vertices[k].z, v.z, 1e-9);
    }
  }
  for (std::size_t i = 0; i < boxes.size(); ++i)
    for (std::size_t j = i + 1; j < boxes.size(); ++j) {
      if (boxes[i].plate != boxes[j].plate) continue;
      const bool apart = boxes[i].x1 + 5.0 <= boxes[j].x0 + 1e-9 || boxes[j].x1 + 5.0 <= boxes[i].x0 + 1e-9 ||
                         boxes[i].y1 + 5.0 <= boxes[j].y0 + 1e-9 || boxes[j].y1 + 5.0 <= boxes[i].y0 + 1e-9;
      EXPECT_TRUE(apart) << i << " and " << j << " on plate " << boxes[i].plate;
    }
  // Larger than the bed either way: a problem, in the maker's words.
  KitPlan big;
  big.pieces.push_back(laid_piece("P9", block_mesh(250, 250, 2), Pose2{}));
  const Kit none = pack_kit(big, {200.0, 200.0}, 5.0);
  ASSERT_EQ(none.problems.size(), 1u);
  EXPECT_NE(none.problems.front().find("P9 is 250 × 250 mm"), std::string::npos) << none.problems.front();
  // What keeps a kit from being made, said once: the plan's problems, then the packing's.
  big.problems.push_back("P3 and P4 meet on 1.0 mm² only");
  const Kit both = pack_kit(big, {200.0, 200.0}, 5.0);
  ASSERT_EQ(both.all_problems().size(), 2u);
  EXPECT_EQ(both.all_problems().front(), "P3 and P4 meet on 1.0 mm² only");
  EXPECT_EQ(both.all_problems().back(), none.problems.front());
  EXPECT_TRUE(pack_kit(KitPlan{}, {200.0, 200.0}, 5.0).all_problems().empty());
}

}  // namespace
}  // namespace mechfab

namespace mechfab {
namespace {

// Two parts welded side by side (a gear and the arm fused to it, at one level, touching face
// to face) and a third on top: one solid, in the world, united level by level; a knob's cone
// that another part shares a height with cannot be, and says so.
TEST(KitBody, FusedPartsAreOneSolid) {
  const KitSolid left{1, "P1", {prism(0, 2, {rect(0, 0, 10, 10)})}, Pose2{100.0, 0.0, 0.0}};
  const KitSolid right{2, "P2", {prism(0, 2, {rect(0, 0, 10, 10)})}, Pose2{110.0, 0.0, 0.0}};
  const KitSolid cap{3, "P3", {prism(2, 3, {rect(-5, -5, 5, 5)})}, Pose2{110.0, 5.0, 0.0}};
  auto fused = fuse_solids({left, right, cap});
  ASSERT_TRUE(fused.has_value()) << fused.error().message;
  EXPECT_EQ(fused->name, "P1+P2+P3");
  EXPECT_EQ(fused->part, 1u);
  ASSERT_EQ(fused->slabs.size(), 2u);
  EXPECT_NEAR(fused->slabs[0].z1_mm, 2.0, 1e-12);
  EXPECT_EQ(region_pieces(fused->slabs[0].bottom).size(), 1u) << "the two halves are one";
  EXPECT_NEAR(region_area(fused->slabs[0].bottom), 200.0, 1e-3);
  const Box2 b = bounds(fused->slabs[0].bottom);
  EXPECT_NEAR(b.min.x, 100.0, 1e-6);
  EXPECT_NEAR(b.max.x, 120.0, 1e-6);
  EXPECT_NEAR(region_area(fused->slabs[1].bottom), 100.0, 1e-9);
  // A part sharing a height with another part's tapered slab.
  Slab cone{0, 2, {rect(2, 2, 8, 8)}, {rect(0, 0, 10, 10)}};
  const KitSolid knob{4, "P4", {cone}, Pose2{}};
  const KitSolid arm{5, "P5", {prism(1, 2, {rect(9, 0, 30, 5)})}, Pose2{}};
  auto no = fuse_solids({knob, arm});
  ASSERT_FALSE(no.has_value());
  EXPECT_EQ(no.error().code, ErrorCode::NotFabricable);
  EXPECT_NE(no.error().message.find("P4 is fused to P5 where it tapers"), std::string::npos) << no.error().message;
  // One part: itself.
  auto one = fuse_solids({left});
  ASSERT_TRUE(one.has_value());
  EXPECT_EQ(one->slabs.size(), 1u);
  EXPECT_EQ(one->name, "P1");
}

}  // namespace
}  // namespace mechfab
