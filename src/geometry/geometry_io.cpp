// geometry.json (mechfab.geometry/1) and chassis.json (mechfab.chassis/1): the solids of
// the geometry and chassis stages, and their readers. Millimetres. A region is a list of
// loops, each loop one flat array [x0, y0, x1, y1, ...]; a slab's `top` is left out when it
// equals its `bottom` (a prism). Meshes are not dumped: each is mesh_stack() of its slabs,
// which is how the stages make them, so the readers make them again.
#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "mechfab/stage_io.hpp"
#include "../io/node_names.hpp"

namespace mechfab {
namespace {

using ordered = nlohmann::ordered_json;
using io::node_of;

ordered region_json(const Region& r) {
  ordered out = ordered::array();
  for (const Loop& l : r) {
    ordered flat = ordered::array();
    for (const Vec2& v : l) {
      flat.push_back(v.x);
      flat.push_back(v.y);
    }
    out.push_back(std::move(flat));
  }
  return out;
}

Region region_of(const nlohmann::json& j) {
  Region r;
  for (const auto& flat : j) {
    if (flat.size() % 2 != 0) throw std::invalid_argument("a loop with an odd count of coordinates");
    Loop l;
    l.reserve(flat.size() / 2);
    for (std::size_t k = 0; k < flat.size(); k += 2) l.push_back({flat.at(k).get<double>(), flat.at(k + 1).get<double>()});
    r.push_back(std::move(l));
  }
  return r;
}

ordered vec_json(Vec2 v) { return ordered::array({v.x, v.y}); }
Vec2 vec_of(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>()}; }

ordered slabs_json(const std::vector<Slab>& slabs) {
  ordered out = ordered::array();
  for (const Slab& s : slabs) {
    ordered j{{"z_mm", ordered::array({s.z0_mm, s.z1_mm})}, {"bottom", region_json(s.bottom)}};
    if (s.top != s.bottom) j["top"] = region_json(s.top);
    out.push_back(std::move(j));
  }
  return out;
}

std::vector<Slab> slabs_of(const nlohmann::json& j) {
  std::vector<Slab> out;
  for (const auto& s : j) {
    Slab slab{s.at("z_mm").at(0), s.at("z_mm").at(1), region_of(s.at("bottom")), {}};
    slab.top = s.contains("top") ? region_of(s.at("top")) : slab.bottom;
    out.push_back(std::move(slab));
  }
  return out;
}

Mesh mesh_of(const std::vector<Slab>& slabs) {
  if (slabs.empty()) return {};
  auto m = mesh_stack(slabs);
  if (!m) throw std::invalid_argument("slabs that do not mesh: " + m.error().message);
  return std::move(*m);
}

ordered strings_json(const std::vector<std::string>& v) {
  ordered out = ordered::array();
  for (const std::string& s : v) out.push_back(s);
  return out;
}
std::vector<std::string> strings_of(const nlohmann::json& j) { return j.get<std::vector<std::string>>(); }

ordered optional_node(NodeId n, NodeId none) { return n == none ? ordered() : ordered(node_name(n)); }
NodeId optional_node_of(const nlohmann::json& j, NodeId none) { return j.is_null() ? none : node_of(j); }

std::string_view joint_kind_name(JointKind k) {
  switch (k) {
    case JointKind::IncludedHinge: return "included_hinge";
    case JointKind::LayeredHinge: return "layered_hinge";
    case JointKind::Fixed: return "fixed";
    case JointKind::Background: return "background";
    case JointKind::Drive: return "drive";
  }
  return "?";
}
JointKind joint_kind_of(const std::string& s) {
  for (const JointKind k : {JointKind::IncludedHinge, JointKind::LayeredHinge, JointKind::Fixed, JointKind::Background,
                            JointKind::Drive})
    if (joint_kind_name(k) == s) return k;
  throw std::invalid_argument("joint kind " + s);
}

std::string_view drive_kind_name(DriveKind k) {
  switch (k) {
    case DriveKind::None: return "none";
    case DriveKind::Handle: return "handle";
    case DriveKind::Socket: return "socket";
  }
  return "?";
}
DriveKind drive_kind_of(const std::string& s) {
  for (const DriveKind k : {DriveKind::None, DriveKind::Handle, DriveKind::Socket})
    if (drive_kind_name(k) == s) return k;
  throw std::invalid_argument("drive kind " + s);
}

ordered joints_json(const std::vector<BuiltJoint>& all) {
  ordered joints = ordered::array();
  for (const BuiltJoint& j : all)
    joints.push_back({{"kind", std::string(joint_kind_name(j.kind))},
                      {"owner", node_name(j.owner)},
                      {"other", node_name(j.other)},
                      {"world_mm", vec_json(j.world_mm)},
                      {"z_mm", ordered::array({j.z0_mm, j.z1_mm})},
                      {"bulged", j.bulged}});
  return joints;
}

std::vector<BuiltJoint> joints_of(const nlohmann::json& all) {
  std::vector<BuiltJoint> out;
  for (const auto& j : all)
    out.push_back({joint_kind_of(j.at("kind")), node_of(j.at("owner")), node_of(j.at("other")), vec_of(j.at("world_mm")),
                  j.at("z_mm").at(0), j.at("z_mm").at(1), j.at("bulged")});
  return out;
}

ordered drives_json(const std::vector<Drive>& all) {
  ordered drives = ordered::array();
  for (const Drive& d : all)
    drives.push_back({{"part", node_name(d.part)},
                      {"kind", std::string(drive_kind_name(d.kind))},
                      {"world_mm", vec_json(d.world_mm)},
                      {"built", d.built},
                      {"reason", d.reason},
                      {"shaft_z0_mm", d.shaft_z0_mm},
                      {"top_wall_z1_mm", d.top_wall_z1_mm},
                      {"bearing_z1_mm", d.bearing_z1_mm},
                      {"head_z_mm", ordered::array({d.head_z0_mm, d.head_z1_mm})},
                      {"head_radius_mm", d.head_radius_mm},
                      {"pin_mm", vec_json(d.pin_mm)},
                      {"pin_radius_mm", d.pin_radius_mm},
                      {"socket_depth_mm", d.socket_depth_mm}});
  return drives;
}

std::vector<Drive> drives_of(const nlohmann::json& all) {
  std::vector<Drive> out;
  for (const auto& j : all) {
    Drive d;
    d.part = node_of(j.at("part"));
    d.kind = drive_kind_of(j.at("kind"));
    d.world_mm = vec_of(j.at("world_mm"));
    d.built = j.at("built");
    d.reason = j.at("reason");
    d.shaft_z0_mm = j.at("shaft_z0_mm");
    d.top_wall_z1_mm = j.at("top_wall_z1_mm");
    d.bearing_z1_mm = j.at("bearing_z1_mm");
    d.head_z0_mm = j.at("head_z_mm").at(0);
    d.head_z1_mm = j.at("head_z_mm").at(1);
    d.head_radius_mm = j.at("head_radius_mm");
    d.pin_mm = vec_of(j.at("pin_mm"));
    d.pin_radius_mm = j.at("pin_radius_mm");
    d.socket_depth_mm = j.at("socket_depth_mm");
    out.push_back(std::move(d));
  }
  return out;
}

ordered round_json(const PlannedRound& r) {
  return {{"centre_mm", vec_json(r.centre_mm)}, {"z_mm", ordered::array({r.z0_mm, r.z1_mm})},
          {"r_mm", ordered::array({r.r0_mm, r.r1_mm})}};
}
PlannedRound round_of(const nlohmann::json& j) {
  return {vec_of(j.at("centre_mm")), j.at("z_mm").at(0), j.at("z_mm").at(1), j.at("r_mm").at(0), j.at("r_mm").at(1)};
}
ordered planned_region_json(const PlannedRegion& r) {
  return {{"z_mm", ordered::array({r.z0_mm, r.z1_mm})}, {"region", region_json(r.region)}};
}
PlannedRegion planned_region_of(const nlohmann::json& j) {
  return {j.at("z_mm").at(0), j.at("z_mm").at(1), region_of(j.at("region"))};
}
template <class T, class F>
ordered list_json(const std::vector<T>& v, F one) {
  ordered out = ordered::array();
  for (const T& x : v) out.push_back(one(x));
  return out;
}
template <class F>
auto list_of(const nlohmann::json& j, F one) {
  std::vector<decltype(one(j))> out;
  for (const auto& x : j) out.push_back(one(x));
  return out;
}
ordered node_pairs_json(const std::vector<std::pair<NodeId, NodeId>>& v) {
  return list_json(v, [](const auto& p) { return ordered::array({node_name(p.first), node_name(p.second)}); });
}
std::vector<std::pair<NodeId, NodeId>> node_pairs_of(const nlohmann::json& j) {
  return list_of(j, [](const nlohmann::json& p) { return std::pair{node_of(p.at(0)), node_of(p.at(1))}; });
}

// The plan (GeometryPlan): per part, what it is made of and what carves it.
ordered plan_json(const GeometryPlan& plan) {
  ordered parts = ordered::array();
  for (const PartPlan& p : plan.parts)
    parts.push_back({{"node", node_name(p.node)},
                     {"body", p.body},
                     {"levels", ordered::array({p.levels.l, p.levels.h})},
                     {"outline", region_json(p.outline)},
                     {"holes", list_json(p.holes, round_json)},
                     {"discs", list_json(p.discs, round_json)},
                     {"fuses", list_json(p.fuses, planned_region_json)},
                     {"pockets", list_json(p.pockets, planned_region_json)},
                     {"fin", list_json(p.fin, planned_region_json)},
                     {"cuts", list_json(p.cuts, [](const PlannedCut& c) {
                        return ordered{{"by", node_name(c.by)}, {"z_mm", ordered::array({c.z0_mm, c.z1_mm})}, {"exact", c.exact}};
                      })},
                     {"bulges", list_json(p.bulges, [](const PlannedBulge& b) {
                        return ordered{{"partner", node_name(b.partner)}, {"centre_mm", vec_json(b.centre_mm)},
                                       {"radius_mm", b.radius_mm}, {"added", region_json(b.added)}};
                      })},
                     {"problems", strings_json(p.problems)}});
  return {{"parts", std::move(parts)},
          {"joints", joints_json(plan.joints)},
          {"drives", drives_json(plan.drives)},
          {"warnings", strings_json(plan.warnings)},
          {"pins", list_json(plan.pins, [](const PlannedPin& p) {
             return ordered{{"a", node_name(p.a)}, {"b", node_name(p.b)}, {"at_a_mm", vec_json(p.at_a_mm)},
                            {"at_b_mm", vec_json(p.at_b_mm)}};
           })},
          {"includes", node_pairs_json(plan.includes)},
          {"gives_way", node_pairs_json(plan.gives_way)},
          {"contacts", node_pairs_json(plan.contacts)},
          {"layered_pins_mm", list_json(plan.layered_pins_mm, vec_json)}};
}

GeometryPlan plan_of(const nlohmann::json& j) {
  GeometryPlan plan;
  for (const auto& q : j.at("parts")) {
    PartPlan p;
    p.node = node_of(q.at("node"));
    p.body = q.at("body");
    p.levels = {q.at("levels").at(0), q.at("levels").at(1)};
    p.outline = region_of(q.at("outline"));
    p.holes = list_of(q.at("holes"), round_of);
    p.discs = list_of(q.at("discs"), round_of);
    p.fuses = list_of(q.at("fuses"), planned_region_of);
    p.pockets = list_of(q.at("pockets"), planned_region_of);
    p.fin = list_of(q.at("fin"), planned_region_of);
    p.cuts = list_of(q.at("cuts"), [](const nlohmann::json& c) {
      return PlannedCut{node_of(c.at("by")), c.at("z_mm").at(0), c.at("z_mm").at(1), c.at("exact")};
    });
    p.bulges = list_of(q.at("bulges"), [](const nlohmann::json& b) {
      return PlannedBulge{node_of(b.at("partner")), vec_of(b.at("centre_mm")), b.at("radius_mm"), region_of(b.at("added"))};
    });
    p.problems = strings_of(q.at("problems"));
    plan.parts.push_back(std::move(p));
  }
  plan.joints = joints_of(j.at("joints"));
  plan.drives = drives_of(j.at("drives"));
  plan.warnings = strings_of(j.at("warnings"));
  plan.pins = list_of(j.at("pins"), [](const nlohmann::json& p) {
    return PlannedPin{node_of(p.at("a")), node_of(p.at("b")), vec_of(p.at("at_a_mm")), vec_of(p.at("at_b_mm"))};
  });
  plan.includes = node_pairs_of(j.at("includes"));
  plan.gives_way = node_pairs_of(j.at("gives_way"));
  plan.contacts = node_pairs_of(j.at("contacts"));
  plan.layered_pins_mm = list_of(j.at("layered_pins_mm"), vec_of);
  return plan;
}

ordered part_json(const PartSolid& p) {
  ordered j;
  j["node"] = node_name(p.node);
  j["name"] = p.name;
  j["color"] = ordered::array({p.color[0], p.color[1], p.color[2], p.color[3]});
  j["rest_mm"] = ordered::array({p.rest_mm.x_m, p.rest_mm.y_m, p.rest_mm.angle_rad});
  j["levels"] = ordered::array({p.lo, p.hi});
  j["volume_mm3"] = p.volume_mm3;
  j["closed_manifold"] = p.closed_manifold;
  j["components"] = p.components;
  j["min_wall_mm"] = p.min_wall_mm;
  j["fin"] = p.has_fins ? ordered{{"z_mm", ordered::array({p.fin_z0_mm, p.fin_z1_mm})}, {"region", region_json(p.fin)}}
                        : ordered();
  j["absorbed_into"] = optional_node(p.absorbed_into, 0);
  ordered split = ordered::array();
  for (const SplitCause& c : p.split_by) {
    ordered cause{{"by", node_name(c.by)},
                  {"z_mm", ordered::array({c.z0_mm, c.z1_mm})},
                  {"frames", ordered::array({c.first_frame, c.last_frame})},
                  {"included", c.included}};
    if (c.carved != 0) cause["carved"] = node_name(c.carved);  // only for a piece cut off a rigid partner
    split.push_back(std::move(cause));
  }
  j["split_by"] = std::move(split);
  ordered thick = ordered::array();
  for (const Thickening& t : p.thickened)
    thick.push_back({{"z_mm", ordered::array({t.z0_mm, t.z1_mm})},
                     {"thinnest_mm", t.thinnest_mm},
                     {"grown_mm", t.grown_mm},
                     {"added_mm2", t.added_mm2}});
  j["thickened"] = std::move(thick);
  j["problems"] = strings_json(p.problems);
  j["slabs"] = slabs_json(p.slabs);
  return j;
}

PartSolid part_of(const nlohmann::json& j) {
  PartSolid p;
  p.node = node_of(j.at("node"));
  p.name = j.at("name");
  for (std::size_t k = 0; k < 4; ++k) p.color[k] = j.at("color").at(k);
  p.rest_mm = {j.at("rest_mm").at(0), j.at("rest_mm").at(1), j.at("rest_mm").at(2)};
  p.lo = j.at("levels").at(0);
  p.hi = j.at("levels").at(1);
  p.volume_mm3 = j.at("volume_mm3");
  p.closed_manifold = j.at("closed_manifold");
  p.components = j.at("components");
  p.min_wall_mm = j.at("min_wall_mm");
  if (const auto& fin = j.at("fin"); !fin.is_null()) {
    p.has_fins = true;
    p.fin_z0_mm = fin.at("z_mm").at(0);
    p.fin_z1_mm = fin.at("z_mm").at(1);
    p.fin = region_of(fin.at("region"));
  }
  p.absorbed_into = optional_node_of(j.at("absorbed_into"), 0);
  for (const auto& c : j.at("split_by"))
    p.split_by.push_back({node_of(c.at("by")), c.at("z_mm").at(0), c.at("z_mm").at(1), c.at("frames").at(0),
                          c.at("frames").at(1), c.at("included"), c.contains("carved") ? node_of(c.at("carved")) : 0});
  for (const auto& t : j.at("thickened"))
    p.thickened.push_back({t.at("z_mm").at(0), t.at("z_mm").at(1), t.at("thinnest_mm"), t.at("grown_mm"), t.at("added_mm2")});
  p.problems = strings_of(j.at("problems"));
  p.slabs = slabs_of(j.at("slabs"));
  p.mesh = mesh_of(p.slabs);
  return p;
}

}  // namespace

