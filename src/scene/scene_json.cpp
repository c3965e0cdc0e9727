// Native JSON scene and settings sidecar (nlohmann-json, confined to src/io/).
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mechfab/layout.hpp"
#include "mechfab/scene_json.hpp"

namespace mechfab {
namespace {

using nlohmann::json;
using ordered = nlohmann::ordered_json;

// JSON has no infinities or NaN: they travel as the strings "inf", "-inf", "nan".
ordered number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}
ordered vec(Vec2 v) { return ordered::array({number(v.x), number(v.y)}); }

std::string_view kind_name(ShapeKind k) {
  switch (k) {
    case ShapeKind::Box: return "box";
    case ShapeKind::Circle: return "circle";
    case ShapeKind::Polygon: return "polygon";
  }
  return "?";
}

// Reads a JSON document into our types, remembering the path for messages.
class Reader {
 public:
  explicit Reader(std::string_view file) : file_(file) {}

  std::unexpected<Error> bad(const std::string& path, std::string_view expected) const {
    return std::unexpected(Error{ErrorCode::BadInput, fmt::format("{}: expected {}", path, expected),
                                 SourceLocation{std::string(file_), 0, 0}});
  }

  Result<double> real(const json& j, const std::string& path) const {
    if (j.is_number()) return j.get<double>();
    if (j.is_string()) {
      const auto& s = j.get_ref<const std::string&>();
      if (s == "inf") return std::numeric_limits<double>::infinity();
      if (s == "-inf") return -std::numeric_limits<double>::infinity();
      if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    }
    return bad(path, "a number");
  }
  Result<std::int64_t> integer(const json& j, const std::string& path) const {
    if (j.is_number_integer()) return j.get<std::int64_t>();
    if (j.is_number_float()) {
      const double d = j.get<double>();
      if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9e15) return static_cast<std::int64_t>(d);
    }
    return bad(path, "an integer");
  }
  Result<bool> boolean(const json& j, const std::string& path) const {
    if (j.is_boolean()) return j.get<bool>();
    return bad(path, "true or false");
  }
  Result<Vec2> vec2(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 2) return bad(path, "[x, y]");
    auto x = real(j[0], path + "[0]");
    auto y = real(j[1], path + "[1]");
    if (!x) return std::unexpected(x.error());
    if (!y) return std::unexpected(y.error());
    return Vec2{*x, *y};
  }
  const json* member(const json& obj, const char* key) const {
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  // Required member.
  Result<const json*> need(const json& obj, const char* key, const std::string& path) const {
    if (const json* m = member(obj, key)) return m;
    return std::unexpected(Error{ErrorCode::BadInput, fmt::format("{}: missing \"{}\"", path, key),
                                 SourceLocation{std::string(file_), 0, 0}});
  }

 private:
  std::string_view file_;
};

