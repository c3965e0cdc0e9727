// Thyme document -> Scene: what each Algodoo object means for a mechanism.
//
// The facts used here (units, frames, polyTrans, body ids, anchors, motor sign) are the
// measured ones in shared/scenes/algodoo/FORMAT_NOTES.md; where the notes say a fact is
// inferred, the code says so too.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include <fmt/format.h>

#include "mechfab/polygon.hpp"
#include "mechfab/read_scene.hpp"
#include "mechfab/thyme.hpp"

namespace mechfab {
namespace {

class Builder {
 public:
  Builder(std::string_view file, Diagnostics& diagnostics) : file_(file), diag_(diagnostics) {}

  Result<Scene> run(const ThymeDocument& doc) {
    for (const ThymeStatement& st : doc.statements) {
      if (auto r = statement(st); !r) return std::unexpected(r.error());
    }
    finish();
    return std::move(scene_);
  }

 private:
  SourceLocation at(int line, int column) const { return {std::string(file_), line, column}; }
  SourceLocation at(const ThymeField& f) const { return at(f.line, f.column); }

  std::unexpected<Error> type_error(const ThymeField& f, std::string_view expected) const {
    return std::unexpected(Error{ErrorCode::BadInput,
                                 fmt::format("'{}' must be {}", f.name, expected), at(f)});
  }

  // --- typed field access: missing -> fallback; present with the wrong type -> error ---
  Result<double> number(const ThymeValue& obj, std::string_view name, double fallback) {
    const ThymeField* f = find_field(obj, name);
    if (!f || f->value.kind == ThymeValue::Kind::Code) return note_code(f), fallback;
    if (f->value.kind != ThymeValue::Kind::Number) return type_error(*f, "a number");
    return f->value.number;
  }
  Result<bool> boolean(const ThymeValue& obj, std::string_view name, bool fallback) {
    const ThymeField* f = find_field(obj, name);
    if (!f || f->value.kind == ThymeValue::Kind::Code) return note_code(f), fallback;
    if (f->value.kind != ThymeValue::Kind::Bool) return type_error(*f, "true or false");
    return f->value.boolean;
  }
  Result<std::vector<double>> numbers(const ThymeField& f, std::size_t min_n, std::size_t max_n,
                                      std::string_view expected) {
    if (f.value.kind != ThymeValue::Kind::List || f.value.items.size() < min_n || f.value.items.size() > max_n)
      return type_error(f, expected);
    std::vector<double> out;
    out.reserve(f.value.items.size());
    for (const ThymeValue& v : f.value.items) {
      if (v.kind != ThymeValue::Kind::Number) return type_error(f, expected);
      out.push_back(v.number);
    }
    return out;
  }
  Result<Vec2> vec2(const ThymeValue& obj, std::string_view name, Vec2 fallback) {
    const ThymeField* f = find_field(obj, name);
    if (!f || f->value.kind == ThymeValue::Kind::Code) return note_code(f), fallback;
    auto v = numbers(*f, 2, 2, "a list of 2 numbers [x, y]");
    if (!v) return std::unexpected(v.error());
    return Vec2{(*v)[0], (*v)[1]};
  }
  Result<std::int64_t> integer(const ThymeField& f) {
    if (f.value.kind != ThymeValue::Kind::Number || !std::isfinite(f.value.number) ||
        f.value.number != std::floor(f.value.number) || std::fabs(f.value.number) > 9.0e15)
      return type_error(f, "an integer");
    return static_cast<std::int64_t>(f.value.number);
  }
  Result<std::int64_t> integer(const ThymeValue& obj, std::string_view name, std::int64_t fallback) {
    const ThymeField* f = find_field(obj, name);
    if (!f || f->value.kind == ThymeValue::Kind::Code) return note_code(f), fallback;
    return integer(*f);
  }
  Result<std::vector<Loop>> loops(const ThymeField& f) {
    // surfaces := [[[x, y], ...], ...]
    constexpr std::string_view kExpected = "a list of loops, each a list of [x, y] points";
    if (f.value.kind != ThymeValue::Kind::List) return type_error(f, kExpected);
    std::vector<Loop> out;
    for (const ThymeValue& loop : f.value.items) {
      if (loop.kind != ThymeValue::Kind::List) return type_error(f, kExpected);
      Loop l;
      l.reserve(loop.items.size());
      for (const ThymeValue& p : loop.items) {
        if (p.kind != ThymeValue::Kind::List || p.items.size() != 2 ||
            p.items[0].kind != ThymeValue::Kind::Number || p.items[1].kind != ThymeValue::Kind::Number)
          return type_error(f, kExpected);
        l.push_back({p.items[0].number, p.items[1].number});
      }
      out.push_back(std::move(l));
    }
    return out;
  }
  Result<Loop> points(const ThymeField& f) {  // Phun-era `vecs := [[x, y], ...]`
    ThymeField wrapped = f;
    ThymeValue list;
    list.kind = ThymeValue::Kind::List;
    list.items.push_back(f.value);
    wrapped.value = std::move(list);
    auto l = loops(wrapped);
    if (!l) return type_error(f, "a list of [x, y] points");
    return std::move(l->front());
  }

