// Speed of the layout stage on frogger (issue 4: orientation under 10 ms, a proven optimum
// under 100 ms). Simulation and analysis run once, outside the timed loop.
#include <benchmark/benchmark.h>

#include "mechfab/layout.hpp"
#include "mechfab/pipeline.hpp"

namespace {

const mechfab::Observations& frogger() {
  static const mechfab::Observations obs = [] {
    mechfab::LoadOptions load;
    load.input = std::filesystem::path(MECHFAB_SOURCE_DIR) / "examples" / "frogger.phn";
    mechfab::Diagnostics d;
    auto loaded = mechfab::load_scene(load, d);
    const auto summary = mechfab::summarize_scene(loaded->scene, 150.0);
    mechfab::SimulateOptions so;
    so.scale_mm_per_m = summary.scale_mm_per_m;
    so.sample_m = 0.2 / summary.scale_mm_per_m;
    mechfab::AnalyzeOptions ao;
    ao.scale_mm_per_m = summary.scale_mm_per_m;
    ao.axle_m = 5.0 / summary.scale_mm_per_m;
    ao.sweep_sample_m = 0.5 / summary.scale_mm_per_m;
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

void BM_SolveFrogger(benchmark::State& state) {
  const auto orientation = mechfab::orient_graph(frogger());
  for (auto _ : state) {
    auto layout = mechfab::solve_depths(orientation, {});
    if (!layout || layout->status != mechfab::LayoutStatus::Optimal) state.SkipWithError("not optimal");
    benchmark::DoNotOptimize(layout);
  }
}
BENCHMARK(BM_SolveFrogger)->Unit(benchmark::kMillisecond);

}  // namespace