#define MECHFAB_TRY(var, expr)                           \
  auto var##_r = (expr);                                 \
  if (!var##_r) return std::unexpected(var##_r.error()); \
  auto var = std::move(*var##_r)

Result<json> parse_document(std::string_view text, std::string_view file) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // Turn the byte offset into line:col for the message.
    const std::size_t byte = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    int line = 1, col = 1;
    for (std::size_t i = 0; i < byte; ++i) {
      if (text[i] == '\n') { ++line; col = 1; }
      else ++col;
    }
    std::string what = e.what();
    if (const auto p = what.rfind(": "); p != std::string::npos) what = what.substr(p + 2);
    return make_error(ErrorCode::BadInput, fmt::format("invalid JSON: {}", what),
                      SourceLocation{std::string(file), line, col});
  } catch (const json::exception& e) {
    // Not a syntax error but still the input's fault, e.g. a number too large for a double
    // (found by fuzz_scene_json): nlohmann reports those as out_of_range.
    std::string what = e.what();
    if (const auto p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
    return make_error(ErrorCode::BadInput, fmt::format("invalid JSON: {}", what), SourceLocation{std::string(file), 0, 0});
  }
}

Result<Geom> read_geom(const Reader& r, const json& j, const std::string& path) {
  if (!j.is_object()) return r.bad(path, "an object");
  Geom g;
  MECHFAB_TRY(id, r.need(j, "id", path));
  MECHFAB_TRY(idv, r.integer(*id, path + ".id"));
  g.id = idv;
  MECHFAB_TRY(kind, r.need(j, "kind", path));
  const std::string k = kind->is_string() ? kind->get<std::string>() : "";
  if (k == "box") g.kind = ShapeKind::Box;
  else if (k == "circle") g.kind = ShapeKind::Circle;
  else if (k == "polygon") g.kind = ShapeKind::Polygon;
  else return r.bad(path + ".kind", "\"box\", \"circle\" or \"polygon\"");
  MECHFAB_TRY(pos, r.need(j, "pos_m", path));
  MECHFAB_TRY(posv, r.vec2(*pos, path + ".pos_m"));
  g.pos_m = posv;
  if (const json* m = r.member(j, "angle_rad")) { MECHFAB_TRY(v, r.real(*m, path + ".angle_rad")); g.angle_rad = v; }
  if (const json* m = r.member(j, "body")) { MECHFAB_TRY(v, r.integer(*m, path + ".body")); g.body = v; }
  if (const json* m = r.member(j, "glued")) { MECHFAB_TRY(v, r.boolean(*m, path + ".glued")); g.glued = v; }
  if (const json* m = r.member(j, "collide_set")) {
    MECHFAB_TRY(v, r.integer(*m, path + ".collide_set"));
    if (v < 0 || v > 0xFFFFFFFFll) return r.bad(path + ".collide_set", "a bit mask between 0 and 2^32-1");
    g.collide_set = static_cast<std::uint32_t>(v);
  }
  if (const json* m = r.member(j, "hetero_collide")) { MECHFAB_TRY(v, r.boolean(*m, path + ".hetero_collide")); g.hetero_collide = v; }
  if (const json* m = r.member(j, "density_kg_m2")) { MECHFAB_TRY(v, r.real(*m, path + ".density_kg_m2")); g.density_kg_m2 = v; }
  if (const json* m = r.member(j, "friction")) { MECHFAB_TRY(v, r.real(*m, path + ".friction")); g.friction = v; }
  if (const json* m = r.member(j, "restitution")) { MECHFAB_TRY(v, r.real(*m, path + ".restitution")); g.restitution = v; }
  if (const json* m = r.member(j, "color")) {
    if (!m->is_array() || m->size() < 3 || m->size() > 4) return r.bad(path + ".color", "[r, g, b, a]");
    for (std::size_t c = 0; c < m->size(); ++c) {
      MECHFAB_TRY(v, r.real((*m)[c], fmt::format("{}.color[{}]", path, c)));
      g.color[c] = v;
    }
  }
  switch (g.kind) {
    case ShapeKind::Box: {
      MECHFAB_TRY(s, r.need(j, "size_m", path));
      MECHFAB_TRY(v, r.vec2(*s, path + ".size_m"));
      g.size_m = v;
      break;
    }
    case ShapeKind::Circle: {
      MECHFAB_TRY(s, r.need(j, "radius_m", path));
      MECHFAB_TRY(v, r.real(*s, path + ".radius_m"));
      g.radius_m = v;
      break;
    }
    case ShapeKind::Polygon: {
      MECHFAB_TRY(loops, r.need(j, "loops_m", path));
      if (!loops->is_array()) return r.bad(path + ".loops_m", "a list of loops");
      for (std::size_t l = 0; l < loops->size(); ++l) {
        const json& loop = (*loops)[l];
        const std::string lp = fmt::format("{}.loops_m[{}]", path, l);
        if (!loop.is_array()) return r.bad(lp, "a list of [x, y] points");
        Loop out;
        out.reserve(loop.size());
        for (std::size_t i = 0; i < loop.size(); ++i) {
          MECHFAB_TRY(p, r.vec2(loop[i], fmt::format("{}[{}]", lp, i)));
          out.push_back(p);
        }
        g.loops_m.push_back(std::move(out));
      }
      break;
    }
  }
  return g;
}

template <class Joint>
Result<Joint> read_joint_ends(const Reader& r, const json& j, const std::string& path) {
  if (!j.is_object()) return r.bad(path, "an object");
  Joint out;
  MECHFAB_TRY(g0, r.need(j, "geom0", path));
  MECHFAB_TRY(g1, r.need(j, "geom1", path));
  MECHFAB_TRY(a, r.integer(*g0, path + ".geom0"));
  MECHFAB_TRY(b, r.integer(*g1, path + ".geom1"));
  out.geom0 = a;
  out.geom1 = b;
  if (const json* m = r.member(j, "anchor0_m")) { MECHFAB_TRY(v, r.vec2(*m, path + ".anchor0_m")); out.anchor0_m = v; }
  if (const json* m = r.member(j, "anchor1_m")) { MECHFAB_TRY(v, r.vec2(*m, path + ".anchor1_m")); out.anchor1_m = v; }
  return out;
}

}  // namespace

