// Wires the stages together for `build`, and the scene loading shared by every verb.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "mechfab/chassis.hpp"
#include "mechfab/mesh_io.hpp"
#include "mechfab/pipeline.hpp"
#include "mechfab/report.hpp"
#include "mechfab/stage_io.hpp"
#include "mechfab/verify.hpp"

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

StageOptions stage_options(const SceneSummary& summary, const BuildOptions& options, const Deadline& deadline) {
  const double scale = summary.scale_mm_per_m;
  StageOptions out;
  out.simulate.gravity = options.gravity;
  out.simulate.max_time_s = options.max_time_s;
  out.simulate.scale_mm_per_m = scale;
  out.simulate.sample_m = options.sample_mm / scale;
  out.simulate.deadline = deadline;
  out.analyze.deadline = deadline;
  out.analyze.scale_mm_per_m = scale;
  out.analyze.axle_m = options.axle_mm / scale;
  out.geometry.sample_mm = options.sample_mm;
  // A path this close to an axle cuts it: the geometry dilates sweeps by the clearance plus
  // the sampling allowance (sweep_allowance_mm: 0.31 mm by default).
  out.analyze.path_margin_m = (options.clearance_mm + sweep_allowance_mm(out.geometry)) / scale;
  out.analyze.clearance_m = options.clearance_mm / scale;
  out.analyze.bulge_radius_m = (0.5 * options.axle_mm + options.clearance_mm + options.min_wall_mm) / scale;
  // Erasure sweeps need not be as dense as the frames: 0.5 mm slivers are within tolerance.
  out.analyze.sweep_sample_m = std::max(0.5, options.sample_mm) / scale;
  out.solve.time_limit_s = options.solver_time_s;
  out.solve.solver = options.solver;
  out.geometry.scale_mm_per_m = scale;
  out.geometry.thickness_mm = options.thickness_mm;
  out.geometry.spacing_mm = options.spacing_mm;
  out.geometry.clearance_mm = options.clearance_mm;
  out.geometry.axle_mm = options.axle_mm;
  out.geometry.min_wall_mm = options.min_wall_mm;
  out.geometry.drive = options.drive;
  out.geometry.deadline = deadline;
  out.chassis.geometry = out.geometry;
  out.chassis.res_mm = options.chassis_res_mm;
  out.chassis.deadline = deadline;
  out.verify.geometry = out.geometry;
  out.verify.bed_x_mm = options.bed_x_mm;
  out.verify.bed_y_mm = options.bed_y_mm;
  out.verify.deadline = deadline;
  out.simulate.progress = out.geometry.progress = out.chassis.progress = out.verify.progress = options.stage_fraction;
  out.chassis.geometry.progress = out.verify.geometry.progress = Progress{};  // (the stage's own reports)
  return out;
}

namespace {

// The scene at rest as SVG (the fabricated geoms in their colours), mm at print scale.
// `marked` geoms (the parts of an infeasible layout's conflict) are outlined in red.
std::string scene_svg(const Scene& scene, double scale, const std::vector<RestOverlap>& overlaps, bool stay,
                      const std::vector<NodeId>& marked) {
  Box2 box;
  std::string paths;
  for (const Geom& g : scene.geoms) {
    if (std::find(scene.excluded.begin(), scene.excluded.end(), g.id) != scene.excluded.end()) continue;
    const Pose2 pose{g.pos_m.x * scale, g.pos_m.y * scale, g.angle_rad};
    std::string d;
    for (const Loop& l : local_outline(g, 64)) {
      for (std::size_t i = 0; i < l.size(); ++i) {
        const Vec2 p = apply(pose, {l[i].x * scale, l[i].y * scale});
        box.min = {std::min(box.min.x, p.x), std::min(box.min.y, p.y)};
        box.max = {std::max(box.max.x, p.x), std::max(box.max.y, p.y)};
        d += fmt::format("{}{:.2f} {:.2f} ", i ? "L" : "M", p.x, -p.y);
      }
      d += "Z ";
    }
    const auto ch = [&](int k) { return static_cast<int>(std::lround(255.0 * std::clamp(g.color[static_cast<std::size_t>(k)], 0.0, 1.0))); };
    const bool mark = g.body != 0 && std::find(marked.begin(), marked.end(), g.id) != marked.end();
    paths += fmt::format("<path{}{} d=\"{}\" fill=\"#{:02x}{:02x}{:02x}\" fill-opacity=\"0.8\" stroke=\"{}\" "
                         "stroke-width=\"{}\"><title>{}{}</title></path>\n",
                         mark ? " class=\"conflict\"" : "",
                         g.body == 0 ? std::string() : fmt::format(" data-part=\"{}\"", node_name(g.id)), d, ch(0), ch(1), ch(2), mark ? "#e00000" : "#333",
                         mark ? 1.2 : 0.3, g.body == 0 ? "background" : node_name(g.id),
                         mark ? " (named in the refusal)" : "");
  }
  // Overlaps at rest: red where they stay (the refusal), an orange outline where settled.
  for (const RestOverlap& o : overlaps) {
    std::string d;
    for (const Loop& l : o.region_m) {
      for (std::size_t i = 0; i < l.size(); ++i) d += fmt::format("{}{:.2f} {:.2f} ", i ? "L" : "M", l[i].x * scale, -l[i].y * scale);
      d += "Z ";
    }
    paths += fmt::format("<path class=\"rest-overlap\" d=\"{}\" fill=\"{}\" stroke=\"{}\" stroke-width=\"0.6\">"
                         "<title>geoms {} and {} overlap at rest ({:.3g} mm²{})</title></path>\n",
                         d, stay ? "#e00000" : "none", stay ? "#900000" : "#ff8c00", o.a, o.b, o.area_mm2,
                         stay ? ", they stay after settling" : ", settled apart before the motion");
  }
  if (box.empty()) return "";
  // At its natural size: millimetres at print scale (as the chassis outline).
  return fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"{:.2f} {:.2f} {:.2f} {:.2f}\" width=\"{:.0f}mm\" "
                     "height=\"{:.0f}mm\">\n{}</svg>\n",
                     box.min.x - 2, -box.max.y - 2, box.width() + 4, box.height() + 4, box.width() + 4,
                     box.height() + 4, paths);
}

// One repair of an infeasible layout in design terms: its changes, all of them needed.
std::string set_words(const std::vector<DesignChange>& changes) {
  std::vector<std::string> w;
  for (const DesignChange& c : changes) w.push_back(describe(c));
  return fmt::format("{}", fmt::join(w, ", and "));
}

// The repairs of an infeasible layout, for the refusal: what to change, in design terms.
std::string repair_words(const LayoutRepairs& r) {
  if (r.repairs.size() == 1) return fmt::format("\nWhat to change: a layout exists once {}.", set_words(r.repairs[0]));
  if (!r.repairs.empty()) {
    std::string out = "\nWhat to change: a layout exists once any one of these holds:";
    for (const auto& set : r.repairs) out += fmt::format("\n  - {}", set_words(set));
    return out;
  }
  if (r.candidates.empty()) return "";
  if (r.stopped)
    return fmt::format("\nNo repair was found in the time for it: {} layouts were tried, each without one of the {} "
                       "contacts, overlaps and hinge crossings among these parts.",
                       r.tried, r.candidates.size());
  return fmt::format("\nNo change of {} of the {} contacts, overlaps and hinge crossings among these parts gives a "
                     "layout ({} layouts tried).",
                     r.candidates.size() == 1 ? "the" : "one or two", r.candidates.size(), r.tried);
}

// The printed parts a motor turns on the background: with a drive, their shafts come out
// through the top wall, and the layout keeps the way up to it free where it can.
std::vector<NodeId> driven_parts(const Scene& scene, const Observations& obs, DriveKind drive) {
  std::vector<NodeId> out;
  if (drive == DriveKind::None) return out;
  for (const Hinge& h : scene.hinges) {
    if (!h.motor || is_background(scene, h.geom0) == is_background(scene, h.geom1)) continue;
    const GeomId p = is_background(scene, h.geom0) ? h.geom1 : h.geom0;
    if (std::count(obs.parts.begin(), obs.parts.end(), p) && !std::count(out.begin(), out.end(), p)) out.push_back(p);
  }
  return out;
}

