#pragma once
/// The HTML report (`OUTDIR/report.html`): one self-contained file that opens from disk with
/// no network — the 2D scene, the mechanism graph, the depth chart, the chassis, an
/// interactive 3D view of the assembled mechanism moving through the frames (three.js,
/// embedded into the binary at build time), the stages with their statuses and timings, and
/// every warning and verification line. Plain data in, HTML text out
/// (`src/report/report_html.cpp`).
#include <span>
#include <string>
#include <vector>

#include "mechfab/geometry.hpp"
#include "mechfab/image_io.hpp"

namespace mechfab {

/// One part of the 3D view.
struct ReportPart {
  std::string name;                  ///< shown as is (any UTF-8; escaped by the report)
  Color color{1.0, 1.0, 1.0, 1.0};   ///< RGBA in [0, 1]; alpha < 1 draws it translucent
  Mesh mesh;                         ///< in the part's own frame, mm
  /// Per report frame (index-aligned with `ReportData::frame_times_s`): world = pose(part
  /// frame), translation in mm (the fields' `_m` names notwithstanding), angle in rad about
  /// z. Fewer poses than frames: the last one holds for the remaining frames; none: the
  /// identity.
  std::vector<Pose2> poses;
  bool fixed = false;                ///< the chassis: does not move, `poses` may be empty
};

/// One step of putting a kit together (`--print kit`): the pieces added in it, those they
/// rest on, those they are glued to, and a picture of the kit so far (PNG bytes) with these pieces in colour.
struct ReportKitStep {
  std::vector<std::string> pieces;
  std::vector<std::string> rests_on;
  std::string png;
  std::vector<std::string> glued_to;  ///< earlier pieces these are glued to (no room for a peg)
};

/// Everything the report shows. Every field may be empty: a missing picture is shown as
/// "not produced", a missing frame list as a still view.
struct ReportData {
  std::string title;                 ///< e.g. the scene's file name "three-leg.phn"
  /// The `summary.json` text (`mechfab.summary/1`): the stage table comes from
  /// `stages[{name,status,message}]` and `timings_ms{...}`, the overall `status`, the
  /// `not_fabricable` reason and every `warnings` list in it. Text that is not JSON is
  /// reported as unreadable.
  std::string summary_json;
  std::string scene_svg;             ///< the 2D scene
  std::string graph_svg;             ///< the mechanism graph (`graph.svg`)
  std::string depth_svg;             ///< the depth chart (`depth.svg`)
  std::string chassis_svg;           ///< the chassis outline
  std::string chassis_density_png;   ///< raw PNG bytes of the chassis' density field
  std::vector<double> frame_times_s; ///< one per report frame, non-decreasing
  std::vector<ReportPart> parts;
  /// `parts` are the scene's outlines as drawn, as flat slabs (no solid was built: the design
  /// was refused before the geometry, or it failed there): its motion as far as it got.
  bool outlines_only = false;
  std::vector<std::string> warnings;      ///< plain words (merged with summary.json's, without repeats)
  std::vector<std::string> verification;  ///< plain-words lines of the verification results
  std::vector<ReportKitStep> kit_steps;   ///< `--print kit`: the assembly, step by step
};

/// The report as one HTML5 document (UTF-8). Everything embedded is escaped: text as HTML
/// text, SVG and PNG as base64 `data:` images (so an SVG cannot reach into the page),
/// meshes and poses as base64 little-endian Float32/Uint16/Uint32 arrays inside a JSON
/// block whose `<`, `>` and `&` are `\u` escapes; invalid UTF-8 is shown as U+FFFD.
/// Size: about 16 bytes per vertex, 8 or 16 per triangle and 16 per pose, plus 640 kB of
/// three.js. Triangles with an index outside the mesh are left out.
[[nodiscard]] std::string report_html(const ReportData& data);

/// The assembled mechanism at its first pose, from the viewer's ¾ view, drawn in software
/// (orthographic, z-buffered, flat shaded; fixed parts see-through): the "what to print"
/// card's preview. `colours[k]` is part k's (its own colour where missing).
/// With `framing`, the view is framed on those parts instead (the steps of a kit, all at
/// the scale of the whole).
[[nodiscard]] Image render_preview(const std::vector<ReportPart>& parts, const std::vector<Color>& colours, int width,
                                   int height, std::span<const ReportPart> framing = {});

}  // namespace mechfab
