// The long stages stop at their deadline (`--time-limit-s`), checked cooperatively inside
// them: each returns TimeLimit soon after the deadline, naming the work it was at, instead
// of at the end of the stage. Independent of the machine's speed: the deadline given has
// already passed when the stage starts, so it must stop at its first check, however fast
// the machine would run the whole stage.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>

#include "mechfab_support/built_support.hpp"

namespace mechfab {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// One unit of work between two checks, generously (unoptimised and sanitizer builds are slower).
double slack_s() {
  if (const char* s = std::getenv("MECHFAB_TIME_SCALE"); s && std::atof(s) > 0) return 0.5 * std::atof(s);
#if defined(__SANITIZE_ADDRESS__)
  return 5.0;
#elif !defined(NDEBUG)
  return 2.0;
#else
  return 0.5;
#endif
}

constexpr double kDeadlineS = 0.0;  // how late the stage may start after its deadline

// A deadline that passed a second ago (Deadline::after(0) means no limit).
Deadline passed() {
  Deadline d;
  d.at = Deadline::Clock::now() - std::chrono::seconds(1);
  return d;
}

// Issue 18, item 6: the long stages say how far they have come (the CLI's live line shows
// it): each stores a rising fraction, and ends near the whole.
TEST(Progress, TheLongStagesSayHowFarTheyCame) {
  const auto& s = test::example("erase.phn");
  SimulateOptions so = test::sim_options(s.summary);
  so.progress = Progress::shared();
  Diagnostics d;
  ASSERT_TRUE(simulate(s.scene, so, d).has_value());
  EXPECT_GT(so.progress.get(), 0.0) << "the simulation's share of its longest run";
  const test::Built& b = test::built_example("erase.phn", test::Through::Layout);
  GeometryOptions go = b.options.geometry;
  go.progress = Progress::shared();
  auto g = build_geometry(s.scene, s.trajectory, s.observations, b.layout.orientation, b.layout.layout, go, d);
  ASSERT_TRUE(g.has_value());
  EXPECT_GE(go.progress.get(), 0.9) << "the geometry ends with its meshes";
  ChassisOptions co = b.options;
  co.progress = Progress::shared();
  auto c = build_chassis(s.scene, s.trajectory, s.observations, b.layout.layout, *g, co, d);
  ASSERT_TRUE(c.has_value());
  EXPECT_GE(co.progress.get(), 0.9);
  VerifyOptions vo;
  vo.geometry = b.options.geometry;
  vo.progress = Progress::shared();
  ASSERT_TRUE(verify(s.scene, s.trajectory, s.observations, *g, c->present ? &*c : nullptr, vo).has_value());
  EXPECT_GE(vo.progress.get(), 0.9);
  EXPECT_EQ(Progress{}.get(), 0.0) << "nobody listening: nothing stored";
}

TEST(Deadline, AnalysisStopsSoonAfterIt) {
  const auto& s = test::example("frogger.phn");
  AnalyzeOptions o = test::analyze_options(s.summary);
  Diagnostics d;
  o.deadline = passed();
  const auto t0 = Clock::now();
  const auto r = observe(s.scene, s.trajectory, o, d);
  const double took = since(t0);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::TimeLimit) << to_string(r.error());
  EXPECT_LT(took, kDeadlineS + slack_s());
}

TEST(Deadline, GeometryStopsSoonAfterItAndSaysWhere) {
  const auto& s = test::example("frogger.phn");
  const test::Built& b = test::built_example("frogger.phn", test::Through::Layout);
  GeometryOptions o = b.options.geometry;
  Diagnostics d;
  o.deadline = passed();
  const auto t0 = Clock::now();
  const auto r = build_geometry(s.scene, s.trajectory, s.observations, b.layout.orientation, b.layout.layout, o, d);
  const double took = since(t0);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::TimeLimit) << to_string(r.error());
  EXPECT_NE(r.error().message.find(" of P"), std::string::npos) << r.error().message;
  EXPECT_LT(took, kDeadlineS + slack_s());
}

TEST(Deadline, ChassisStopsSoonAfterIt) {
  const auto& s = test::example("frogger.phn");
  const test::Built& b = test::built_example("frogger.phn", test::Through::Geometry);
  ChassisOptions o = b.options;
  Diagnostics d;
  o.deadline = passed();
  const auto t0 = Clock::now();
  const auto r = build_chassis(s.scene, s.trajectory, s.observations, b.layout.layout, b.geometry, o, d);
  const double took = since(t0);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::TimeLimit) << to_string(r.error());
  EXPECT_LT(took, kDeadlineS + slack_s());
}

}  // namespace
}  // namespace mechfab
