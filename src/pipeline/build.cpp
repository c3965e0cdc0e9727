// Wires the stages together for `build`, and the scene loading shared by every verb.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "mechfab/mesh_io.hpp"
#include "mechfab/pipeline.hpp"
#include "mechfab/stage_io.hpp"

namespace mechfab {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Result<std::string> read_small_file(const std::filesystem::path& path, std::size_t max_bytes) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return make_error(ErrorCode::BadInput, "cannot read the file", SourceLocation{path.string(), 0, 0});
  if (size > max_bytes) return make_error(ErrorCode::BadInput, "the file is too large", SourceLocation{path.string(), 0, 0});
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in) return make_error(ErrorCode::BadInput, "cannot read the file", SourceLocation{path.string(), 0, 0});
  return s.str();
}

}  // namespace

std::string_view to_string(Stage stage) {
  switch (stage) {
    case Stage::Read: return "read";
    case Stage::Simulate: return "simulate";
    case Stage::Analyze: return "analyze";
    case Stage::Layout: return "layout";
    case Stage::Geometry: return "geometry";
    case Stage::Chassis: return "chassis";
    case Stage::Verify: return "verify";
  }
  return "?";
}

std::optional<Stage> stage_from_string(std::string_view name) {
  for (const Stage s : kAllStages)
    if (to_string(s) == name) return s;
  return std::nullopt;
}

std::string_view to_string(StageStatus status) {
  switch (status) {
    case StageStatus::Done: return "done";
    case StageStatus::NotImplemented: return "not_implemented";
    case StageStatus::Failed: return "failed";
  }
  return "?";
}

std::vector<std::string> warning_lines(const Diagnostics& diagnostics) {
  std::vector<std::string> out;
  for (const Warning& w : diagnostics.warnings) {
    const std::string where = to_string(w.location);
    out.push_back(where.empty() ? w.message : fmt::format("{}: {}", where, w.message));
  }
  return out;
}

Result<LoadedScene> load_scene(const LoadOptions& options, Diagnostics& diagnostics) {
  auto scene = read_scene(options.input, options.read, diagnostics);
  if (!scene) return std::unexpected(scene.error());
  LoadedScene loaded;
  loaded.format = *format_from_path(options.input);
  SceneSettings settings;
  std::optional<std::filesystem::path> file = options.settings_file;
  if (!file && options.use_sidecar) {
    const auto side = sidecar_path(options.input);
    std::error_code ec;
    if (std::filesystem::is_regular_file(side, ec)) file = side;
  }
  if (file) {
    auto text = read_small_file(*file, 1u << 20);
    if (!text) return std::unexpected(text.error());
    auto parsed = settings_from_json(*text, file->string());
    if (!parsed) return std::unexpected(parsed.error());
    settings = std::move(*parsed);
    loaded.settings_used = file;
  }
  settings.exclude_geoms.insert(settings.exclude_geoms.end(), options.settings.exclude_geoms.begin(),
                                options.settings.exclude_geoms.end());
  settings.exclude_colors.insert(settings.exclude_colors.end(), options.settings.exclude_colors.begin(),
                                 options.settings.exclude_colors.end());
  auto applied = apply_settings(std::move(*scene), settings);
  if (!applied) {
    Error e = applied.error();
    e.location = SourceLocation{file ? file->string() : options.input.string(), 0, 0};
    return std::unexpected(std::move(e));
  }
  loaded.scene = std::move(*applied);
  return loaded;
}

SceneSummary summarize_scene(const Scene& scene, double size_mm) {
  SceneSummary s;
  std::set<std::int64_t> bodies;
  Box2 box;
  for (const Geom& g : scene.geoms) {
    s.boxes += g.kind == ShapeKind::Box;
    s.circles += g.kind == ShapeKind::Circle;
    s.polygons += g.kind == ShapeKind::Polygon;
    if (is_excluded(scene, g.id)) {
      ++s.excluded;
      continue;
    }
    if (is_background(g)) {
      ++s.background_geoms;
    } else {
      ++s.parts;
      bodies.insert(g.body);
    }
    const Box2 b = world_bounds(g);
    box.min = {std::min(box.min.x, b.min.x), std::min(box.min.y, b.min.y)};
    box.max = {std::max(box.max.x, b.max.x), std::max(box.max.y, b.max.y)};
  }
  s.bodies = static_cast<int>(bodies.size());
  s.hinges = static_cast<int>(scene.hinges.size());
  s.fixjoints = static_cast<int>(scene.fixjoints.size());
  s.motors = static_cast<int>(std::count_if(scene.hinges.begin(), scene.hinges.end(), [](const Hinge& h) { return h.motor; }));
  s.planes = static_cast<int>(scene.planes.size());
  const double extent = std::max(box.width(), box.height());
  if (extent > 0) {
    s.scale_mm_per_m = size_mm / extent;
    s.size_mm = {box.width() * s.scale_mm_per_m, box.height() * s.scale_mm_per_m};
  }
  return s;
}