// The fix for walls thinner than --min-wall-mm, in the maker's terms: walls drawn thin grow
// with the model, so the size at which the thinnest becomes a wall, whether the model then
// fits the bed, and otherwise how much to widen the thin parts in Algodoo.
// `by_part` (name and thinnest wall of each part with a thin wall, when known): where the
// size does not fit the bed because of one part far thinner than the rest (Rubber_band_gun:
// a 0.02 mm sliver that is too small even to collide), what leaving it out would do.
std::string thin_wall_advice(double thinnest_mm, const BuildOptions& options, const SceneSummary& summary,
                             std::vector<std::pair<std::string, double>> by_part = {}) {
  auto size_for = [&](double mm) { return std::ceil(options.load.size_mm * options.min_wall_mm / mm); };
  auto fits_at = [&](double size) {
    return summary.size_mm.x * size / options.load.size_mm <= options.bed_x_mm &&
           summary.size_mm.y * size / options.load.size_mm <= options.bed_y_mm;
  };
  const double k = options.min_wall_mm / thinnest_mm;
  const double size = size_for(thinnest_mm);
  const double w = summary.size_mm.x * size / options.load.size_mm, h = summary.size_mm.y * size / options.load.size_mm;
  const bool fits = fits_at(size);
  std::string without;
  std::stable_sort(by_part.begin(), by_part.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  if (!fits && !by_part.empty() && (by_part.size() == 1 || by_part[1].second > by_part[0].second)) {
    const auto& [name, mm] = by_part.front();
    if (by_part.size() == 1)
      without = fmt::format(" Only {} is that thin: left out (--exclude {}), no wall is too thin.", name, name.substr(1));
    else {
      const double next = size_for(by_part[1].second);
      without = fmt::format(" Without {} (--exclude {}), the thinnest is {}'s {:.2f} mm, thick enough at --size-mm {:.0f}, "
                            "where the model {} the bed.",
                            name, name.substr(1), by_part[1].first, by_part[1].second, next,
                            fits_at(next) ? "fits" : "still does not fit");
    }
  }
  // Within a hundredth of the wall, two decimals would read as the wall itself.
  const std::string how_thin =
      thinnest_mm > options.min_wall_mm - 0.01 ? fmt::format("{:.3f}", thinnest_mm) : fmt::format("{:.2f}", thinnest_mm);
  return fmt::format(
      "\n  The thinnest of these is {} mm. Walls drawn thin grow with the model: at --size-mm {:.0f} (now {:.0f}) "
      "it becomes {:.1f} mm, and the model, {:.0f} x {:.0f} mm, {} the {:.0f} x {:.0f} mm bed{}. Walls left thin by "
      "carving beside another part's path grow less, since the clearance stays {:.1f} mm.",
      how_thin, size, options.load.size_mm, options.min_wall_mm, w, h, fits ? "fits" : "does not fit",
      options.bed_x_mm, options.bed_y_mm,
      fits ? "" : fmt::format(": widen the parts named above in Algodoo by {:.0f} % instead", 100.0 * (k - 1.0)),
      options.clearance_mm) + without;
}

// What to change when the assembly is larger than the bed: the bed it needs as it is, or a
// smaller --size-mm. Only a bound for the size: the assembly shrinks less than in proportion
// (the chassis' margins, axles and clearances keep their size in mm), so at the size that
// would fit in proportion it still does not, and the model must go below it.
std::string bed_advice(const Verification& v, const BuildOptions& options) {
  const double k = std::min(options.bed_x_mm / v.footprint_mm.x, options.bed_y_mm / v.footprint_mm.y);
  const double bound = std::floor(options.load.size_mm * k);
  const double bx = std::ceil(v.footprint_mm.x), by = std::ceil(v.footprint_mm.y);
  return fmt::format(
      "\n  To fit it: print it on a bed of at least {:.0f} x {:.0f} mm (--bed-mm {:.0f}x{:.0f}), or scale it down: it "
      "fits only below --size-mm {:.0f} (now {:.0f}), since its parts shrink with it but the chassis' margins, axles "
      "and clearances do not (and walls drawn thin get thinner).",
      bx, by, bx, by, bound, options.load.size_mm);
}

// "P1", "P1 and P2", "P1, P2 and P3".
std::string names_words(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t k = 0; k < names.size(); ++k)
    out += (k == 0 ? "" : k + 1 == names.size() ? " and " : ", ") + names[k];
  return out;
}

void name_part(std::vector<NodeId>& parts, NodeId n) {
  if (n != kChassisNode && std::find(parts.begin(), parts.end(), n) == parts.end()) parts.push_back(n);
}

// An advice paragraph ("\n  To fit it: ...") as one sentence of a list.
std::string advice_sentence(const std::string& advice) {
  const std::size_t at = advice.find_first_not_of("\n ");
  return at == std::string::npos ? std::string() : advice.substr(at);
}

// What to change when parts cannot be printed as built (the geometry's problems), one
// sentence per kind of problem, and the parts the refusal names (with the parts whose paths
// split them).
void geometry_refusal(const Geometry& g, const std::string& thin_advice, BuildReport& report) {
  std::vector<std::string> thin, gone, gone_ids;
  for (const PartSolid& p : g.parts)
    for (const std::string& why : p.problems) {
      name_part(report.refused_parts, p.node);
      if (why.starts_with("a wall thinner than")) {
        if (std::find(thin.begin(), thin.end(), p.name) == thin.end()) thin.push_back(p.name);
      } else if (why.starts_with("carving splits it")) {
        constexpr std::string_view kJointly = "; no one path alone does it, ";  // then the paths that carve it follow
        if (const auto by = why.find(kJointly); p.split_by.empty() && by != std::string::npos)
          report.what_to_change.push_back(fmt::format("{}: {}; in Algodoo, move {} so that fewer paths sweep across it, or widen it",
                                                      p.name, why.substr(by + kJointly.size()), p.name));
        for (const SplitCause& c : p.split_by) {
          name_part(report.refused_parts, c.by);
          report.what_to_change.push_back(fmt::format(
              "{}: the path of {} cuts it in two at z = {:.1f}–{:.1f} mm; in Algodoo, move {} or {} so that {} no "
              "longer sweeps across {}, or widen {} beyond that path",
              p.name, node_name(c.by), c.z0_mm, c.z1_mm, p.name, node_name(c.by), node_name(c.by), p.name, p.name));
        }
      } else if (why.starts_with("a piece of it at")) {
        if (p.split_by.empty() && why.find(" in Algodoo") != std::string::npos)
          report.what_to_change.push_back(fmt::format("{}: {}", p.name, why));  // it says its fix
        for (const SplitCause& c : p.split_by) {
          name_part(report.refused_parts, c.by);
          const std::string partner = c.carved != 0 ? node_name(c.carved) : p.name;
          report.what_to_change.push_back(fmt::format(
              "{}: the path of {} cuts a piece of it off its rigid body at z = {:.1f}–{:.1f} mm, beside {}; in Algodoo, "
              "move {} so that it no longer sweeps across {} there, or widen {} where the piece joins it",
              p.name, node_name(c.by), c.z0_mm, c.z1_mm, partner, node_name(c.by), partner, partner));
        }
      } else if (why.starts_with("nothing of it is left")) {
        if (const auto by = why.find(": the path"); by != std::string::npos) {  // it names the paths
          const std::string paths = why.substr(by + 2);
          report.what_to_change.push_back(fmt::format(
              "{}: {}: move it off {} in Algodoo, or leave it out of the print with --exclude {}", p.name, paths,
              paths.starts_with("the paths") ? "those paths" : "that path", p.name.substr(1)));
          continue;
        }
        gone.push_back(p.name);
        gone_ids.push_back(p.name.substr(1));
      } else if (why.find(" in Algodoo") != std::string::npos || why.find("--") != std::string::npos) {
        report.what_to_change.push_back(fmt::format("{}: {}", p.name, why));  // it says its fix
      }
    }
  if (!thin.empty() && !thin_advice.empty())
    report.what_to_change.push_back(fmt::format("{}: {}", names_words(thin), advice_sentence(thin_advice)));
  if (!gone.empty())
    report.what_to_change.push_back(fmt::format(
        "{}: the paths of the parts around {} sweep over all of {}: move {} off those paths in Algodoo, or leave {} "
        "out of the print with --exclude {}",
        names_words(gone), gone.size() == 1 ? "it" : "them", gone.size() == 1 ? "it" : "them",
        gone.size() == 1 ? "it" : "them", gone.size() == 1 ? "it" : "them", fmt::join(gone_ids, " --exclude ")));
}

