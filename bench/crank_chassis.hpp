#pragma once
// The chassis benchmarks' problem: a GRID × GRID domain at 2 mm per element (75 × 75 is the
// paper's 150 mm square), three axles driven like a rotating crank (crank, rocker pivot,
// idler, each in a 4 × 4 ring of solid), a base on the bottom third clamped underneath.
// Used by chassis_bench.cpp (75 × 75) and stage_bench.cpp's grid/frame sweep.
#include <cmath>
#include <numbers>
#include <vector>

#include "mechfab/topopt.hpp"

namespace mechfab::bench {

struct ChassisCase {
  TopOptProblem problem;
  std::vector<std::vector<int>> groups;  // the rings and the base, for the connectivity test
};

inline ChassisCase crank_chassis(int n, int frames) {
  ChassisCase c;
  TopOptProblem& p = c.problem;
  p.nx = n, p.ny = n, p.h_mm = 2.0;  // ABS, 1 mm thick, the TopOptProblem defaults otherwise
  const auto element = [&](int i, int j) { return j * p.nx + i; };
  const auto dof = [&](int i, int j, int k) { return 2 * (j * (p.nx + 1) + i) + k; };
  p.passive.assign(static_cast<std::size_t>(p.nx * p.ny), kDesignElement);
  // Axle nodes at the same relative places on every grid (on 75 × 75: (20, 55), (56, 62), (45, 30)).
  const double rel[3][2] = {{20 / 75.0, 55 / 75.0}, {56 / 75.0, 62 / 75.0}, {45 / 75.0, 30 / 75.0}};
  int axles[3][2];
  for (int k = 0; k < 3; ++k) {
    axles[k][0] = static_cast<int>(std::lround(rel[k][0] * n));
    axles[k][1] = static_cast<int>(std::lround(rel[k][1] * n));
    std::vector<int> ring;
    for (int j = axles[k][1] - 2; j < axles[k][1] + 2; ++j)
      for (int i = axles[k][0] - 2; i < axles[k][0] + 2; ++i) {
        p.passive[static_cast<std::size_t>(element(i, j))] = kSolidElement;
        ring.push_back(element(i, j));
      }
    c.groups.push_back(ring);
  }
  // The base block: the bottom row's middle third, clamped underneath.
  std::vector<int> base;
  for (int i = n / 3; i < 2 * n / 3; ++i) {
    p.passive[static_cast<std::size_t>(element(i, 0))] = kSolidElement;
    base.push_back(element(i, 0));
  }
  c.groups.push_back(base);
  for (int i = n / 3; i <= 2 * n / 3; ++i) p.fixed_dofs.insert(p.fixed_dofs.end(), {dof(i, 0, 0), dof(i, 0, 1)});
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

}  // namespace mechfab::bench
