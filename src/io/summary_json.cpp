// summary.json and `inspect --json` (schema mechfab.summary/1): keys are a contract.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mechfab/pipeline.hpp"

namespace mechfab {
namespace {

using ordered = nlohmann::ordered_json;

ordered input_json(const std::filesystem::path& input, SceneFormat format) {
  return ordered{{"file", input.string()}, {"format", std::string(to_string(format))}};
}

ordered scene_json(const SceneSummary& s, const std::vector<std::string>& warnings) {
  ordered o;
  o["parts"] = s.parts;
  o["hinges"] = s.hinges;
  o["fixjoints"] = s.fixjoints;
  o["motors"] = s.motors;
  o["bodies"] = s.bodies;
  o["excluded"] = s.excluded;
  o["scale_mm_per_m"] = s.scale_mm_per_m;
  o["size_mm"] = ordered::array({s.size_mm.x, s.size_mm.y});
  o["warnings"] = warnings;
  // Extensions beyond the contract's keys.
  o["background_geoms"] = s.background_geoms;
  o["boxes"] = s.boxes;
  o["circles"] = s.circles;
  o["polygons"] = s.polygons;
  o["planes"] = s.planes;
  return o;
}

}  // namespace

std::string inspect_to_json(const std::filesystem::path& input, SceneFormat format, const SceneSummary& summary,
                            const std::vector<std::string>& warnings) {
  ordered doc;
  doc["input"] = input_json(input, format);
  doc["scene"] = scene_json(summary, warnings);
  return doc.dump(2) + "\n";
}

std::string summary_to_json(const BuildReport& report) {
  ordered doc;
  doc["schema"] = "mechfab.summary/1";
  doc["input"] = input_json(report.input, report.format);
  ordered scene = scene_json(report.summary, report.warnings);
  ordered unsupported = ordered::object();
  for (const auto& [kind, count] : report.scene.unsupported) unsupported[kind] = count;
  scene["unsupported"] = std::move(unsupported);
  doc["scene"] = std::move(scene);
  if (const auto& t = report.trajectory) {
    ordered sim;
    sim["frames"] = t->frames.size();
    sim["duration_s"] = t->duration_s;
    sim["period_found"] = t->period_found;
    sim["period_start_s"] = t->period_start_s;
    sim["stop_reason"] = t->stop_reason;
    sim["moved"] = t->moved;
    sim["sample_mm"] = report.sample_mm;
    sim["max_relative_step_mm"] = t->max_relative_step_m * report.summary.scale_mm_per_m;
    sim["settle_s"] = t->settle_s;
    ordered settled = ordered::array();
    for (const SettleMove& m : t->settled)
      settled.push_back(ordered{{"geom", m.geom}, {"moved_mm", m.moved_m * report.summary.scale_mm_per_m}});
    sim["settled"] = std::move(settled);
    // Joints stretched as saved (a scene saved in mid-motion), which the settling closed.
    ordered stretched = ordered::array();
    for (const TrajectoryJoint& j : t->joints)
      if (j.saved_gap_m > 0)
        stretched.push_back(ordered{{"kind", j.kind == TrajectoryJoint::Kind::Hinge ? "hinge" : "fixjoint"},
                                    {"geoms", ordered::array({j.geom0, j.geom1})},
                                    {"gap_mm", j.saved_gap_m * report.summary.scale_mm_per_m}});
    sim["stretched_joints"] = std::move(stretched);
    doc["simulation"] = std::move(sim);
  }
  // Colliding outlines that interpenetrated at rest: settled apart, or staying (exit 3).
  ordered overlaps = ordered::array();
  for (const RestOverlap& o : report.rest_overlaps)
    overlaps.push_back(ordered{{"geoms", ordered::array({o.a, o.b})}, {"area_mm2", o.area_mm2}, {"stays", report.rest_overlaps_stay}});
  doc["rest_overlaps"] = std::move(overlaps);
  if (const auto& o = report.observations) {
    ordered obs;
    obs["joints"] = o->joints.size();
    obs["overlaps"] = o->overlaps.size();
    obs["contacts"] = o->contacts.size();
    obs["erasures"] = o->erasures.size();
    obs["detachments"] = o->detachments.size();
    obs["free_assemblies"] = o->free_assemblies.size();
    obs["cumulative_erasures"] = o->cumulative_erasures.size();
    obs["axles"] = o->axles.size();
    obs["near_passes"] = o->near_passes.size();
    obs["invariant_violations"] = o->invariant_violations;
    doc["observations"] = std::move(obs);
  }
  if (const auto& l = report.layout) {
    const Orientation& o = *report.orientation;
    ordered lay;
    lay["status"] = std::string(to_string(l->status));
    lay["mode"] = report.layout_mode == LayoutMode::Inclusion ? "inclusion" : "layering";
    int inclusions = 0, layerings = 0;
    for (const Rule& r : o.rules) {
      inclusions += r.kind == RuleKind::Include;
      layerings += r.kind == RuleKind::LayerOverlap || r.kind == RuleKind::LayerHinge;
    }
    lay["inclusions"] = inclusions;
    lay["layerings"] = layerings;
    int levels = 0;
    for (const auto& [n, i] : l->intervals) levels = std::max(levels, i.h + 1);
    lay["levels"] = levels;
    // Stacked height of the levels in millimetres: t per level, s between levels.
    lay["total_thickness"] = levels > 0 ? levels * (report.thickness_mm + report.spacing_mm) - report.spacing_mm : 0.0;
    lay["hinges_total"] = report.hinges.total;
    lay["hinges_supported_both_sides"] = report.hinges.both_sides;
    ordered iv = ordered::object();
    for (const auto& [n, i] : l->intervals) iv[node_name(n)] = ordered::array({i.l, i.h});
    lay["intervals"] = std::move(iv);
    ordered conflict = ordered::array();
    for (const Rule& r : l->conflict) conflict.push_back(fmt::format("{} ({})", describe(r), r.reason));
    lay["conflict"] = std::move(conflict);
    if (const auto& r = report.layout_repairs) {
      // The design changes after which a layout exists (each entry: one set of changes).
      ordered repairs = ordered::array();
      for (const auto& set : r->repairs) {
        ordered changes = ordered::array();
        for (const DesignChange& c : set) changes.push_back(describe(c));
        repairs.push_back(std::move(changes));
      }
      lay["repairs"] = std::move(repairs);
      lay["repair_search"] = ordered{{"candidates", r->candidates.size()}, {"layouts_tried", r->tried}, {"stopped", r->stopped}};
    }
    lay["objective"] = l->objective;
    lay["bound"] = l->bound;
    lay["components"] = l->components;
    lay["orientation_restarts"] = o.restarts;
    lay["infeasible_retries"] = report.layout_retries;
    lay["forced_rules"] = report.forced.size();
    doc["layout"] = std::move(lay);
  }
  if (const auto& g = report.geometry) {
    ordered geo;
    ordered parts = ordered::object();
    for (const PartSolid& p : g->parts) {
      ordered q;
      q["volume_mm3"] = p.volume_mm3;
      q["overhang_area_mm2"] = overhang_area_mm2(p.mesh);  // held up by the slicer's supports in place
      q["closed_manifold"] = p.closed_manifold;
      q["components"] = p.components;
      q["levels"] = ordered::array({p.lo, p.hi});
      q["triangles"] = p.mesh.triangles.size();
      q["fins"] = p.has_fins;
      if (p.absorbed_into != 0) q["absorbed_into"] = node_name(p.absorbed_into);
      if (!p.thickened.empty()) {
        ordered list = ordered::array();
        for (const Thickening& t : p.thickened)
          list.push_back({{"z_mm", ordered::array({t.z0_mm, t.z1_mm})},
                          {"thinnest_mm", t.thinnest_mm},
                          {"grown_mm", t.grown_mm},
                          {"added_mm2", t.added_mm2}});
        q["thickened"] = std::move(list);
      }
      q["problems"] = p.problems;
      parts[p.name] = std::move(q);
    }
    geo["parts"] = std::move(parts);
    int axles = 0, layered = 0, bulges = 0;
    for (const BuiltJoint& j : g->joints) {
      axles += j.kind == JointKind::IncludedHinge || j.kind == JointKind::LayeredHinge;
      layered += j.kind == JointKind::LayeredHinge;
      bulges += j.bulged;
    }
    geo["axles"] = axles;
    geo["interlocking_axles"] = layered;
    geo["joints_with_bulge"] = bulges;
    geo["clearance_mm"] = report.clearance_mm;
    int fins = 0;
    for (const PartSolid& p : g->parts) fins += p.has_fins;
    geo["parts_with_fins"] = fins;
    ordered drives = ordered::array();  // one per motor on the background (--drive)
    for (const Drive& d : g->drives) {
      ordered x{{"part", node_name(d.part)},
                {"kind", d.kind == DriveKind::Socket ? "socket" : "handle"},
                {"built", d.built}};
      if (d.built) {
        x["axis_mm"] = ordered::array({d.world_mm.x, d.world_mm.y});
        x["shaft_z_mm"] = ordered::array({d.shaft_z0_mm, d.head_z0_mm});
        x["head_z_mm"] = ordered::array({d.head_z0_mm, d.head_z1_mm});
        x["head_radius_mm"] = d.head_radius_mm;
      } else {
        x["reason"] = d.reason;
      }
      drives.push_back(std::move(x));
    }
    geo["drives"] = std::move(drives);
    doc["geometry"] = std::move(geo);
  }
  if (const auto& c = report.chassis) {
    ordered ch;
    ch["present"] = c->present;
    if (!c->present) {
      ch["reason"] = c->absent_reason;
    } else {
      ch["area_fraction"] = c->area_fraction;
      ch["connected"] = c->connected && c->components == 1;
      ch["optimizations"] = c->optimizations;
      ch["grid"] = ordered::array({c->nx, c->ny});
      ch["res_mm"] = c->res_mm;
      ch["load_frames"] = c->load_frames;
      ch["compliance_nmm"] = c->compliance;
      ch["supports"] = c->base_from_scene ? "base" : "bottom_edge";
      ch["axles"] = c->axles.size();
      ordered mounts = ordered::array();  // --drive socket
      for (const MotorMount& m : c->mounts)
        mounts.push_back(ordered{{"part", node_name(m.part)},
                                 {"axis_mm", ordered::array({m.world_mm.x, m.world_mm.y})},
                                 {"z_mm", ordered::array({m.z0_mm, m.z1_mm})},
                                 {"shelf_z_mm", m.shelf_z_mm}});
      ch["motor_mounts"] = std::move(mounts);
      ch["levels"] = ordered::array({c->lo, c->hi});
      ch["volume_mm3"] = c->volume_mm3;
      ch["overhang_area_mm2"] = overhang_area_mm2(c->mesh);
      ch["closed_manifold"] = c->closed_manifold;
      ch["components"] = c->components;
      ch["optimize_ms"] = c->optimize_ms;
      ch["problems"] = c->problems;
    }
    doc["chassis"] = std::move(ch);
  }
  if (const auto& v = report.verification) {
    ordered ve;
    ve["ok"] = v->ok();
    ve["collisions"] = v->collisions;
    ve["lost_contacts"] = v->lost_contacts;
    ve["bad_hinges"] = v->bad_hinges;
    ve["min_clearance_mm"] = v->min_clearance_mm;
    ve["min_depth_gap_mm"] = v->min_depth_gap_mm ? ordered(*v->min_depth_gap_mm) : ordered(nullptr);  // null: nothing stacked
    ve["clearance_deficits"] = v->clearance_deficits;
    ve["clearance_tolerance_mm"] = v->clearance_tolerance_mm;
    ve["footprint_mm"] = ordered::array({v->footprint_mm.x, v->footprint_mm.y});
    ve["fits_bed"] = v->fits_bed;
    ordered pairs = ordered::array();
    for (const PairClearance& p : v->pairs)
      pairs.push_back(ordered{{"a", node_name(p.a)}, {"b", node_name(p.b)}, {"min_mm", p.min_mm}, {"frame", p.frame},
                              {"z_mm", p.z_mm}, {"level", p.level}, {"collision", p.collision},
                              {"frames_checked", p.frames_checked}, {"required_mm", p.required_mm},
                              {"deficit", p.deficit}});
    ve["pairs"] = std::move(pairs);
    ordered contacts = ordered::array();
    for (const ContactCheck& c : v->contacts)
      contacts.push_back(ordered{{"a", node_name(c.a)}, {"b", node_name(c.b)}, {"ok", c.ok},
                                 {"gap_mm", std::isfinite(c.gap_mm) ? c.gap_mm : -1.0}});
    ve["contacts"] = std::move(contacts);
    ordered hinges = ordered::array();
    for (const HingeCheck& h : v->hinges)
      hinges.push_back(ordered{{"owner", node_name(h.owner)}, {"part", node_name(h.other)}, {"axle", h.axle},
                               {"attached", h.attached}, {"hole_clear", h.hole_clear},
                               {"steep_faces", h.steep_faces}, {"held", h.held}});
    ve["hinges"] = std::move(hinges);
    ve["bodies_in_pieces"] = v->bodies_in_pieces;
    ve["unheld_axles"] = v->unheld_axles;
    ve["thinnest_feature_mm"] = v->thinnest_feature_mm ? ordered(*v->thinnest_feature_mm) : ordered(nullptr);
    ve["thin_features"] = v->thin_features;
    ordered features = ordered::object();  // measured up to twice --min-wall-mm
    for (const PartFeature& f : v->features) features[node_name(f.part)] = ordered{{"thinnest_mm", f.thinnest_mm}, {"z_mm", f.z_mm}};
    ve["features"] = std::move(features);
    ve["mesh_check_frames"] = v->mesh_check_frames;
    ve["mesh_check_disagreements"] = v->mesh_check_disagreements;
    ve["max_hinge_drift_mm"] = v->max_hinge_drift_mm;
    ordered bodies = ordered::array();  // the bodies of several parts, and any in pieces
    for (const BodyCheck& b : v->bodies) {
      if (b.parts.size() < 2 && b.pieces == 1) continue;
      std::vector<std::string> parts;
      for (const NodeId n : b.parts) parts.push_back(node_name(n));
      bodies.push_back(ordered{{"parts", parts}, {"pieces", b.pieces}, {"piece_names", b.piece_names}});
    }
    ve["bodies"] = std::move(bodies);
    ve["failures"] = v->failures;
    doc["verification"] = std::move(ve);
  }
  ordered stages = ordered::array();
  bool complete = true;
  for (const StageReport& s : report.stages) {
    ordered o{{"name", std::string(to_string(s.stage))}, {"status", std::string(to_string(s.status))}};
    if (!s.message.empty()) o["message"] = s.message;
    stages.push_back(std::move(o));
    complete = complete && s.status == StageStatus::Done;
  }
  doc["stages"] = std::move(stages);
  doc["status"] = report.not_fabricable ? "not_fabricable" : complete ? "done" : "incomplete";
  if (report.not_fabricable) doc["not_fabricable"] = report.not_fabricable->message;
  if (report.not_fabricable && (!report.refused_parts.empty() || !report.what_to_change.empty())) {
    ordered parts = ordered::array();
    for (const NodeId n : report.refused_parts) parts.push_back(node_name(n));
    doc["refusal"] = ordered{{"parts", std::move(parts)}, {"what_to_change", report.what_to_change}};
  }
  doc["outputs"] = report.outputs;
  if (const auto& e = report.print_estimate) {
    // PLA at 1.24 g/cm³ for the mass: PrusaSlicer's default filament gives none.
    doc["print_estimate"] = ordered{{"slicer", e->slicer},
                                    {"print_time_s", e->print_time_s},
                                    {"filament_mm", e->filament_mm},
                                    {"filament_cm3", e->filament_cm3},
                                    {"filament_g_pla", e->filament_cm3 * 1.24},
                                    {"support_filament_mm", e->support_filament_mm},
                                    {"support_cm3", e->support_cm3},
                                    {"profile", e->supports ? "the slicer's default print, filament and printer profiles, "
                                                              "with the supports it generates where it finds overhangs"
                                                            : "the slicer's default print, filament and printer profiles, "
                                                              "no supports"}};
  } else if (!report.print_estimate_skipped.empty()) {
    doc["print_estimate"] = ordered{{"skipped", report.print_estimate_skipped}};
  }
  if (const auto& kit = report.kit) {
    // `--print kit`: the pieces as printed, each one's support check, the steps to put them
    // together (kit.json has the poses and the pegs).
    ordered pieces = ordered::array();
    for (std::size_t i = 0; i < kit->plan.pieces.size(); ++i) {
      const KitPiece& p = kit->plan.pieces[i];
      pieces.push_back(ordered{{"name", p.name},
                               {"plate", kit->placements[i].plate + 1},
                               {"flipped", p.flipped},
                               {"overhang_area_mm2", p.support.overhang_area_mm2},
                               {"bridges", p.support.bridges},
                               {"longest_bridge_mm", p.support.longest_bridge_mm}});
    }
    ordered steps = ordered::array();
    for (const auto& step : assembly_steps(kit->plan)) {
      std::vector<std::string> names;
      for (const std::size_t i : step) names.push_back(kit->plan.pieces[i].name);
      steps.push_back(names);
    }
    const std::vector<std::string> problems = kit->all_problems();
    int pegs = 0, glued = 0;
    for (const KitJoint& j : kit->plan.joints) {
      pegs += static_cast<int>(j.pegs_mm.size());
      glued += j.kind == PegKind::Glue ? 1 : 0;
    }
    doc["kit"] = ordered{{"plates", kit->plates},
                         {"bed_mm", {kit->bed_mm.x, kit->bed_mm.y}},
                         {"pieces", std::move(pieces)},
                         {"pegs", pegs},
                         {"glued_joints", glued},
                         {"steps", std::move(steps)},
                         {"problems", problems}};
  }
  ordered timings;
  for (const StageReport& s : report.stages)
    timings[std::string(to_string(s.stage))] = s.time_ms;
  if (report.layout) {
    timings["orient"] = report.orient_ms;
    timings["solve"] = report.layout->solve_ms;
  }
  if (report.kit) timings["kit"] = report.kit->plan_ms;
  timings["export"] = report.export_ms;
  timings["total"] = report.total_ms;
  doc["timings_ms"] = std::move(timings);
  return doc.dump(2) + "\n";
}

}  // namespace mechfab