// The same for a failed verification: the pairs that come too close, the hinges that do not
// hold, the bodies in pieces and the contacts lost.
void verification_refusal(const Verification& v, BuildReport& report) {
  int said = 0, more = 0;
  for (const PairClearance& p : v.pairs) {
    if (!p.collision && !p.deficit) continue;
    name_part(report.refused_parts, p.a);
    name_part(report.refused_parts, p.b);
    if (said == 4) {
      ++more;
      continue;
    }
    ++said;
    report.what_to_change.push_back(fmt::format(
        "{} and {} {} at z = {:.1f} mm (frame {}): give them more room there in Algodoo, at least {:.1f} mm apart "
        "where their paths meet",
        node_name(p.a), node_name(p.b), p.collision ? "collide" : fmt::format("come within {:.2f} mm", p.min_mm),
        p.z_mm, p.frame, p.required_mm));
  }
  if (more > 0) report.what_to_change.push_back(fmt::format("and {} more pair{} like these", more, more == 1 ? "" : "s"));
  std::vector<std::string> hinges;
  for (const HingeCheck& h : v.hinges) {
    if (h.ok()) continue;
    name_part(report.refused_parts, h.owner);
    name_part(report.refused_parts, h.other);
    hinges.push_back(fmt::format("{} on {}", node_name(h.other), node_name(h.owner)));
  }
  if (!hinges.empty())
    report.what_to_change.push_back(fmt::format(
        "the hinge{} of {} do{} not hold as printed (an axle cut away or loose, or a hole without room round it: "
        "see the problems in full): in Algodoo, keep the paths of other parts off {}, or move {} to where nothing "
        "passes",
        hinges.size() == 1 ? "" : "s", names_words(hinges), hinges.size() == 1 ? "es" : "",
        hinges.size() == 1 ? "that joint" : "those joints", hinges.size() == 1 ? "it" : "them"));
  for (const BodyCheck& b : v.bodies) {
    if (b.pieces <= 1) continue;
    std::vector<std::string> names;
    for (const NodeId n : b.parts) {
      name_part(report.refused_parts, n);
      names.push_back(node_name(n));
    }
    report.what_to_change.push_back(fmt::format("the rigid body of {} prints in {} pieces: make its geoms overlap "
                                                "more in Algodoo, so that they meet on a common level",
                                                names_words(names), b.pieces));
  }
  std::vector<std::string> lost;
  for (const ContactCheck& c : v.contacts) {
    if (c.ok) continue;
    name_part(report.refused_parts, c.a);
    name_part(report.refused_parts, c.b);
    lost.push_back(fmt::format("{} and {}", node_name(c.a), node_name(c.b)));
  }
  if (!lost.empty())
    report.what_to_change.push_back(fmt::format(
        "{} push each other in the simulation but do not meet as printed: where one must push the other, make "
        "them overlap more where they touch in Algodoo, so that the carving leaves material at a common level; "
        "where they need not touch, put them on different collision layers",
        names_words(lost)));
}

// The warning for overlaps at rest that the settling phase resolved, in mm of print.
std::string settled_warning(const std::vector<RestOverlap>& overlaps, const Trajectory& t, double scale) {
  std::string pairs, moves;
  for (std::size_t k = 0; k < overlaps.size() && k < 5; ++k)
    pairs += fmt::format("{}{} and {} ({:.3g} mm²)", k ? ", " : "", overlaps[k].a, overlaps[k].b, overlaps[k].area_mm2);
  if (overlaps.size() > 5) pairs += fmt::format(" and {} more pair{}", overlaps.size() - 5, overlaps.size() > 6 ? "s" : "");
  for (std::size_t k = 0; k < t.settled.size() && k < 5; ++k)
    moves += fmt::format("{}geom {} by {:.2f} mm", k ? ", " : "", t.settled[k].geom, t.settled[k].moved_m * scale);
  if (t.settled.size() > 5) moves += fmt::format(" and {} more geom{}", t.settled.size() - 5, t.settled.size() > 6 ? "s" : "");
  return fmt::format("geoms {} push each other but overlap at rest; the scene settled for {:.2f} s first, as Algodoo "
                     "does, and the motion starts from the settled poses: {}",
                     pairs, t.settle_s, moves.empty() ? "nothing moved by more than 1 µm" : "moved " + moves);
}

// Overlaps the settling made, not there as saved (196414_.phz: a box drawn into one fixed
// flap is pushed out of it into the next, 0.19 m below, and the box is 0.25 m tall): which
// overlaps the settling started from, so that the maker looks where the file has them.
std::string pushed_into(const std::vector<RestOverlap>& saved, const std::vector<RestOverlap>& left) {
  auto was = [&](GeomId a, GeomId b) {
    return std::any_of(saved.begin(), saved.end(), [&](const RestOverlap& o) {
      return (o.a == a && o.b == b) || (o.a == b && o.b == a);
    });
  };
  std::string out;
  std::set<GeomId> said;
  for (const RestOverlap& o : left) {
    if (was(o.a, o.b)) continue;
    for (const auto& [g, into] : {std::pair(o.a, o.b), std::pair(o.b, o.a)}) {
      std::vector<GeomId> from;
      for (const RestOverlap& s : saved)
        if (s.a == g || s.b == g) from.push_back(s.a == g ? s.b : s.a);
      if (from.empty() || !said.insert(g).second) continue;
      out += fmt::format(". As saved, geom {} overlapped geom{} {} instead: the settling pushed it out of {} and into geom {}",
                         g, from.size() == 1 ? "" : "s", fmt::join(from, " and "), from.size() == 1 ? "it" : "them", into);
    }
  }
  return out;
}

}  // namespace

Result<Trajectory> simulate_settled(const Scene& scene, const SimulateOptions& options, double scale_mm_per_m,
                                    SettledStart& start, Diagnostics& diagnostics) {
  auto overlaps = rest_overlaps(scene, scale_mm_per_m);
  if (!overlaps) return std::unexpected(overlaps.error());
  SimulateOptions sim = options;
  for (const RestOverlap& o : *overlaps) sim.settle_pairs.push_back({o.a, o.b});
  auto traj = simulate(scene, sim, diagnostics);
  if (!traj || (overlaps->empty() && !any_stretched(traj->joints))) return traj;
  // Settled: what is left of the overlaps in the first recorded frame (closing a stretched
  // joint may also have pushed parts into others).
  auto left = rest_overlaps(scene, scale_mm_per_m, traj->frames.front().poses);
  if (!left) return std::unexpected(left.error());
  if (!left->empty()) {
    Error e = rest_overlap_error(scene, *left, true);
    e.message += pushed_into(*overlaps, *left);
    start.overlaps = std::move(*left);
    start.stay = true;
    return std::unexpected(std::move(e));
  }
  start.overlaps = std::move(*overlaps);
  if (!start.overlaps.empty()) diagnostics.warn("simulate", settled_warning(start.overlaps, *traj, scale_mm_per_m));
  return traj;
}

