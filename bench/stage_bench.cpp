// mechfab_stagebench: the per-stage measurements behind scripts/bench. One process measures
// one run of one case (so that peak memory is the case's own) and prints one JSON object.
//
//   mechfab_stagebench gen FAMILY PARTS OUT.phn
//       writes a synthetic mechanism (tools/scenes/synthetic.hpp) as an Algodoo .phn file
//   mechfab_stagebench run SCENE [--size-mm MM] [--last STAGE] [--solver-time-s S] [--kit]
//                          [--compare DIR] [--mzn-time-s S] [--max-time-s S]
//       read → simulate → analyze → layout → geometry → chassis → verify on SCENE with the
//       options of `mechfab build` (the model fits --size-mm, 150 mm), each stage timed, with
//       the process's peak RSS after it. --compare DIR: also the layering baseline and the
//       depth model solved by MiniZinc/Gecode (files in DIR; its limit --mzn-time-s, by
//       default the same as --solver-time-s). --kit: after a verification that passes, the
//       kit of `--print kit` (fused bodies, cuts, pegs, plates) timed as the stage "kit".
//   mechfab_stagebench chassis GRID FRAMES
//       the topology optimisation's area search on a GRID × GRID design domain with FRAMES
//       load frames (a crank, a rocker pivot and an idler)
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <numbers>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mechfab/chassis.hpp"
#include "mechfab/geometry.hpp"
#include "mechfab/layout.hpp"
#include "mechfab/pipeline.hpp"
#include "mechfab/read_scene.hpp"
#include "mechfab/topopt.hpp"
#include "mechfab/kit.hpp"
#include "mechfab/verify.hpp"
#include "crank_chassis.hpp"
#include "minizinc_export.hpp"
#include "scenes/design.hpp"
#include "scenes/synthetic.hpp"
#include "scenes/to_scene.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::ordered_json;
using namespace mechfab;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

long peak_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

int levels_of(const Layout& layout) {
  int levels = 0;
  for (const auto& [n, i] : layout.intervals) levels = std::max(levels, i.h + 1);
  return levels;
}

double thickness_mm(int levels) {
  const BuildOptions defaults;
  return levels > 0 ? levels * (defaults.thickness_mm + defaults.spacing_mm) - defaults.spacing_mm : 0.0;
}

ordered_json stage_json(std::string_view name, double ms, std::string status) {
  ordered_json j;
  j["stage"] = name;
  j["ms"] = ms;
  j["peak_rss_kb"] = peak_rss_kb();
  j["status"] = std::move(status);
  return j;
}

int usage() {
  std::cerr << "usage: mechfab_stagebench gen FAMILY PARTS OUT.phn\n"
               "       mechfab_stagebench run SCENE [--size-mm MM] [--last STAGE] [--solver-time-s S] "
               "[--compare DIR] [--mzn-time-s S] [--max-time-s S]\n"
               "       mechfab_stagebench chassis GRID FRAMES\n";
  return 2;
}

// The scene library's synthetic design, written by its .phn writer; checked first through
// the core's reader and validation (what `mechfab build` will do with the file).
int gen(int argc, char** argv) {
  if (argc != 5) return usage();
  scenes::Family family{};
  if (!scenes::family_from_string(argv[2], family)) return usage();
  std::string text;
  try {
    const scenes::Design design = scenes::synthetic_design(family, std::atoi(argv[3]));
    if (auto ok = validate_scene(scenes::to_scene(design)); !ok) {
      std::cerr << "generated scene is invalid: " << to_string(ok.error()) << "\n";
      return 1;
    }
    text = scenes::write_phn(design);
  } catch (const std::exception& e) {
    std::cerr << "cannot generate the scene: " << e.what() << "\n";
    return 1;
  }
  std::ofstream(argv[4], std::ios::binary) << text;
  return 0;
}

