// Speed of the verify stage (every recorded frame, every pair of solids) on the examples;
// issue target: frogger under 2 s. Simulation, layout, geometry and chassis run once.
// Run: build/bench/mechfab_bench --benchmark_filter=Verify --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <memory>

#include "mechfab/chassis.hpp"
#include "mechfab/pipeline.hpp"
#include "mechfab/verify.hpp"

namespace {

const char* const kExamples[] = {"frogger.phn", "three-leg.phn", "wheel.phn"};

struct Prepared {
  mechfab::Scene scene;
  mechfab::Trajectory trajectory;
  mechfab::Observations observations;
  mechfab::Geometry geometry;
  mechfab::Chassis chassis;
  mechfab::VerifyOptions options;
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
  mechfab::ChassisOptions co;
  co.geometry.scale_mm_per_m = summary.scale_mm_per_m;
  auto g = mechfab::build_geometry(p->scene, p->trajectory, p->observations, l->orientation, l->layout, co.geometry, d);
  if (!g) return nullptr;
  p->geometry = std::move(*g);
  auto c = mechfab::build_chassis(p->scene, p->trajectory, p->observations, l->layout, p->geometry, co, d);
  if (!c) return nullptr;
  p->chassis = std::move(*c);
  p->options.geometry = co.geometry;
  return p;
}

void BM_Verify(benchmark::State& state) {
  const char* name = kExamples[state.range(0)];
  const auto p = prepare(name);
  if (!p) {
    state.SkipWithError("cannot prepare the example");
    return;
  }
  int frames = 0, pairs = 0;
  for (auto _ : state) {
    auto v = mechfab::verify(p->scene, p->trajectory, p->observations, p->geometry,
                             p->chassis.present ? &p->chassis : nullptr, p->options);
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
  state.counters["frames"] = static_cast<double>(p->trajectory.frames.size());
  state.SetLabel(name);
}
BENCHMARK(BM_Verify)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