namespace {

// What the report shows: the solids moving through (at most 600 of) the frames.
ReportData report_data(const BuildReport& report, const std::string& summary) {
  ReportData d;
  d.title = report.input.filename().string();
  d.summary_json = summary;
  const double scale = report.summary.scale_mm_per_m;
  // The parts a refusal names (an infeasible layout's conflict, the parts that cannot be
  // printed and what cuts them, the pairs and hinges that fail), marked in both pictures.
  const std::vector<NodeId>& conflict = report.refused_parts;
  d.scene_svg = scene_svg(report.scene, scale, report.rest_overlaps, report.rest_overlaps_stay, conflict);
  if (report.observations)
    d.graph_svg = graph_to_svg(*report.observations, report.scene, report.orientation ? &*report.orientation : nullptr,
                               conflict);
  if (report.orientation && report.layout) d.depth_svg = depth_to_svg(*report.orientation, *report.layout, report.scene);
  if (report.chassis && report.chassis->present) {
    d.chassis_svg = chassis_to_svg(*report.chassis);
    d.chassis_density_png = chassis_density_png(*report.chassis);
  }
  d.warnings = report.warnings;
  // (The refusal itself heads the report, from summary.json: said once, not again as a warning.)
  if (const auto& v = report.verification) {
    d.verification.push_back(v->ok() ? fmt::format("Verified over every recorded frame: no collision, every pair of "
                                                   "parts at least {:.2f} mm apart (half of it for parts that touch by "
                                                   "design), every contact kept, every hinge holds.",
                                                   v->clearance_mm)
                                     : "The verification failed:");
    for (const std::string& f : v->failures) d.verification.push_back(f);
    d.verification.push_back(fmt::format(
        "Smallest clearance between solids: {:.2f} mm ({} pair{} closer than required); {}; footprint {:.0f} x {:.0f} mm "
        "({} the bed).",
        v->min_clearance_mm, v->clearance_deficits, v->clearance_deficits == 1 ? "" : "s",
        v->min_depth_gap_mm ? fmt::format("smallest gap in depth between stacked solids: {:.2f} mm", *v->min_depth_gap_mm)
                            : std::string("no solids are stacked above one another"),
        v->footprint_mm.x, v->footprint_mm.y, v->fits_bed ? "fits" : "does not fit"));
    int multi = 0;
    for (const BodyCheck& b : v->bodies) multi += b.parts.size() > 1;
    d.verification.push_back(fmt::format(
        "Rigid bodies: {} of {} print as one connected solid ({} of them fused from several parts).",
        static_cast<int>(v->bodies.size()) - v->bodies_in_pieces, v->bodies.size(), multi));
    if (v->thinnest_feature_mm)
      d.verification.push_back(fmt::format(
          "Thinnest wall, tooth or spike: {:.2f} mm{} ({} part{} thinner than the {:.2f} mm a wall needs).",
          *v->thinnest_feature_mm, *v->thinnest_feature_mm >= 2.0 * report.min_wall_mm - 1e-9 ? " or more" : "",
          v->thin_features, v->thin_features == 1 ? "" : "s", report.min_wall_mm));
    if (report.geometry)
      for (const Drive& dr : report.geometry->drives) {
        if (!dr.built) continue;
        const bool socket = dr.kind == DriveKind::Socket;
        d.verification.push_back(fmt::format(
            "{} is turned by {} above the chassis' top wall (z {:.1f} to {:.1f} mm), on its own shaft {}through both "
            "walls; checked clear of every other solid over the motion.",
            node_name(dr.part),
            socket ? std::string("an N20 gear motor in the mount, its 3 mm D-shaft in the hub's socket")
                   : fmt::format("a Ø{:.0f} mm knob with a crank pin", 2.0 * dr.head_radius_mm),
            dr.head_z0_mm, dr.head_z1_mm, dr.shaft_z0_mm <= 1e-9 ? "from the bed " : ""));
      }
    if (v->max_hinge_drift_mm > 0.5 * v->clearance_mm)
      d.verification.push_back(fmt::format(
          "The simulation let a hinge stretch by up to {:.2f} mm under load; the verification holds hinged parts on "
          "their axle, as the print does.",
          v->max_hinge_drift_mm));
  }
  if (report.kit && report.kit->all_problems().empty() && report.geometry) {
    // The kit's steps: each piece back where it is assembled, those placed before a step
    // greyed, its own in colour, every picture framed on the whole kit.
    const KitPlan& plan = report.kit->plan;
    const std::map<std::string, Color>& colors = report.kit->colors;
    std::vector<ReportPart> pieces;
    for (const KitPiece& piece : plan.pieces) {
      pieces.push_back({piece.name, colors.contains(piece.solid) ? colors.at(piece.solid) : Color{0.6, 0.6, 0.6, 1.0},
                        posed(piece.mesh, inverse(piece.print_pose)), {piece.rest_mm}, false});
    }
    std::vector<std::size_t> placed;
    for (const auto& step : assembly_steps(plan)) {
      ReportKitStep s;
      std::vector<ReportPart> draw;
      std::vector<Color> colours;
      for (const std::size_t i : placed) {
        draw.push_back(pieces[i]);
        const Color& c = pieces[i].color;
        colours.push_back({0.35 * c[0] + 0.55, 0.35 * c[1] + 0.55, 0.35 * c[2] + 0.55, 1.0});
      }
      for (const std::size_t i : step) {
        draw.push_back(pieces[i]);
        colours.push_back(pieces[i].color);
        s.pieces.push_back(plan.pieces[i].name);
        for (const std::size_t r : plan.assembly.rests_on[i])
          if (std::find(s.rests_on.begin(), s.rests_on.end(), plan.pieces[r].name) == s.rests_on.end())
            s.rests_on.push_back(plan.pieces[r].name);
      }
      for (const KitJoint& j : plan.joints) {
        if (j.kind != PegKind::Glue) continue;
        for (const auto& [now, other] : {std::pair{j.lower, j.upper}, std::pair{j.upper, j.lower}})
          if (std::find(step.begin(), step.end(), now) != step.end() &&
              std::find(placed.begin(), placed.end(), other) != placed.end())
            s.glued_to.push_back(plan.pieces[other].name);
      }
      s.png = png_bytes(render_preview(draw, colours, 360, 240, pieces));
      d.kit_steps.push_back(std::move(s));
      placed.insert(placed.end(), step.begin(), step.end());
    }
  }
  if (!report.trajectory) return d;
  const Trajectory& t = *report.trajectory;
  const std::size_t n = t.frames.size(), stride = std::max<std::size_t>(1, (n + 599) / 600);
  std::map<GeomId, std::size_t> at;
  for (std::size_t k = 0; k < t.geoms.size(); ++k) at[t.geoms[k]] = k;
  for (std::size_t f = 0; f < n; f += stride) d.frame_times_s.push_back(t.frames[f].time_s);
  const auto moving = [&](const std::string& name, const Color& color, Mesh mesh, GeomId geom) {
    ReportPart rp{name, color, std::move(mesh), {}, false};
    for (std::size_t f = 0; f < n; f += stride) rp.poses.push_back(scaled(t.frames[f].poses[at.at(geom)], scale));
    d.parts.push_back(std::move(rp));
  };
  if (!report.geometry) {
    // Refused before the geometry: the outlines as drawn, one plate each (on its levels when
    // the layout has them), moving as simulated.
    d.outlines_only = true;
    const double pitch = report.thickness_mm + report.spacing_mm;
    std::vector<Region> background;
    for (const Geom& g : report.scene.geoms) {
      if (!at.contains(g.id)) continue;
      const Region outline = scaled_outline(g, scale);
      if (outline.empty()) continue;
      if (g.body == 0) {
        background.push_back(transformed(outline, scaled(t.frames.front().poses[at.at(g.id)], scale)));
        continue;
      }
      int lo = 0, hi = 0;
      if (report.layout)
        if (const auto iv = report.layout->intervals.find(g.id); iv != report.layout->intervals.end())
          lo = iv->second.l, hi = iv->second.h;
      auto mesh = mesh_stack({{lo * pitch, hi * pitch + report.thickness_mm, outline, outline}});
      if (mesh) moving(node_name(g.id), g.color, std::move(*mesh), g.id);
    }
    if (!background.empty())
      if (auto mesh = mesh_stack({{-report.thickness_mm, 0.0, union_of(background), union_of(background)}}))
        d.parts.push_back({"background", Color{0.55, 0.36, 0.17, 0.4}, std::move(*mesh), {}, true});
    return d;
  }
  for (const PartSolid& p : report.geometry->parts)
    if (!p.mesh.triangles.empty()) moving(p.name, p.color, p.mesh, p.node);
  if (report.chassis && report.chassis->present)
    d.parts.push_back({"chassis", Color{0.55, 0.36, 0.17, 0.6}, report.chassis->mesh, {}, true});
  return d;
}

// One build as the stages pass it on: the options, the report the stages fill in, the files
// they write (rolled back unless the build ends well), and the deadline.
class Build {
 public:
  Build(const BuildOptions& build_options, Diagnostics& said)
      : options(build_options),
        diagnostics(said),
        t_total(Clock::now()),
        deadline(Deadline::after(build_options.time_limit_s)),
        input{build_options.load.input.string(), 0, 0},
        out(build_options.out_dir),
        last(build_options.stop_after.value_or(Stage::Verify)) {
    report.input = build_options.load.input;
  }

  // Each stage's report as it ends, to the caller at once (the CLI prints it then).
  void stage_ended(StageReport r) {
    report.stages.push_back(std::move(r));
    if (options.stage_done) options.stage_done(report.stages.back());
  }