std::string scene_to_json(const Scene& scene) {
  ordered doc;
  doc["schema"] = kSceneSchema;
  doc["title"] = scene.title;
  doc["gravity_m_s2"] = vec(scene.gravity_m_s2);
  ordered geoms = ordered::array();
  for (const Geom& g : scene.geoms) {
    ordered o;
    o["id"] = g.id;
    o["kind"] = kind_name(g.kind);
    o["pos_m"] = vec(g.pos_m);
    o["angle_rad"] = number(g.angle_rad);
    switch (g.kind) {
      case ShapeKind::Box: o["size_m"] = vec(g.size_m); break;
      case ShapeKind::Circle: o["radius_m"] = number(g.radius_m); break;
      case ShapeKind::Polygon: {
        ordered loops = ordered::array();
        for (const Loop& l : g.loops_m) {
          ordered pts = ordered::array();
          for (const Vec2& p : l) pts.push_back(vec(p));
          loops.push_back(std::move(pts));
        }
        o["loops_m"] = std::move(loops);
        break;
      }
    }
    o["body"] = g.body;
    o["glued"] = g.glued;
    o["collide_set"] = g.collide_set;
    o["hetero_collide"] = g.hetero_collide;
    o["density_kg_m2"] = number(g.density_kg_m2);
    o["friction"] = number(g.friction);
    o["restitution"] = number(g.restitution);
    o["color"] = ordered::array({number(g.color[0]), number(g.color[1]), number(g.color[2]), number(g.color[3])});
    geoms.push_back(std::move(o));
  }
  doc["geoms"] = std::move(geoms);
  ordered hinges = ordered::array();
  for (const Hinge& h : scene.hinges) {
    ordered o;
    o["geom0"] = h.geom0;
    o["geom1"] = h.geom1;
    o["anchor0_m"] = vec(h.anchor0_m);
    o["anchor1_m"] = vec(h.anchor1_m);
    o["motor"] = h.motor;
    o["motor_speed_rad_s"] = number(h.motor_speed_rad_s);
    o["motor_torque_nm"] = number(h.motor_torque_nm);
    o["impulse_limit"] = number(h.impulse_limit);
    o["auto_brake"] = h.auto_brake;
    hinges.push_back(std::move(o));
  }
  doc["hinges"] = std::move(hinges);
  ordered fix = ordered::array();
  for (const FixJoint& j : scene.fixjoints) {
    ordered o;
    o["geom0"] = j.geom0;
    o["geom1"] = j.geom1;
    o["anchor0_m"] = vec(j.anchor0_m);
    o["anchor1_m"] = vec(j.anchor1_m);
    fix.push_back(std::move(o));
  }
  doc["fixjoints"] = std::move(fix);
  ordered planes = ordered::array();
  for (const Plane& p : scene.planes)
    planes.push_back(ordered{{"id", p.id}, {"pos_m", vec(p.pos_m)}, {"angle_rad", number(p.angle_rad)},
                             {"killer", p.killer}, {"collide_set", p.collide_set}});
  doc["planes"] = std::move(planes);
  doc["excluded"] = scene.excluded;
  ordered unsupported = ordered::object();
  for (const auto& [kind, count] : scene.unsupported) unsupported[kind] = count;
  doc["unsupported"] = std::move(unsupported);
  return doc.dump(2) + "\n";
}