StageOptions stage_options(const SceneSummary& summary, const BuildOptions& options) {
  const double scale = summary.scale_mm_per_m;
  StageOptions out;
  out.simulate.gravity = options.gravity;
  out.simulate.max_time_s = options.max_time_s;
  out.simulate.scale_mm_per_m = scale;
  out.simulate.sample_m = options.sample_mm / scale;
  out.analyze.scale_mm_per_m = scale;
  out.analyze.axle_m = options.axle_mm / scale;
  // Erasure sweeps need not be as dense as the frames: 0.5 mm slivers are within tolerance.
  out.analyze.sweep_sample_m = std::max(0.5, options.sample_mm) / scale;
  return out;
}

Result<BuildReport> run_build(const BuildOptions& options, Diagnostics& diagnostics) {
  const auto t_total = Clock::now();
  BuildReport report;
  report.input = options.load.input;

  const auto t_read = Clock::now();
  auto loaded = load_scene(options.load, diagnostics);
  if (!loaded) return std::unexpected(loaded.error());
  report.format = loaded->format;
  report.scene = std::move(loaded->scene);
  report.summary = summarize_scene(report.scene, options.load.size_mm);
  report.stages.push_back({Stage::Read, StageStatus::Done, "", ms_since(t_read)});
  if (report.summary.parts == 0)
    report.not_fabricable = Error{ErrorCode::NotFabricable,
                                  "nothing to fabricate: the scene has no moving part (every geom is background, "
                                  "excluded, or absent)",
                                  SourceLocation{options.load.input.string(), 0, 0}};

  // Forced layout rules are read with the scene: a bad file is bad input, before any work.
  if (options.constraints_file) {
    auto text = read_small_file(*options.constraints_file, 1u << 20);
    if (!text) return std::unexpected(text.error());
    auto forced = constraints_from_json(*text, options.constraints_file->string(), report.scene);
    if (!forced) return std::unexpected(forced.error());
    report.forced = std::move(*forced);
  }
  const Stage last = options.stop_after.value_or(Stage::Verify);
  auto wanted = [&](Stage s) { return !report.not_fabricable && static_cast<int>(s) <= static_cast<int>(last); };
  OutputSet out(options.out_dir);
  const double scale = report.summary.scale_mm_per_m;
  const StageOptions stage = stage_options(report.summary, options);

  if (wanted(Stage::Simulate)) {
    const auto t0 = Clock::now();
    if (auto r = check_rest_pose(report.scene, scale); !r) return std::unexpected(r.error());
    report.sample_mm = options.sample_mm;
    auto traj = simulate(report.scene, stage.simulate, diagnostics);
    if (!traj && traj.error().code != ErrorCode::NotFabricable) return std::unexpected(traj.error());
    if (!traj) {
      report.not_fabricable = traj.error();
      report.stages.push_back({Stage::Simulate, StageStatus::Failed, traj.error().message, ms_since(t0)});
    } else {
      report.trajectory = std::move(*traj);
      report.stages.push_back({Stage::Simulate, StageStatus::Done, "", ms_since(t0)});
      if (auto r = out.add("trajectory.json", trajectory_to_json(*report.trajectory)); !r) return std::unexpected(r.error());
    }
  }
  if (wanted(Stage::Analyze)) {
    const auto t0 = Clock::now();
    auto obs = observe(report.scene, *report.trajectory, stage.analyze, diagnostics);
    if (!obs) return std::unexpected(obs.error());
    report.observations = std::move(*obs);
    report.stages.push_back({Stage::Analyze, StageStatus::Done, "", ms_since(t0)});
    if (auto r = out.add("observations.json", observations_to_json(*report.observations, report.scene)); !r)
      return std::unexpected(r.error());
    if (auto r = out.add("graph.svg", graph_to_svg(*report.observations, report.scene)); !r)
      return std::unexpected(r.error());
  }
  if (wanted(Stage::Layout)) {
    const auto t0 = Clock::now();
    SolveOptions so;
    so.time_limit_s = options.solver_time_s;
    so.solver = options.solver;
    auto result = layout_mechanism(*report.observations, so, options.layout_mode, report.forced);
    report.layout_mode = options.layout_mode;
    if (!result) return std::unexpected(result.error());
    report.orientation = std::move(result->orientation);
    report.layout = std::move(result->layout);
    report.orient_ms = result->orient_ms;
    report.layout_retries = result->retries;
    report.hinges = hinge_support(*report.observations, *report.orientation);
    report.thickness_mm = options.thickness_mm;
    report.spacing_mm = options.spacing_mm;
    if (report.layout->status == LayoutStatus::Infeasible) {
      std::string why = "no layout exists: these rules cannot hold together:";
      for (const Rule& r : report.layout->conflict) why += fmt::format("\n  - {} ({})", describe(r), r.reason);
      report.not_fabricable = Error{ErrorCode::NotFabricable, why, SourceLocation{options.load.input.string(), 0, 0}};
      report.stages.push_back({Stage::Layout, StageStatus::Failed, "infeasible", ms_since(t0)});
    } else {
      report.stages.push_back({Stage::Layout, StageStatus::Done, "", ms_since(t0)});
    }
    if (auto r = out.add("layout.json", layout_to_json(*report.orientation, *report.layout)); !r)
      return std::unexpected(r.error());
    if (auto r = out.add("depth.svg", depth_to_svg(*report.orientation, *report.layout, report.scene)); !r)
      return std::unexpected(r.error());
    if (auto r = out.add("graph.svg", graph_to_svg(*report.observations, report.scene, &*report.orientation)); !r)
      return std::unexpected(r.error());
  }
  if (wanted(Stage::Geometry)) {
    const auto t0 = Clock::now();
    GeometryOptions go;
    go.scale_mm_per_m = scale;
    go.thickness_mm = options.thickness_mm;
    go.spacing_mm = options.spacing_mm;
    go.clearance_mm = options.clearance_mm;
    go.axle_mm = options.axle_mm;
    go.min_wall_mm = options.min_wall_mm;
    auto geo = build_geometry(report.scene, *report.trajectory, *report.observations, *report.orientation,
                              *report.layout, go, diagnostics);
    if (!geo) return std::unexpected(geo.error());
    report.geometry = std::move(*geo);
    report.clearance_mm = options.clearance_mm;
    std::string problems;
    for (const PartSolid& p : report.geometry->parts)
      for (const std::string& why : p.problems) problems += fmt::format("\n  - {}: {}", p.name, why);
    if (!problems.empty()) {
      // Never write a mesh that would print broken: the summary says which part and why.
      report.not_fabricable = Error{ErrorCode::NotFabricable, "these parts cannot be printed as built:" + problems,
                                    SourceLocation{options.load.input.string(), 0, 0}};
      report.stages.push_back({Stage::Geometry, StageStatus::Failed, "parts cannot be printed", ms_since(t0)});
    } else {
      std::vector<MeshObject> objects;
      for (const PartSolid& p : report.geometry->parts) {
        if (p.mesh.triangles.empty()) continue;  // absorbed by a rigid partner (warned)
        objects.push_back({p.name, p.color, posed(p.mesh, p.rest_mm)});
        if (auto r = out.add("parts/" + p.name + ".stl", stl_binary(p.mesh, "mechfab part " + p.name)); !r)
          return std::unexpected(r.error());
      }
      auto threemf = threemf_bytes(objects);
      if (!threemf) return std::unexpected(threemf.error());
      if (auto r = out.add("mechanism.3mf", *threemf); !r) return std::unexpected(r.error());
      if (auto r = out.add("mechanism.stl", stl_binary(objects, "mechfab mechanism")); !r)
        return std::unexpected(r.error());
      report.stages.push_back({Stage::Geometry, StageStatus::Done, "", ms_since(t0)});
    }
  }
  // The later stages are not written yet: each is reported as such, never faked.
  for (const Stage s : kAllStages)
    if (static_cast<int>(s) > static_cast<int>(Stage::Geometry) && wanted(s))
      report.stages.push_back({s, StageStatus::NotImplemented, "this stage is not written yet", 0.0});
  report.warnings = warning_lines(diagnostics);

  const auto t_export = Clock::now();
  if (auto r = out.add("scene.json", scene_to_json(report.scene)); !r) return std::unexpected(r.error());
  report.outputs = out.names();
  report.outputs.push_back("summary.json");
  report.export_ms = ms_since(t_export);
  report.total_ms = ms_since(t_total);
  if (auto r = out.add("summary.json", summary_to_json(report)); !r) return std::unexpected(r.error());
  if (auto r = out.commit(); !r) return std::unexpected(r.error());
  return report;
}

}  // namespace mechfab
