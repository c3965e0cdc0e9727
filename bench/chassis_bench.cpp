// Speed of the chassis topology optimisation: the whole area search (paper §6.2) on the paper's
// 150 mm square at 2 mm per element (75 × 75), 200 load frames of three axles driven like a
// rotating crank, fixed along a base at the bottom. Issue target: under 1 s.
// Run: build/bench/mechfab_bench --benchmark_filter=Chassis --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "mechfab/topopt.hpp"

namespace {

struct ChassisCase {
  mechfab::TopOptProblem problem;
  std::vector<std::vector<int>> groups;
};

ChassisCase crank_chassis(int frames) {
  ChassisCase c;
  mechfab::TopOptProblem& p = c.problem;
  p.nx = 75, p.ny = 75, p.h_mm = 2.0;  // ABS, 1 mm thick, the TopOptProblem defaults otherwise
  const auto element = [&](int i, int j) { return j * p.nx + i; };
  const auto dof = [&](int i, int j, int k) { return 2 * (j * (p.nx + 1) + i) + k; };
  p.passive.assign(static_cast<std::size_t>(p.nx * p.ny), mechfab::kDesignElement);
  // Axle nodes (crank, rocker pivot, idler) with a 4 × 4 ring of solid around each.
  const int axles[3][2] = {{20, 55}, {56, 62}, {45, 30}};
  for (const auto& a : axles) {
    std::vector<int> ring;
    for (int j = a[1] - 2; j < a[1] + 2; ++j)
      for (int i = a[0] - 2; i < a[0] + 2; ++i) {
        p.passive[static_cast<std::size_t>(element(i, j))] = mechfab::kSolidElement;
        ring.push_back(element(i, j));
      }
    c.groups.push_back(ring);
  }
  // The base block: the bottom row between x = 50 and 100 mm, clamped underneath.
  std::vector<int> base;
  for (int i = 25; i < 50; ++i) {
    p.passive[static_cast<std::size_t>(element(i, 0))] = mechfab::kSolidElement;
    base.push_back(element(i, 0));
  }
  c.groups.push_back(base);
  for (int i = 25; i <= 50; ++i) p.fixed_dofs.insert(p.fixed_dofs.end(), {dof(i, 0, 0), dof(i, 0, 1)});
  // Frame t: crank angle θ; the crank reaction turns with θ, the rocker pivot sees the
  // coupler force (twice per turn), the idler a steady weight plus a ripple.
  for (int t = 0; t < frames; ++t) {
    const double th = 2 * std::numbers::pi * t / frames;
    p.loads.push_back({
        {dof(axles[0][0], axles[0][1], 0), 4.0 * std::cos(th)},
        {dof(axles[0][0], axles[0][1], 1), 4.0 * std::sin(th) - 1.0},
        {dof(axles[1][0], axles[1][1], 0), 2.5 * std::sin(2 * th + 0.4)},
        {dof(axles[1][0], axles[1][1], 1), -1.5 + 1.0 * std::cos(th)},
        {dof(axles[2][0], axles[2][1], 0), 0.5 * std::cos(3 * th)},
        {dof(axles[2][0], axles[2][1], 1), -2.0 + 0.5 * std::sin(th)},
    });
  }
  return c;
}

void BM_ChassisAreaSearch(benchmark::State& state) {
  const ChassisCase c = crank_chassis(200);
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
  ChassisCase c = crank_chassis(200);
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