std::string geometry_to_json(const Geometry& g) {
  ordered doc;
  doc["schema"] = "mechfab.geometry/1";
  doc["note"] = "millimetres; loops are flat [x0, y0, x1, y1, ...]; a slab's top is its bottom when left out; "
                "meshes are mesh_stack() of the slabs";
  doc["sweeps_ms"] = g.sweeps_ms;
  doc["solids_ms"] = g.solids_ms;
  doc["meshes_ms"] = g.meshes_ms;
  doc["warnings"] = strings_json(g.warnings);
  doc["joints"] = joints_json(g.joints);
  doc["drives"] = drives_json(g.drives);
  ordered parts = ordered::array();
  for (const PartSolid& p : g.parts) parts.push_back(part_json(p));
  doc["parts"] = std::move(parts);
  doc["plan"] = plan_json(g.plan);
  return doc.dump() + "\n";
}

Result<Geometry> geometry_from_json(std::string_view text) {
  try {
    const nlohmann::json doc = nlohmann::json::parse(text);
    if (doc.at("schema") != "mechfab.geometry/1") return make_error(ErrorCode::BadInput, "geometry: not mechfab.geometry/1");
    Geometry g;
    g.sweeps_ms = doc.at("sweeps_ms");
    g.solids_ms = doc.at("solids_ms");
    g.meshes_ms = doc.at("meshes_ms");
    g.warnings = strings_of(doc.at("warnings"));
    g.joints = joints_of(doc.at("joints"));
    g.drives = drives_of(doc.at("drives"));
    for (const auto& j : doc.at("parts")) g.parts.push_back(part_of(j));
    g.plan = plan_of(doc.at("plan"));
    return g;
  } catch (const std::exception& e) {  // nlohmann's, a name that is not a node's, slabs that do not mesh
    return make_error(ErrorCode::BadInput, std::string("geometry: ") + e.what());
  }
}

