// A kit on the printer: pieces packed onto plates, their poses there and back into the
// mechanism, the assembly steps, and kit.json.
#include <algorithm>
#include <cmath>
#include <numeric>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mechfab/kit.hpp"

namespace mechfab {

namespace {

struct Extent {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
};

Extent extent(const Mesh& m) {
  Extent e;
  for (const Vec3& v : m.vertices) e = {std::min(e.x0, v.x), std::min(e.y0, v.y), std::max(e.x1, v.x), std::max(e.y1, v.y)};
  return e;
}

Pose3 planar(double turn, Vec2 at) {
  Pose3 p;
  const double c = std::cos(turn), s = std::sin(turn);
  p.rotation = {c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0};
  p.translation = {at.x, at.y, 0.0};
  return p;
}

}  // namespace

Pose3 plate_pose(const KitPiece& piece, const KitPlacement& placement) {
  return compose(planar(placement.turned ? 0.5 * M_PI : 0.0, placement.at_mm), piece.print_pose);
}

Pose3 assembly_pose(const KitPiece& piece, const KitPlacement& placement) {
  const Pose3 rest = planar(piece.rest_mm.angle_rad, {piece.rest_mm.x_m, piece.rest_mm.y_m});
  return compose(rest, inverse(plate_pose(piece, placement)));
}

std::vector<std::string> Kit::all_problems() const {
  std::vector<std::string> out = plan.problems;
  out.insert(out.end(), problems.begin(), problems.end());
  return out;
}

Kit pack_kit(KitPlan plan, Vec2 bed_mm, double gap_mm) {
  Kit kit;
  kit.bed_mm = bed_mm;
  kit.gap_mm = gap_mm;
  const std::size_t n = plan.pieces.size();
  kit.placements.resize(n);
  // Each piece's footprint as printed (centred on the origin), laid longer side along x
  // when that fits the bed, else turned.
  struct Item {
    std::size_t piece;
    double w, h;
    bool turned;
  };
  std::vector<Item> items;
  const double room_x = bed_mm.x - 2.0 * gap_mm, room_y = bed_mm.y - 2.0 * gap_mm;
  for (std::size_t i = 0; i < n; ++i) {
    const Extent e = extent(plan.pieces[i].mesh);
    const double w = e.x1 - e.x0, h = e.y1 - e.y0;
    const bool fits = w <= room_x && h <= room_y, fits_turned = h <= room_x && w <= room_y;
    if (!fits && !fits_turned) {
      kit.problems.push_back(fmt::format("{} is {:.0f} × {:.0f} mm on the bed, more than the {:.0f} × {:.0f} mm bed "
                                         "less its {:.0f} mm margins: print on a larger bed (--bed-mm) or scale the "
                                         "model down (--size-mm)",
                                         plan.pieces[i].name, std::max(w, h), std::min(w, h), bed_mm.x, bed_mm.y, gap_mm));
      continue;
    }
    const bool turned = !fits || (fits_turned && h > w);
    items.push_back({i, turned ? h : w, turned ? w : h, turned});
  }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.h > b.h; });
  struct Shelf {
    int plate;
    double y, h, x;  // its bottom, height, and how far it is filled
  };
  std::vector<Shelf> shelves;
  std::vector<double> plate_top;  // per plate: the top of its last shelf
  for (const Item& it : items) {
    Shelf* into = nullptr;
    for (Shelf& s : shelves)
      if (it.h <= s.h + 1e-9 && s.x + it.w <= room_x + 1e-9) {
        into = &s;
        break;
      }
    if (!into) {
      int plate = -1;
      for (std::size_t p = 0; p < plate_top.size() && plate < 0; ++p)
        if (plate_top[p] + it.h <= room_y + 1e-9) plate = static_cast<int>(p);
      if (plate < 0) {
        plate = static_cast<int>(plate_top.size());
        plate_top.push_back(-gap_mm);
      }
      const double y = plate_top[static_cast<std::size_t>(plate)] + gap_mm;
      shelves.push_back({plate, y, it.h, 0.0});
      plate_top[static_cast<std::size_t>(plate)] = y + it.h;
      into = &shelves.back();
    }
    const KitPiece& piece = plan.pieces[it.piece];
    KitPlacement& place = kit.placements[it.piece];
    place.plate = into->plate;
    place.turned = it.turned;
    // The footprint's lower left corner at the shelf's next free spot (the margin added).
    const Extent e = extent(posed(piece.mesh, planar(it.turned ? 0.5 * M_PI : 0.0, {})));
    place.at_mm = {gap_mm + into->x - e.x0, gap_mm + into->y - e.y0};
    into->x += it.w + gap_mm;
  }
  kit.plates = static_cast<int>(plate_top.size());
  kit.plan = std::move(plan);
  return kit;
}

std::vector<std::vector<std::size_t>> assembly_steps(const KitPlan& plan) {
  std::vector<std::vector<std::size_t>> steps;
  for (const std::size_t i : plan.assembly.order) {
    bool joins = !steps.empty() && std::abs(plan.pieces[steps.back().front()].z0_mm - plan.pieces[i].z0_mm) < 1e-6;
    if (joins)
      for (const std::size_t j : steps.back())
        if (std::find(plan.assembly.rests_on[i].begin(), plan.assembly.rests_on[i].end(), j) !=
            plan.assembly.rests_on[i].end())
          joins = false;
    if (joins)
      steps.back().push_back(i);
    else
      steps.push_back({i});
  }
  return steps;
}