  // A reactive `{...}` or expression where a plain value is expected: the property is
  // driven by a script at run time. mechfab uses the default and says so once.
  void note_code(const ThymeField* f) {
    if (f && f->value.kind == ThymeValue::Kind::Code) script_seen(at(*f), f->name);
  }
  void script_seen(const SourceLocation& where, std::string_view what) {
    if (scene_.unsupported["script"]++ == 0)
      diag_.warn("read",
                 fmt::format("the scene has scripts (first: '{}'); mechfab does not run them and "
                             "uses the saved values",
                             what),
                 where);
  }
  void unsupported(const std::string& kind, const SourceLocation& where, std::string_view what) {
    if (scene_.unsupported[kind]++ == 0)
      diag_.warn("read", fmt::format("{} are not fabricated: every {} in the scene is ignored", what, kind),
                 where);
  }

  // Event properties hold closures; an empty one `(e)=>{}` is Algodoo's default.
  void check_events(const ThymeValue& obj) {
    for (const ThymeField& f : obj.fields) {
      if (f.value.kind != ThymeValue::Kind::Code) continue;
      const bool event = f.name.starts_with("on") || f.name == "update" || f.name == "poststep";
      if (!event) continue;  // reactive plain properties are reported where they are read
      std::string compact;
      for (char c : f.value.text)
        if (!std::isspace(static_cast<unsigned char>(c))) compact += c;
      const auto arrow = compact.find("=>");
      const bool empty = arrow != std::string::npos && compact.substr(arrow) == "=>{}";
      if (!empty) script_seen(at(f), f.name);
    }
  }

  Result<void> statement(const ThymeStatement& st) {
    using K = ThymeStatement::Kind;
    const SourceLocation where = at(st.line, st.column);
    if (st.kind == K::Settings && st.value.kind == ThymeValue::Kind::Object) {
      if (st.path == "fileinfo") {
        if (const ThymeField* f = find_field(st.value, "title"); f && f->value.kind == ThymeValue::Kind::String)
          scene_.title = f->value.text;
      } else if (st.path == "sim") {
        return gravity(st.value);
      }
      return {};
    }
    if (st.kind == K::Assign) {
      if (st.path.starts_with("scene.my.")) script_seen(where, st.path);
      return {};
    }
    if (st.kind != K::Call) return {};
    static constexpr std::string_view kScene = "scene.";
    if (!st.path.starts_with(kScene)) {
      script_seen(where, st.path);
      return {};
    }
    const std::string_view verb = std::string_view(st.path).substr(kScene.size());
    if (st.value.kind != ThymeValue::Kind::Object) {
      // Scene.addBox(expression): built by a script at load time; nothing to read.
      script_seen(where, st.path);
      return {};
    }
    const ThymeValue& obj = st.value;
    if (verb == "addbox") return geom(obj, ShapeKind::Box, where);
    if (verb == "addcircle") return geom(obj, ShapeKind::Circle, where);
    if (verb == "addpolygon") return geom(obj, ShapeKind::Polygon, where);
    if (verb == "addplane") return plane(obj);
    if (verb == "addhinge") return hinge(obj, where);
    if (verb == "addfixjoint") return fixjoint(obj, where);
    if (verb == "addspring") return attached(obj, "spring", where);
    if (verb == "addwater") return unsupported("water", where, "water particles"), Result<void>{};
    if (verb == "addthruster") return attached(obj, "thruster", where);
    if (verb == "addlaserpen" || verb == "addlaser") return attached(obj, "laser", where);
    if (verb == "addpen" || verb == "addtracer") return attached(obj, "pen", where);
    if (verb == "addlineendpoint") return end_point(obj);
    if (verb == "addwidget") return unsupported("widget", where, "widgets"), Result<void>{};
    // Bookkeeping without mechanical meaning: layers, selection groups, the solver's
    // contact cache, saved velocities.
    if (verb == "addlayer" || verb == "addgroup" || verb == "addcontact" ||
        verb == "setbodyattrib")
      return {};
    const std::string kind(verb);
    if (unknown_kinds_.insert(kind).second)
      diag_.warn("read", fmt::format("unknown object kind 'Scene.{}' ignored", kind), where);
    return {};
  }

