// Speed of the geometry stage (part solids and meshes) on the examples; issue target:
// frogger under 2 s. The simulation and layout run once, outside the timed loop.
// Run: build/bench/mechfab_bench --benchmark_filter=Geometry --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <memory>

#include "mechfab/geometry.hpp"
#include "mechfab/layout.hpp"
#include "mechfab/observations.hpp"
#include "mechfab/pipeline.hpp"
#include "mechfab/trajectory.hpp"

namespace {

const char* const kExamples[] = {"frogger.phn", "eagle.phn", "three-leg.phn", "gear-pair.phn"};

struct Prepared {
  mechfab::Scene scene;
  mechfab::Trajectory trajectory;
  mechfab::Observations observations;
  mechfab::LayoutResult layout;
  mechfab::GeometryOptions options;
};

std::unique_ptr<Prepared> prepare(const char* name) {
  mechfab::LoadOptions load;
  load.input = std::filesystem::path(MECHFAB_SOURCE_DIR) / "examples" / name;
  mechfab::Diagnostics d;
  auto loaded = mechfab::load_scene(load, d);
  if (!loaded) return nullptr;
  auto p = std::make_unique<Prepared>();
  p->scene = std::move(loaded->scene);
  const auto summary = mechfab::summarize_scene(p->scene, 150.0);
  const auto stage = mechfab::stage_options(summary, mechfab::BuildOptions{});
  auto t = mechfab::simulate(p->scene, stage.simulate, d);
  if (!t) return nullptr;
  p->trajectory = std::move(*t);
  auto o = mechfab::observe(p->scene, p->trajectory, stage.analyze, d);
  if (!o) return nullptr;
  p->observations = std::move(*o);
  auto l = mechfab::layout_mechanism(p->observations, mechfab::SolveOptions{});
  if (!l) return nullptr;
  p->layout = std::move(*l);
  p->options.scale_mm_per_m = summary.scale_mm_per_m;
  return p;
}

void BM_Geometry(benchmark::State& state) {
  const char* name = kExamples[state.range(0)];
  const auto p = prepare(name);
  if (!p) {
    state.SkipWithError("cannot prepare the example");
    return;
  }
  std::size_t triangles = 0;
  double sweeps = 0, solids = 0, meshes = 0;
  for (auto _ : state) {
    mechfab::Diagnostics d;
    auto g = mechfab::build_geometry(p->scene, p->trajectory, p->observations, p->layout.orientation,
                                     p->layout.layout, p->options, d);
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
