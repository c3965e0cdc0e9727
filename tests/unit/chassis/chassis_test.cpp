// The chassis stage on whole examples: one connected solid that holds every background
// axle and the base, and that no part ever touches over the motion; none for a free
// assembly.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <numbers>

#include "mechfab_support/built_support.hpp"

namespace mechfab {
namespace {

using test::Built;

// A bar turning about a fixed point: `turn_rad` in 400 frames, the pivot drifting by `drift_mm`.
Trajectory turning_bar(double turn_rad, double drift_mm) {
  Trajectory t;
  t.geoms = {1};
  for (int f = 0; f <= 400; ++f) {
    const double a = turn_rad * f / 400.0, wobble = drift_mm * 1e-3 * std::sin(0.1 * f);
    t.frames.push_back(Frame{});
    t.frames.back().time_s = 0.01 * f;
    t.frames.back().poses = {Pose2{0.010 + wobble, 0.020, a}};
  }
  return t;
}

TEST(TurningSweep, AFullTurnAboutAFixedPointIsTheAnnulus) {
  const Region bar{Loop{{5, -2}, {9, -2}, {9, 2}, {5, 2}}};  // part frame, mm; the pivot at its origin
  GeometryOptions o;
  const double grow = o.clearance_mm + sweep_allowance_mm(o);
  const auto sweep = turning_sweep(bar, turning_bar(2.2 * std::numbers::pi, 0.0), 0, o, {0, 0});
  ASSERT_TRUE(sweep.has_value());
  const Vec2 pivot{10, 20};  // world, mm
  const double far = std::hypot(9.0, 2.0);
  for (int k = 0; k < 360; k += 5) {
    const double a = k * std::numbers::pi / 180.0;
    auto at = [&](double r) { return Vec2{pivot.x + r * std::cos(a), pivot.y + r * std::sin(a)}; };
    EXPECT_TRUE(inside_region(at(5.0 - grow + 0.01), *sweep)) << k;  // the nearest point, dilated
    EXPECT_TRUE(inside_region(at(far + grow - 0.01), *sweep)) << k;  // the farthest, dilated
    EXPECT_FALSE(inside_region(at(5.0 - grow - 0.1), *sweep)) << k;  // the hole round the pivot
    EXPECT_FALSE(inside_region(at(far + grow + 0.1), *sweep)) << k;
  }
  // Every sampled placement of the bar lies inside it.
  for (const Frame& f : turning_bar(2.2 * std::numbers::pi, 0.0).frames) {
    const Pose2 p{f.poses[0].x_m * 1000.0, f.poses[0].y_m * 1000.0, f.poses[0].angle_rad};
    EXPECT_LT(region_area(difference(transformed(bar, p), *sweep)), 1e-9);
  }
}

TEST(TurningSweep, ANotFullTurnOrADriftingPivotIsNotOne) {
  const Region bar{Loop{{5, -2}, {9, -2}, {9, 2}, {5, 2}}};
  EXPECT_FALSE(turning_sweep(bar, turning_bar(1.5 * std::numbers::pi, 0.0), 0, GeometryOptions{}, {0, 0}).has_value());
  EXPECT_FALSE(turning_sweep(bar, turning_bar(2.2 * std::numbers::pi, 0.2), 0, GeometryOptions{}, {0, 0}).has_value());
  // A point other than the pivot moves: not a turn about it.
  EXPECT_FALSE(turning_sweep(bar, turning_bar(2.2 * std::numbers::pi, 0.0), 0, GeometryOptions{}, {7, 0}).has_value());
}

const Built& built(const std::string& name) { return test::built_example(name, test::Through::Chassis); }

const Region* material_at(const std::vector<Slab>& slabs, double z) {
  for (const Slab& s : slabs)
    if (z > s.z0_mm && z < s.z1_mm) return &s.bottom;
  return nullptr;
}

class ChassisOf : public ::testing::TestWithParam<const char*> {};

TEST_P(ChassisOf, IsOneSolidHoldingEveryAxleAndTheBase) {
  const Built& b = built(GetParam());
  const Chassis& c = b.chassis;
  ASSERT_TRUE(c.present) << c.absent_reason;
  EXPECT_TRUE(c.problems.empty()) << c.problems.front();
  EXPECT_TRUE(c.connected);
  EXPECT_TRUE(c.closed_manifold);
  EXPECT_EQ(c.components, 1);
  EXPECT_GT(c.area_fraction, 0.0);
  EXPECT_LE(c.area_fraction, 0.10 + 1e-9);
  EXPECT_GT(c.load_frames, 100) << "every recorded frame loads the chassis";
  EXPECT_FALSE(mesh_self_intersects(c.mesh));
  // Every background axle: a disc of the axle's size inside the chassis, attached to a wall.
  const double r = b.options.geometry.axle_mm / 2.0;
  const double wall0 = level_top_mm(c.lo, b.options.geometry), wall1 = level_bottom_mm(c.hi, b.options.geometry);
  ASSERT_FALSE(c.axles.empty());
  for (const ChassisAxle& a : c.axles) {
    ASSERT_FALSE(a.z_mm.empty()) << node_name(a.part);
    EXPECT_TRUE(a.z_mm.front().first == wall0 || a.z_mm.back().second == wall1) << node_name(a.part);
    const auto& [z0, z1] = a.z_mm.front();
    const Region* m = material_at(c.slabs, 0.5 * (z0 + z1));
    ASSERT_NE(m, nullptr);
    Loop disc;
    for (int k = 0; k < 24; ++k)
      disc.push_back({a.world_mm.x + 0.95 * r * std::cos(k * 0.2618), a.world_mm.y + 0.95 * r * std::sin(k * 0.2618)});
    EXPECT_LT(region_area(difference({disc}, *m)), 1e-6) << "the axle of " << node_name(a.part) << " is there";
    // and the walls hold it: the ring is in the outline
    EXPECT_LT(region_area(difference({disc}, c.outline_mm)), 1e-6);
  }
  // The base is inside the walls' outline.
  if (c.base_from_scene) {
    EXPECT_LT(region_area(difference(c.base_mm, c.outline_mm)), 1e-3);
  }
}

// No part's material, posed as simulated, meets the chassis at a height both occupy.
TEST_P(ChassisOf, NoPartEverMeetsIt) {
  const Built& b = built(GetParam());
  const auto& s = test::example(GetParam());
  const Chassis& c = b.chassis;
  std::map<GeomId, std::size_t> at;
  for (std::size_t k = 0; k < s.trajectory.geoms.size(); ++k) at[s.trajectory.geoms[k]] = k;
  const double k = b.options.geometry.scale_mm_per_m;
  int checked = 0;
  for (const PartSolid& p : b.geometry.parts) {
    for (const Slab& sl : p.slabs) {
      const double zm = 0.5 * (sl.z0_mm + sl.z1_mm);
      const Region* m = material_at(c.slabs, zm);
      if (!m) continue;
      for (std::size_t f = 0; f < s.trajectory.frames.size(); f += 1) {
        Pose2 q = s.trajectory.frames[f].poses[at.at(p.node)];
        q.x_m *= k, q.y_m *= k;
        const Region placed = transformed(sl.bottom, q);
        const Box2 u = bounds(placed), v = bounds(*m);
        if (u.max.x < v.min.x || u.min.x > v.max.x || u.max.y < v.min.y || u.min.y > v.max.y) continue;
        ASSERT_LT(region_area(intersection(placed, *m)), 1e-4) << p.name << " meets the chassis at frame " << f
                                                              << ", z " << zm;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100);
}

INSTANTIATE_TEST_SUITE_P(Examples, ChassisOf, ::testing::Values("wheel.phn", "three-leg.phn"),
                         [](const auto& param_info) { return test::example_test_name(param_info.param); });

TEST(Chassis, FreeAssemblyHasNone) {
  const Built& b = built("scissor.phn");
  EXPECT_FALSE(b.chassis.present);
  EXPECT_NE(b.chassis.absent_reason.find("nothing is joined to the background"), std::string::npos);
}

}  // namespace
}  // namespace mechfab