  Result<void> gravity(const ThymeValue& sim) {
    auto on = boolean(sim, "gravityswitch", true);
    auto g = number(sim, "gravitystrength", 9.8);
    auto offset = number(sim, "gravityangleoffset", 0.0);
    if (!on) return std::unexpected(on.error());
    if (!g) return std::unexpected(g.error());
    if (!offset) return std::unexpected(offset.error());
    if (!*on) {
      scene_.gravity_m_s2 = {0.0, 0.0};
    } else if (*offset == 0.0) {
      scene_.gravity_m_s2 = {0.0, -*g};
    } else {
      // INFERRED: the offset rotates "down" counter-clockwise, in degrees like Algodoo's UI.
      const double a = *offset * std::numbers::pi / 180.0;
      scene_.gravity_m_s2 = {*g * std::sin(a), -*g * std::cos(a)};
    }
    return {};
  }

  Result<void> common(const ThymeValue& obj, Geom& g) {
    const ThymeField* id = find_field(obj, "geomid");
    if (!id)
      return std::unexpected(Error{ErrorCode::BadInput, "geom has no geomID", g.location});
    auto idv = integer(*id);
    if (!idv) return std::unexpected(idv.error());
    g.id = *idv;
    if (g.id == kBackgroundGeom)
      return std::unexpected(Error{ErrorCode::BadInput, "geomID 0 is reserved for the background", at(*id)});
    auto pos = vec2(obj, "pos", {});
    if (!pos) return std::unexpected(pos.error());
    g.pos_m = *pos;
    auto angle = number(obj, "angle", 0.0);
    if (!angle) return std::unexpected(angle.error());
    g.angle_rad = *angle;
    auto glued = boolean(obj, "glued", false);
    if (!glued) return std::unexpected(glued.error());
    g.glued = *glued;
    // A geom without a body id (hand-written or very old files): its own rigid body, or
    // the background when glued.
    auto body = integer(obj, "body", g.glued ? 0 : -1);
    if (!body) return std::unexpected(body.error());
    if (*body < 0 && find_field(obj, "body"))
      return type_error(*find_field(obj, "body"), "a non-negative body id");
    g.body = *body;
    if (const ThymeField* cs = find_field(obj, "collideset"); cs && cs->value.kind != ThymeValue::Kind::Code) {
      auto v = integer(*cs);
      if (!v) return std::unexpected(v.error());
      if (*v < 0 || *v > 0xFFFFFFFFll) return type_error(*cs, "a bit mask between 0 and 2^32-1");
      g.collide_set = static_cast<std::uint32_t>(*v);
    } else if (const ThymeField* c = find_field(obj, "collide"); c && c->value.kind == ThymeValue::Kind::Bool) {
      g.collide_set = c->value.boolean ? 1u : 0u;  // Phun-era `collide = true/false`
    } else {
      note_code(cs);
    }
    auto hetero = boolean(obj, "heterocollide", false);
    auto density = number(obj, "density", 2.0);
    auto friction = number(obj, "friction", 0.5);
    auto restitution = number(obj, "restitution", 0.5);
    if (!hetero) return std::unexpected(hetero.error());
    if (!density) return std::unexpected(density.error());
    if (!friction) return std::unexpected(friction.error());
    if (!restitution) return std::unexpected(restitution.error());
    g.hetero_collide = *hetero;
    g.density_kg_m2 = *density;
    g.friction = *friction;
    g.restitution = *restitution;
    if (const ThymeField* c = find_field(obj, "color"); c && c->value.kind != ThymeValue::Kind::Code) {
      auto v = numbers(*c, 3, 4, "a colour [r, g, b] or [r, g, b, a]");
      if (!v) return std::unexpected(v.error());
      for (std::size_t k = 0; k < v->size(); ++k) g.color[k] = (*v)[k];
    } else {
      note_code(c);
    }
    check_events(obj);
    return {};
  }

