#pragma once
// Runs layout -> geometry -> chassis on a simulated example the way `build` does, for the
// geometry, chassis and verify suites and the benchmarks of those stages (bench/ includes
// this file by its relative path). Errors throw: a broken set-up is the test's failure.
#include <map>
#include <memory>
#include <string>
#include <tuple>

#include "mechfab/chassis.hpp"
#include "mechfab/geometry.hpp"
#include "mechfab/layout.hpp"
#include "mechfab/verify.hpp"
#include "mechfab_support/sim_support.hpp"

namespace mechfab::test {

// The last stage `build_through` runs.
enum class Through { Layout, Geometry, Chassis };

struct Built {
  LayoutResult layout;
  ChassisOptions options;  // `options.geometry`: the geometry stage's options
  Geometry geometry;       // empty when built through the layout only
  Chassis chassis;         // empty unless built through the chassis
};

inline std::unique_ptr<Built> build_through(const Simulated& s, Through last, LayoutMode mode = LayoutMode::Inclusion,
                                            DriveKind drive = DriveKind::None) {
  auto lay = layout_mechanism(s.observations, SolveOptions{}, mode);
  if (!lay) throw std::runtime_error(to_string(lay.error()));
  auto b = std::make_unique<Built>();
  b->layout = std::move(*lay);
  b->options.geometry.scale_mm_per_m = s.summary.scale_mm_per_m;
  b->options.geometry.drive = drive;
  if (last == Through::Layout) return b;
  Diagnostics d;
  auto g = build_geometry(s.scene, s.trajectory, s.observations, b->layout.orientation, b->layout.layout,
                          b->options.geometry, d);
  if (!g) throw std::runtime_error(to_string(g.error()));
  b->geometry = std::move(*g);
  if (last == Through::Geometry) return b;
  auto c = build_chassis(s.scene, s.trajectory, s.observations, b->layout.layout, b->geometry, b->options, d);
  if (!c) throw std::runtime_error(to_string(c.error()));
  b->chassis = std::move(*c);
  return b;
}

// The same for an example, nullptr instead of an exception (a benchmark skips it).
inline std::unique_ptr<Built> try_build_example(const std::string& name, Through last) noexcept {
  try {
    return build_through(example(name), last);
  } catch (const std::exception&) {
    return nullptr;
  }
}

// An example built once per (file, last stage, layout mode) for the whole test program.
inline const Built& built_example(const std::string& name, Through last, LayoutMode mode = LayoutMode::Inclusion) {
  static std::map<std::tuple<std::string, Through, LayoutMode>, std::unique_ptr<Built>> cache;
  auto& slot = cache[{name, last, mode}];
  if (!slot) slot = build_through(example(name), last, mode);
  return *slot;
}

// The options the verify stage gets from `build` for these solids.
inline VerifyOptions verify_options(const Built& b) {
  VerifyOptions vo;
  vo.geometry = b.options.geometry;
  return vo;
}

}  // namespace mechfab::test