int run(int argc, char** argv) {
  if (argc < 3) return usage();
  std::string scene_path = argv[2], compare_dir;
  double size_mm = 150.0;
  Stage last = Stage::Verify;
  double solver_time_s = 10.0, max_time_s = 30.0, mzn_time_s = -1.0;
  bool kit = false;  // --kit: after a verification that passed, the kit (`--print kit`) too
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--size-mm") size_mm = std::atof(value().c_str());
    else if (a == "--last") {
      const auto s = stage_from_string(value());
      if (!s) return usage();
      last = *s;
    } else if (a == "--solver-time-s") solver_time_s = std::atof(value().c_str());
    else if (a == "--max-time-s") max_time_s = std::atof(value().c_str());
    else if (a == "--mzn-time-s") mzn_time_s = std::atof(value().c_str());
    else if (a == "--compare") compare_dir = value();
    else if (a == "--kit") kit = true;
    else return usage();
  }
  auto wanted = [&](Stage s) { return static_cast<int>(s) <= static_cast<int>(last); };

  ordered_json out;
  out["scene"] = scene_path;
  ordered_json stages = ordered_json::array();
  std::string stopped;  // why the later stages did not run
  auto skip_rest = [&](std::string why) {
    if (stopped.empty()) stopped = std::move(why);
  };

  // read
  Diagnostics diag;
  LoadOptions load;
  load.input = scene_path;
  load.size_mm = size_mm;
  auto t0 = Clock::now();
  auto loaded = load_scene(load, diag);
  if (!loaded) {
    out["error"] = to_string(loaded.error());
    std::cout << out.dump() << "\n";
    return 1;
  }
  const Scene& scene = loaded->scene;
  const SceneSummary summary = summarize_scene(scene, load.size_mm);
  stages.push_back(stage_json("read", ms_since(t0), "done"));
  out["parts"] = summary.parts;
  out["hinges"] = summary.hinges;
  out["motors"] = summary.motors;
  out["scale_mm_per_m"] = summary.scale_mm_per_m;
  out["size_mm"] = {summary.size_mm.x, summary.size_mm.y};

  BuildOptions build;
  build.max_time_s = max_time_s;
  const StageOptions so = stage_options(summary, build);
  GeometryOptions go;
  go.scale_mm_per_m = summary.scale_mm_per_m;

  std::optional<Trajectory> trajectory;
  if (wanted(Stage::Simulate)) {
    t0 = Clock::now();
    SettledStart start;
    auto t = simulate_settled(scene, so.simulate, summary.scale_mm_per_m, start, diag);
    const double ms = ms_since(t0);
    if (!t) {
      stages.push_back(stage_json("simulate", ms, "failed: " + t.error().message));
      skip_rest("the simulation failed");
    } else {
      trajectory = std::move(*t);
      auto j = stage_json("simulate", ms, "done");
      j["frames"] = trajectory->frames.size();
      j["simulated_s"] = trajectory->duration_s;
      j["stop_reason"] = trajectory->stop_reason;
      stages.push_back(j);
    }
  }
  std::optional<Observations> obs;
  if (wanted(Stage::Analyze) && stopped.empty()) {
    t0 = Clock::now();
    auto o = observe(scene, *trajectory, so.analyze, diag);
    const double ms = ms_since(t0);
    if (!o) {
      stages.push_back(stage_json("analyze", ms, "failed: " + o.error().message));
      skip_rest("the analysis failed");
    } else {
      obs = std::move(*o);
      auto j = stage_json("analyze", ms, "done");
      j["joints"] = obs->joints.size();
      j["overlaps"] = obs->overlaps.size();
      j["contacts"] = obs->contacts.size();
      j["erasures"] = obs->erasures.size();
      j["detachments"] = obs->detachments.size();
      stages.push_back(j);
    }
  }
  std::optional<LayoutResult> layout;
  if (wanted(Stage::Layout) && stopped.empty()) {
    SolveOptions solve;
    solve.time_limit_s = solver_time_s;
    t0 = Clock::now();
    auto l = layout_mechanism(*obs, solve);
    const double ms = ms_since(t0);
    if (!l) {
      stages.push_back(stage_json("layout", ms, "failed: " + l.error().message));
      skip_rest("the layout failed");
    } else {
      layout = std::move(*l);
      const Layout& lay = layout->layout;
      const std::string status(to_string(lay.status));
      auto j = stage_json("layout", ms, status == "optimal" ? "done" : status == "feasible" ? "limit hit" : status);
      j["layout_status"] = status;
      j["orient_ms"] = layout->orient_ms;
      j["solve_ms"] = lay.solve_ms;
      j["objective"] = lay.objective;
      j["bound"] = lay.bound;
      j["levels"] = levels_of(lay);
      j["rules"] = layout->orientation.rules.size();
      j["retries"] = layout->retries;
      stages.push_back(j);
      if (lay.status == LayoutStatus::Infeasible) skip_rest("the layout is infeasible");
    }
  }
  // Side by side: the layering baseline, and the same depth model in MiniZinc / Gecode.
  if (layout && !compare_dir.empty()) {
    ordered_json cmp;
    const HingeSupport inc = hinge_support(*obs, layout->orientation);
    cmp["inclusion"] = {{"status", to_string(layout->layout.status)},
                        {"levels", levels_of(layout->layout)},
                        {"total_thickness_mm", thickness_mm(levels_of(layout->layout))},
                        {"hinges", inc.total},
                        {"hinges_both_sides", inc.both_sides}};
    SolveOptions solve;
    solve.time_limit_s = solver_time_s;
    t0 = Clock::now();
    auto base = layout_mechanism(*obs, solve, LayoutMode::Layering);
    const double base_ms = ms_since(t0);
    if (base) {
      const HingeSupport hs = hinge_support(*obs, base->orientation);
      cmp["layering"] = {{"status", to_string(base->layout.status)},
                         {"levels", levels_of(base->layout)},
                         {"total_thickness_mm", thickness_mm(levels_of(base->layout))},
                         {"hinges", hs.total},
                         {"hinges_both_sides", hs.both_sides},
                         {"ms", base_ms}};
    } else {
      cmp["layering"] = {{"status", "failed: " + base.error().message}};
    }
    // The final orientation of the inclusion layout: Z3's time on it is the last solve's.
    const Layout& z3 = layout->layout;
    cmp["z3"] = {{"status", to_string(z3.status)}, {"objective", z3.objective}, {"bound", z3.bound},
                 {"ms", z3.solve_ms}, {"components", z3.components}, {"nodes", layout->orientation.nodes.size()},
                 {"rules", layout->orientation.rules.size()}};
    const auto model = bench::depth_model_minizinc(layout->orientation);
    const auto mz = bench::solve_minizinc(model, compare_dir, mzn_time_s > 0 ? mzn_time_s : solver_time_s);
    cmp["minizinc"] = {{"status", mz.status}, {"objective", mz.objective}, {"wall_ms", mz.wall_ms},
                       {"flat_ms", mz.flat_ms}, {"solve_ms", mz.solve_ms}, {"best_ms", mz.best_ms}, {"peak_rss_kb", mz.peak_rss_kb}};
    if (!mz.ran) cmp["minizinc"]["output"] = mz.output;
    out["compare"] = cmp;
  }
  std::optional<Geometry> geometry;
  if (wanted(Stage::Geometry) && stopped.empty()) {
    t0 = Clock::now();
    auto g = build_geometry(scene, *trajectory, *obs, layout->orientation, layout->layout, go, diag);
    const double ms = ms_since(t0);
    if (!g) {
      stages.push_back(stage_json("geometry", ms, "failed: " + g.error().message));
      skip_rest("the geometry failed");
    } else {
      geometry = std::move(*g);
      int problems = 0;
      std::size_t triangles = 0;
      for (const PartSolid& p : geometry->parts) {
        problems += static_cast<int>(p.problems.size());
        triangles += p.mesh.triangles.size();
      }
      // Parts with problems are still built and measured (build would stop here, exit 3).
      auto j = stage_json("geometry", ms, problems ? fmt::format("done, {} part problems", problems) : "done");
      j["triangles"] = triangles;
      j["problems"] = problems;
      j["sweeps_ms"] = geometry->sweeps_ms;
      stages.push_back(j);
    }
  }
  std::optional<Chassis> chassis;
  ChassisOptions co;
  co.geometry = go;
  if (wanted(Stage::Chassis) && stopped.empty()) {
    t0 = Clock::now();
    auto c = build_chassis(scene, *trajectory, *obs, layout->layout, *geometry, co, diag);
    const double ms = ms_since(t0);
    if (!c) {
      stages.push_back(stage_json("chassis", ms, "failed: " + c.error().message));
      skip_rest("the chassis failed");
    } else {
      chassis = std::move(*c);
      auto j = stage_json("chassis", ms, chassis->problems.empty() ? "done" : fmt::format("done, {} problems", chassis->problems.size()));
      j["present"] = chassis->present;
      j["grid"] = {chassis->nx, chassis->ny};
      j["optimizations"] = chassis->optimizations;
      j["optimize_ms"] = chassis->optimize_ms;
      j["load_frames"] = chassis->load_frames;
      stages.push_back(j);
    }
  }
  if (wanted(Stage::Verify) && stopped.empty()) {
    VerifyOptions vo;
    vo.geometry = go;
    t0 = Clock::now();
    auto v = verify(scene, *trajectory, *obs, *geometry, chassis && chassis->present ? &*chassis : nullptr, vo);
    const double ms = ms_since(t0);
    if (!v) {
      stages.push_back(stage_json("verify", ms, "failed: " + v.error().message));
    } else {
      auto j = stage_json("verify", ms, v->ok() ? "done, ok" : fmt::format("done, {} failures", v->failures.size()));
      j["pairs"] = v->pairs.size();
      stages.push_back(j);
      if (kit && v->ok()) {
        std::vector<std::vector<NodeId>> bodies;
        for (const BodyCheck& b : v->bodies) bodies.push_back(b.parts);
        t0 = Clock::now();
        const BuildOptions defaults;
        auto k = make_kit(*geometry, chassis && chassis->present ? &chassis->slabs : nullptr, bodies, defaults.kit,
                          {defaults.bed_x_mm, defaults.bed_y_mm}, defaults.kit_gap_mm);
        const double kit_ms = ms_since(t0);
        if (!k) {
          stages.push_back(stage_json("kit", kit_ms, "failed: " + k.error().message));
        } else {
          const bool made = k->problems.empty() && k->plan.problems.empty();
          auto kj = stage_json("kit", kit_ms, made ? "done" : "done, refused");
          kj["pieces"] = k->plan.pieces.size();
          kj["plates"] = k->plates;
          stages.push_back(kj);
        }
      }
    }
  }
  out["stages"] = stages;
  if (!stopped.empty()) out["stopped"] = stopped;
  std::cout << out.dump() << "\n";
  return 0;
}

