// mechfab scene library: the .phn writer, its read-back parser, the settings
// sidecar and the static checks shared by both generators (ported from the
// Python generator this library replaced).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "design.hpp"

namespace mechfab::scenes {

// ---------------------------------------------------------------------------
// .phn writer
// ---------------------------------------------------------------------------

namespace {

using Props = std::vector<std::pair<std::string, std::string>>;

// One Thyme statement: props is a list of (key, value-text).
std::string block(const std::string& head, const Props& props) {
  std::string s = head + " {";
  for (size_t i = 0; i < props.size(); ++i) {
    s += fmt::format("\n    {} := {}{}", props[i].first, props[i].second,
                     i + 1 < props.size() ? ";" : "");
  }
  return s + "\n};";
}

std::string color_text(Color c) { return fmt_vec(std::vector<double>{c.r, c.g, c.b, 1.0}); }

// The properties of one geom statement, in Algodoo's order.
Props geom_props(const Geom& g) {
  Props p = {{"geomID", fmt_num(g.gid)}, {"entityID", fmt_num(g.eid)}, {"body", fmt_num(g.body)}};
  if (g.kind == "polygon") {
    std::string s = "[";
    for (size_t i = 0; i < g.loops.size(); ++i) {
      if (i > 0) {
        s += ", ";
      }
      s += "[";
      for (size_t k = 0; k < g.loops[i].size(); ++k) {
        if (k > 0) {
          s += ", ";
        }
        s += fmt_vec(g.loops[i][k]);
      }
      s += "]";
    }
    p.insert(p.begin(), {"surfaces", s + "]"});
  }
  p.emplace_back("pos", fmt_vec(g.pos));
  p.emplace_back("angle", fmt_num(g.angle));
  if (g.kind == "box") {
    p.emplace_back("size", fmt_vec(std::vector<double>{g.size[0], g.size[1]}));
  }
  if (g.kind == "circle") {
    p.emplace_back("radius", fmt_num(g.radius));
  }
  if (!g.collide) {
    throw std::logic_error(g.name + ": collideSet not assigned");
  }
  const Props tail = {{"density", fmt_num(g.density)},
                      {"friction", fmt_num(g.friction)},
                      {"restitution", fmt_num(g.restitution)},
                      {"collideSet", fmt_num(*g.collide)},
                      {"heteroCollide", "false"},
                      {"glued", fmt_num(g.glued)},
                      {"color", color_text(g.color)},
                      {"zDepth", fmt_num(g.zdepth)},
                      {"layer", "0"},
                      {"vel", "[0, 0]"},
                      {"angvel", "0"},
                      {"killer", "false"},
                      {"timeToLive", "+inf"},
                      {"onCollide", "(e)=>{}"}};
  p.insert(p.end(), tail.begin(), tail.end());
  return p;
}

}  // namespace

std::string write_phn(const Design& sc) {
  std::vector<std::string> out;
  out.emplace_back("\xEF\xBB\xBF// FileVersion 21");
  out.emplace_back(PHN_CREATOR_LINE);
  out.push_back("// mechfab example: " + sc.comment);
  out.emplace_back("");
  out.push_back(fmt::format(
      "FileInfo -> {{\n    title = \"{}\";\n    author = \"mechfab\";\n    version = 21\n}};",
      sc.title));
  out.emplace_back(
      "Sim -> {\n    gravitySwitch = true;\n    gravityStrength = 9.8000002;\n"
      "    gravityAngleOffset = 0;\n    frequency = 60\n};");
  out.push_back(block("Scene.addLayer", {{"visible", "true"},
                                         {"color", "[1, 1, 1, 1]"},
                                         {"id", "0"},
                                         {"dynamic", "true"}}));
  for (const Plane& pl : sc.planes) {
    out.push_back(block("Scene.addPlane", {{"geomID", fmt_num(pl.gid)},
                                           {"entityID", fmt_num(pl.eid)},
                                           {"body", "0"},
                                           {"pos", fmt_vec(pl.pos)},
                                           {"angle", fmt_num(pl.angle)},
                                           {"killer", "true"},
                                           {"collideSet", "1023"},
                                           {"heteroCollide", "false"},
                                           {"glued", "false"},
                                           {"friction", "0.5"},
                                           {"restitution", "0.5"},
                                           {"color", "[0.1, 0.1, 0.1, 1]"},
                                           {"zDepth", "0"},
                                           {"layer", "0"},
                                           {"timeToLive", "+inf"},
                                           {"onCollide", "(e)=>{}"}}));
  }
  for (const Geom& g : sc.geoms) {
    const char* head = g.kind == "box"      ? "Scene.addBox"
                       : g.kind == "circle" ? "Scene.addCircle"
                                            : "Scene.addPolygon";
    out.push_back(block(head, geom_props(g)));
  }
  int z = static_cast<int>(sc.geoms.size());
  for (const Joint& j : sc.joints) {
    z += 1;
    Props props = {{"geom0", fmt_num(j.g0->gid)},
                   {"geom0pos", fmt_vec(j.p0)},
                   {"geom1", fmt_num(j.g1 == nullptr ? 0 : j.g1->gid)},
                   {"geom1pos", fmt_vec(j.p1)}};
    if (j.kind == "hinge") {
      const Props tail = {{"motor", fmt_num(j.motor)},
                          {"motorSpeed", fmt_num(j.speed)},
                          {"motorTorque", fmt_num(j.torque)},
                          {"ccw", fmt_num(j.ccw)},
                          {"impulseLimit", "+inf"},
                          {"autoBrake", "false"},
                          {"entityID", fmt_num(j.eid)},
                          {"size", "0.2"},
                          {"color", color_text(j.color)},
                          {"zDepth", fmt_num(z)},
                          {"layer", "0"}};
      props.insert(props.end(), tail.begin(), tail.end());
      out.push_back(block("Scene.addHinge", props));
    } else {
      const Props tail = {{"entityID", fmt_num(j.eid)},
                          {"size", "0.2"},
                          {"color", color_text({0.3, 0.3, 0.3})},
                          {"zDepth", fmt_num(z)},
                          {"layer", "0"}};
      props.insert(props.end(), tail.begin(), tail.end());
      out.push_back(block("Scene.addFixjoint", props));
    }
  }
  std::string text;
  for (size_t i = 0; i < out.size(); ++i) {
    if (i > 0) {
      text += "\n";
    }
    text += out[i];
  }
  return text + "\n";
}

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(text.data(), static_cast<std::streamsize>(text.size()));
  f.close();
  if (!f) {
    throw std::runtime_error("cannot write " + path);
  }
}