  // --time-limit-s: the stage that was running when it ran out, and nothing written (the
  // OutputSet is rolled back when run_build returns an error).
  Error out_of_time(std::string_view where, const std::string& detail) const {
    return Error{ErrorCode::TimeLimit,
                 fmt::format("the time limit (--time-limit-s {:g}) ran out during the {} stage, after {:.2f} s{}{}; "
                             "nothing was written",
                             options.time_limit_s, where, ms_since(t_total) / 1000.0, detail.empty() ? "" : ": ", detail),
                 input};
  }
  // Checked after each stage (the long loops inside the stages check it too).
  std::optional<Error> over(std::string_view where) const {
    if (!deadline.expired()) return std::nullopt;
    return out_of_time(where, "");
  }
  // A stage's own TimeLimit error is the build's when the deadline has passed.
  std::unexpected<Error> stage_error(std::string_view where, const Error& e) const {
    if (e.code == ErrorCode::TimeLimit && deadline.expired()) return std::unexpected(out_of_time(where, e.message));
    return std::unexpected(e);
  }
  // Whether the stage runs: the design is not refused yet, and the build goes that far.
  bool wanted(Stage s) {
    const bool yes = !report.not_fabricable && static_cast<int>(s) <= static_cast<int>(last);
    if (yes) options.stage_fraction.set(0.0);
    if (yes && options.progress) options.progress(s);
    return yes;
  }

  Result<void> read() {
    const auto t_read = Clock::now();
    auto loaded = load_scene(options.load, diagnostics);
    if (!loaded) return std::unexpected(loaded.error());
    report.format = loaded->format;
    report.scene = std::move(loaded->scene);
    report.summary = summarize_scene(report.scene, options.load.size_mm);
    stage_ended({Stage::Read, StageStatus::Done, "", ms_since(t_read)});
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
    if (auto e = over("read")) return std::unexpected(*e);
    scale = report.summary.scale_mm_per_m;
    stage = stage_options(report.summary, options, deadline);
    return {};
  }

  Result<void> simulate() {
      const auto t0 = Clock::now();
      if (auto e = over("simulate")) return std::unexpected(*e);
      report.sample_mm = options.sample_mm;
      SettledStart start;
      auto traj = simulate_settled(report.scene, stage.simulate, scale, start, diagnostics);
      report.rest_overlaps = std::move(start.overlaps);
      report.rest_overlaps_stay = start.stay;
      if (!traj && traj.error().code != ErrorCode::NotFabricable) return stage_error("simulate", traj.error());
      if (!traj) {
        report.not_fabricable = traj.error();
        if (report.rest_overlaps_stay)
          for (const RestOverlap& o : report.rest_overlaps) {
            name_part(report.refused_parts, o.a);
            name_part(report.refused_parts, o.b);
            report.what_to_change.push_back(fmt::format(
                "geoms {} and {} overlap by {:.3g} mm² at rest and stay so: move them apart in Algodoo, or put them on "
                "collision layers that do not meet",
                o.a, o.b, o.area_mm2));
          }
        stage_ended({Stage::Simulate, StageStatus::Failed, traj.error().message, ms_since(t0)});
      } else {
        report.trajectory = std::move(*traj);
        stage_ended({Stage::Simulate, StageStatus::Done, "", ms_since(t0)});
        if (auto r = out.add("trajectory.json", trajectory_to_json(*report.trajectory)); !r) return std::unexpected(r.error());
      }
      if (auto e = over("simulate")) return std::unexpected(*e);
    return {};
  }

  Result<void> analyze() {
      const auto t0 = Clock::now();
      auto obs = observe(report.scene, *report.trajectory, stage.analyze, diagnostics);
      if (!obs) return stage_error("analyze", obs.error());
      report.observations = std::move(*obs);
      stage_ended({Stage::Analyze, StageStatus::Done, "", ms_since(t0)});
      if (auto r = out.add("observations.json", observations_to_json(*report.observations, report.scene)); !r)
        return std::unexpected(r.error());
      if (auto r = out.add("graph.svg", graph_to_svg(*report.observations, report.scene)); !r)
        return std::unexpected(r.error());
      if (auto e = over("analyze")) return std::unexpected(*e);
    return {};
  }

  // The layout stage's dumps, written again when the geometry or the chassis lays out anew.
  Result<void> layout_dumps() {
    if (auto r = out.add("layout.json", layout_to_json(*report.orientation, *report.layout)); !r) return r;
    if (auto r = out.add("depth.svg", depth_to_svg(*report.orientation, *report.layout, report.scene)); !r) return r;
    return out.add("graph.svg", graph_to_svg(*report.observations, report.scene, &*report.orientation));
  }

  Result<void> layout() {
      const auto t0 = Clock::now();
      SolveOptions so = stage.solve;
      // Z3 and CBC take a time limit: the solver's own, or what is left of the build's.
      const bool build_bound = deadline.remaining_s() < so.time_limit_s;
      so.time_limit_s = std::min(so.time_limit_s, deadline.remaining_s());
      so.deadline = deadline;
      auto result = layout_mechanism(*report.observations, so, options.layout_mode, report.forced,
                                     driven_parts(report.scene, *report.observations, options.drive));
      report.layout_mode = options.layout_mode;
      if (!result && result.error().code == ErrorCode::TimeLimit && (build_bound || deadline.expired()))
        return std::unexpected(out_of_time("layout", result.error().message));
      if (!result && result.error().code == ErrorCode::TimeLimit) {
        Error e = result.error();
        e.message += fmt::format(" (--solver-time-s {:g}); raise --solver-time-s; nothing was written", options.solver_time_s);
        e.location = input;
        return std::unexpected(std::move(e));
      }
      if (!result) return stage_error("layout", result.error());
      if (result->layout.status == LayoutStatus::Feasible && !build_bound)
        diagnostics.warn("layout", fmt::format("the depth solver reached its time limit ({:g} s) before proving the best "
                                               "layout: this one is feasible, its objective {} against a lower bound of {} "
                                               "(raise --solver-time-s for the optimum)",
                                               so.time_limit_s, result->layout.objective, result->layout.bound));
      report.orientation = std::move(result->orientation);
      report.layout = std::move(result->layout);
      report.orient_ms = result->orient_ms;
      report.layout_retries = result->retries;
      const std::string unsettled = std::move(result->unsettled);
      report.hinges = hinge_support(*report.observations, *report.orientation);
      report.thickness_mm = options.thickness_mm;
      report.spacing_mm = options.spacing_mm;
      if (report.layout->status == LayoutStatus::Infeasible) {
        std::string why = "no layout exists: these rules cannot hold together:";
        for (const Rule& r : report.layout->conflict) why += fmt::format("\n  - {} ({})", describe(r), r.reason);
        if (!unsettled.empty()) why += fmt::format("\n  and {}", unsettled);
        // What the maker can change: the contacts, overlaps and hinge crossings behind the
        // conflict, undone one at a time (then two), each layout solved again.
        if (options.layout_mode == LayoutMode::Inclusion && !report.layout->conflict.empty()) {
          auto repairs = layout_repairs(*report.observations, *report.layout, so, options.layout_mode, report.forced);
          if (!repairs) return stage_error("layout", repairs.error());
          report.layout_repairs = std::move(*repairs);
          why += repair_words(*report.layout_repairs);
          for (const auto& set : report.layout_repairs->repairs) report.what_to_change.push_back(set_words(set));
        }
        for (const Rule& r : report.layout->conflict) {
          name_part(report.refused_parts, r.a);
          name_part(report.refused_parts, r.b);
        }
        // No repair found (or none searched): the change is the maker's to choose, among the
        // ways these parts meet.
        if (report.what_to_change.empty() && !report.refused_parts.empty()) {
          std::vector<std::string> names;
          for (const NodeId n : report.refused_parts) names.push_back(node_name(n));
          const LayoutRepairs* searched = report.layout_repairs ? &*report.layout_repairs : nullptr;
          report.what_to_change.push_back(fmt::format(
              "{}: the hinges, contacts and overlaps among them ask for levels that cannot all exist{}; in Algodoo, "
              "change how these parts meet: let fewer of them touch or overlap (put the ones that need not push each "
              "other on another collision layer), or hinge fewer of them to each other",
              names_words(names),
              searched ? fmt::format(", and no change of one or two of them that was tried ({} layout{}{}) gives a layout",
                                     searched->tried, searched->tried == 1 ? "" : "s",
                                     searched->stopped ? ", before the search ran out of time" : "")
                       : ""));
        }
        report.not_fabricable = Error{ErrorCode::NotFabricable, why, SourceLocation{options.load.input.string(), 0, 0}};
        stage_ended({Stage::Layout, StageStatus::Failed, "infeasible", ms_since(t0)});
      } else {
        stage_ended({Stage::Layout, StageStatus::Done, "", ms_since(t0)});
      }
      if (auto r = layout_dumps(); !r) return std::unexpected(r.error());
      if (auto e = over("layout")) return std::unexpected(*e);
    return {};
  }