  Result<void> geom(const ThymeValue& obj, ShapeKind kind, const SourceLocation& where) {
    Geom g;
    g.kind = kind;
    g.location = where;
    if (auto r = common(obj, g); !r) return r;
    if (kind == ShapeKind::Box) {
      const ThymeField* f = find_field(obj, "size");
      if (!f) return std::unexpected(Error{ErrorCode::BadInput, fmt::format("box {} has no size", g.id), where});
      auto v = numbers(*f, 2, 2, "a list of 2 numbers [width, height]");
      if (!v) return std::unexpected(v.error());
      g.size_m = {(*v)[0], (*v)[1]};
    } else if (kind == ShapeKind::Circle) {
      const ThymeField* f = find_field(obj, "radius");
      if (!f) return std::unexpected(Error{ErrorCode::BadInput, fmt::format("circle {} has no radius", g.id), where});
      if (f->value.kind != ThymeValue::Kind::Number) return type_error(*f, "a number");
      g.radius_m = f->value.number;
    } else {
      if (auto r = polygon(obj, g); !r) return r;
    }
    scene_.geoms.push_back(std::move(g));
    return {};
  }

  Result<void> polygon(const ThymeValue& obj, Geom& g) {
    if (const ThymeField* f = find_field(obj, "surfaces")) {
      auto l = loops(*f);
      if (!l) return std::unexpected(l.error());
      g.loops_m = std::move(*l);
    } else if (const ThymeField* v = find_field(obj, "vecs")) {
      auto l = points(*v);
      if (!l) return std::unexpected(l.error());
      g.loops_m.push_back(std::move(*l));
    } else {
      return std::unexpected(Error{ErrorCode::BadInput,
                                   fmt::format("polygon {} has no outline ('surfaces' or 'vecs')", g.id), g.location});
    }
    if (g.loops_m.empty() || g.loops_m.front().empty())
      return std::unexpected(Error{ErrorCode::BadInput, fmt::format("polygon {} has an empty outline", g.id), g.location});
    if (const ThymeField* f = find_field(obj, "polytrans"); f && f->value.kind != ThymeValue::Kind::Code) {
      auto m = numbers(*f, 4, 4, "a list of 4 numbers [a, b, c, d]");
      if (!m) return std::unexpected(m.error());
      // Measured: polyTrans maps the stored local vertices before rotation. All saves seen
      // are symmetric, so reading it as rows [a b; c d] or columns is indistinguishable.
      const auto [a, b, c, d] = std::array{(*m)[0], (*m)[1], (*m)[2], (*m)[3]};
      for (Loop& loop : g.loops_m)
        for (Vec2& p : loop) p = {a * p.x + b * p.y, c * p.x + d * p.y};
    }
    // Orientation: outer CCW, holes CW (a mirroring polyTrans reverses them).
    for (std::size_t k = 0; k < g.loops_m.size(); ++k) {
      const double area = signed_area(g.loops_m[k]);
      if ((k == 0 && area < 0) || (k > 0 && area > 0)) std::reverse(g.loops_m[k].begin(), g.loops_m[k].end());
    }
    recentre(g);
    return resolve_crossings(g);
  }

  // Algodoo accepts outlines drawn across themselves and fills them; so does mechfab, with
  // the non-zero rule, as long as the result is one piece. A bow tie (two pieces) cannot
  // be one part and is refused.
  Result<void> resolve_crossings(Geom& g) {
    for (const Loop& loop : g.loops_m)
      for (const Vec2& p : loop)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || std::fabs(p.x) > 1e5 || std::fabs(p.y) > 1e5)
          return {};  // not a usable outline at all: validation says so
    const auto why = find_crossing(g.loops_m);
    if (!why) return {};
    auto pieces = resolve_nonzero(g.loops_m);
    if (pieces.empty()) return {};  // fills nothing: validation reports the degenerate outline
    if (pieces.size() != 1)
      return std::unexpected(Error{ErrorCode::BadInput,
                                   fmt::format("polygon {} is self-intersecting ({}); filled, it falls into {} "
                                               "pieces, which cannot be one part",
                                               g.id, *why, pieces.size()),
                                   g.location});
    g.loops_m.assign(1, std::move(pieces.front().outer));
    for (Loop& h : pieces.front().holes) g.loops_m.push_back(std::move(h));
    diag_.warn("read",
               fmt::format("polygon {} is self-intersecting ({}); its outline was resolved to the region Algodoo "
                           "fills",
                           g.id, *why),
               g.location);
    return {};
  }

