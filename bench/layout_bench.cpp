// Speed of the layout stage on frogger (issue 4: orientation under 10 ms, a proven optimum
// under 100 ms). Simulation and analysis run once, outside the timed loop.
#include <benchmark/benchmark.h>

#include "mechfab/layout.hpp"
#include "mechfab/pipeline.hpp"

#include <set>

namespace {

const mechfab::Observations& frogger() {
  static const mechfab::Observations obs = [] {
    mechfab::LoadOptions load;
    load.input = std::filesystem::path(MECHFAB_SOURCE_DIR) / "examples" / "frogger.phn";
    mechfab::Diagnostics d;
    auto loaded = mechfab::load_scene(load, d);
    const auto summary = mechfab::summarize_scene(loaded->scene, 150.0);
    const auto stage = mechfab::stage_options(summary, mechfab::BuildOptions{});
    const auto& so = stage.simulate;
    const auto& ao = stage.analyze;
    auto t = mechfab::simulate(loaded->scene, so, d);
    return *mechfab::observe(loaded->scene, *t, ao, d);
  }();
  return obs;
}

void BM_OrientFrogger(benchmark::State& state) {
  const auto& obs = frogger();
  for (auto _ : state) benchmark::DoNotOptimize(mechfab::orient_graph(obs));
}
BENCHMARK(BM_OrientFrogger)->Unit(benchmark::kMillisecond);

// Arg 0: Z3, 1: CBC.
void BM_SolveFrogger(benchmark::State& state) {
  const auto orientation = mechfab::orient_graph(frogger());
  mechfab::SolveOptions so;
  so.solver = state.range(0) == 0 ? mechfab::DepthSolver::Z3 : mechfab::DepthSolver::Cbc;
  state.SetLabel(state.range(0) == 0 ? "z3" : "cbc");
  for (auto _ : state) {
    auto layout = mechfab::solve_depths(orientation, so);
    if (!layout || layout->status != mechfab::LayoutStatus::Optimal) state.SkipWithError("not optimal");
    benchmark::DoNotOptimize(layout);
  }
}
BENCHMARK(BM_SolveFrogger)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

#include "scenes/synthetic_graphs.hpp"

namespace {

// Orientation + proven optimum (or the best bound at the 10 s limit) on synthetic mechanisms.
// Args: parts, solver (0: Z3, 1: CBC).
void BM_LayoutSynthetic(benchmark::State& state) {
  const auto obs = mechfab::scenes::synthetic_mechanism(static_cast<int>(state.range(0)));
  mechfab::SolveOptions so;
  so.time_limit_s = 10.0;
  so.solver = state.range(1) == 0 ? mechfab::DepthSolver::Z3 : mechfab::DepthSolver::Cbc;
  std::string status;
  long gap = 0;
  for (auto _ : state) {
    auto r = mechfab::layout_mechanism(obs, so);
    if (!r) {
      state.SkipWithError("layout failed");
      return;
    }
    status = std::string(mechfab::to_string(r->layout.status));
    gap = r->layout.objective - r->layout.bound;
    benchmark::DoNotOptimize(r);
  }
  state.SetLabel(status + (state.range(1) == 0 ? " z3" : " cbc"));
  state.counters["gap"] = static_cast<double>(gap);
}
BENCHMARK(BM_LayoutSynthetic)
    ->ArgsProduct({{10, 25, 50, 100, 200}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