  // The layout solved again with `more` rules forced beside the user's and those added so
  // far: nullopt when it has none, or breaks a forced rule.
  std::optional<LayoutResult> relayout(const std::vector<ForcedRule>& more) {
    std::vector<ForcedRule> forced = report.forced;
    forced.insert(forced.end(), avoided.begin(), avoided.end());
    forced.insert(forced.end(), more.begin(), more.end());
    SolveOptions so = stage.solve;
    so.time_limit_s = std::min(so.time_limit_s, deadline.remaining_s());
    so.deadline = deadline;
    auto again = layout_mechanism(*report.observations, so, options.layout_mode, forced,
                                  driven_parts(report.scene, *report.observations, options.drive));
    if (!again || again->layout.status == LayoutStatus::Infeasible || !again->orientation.broken_forced.empty())
      return std::nullopt;
    return std::move(*again);
  }

  Result<void> geometry() {
      const auto t0 = Clock::now();
      // The warnings of the geometry that is kept only (one built for a layout given up below says nothing).
      Diagnostics geo_said;
      auto geo = build_geometry(report.scene, *report.trajectory, *report.observations, *report.orientation,
                                *report.layout, stage.geometry, geo_said);
      if (!geo) {
        diagnostics.warnings.insert(diagnostics.warnings.end(), geo_said.warnings.begin(), geo_said.warnings.end());
        return stage_error("geometry", geo.error());
      }
      if (auto e = over("geometry")) return std::unexpected(*e);
      report.geometry = std::move(*geo);
      // A part split by the path of a part it includes (issue 14, item 3): another layout may
      // put the two apart (layered) instead, so the layout is solved again with that inclusion
      // forbidden, and the geometry built again; adopted when it has fewer problems. A few
      // rounds at most, and never past the deadline.
      for (int round = 0; round < 3 && options.layout_mode == LayoutMode::Inclusion && !deadline.expired(); ++round) {
        std::vector<ForcedRule> more;
        std::vector<std::string> said;
        for (const PartSolid& p : report.geometry->parts)
          for (const SplitCause& c : p.split_by) {
            const NodeId host = c.carved != 0 ? c.carved : p.node;  // the part that includes the cutter
            const bool user_wants = std::any_of(report.forced.begin(), report.forced.end(), [&](const ForcedRule& f) {
              return f.kind == ForcedRule::Kind::Include && f.a == host && f.b == c.by;
            });
            if (!c.included || user_wants) continue;
            more.push_back({ForcedRule::Kind::NoInclude, host, c.by,
                            fmt::format("the geometry (the path of {} splits {} when {} includes it)", node_name(c.by),
                                        p.name, node_name(host))});
            said.push_back(fmt::format("{} was split by the path of {}", p.name, node_name(c.by)));
          }
        if (more.empty()) break;
        auto again = relayout(more);
        if (!again) break;
        Diagnostics scratch;
        auto g = build_geometry(report.scene, *report.trajectory, *report.observations, again->orientation,
                                again->layout, stage.geometry, scratch);
        if (!g || problem_count(*g) >= problem_count(*report.geometry)) break;
        avoided.insert(avoided.end(), more.begin(), more.end());
        diagnostics.warn("geometry", fmt::format("{}; laid out again with {} (layered apart instead)",
                                                 fmt::join(said, ", "), more.size() == 1 ? "that inclusion forbidden"
                                                                                          : "those inclusions forbidden"));
        geo_said = std::move(scratch);
        report.orientation = std::move(again->orientation);
        report.layout = std::move(again->layout);
        report.layout_retries += again->retries;
        report.hinges = hinge_support(*report.observations, *report.orientation);
        report.geometry = std::move(*g);
        if (auto r = layout_dumps(); !r) return std::unexpected(r.error());  // the new layout's
      }
      diagnostics.warnings.insert(diagnostics.warnings.end(), geo_said.warnings.begin(), geo_said.warnings.end());
      if (auto e = over("geometry")) return std::unexpected(*e);
      report.clearance_mm = options.clearance_mm;
      report.min_wall_mm = options.min_wall_mm;
      std::string problems;
      for (const PartSolid& p : report.geometry->parts)
        for (const std::string& why : p.problems) problems += fmt::format("\n  - {}: {}", p.name, why);
      double thinnest = 0.0;
      for (const PartSolid& p : report.geometry->parts)
        if (p.min_wall_mm > 0.0) thinnest = thinnest > 0.0 ? std::min(thinnest, p.min_wall_mm) : p.min_wall_mm;
      std::vector<std::pair<std::string, double>> thin_parts;  // those refused for a thin wall
      for (const PartSolid& p : report.geometry->parts)
        if (p.min_wall_mm > 0.0 && std::any_of(p.problems.begin(), p.problems.end(),
                                               [](const std::string& w) { return w.starts_with("a wall thinner than"); }))
          thin_parts.push_back({p.name, p.min_wall_mm});
      const std::string thin_advice =
          thinnest > 0.0 ? thin_wall_advice(thinnest, options, report.summary, std::move(thin_parts)) : "";
      if (!problems.empty()) problems += thin_advice;
      if (!problems.empty()) {
        geometry_refusal(*report.geometry, thin_advice, report);
        // Never write a mesh that would print broken: the summary says which part and why.
        report.not_fabricable = Error{ErrorCode::NotFabricable, "these parts cannot be printed as built:" + problems,
                                      SourceLocation{options.load.input.string(), 0, 0}};
        stage_ended({Stage::Geometry, StageStatus::Failed, "parts cannot be printed", ms_since(t0)});
      } else {
        stage_ended({Stage::Geometry, StageStatus::Done, "", ms_since(t0)});
      }
    return {};
  }

  // A build adopted from the geometry on: the warnings as the geometry stage left them, then
  // the new build's own that were not said already.
  void adopt_warnings(Diagnostics& scratch) {
    diagnostics = after_geometry;
    for (Warning& w : scratch.warnings)
      if (std::none_of(diagnostics.warnings.begin(), diagnostics.warnings.end(),
                       [&](const Warning& x) { return x.message == w.message; }))
        diagnostics.warnings.push_back(std::move(w));
  }

  // Where a drive leaves the chassis in pieces or fails the verification (its shaft took the
  // place of an axle that joined the walls, say), the part keeps the chassis' axle: the
  // geometry and the chassis (and the verification, when `verified`) again without the
  // drives, adopted when that build has no problem. Says why in the refused drives' reasons.
  bool without_drives(const std::string& why, bool verified) {
    if (!report.geometry || std::none_of(report.geometry->drives.begin(), report.geometry->drives.end(),
                                         [](const Drive& d) { return d.built; }))
      return false;
    StageOptions again = stage;
    for (const Drive& d : report.geometry->drives)
      if (d.built) again.geometry.refused_drives[d.part] = why;
    again.chassis.geometry = again.geometry;
    again.verify.geometry = again.geometry;
    Diagnostics scratch;
    auto geo = build_geometry(report.scene, *report.trajectory, *report.observations, *report.orientation,
                              *report.layout, again.geometry, scratch);
    if (!geo || std::any_of(geo->parts.begin(), geo->parts.end(), [](const PartSolid& p) { return !p.problems.empty(); }))
      return false;
    auto ch = build_chassis(report.scene, *report.trajectory, *report.observations, *report.layout, *geo,
                            again.chassis, scratch);
    if (!ch || !ch->problems.empty()) return false;
    std::optional<Verification> v;
    if (verified) {
      auto checked = verify(report.scene, *report.trajectory, *report.observations, *geo, ch->present ? &*ch : nullptr,
                            again.verify);
      if (!checked || !checked->ok()) return false;
      v = std::move(*checked);
    }
    report.geometry = std::move(*geo);
    report.chassis = std::move(*ch);
    if (v) report.verification = std::move(*v);
    adopt_warnings(scratch);
    stage = std::move(again);
    return true;
  }

