// Speed of simulate + analyze on the examples (issue target: frogger under 1 s).
// Run: build/bench/mechfab_bench --benchmark_filter=Simulate --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include "mechfab/observations.hpp"
#include "mechfab/pipeline.hpp"
#include "mechfab/trajectory.hpp"

namespace {

const char* const kExamples[] = {"frogger.phn", "eagle.phn", "gear-pair.phn"};

void BM_SimulateAndAnalyze(benchmark::State& state) {
  mechfab::LoadOptions load;
  load.input = std::filesystem::path(MECHFAB_SOURCE_DIR) / "examples" / kExamples[state.range(0)];
  mechfab::Diagnostics d;
  auto loaded = mechfab::load_scene(load, d);
  if (!loaded) {
    state.SkipWithError("cannot read the example");
    return;
  }
  const auto summary = mechfab::summarize_scene(loaded->scene, 150.0);
  const auto stage = mechfab::stage_options(summary, mechfab::BuildOptions{});
  const auto& so = stage.simulate;
  const auto& ao = stage.analyze;
  std::size_t frames = 0;
  for (auto _ : state) {
    mechfab::Diagnostics diag;
    auto t = mechfab::simulate(loaded->scene, so, diag);
    if (!t) {
      state.SkipWithError("simulation failed");
      return;
    }
    auto o = mechfab::observe(loaded->scene, *t, ao, diag);
    frames = t->frames.size();
    benchmark::DoNotOptimize(o);
  }
  state.counters["frames"] = static_cast<double>(frames);
  state.SetLabel(kExamples[state.range(0)]);
}
BENCHMARK(BM_SimulateAndAnalyze)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
