// Speed of the verify stage (every recorded frame, every pair of solids) on the examples;
// issue target: frogger under 2 s. Simulation, layout, geometry and chassis run once.
// Run: build/bench/mechfab_bench --benchmark_filter=Verify --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <memory>

#include "mechfab_support/built_support.hpp"

namespace {

const char* const kExamples[] = {"frogger.phn", "three-leg.phn", "wheel.phn"};

void BM_Verify(benchmark::State& state) {
  const char* name = kExamples[state.range(0)];
  const auto p = mechfab::test::try_build_example(name, mechfab::test::Through::Chassis);
  if (!p) {
    state.SkipWithError("cannot prepare the example");
    return;
  }
  const auto& s = mechfab::test::example(name);
  const mechfab::VerifyOptions options = mechfab::test::verify_options(*p);
  int frames = 0, pairs = 0;
  for (auto _ : state) {
    auto v = mechfab::verify(s.scene, s.trajectory, s.observations, p->geometry,
                             p->chassis.present ? &p->chassis : nullptr, options);
    if (!v) {
      state.SkipWithError("verification failed to run");
      return;
    }
    frames = 0;
    for (const auto& pc : v->pairs) frames += pc.frames_checked;
    pairs = static_cast<int>(v->pairs.size());
    benchmark::DoNotOptimize(v);
  }
  state.counters["pairs"] = pairs;
  state.counters["frames_measured"] = frames;
  state.counters["frames"] = static_cast<double>(s.trajectory.frames.size());
  state.SetLabel(name);
}
BENCHMARK(BM_Verify)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
