// Speed of the geometry stage (part solids and meshes) on the examples; issue target:
// frogger under 2 s. The simulation and layout run once, outside the timed loop.
// Run: build/bench/mechfab_bench --benchmark_filter=Geometry --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <memory>

#include "mechfab_support/built_support.hpp"

namespace {

const char* const kExamples[] = {"frogger.phn", "eagle.phn", "three-leg.phn", "gear-pair.phn"};

void BM_Geometry(benchmark::State& state) {
  const char* name = kExamples[state.range(0)];
  const auto p = mechfab::test::try_build_example(name, mechfab::test::Through::Layout);
  if (!p) {
    state.SkipWithError("cannot prepare the example");
    return;
  }
  const auto& s = mechfab::test::example(name);
  std::size_t triangles = 0;
  double sweeps = 0, solids = 0, meshes = 0;
  for (auto _ : state) {
    mechfab::Diagnostics d;
    auto g = mechfab::build_geometry(s.scene, s.trajectory, s.observations, p->layout.orientation, p->layout.layout,
                                     p->options.geometry, d);
    if (!g) {
      state.SkipWithError("geometry failed");
      return;
    }
    triangles = 0;
    for (const auto& part : g->parts) triangles += part.mesh.triangles.size();
    sweeps = g->sweeps_ms, solids = g->solids_ms, meshes = g->meshes_ms;
    benchmark::DoNotOptimize(g);
  }
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["sweeps_ms"] = sweeps;
  state.counters["solids_ms"] = solids;
  state.counters["meshes_ms"] = meshes;
  state.SetLabel(name);
}
BENCHMARK(BM_Geometry)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