  // Algodoo keeps a polygon's local origin at its area centroid (measured on all saves).
  // Files from other writers put world coordinates in `surfaces` with pos = centroid;
  // INFERRED from the notes, Algodoo recentres such outlines on load, and so do we.
  void recentre(Geom& g) {
    double a = 0, cx = 0, cy = 0, extent = 0;
    for (const Loop& loop : g.loops_m) {
      for (std::size_t i = 0, n = loop.size(); i < n; ++i) {
        const Vec2 p = loop[i], q = loop[(i + 1) % n];
        const double cr = p.x * q.y - q.x * p.y;
        a += cr;
        cx += (p.x + q.x) * cr;
        cy += (p.y + q.y) * cr;
        extent = std::max({extent, std::fabs(p.x), std::fabs(p.y)});
      }
    }
    if (std::fabs(a) < 1e-300) return;  // degenerate: validation reports it
    cx /= 3 * a;
    cy /= 3 * a;
    if (std::hypot(cx, cy) <= 1e-3 * std::max(extent, 1e-9)) return;
    for (Loop& loop : g.loops_m)
      for (Vec2& p : loop) p = {p.x - cx, p.y - cy};
    diag_.warn("read",
               fmt::format("polygon {}: outline not centred on its position (off by {:.4g} m); recentred as "
                           "Algodoo does on load",
                           g.id, std::hypot(cx, cy)),
               g.location);
  }

  Result<void> plane(const ThymeValue& obj) {
    Plane p;
    auto id = integer(obj, "geomid", 0);
    auto pos = vec2(obj, "pos", {});
    auto angle = number(obj, "angle", 0.0);
    auto killer = boolean(obj, "killer", false);
    auto cs = integer(obj, "collideset", 1023);
    if (!id) return std::unexpected(id.error());
    if (!pos) return std::unexpected(pos.error());
    if (!angle) return std::unexpected(angle.error());
    if (!killer) return std::unexpected(killer.error());
    if (!cs) return std::unexpected(cs.error());
    p.id = *id;
    p.pos_m = *pos;
    p.angle_rad = *angle;
    p.killer = *killer;
    p.collide_set = static_cast<std::uint32_t>(std::clamp<std::int64_t>(*cs, 0, 0xFFFFFFFFll));
    scene_.planes.push_back(p);
    return {};
  }

  template <class Joint>
  Result<void> joint_ends(const ThymeValue& obj, Joint& j, const SourceLocation& where, std::string_view what) {
    const ThymeField* g0 = find_field(obj, "geom0");
    const ThymeField* g1 = find_field(obj, "geom1");
    if (!g0 || !g1)
      return std::unexpected(Error{ErrorCode::BadInput, fmt::format("{} without geom0 and geom1", what), where});
    auto a = integer(*g0);
    auto b = integer(*g1);
    if (!a) return std::unexpected(a.error());
    if (!b) return std::unexpected(b.error());
    j.geom0 = *a;
    j.geom1 = *b;
    auto p0 = vec2(obj, "geom0pos", {});
    auto p1 = vec2(obj, "geom1pos", {});
    if (!p0) return std::unexpected(p0.error());
    if (!p1) return std::unexpected(p1.error());
    j.anchor0_m = *p0;
    j.anchor1_m = *p1;
    j.location = where;
    check_events(obj);
    return {};
  }

