// The drive (`--drive`): the motor's part gets its own shaft up through the chassis' top
// wall, with a knob and crank pin (or a socket hub under a motor mount) above it; the
// chassis cuts bearing holes instead of building an axle there; the verification checks
// the shaft, the holes and what holds it; and a drive that cannot be built says why.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mechfab_support/built_support.hpp"

namespace mechfab {
namespace {

std::unique_ptr<test::Built> built(const std::string& example, DriveKind drive) {
  return test::build_through(test::example(example), test::Through::Chassis, LayoutMode::Inclusion, drive);
}

Verification verified(const std::string& example, const test::Built& b) {
  const auto& s = test::example(example);
  auto v = verify(s.scene, s.trajectory, s.observations, b.geometry, b.chassis.present ? &b.chassis : nullptr,
                  test::verify_options(b));
  if (!v) throw std::runtime_error(to_string(v.error()));
  return *v;
}

const PartSolid& part(const Geometry& g, NodeId n) {
  auto it = std::find_if(g.parts.begin(), g.parts.end(), [&](const PartSolid& p) { return p.node == n; });
  if (it == g.parts.end()) throw std::runtime_error("no such part");
  return *it;
}

// Is the world point inside the chassis' section at height z?
bool chassis_solid_at(const Chassis& c, Vec2 w, double z) {
  for (const Slab& s : c.slabs)
    if (z > s.z0_mm && z < s.z1_mm) return inside_region(w, s.bottom);
  return false;
}

TEST(Drive, TheCrankOfACrankSliderComesOutThroughTheTopWallWithAKnob) {
  const auto b = built("zoo/crank-slider.phn", DriveKind::Handle);
  ASSERT_EQ(b->geometry.drives.size(), 1u);
  const Drive& d = b->geometry.drives.front();
  ASSERT_TRUE(d.built) << d.reason;
  const GeometryOptions& o = b->options.geometry;
  const double r = o.axle_mm / 2.0;
  // The part's solid: from the bed to the top of the crank pin, above the chassis.
  const PartSolid& p = part(b->geometry, d.part);
  EXPECT_DOUBLE_EQ(p.slabs.front().z0_mm, 0.0);
  EXPECT_GT(d.bearing_z1_mm, d.top_wall_z1_mm + 1.0);  // a sleeve on the wall lengthens the bearing
  EXPECT_DOUBLE_EQ(d.head_z0_mm, d.bearing_z1_mm + o.spacing_mm);
  EXPECT_NEAR(p.slabs.back().z1_mm, d.head_z1_mm, 1e-6);
  EXPECT_GT(d.head_z1_mm, b->chassis.slabs.back().z1_mm + 5.0);
  EXPECT_TRUE(p.closed_manifold);
  EXPECT_EQ(p.components, 1);
  EXPECT_TRUE(p.problems.empty());
  // The motor's hinge is a drive now, not a chassis axle through a hole in the part.
  const auto drive_joint = std::count_if(b->geometry.joints.begin(), b->geometry.joints.end(), [&](const BuiltJoint& j) {
    return j.kind == JointKind::Drive && j.owner == d.part;
  });
  EXPECT_EQ(drive_joint, 1);
  EXPECT_FALSE(std::any_of(b->geometry.joints.begin(), b->geometry.joints.end(), [&](const BuiltJoint& j) {
    return j.kind == JointKind::Background && j.other == d.part;
  }));
  // The chassis: no axle of its own there, a bearing hole in each wall, material round it.
  auto axle = std::find_if(b->chassis.axles.begin(), b->chassis.axles.end(), [&](const ChassisAxle& a) { return a.part == d.part; });
  ASSERT_NE(axle, b->chassis.axles.end());
  EXPECT_TRUE(axle->driven);
  EXPECT_TRUE(axle->z_mm.empty());
  const double bottom_wall = 0.5 * o.thickness_mm, top_wall = d.top_wall_z1_mm - 0.5 * o.thickness_mm;
  const Vec2 rim{d.world_mm.x + r + o.clearance_mm + 0.1, d.world_mm.y};
  const Vec2 hole{d.world_mm.x + r + o.clearance_mm - 0.02, d.world_mm.y};
  const double sleeve = 0.5 * (d.top_wall_z1_mm + d.bearing_z1_mm);
  for (const double z : {bottom_wall, top_wall, sleeve}) {
    EXPECT_FALSE(chassis_solid_at(b->chassis, d.world_mm, z)) << "z = " << z;
    EXPECT_FALSE(chassis_solid_at(b->chassis, hole, z)) << "the bearing leaves the clearance, z = " << z;
    EXPECT_TRUE(chassis_solid_at(b->chassis, rim, z)) << "z = " << z;
  }
  EXPECT_TRUE(b->chassis.problems.empty());
  EXPECT_EQ(b->chassis.components, 1);
  // And it verifies: the drive's check passes, nothing comes closer than the clearance.
  const Verification v = verified("zoo/crank-slider.phn", *b);
  EXPECT_TRUE(v.ok()) << (v.failures.empty() ? "" : v.failures.front());
  auto check = std::find_if(v.hinges.begin(), v.hinges.end(), [](const HingeCheck& h) { return h.kind == JointKind::Drive; });
  ASSERT_NE(check, v.hinges.end());
  EXPECT_TRUE(check->axle && check->attached && check->hole_clear && check->held);
  EXPECT_GE(v.min_clearance_mm, o.clearance_mm - VerifyOptions{}.clearance_tolerance_mm);
}

TEST(Drive, WithoutOneTheMotorsPartTurnsOnTheChassisAxle) {
  const auto b = built("zoo/crank-slider.phn", DriveKind::None);
  EXPECT_TRUE(b->geometry.drives.empty());
  auto axle = std::find_if(b->chassis.axles.begin(), b->chassis.axles.end(), [](const ChassisAxle& a) { return a.part == 5; });
  ASSERT_NE(axle, b->chassis.axles.end());
  EXPECT_FALSE(axle->driven);
  EXPECT_FALSE(axle->z_mm.empty());
}

TEST(Drive, APathAcrossTheShaftsLineRefusesItAndSaysWhose) {
  // The scotch yoke's yoke slides over the crank's pivot, between the crank and the top
  // wall: a shaft there would be cut. The crank keeps the chassis' axle.
  const auto b = built("zoo/scotch-yoke.phn", DriveKind::Handle);
  ASSERT_EQ(b->geometry.drives.size(), 1u);
  const Drive& d = b->geometry.drives.front();
  EXPECT_FALSE(d.built);
  EXPECT_NE(d.reason.find("the path of P7 crosses its axle"), std::string::npos) << d.reason;
  EXPECT_TRUE(std::any_of(b->geometry.joints.begin(), b->geometry.joints.end(), [&](const BuiltJoint& j) {
    return j.kind == JointKind::Background && j.other == d.part;
  }));
  EXPECT_TRUE(std::any_of(b->geometry.warnings.begin(), b->geometry.warnings.end(),
                          [](const std::string& w) { return w.find("no handle for the motor of P5") != std::string::npos; }));
}

TEST(Drive, APathAcrossTheLineBelowStartsTheShaftAtThePart) {
  // The internal gear's ring passes under the pinion's pivot: the pinion's shaft starts at
  // the pinion and turns in the top wall and its sleeve.
  const auto b = built("zoo/internal-gear.phn", DriveKind::Handle);
  ASSERT_EQ(b->geometry.drives.size(), 1u);
  const Drive& d = b->geometry.drives.front();
  ASSERT_TRUE(d.built) << d.reason;
  const PartSolid& p = part(b->geometry, d.part);
  EXPECT_DOUBLE_EQ(d.shaft_z0_mm, level_bottom_mm(p.lo, b->options.geometry));
  EXPECT_DOUBLE_EQ(p.slabs.front().z0_mm, d.shaft_z0_mm);
  EXPECT_TRUE(b->chassis.problems.empty()) << b->chassis.problems.front();
  const Verification v = verified("zoo/internal-gear.phn", *b);
  EXPECT_TRUE(v.ok()) << (v.failures.empty() ? "" : v.failures.front());
  EXPECT_EQ(v.unheld_axles, 0);
}

TEST(Drive, ASocketHasAD_HoleAndTheChassisAMotorMount) {
  const auto b = built("zoo/crank-slider.phn", DriveKind::Socket);
  ASSERT_EQ(b->geometry.drives.size(), 1u);
  const Drive& d = b->geometry.drives.front();
  ASSERT_TRUE(d.built) << d.reason;
  const PartSolid& p = part(b->geometry, d.part);
  EXPECT_TRUE(p.closed_manifold);
  EXPECT_EQ(p.components, 1);
  // The D-hole: open at the axis below the hub's top, the hub's material beside the flat.
  const Vec2 axis = apply(inverse(p.rest_mm), d.world_mm);
  const double z = d.head_z1_mm - 0.5 * d.socket_depth_mm;
  const Slab* s = nullptr;
  for (const Slab& x : p.slabs)
    if (z > x.z0_mm && z < x.z1_mm) s = &x;
  ASSERT_NE(s, nullptr);
  EXPECT_FALSE(inside_region(axis, s->bottom));
  EXPECT_TRUE(inside_region({axis.x + 1.35, axis.y}, s->bottom));   // the flat's side: 1.1 mm from the axis
  EXPECT_FALSE(inside_region({axis.x - 1.35, axis.y}, s->bottom));  // the round side: 1.6 mm
  // The mount: a pocket for the gearbox above the shelf, the block round the hub below it.
  ASSERT_EQ(b->chassis.mounts.size(), 1u);
  const MotorMount& m = b->chassis.mounts.front();
  EXPECT_NEAR(m.shelf_z_mm, d.head_z1_mm + MotorMountSize::face_gap_mm, 1e-9);
  const double wall = MotorMountSize::half_x_mm - 0.5 * MotorMountSize::wall_mm;
  EXPECT_TRUE(chassis_solid_at(b->chassis, {m.world_mm.x + wall, m.world_mm.y}, m.shelf_z_mm + 1.0));
  EXPECT_FALSE(chassis_solid_at(b->chassis, {m.world_mm.x + 5.5, m.world_mm.y}, m.shelf_z_mm + 1.0));  // the gearbox
  EXPECT_TRUE(chassis_solid_at(b->chassis, {m.world_mm.x + 5.5, m.world_mm.y}, m.shelf_z_mm - 1.0));   // the shelf
  EXPECT_FALSE(chassis_solid_at(b->chassis, m.world_mm, m.shelf_z_mm - 1.0));                          // the hub's well
  EXPECT_TRUE(b->chassis.problems.empty()) << b->chassis.problems.front();
  EXPECT_EQ(b->chassis.components, 1);
  const Verification v = verified("zoo/crank-slider.phn", *b);
  EXPECT_TRUE(v.ok()) << (v.failures.empty() ? "" : v.failures.front());
}

}  // namespace
}  // namespace mechfab