Result<Scene> scene_from_json(std::string_view text, std::string_view file) {
  MECHFAB_TRY(doc, parse_document(text, file));
  const Reader r(file);
  if (!doc.is_object()) return r.bad("(document)", "a JSON object");
  const json* schema = r.member(doc, "schema");
  if (!schema || !schema->is_string() || schema->get<std::string>() != kSceneSchema)
    return r.bad("schema", fmt::format("\"{}\"", kSceneSchema));
  Scene scene;
  if (const json* t = r.member(doc, "title")) {
    if (!t->is_string()) return r.bad("title", "a string");
    scene.title = t->get<std::string>();
  }
  if (const json* g = r.member(doc, "gravity_m_s2")) { MECHFAB_TRY(v, r.vec2(*g, "gravity_m_s2")); scene.gravity_m_s2 = v; }
  auto list = [&](const char* key) -> Result<const json*> {
    const json* m = r.member(doc, key);
    if (!m) return nullptr;
    if (!m->is_array()) return r.bad(key, "a list");
    return m;
  };
  MECHFAB_TRY(geoms, list("geoms"));
  if (geoms)
    for (std::size_t i = 0; i < geoms->size(); ++i) {
      MECHFAB_TRY(g, read_geom(r, (*geoms)[i], fmt::format("geoms[{}]", i)));
      g.location = SourceLocation{std::string(file), 0, 0};
      scene.geoms.push_back(std::move(g));
    }
  MECHFAB_TRY(hinges, list("hinges"));
  if (hinges)
    for (std::size_t i = 0; i < hinges->size(); ++i) {
      const std::string path = fmt::format("hinges[{}]", i);
      const json& j = (*hinges)[i];
      MECHFAB_TRY(h, read_joint_ends<Hinge>(r, j, path));
      if (const json* m = r.member(j, "motor")) { MECHFAB_TRY(v, r.boolean(*m, path + ".motor")); h.motor = v; }
      if (const json* m = r.member(j, "motor_speed_rad_s")) { MECHFAB_TRY(v, r.real(*m, path + ".motor_speed_rad_s")); h.motor_speed_rad_s = v; }
      if (const json* m = r.member(j, "motor_torque_nm")) { MECHFAB_TRY(v, r.real(*m, path + ".motor_torque_nm")); h.motor_torque_nm = v; }
      h.impulse_limit = std::numeric_limits<double>::infinity();
      if (const json* m = r.member(j, "impulse_limit")) { MECHFAB_TRY(v, r.real(*m, path + ".impulse_limit")); h.impulse_limit = v; }
      if (const json* m = r.member(j, "auto_brake")) { MECHFAB_TRY(v, r.boolean(*m, path + ".auto_brake")); h.auto_brake = v; }
      h.location = SourceLocation{std::string(file), 0, 0};
      scene.hinges.push_back(h);
    }
  MECHFAB_TRY(fix, list("fixjoints"));
  if (fix)
    for (std::size_t i = 0; i < fix->size(); ++i) {
      MECHFAB_TRY(j, read_joint_ends<FixJoint>(r, (*fix)[i], fmt::format("fixjoints[{}]", i)));
      j.location = SourceLocation{std::string(file), 0, 0};
      scene.fixjoints.push_back(j);
    }
  MECHFAB_TRY(planes, list("planes"));
  if (planes)
    for (std::size_t i = 0; i < planes->size(); ++i) {
      const std::string path = fmt::format("planes[{}]", i);
      const json& j = (*planes)[i];
      if (!j.is_object()) return r.bad(path, "an object");
      Plane p;
      if (const json* m = r.member(j, "id")) { MECHFAB_TRY(v, r.integer(*m, path + ".id")); p.id = v; }
      if (const json* m = r.member(j, "pos_m")) { MECHFAB_TRY(v, r.vec2(*m, path + ".pos_m")); p.pos_m = v; }
      if (const json* m = r.member(j, "angle_rad")) { MECHFAB_TRY(v, r.real(*m, path + ".angle_rad")); p.angle_rad = v; }
      if (const json* m = r.member(j, "killer")) { MECHFAB_TRY(v, r.boolean(*m, path + ".killer")); p.killer = v; }
      if (const json* m = r.member(j, "collide_set")) {
        MECHFAB_TRY(v, r.integer(*m, path + ".collide_set"));
        p.collide_set = static_cast<std::uint32_t>(std::clamp<std::int64_t>(v, 0, 0xFFFFFFFFll));
      }
      scene.planes.push_back(p);
    }
  MECHFAB_TRY(excluded, list("excluded"));
  if (excluded)
    for (std::size_t i = 0; i < excluded->size(); ++i) {
      MECHFAB_TRY(v, r.integer((*excluded)[i], fmt::format("excluded[{}]", i)));
      scene.excluded.push_back(v);
    }
  if (const json* u = r.member(doc, "unsupported")) {
    if (!u->is_object()) return r.bad("unsupported", "an object of counts");
    for (const auto& [kind, count] : u->items()) {
      MECHFAB_TRY(v, r.integer(count, "unsupported." + kind));
      scene.unsupported[kind] = static_cast<int>(std::clamp<std::int64_t>(v, 0, 1 << 30));
    }
  }
  return scene;
}

