// The verify stage: the examples verify clean over every frame, and the check can fail
// (a solid whose carving was taken away is caught as a collision, with frame and level).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <map>
#include <memory>

#include "mechfab_support/built_support.hpp"

namespace mechfab {
namespace {

using test::Built;

// Fresh solids: some tests take part of them away.
std::unique_ptr<Built> build(const std::string& name, LayoutMode mode = LayoutMode::Inclusion) {
  return test::build_through(test::example(name), test::Through::Chassis, mode);
}

Verification verified(const std::string& name, const Built& b) {
  const auto& s = test::example(name);
  auto v = verify(s.scene, s.trajectory, s.observations, b.geometry, b.chassis.present ? &b.chassis : nullptr,
                  test::verify_options(b));
  if (!v) throw std::runtime_error(to_string(v.error()));
  return *v;
}

// A part's outline as drawn (part frame, mm): what it would be without any carving.
Region uncarved(const Scene& scene, GeomId id, double scale_mm_per_m) {
  const Geom& g = *std::find_if(scene.geoms.begin(), scene.geoms.end(), [&](const Geom& x) { return x.id == id; });
  Region outline;
  for (const Loop& l : local_outline(g, 96)) {
    Loop m;
    for (const Vec2& p : l) m.push_back({p.x * scale_mm_per_m, p.y * scale_mm_per_m});
    outline.push_back(m);
  }
  return outline;
}

class Verified : public ::testing::TestWithParam<const char*> {};

// Every buildable example (four-bars.phn is refused by the layout, see the CLI tests).
TEST_P(Verified, ExampleHasNoCollisionAndKeepsItsContacts) {
  const auto b = build(GetParam());
  const Verification v = verified(GetParam(), *b);
  EXPECT_TRUE(v.ok()) << (v.failures.empty() ? "" : v.failures.front());
  EXPECT_EQ(v.collisions, 0);
  EXPECT_EQ(v.lost_contacts, 0);
  EXPECT_EQ(v.bad_hinges, 0);
  EXPECT_TRUE(v.fits_bed);
  EXPECT_EQ(v.clearance_deficits, 0) << (v.failures.empty() ? "" : v.failures.front());
  const double clr = b->options.geometry.clearance_mm, tol = VerifyOptions{}.clearance_tolerance_mm;
  EXPECT_GE(v.min_clearance_mm, 0.5 * clr - tol);
  for (const PairClearance& p : v.pairs) {
    EXPECT_TRUE(p.required_mm == clr || p.required_mm == 0.5 * clr) << node_name(p.a) << "-" << node_name(p.b);
    EXPECT_GE(p.min_mm, p.required_mm - tol) << node_name(p.a) << "-" << node_name(p.b) << " at frame " << p.frame;
  }
  for (const ContactCheck& c : v.contacts) EXPECT_TRUE(c.ok) << node_name(c.a) << "-" << node_name(c.b);
  EXPECT_EQ(v.bodies_in_pieces, 0);
  EXPECT_EQ(v.unheld_axles, 0);
  for (const HingeCheck& h : v.hinges) EXPECT_TRUE(h.held) << node_name(h.other) << " on " << node_name(h.owner);
  EXPECT_GT(v.mesh_check_frames, 0);
  EXPECT_EQ(v.mesh_check_disagreements, 0);
  for (const BodyCheck& body : v.bodies) EXPECT_EQ(body.pieces, 1) << node_name(body.parts.front());
  EXPECT_EQ(v.thin_features, 0) << (v.failures.empty() ? "" : v.failures.front());
  ASSERT_TRUE(v.thinnest_feature_mm.has_value());
  EXPECT_GE(*v.thinnest_feature_mm, b->options.geometry.min_wall_mm - VerifyOptions{}.feature_tolerance_mm);
  EXPECT_EQ(v.features.size(), std::count_if(b->geometry.parts.begin(), b->geometry.parts.end(),
                                             [](const PartSolid& p) { return !p.mesh.triangles.empty(); }));
  int frames = 0;
  for (const PairClearance& p : v.pairs) frames += p.frames_checked;
  EXPECT_GT(frames, 0);
}

INSTANTIATE_TEST_SUITE_P(Examples, Verified,
                         ::testing::Values("gear-pair.phn", "gear-train.phn", "erase.phn", "detach.phn", "wheel.phn",
                                           "three-leg.phn", "rack-slider.phn", "scissor.phn", "eagle.phn", "frogger.phn"),
                         [](const auto& param_info) { return test::example_test_name(param_info.param); });

// A 0.4 mm wall, 6 mm long, standing out of one part of erase: it is thinner than
// --min-wall-mm 0.8 and the verification says which part, how thin and where.
TEST(Verify, CatchesAWallThinnerThanTheMinimum) {
  auto b = build("erase.phn");
  const Verification clean = verified("erase.phn", *b);
  ASSERT_EQ(clean.thin_features, 0);
  PartSolid& p = b->geometry.parts.front();
  Slab& sl = p.slabs.front();
  const Box2 box = bounds(sl.bottom);
  const double x = 0.5 * (box.min.x + box.max.x);
  const Region wall{{{x - 0.2, box.max.y - 1.0}, {x + 0.2, box.max.y - 1.0}, {x + 0.2, box.max.y + 5.0}, {x - 0.2, box.max.y + 5.0}}};
  sl.bottom = sl.top = union_of({sl.bottom, wall});
  const Verification v = verified("erase.phn", *b);
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(v.thin_features, 1);
  ASSERT_TRUE(v.thinnest_feature_mm.has_value());
  EXPECT_NEAR(*v.thinnest_feature_mm, 0.4, 0.02);
  const std::string want = fmt::format("{} has a feature {:.2f} mm thin", p.name, *v.thinnest_feature_mm);
  EXPECT_TRUE(std::any_of(v.failures.begin(), v.failures.end(), [&](const std::string& f) { return f.find(want) == 0; }))
      << (v.failures.empty() ? "" : v.failures.front());
}

// Take back the carving of the crank of three-leg at one leg's levels: the verifier must
// report that leg colliding with it, at one of those levels.
TEST(Verify, CatchesASolidWhoseCarvingWasRemoved) {
  auto b = build("three-leg.phn");
  const auto& s = test::example("three-leg.phn");
  const Region outline = uncarved(s.scene, 5, b->options.geometry.scale_mm_per_m);
  PartSolid* crank = nullptr;
  const PartSolid* leg = nullptr;
  for (PartSolid& p : b->geometry.parts) {
    if (p.node == 5) crank = &p;
    if (p.node == 6) leg = &p;
  }
  ASSERT_TRUE(crank && leg);
  const double z0 = leg->slabs.front().z0_mm, z1 = leg->slabs.back().z1_mm;
  int replaced = 0;
  for (Slab& sl : crank->slabs)
    if (sl.z0_mm < z1 && sl.z1_mm > z0) {
      sl.bottom = sl.top = outline;
      ++replaced;
    }
  ASSERT_GT(replaced, 0);
  const Verification v = verified("three-leg.phn", *b);
  EXPECT_FALSE(v.ok());
  EXPECT_GT(v.collisions, 0);
  bool found = false;
  for (const PairClearance& p : v.pairs)
    if (p.collision && ((p.a == 5 && p.b == 6) || (p.a == 6 && p.b == 5))) {
      found = true;
      EXPECT_GT(p.z_mm, z0 - 1e-6);
      EXPECT_LT(p.z_mm, z1 + 1e-6);
      EXPECT_GE(p.frame, 0);
    }
  EXPECT_TRUE(found) << "the leg P6 must collide with the uncarved crank";
  bool said = false;
  for (const std::string& f : v.failures) said = said || (f.find("P5 and P6 collide") != std::string::npos);
  EXPECT_TRUE(said);
}

// The crank's mesh remade from its uncarved slabs: the exact mesh check (CGAL) finds the
// meshes meeting where the slab replay found the collision, so the two agree.
TEST(Verify, TheMeshCheckAgreesOnACollision) {
  auto b = build("three-leg.phn");
  const auto& s = test::example("three-leg.phn");
  const Region outline = uncarved(s.scene, 5, b->options.geometry.scale_mm_per_m);
  PartSolid& crank = *std::find_if(b->geometry.parts.begin(), b->geometry.parts.end(), [](const PartSolid& p) { return p.node == 5; });
  for (Slab& sl : crank.slabs)
    if (sl.bottom == sl.top) sl.bottom = sl.top = outline;
  auto mesh = mesh_stack(crank.slabs);
  ASSERT_TRUE(mesh);
  crank.mesh = std::move(*mesh);
  const Verification v = verified("three-leg.phn", *b);
  EXPECT_GT(v.collisions, 0);
  EXPECT_GT(v.mesh_check_frames, 0);
  EXPECT_EQ(v.mesh_check_disagreements, 0) << (v.failures.empty() ? "" : v.failures.back());
}

// A mesh that is not the one the slabs describe (a leg's mesh swapped for the crank's,
// placed where the crank is at the pair's closest frame) is caught as a disagreement.
TEST(Verify, TheMeshCheckCatchesAMeshTheSlabsDoNotDescribe) {
  auto b = build("three-leg.phn");
  const Verification clean = verified("three-leg.phn", *b);
  ASSERT_TRUE(clean.ok());
  EXPECT_GT(clean.mesh_check_frames, 0);
  EXPECT_EQ(clean.mesh_check_disagreements, 0);
  const auto& s = test::example("three-leg.phn");
  const auto pair = std::find_if(clean.pairs.begin(), clean.pairs.end(), [](const PairClearance& p) {
    return (p.a == 5 || p.b == 5) && p.a != kChassisNode && p.b != kChassisNode;
  });
  ASSERT_NE(pair, clean.pairs.end());
  const NodeId other = pair->a == 5 ? pair->b : pair->a;
  const double k = b->options.geometry.scale_mm_per_m;
  auto pose_mm = [&](NodeId n) {
    const auto at = std::find(s.trajectory.geoms.begin(), s.trajectory.geoms.end(), n) - s.trajectory.geoms.begin();
    Pose2 q = s.trajectory.frames[static_cast<std::size_t>(pair->frame)].poses[static_cast<std::size_t>(at)];
    return Pose2{q.x_m * k, q.y_m * k, q.angle_rad};
  };
  PartSolid& crank = *std::find_if(b->geometry.parts.begin(), b->geometry.parts.end(), [](const PartSolid& p) { return p.node == 5; });
  PartSolid& leg = *std::find_if(b->geometry.parts.begin(), b->geometry.parts.end(), [&](const PartSolid& p) { return p.node == other; });
  leg.mesh = posed(crank.mesh, compose(inverse(pose_mm(other)), pose_mm(5)));
  const Verification v = verified("three-leg.phn", *b);
  EXPECT_GE(v.mesh_check_disagreements, 1);
  EXPECT_FALSE(v.ok());
  EXPECT_TRUE(std::any_of(v.failures.begin(), v.failures.end(), [](const std::string& f) {
    return f.find("the exact mesh check disagrees with the slab replay") != std::string::npos;
  }));
}

// Grow the crank of three-leg by 0.2 mm where it is a prism: nothing collides, but the crank
// now comes closer to its neighbours than the clearance, which fails the verification with
// the pair, frame and height named.
TEST(Verify, CatchesAPairCloserThanTheClearance) {
  auto b = build("three-leg.phn");
  const Verification clean = verified("three-leg.phn", *b);
  ASSERT_TRUE(clean.ok());
  PartSolid& crank = *std::find_if(b->geometry.parts.begin(), b->geometry.parts.end(), [](const PartSolid& p) { return p.node == 5; });
  int grown = 0;
  for (Slab& sl : crank.slabs)
    if (sl.bottom == sl.top) {
      sl.bottom = sl.top = offset(sl.bottom, 0.2, 0.01);
      ++grown;
    }
  ASSERT_GT(grown, 0);
  const Verification v = verified("three-leg.phn", *b);
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(v.collisions, 0) << "0.2 mm more is still apart: a deficit, not a collision";
  EXPECT_GT(v.clearance_deficits, 0);
  const auto p = std::find_if(v.pairs.begin(), v.pairs.end(), [](const PairClearance& x) { return x.deficit; });
  ASSERT_NE(p, v.pairs.end());
  EXPECT_TRUE(p->a == 5 || p->b == 5);
  EXPECT_LT(p->min_mm, p->required_mm - VerifyOptions{}.clearance_tolerance_mm);
  EXPECT_GT(p->min_mm, 0.0);
  const std::string said = fmt::format("{} and {} come within", node_name(p->a), node_name(p->b));
  EXPECT_TRUE(std::any_of(v.failures.begin(), v.failures.end(), [&](const std::string& f) {
    return f.find(said) != std::string::npos && f.find(fmt::format("frame {}", p->frame)) != std::string::npos;
  })) << said;
}

// Frames are skipped only where a pair is proven no closer than its best so far minus
// `exact_to_mm`: every pair's minimum agrees with a replay that skips nothing it cannot
// prove (exact_to_mm = 0), to within that figure.
TEST(Verify, SkippedFramesNeverHideACloserApproach) {
  const auto& b = test::built_example("scissor.phn", test::Through::Chassis);
  const auto& s = test::example("scissor.phn");
  VerifyOptions exact = test::verify_options(b);
  exact.exact_to_mm = 0.0;
  const auto fast = verify(s.scene, s.trajectory, s.observations, b.geometry, b.chassis.present ? &b.chassis : nullptr,
                           test::verify_options(b));
  const auto slow = verify(s.scene, s.trajectory, s.observations, b.geometry, b.chassis.present ? &b.chassis : nullptr, exact);
  ASSERT_TRUE(fast && slow);
  ASSERT_EQ(fast->pairs.size(), slow->pairs.size());
  int more = 0;
  for (std::size_t k = 0; k < fast->pairs.size(); ++k) {
    EXPECT_GE(fast->pairs[k].min_mm, slow->pairs[k].min_mm - 1e-12);
    EXPECT_LE(fast->pairs[k].min_mm, slow->pairs[k].min_mm + VerifyOptions{}.exact_to_mm)
        << node_name(fast->pairs[k].a) << "-" << node_name(fast->pairs[k].b);
    more += slow->pairs[k].frames_checked > fast->pairs[k].frames_checked;
  }
  EXPECT_GT(more, 0) << "the default skips frames the exact replay measures";
}

// frogger's P10 is welded to P8 and printed fused to it. Moved 30 mm away in its own frame,
// it no longer touches P8: the body is in two pieces, named.
TEST(Verify, CatchesARigidBodyInPieces) {
  auto b = build("frogger.phn");
  const Verification clean = verified("frogger.phn", *b);
  const auto body = std::find_if(clean.bodies.begin(), clean.bodies.end(), [](const BodyCheck& x) {
    return x.parts == std::vector<NodeId>{8, 10};
  });
  ASSERT_NE(body, clean.bodies.end()) << "P8 and P10 are one rigid body";
  EXPECT_EQ(body->pieces, 1);
  PartSolid& p10 = *std::find_if(b->geometry.parts.begin(), b->geometry.parts.end(), [](const PartSolid& p) { return p.node == 10; });
  for (Slab& sl : p10.slabs) {
    sl.bottom = transformed(sl.bottom, Pose2{30.0, 0.0, 0.0});
    sl.top = transformed(sl.top, Pose2{30.0, 0.0, 0.0});
  }
  const Verification v = verified("frogger.phn", *b);
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(v.bodies_in_pieces, 1);
  const auto broken = std::find_if(v.bodies.begin(), v.bodies.end(), [](const BodyCheck& x) {
    return x.parts == std::vector<NodeId>{8, 10};
  });
  ASSERT_NE(broken, v.bodies.end());
  // P8, and each shell of P10 on its own (P10 is cut in two where it crosses P8's path, each
  // shell fused to P8 face to face).
  const int expected = 1 + p10.components;
  EXPECT_GE(p10.components, 1);
  EXPECT_EQ(broken->pieces, expected);
  ASSERT_EQ(broken->piece_names.size(), static_cast<std::size_t>(expected));
  EXPECT_TRUE(std::any_of(v.failures.begin(), v.failures.end(), [&](const std::string& f) {
    return f.find(fmt::format("the rigid body of P8, P10 would print in {} pieces", expected)) != std::string::npos;
  }));
}

// Two solids stacked with no gap in depth fuse where they lie over one another in the
// plane, wherever the pair also shares heights (an included part on its includer's axle).
// Grow the included part's top slab up to the includer's level above: the facing sides are
// replayed as one height, and the pair is a collision there.
TEST(Verify, SolidsStackedCloserThanTheSpacingKeepTheClearanceInThePlane) {
  auto b = build("three-leg.phn");
  ASSERT_TRUE(verified("three-leg.phn", *b).ok());
  const GeometryOptions& g = b->options.geometry;
  const BuiltJoint& j = *std::find_if(b->geometry.joints.begin(), b->geometry.joints.end(),
                                      [](const BuiltJoint& x) { return x.kind == JointKind::IncludedHinge; });
  PartSolid& other = *std::find_if(b->geometry.parts.begin(), b->geometry.parts.end(),
                                   [&](const PartSolid& p) { return p.node == j.other; });
  Slab& top = other.slabs.back();
  ASSERT_NEAR(top.z1_mm, level_top_mm(other.hi, g), 1e-9);
  top.z1_mm += g.spacing_mm;  // now it touches the includer's level above
  const Verification v = verified("three-leg.phn", *b);
  EXPECT_FALSE(v.ok());
  const auto p = std::find_if(v.pairs.begin(), v.pairs.end(), [&](const PairClearance& x) {
    return x.collision && std::min(x.a, x.b) == std::min(j.owner, j.other) && std::max(x.a, x.b) == std::max(j.owner, j.other);
  });
  ASSERT_NE(p, v.pairs.end()) << "the includer and the grown part meet face to face";
  EXPECT_NEAR(p->z_mm, top.z1_mm, 2e-3) << "at the height where they touch";
  ASSERT_TRUE(v.min_depth_gap_mm.has_value());
  EXPECT_GE(*v.min_depth_gap_mm, g.spacing_mm - 1e-6) << "the figure is over solids the spacing separates";
}

// A layered hinge is held along z by the conical head of the upper part's axle. Take the
// head's faces out of one joint (as if the axle ended flat): that part could slide off, and
// the verification says so.
TEST(Verify, AnAxleWithoutItsHeadIsNotHeld) {
  auto b = build("scissor.phn", LayoutMode::Layering);
  const Verification clean = verified("scissor.phn", *b);
  ASSERT_TRUE(clean.ok()) << (clean.failures.empty() ? "" : clean.failures.front());
  const BuiltJoint& j = *std::find_if(b->geometry.joints.begin(), b->geometry.joints.end(),
                                      [](const BuiltJoint& x) { return x.kind == JointKind::LayeredHinge; });
  PartSolid& owner = *std::find_if(b->geometry.parts.begin(), b->geometry.parts.end(),
                                   [&](const PartSolid& p) { return p.node == j.owner; });
  const Vec2 c = apply(inverse(owner.rest_mm), j.world_mm);
  const double below = level_bottom_mm(owner.lo, b->options.geometry);
  std::size_t before = owner.mesh.triangles.size();
  std::erase_if(owner.mesh.triangles, [&](const std::array<int, 3>& t) {
    const Vec3 &p = owner.mesh.vertices[static_cast<std::size_t>(t[0])], &q = owner.mesh.vertices[static_cast<std::size_t>(t[1])],
               &r = owner.mesh.vertices[static_cast<std::size_t>(t[2])];
    const double mx = (p.x + q.x + r.x) / 3 - c.x, my = (p.y + q.y + r.y) / 3 - c.y, mz = (p.z + q.z + r.z) / 3;
    const Vec3 u{q.x - p.x, q.y - p.y, q.z - p.z}, w{r.x - p.x, r.y - p.y, r.z - p.z};
    const double nz = u.x * w.y - u.y * w.x, len = std::hypot(u.y * w.z - u.z * w.y, u.z * w.x - u.x * w.z, nz);
    return std::hypot(mx, my) < 5.0 && mz < below && len > 0 && nz / len > 0.5 && nz / len < 0.9;
  });
  ASSERT_LT(owner.mesh.triangles.size(), before) << "the head's faces were found";
  const Verification v = verified("scissor.phn", *b);
  const auto h = std::find_if(v.hinges.begin(), v.hinges.end(),
                              [&](const HingeCheck& x) { return x.owner == j.owner && x.other == j.other; });
  ASSERT_NE(h, v.hinges.end());
  EXPECT_EQ(h->cone_faces, 0);
  EXPECT_FALSE(h->held);
  EXPECT_GE(v.unheld_axles, 1);
  EXPECT_FALSE(v.ok());
  EXPECT_TRUE(std::any_of(v.failures.begin(), v.failures.end(), [&](const std::string& f) {
    return f.find(fmt::format("the hinge of {} on {}", node_name(j.other), node_name(j.owner))) != std::string::npos &&
           f.find("nothing keeps it on its axle along z") != std::string::npos;
  }));
}

TEST(Verify, RegionDistance) {
  const Region a{{{0, 0}, {10, 0}, {10, 10}, {0, 10}}};
  const Region b{{{13, 0}, {20, 0}, {20, 10}, {13, 10}}};
  EXPECT_NEAR(region_distance(a, b), 3.0, 1e-12);
  const Region inside{{{2, 2}, {4, 2}, {4, 4}, {2, 4}}};
  EXPECT_EQ(region_distance(a, inside), 0.0) << "containment is contact";
  const Region crossing{{{8, 8}, {12, 8}, {12, 12}, {8, 12}}};
  EXPECT_EQ(region_distance(a, crossing), 0.0);
}

// Layered hinges end in a cone inside the part below: no face there looks down more than
// 45°. A flat ceiling put into one joint is caught.
TEST(Verify, JointOverhangsAreCheckedAndAFlatCeilingIsCaught) {
  auto b = build("wheel.phn", LayoutMode::Layering);
  const Verification clean = verified("wheel.phn", *b);
  int layered = 0;
  for (const HingeCheck& h : clean.hinges) {
    if (h.kind != JointKind::LayeredHinge) continue;
    ++layered;
    EXPECT_GT(h.joint_faces, 0) << node_name(h.other);
    EXPECT_EQ(h.steep_faces, 0) << node_name(h.other);
    EXPECT_GT(h.cone_faces, 0) << node_name(h.other) << ": the axle's head holds it along z";
    EXPECT_TRUE(h.held) << node_name(h.other);
  }
  ASSERT_GE(layered, 3);
  const BuiltJoint& j = *std::find_if(b->geometry.joints.begin(), b->geometry.joints.end(),
                                      [](const BuiltJoint& x) { return x.kind == JointKind::LayeredHinge; });
  PartSolid& lower = *std::find_if(b->geometry.parts.begin(), b->geometry.parts.end(),
                                   [&](const PartSolid& p) { return p.node == j.other; });
  const Vec2 c = apply(inverse(lower.rest_mm), j.world_mm);
  const double z = 0.5 * (j.z0_mm + j.z1_mm);
  const int v0 = static_cast<int>(lower.mesh.vertices.size());
  lower.mesh.vertices.push_back({c.x, c.y, z});
  lower.mesh.vertices.push_back({c.x, c.y + 0.5, z});
  lower.mesh.vertices.push_back({c.x + 0.5, c.y, z});
  lower.mesh.triangles.push_back({v0, v0 + 1, v0 + 2});  // normal (0, 0, -1)
  const Verification broken = verified("wheel.phn", *b);
  const auto h = std::find_if(broken.hinges.begin(), broken.hinges.end(), [&](const HingeCheck& x) {
    return x.kind == JointKind::LayeredHinge && x.owner == j.owner && x.other == j.other;
  });
  ASSERT_NE(h, broken.hinges.end());
  EXPECT_EQ(h->steep_faces, 1);
  EXPECT_FALSE(broken.ok());
  EXPECT_TRUE(std::any_of(broken.failures.begin(), broken.failures.end(),
                          [](const std::string& f) { return f.find("overhang more than 45") != std::string::npos; }));
}

// Meshing gears both give way to each other's path: each by half the clearance, so at the
// frames where their teeth touched in the simulation the printed teeth are the clearance
// apart once (plus the sampling bounds), not twice (that measured 0.90 mm of backlash).
TEST(Verify, MeshingGearsKeepTheClearanceOnce) {
  auto b = build("gear-pair.phn");
  const Verification v = verified("gear-pair.phn", *b);
  const double c = b->options.geometry.clearance_mm, allowance = sweep_allowance_mm(b->options.geometry);
  const double tol = VerifyOptions{}.clearance_tolerance_mm;
  const auto gears = std::find_if(v.pairs.begin(), v.pairs.end(), [](const PairClearance& p) {
    return std::min(p.a, p.b) == 5 && std::max(p.a, p.b) == 6;
  });
  ASSERT_NE(gears, v.pairs.end());
  EXPECT_GE(gears->min_mm, c - tol) << "meshing gears keep the whole clearance where they do not touch";
  ASSERT_EQ(v.contacts.size(), 1u);
  EXPECT_TRUE(v.contacts.front().ok);
  EXPECT_GE(v.contacts.front().gap_mm, c - tol);
  // Each gear keeps half the clearance plus the sampling allowance from the other's path;
  // both carved by the full clearance would leave 2 (c + allowance) at the contacts.
  EXPECT_LE(v.contacts.front().gap_mm, c + 2.0 * allowance) << "both gears carved by the full clearance";
}

}  // namespace
}  // namespace mechfab
