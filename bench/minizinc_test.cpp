// The MiniZinc export of the depth model (bench/minizinc_export.hpp): minizinc accepts it and
// Gecode's proven optimum equals Z3's on an example (detach.phn) and on its layering baseline.
// minizinc comes from scripts/deps.sh's MECHFAB_TEST_PACKAGES: missing is a failure.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include <fmt/format.h>

#include "mechfab/layout.hpp"
#include "mechfab/pipeline.hpp"
#include "minizinc_export.hpp"

namespace mechfab::bench {
namespace {

Observations detach_observations() {
  LoadOptions load;
  load.input = std::filesystem::path(MECHFAB_SOURCE_DIR) / "examples" / "detach.phn";
  Diagnostics d;
  auto loaded = load_scene(load, d);
  EXPECT_TRUE(loaded.has_value());
  const StageOptions so = stage_options(summarize_scene(loaded->scene, 150.0), BuildOptions{});
  auto t = simulate(loaded->scene, so.simulate, d);
  EXPECT_TRUE(t.has_value());
  auto o = observe(loaded->scene, *t, so.analyze, d);
  EXPECT_TRUE(o.has_value());
  return *o;
}

TEST(MiniZincExport, GecodeProvesTheSameOptimumAsZ3) {
  ASSERT_TRUE(minizinc_has_gecode()) << "minizinc with Gecode is not installed (scripts/deps.sh MECHFAB_TEST_PACKAGES)";
  const Observations obs = detach_observations();
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("mechfab-mzn-test-{}", ::getpid());
  for (const LayoutMode mode : {LayoutMode::Inclusion, LayoutMode::Layering}) {
    SolveOptions so;
    so.time_limit_s = 10.0;
    auto z3 = layout_mechanism(obs, so, mode);
    ASSERT_TRUE(z3.has_value());
    ASSERT_EQ(z3->layout.status, LayoutStatus::Optimal);
    const MiniZincModel model = depth_model_minizinc(z3->orientation);
    EXPECT_EQ(model.nodes, z3->orientation.nodes);
    const MiniZincRun run = solve_minizinc(model, dir, 20.0);
    ASSERT_TRUE(run.ran) << run.output;
    EXPECT_EQ(run.status, "optimal") << run.output;
    EXPECT_EQ(run.objective, z3->layout.objective) << run.output;
  }
  std::filesystem::remove_all(dir);
}

TEST(MiniZincExport, InfeasibleModelIsUnsatisfiable) {
  ASSERT_TRUE(minizinc_has_gecode());
  // a ⊃ b and b ⊃ a cannot both hold.
  Orientation o;
  o.nodes = {1, 2};
  o.rules = {{RuleKind::Include, 1, 2, "test", false}, {RuleKind::Include, 2, 1, "test", false}};
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("mechfab-mzn-test-u-{}", ::getpid());
  const MiniZincRun run = solve_minizinc(depth_model_minizinc(o), dir, 10.0);
  EXPECT_EQ(run.status, "infeasible") << run.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mechfab::bench