// The chassis benchmark's crank problem (bench/crank_chassis.hpp) on a GRID × GRID domain.
int chassis(int argc, char** argv) {
  if (argc != 4) return usage();
  const int n = std::atoi(argv[2]), frames = std::atoi(argv[3]);
  if (n < 10 || frames < 1) return usage();
  const bench::ChassisCase c = bench::crank_chassis(n, frames);
  const auto t0 = Clock::now();
  auto r = search_area(c.problem, c.groups, 0.25, 0.10);
  const double ms = ms_since(t0);
  ordered_json out;
  out["grid"] = n;
  out["frames"] = frames;
  out["ms"] = ms;
  out["peak_rss_kb"] = peak_rss_kb();
  if (!r) {
    out["status"] = "failed: " + r.error().message;
  } else {
    out["status"] = "done";
    out["optimizations"] = r->optimizations;
    out["fe_iterations"] = r->iterations;
    out["area_fraction"] = r->volume_fraction;
  }
  std::cout << out.dump() << "\n";
  return r ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  const std::string verb = argv[1];
  try {
    if (verb == "gen") return gen(argc, argv);
    if (verb == "run") return run(argc, argv);
    if (verb == "chassis") return chassis(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "mechfab_stagebench: " << e.what() << "\n";
    return 1;
  }
  return usage();
}