Result<std::array<int, 3>> parse_hex_color(std::string_view text) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  if (text.size() != 7 || text[0] != '#')
    return make_error(ErrorCode::BadUsage, fmt::format("colour '{}' is not of the form #rrggbb", text));
  std::array<int, 3> rgb{};
  for (int c = 0; c < 3; ++c) {
    const int hi = hex(text[1 + 2 * c]), lo = hex(text[2 + 2 * c]);
    if (hi < 0 || lo < 0) return make_error(ErrorCode::BadUsage, fmt::format("colour '{}' is not of the form #rrggbb", text));
    rgb[static_cast<std::size_t>(c)] = hi * 16 + lo;
  }
  return rgb;
}

Result<SceneSettings> settings_from_json(std::string_view text, std::string_view file) {
  MECHFAB_TRY(doc, parse_document(text, file));
  const Reader r(file);
  if (!doc.is_object()) return r.bad("(document)", "a JSON object");
  const json* schema = r.member(doc, "schema");
  if (!schema || !schema->is_string() || schema->get<std::string>() != kSettingsSchema)
    return r.bad("schema", fmt::format("\"{}\"", kSettingsSchema));
  SceneSettings s;
  if (const json* ex = r.member(doc, "exclude")) {
    if (!ex->is_object()) return r.bad("exclude", "an object with \"geoms\" and/or \"colors\"");
    if (const json* g = r.member(*ex, "geoms")) {
      if (!g->is_array()) return r.bad("exclude.geoms", "a list of geomIDs");
      for (std::size_t i = 0; i < g->size(); ++i) {
        MECHFAB_TRY(v, r.integer((*g)[i], fmt::format("exclude.geoms[{}]", i)));
        s.exclude_geoms.push_back(v);
      }
    }
    if (const json* c = r.member(*ex, "colors")) {
      if (!c->is_array()) return r.bad("exclude.colors", "a list of \"#rrggbb\" colours");
      for (std::size_t i = 0; i < c->size(); ++i) {
        const std::string path = fmt::format("exclude.colors[{}]", i);
        if (!(*c)[i].is_string()) return r.bad(path, "a \"#rrggbb\" colour");
        auto rgb = parse_hex_color((*c)[i].get<std::string>());
        if (!rgb) return r.bad(path, "a \"#rrggbb\" colour");
        s.exclude_colors.push_back(*rgb);
      }
    }
  }
  return s;
}

std::filesystem::path sidecar_path(const std::filesystem::path& scene_path) {
  std::filesystem::path p = scene_path;
  p.replace_extension(".mechfab.json");
  return p;
}

Result<Scene> apply_settings(Scene scene, const SceneSettings& settings) {
  for (const GeomId id : settings.exclude_geoms) {
    const bool found = std::any_of(scene.geoms.begin(), scene.geoms.end(), [&](const Geom& g) { return g.id == id; });
    if (!found) return make_error(ErrorCode::BadInput, fmt::format("cannot exclude geom {}: no geom has that geomID", id));
  }
  auto to8 = [](double c) { return static_cast<int>(std::lround(std::clamp(c, 0.0, 1.0) * 255.0)); };
  for (const Geom& g : scene.geoms) {
    bool hit = std::find(settings.exclude_geoms.begin(), settings.exclude_geoms.end(), g.id) !=
               settings.exclude_geoms.end();
    for (const auto& rgb : settings.exclude_colors)
      hit = hit || (to8(g.color[0]) == rgb[0] && to8(g.color[1]) == rgb[1] && to8(g.color[2]) == rgb[2]);
    if (hit && !is_excluded(scene, g.id)) scene.excluded.push_back(g.id);
  }
  return scene;
}

}  // namespace mechfab