std::string chassis_to_json(const Chassis& c) {
  ordered doc;
  doc["schema"] = "mechfab.chassis/1";
  doc["note"] = "millimetres; loops are flat [x0, y0, x1, y1, ...]; a slab's top is its bottom when left out; "
                "the mesh is mesh_stack() of the slabs; density is per grid element, row by row from origin_mm";
  doc["present"] = c.present;
  doc["absent_reason"] = c.absent_reason;
  doc["grid"] = {{"nx", c.nx}, {"ny", c.ny}, {"res_mm", c.res_mm}, {"origin_mm", vec_json(c.origin_mm)}};
  doc["density"] = c.density;
  doc["passive"] = c.passive;
  doc["area_fraction"] = c.area_fraction;
  doc["connected"] = c.connected;
  doc["optimizations"] = c.optimizations;
  doc["compliance"] = c.compliance;
  doc["load_frames"] = c.load_frames;
  doc["base_from_scene"] = c.base_from_scene;
  doc["optimize_ms"] = c.optimize_ms;
  doc["outline_mm"] = region_json(c.outline_mm);
  doc["base_mm"] = region_json(c.base_mm);
  doc["posts_mm"] = region_json(c.posts_mm);
  ordered axles = ordered::array();
  for (const ChassisAxle& a : c.axles) {
    ordered z = ordered::array();
    for (const auto& [z0, z1] : a.z_mm) z.push_back(ordered::array({z0, z1}));
    ordered by = ordered::array();
    for (const NodeId n : a.crossed_by) by.push_back(node_name(n));
    axles.push_back({{"part", node_name(a.part)},
                     {"world_mm", vec_json(a.world_mm)},
                     {"max_force_n", vec_json(a.max_force_n)},
                     {"z_mm", std::move(z)},
                     {"crossed_by", std::move(by)},
                     {"driven", a.driven}});
  }
  doc["axles"] = std::move(axles);
  ordered mounts = ordered::array();
  for (const MotorMount& m : c.mounts)
    mounts.push_back({{"part", node_name(m.part)},
                      {"world_mm", vec_json(m.world_mm)},
                      {"z_mm", ordered::array({m.z0_mm, m.shelf_z_mm, m.z1_mm})},
                      {"footprint_mm", region_json(m.footprint_mm)}});
  doc["mounts"] = std::move(mounts);
  doc["levels"] = ordered::array({c.lo, c.hi});
  doc["volume_mm3"] = c.volume_mm3;
  doc["closed_manifold"] = c.closed_manifold;
  doc["components"] = c.components;
  doc["problems"] = strings_json(c.problems);
  doc["warnings"] = strings_json(c.warnings);
  ordered cut = ordered::array();
  for (const NodeId n : c.cut_off_by) cut.push_back(node_name(n));
  doc["cut_off_by"] = std::move(cut);
  doc["slabs"] = slabs_json(c.slabs);
  return doc.dump() + "\n";
}