namespace {

using ordered = nlohmann::ordered_json;

ordered pose_json(const Pose3& p) {
  return ordered{{"rotation", p.rotation}, {"translation_mm", {p.translation.x, p.translation.y, p.translation.z}}};
}

std::string_view kind_name(PegKind k) {
  switch (k) {
    case PegKind::OnLower: return "on_lower";
    case PegKind::OnUpper: return "on_upper";
    case PegKind::Dowel: return "dowel";
    case PegKind::Glue: return "glue";
  }
  return "?";
}

}  // namespace

std::string kit_to_json(const Kit& kit, const KitOptions& o) {
  const KitPlan& plan = kit.plan;
  ordered doc;
  doc["schema"] = "mechfab.kit/1";
  doc["note"] =
      "millimetres; each piece's on_plate pose takes its part's frame (as assembled) onto its plate (the plate's corner "
      "at the origin); to_assembly takes it from the plate back into the mechanism as assembled; kit/<piece>.stl is the "
      "piece as printed, centred on x = y = 0, and stl_to_assembly takes it from there into the mechanism";
  doc["bed_mm"] = {kit.bed_mm.x, kit.bed_mm.y};
  doc["gap_mm"] = kit.gap_mm;
  doc["plates"] = kit.plates;
  doc["fits"] = ordered{{"peg_mm", o.peg_mm},
                        {"min_peg_mm", o.min_peg_mm},
                        {"peg_fit_mm", o.peg_fit_mm},
                        {"peg_depth_mm", o.peg_depth_mm},
                        {"min_peg_depth_mm", o.min_peg_depth_mm},
                        {"wall_mm", o.wall_mm},
                        {"max_overhang_deg", o.rules.max_overhang_deg},
                        {"max_bridge_mm", o.rules.max_bridge_mm}};
  ordered pieces = ordered::array();
  for (std::size_t i = 0; i < plan.pieces.size(); ++i) {
    const KitPiece& p = plan.pieces[i];
    const KitPlacement& at = kit.placements[i];
    pieces.push_back(ordered{{"name", p.name},
                             {"part", p.solid},
                             {"plate", at.plate + 1},
                             {"flipped", p.flipped},
                             {"turned", at.turned},
                             {"z_mm", {p.z0_mm, p.z1_mm}},
                             {"volume_mm3", mesh_volume(p.mesh)},
                             {"on_plate", pose_json(plate_pose(p, at))},
                             {"to_assembly", pose_json(assembly_pose(p, at))},
                             {"stl_to_assembly", pose_json(compose(assembly_pose(p, at), compose(plate_pose(p, at),
                                                                                                 inverse(p.print_pose))))},
                             {"support", ordered{{"overhang_area_mm2", p.support.overhang_area_mm2},
                                                 {"bridges", p.support.bridges},
                                                 {"longest_bridge_mm", p.support.longest_bridge_mm},
                                                 {"bed_area_mm2", p.support.bed_area_mm2}}},
                             {"file", "kit/" + p.name + ".stl"}});
  }
  doc["pieces"] = std::move(pieces);
  ordered joints = ordered::array();
  for (const KitJoint& j : plan.joints) {
    ordered pegs = ordered::array(), dowels = ordered::array();
    ordered world = ordered::array();
    const Pose2& rest = plan.pieces[j.lower].rest_mm;
    for (const Vec2 c : j.pegs_mm) {
      pegs.push_back({c.x, c.y});
      const Vec2 w = apply(rest, c);
      world.push_back({w.x, w.y});
    }
    for (const std::size_t d : j.dowels) dowels.push_back(plan.pieces[d].name);
    joints.push_back(ordered{{"lower", plan.pieces[j.lower].name},
                             {"upper", plan.pieces[j.upper].name},
                             {"z_mm", j.z_mm},
                             {"kind", kind_name(j.kind)},
                             {"side_mm", j.side_mm},
                             {"depth_mm", j.depth_mm},
                             {"pegs_mm", std::move(pegs)},
                             {"pegs_world_mm", std::move(world)},
                             {"dowels", std::move(dowels)},
                             {"glue_area_mm2", j.glue_area_mm2}});
  }
  doc["joints"] = std::move(joints);
  ordered steps = ordered::array();
  std::vector<std::size_t> placed;
  for (const auto& step : assembly_steps(plan)) {
    std::vector<std::string> names, on, glue;
    for (const std::size_t i : step) {
      names.push_back(plan.pieces[i].name);
      for (const std::size_t r : plan.assembly.rests_on[i]) on.push_back(plan.pieces[r].name);
      for (const KitJoint& j : plan.joints)
        if (j.kind == PegKind::Glue && (j.lower == i || j.upper == i)) {
          const std::size_t other = j.lower == i ? j.upper : j.lower;
          if (std::find(placed.begin(), placed.end(), other) != placed.end()) glue.push_back(plan.pieces[other].name);
        }
    }
    placed.insert(placed.end(), step.begin(), step.end());
    std::sort(on.begin(), on.end());
    on.erase(std::unique(on.begin(), on.end()), on.end());
    steps.push_back(ordered{{"pieces", names}, {"rests_on", on}, {"glue_to", glue}});
  }
  doc["steps"] = std::move(steps);
  doc["problems"] = kit.all_problems();
  return doc.dump(1) + "\n";
}

}  // namespace mechfab
