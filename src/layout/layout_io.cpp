// layout.json (mechfab.layout/1) and depth.svg.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mechfab/stage_io.hpp"
#include "../io/node_names.hpp"

namespace mechfab {
namespace {

std::string_view kind_name(RuleKind k) {
  switch (k) {
    case RuleKind::Include: return "include";
    case RuleKind::LayerOverlap: return "layer_overlap";
    case RuleKind::LayerHinge: return "layer_hinge";
    case RuleKind::Interact: return "interact";
    case RuleKind::SameSide: return "same_side";
    case RuleKind::ShareLevel: return "share_level";
    case RuleKind::Below: return "below";
    case RuleKind::Fuse: return "fuse";
  }
  return "?";
}

using io::node_of;

Rule rule_of(const nlohmann::json& j) {
  Rule r;
  const std::string kind = j.at("kind");
  bool known = false;
  for (const RuleKind k : {RuleKind::Include, RuleKind::LayerOverlap, RuleKind::LayerHinge, RuleKind::Interact, RuleKind::SameSide,
                           RuleKind::ShareLevel, RuleKind::Below, RuleKind::Fuse})
    if (kind_name(k) == kind) r.kind = k, known = true;
  if (!known) throw std::invalid_argument("rule kind " + kind);
  r.a = node_of(j.at("a"));
  r.b = node_of(j.at("b"));
  if (r.kind == RuleKind::SameSide) r.pivot = node_of(j.at("pivot"));
  r.reason = j.at("reason");
  return r;
}

}  // namespace

Result<std::pair<Orientation, Layout>> layout_from_json(std::string_view text) {
  try {
    const nlohmann::json doc = nlohmann::json::parse(text);
    if (doc.at("schema") != "mechfab.layout/1") return make_error(ErrorCode::BadInput, "layout: not mechfab.layout/1");
    Orientation o;
    Layout l;
    const std::string status = doc.at("status");
    bool known = false;
    for (const LayoutStatus s : {LayoutStatus::Optimal, LayoutStatus::Feasible, LayoutStatus::Infeasible})
      if (to_string(s) == status) l.status = s, known = true;
    if (!known) return make_error(ErrorCode::BadInput, "layout: status " + status);
    l.objective = doc.at("objective");
    l.bound = doc.at("bound");
    l.components = doc.at("components");
    l.solve_ms = doc.at("solve_ms");
    o.restarts = doc.at("orientation_restarts");
    for (const auto& [name, iv] : doc.at("intervals").items()) {
      const NodeId n = node_of(nlohmann::json(name));
      l.intervals[n] = {iv.at(0), iv.at(1)};
      o.nodes.push_back(n);
    }
    std::sort(o.nodes.begin(), o.nodes.end());
    for (const auto& r : doc.at("rules")) o.rules.push_back(rule_of(r));
    for (const auto& r : doc.at("conflict")) l.conflict.push_back(rule_of(r));
    return std::pair{std::move(o), std::move(l)};
  } catch (const std::exception& e) {  // nlohmann's, or a name that is not a node's
    return make_error(ErrorCode::BadInput, std::string("layout: ") + e.what());
  }
}

std::string layout_to_json(const Orientation& o, const Layout& l) {
  using ordered = nlohmann::ordered_json;
  ordered doc;
  doc["schema"] = "mechfab.layout/1";
  doc["status"] = std::string(to_string(l.status));
  doc["objective"] = l.objective;
  doc["bound"] = l.bound;
  doc["components"] = l.components;
  doc["solve_ms"] = l.solve_ms;
  doc["orientation_restarts"] = o.restarts;
  ordered iv = ordered::object();
  for (const auto& [n, i] : l.intervals) iv[node_name(n)] = ordered::array({i.l, i.h});
  doc["intervals"] = std::move(iv);
  ordered rules = ordered::array();
  for (const Rule& r : o.rules) {
    ordered j{{"kind", std::string(kind_name(r.kind))}, {"a", node_name(r.a)}, {"b", node_name(r.b)}};
    if (r.kind == RuleKind::SameSide) j["pivot"] = node_name(r.pivot);
    j["reason"] = r.reason;
    rules.push_back(std::move(j));
  }
  doc["rules"] = std::move(rules);
  ordered conflict = ordered::array();
  for (const Rule& r : l.conflict) {
    ordered j{{"kind", std::string(kind_name(r.kind))}, {"a", node_name(r.a)}, {"b", node_name(r.b)}};
    if (r.kind == RuleKind::SameSide) j["pivot"] = node_name(r.pivot);
    j["rule"] = describe(r);
    j["reason"] = r.reason;
    conflict.push_back(std::move(j));
  }
  doc["conflict"] = std::move(conflict);
  return doc.dump(2) + "\n";
}

std::string depth_to_svg(const Orientation& o, const Layout& l, const Scene& scene) {
  int levels = 1;
  for (const auto& [n, i] : l.intervals) levels = std::max(levels, i.h + 1);
  const double row = 22, col = 28, left = 90, top = 40;
  const double width = left + col * levels + 20, height = top + row * static_cast<double>(o.nodes.size()) + 20;
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" viewBox=\"0 0 {:.0f} {:.0f}\" "
      "font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      "<text x=\"10\" y=\"18\">depth intervals ({}, {} levels; level 0 is on the build plate)</text>\n",
      width, height, width, height, to_string(l.status), levels);
  for (int k = 0; k < levels; ++k)
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n", left + col * (k + 0.5), top - 4, k);
  double y = top;
  for (const NodeId n : o.nodes) {
    std::string colour = "#8b5a2b";
    for (const Geom& g : scene.geoms)
      if (g.id == n)
        colour = fmt::format("#{:02x}{:02x}{:02x}", static_cast<int>(std::lround(std::clamp(g.color[0], 0.0, 1.0) * 255)),
                             static_cast<int>(std::lround(std::clamp(g.color[1], 0.0, 1.0) * 255)),
                             static_cast<int>(std::lround(std::clamp(g.color[2], 0.0, 1.0) * 255)));
    svg += fmt::format("<text x=\"10\" y=\"{:.1f}\">{}</text>\n", y + 15, node_name(n));
    if (const auto it = l.intervals.find(n); it != l.intervals.end())
      svg += fmt::format("<rect data-part=\"{}\" x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\" "
                         "stroke=\"black\"/>\n",
                         node_name(n), left + col * it->second.l, y + 3, col * (it->second.h - it->second.l + 1), row - 6,
                         colour);
    y += row;
  }
  return svg + "</svg>\n";
}

}  // namespace mechfab