  Result<void> hinge(const ThymeValue& obj, const SourceLocation& where) {
    Hinge h;
    if (auto r = joint_ends(obj, h, where, "hinge"); !r) return r;
    auto motor = boolean(obj, "motor", false);
    auto speed = number(obj, "motorspeed", 1.5707964);
    auto ccw = boolean(obj, "ccw", false);
    auto torque = number(obj, "motortorque", 100.0);
    auto limit = number(obj, "impulselimit", std::numeric_limits<double>::infinity());
    auto brake = boolean(obj, "autobrake", false);
    if (!motor) return std::unexpected(motor.error());
    if (!speed) return std::unexpected(speed.error());
    if (!ccw) return std::unexpected(ccw.error());
    if (!torque) return std::unexpected(torque.error());
    if (!limit) return std::unexpected(limit.error());
    if (!brake) return std::unexpected(brake.error());
    h.motor = *motor;
    // Measured: w(geom0) - w(geom1) = +motorSpeed when ccw, -motorSpeed otherwise.
    h.motor_speed_rad_s = *ccw ? std::fabs(*speed) : -std::fabs(*speed);
    h.motor_torque_nm = *torque;
    h.impulse_limit = *limit;
    h.auto_brake = *brake;
    scene_.hinges.push_back(h);
    return {};
  }

  Result<void> fixjoint(const ThymeValue& obj, const SourceLocation& where) {
    FixJoint j;
    if (auto r = joint_ends(obj, j, where, "fixjoint"); !r) return r;
    scene_.fixjoints.push_back(j);
    return {};
  }

  // Springs, thrusters, lasers and pens are not simulated or fabricated: each is kept with
  // the geoms it acts on (a spring's ends are line end points, read by entityID) and named
  // in one warning per kind once the whole file is read (see attached_warnings).
  Result<void> attached(const ThymeValue& obj, std::string kind, const SourceLocation& where) {
    ++scene_.unsupported[kind];
    Attached a{std::move(kind), {}, {}, where};
    if (a.kind == "spring") {
      for (const char* name : {"lineendpoint0", "lineendpoint1"}) {
        auto id = integer(obj, name, -1);
        if (!id) return std::unexpected(id.error());
        a.end_points.push_back(*id);
      }
    } else {
      auto g = integer(obj, "geom", -1);
      auto rel = vec2(obj, "relpoint", {});
      if (!g) return std::unexpected(g.error());
      if (!rel) return std::unexpected(rel.error());
      a.ends.push_back({*g, *rel});
    }
    attached_.push_back(std::move(a));
    return {};
  }

  Result<void> end_point(const ThymeValue& obj) {
    auto id = integer(obj, "entityid", -1);
    auto g = integer(obj, "geom", -1);
    auto rel = vec2(obj, "relpoint", {});
    if (!id) return std::unexpected(id.error());
    if (!g) return std::unexpected(g.error());
    if (!rel) return std::unexpected(rel.error());
    end_points_[*id] = {*g, *rel};
    return {};
  }