std::optional<std::string> write_sidecar(const Design& sc, const std::string& out_dir) {
  if (sc.exclude.empty()) {
    return std::nullopt;
  }
  const std::string path = out_dir + "/" + sc.name + ".mechfab.json";
  nlohmann::ordered_json gids = nlohmann::ordered_json::array();
  for (const Geom* g : sc.exclude) {
    gids.push_back(g->gid);
  }
  nlohmann::ordered_json data;
  data["schema"] = "mechfab.settings/1";
  data["exclude"]["geoms"] = gids;
  write_text_file(path, data.dump(2) + "\n");
  return path;
}

// ---------------------------------------------------------------------------
// Read-back check: a tiny parser for the subset written above
// ---------------------------------------------------------------------------

namespace {

const std::string BOM = "\xEF\xBB\xBF";

// Python str.strip() for ASCII whitespace.
std::string strip(const std::string& s) {
  size_t a = 0;
  size_t b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a])) != 0) {
    ++a;
  }
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1])) != 0) {
    --b;
  }
  return s.substr(a, b - a);
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t nl = s.find('\n', start);
    if (nl == std::string::npos) {
      out.push_back(s.substr(start));
      return out;
    }
    out.push_back(s.substr(start, nl - start));
    start = nl + 1;
  }
}

