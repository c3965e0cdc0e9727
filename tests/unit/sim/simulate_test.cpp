// The simulate stage: periods, sampling density, explosions, determinism, real scenes.
#include <cmath>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "mechfab/stage_io.hpp"
#include "mechfab_support/sim_support.hpp"

namespace mechfab {
namespace {

using test::example;

Scene tiny(std::string_view text) { return test::scene_of(text); }

// Exact relative motion of every tracked part against every other and the background
// between consecutive frames: |Δ translation| + |Δ angle| · (outline radius).
double worst_relative_step(const test::Simulated& s) {
  std::vector<std::size_t> tracked;
  std::vector<double> radius(s.scene.geoms.size(), 0.0);
  for (std::size_t i = 0; i < s.scene.geoms.size(); ++i) {
    const Geom& g = s.scene.geoms[i];
    for (const Loop& l : local_outline(g))
      for (const Vec2& p : l) radius[i] = std::max(radius[i], std::hypot(p.x, p.y));
    if (!is_background(g) && !is_excluded(s.scene, g.id)) tracked.push_back(i);
  }
  double worst = 0;
  const auto& frames = s.trajectory.frames;
  for (std::size_t f = 0; f + 1 < frames.size(); ++f) {
    for (const std::size_t i : tracked) {
      auto step = [&](const Pose2& ja, const Pose2& jb) {
        const Pose2 a = compose(inverse(ja), frames[f].poses[i]);
        const Pose2 b = compose(inverse(jb), frames[f + 1].poses[i]);
        return std::hypot(b.x_m - a.x_m, b.y_m - a.y_m) + std::fabs(b.angle_rad - a.angle_rad) * radius[i];
      };
      worst = std::max(worst, step(Pose2{}, Pose2{}));
      for (const std::size_t j : tracked)
        if (j != i) worst = std::max(worst, step(frames[f].poses[j], frames[f + 1].poses[j]));
    }
  }
  return worst;
}

std::string param_name(const ::testing::TestParamInfo<const char*>& p) {
  std::string n = p.param;
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

class ExampleSampling : public ::testing::TestWithParam<const char*> {};

TEST_P(ExampleSampling, FramesMeetTheRelativeMotionBound) {
  const auto& s = example(GetParam());
  ASSERT_GT(s.trajectory.frames.size(), 10u);
  EXPECT_TRUE(s.trajectory.moved);
  EXPECT_LE(worst_relative_step(s), s.sim.sample_m * (1 + 1e-9)) << "0.2 mm at print scale";
}

INSTANTIATE_TEST_SUITE_P(Examples, ExampleSampling,
                         ::testing::Values("gear-pair.phn", "gear-train.phn", "erase.phn", "detach.phn", "wheel.phn",
                                           "three-leg.phn", "rack-slider.phn", "scissor.phn", "four-bars.phn",
                                           "eagle.phn", "frogger.phn"),
                         param_name);

class ExampleSim : public ::testing::TestWithParam<const char*> {};

TEST_P(ExampleSim, PeriodicMotionIsFound) {
  const auto& s = example(GetParam());
  EXPECT_TRUE(s.trajectory.period_found) << GetParam() << " ran " << s.trajectory.duration_s << " s";
  EXPECT_EQ(s.trajectory.stop_reason, s.trajectory.period_found ? "period" : "max_time");
}

// Every example's period fits in the default 30 s.
INSTANTIATE_TEST_SUITE_P(Examples, ExampleSim,
                         ::testing::Values("gear-pair.phn", "gear-train.phn", "erase.phn", "detach.phn", "wheel.phn",
                                           "three-leg.phn", "rack-slider.phn", "scissor.phn", "four-bars.phn",
                                           "eagle.phn", "frogger.phn"),
                         param_name);

TEST(Simulate, GearRatioThreeToFiveNeedsSeveralDriverTurns) {
  const auto& s = example("gear-pair.phn");  // z15 driving z25: 5 driver turns per period
  ASSERT_TRUE(s.trajectory.period_found);
  const Hinge& motor = s.scene.hinges.front().motor ? s.scene.hinges.front() : s.scene.hinges.back();
  const double turns = (s.trajectory.duration_s - s.trajectory.period_start_s) * std::fabs(motor.motor_speed_rad_s) /
                       (2 * 3.14159265358979);
  EXPECT_NEAR(turns, 5.0, 0.1);
}

TEST(Simulate, IsDeterministic) {
  const Scene scene = test::example("erase.phn").scene;
  Diagnostics d1, d2;
  const auto opt = test::sim_options(summarize_scene(scene, 150.0));
  auto a = simulate(scene, opt, d1);
  auto b = simulate(scene, opt, d2);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(trajectory_to_json(*a), trajectory_to_json(*b));
}

// The recorded poses (frames × geoms) are capped as well as the frames: a scene of many
// geoms stops sooner, with the frame cap's reason and warning.
TEST(Simulate, ThePoseCapStopsAManyGeomSceneSooner) {
  const Scene scene = test::example("gear-train.phn").scene;  // its period needs more than 1500 frames
  auto opt = test::sim_options(summarize_scene(scene, 150.0));
  ASSERT_GT(opt.max_frames, 1500u * 10);
  opt.max_poses = 1500 * scene.geoms.size();
  Diagnostics d;
  auto t = simulate(scene, opt, d);
  ASSERT_TRUE(t.has_value()) << t.error().message;
  EXPECT_EQ(t->stop_reason, "max_frames");
  EXPECT_FALSE(t->period_found);
  // It stops at the first step that would record past the cap: the frames that step had
  // already interpolated stay (a few here).
  EXPECT_GE(t->frames.size(), 1500u);
  EXPECT_LT(t->frames.size(), 1500u + 10);
  const std::string said = fmt::format("after {} frames (the motion is too fast or too long", t->frames.size());
  EXPECT_TRUE(std::any_of(d.warnings.begin(), d.warnings.end(),
                          [&](const Warning& w) { return w.message.find(said) != std::string::npos; }));
}

TEST(Simulate, RunawayIsReportedNotFabricable) {
  // A free box under 10 000 m/s² falls out of any sensible neighbourhood of the scene.
  const Scene scene = tiny(
      "Sim -> { gravityStrength = 9999 };\n"
      "Scene.addBox { geomID := 1; body := 1; pos := [0, 0]; size := [1, 1] };\n"
      "Scene.addBox { geomID := 2; body := 0; glued := true; pos := [5, 0]; size := [1, 1] };");
  Diagnostics d;
  auto t = simulate(scene, test::sim_options(summarize_scene(scene, 150.0)), d);
  ASSERT_FALSE(t.has_value());
  EXPECT_EQ(t.error().code, ErrorCode::NotFabricable);
  EXPECT_NE(t.error().message.find("exploded"), std::string::npos) << t.error().message;
}

TEST(Simulate, StillMechanismIsReported) {
  const Scene scene = tiny(
      "Sim -> { gravitySwitch = false };\n"
      "Scene.addBox { geomID := 1; body := 1; pos := [0, 0]; size := [2, 0.2] };\n"
      "Scene.addHinge { geom0 := 1; geom1 := 0; geom0pos := [0, 0]; geom1pos := [0, 0] };");
  Diagnostics d;
  auto t = simulate(scene, test::sim_options(summarize_scene(scene, 150.0)), d);
  ASSERT_TRUE(t.has_value()) << to_string(t.error());
  EXPECT_FALSE(t->moved);
  EXPECT_EQ(t->stop_reason, "at_rest");
  ASSERT_FALSE(d.warnings.empty());
  EXPECT_NE(d.warnings.back().message.find("does not move"), std::string::npos);
}

// Two unit discs on fixed background axles 1.5 apart: drawn into each other, a motor on one.
constexpr const char* kDiscsDrawnIntoEachOther =
    "Scene.addCircle { geomID := 1; body := 1; pos := [0, 0]; radius := 1 };\n"
    "Scene.addCircle { geomID := 2; body := 2; pos := [1.5, 0]; radius := 1 };\n"
    "Scene.addHinge { geom0 := 1; geom1 := 0; geom0pos := [0, 0]; geom1pos := [0, 0]; motor := true };\n"
    "Scene.addHinge { geom0 := 2; geom1 := 0; geom0pos := [0, 0]; geom1pos := [1.5, 0] };";

TEST(Simulate, InterpenetratingOutlinesAtRestAreFound) {
  const Scene scene = tiny(kDiscsDrawnIntoEachOther);
  const double scale = summarize_scene(scene, 150.0).scale_mm_per_m;
  auto r = rest_overlaps(scene, scale);
  ASSERT_TRUE(r.has_value()) << to_string(r.error());
  ASSERT_EQ(r->size(), 1u);
  EXPECT_EQ((*r)[0].a, 1);
  EXPECT_EQ((*r)[0].b, 2);
  // Two unit discs 1.5 apart share a lens of 2 acos(0.75) - 0.75 sqrt(4 - 1.5²) = 0.4532 m²
  // (the outlines are 96-gons: within 1 %).
  EXPECT_NEAR((*r)[0].area_mm2, 0.4532 * scale * scale, 0.01 * 0.4532 * scale * scale);
  const Error e = rest_overlap_error(scene, *r, true);
  EXPECT_EQ(e.code, ErrorCode::NotFabricable);
  EXPECT_NE(e.message.find("geoms 1 and 2"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("do not come apart"), std::string::npos) << e.message;
}

// Both discs turn about fixed axles: settling cannot part them, and they stay overlapping.
TEST(Simulate, SettlingCannotPartDiscsOnFixedAxles) {
  const Scene scene = tiny(kDiscsDrawnIntoEachOther);
  const double scale = summarize_scene(scene, 150.0).scale_mm_per_m;
  SimulateOptions o = test::sim_options(summarize_scene(scene, 150.0));
  o.max_time_s = 0.5;
  o.settle_pairs = {{1, 2}};
  Diagnostics d;
  auto t = simulate(scene, o, d);
  ASSERT_TRUE(t.has_value()) << to_string(t.error());
  EXPECT_GT(t->settle_s, 0.0);
  auto left = rest_overlaps(scene, scale, t->frames.front().poses);
  ASSERT_TRUE(left.has_value());
  EXPECT_EQ(left->size(), 1u);
}

// A free box dropped into a fixed one (no gravity): settling pushes it out, the motion starts
// from where it ended, and the trajectory says how far it moved.
TEST(Simulate, SettlingPushesAFreePartOutOfAFixedOne) {
  const Scene scene = tiny(
      "Sim -> { gravitySwitch = false };\n"
      "Scene.addBox { geomID := 1; body := 0; pos := [0, 0]; size := [2, 1] };\n"
      "Scene.addBox { geomID := 2; body := 2; pos := [0, 0.95]; size := [1, 1] };\n"
      "Scene.addCircle { geomID := 3; body := 3; pos := [3, 0]; radius := 0.5 };\n"
      "Scene.addHinge { geom0 := 3; geom1 := 0; geom0pos := [0, 0]; geom1pos := [3, 0]; motor := true };");
  const double scale = summarize_scene(scene, 150.0).scale_mm_per_m;
  auto before = rest_overlaps(scene, scale);
  ASSERT_TRUE(before.has_value());
  ASSERT_EQ(before->size(), 1u);
  SimulateOptions o = test::sim_options(summarize_scene(scene, 150.0));
  o.max_time_s = 0.5;
  o.settle_pairs = {{1, 2}};
  Diagnostics d;
  auto t = simulate(scene, o, d);
  ASSERT_TRUE(t.has_value()) << to_string(t.error());
  auto left = rest_overlaps(scene, scale, t->frames.front().poses);
  ASSERT_TRUE(left.has_value());
  EXPECT_TRUE(left->empty());
  ASSERT_FALSE(t->settled.empty());
  EXPECT_EQ(t->settled.front().geom, 2);
  // Pushed up by the 0.05 m overlap, within Box2D's slop (a few µm of print).
  EXPECT_NEAR(t->frames.front().poses[1].y_m, 1.0, 0.03 / scale);
  EXPECT_NEAR(t->settled.front().moved_m, 0.05, 0.03 / scale);
  EXPECT_LT(t->settle_s, 1.0);
}

// A crank saved in mid-motion with its rod's hinge pulled 0.22 m apart (each geom's anchor
// on its own outline, the two apart): the scene settles first and closes the hinge, as
// Algodoo does when it starts, and the motion starts from there (Ellipse_mechanism_almost_
// working.phz: five hinges 6-8 mm apart at print). Before, Box2D joined the bodies at geom0's
// anchor while the geometry put the hole at geom1's: a pin 8 mm off the hole.
TEST(Simulate, AHingeStretchedAsSavedIsClosedBeforeTheMotion) {
  const Scene scene = tiny(
      "Sim -> { gravitySwitch = false };\n"
      "Scene.addCircle { geomID := 1; body := 1; pos := [0, 0]; radius := 0.5 };\n"
      "Scene.addBox { geomID := 2; body := 2; pos := [1.6, 0.1]; size := [2, 0.1] };\n"
      "Scene.addHinge { geom0 := 1; geom1 := 0; geom0pos := [0, 0]; geom1pos := [0, 0]; motor := true };\n"
      "Scene.addHinge { geom0 := 1; geom1 := 2; geom0pos := [0.4, 0]; geom1pos := [-1, 0] };");
  const double scale = summarize_scene(scene, 150.0).scale_mm_per_m;
  SimulateOptions o = test::sim_options(summarize_scene(scene, 150.0));
  o.max_time_s = 0.5;
  Diagnostics d;
  auto t = simulate(scene, o, d);
  ASSERT_TRUE(t.has_value()) << to_string(t.error());
  ASSERT_EQ(t->joints.size(), 2u);
  EXPECT_EQ(t->joints[0].saved_gap_m, 0.0);  // the motor's hinge agrees with itself
  EXPECT_NEAR(t->joints[1].saved_gap_m, std::hypot(0.2, 0.1), 1e-6);
  EXPECT_GT(t->settle_s, 0.0);
  // In frame 0 the disc's anchor and the rod's are one point (to 0.05 mm of print).
  const Pose2 disc = t->frames.front().poses[0], rod = t->frames.front().poses[1];
  const Vec2 on_disc = apply(disc, Vec2{0.4, 0}), on_rod = apply(rod, Vec2{-1, 0});
  EXPECT_LT(std::hypot(on_disc.x - on_rod.x, on_disc.y - on_rod.y) * scale, 0.05);
  ASSERT_FALSE(t->settled.empty());
  bool said = false;
  for (const Warning& w : d.warnings)
    said = said || (w.message.find("saved in mid-motion with 1 joint pulled apart") != std::string::npos &&
                    w.message.find("geoms 1 and 2") != std::string::npos && w.message.find("which closed them") != std::string::npos);
  EXPECT_TRUE(said);
  // The gap is part of trajectory.json, read back as written.
  auto back = trajectory_from_json(trajectory_to_json(*t));
  ASSERT_TRUE(back.has_value()) << to_string(back.error());
  EXPECT_EQ(back->joints[1].saved_gap_m, t->joints[1].saved_gap_m);
  EXPECT_EQ(back->joints[0].saved_gap_m, 0.0);
}

class RealSceneSim : public ::testing::TestWithParam<const char*> {};

TEST_P(RealSceneSim, SimulatesWithoutExplosion) {
  const auto& s = test::simulated(test::shared_dir() / "scenes/algodoo/phun-js-box2d" / GetParam());
  EXPECT_GT(s.trajectory.duration_s, 0.0);
  for (const Frame& f : s.trajectory.frames)
    for (const Pose2& p : f.poses) ASSERT_TRUE(std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.angle_rad));
}

INSTANTIATE_TEST_SUITE_P(Shared, RealSceneSim, ::testing::Values("gears.phz", "hingetest.phz", "car.phz"),
                         [](const auto& p) {
                           std::string n = p.param;
                           return n.substr(0, n.find('.'));
                         });

TEST(RealSceneSim, GearsOfGearsPhzAreInContact) {
  const auto& s = test::simulated(test::shared_dir() / "scenes/algodoo/phun-js-box2d/gears.phz");
  int gear_contacts = 0;
  for (const NodePair& c : s.observations.contacts) gear_contacts += c.a != kChassisNode;
  EXPECT_GE(gear_contacts, 3);
}

}  // namespace
}  // namespace mechfab