  // One warning per kind of attached object: which geoms, where (world, scene metres), and
  // whether the motion in Algodoo depends on them (they act on a moving geom).
  void attached_warnings() {
    static constexpr std::array<std::array<std::string_view, 4>, 4> kKinds{{
        {"spring", "springs", "it pulls on", "they pull on"},
        {"thruster", "thrusters", "it pushes", "they push"},
        {"laser", "lasers", "", ""},
        {"pen", "pens (tracers)", "", ""},
    }};
    auto geom_at = [&](GeomId id) -> const Geom* {
      for (const Geom& g : scene_.geoms)
        if (g.id == id) return &g;
      return nullptr;
    };
    for (const auto& [kind, plural, acts_one, acts_many] : kKinds) {
      std::vector<const Attached*> of;
      for (const Attached& a : attached_)
        if (a.kind == kind) of.push_back(&a);
      if (of.empty()) continue;
      std::string list;
      std::set<GeomId> moving;
      for (std::size_t k = 0; k < of.size(); ++k) {
        Attached a = *of[k];
        for (const std::int64_t e : a.end_points)
          if (auto it = end_points_.find(e); it != end_points_.end()) a.ends.push_back(it->second);
        std::vector<std::string> where;
        for (const auto& [id, rel] : a.ends) {
          const Geom* g = geom_at(id);
          if (!g) {
            where.push_back(id == 0 ? "the background" : fmt::format("geom {} (absent)", id));
            continue;
          }
          const double c = std::cos(g->angle_rad), s = std::sin(g->angle_rad);
          const Vec2 w{g->pos_m.x + c * rel.x - s * rel.y, g->pos_m.y + s * rel.x + c * rel.y};
          where.push_back(fmt::format("geom {} at ({:.3g}, {:.3g}) m", id, w.x, w.y));
          if (!is_background(*g)) moving.insert(id);
        }
        if (k < 5) {
          std::string one = where.empty() ? "unattached" : where.front();
          for (std::size_t i = 1; i < where.size(); ++i) one += " and " + where[i];
          list += fmt::format("{}{}{}", k ? "; " : "", kind == "spring" ? "between " : "on ", one);
        }
      }
      if (of.size() > 5) list += fmt::format("; and {} more", of.size() - 5);
      std::string msg = of.size() == 1 ? fmt::format("a {} is not simulated or fabricated: {}", kind, list)
                                       : fmt::format("{} {} are not simulated or fabricated: {}", of.size(), plural, list);
      const bool one = of.size() == 1;
      if (!acts_one.empty() && !moving.empty()) {
        std::string ids;
        std::size_t n = 0;
        for (const GeomId id : moving)
          if (n++ < 8) ids += fmt::format("{}{}", n > 1 ? ", " : "", id);
        if (moving.size() > 8) ids += fmt::format(" and {} more", moving.size() - 8);
        msg += fmt::format(". The motion in Algodoo depends on {}: {} moving geom{} {}, which here move{} without "
                           "{}, so the printed mechanism may not move as the scene does in Algodoo",
                           one ? "it" : "them", one ? acts_one : acts_many, moving.size() == 1 ? "" : "s", ids,
                           moving.size() == 1 ? "s" : "", one ? "it" : "them");
      } else if (acts_one.empty()) {
        msg += one ? "; it does not change the motion" : "; they do not change the motion";
      } else {
        msg += one ? "; it acts on the background only and does not change the motion"
                   : "; they act on the background only and do not change the motion";
      }
      diag_.warn("read", msg, of.front()->where);
    }
  }

  // Joints may name a plane (part of the background): rewrite them onto geom 0 with the
  // anchor in world coordinates, which is how Algodoo stores background anchors.
  void finish() {
    std::int64_t next_body = 1;
    for (const Geom& g : scene_.geoms) next_body = std::max(next_body, g.body + 1);
    for (Geom& g : scene_.geoms)
      if (g.body < 0) g.body = next_body++;
    auto plane_of = [&](GeomId id) -> const Plane* {
      for (const Plane& p : scene_.planes)
        if (p.id == id && id != 0) return &p;
      return nullptr;
    };
    auto to_world = [](const Plane& p, Vec2 local) {
      const double c = std::cos(p.angle_rad), s = std::sin(p.angle_rad);
      return Vec2{p.pos_m.x + c * local.x - s * local.y, p.pos_m.y + s * local.x + c * local.y};
    };
    auto fix = [&](auto& joints, std::string_view what) {
      for (auto& j : joints) {
        bool changed = false;
        if (const Plane* p = plane_of(j.geom0)) { j.anchor0_m = to_world(*p, j.anchor0_m); j.geom0 = 0; changed = true; }
        if (const Plane* p = plane_of(j.geom1)) { j.anchor1_m = to_world(*p, j.anchor1_m); j.geom1 = 0; changed = true; }
        if (changed)
          diag_.warn("read", fmt::format("{} attached to a plane: treated as attached to the background", what),
                     j.location);
      }
    };
    fix(scene_.hinges, "hinge");
    fix(scene_.fixjoints, "fixjoint");
    attached_warnings();
  }

  struct Attached {
    std::string kind;                                  // "spring", "thruster", "laser", "pen"
    std::vector<std::pair<GeomId, Vec2>> ends;         // geom and local point it acts at
    std::vector<std::int64_t> end_points;              // springs: line end point entityIDs
    SourceLocation where;
  };

  std::string_view file_;
  Diagnostics& diag_;
  Scene scene_;
  std::set<std::string> unknown_kinds_;
  std::vector<Attached> attached_;
  std::map<std::int64_t, std::pair<GeomId, Vec2>> end_points_;  // line end points by entityID
};

}  // namespace

Result<Scene> scene_from_thyme(std::string_view text, std::string_view file, Diagnostics& diagnostics) {
  auto doc = parse_thyme(text, file);
  if (!doc) return std::unexpected(doc.error());
  return Builder(file, diagnostics).run(*doc);
}

}  // namespace mechfab
