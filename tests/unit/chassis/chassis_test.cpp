// The chassis stage on whole examples: one connected solid that holds every background
// axle and the base, and that no part ever touches over the motion; none for a free
// assembly.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>

#include "../built_support.hpp"

namespace mechfab {
namespace {

using test::Built;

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