// Does the line open a statement: "(Scene.add\w+|FileInfo|Sim) (-> )?{"?
std::optional<std::string> statement_head(const std::string& line) {
  const size_t sp = line.find(' ');
  if (sp == std::string::npos) {
    return std::nullopt;
  }
  const std::string head = line.substr(0, sp);
  const std::string rest = line.substr(sp);
  if (rest != " {" && rest != " -> {") {
    return std::nullopt;
  }
  if (head == "FileInfo" || head == "Sim") {
    return head;
  }
  const std::string prefix = "Scene.add";
  if (head.size() <= prefix.size() || head.compare(0, prefix.size(), prefix) != 0) {
    return std::nullopt;
  }
  for (size_t i = prefix.size(); i < head.size(); ++i) {
    const auto c = static_cast<unsigned char>(head[i]);
    if (std::isalnum(c) == 0 && c != '_') {
      return std::nullopt;
    }
  }
  return head;
}

// "-?\d+" (Python parse_value's int form).
bool is_int_text(const std::string& s) {
  size_t i = s.empty() || s[0] != '-' ? 0 : 1;
  if (i >= s.size()) {
    return false;
  }
  for (; i < s.size(); ++i) {
    if (std::isdigit(static_cast<unsigned char>(s[i])) == 0) {
      return false;
    }
  }
  return true;
}

// "-?\d+\.\d+" (Python parse_value's float form).
bool is_float_text(const std::string& s) {
  const size_t dot_pos = s.find('.');
  if (dot_pos == std::string::npos) {
    return false;
  }
  const std::string frac = s.substr(dot_pos + 1);
  return is_int_text(s.substr(0, dot_pos)) && s.substr(0, dot_pos) != "-" && !frac.empty() &&
         frac[0] != '-' && is_int_text(frac);
}

// A number of the written dialect, nullopt for anything else.
std::optional<double> parse_number(const std::string& raw) {
  const std::string s = strip(raw);
  if (is_int_text(s) || is_float_text(s)) {
    return std::strtod(s.c_str(), nullptr);
  }
  return std::nullopt;
}

// The numbers of a flat list "[a, b, ...]", nullopt when it is not one.
std::optional<std::vector<double>> parse_number_list(const std::string& raw) {
  const std::string s = strip(raw);
  if (s.size() < 2 || s.front() != '[' || s.back() != ']') {
    return std::nullopt;
  }
  std::vector<double> out;
  std::string inner = s.substr(1, s.size() - 2);
  if (strip(inner).empty()) {
    return out;
  }
  size_t start = 0;
  while (true) {
    const size_t comma = inner.find(',', start);
    const auto v = parse_number(inner.substr(start, comma - start));
    if (!v) {
      return std::nullopt;
    }
    out.push_back(*v);
    if (comma == std::string::npos) {
      return out;
    }
    start = comma + 1;
  }
}

}  // namespace

const std::string* PhnStatement::get(const std::string& key) const {
  const std::string* found = nullptr;
  for (const auto& [k, v] : props) {
    if (k == key) {
      found = &v;  // a later duplicate wins, as in a Python dict
    }
  }
  return found;
}

