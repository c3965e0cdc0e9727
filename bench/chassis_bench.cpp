// Speed of the chassis topology optimisation: the whole area search (paper §6.2) on the paper's
// 150 mm square at 2 mm per element (75 × 75), 200 load frames of three axles driven like a
// rotating crank, fixed along a base at the bottom. Issue target: under 1 s.
// Run: build/bench/mechfab_bench --benchmark_filter=Chassis --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include "crank_chassis.hpp"

namespace {

void BM_ChassisAreaSearch(benchmark::State& state) {
  const mechfab::bench::ChassisCase c = mechfab::bench::crank_chassis(75, 200);
  mechfab::AreaSearchResult last;
  for (auto _ : state) {
    auto r = mechfab::search_area(c.problem, c.groups, 0.25, 0.10);
    if (!r) {
      state.SkipWithError(r.error().message.c_str());
      return;
    }
    last = std::move(*r);
    benchmark::DoNotOptimize(last);
  }
  state.counters["optimizations"] = last.optimizations;
  state.counters["fe_iterations"] = last.iterations;
  state.counters["area_fraction"] = last.volume_fraction;
  state.counters["disconnected_at"] = last.disconnected_fraction;
  state.counters["connected"] = last.connected;
  state.counters["compliance_Nmm"] = last.compliance;
}
BENCHMARK(BM_ChassisAreaSearch)->Unit(benchmark::kMillisecond)->Iterations(1);

// The first 40 iterations at the start fraction, with and without skipping void elements: the
// cost per iteration (the first few run on the whole grid either way).
void BM_ChassisOptimizeStart(benchmark::State& state) {
  mechfab::bench::ChassisCase c = mechfab::bench::crank_chassis(75, 200);
  c.problem.volume_fraction = 0.10;
  c.problem.max_iterations = 40;
  c.problem.skip_void_elements = state.range(0) != 0;
  int iterations = 0, cases = 0;
  for (auto _ : state) {
    auto r = mechfab::optimize_topology(c.problem);
    if (!r) {
      state.SkipWithError(r.error().message.c_str());
      return;
    }
    iterations = r->iterations, cases = r->equivalent_load_cases;
    benchmark::DoNotOptimize(r);
  }
  state.counters["fe_iterations"] = iterations;
  state.counters["equivalent_cases"] = cases;
  state.SetLabel(state.range(0) ? "skip void" : "full grid");
}
BENCHMARK(BM_ChassisOptimizeStart)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
