// The geometry stage on whole examples: closed single solids, clearance over the motion,
// the crankshaft of three-leg, fins on the slider; and on a hand-made part.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>

#include "../built_support.hpp"

namespace mechfab {
namespace {

using test::Built;

const Built& built(const std::string& name) { return test::built_example(name, test::Through::Geometry); }

const PartSolid& part(const Geometry& g, NodeId n) {
  for (const PartSolid& p : g.parts)
    if (p.node == n) return p;
  throw std::runtime_error("no part " + node_name(n));
}

const char* const kBuildable[] = {"gear-pair.phn", "gear-train.phn", "erase.phn",   "detach.phn",  "wheel.phn",
                                  "three-leg.phn", "rack-slider.phn", "scissor.phn", "eagle.phn", "frogger.phn"};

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