std::pair<std::vector<PhnStatement>, std::vector<std::string>> read_back(const std::string& text) {
  std::vector<std::string> errors;
  if (text.rfind(BOM + "// FileVersion 21\n", 0) != 0) {
    errors.emplace_back("bad header");
  }
  for (size_t i = 1; i + 1 < text.size(); ++i) {  // \d[eE][-+]?\d
    if ((text[i] == 'e' || text[i] == 'E') && std::isdigit(static_cast<unsigned char>(text[i - 1]))) {
      size_t k = i + 1;
      if (text[k] == '-' || text[k] == '+') {
        ++k;
      }
      if (k < text.size() && std::isdigit(static_cast<unsigned char>(text[k])) != 0) {
        errors.emplace_back("exponent notation found");
        break;
      }
    }
  }
  std::string body = text;
  while (body.rfind(BOM, 0) == 0) {
    body = body.substr(BOM.size());
  }
  const std::vector<std::string> lines = split_lines(body);
  std::vector<PhnStatement> stmts;
  size_t n_blocks = 0;
  for (const std::string& ln : lines) {
    n_blocks += ln == "};" ? 1 : 0;
  }
  for (size_t i = 0; i < lines.size(); ++i) {
    const auto head = statement_head(lines[i]);
    if (!head) {
      continue;
    }
    size_t end = i + 2;
    while (end < lines.size() && lines[end] != "};") {
      ++end;
    }
    if (end >= lines.size()) {
      continue;
    }
    PhnStatement st;
    st.head = *head;
    const size_t n = end - (i + 1);
    for (size_t k = 0; k < n; ++k) {
      std::string ln = strip(lines[i + 1 + k]);
      if (k + 1 < n) {
        if (ln.empty() || ln.back() != ';') {
          errors.push_back("missing ';' in " + st.head);
        }
        if (!ln.empty()) {
          ln.pop_back();
        }
      } else if (!ln.empty() && ln.back() == ';') {
        errors.push_back("trailing ';' on last property in " + st.head);
      }
      std::string sep = ln.find(" := ") != std::string::npos ? " := " : " = ";
      const size_t at = ln.find(sep);
      if (at == std::string::npos) {
        throw std::runtime_error("read-back: property without ':=' in " + st.head);
      }
      st.props.emplace_back(strip(ln.substr(0, at)), ln.substr(at + sep.size()));
    }
    stmts.push_back(std::move(st));
    i = end;
  }
  if (n_blocks != stmts.size()) {
    errors.push_back(
        fmt::format("unparsed statements: {} blocks vs {} parsed", n_blocks, stmts.size()));
  }
  return {stmts, errors};
}

// ---------------------------------------------------------------------------
// Static checks
// ---------------------------------------------------------------------------

RestShapes rest_shapes(const Design& sc) {
  RestShapes rest;
  for (const Geom& g : sc.geoms) {
    rest[g.gid] = g.world_shape();
  }
  return rest;
}

std::vector<std::pair<const Geom*, const Geom*>> pair_candidates(const Design& sc) {
  const auto hinged = sc.hinged_pairs();
  std::vector<std::pair<const Geom*, const Geom*>> out;
  for (size_t i = 0; i < sc.geoms.size(); ++i) {
    for (size_t k = i + 1; k < sc.geoms.size(); ++k) {
      const Geom& a = sc.geoms[i];
      const Geom& b = sc.geoms[k];
      if (a.body == b.body) {
        continue;
      }
      if (hinged.count({a.gid, b.gid}) != 0) {
        continue;
      }
      out.emplace_back(&a, &b);
    }
  }
  return out;
}

void check_ids(const Design& sc, Errors& errors) {
  std::vector<int> gids;
  std::vector<int> eids;
  for (const Plane& p : sc.planes) {
    gids.push_back(p.gid);
  }
  for (const Geom& g : sc.geoms) {
    gids.push_back(g.gid);
  }
  for (const Plane& p : sc.planes) {
    eids.push_back(p.eid);
  }
  for (const Geom& g : sc.geoms) {
    eids.push_back(g.eid);
  }
  for (const Joint& j : sc.joints) {
    eids.push_back(j.eid);
  }
  const std::set<int> gid_set(gids.begin(), gids.end());
  const std::set<int> eid_set(eids.begin(), eids.end());
  if (gid_set.size() != gids.size() || *std::min_element(gids.begin(), gids.end()) <= 0) {
    errors.emplace_back("geomIDs not unique/positive");
  }
  if (eid_set.size() != eids.size()) {
    errors.emplace_back("entityIDs not unique");
  }
  std::set<int> known;
  for (const Geom& g : sc.geoms) {
    known.insert(g.gid);
  }
  for (const Joint& j : sc.joints) {
    if (known.count(j.g0->gid) == 0 || (j.g1 != nullptr && known.count(j.g1->gid) == 0)) {
      errors.push_back(fmt::format("joint {} references a missing geom", j.eid));
    }
    if (j.kind == "fix" && j.g1 != nullptr && j.g0->body != j.g1->body) {
      errors.push_back(fmt::format("fixjoint {} joins different bodies", j.eid));
    }
    if (j.kind == "hinge" && j.g1 != nullptr && j.g0->body == j.g1->body) {
      errors.push_back(fmt::format("hinge {} inside one rigid body", j.eid));
    }
  }
  for (const Geom& g : sc.geoms) {
    if (g.body == 0 && g.role != "base" && g.role != "guide") {
      errors.push_back(g.name + ": unexpected background geom");
    }
  }
}

