#pragma once
// Runs read -> simulate -> analyze on a scene the way `build` does, cached per file.
#include <map>
#include <memory>

#include "mechfab_support/test_support.hpp"
#include "mechfab/observations.hpp"
#include "mechfab/pipeline.hpp"
#include "mechfab/trajectory.hpp"

namespace mechfab::test {

struct Simulated {
  Scene scene;
  SceneSummary summary;
  SimulateOptions sim;
  Trajectory trajectory;
  Observations observations;
  Diagnostics diagnostics;
};

// The options `build` uses by default (0.2 mm sampling, 5 mm axles).
inline SimulateOptions sim_options(const SceneSummary& s) { return stage_options(s, BuildOptions{}).simulate; }
inline AnalyzeOptions analyze_options(const SceneSummary& s) { return stage_options(s, BuildOptions{}).analyze; }

// Simulates and observes an already loaded scene (the scale is taken from `scale_from`).
inline std::unique_ptr<Simulated> run_scene(Scene scene, std::optional<SceneSummary> scale_from = std::nullopt) {
  auto out = std::make_unique<Simulated>();
  out->scene = std::move(scene);
  out->summary = scale_from ? *scale_from : summarize_scene(out->scene, 150.0);
  out->sim = sim_options(out->summary);
  auto t = simulate(out->scene, out->sim, out->diagnostics);
  if (!t) throw std::runtime_error(to_string(t.error()));
  out->trajectory = std::move(*t);
  auto o = observe(out->scene, out->trajectory, analyze_options(out->summary), out->diagnostics);
  if (!o) throw std::runtime_error(to_string(o.error()));
  out->observations = std::move(*o);
  return out;
}

inline const Simulated& simulated(const std::filesystem::path& path) {
  static std::map<std::string, std::unique_ptr<Simulated>> cache;
  auto& slot = cache[path.string()];
  if (!slot) {
    LoadOptions o;
    o.input = path;
    Diagnostics d;
    auto loaded = load_scene(o, d);
    if (!loaded) throw std::runtime_error(to_string(loaded.error()));
    slot = run_scene(std::move(loaded->scene));
  }
  return *slot;
}

inline const Simulated& example(const std::string& name) { return simulated(source_dir() / "examples" / name); }

}  // namespace mechfab::test