Result<Chassis> chassis_from_json(std::string_view text) {
  try {
    const nlohmann::json doc = nlohmann::json::parse(text);
    if (doc.at("schema") != "mechfab.chassis/1") return make_error(ErrorCode::BadInput, "chassis: not mechfab.chassis/1");
    Chassis c;
    c.present = doc.at("present");
    c.absent_reason = doc.at("absent_reason");
    const auto& grid = doc.at("grid");
    c.nx = grid.at("nx");
    c.ny = grid.at("ny");
    c.res_mm = grid.at("res_mm");
    c.origin_mm = vec_of(grid.at("origin_mm"));
    c.density = doc.at("density").get<std::vector<double>>();
    c.passive = doc.at("passive").get<std::vector<std::uint8_t>>();
    if (c.density.size() != static_cast<std::size_t>(c.nx) * static_cast<std::size_t>(c.ny) && !c.density.empty())
      throw std::invalid_argument("density: not nx * ny values");
    c.area_fraction = doc.at("area_fraction");
    c.connected = doc.at("connected");
    c.optimizations = doc.at("optimizations");
    c.compliance = doc.at("compliance");
    c.load_frames = doc.at("load_frames");
    c.base_from_scene = doc.at("base_from_scene");
    c.optimize_ms = doc.at("optimize_ms");
    c.outline_mm = region_of(doc.at("outline_mm"));
    c.base_mm = region_of(doc.at("base_mm"));
    c.posts_mm = region_of(doc.at("posts_mm"));
    for (const auto& a : doc.at("axles")) {
      ChassisAxle axle;
      axle.part = node_of(a.at("part"));
      axle.world_mm = vec_of(a.at("world_mm"));
      axle.max_force_n = vec_of(a.at("max_force_n"));
      for (const auto& z : a.at("z_mm")) axle.z_mm.emplace_back(z.at(0).get<double>(), z.at(1).get<double>());
      for (const auto& n : a.at("crossed_by")) axle.crossed_by.push_back(node_of(n));
      axle.driven = a.at("driven");
      c.axles.push_back(std::move(axle));
    }
    for (const auto& m : doc.at("mounts"))
      c.mounts.push_back({node_of(m.at("part")), vec_of(m.at("world_mm")), m.at("z_mm").at(0), m.at("z_mm").at(1),
                          m.at("z_mm").at(2), region_of(m.at("footprint_mm"))});
    c.lo = doc.at("levels").at(0);
    c.hi = doc.at("levels").at(1);
    c.volume_mm3 = doc.at("volume_mm3");
    c.closed_manifold = doc.at("closed_manifold");
    c.components = doc.at("components");
    c.problems = strings_of(doc.at("problems"));
    c.warnings = strings_of(doc.at("warnings"));
    if (doc.contains("cut_off_by"))  // (dumps written before it)
      for (const auto& n : doc.at("cut_off_by")) c.cut_off_by.push_back(node_of(n));
    c.slabs = slabs_of(doc.at("slabs"));
    c.mesh = mesh_of(c.slabs);
    return c;
  } catch (const std::exception& e) {
    return make_error(ErrorCode::BadInput, std::string("chassis: ") + e.what());
  }
}

}  // namespace mechfab