void check_polygons(const Design& sc, Errors& errors) {
  for (const Geom& g : sc.geoms) {
    if (g.kind != "polygon") {
      continue;
    }
    const P c = shape_area_centroid(g.loops).second;
    if (loop_area(g.loops[0]) <= 0) {
      errors.push_back(g.name + ": outer loop not CCW");
    }
    for (size_t i = 1; i < g.loops.size(); ++i) {
      const Loop& h = g.loops[i];
      if (loop_area(h) >= 0) {
        errors.push_back(g.name + ": hole not CW");
      }
      if (!point_in_shape(h[0], {g.loops[0]})) {
        errors.push_back(g.name + ": hole outside outer loop");
      }
    }
    if (std::fabs(c.x) > 1e-9 || std::fabs(c.y) > 1e-9) {
      errors.push_back(fmt::format("{}: centroid ({:g}, {:g}) not at local origin", g.name, c.x, c.y));
    }
    if (!loop_is_simple(g.loops)) {
      errors.push_back(g.name + ": polygon not simple");
    }
  }
}

double check_joints(const Design& sc, Errors& errors) {
  double worst = 0.0;
  for (const Joint& j : sc.joints) {
    const P w0 = j.g0->to_world(j.p0);
    const P w1 = j.g1 == nullptr ? j.p1 : j.g1->to_world(j.p1);
    worst = std::max(worst, dist(w0, w1));
    for (const Geom* g : {j.g0, j.g1}) {
      if (g == nullptr) {
        continue;
      }
      const auto [ok, d] = g->contains(w0, j.kind == "hinge" ? ANCHOR_MARGIN : FIX_MARGIN);
      if (!ok) {
        errors.push_back(fmt::format("{} anchor at ({:.3f}, {:.3f}) not inside {} (edge distance {:.3f})",
                                     j.kind, w0.x, w0.y, g->name, d));
      }
    }
  }
  if (worst > 1e-6) {
    errors.push_back(fmt::format("joint anchors do not coincide ({:.2e} m)", worst));
  }
  return worst;
}

std::vector<FourbarRow> check_fourbars(const Design& sc, Errors& errors, const Log& log) {
  std::vector<FourbarRow> rows;
  for (const Fourbar& fb : sc.fourbars) {
    const double a = dist(fb.O, fb.P_);  // crank
    const double b = dist(fb.P_, fb.Q);  // coupler
    const double c = dist(fb.G, fb.Q);   // rocker
    const double d = dist(fb.O, fb.G);   // ground
    std::array<double, 4> ls{a, b, c, d};
    std::sort(ls.begin(), ls.end());
    const bool grashof = ls[0] + ls[3] <= ls[1] + ls[2] - 1e-9;
    const bool crank_shortest = a < std::min({b, c, d}) - 1e-9;
    if (!(grashof && crank_shortest)) {
      errors.push_back(fmt::format(
          "four-bar {} is not a Grashof crank-rocker (crank {:.3f} coupler {:.3f} rocker {:.3f} "
          "ground {:.3f})",
          fb.name, a, b, c, d));
    }
    // transmission angle extremes (crank along the ground line)
    std::array<double, 2> mus{};
    const double xs[2] = {d - a, d + a};
    for (int k = 0; k < 2; ++k) {
      const double x = xs[k];
      const double cm = (b * b + c * c - x * x) / (2 * b * c);
      const double cl = cm < 1.0 ? cm : 1.0;
      mus[static_cast<size_t>(k)] = degrees(std::acos(cl > -1.0 ? cl : -1.0));
    }
    const double dev = std::max(std::fabs(90 - mus[0]), std::fabs(90 - mus[1]));
    if (dev > 60) {
      errors.push_back(fmt::format("four-bar {}: poor transmission angle ({:.0f}..{:.0f} deg)",
                                   fb.name, mus[0], mus[1]));
    }
    // the four points must be hinge locations at rest
    for (char key : {'O', 'P', 'Q', 'G'}) {
      double best = std::numeric_limits<double>::infinity();
      for (const Joint& j : sc.joints) {
        if (j.kind == "hinge") {
          best = std::min(best, dist(fb.at(key), j.wpos));
        }
      }
      if (best > 1e-9) {
        errors.push_back(fmt::format("four-bar {}: point {} is not a hinge", fb.name, key));
      }
    }
    rows.push_back({fb.name, a, b, c, d, ls[0] + ls[3], ls[1] + ls[2], mus});
    if (log) {
      log(fmt::format(
          "four-bar {:<10} crank {:.3f} coupler {:.3f} rocker {:.3f} ground {:.3f} | "
          "s+l={:.3f} <= p+q={:.3f} | transmission {:.0f}..{:.0f} deg",
          fb.name, a, b, c, d, ls[0] + ls[3], ls[1] + ls[2], mus[0], mus[1]));
    }
  }
  return rows;
}