  // Where the paths of parts on the walls' levels cut the chassis into pieces (a planet
  // orbiting at the top wall's level cuts out the wall round a sun's shaft), the layout is
  // solved again with the chassis holding those parts strictly between its walls, and the
  // geometry and the chassis built again: adopted when neither has a problem. The walls then
  // lie above and below every path that cut them, at the cost of the levels that takes.
  Result<bool> walls_apart() {
    const Chassis& c = *report.chassis;
    if (c.cut_off_by.empty() || report.not_fabricable || options.layout_mode != LayoutMode::Inclusion ||
        deadline.expired())
      return false;
    std::vector<ForcedRule> more;
    std::vector<std::string> names;
    for (const NodeId n : c.cut_off_by) {
      const auto i = report.layout->intervals.find(n);
      if (n == kChassisNode || i == report.layout->intervals.end() || (i->second.l > c.lo && i->second.h < c.hi)) continue;
      more.push_back({ForcedRule::Kind::Include, kChassisNode, n,
                      fmt::format("the chassis (the path of {} cut its walls into pieces)", node_name(n))});
      names.push_back(node_name(n));
    }
    if (more.empty()) return false;
    auto again = relayout(more);
    if (!again) return false;
    Diagnostics scratch;
    auto geo = build_geometry(report.scene, *report.trajectory, *report.observations, again->orientation, again->layout,
                              stage.geometry, scratch);
    if (!geo || problem_count(*geo) > 0 || deadline.expired()) return false;
    auto ch = build_chassis(report.scene, *report.trajectory, *report.observations, again->layout, *geo, stage.chassis,
                            scratch);
    if (!ch || !ch->problems.empty()) return false;
    const int levels_before = report.chassis->hi - report.chassis->lo + 1, levels_after = ch->hi - ch->lo + 1;
    report.orientation = std::move(again->orientation);
    report.layout = std::move(again->layout);
    report.layout_retries += again->retries;
    report.hinges = hinge_support(*report.observations, *report.orientation);
    report.geometry = std::move(*geo);
    report.chassis = std::move(*ch);
    avoided.insert(avoided.end(), more.begin(), more.end());
    adopt_warnings(scratch);
    diagnostics.warn("chassis", fmt::format("the {} of {} cut the chassis walls into pieces: laid out again with the "
                                            "chassis holding {} between its walls ({})",
                                            names.size() == 1 ? "path" : "paths", fmt::join(names, ", "),
                                            names.size() == 1 ? "it" : "them",
                                            levels_after == levels_before
                                                ? fmt::format("still {} levels", levels_after)
                                                : fmt::format("{} levels instead of {}", levels_after, levels_before)));
    if (auto r = layout_dumps(); !r) return std::unexpected(r.error());  // the new layout's
    return true;
  }

  Result<void> chassis() {
    after_geometry = diagnostics;
      const auto t0 = Clock::now();
      auto ch = build_chassis(report.scene, *report.trajectory, *report.observations, *report.layout, *report.geometry,
                              stage.chassis, diagnostics);
      if (!ch) return stage_error("chassis", ch.error());
      if (auto e = over("chassis")) return std::unexpected(*e);
      report.chassis = std::move(*ch);
      if (!report.chassis->problems.empty()) {
        auto apart = walls_apart();
        if (!apart) return std::unexpected(apart.error());
        if (auto e = over("chassis")) return std::unexpected(*e);
      }
      if (!report.chassis->problems.empty() &&
          without_drives(fmt::format("with its shaft turning in the walls in place of the chassis' axle, {}; it turns on "
                                     "the chassis' axle instead",
                                     report.chassis->problems.front()),
                         false)) {
        if (auto e = over("chassis")) return std::unexpected(*e);
      }
      const Chassis& c = *report.chassis;
      if (!c.problems.empty()) {
        std::string why = "the chassis cannot be printed as built:";
        for (const std::string& p : c.problems) why += "\n  - " + p;
        std::vector<std::string> cutters;
        for (const NodeId n : c.cut_off_by) {
          name_part(report.refused_parts, n);
          cutters.push_back(node_name(n));
        }
        if (!cutters.empty())
          report.what_to_change.push_back(fmt::format(
              "the path{} of {} cut{} the chassis apart between its walls: in Algodoo, move the background geoms named "
              "above so that {} paths miss them, or join them to the rest of the background",
              cutters.size() == 1 ? "" : "s", names_words(cutters), cutters.size() == 1 ? "s" : "",
              cutters.size() == 1 ? "its" : "their"));
        report.not_fabricable = Error{ErrorCode::NotFabricable, why, SourceLocation{options.load.input.string(), 0, 0}};
        stage_ended({Stage::Chassis, StageStatus::Failed, "the chassis cannot be printed", ms_since(t0)});
      } else {
        stage_ended({Stage::Chassis, StageStatus::Done, c.present ? "" : c.absent_reason, ms_since(t0)});
      }
      if (c.present) {
        if (auto r = out.add("chassis.svg", chassis_to_svg(c)); !r) return std::unexpected(r.error());
        if (auto r = out.add("chassis-density.png", chassis_density_png(c)); !r) return std::unexpected(r.error());
      }
    return {};
  }

  // Every solid is known and printable (a failed verification below still writes them).
  bool solids_known() {
    solids_ok = report.geometry && !report.not_fabricable;
    return solids_ok;
  }

  Result<void> verify_motion() {
      const auto t0 = Clock::now();
      auto v = verify(report.scene, *report.trajectory, *report.observations, *report.geometry,
                      report.chassis ? &*report.chassis : nullptr, stage.verify);
      if (!v) return stage_error("verify", v.error());
      if (auto e = over("verify")) return std::unexpected(*e);
      report.verification = std::move(*v);
      if (!report.verification->ok() &&
          without_drives(fmt::format("with its {}, the verification fails ({}); it turns on the chassis' axle instead",
                                     stage.geometry.drive == DriveKind::Socket ? "motor socket" : "handle",
                                     report.verification->failures.empty() ? std::string("?")
                                                                           : report.verification->failures.front()),
                         true)) {
        if (auto e = over("verify")) return std::unexpected(*e);
      }
      if (!report.verification->ok()) {
        std::string why = "the verification over the motion failed:";
        for (const std::string& f : report.verification->failures) why += "\n  - " + f;
        double thinnest = 0.0;
        for (const PartFeature& f : report.verification->features)
          if (f.thinnest_mm < options.min_wall_mm - VerifyOptions{}.feature_tolerance_mm)
            thinnest = thinnest > 0.0 ? std::min(thinnest, f.thinnest_mm) : f.thinnest_mm;
        verification_refusal(*report.verification, report);
        std::vector<std::string> advice;
        if (thinnest > 0.0) advice.push_back(thin_wall_advice(thinnest, options, report.summary));
        if (!report.verification->fits_bed && report.verification->footprint_mm.x > 0.0 &&
            report.verification->footprint_mm.y > 0.0)
          advice.push_back(bed_advice(*report.verification, options));
        for (const std::string& a : advice) {
          why += a;
          report.what_to_change.push_back(advice_sentence(a));
        }
        report.not_fabricable = Error{ErrorCode::NotFabricable, why, SourceLocation{options.load.input.string(), 0, 0}};
        stage_ended({Stage::Verify, StageStatus::Failed, "verification failed", ms_since(t0)});
      } else {
        stage_ended({Stage::Verify, StageStatus::Done, "", ms_since(t0)});
      }
    return {};
  }