// --- forced layout rules (`--constraints FILE`) -------------------------------------------

namespace mechfab {

Result<std::vector<ForcedRule>> constraints_from_json(std::string_view text, std::string_view file, const Scene& scene) {
  MECHFAB_TRY(doc, parse_document(text, file));
  const Reader r(file);
  if (!doc.is_object()) return r.bad("(document)", "a JSON object");
  const json* schema = r.member(doc, "schema");
  if (!schema || !schema->is_string() || schema->get<std::string>() != "mechfab.constraints/1")
    return r.bad("schema", "\"mechfab.constraints/1\"");
  const json* rules = r.member(doc, "rules");
  if (!rules || !rules->is_array()) return r.bad("rules", "a list of {\"include\"|\"layer\"|\"no-include\": [A, B]}");
  // A node is "chassis", "P<geomID>" or a geomID; it must be a fabricated part (or the chassis).
  auto node = [&](const json& j, const std::string& path) -> Result<NodeId> {
    std::int64_t id = -1;
    if (j.is_number_integer()) id = j.get<std::int64_t>();
    else if (j.is_string() && j.get<std::string>() == "chassis") return kChassisNode;
    else if (j.is_string() && j.get<std::string>().size() > 1 && j.get<std::string>()[0] == 'P') {
      try {
        id = std::stoll(j.get<std::string>().substr(1));
      } catch (const std::exception&) {
        id = -1;
      }
    }
    for (const Geom& g : scene.geoms)
      if (g.id == id && id > 0) {
        if (is_excluded(scene, id)) return r.bad(path, "a part that is not excluded");
        return is_background(g) ? kChassisNode : static_cast<NodeId>(id);
      }
    return r.bad(path, "\"chassis\", \"P<geomID>\" or a geomID of the scene");
  };
  std::vector<ForcedRule> out;
  std::map<std::pair<NodeId, NodeId>, std::string> seen;  // unordered pair -> what was forced
  for (std::size_t i = 0; i < rules->size(); ++i) {
    const std::string path = fmt::format("rules[{}]", i);
    const json& rule = (*rules)[i];
    if (!rule.is_object() || rule.size() != 1) return r.bad(path, "one of {\"include\"|\"layer\"|\"no-include\": [A, B]}");
    const std::string kind = rule.begin().key();
    const json& ends = rule.begin().value();
    ForcedRule f;
    if (kind == "include") f.kind = ForcedRule::Kind::Include;
    else if (kind == "layer") f.kind = ForcedRule::Kind::Layer;
    else if (kind == "no-include") f.kind = ForcedRule::Kind::NoInclude;
    else return r.bad(path, "\"include\", \"layer\" or \"no-include\"");
    if (!ends.is_array() || ends.size() != 2) return r.bad(path + "." + kind, "[A, B]");
    MECHFAB_TRY(a, node(ends[0], path + "." + kind + "[0]"));
    MECHFAB_TRY(b, node(ends[1], path + "." + kind + "[1]"));
    if (a == b) return r.bad(path, "two different parts");
    f.a = a;
    f.b = b;
    f.source = fmt::format("{}: {}", file, path);
    const std::string what = kind == "include" ? fmt::format("{} includes {}", node_name(a), node_name(b)) : kind;
    const auto k = std::pair(std::min(a, b), std::max(a, b));
    if (const auto it = seen.find(k); it != seen.end() && it->second != what)
      return make_error(ErrorCode::BadInput,
                        fmt::format("{}: contradictory forced rules for {} and {}: '{}' and '{}'", path, node_name(a),
                                    node_name(b), it->second, what),
                        SourceLocation{std::string(file), 0, 0});
    seen[k] = what;
    out.push_back(f);
  }
  return out;
}

}  // namespace mechfab