void check_rest_overlaps(const Design& sc, const RestShapes& rest, Errors& errors) {
  for (const auto& [a, b] : pair_candidates(sc)) {
    if ((a->collide.value() & b->collide.value()) != 0) {
      if (shapes_overlap(rest.at(a->gid), rest.at(b->gid))) {
        errors.push_back(a->name + " and " + b->name + " overlap at rest and can collide");
      }
    }
  }
}

void check_readback(const Design& sc, const std::string& text, Errors& errors) {
  const auto [stmts, errs] = read_back(text);
  for (const std::string& e : errs) {
    errors.push_back("read-back: " + e);
  }
  std::vector<const PhnStatement*> geo;
  size_t nj = 0;
  size_t planes = 0;
  for (const PhnStatement& st : stmts) {
    if (st.head == "Scene.addBox" || st.head == "Scene.addCircle" || st.head == "Scene.addPolygon") {
      geo.push_back(&st);
    }
    nj += st.head == "Scene.addHinge" || st.head == "Scene.addFixjoint" ? 1 : 0;
    planes += st.head == "Scene.addPlane" ? 1 : 0;
  }
  if (geo.size() != sc.geoms.size()) {
    errors.push_back(fmt::format("read-back: {} geoms parsed, {} expected", geo.size(), sc.geoms.size()));
  }
  std::map<int, const Geom*> byid;
  for (const Geom& g : sc.geoms) {
    byid[g.gid] = &g;
  }
  for (const PhnStatement* p : geo) {
    const std::string* gid_text = p->get("geomID");
    const Geom* g = nullptr;
    if (gid_text != nullptr && is_int_text(strip(*gid_text))) {
      const auto it = byid.find(std::atoi(strip(*gid_text).c_str()));
      g = it == byid.end() ? nullptr : it->second;
    }
    bool differs = g == nullptr;
    if (!differs) {
      const std::string* pos_text = p->get("pos");
      const std::string* body_text = p->get("body");
      const auto pos = pos_text == nullptr ? std::nullopt : parse_number_list(*pos_text);
      if (!pos || pos->size() != 2 || body_text == nullptr) {
        throw std::runtime_error("read-back: geom without pos/body");
      }
      differs = dist(P{(*pos)[0], (*pos)[1]}, g->pos) > 1e-9 || !is_int_text(strip(*body_text)) ||
                std::atoi(strip(*body_text).c_str()) != g->body;
    }
    if (differs) {
      errors.push_back("read-back: geom " + (gid_text == nullptr ? std::string("None") : strip(*gid_text)) +
                       " differs");
    }
  }
  if (nj != sc.joints.size()) {
    errors.push_back(fmt::format("read-back: {} joints parsed, {} expected", nj, sc.joints.size()));
  }
  if (planes != 4) {
    errors.push_back(fmt::format("read-back: {} planes", planes));
  }
}

}  // namespace mechfab::scenes