  // `--print kit`: the verified solids (the parts with a mesh, and the chassis) cut into
  // pieces that print flat, pegged, packed onto plates. A kit that cannot be made is a
  // refusal; its files are written only when it can.
  Result<void> kit_files() {
    const auto t0 = Clock::now();
    std::vector<std::vector<NodeId>> bodies;
    if (report.verification)
      for (const BodyCheck& b : report.verification->bodies) bodies.push_back(b.parts);
    const bool chassis = report.chassis && report.chassis->present;
    auto made = make_kit(*report.geometry, chassis ? &report.chassis->slabs : nullptr, bodies, options.kit,
                         {options.bed_x_mm, options.bed_y_mm}, options.kit_gap_mm);
    if (!made) return std::unexpected(made.error());
    Kit kit = std::move(*made);
    kit.plan_ms = ms_since(t0);
    const Color chassis_color{0.55, 0.36, 0.17, 1.0};
    const std::vector<std::string> problems = kit.all_problems();
    if (!problems.empty()) {
      std::string why = "the mechanism cannot be made as a kit that prints flat:";
      for (const std::string& p : problems) why += "\n  - " + p;
      report.what_to_change.push_back(
          "print it assembled instead (--print in-place), or change the parts named above as each line says");
      report.not_fabricable = Error{ErrorCode::NotFabricable, why, SourceLocation{options.load.input.string(), 0, 0}};
      report.kit = std::move(kit);
      return {};
    }
    for (const KitJoint& j : kit.plan.joints)
      if (j.kind == PegKind::Glue)
        diagnostics.warn("kit", fmt::format("{} and {} meet on {:.1f} mm², too narrow for a peg: glue them (the report's "
                                            "assembly steps say when)",
                                            kit.plan.pieces[j.lower].name, kit.plan.pieces[j.upper].name,
                                            j.glue_area_mm2));
    if (auto r = out.add("kit.json", kit_to_json(kit, options.kit)); !r) return std::unexpected(r.error());
    // Per plate, and all plates side by side along x (20 mm apart) in kit.3mf.
    std::vector<std::vector<MeshObject>> plates(static_cast<std::size_t>(kit.plates));
    std::vector<MeshObject> all;
    for (std::size_t i = 0; i < kit.plan.pieces.size(); ++i) {
      const KitPiece& piece = kit.plan.pieces[i];
      const KitPlacement& at = kit.placements[i];
      const Color color = kit.colors.contains(piece.solid) ? kit.colors[piece.solid] : chassis_color;
      const Pose3 onto = compose(plate_pose(piece, at), inverse(piece.print_pose));
      Mesh on_plate = welded_as_float32(posed(piece.mesh, onto));
      Pose3 along;
      along.translation = {at.plate * (options.bed_x_mm + 20.0), 0.0, 0.0};
      all.push_back({piece.name, color, welded_as_float32(posed(on_plate, along))});
      plates[static_cast<std::size_t>(at.plate)].push_back({piece.name, color, std::move(on_plate)});
      if (auto r = out.add("kit/" + piece.name + ".stl",
                           stl_binary(welded_as_float32(piece.mesh), "mechfab kit piece " + piece.name));
          !r)
        return std::unexpected(r.error());
    }
    for (std::size_t k = 0; k < plates.size(); ++k) {
      auto bytes = threemf_objects_bytes(plates[k]);
      if (!bytes) return std::unexpected(bytes.error());
      if (auto r = out.add(fmt::format("kit/plate-{}.3mf", k + 1), *bytes); !r) return std::unexpected(r.error());
    }
    auto bytes = threemf_objects_bytes(all);
    if (!bytes) return std::unexpected(bytes.error());
    if (auto r = out.add("kit.3mf", *bytes); !r) return std::unexpected(r.error());
    report.kit = std::move(kit);
    return {};
  }

  // The dumps, the meshes (once every solid is known and printable), the scene, the report
  // and the summary, then every file at once.
  Result<void> finish() {
    // The solids as the stages left them (the dumps read back by geometry_from_json and
    // chassis_from_json), printable or not: no mesh in them.
    if (report.geometry)
      if (auto r = out.add("geometry.json", geometry_to_json(*report.geometry)); !r) return std::unexpected(r.error());
    if (report.chassis)
      if (auto r = out.add("chassis.json", chassis_to_json(*report.chassis)); !r) return std::unexpected(r.error());
    // The meshes, once every solid is known and printable: never a partial mechanism.
    if (solids_ok) {
      std::vector<MeshObject> objects;
      for (const PartSolid& p : report.geometry->parts) {
        if (p.mesh.triangles.empty()) continue;  // absorbed by a rigid partner (warned)
        objects.push_back({p.name, p.color, welded_as_float32(posed(p.mesh, p.rest_mm))});
        if (auto r = out.add("parts/" + p.name + ".stl", stl_binary(p.mesh, "mechfab part " + p.name)); !r)
          return std::unexpected(r.error());
      }
      if (report.chassis && report.chassis->present) {
        objects.push_back({"chassis", Color{0.55, 0.36, 0.17, 1.0}, report.chassis->mesh});
        if (auto r = out.add("parts/chassis.stl", stl_binary(report.chassis->mesh, "mechfab chassis")); !r)
          return std::unexpected(r.error());
      }
      auto threemf = threemf_bytes(objects);
      if (!threemf) return std::unexpected(threemf.error());
      if (auto r = out.add("mechanism.3mf", *threemf); !r) return std::unexpected(r.error());
      if (options.estimate_print) {
        // The slicer gets what is left of the build's time, the export's share kept back.
        const double left = std::min(120.0, deadline.remaining_s() - 5.0);
        if (left < 5.0) {
          report.print_estimate_skipped = "not estimated: too little of --time-limit-s was left for PrusaSlicer";
        } else if (auto e = estimate_print(*threemf, left, /*supports=*/true)) {
          report.print_estimate = *e;
        } else {
          report.print_estimate_skipped = "not estimated: " + e.error().message;
        }
      }
      if (auto r = out.add("mechanism.stl", stl_binary(objects, "mechfab mechanism")); !r)
        return std::unexpected(r.error());
      if (options.print == PrintMode::Kit && !report.not_fabricable)
        if (auto r = kit_files(); !r) return std::unexpected(r.error());
    }
    if (auto e = over("export")) return std::unexpected(*e);
    report.warnings = warning_lines(diagnostics);

    const auto t_export = Clock::now();
    if (auto r = out.add("scene.json", scene_to_json(report.scene)); !r) return std::unexpected(r.error());
    // A report once there is motion to show, or overlaps at rest to draw (a refusal).
    const bool with_report = report.trajectory.has_value() || !report.rest_overlaps.empty();
    report.outputs = out.names();
    if (with_report) report.outputs.push_back("report.html");
    report.outputs.push_back("summary.json");
    report.export_ms = ms_since(t_export);
    report.total_ms = ms_since(t_total);
    const std::string summary = summary_to_json(report);
    if (with_report) {
      if (auto r = out.add("report.html", report_html(report_data(report, summary))); !r)
        return std::unexpected(r.error());
    }
    if (auto e = over("export")) return std::unexpected(*e);  // the report of a large mechanism takes a while
    if (auto r = out.add("summary.json", summary); !r) return std::unexpected(r.error());
    if (auto r = out.commit(); !r) return std::unexpected(r.error());
    return {};
  }

  const BuildOptions& options;
  Diagnostics& diagnostics;
  BuildReport report;
  const Clock::time_point t_total;
  const Deadline deadline;
  const SourceLocation input;
  OutputSet out;
  const Stage last;
  double scale = 0.0;
  StageOptions stage;
  std::vector<ForcedRule> avoided;  // the rules the retries added so far
  Diagnostics after_geometry;       // the warnings as the geometry stage left them (printed already)
  bool solids_ok = false;
};

// The stages in order: each one's run function, the condition it also needs (beyond
// `Build::wanted`, which the read stage does not ask), and the files it may write.
struct StageStep {
  Stage stage;
  Result<void> (Build::*run)();
  bool (Build::*ready)() = nullptr;
  bool gated = true;
  std::vector<std::string_view> files;
};

const std::vector<StageStep>& stage_table() {
  static const std::vector<StageStep> steps{
      {Stage::Read, &Build::read, nullptr, false, {}},
      {Stage::Simulate, &Build::simulate, nullptr, true, {"trajectory.json"}},
      {Stage::Analyze, &Build::analyze, nullptr, true, {"observations.json", "graph.svg"}},
      {Stage::Layout, &Build::layout, nullptr, true, {"layout.json", "depth.svg", "graph.svg"}},
      {Stage::Geometry, &Build::geometry, nullptr, true, {"layout.json", "depth.svg", "graph.svg"}},
      {Stage::Chassis, &Build::chassis, nullptr, true,
       {"chassis.svg", "chassis-density.png", "layout.json", "depth.svg", "graph.svg"}},
      {Stage::Verify, &Build::verify_motion, &Build::solids_known, true, {}},
  };
  return steps;
}

}  // namespace

Result<BuildReport> run_build(const BuildOptions& options, Diagnostics& diagnostics) {
  Build b(options, diagnostics);
  for (const StageStep& step : stage_table()) {
    if (step.ready && !(b.*step.ready)()) continue;
    if (step.gated && !b.wanted(step.stage)) continue;
    const std::vector<std::string> before = b.out.names();
    if (auto r = (b.*step.run)(); !r) return std::unexpected(r.error());
    for (const std::string& name : b.out.names())
      if (std::find(before.begin(), before.end(), name) == before.end() &&
          std::find(step.files.begin(), step.files.end(), name) == step.files.end())
        return make_error(ErrorCode::Internal, fmt::format("the {} stage wrote {}, which its entry in the stage table "
                                                           "does not name", to_string(step.stage), name));
  }
  if (auto r = b.finish(); !r) return std::unexpected(r.error());
  return std::move(b.report);
}

}  // namespace mechfab
