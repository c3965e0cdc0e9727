// mechfab CLI: parses arguments, calls the pipeline, maps errors to exit codes.
//
// Exit codes (a contract): 0 done; 1 bad input; 2 bad usage; 3 read but cannot be
// fabricated; 4 internal error; 5 a time limit ran out (--time-limit-s, or --solver-time-s
// before any layout was found).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <stop_token>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "mechfab/pipeline.hpp"
#include "mechfab/serve.hpp"

namespace {

using namespace mechfab;
using Clock = std::chrono::steady_clock;

int exit_code(ErrorCode code) {
  switch (code) {
    case ErrorCode::BadInput: return 1;
    case ErrorCode::BadUsage: return 2;
    case ErrorCode::NotFabricable: return 3;
    case ErrorCode::Internal: return 4;
    case ErrorCode::TimeLimit: return 5;
  }
  return 4;
}

int fail(const Error& e) {
  fmt::print(stderr, "mechfab: {}\n", to_string(e));
  return exit_code(e.code);
}

void print_warnings(const std::vector<std::string>& lines) {
  for (const std::string& w : lines) fmt::print(stderr, "warning: {}\n", w);
}

// --exclude values: a geomID or a colour "#rrggbb".
Result<SceneSettings> parse_excludes(const std::vector<std::string>& values) {
  SceneSettings s;
  for (const std::string& v : values) {
    if (v.starts_with("#")) {
      auto rgb = parse_hex_color(v);
      if (!rgb) return std::unexpected(rgb.error());
      s.exclude_colors.push_back(*rgb);
      continue;
    }
    std::size_t used = 0;
    long long id = 0;
    try {
      id = std::stoll(v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != v.size() || id <= 0)
      return make_error(ErrorCode::BadUsage, fmt::format("--exclude '{}': expected a geomID or a colour #rrggbb", v));
    s.exclude_geoms.push_back(id);
  }
  return s;
}

struct SceneArgs {
  std::string scene;
  std::vector<std::string> exclude;
  std::string settings;
  bool no_settings = false;
  double size_mm = 150.0;

  void add_to(CLI::App* cmd) {
    cmd->add_option("SCENE", scene, "Algodoo scene (.phz, .phn) or mechfab JSON scene (.json)")->required();
    cmd->add_option("--exclude", exclude,
                    "Do not fabricate these geoms (simulation-only drivers): a geomID or a colour #rrggbb; repeatable");
    cmd->add_option("--settings", settings, "Per-scene settings file (default: SCENE's .mechfab.json sidecar)");
    cmd->add_flag("--no-settings", no_settings, "Ignore the sidecar settings file");
    cmd->add_option("--size-mm", size_mm, "Scale the model so its bounding box fits this square (mm)")
        ->check(CLI::Range(1.0, 10000.0));
  }

  Result<LoadOptions> options() const {
    LoadOptions o;
    o.input = scene;
    o.size_mm = size_mm;
    o.use_sidecar = !no_settings;
    if (!settings.empty()) o.settings_file = settings;
    auto s = parse_excludes(exclude);
    if (!s) return std::unexpected(s.error());
    o.settings = std::move(*s);
    return o;
  }
};

int run_inspect(const SceneArgs& args, bool json) {
  auto options = args.options();
  if (!options) return fail(options.error());
  Diagnostics diag;
  auto loaded = load_scene(*options, diag);
  if (!loaded) return fail(loaded.error());
  const SceneSummary s = summarize_scene(loaded->scene, options->size_mm);
  const auto warnings = warning_lines(diag);
  if (json) {
    fmt::print("{}", inspect_to_json(options->input, loaded->format, s, warnings));
    return 0;
  }
  print_warnings(warnings);
  fmt::print("{} ({}){}\n", options->input.string(), to_string(loaded->format),
             loaded->scene.title.empty() ? "" : fmt::format(" \"{}\"", loaded->scene.title));
  fmt::print("  parts {} (bodies {}), background geoms {}, excluded {}\n", s.parts, s.bodies, s.background_geoms,
             s.excluded);
  fmt::print("  boxes {}, circles {}, polygons {}, planes {}\n", s.boxes, s.circles, s.polygons, s.planes);
  fmt::print("  hinges {} (motors {}), fixjoints {}\n", s.hinges, s.motors, s.fixjoints);
  fmt::print("  scale {:.3f} mm/m, size {:.1f} x {:.1f} mm\n", s.scale_mm_per_m, s.size_mm.x, s.size_mm.y);
  if (loaded->settings_used) fmt::print("  settings from {}\n", loaded->settings_used->string());
  return 0;
}

int run_build_verb(const SceneArgs& args, const std::string& out_dir, const std::string& stop_after,
                   BuildOptions options, bool quiet) {
  auto load = args.options();
  if (!load) return fail(load.error());
  options.load = std::move(*load);
  options.out_dir = out_dir;
  if (!stop_after.empty()) {
    options.stop_after = stage_from_string(stop_after);
    if (!options.stop_after)
      return fail(Error{ErrorCode::BadUsage,
                        fmt::format("--stop-after '{}': not a stage (read, simulate, analyze, layout, geometry, "
                                    "chassis, verify)",
                                    stop_after),
                        {}});
  }
  // Progress on stderr, stage by stage as each ends (its line and the warnings so far), so
  // a long build says where it is. On a terminal a live line also shows the running stage,
  // how far it has come (where the stage says) and its time, redrawn twice a second.
  // `--quiet`: only the reason when the build fails or refuses the design.
  const bool tty = ::isatty(2) == 1 && !quiet;
  options.stage_fraction = Progress::shared();
  Diagnostics diag;
  std::mutex mu;
  std::size_t warned = 0;
  std::string running;
  Clock::time_point since = Clock::now();
  const auto flush_warnings = [&] {
    if (quiet) return;
    for (; warned < diag.warnings.size(); ++warned) {
      const Warning& w = diag.warnings[warned];
      const std::string where = to_string(w.location);
      fmt::print(stderr, "warning: {}\n", where.empty() ? w.message : fmt::format("{}: {}", where, w.message));
    }
  };
  options.progress = [&](Stage stage) {
    const std::lock_guard lock(mu);
    running = to_string(stage);
    since = Clock::now();
    if (tty) fmt::print(stderr, "\r\x1b[K  {:<9} running...", running);
  };
  options.stage_done = [&](const StageReport& s) {
    const std::lock_guard lock(mu);
    running.clear();
    if (tty) fmt::print(stderr, "\r\x1b[K");
    flush_warnings();
    if (quiet) return;
    if (s.status == StageStatus::Done)
      fmt::print(stderr, "  {:<9} done ({:.1f} ms)\n", to_string(s.stage), s.time_ms);
    else
      fmt::print(stderr, "  {:<9} {}: {}\n", to_string(s.stage), to_string(s.status), s.message);
    std::fflush(stderr);
  };
  std::jthread ticker;
  if (tty)
    ticker = std::jthread([&](std::stop_token stop) {
      while (!stop.stop_requested()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        const std::lock_guard lock(mu);
        const double f = options.stage_fraction.get();
        if (!running.empty())
          fmt::print(stderr, "\r\x1b[K  {:<9} running... {}{:.0f} s", running,
                     f > 0.0 ? fmt::format("{:3.0f} %, ", 100.0 * f) : std::string(),
                     std::chrono::duration<double>(Clock::now() - since).count());
      }
    });
  auto report = run_build(options, diag);
  if (ticker.joinable()) {
    ticker.request_stop();
    ticker.join();
  }
  if (tty) fmt::print(stderr, "\r\x1b[K");
  flush_warnings();
  if (!report) return fail(report.error());
  if (!quiet) {
    fmt::print("wrote {}:\n", options.out_dir.string());
    for (const std::string& f : report->outputs) fmt::print("  {}\n", (options.out_dir / f).string());
  }
  if (report->not_fabricable) return fail(*report->not_fabricable);
  if (quiet) return 0;
  const bool incomplete = std::any_of(report->stages.begin(), report->stages.end(),
                                      [](const StageReport& s) { return s.status != StageStatus::Done; });
  const bool meshes = std::find(report->outputs.begin(), report->outputs.end(), "mechanism.3mf") != report->outputs.end();
  if (incomplete)
    fmt::print(stderr, "note: not every stage ran (--stop-after){}\n",
               meshes ? "; the meshes are written but not verified" : "; no printable mesh was produced");
  if (meshes) {
    // What to do next, and what to look at.
    fmt::print(stderr, "next: slice {} (one object: the parts print pre-assembled), open {} to see it move\n",
               (options.out_dir / "mechanism.3mf").string(), (options.out_dir / "report.html").string());
    if (const auto& v = report->verification)
      fmt::print(stderr, "check: smallest clearance {:.2f} mm between moving solids, footprint {:.0f} x {:.0f} mm\n",
                 v->min_clearance_mm, v->footprint_mm.x, v->footprint_mm.y);
  }
  return 0;
}

int run_convert(const std::string& in, const std::string& out) {
  auto out_format = format_from_path(out);
  if (!out_format) return fail(out_format.error());
  Diagnostics diag;
  auto scene = read_scene(in, ReadOptions{}, diag);
  if (!scene) return fail(scene.error());
  print_warnings(warning_lines(diag));
  std::string bytes;
  if (*out_format == SceneFormat::Json) {
    bytes = scene_to_json(*scene);
  } else {
    if (!scene->unsupported.empty())
      fmt::print(stderr, "warning: objects mechfab does not model (springs, scripts, ...) are not carried over\n");
    bytes = scene_to_thyme(*scene);
    if (*out_format == SceneFormat::Phz) {
      auto packed = pack_phz(bytes);
      if (!packed) return fail(packed.error());
      bytes = std::move(*packed);
    }
  }
  if (auto r = write_file_atomic(out, bytes); !r) return fail(r.error());
  fmt::print("wrote {}\n", out);
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{"mechfab: turn a 2D Algodoo mechanism into a 3D-printable, pre-assembled mechanism"};
  app.set_version_flag("--version", std::string("mechfab 0.1.0"));
  app.require_subcommand(1);

  SceneArgs inspect_args;
  bool inspect_json = false;
  CLI::App* inspect = app.add_subcommand("inspect", "Read and validate a scene, print its summary");
  inspect_args.add_to(inspect);
  inspect->add_flag("--json", inspect_json, "Print {input, scene} as JSON");

  SceneArgs build_args;
  std::string out_dir, stop_after;
  CLI::App* build = app.add_subcommand("build", "Run every stage and write OUTDIR/summary.json and the outputs");
  build_args.add_to(build);
  build->add_option("-o,--out", out_dir, "Output folder")->required();
  build->add_option("--stop-after", stop_after,
                    "Stop after this stage: read, simulate, analyze, layout, geometry, chassis, verify");
  bool no_gravity = false;
  bool quiet = false;
  double max_time_s = 30.0, sample_mm = 0.2, axle_mm = 5.0;
  build->add_flag("--no-gravity", no_gravity, "Simulate without the scene's gravity");
  build->add_flag("-q,--quiet", quiet, "Print nothing but the reason when the build fails or refuses the design");
  bool estimate = false;
  build->add_flag("--estimate-print", estimate,
                  "Slice mechanism.3mf with PrusaSlicer, when it is installed, with its supports, for the print time, "
                  "filament and support it estimates (summary.json and the report; at most 120 s)");
  build->add_option("--max-time-s", max_time_s, "Stop the simulation here when no period is found (s)")
      ->check(CLI::Range(0.1, 3600.0));
  build->add_option("--sample-mm", sample_mm,
                    "Record frames so no part moves more than this relative to another between frames (print mm)")
      ->check(CLI::Range(0.01, 10.0));
  build->add_option("--axle-mm", axle_mm, "Axle diameter at print scale (mm)")->check(CLI::Range(0.5, 50.0));
  double solver_time_s = 30.0, thickness_mm = 2.0, spacing_mm = 0.4, clearance_mm = 0.4, min_wall_mm = 0.8, chassis_res_mm = 2.0;
  std::string layout_mode = "inclusion", constraints, solver = "z3";
  build->add_option("--solver", solver, "Depth solver: z3 (default) or cbc")->check(CLI::IsMember({"z3", "cbc"}));
  build->add_option("--constraints", constraints,
                    "Forced layout rules (JSON mechfab.constraints/1: include, layer, no-include for named parts)");
  build->add_option("--layout", layout_mode,
                    "inclusion (the paper's method) or layering (the prior-work baseline, for comparison)")
      ->check(CLI::IsMember({"inclusion", "layering"}));
  build->add_option("--solver-time-s", solver_time_s, "Time limit of the depth solver (s)")->check(CLI::Range(0.01, 3600.0));
  double time_limit_s = 0.0;
  build->add_option("--time-limit-s", time_limit_s,
                    "Bound on the whole build (s; default: none): when it runs out the build stops, says which stage "
                    "it interrupted, writes nothing and exits 5")
      ->check(CLI::Range(0.01, 1e6));
  build->add_option("--thickness-mm", thickness_mm, "Thickness of one depth level (mm)")->check(CLI::Range(0.2, 50.0));
  build->add_option("--spacing-mm", spacing_mm, "Gap between consecutive depth levels (mm)")->check(CLI::Range(0.0, 10.0));
  build->add_option("--clearance-mm", clearance_mm, "In-plane gap kept between moving parts (mm)")
      ->check(CLI::Range(0.05, 5.0));
  build->add_option("--min-wall-mm", min_wall_mm, "Thinnest printable wall (mm)")->check(CLI::Range(0.0, 10.0));
  build->add_option("--chassis-res-mm", chassis_res_mm, "Chassis optimisation grid: mm per element")
      ->check(CLI::Range(0.25, 50.0));
  std::string drive = "handle";
  build->add_option("--drive", drive,
                    "What turns the printed mechanism where Algodoo's motor does: handle (default: the motor's part "
                    "comes out through the top wall with a knob and crank pin), socket (a socket for an N20 gear "
                    "motor's 3 mm D-shaft, with its mount), none")
      ->check(CLI::IsMember({"handle", "socket", "none"}));
  std::string print_mode = "in-place";
  build->add_option("--print", print_mode,
                    "in-place (default: mechanism.3mf, printed assembled, with supports) or kit (besides: kit.3mf, "
                    "kit/, kit.json: pieces that print flat without support, pegged together by hand in the order "
                    "the report shows)")
      ->check(CLI::IsMember({"in-place", "kit"}));
  double kit_fit_mm = KitOptions{}.peg_fit_mm, kit_peg_mm = KitOptions{}.peg_mm, kit_gap_mm = 5.0;
  build->add_option("--kit-fit-mm", kit_fit_mm,
                    "Kit: the gap on each side of a peg in its socket, and at its end (mm, default 0.1: a push fit "
                    "for a 0.4 mm nozzle)")
      ->check(CLI::Range(0.0, 1.0));
  build->add_option("--kit-peg-mm", kit_peg_mm,
                    "Kit: a square peg's side where it finds room (mm, default 2.4; where not, thinner, down to 1.2 mm or this "
                    "side when less)")
      ->check(CLI::Range(1.0, 10.0));
  build->add_option("--kit-gap-mm", kit_gap_mm, "Kit: the gap between pieces on a plate and from its edges (mm, default 5)")
      ->check(CLI::Range(0.5, 50.0));
  std::string bed_mm = "200";
  build->add_option("--bed-mm", bed_mm, "Printer bed: X or XxY in mm (default 200)");

  std::string conv_in, conv_out;
  CLI::App* convert = app.add_subcommand("convert", "Convert between .phz/.phn and mechfab's JSON scene format");
  convert->add_option("IN", conv_in, "Input scene (.phz, .phn, .json)")->required();
  convert->add_option("OUT", conv_out, "Output scene (.phz, .phn, .json)")->required();

  int serve_port = 8321;
  double serve_time_limit_s = 180.0;
  CLI::App* serve_cmd = app.add_subcommand("serve", "A local web app on 127.0.0.1: drop a scene on the page, get the "
                                                    "report and the files to print");
  serve_cmd->add_option("--port", serve_port, "Port on 127.0.0.1 (default 8321; 0: any free one)")
      ->check(CLI::Range(0, 65535));
  serve_cmd->add_option("--time-limit-s", serve_time_limit_s, "Time limit of each build (s, default 180)")
      ->check(CLI::Range(1.0, 3600.0));

  // A word where the verb goes that is no verb is a usage error, even with --help after it
  // (CLI11 would print the main help for `mechfab serve --help` and exit 0).
  if (argc > 1 && argv[1][0] != '-') {
    const std::string verb = argv[1];
    const auto subs = app.get_subcommands([](CLI::App*) { return true; });
    if (std::none_of(subs.begin(), subs.end(), [&](const CLI::App* a) { return a->get_name() == verb; })) {
      std::string names;
      for (const CLI::App* a : subs) names += (names.empty() ? "" : ", ") + a->get_name();
      fmt::print(stderr, "mechfab: unknown verb '{}' (the verbs are {}; see mechfab --help)\n", verb, names);
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  if (inspect->parsed()) return run_inspect(inspect_args, inspect_json);
  if (serve_cmd->parsed()) {
    ServeOptions so;
    so.port = serve_port;
    so.build_time_limit_s = serve_time_limit_s;
    std::error_code ec;
    so.cli = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) so.cli = argv[0];
    so.listening = [](int port) {
      fmt::print("mechfab serve: open http://127.0.0.1:{}/ in your browser (Ctrl+C stops it)\n", port);
      std::fflush(stdout);
    };
    return serve(so);
  }
  if (build->parsed()) {
    BuildOptions extra;
    extra.gravity = !no_gravity;
    extra.max_time_s = max_time_s;
    extra.sample_mm = sample_mm;
    extra.axle_mm = axle_mm;
    extra.solver_time_s = solver_time_s;
    extra.time_limit_s = time_limit_s;
    extra.estimate_print = estimate;
    extra.layout_mode = layout_mode == "layering" ? LayoutMode::Layering : LayoutMode::Inclusion;
    if (!constraints.empty()) extra.constraints_file = constraints;
    extra.solver = solver == "cbc" ? DepthSolver::Cbc : DepthSolver::Z3;
    extra.thickness_mm = thickness_mm;
    extra.spacing_mm = spacing_mm;
    extra.clearance_mm = clearance_mm;
    extra.min_wall_mm = min_wall_mm;
    extra.chassis_res_mm = chassis_res_mm;
    extra.print = print_mode == "kit" ? PrintMode::Kit : PrintMode::InPlace;
    extra.kit.peg_fit_mm = kit_fit_mm;
    extra.kit.peg_mm = kit_peg_mm;
    extra.kit.min_peg_mm = std::min(extra.kit.min_peg_mm, kit_peg_mm);
    extra.kit_gap_mm = kit_gap_mm;
    extra.drive = drive == "socket" ? DriveKind::Socket : drive == "none" ? DriveKind::None : DriveKind::Handle;
    {
      // "200" or "250x210"
      const auto x = bed_mm.find_first_of("xX");
      try {
        extra.bed_x_mm = std::stod(bed_mm.substr(0, x));
        extra.bed_y_mm = x == std::string::npos ? extra.bed_x_mm : std::stod(bed_mm.substr(x + 1));
      } catch (const std::exception&) {
        extra.bed_x_mm = -1.0;
      }
      if (!(extra.bed_x_mm > 0.0 && extra.bed_y_mm > 0.0 && extra.bed_x_mm < 1e5 && extra.bed_y_mm < 1e5)) {
        fmt::print(stderr, "mechfab: --bed-mm: expected X or XxY in millimetres, got '{}'\n", bed_mm);
        return 2;
      }
    }
    return run_build_verb(build_args, out_dir, stop_after, extra, quiet);
  }
  if (convert->parsed()) return run_convert(conv_in, conv_out);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "mechfab: internal error: out of memory\n");
    return 4;
  } catch (const std::exception& e) {
    fmt::print(stderr, "mechfab: internal error: {}\n", e.what());
    return 4;
  } catch (...) {
    fmt::print(stderr, "mechfab: internal error\n");
    return 4;
  }
}
