// observations.json (mechfab.observations/1) and graph.svg.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mechfab/stage_io.hpp"
#include "node_names.hpp"

namespace mechfab {
namespace {

using ordered = nlohmann::ordered_json;

ordered pairs(const std::vector<NodePair>& v) {
  ordered out = ordered::array();
  for (const NodePair& p : v) out.push_back(ordered{{"a", node_name(p.a)}, {"b", node_name(p.b)}, {"first_frame", p.first_frame}});
  return out;
}

ordered names(const std::vector<NodeId>& v) {
  ordered out = ordered::array();
  for (const NodeId n : v) out.push_back(node_name(n));
  return out;
}

}  // namespace

std::string observations_to_json(const Observations& o, const Scene&) {
  ordered doc;
  doc["schema"] = "mechfab.observations/1";
  doc["note"] = "parts are named P<geomID>; 'chassis' is the background and every fabricated body-0 geom";
  doc["parts"] = names(o.parts);
  doc["joints"] = pairs(o.joints);
  doc["overlaps"] = pairs(o.overlaps);
  doc["contacts"] = pairs(o.contacts);
  doc["near_passes"] = pairs(o.near_passes);
  ordered er = ordered::array();
  for (const Erasure& e : o.erasures) er.push_back(ordered{{"eraser", node_name(e.eraser)}, {"erased", node_name(e.erased)}});
  doc["erasures"] = std::move(er);
  ordered ce = ordered::array();
  for (const CumulativeErasure& c : o.cumulative_erasures)
    ce.push_back(ordered{{"erasers", names(c.erasers)}, {"erased", node_name(c.erased)}});
  doc["cumulative_erasures"] = std::move(ce);
  ordered de = ordered::array();
  for (const Detachment& d : o.detachments)
    de.push_back(ordered{{"detacher", node_name(d.detacher)}, {"a", node_name(d.a)}, {"b", node_name(d.b)},
                         {"axle", d.axle}, {"first_frame", d.first_frame}});
  doc["detachments"] = std::move(de);
  ordered ax = ordered::array();
  for (const Axle& a : o.axles)
    ax.push_back(ordered{{"rest_m", ordered::array({a.rest_m.x, a.rest_m.y})}, {"joints", a.joints},
                         {"parts", names(a.nodes)}, {"fixed", a.fixed}});
  doc["axles"] = std::move(ax);
  ordered fa = ordered::array();
  for (const auto& f : o.free_assemblies) fa.push_back(names(f));
  doc["free_assemblies"] = std::move(fa);
  doc["invariant_violations"] = o.invariant_violations;
  return doc.dump(2) + "\n";
}

namespace {

using io::node_of;

std::vector<NodeId> nodes_of(const nlohmann::json& j) {
  std::vector<NodeId> out;
  for (const auto& n : j) out.push_back(node_of(n));
  return out;
}

std::vector<NodePair> pairs_of(const nlohmann::json& j) {
  std::vector<NodePair> out;
  for (const auto& p : j) out.push_back({node_of(p.at("a")), node_of(p.at("b")), p.at("first_frame")});
  return out;
}

}  // namespace

Result<Observations> observations_from_json(std::string_view text) {
  try {
    const nlohmann::json doc = nlohmann::json::parse(text);
    if (doc.at("schema") != "mechfab.observations/1")
      return make_error(ErrorCode::BadInput, "observations: not mechfab.observations/1");
    Observations o;
    o.parts = nodes_of(doc.at("parts"));
    o.joints = pairs_of(doc.at("joints"));
    o.overlaps = pairs_of(doc.at("overlaps"));
    o.contacts = pairs_of(doc.at("contacts"));
    o.near_passes = pairs_of(doc.at("near_passes"));
    for (const auto& e : doc.at("erasures")) o.erasures.push_back({node_of(e.at("eraser")), node_of(e.at("erased"))});
    for (const auto& c : doc.at("cumulative_erasures"))
      o.cumulative_erasures.push_back({nodes_of(c.at("erasers")), node_of(c.at("erased"))});
    for (const auto& d : doc.at("detachments"))
      o.detachments.push_back({node_of(d.at("detacher")), node_of(d.at("a")), node_of(d.at("b")), d.at("axle"),
                               d.at("first_frame")});
    for (const auto& a : doc.at("axles"))
      o.axles.push_back({{a.at("rest_m").at(0), a.at("rest_m").at(1)}, a.at("joints").get<std::vector<int>>(),
                         nodes_of(a.at("parts")), a.at("fixed")});
    for (const auto& f : doc.at("free_assemblies")) o.free_assemblies.push_back(nodes_of(f));
    o.invariant_violations = doc.at("invariant_violations").get<std::vector<std::string>>();
    return o;
  } catch (const std::exception& e) {  // nlohmann's, or a name that is not a node's
    return make_error(ErrorCode::BadInput, std::string("observations: ") + e.what());
  }
}

std::string graph_to_svg(const Observations& o, const Scene& scene, const Orientation* orientation,
                         const std::vector<NodeId>& marked) {
  // Nodes on a circle (chassis at the top).
  std::vector<NodeId> nodes{kChassisNode};
  nodes.insert(nodes.end(), o.parts.begin(), o.parts.end());
  const double size = 640, cx = size / 2, cy = size / 2 + 10, radius = size / 2 - 60;
  std::map<NodeId, Vec2> at;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const double a = std::numbers::pi / 2 - 2 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(nodes.size());
    at[nodes[i]] = {cx + radius * std::cos(a), cy - radius * std::sin(a)};
  }
  std::map<NodeId, std::string> colour{{kChassisNode, "#8b5a2b"}};
  auto channel = [](double c) { return static_cast<int>(std::lround(std::clamp(c, 0.0, 1.0) * 255)); };
  for (const Geom& g : scene.geoms)
    colour.try_emplace(g.id, fmt::format("#{:02x}{:02x}{:02x}", channel(g.color[0]), channel(g.color[1]), channel(g.color[2])));
  const char* legend = orientation ? "inclusion A -> B: A includes B (black arrow), layering (red), interaction (blue)"
                                   : "H joint (black), O overlap (dashed grey), C contact (blue)";
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"sans-serif\" font-size=\"11\">\n<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"24\" "
      "refY=\"5\" markerWidth=\"8\" markerHeight=\"8\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\"/></marker></defs>\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"10\" y=\"18\">mechanism graph: {2}</text>\n",
      size, size + 20, legend);
  auto line = [&](NodeId a, NodeId b, const char* style) {
    if (!at.contains(a) || !at.contains(b)) return;
    svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" {}/>\n", at[a].x, at[a].y, at[b].x,
                       at[b].y, style);
  };
  if (orientation) {
    for (const Rule& r : orientation->rules) {
      switch (r.kind) {
        case RuleKind::Include: line(r.a, r.b, "stroke=\"black\" stroke-width=\"1.5\" marker-end=\"url(#arrow)\""); break;
        case RuleKind::LayerOverlap:
        case RuleKind::LayerHinge: line(r.a, r.b, "stroke=\"#d62728\" stroke-width=\"3\""); break;
        case RuleKind::Interact: line(r.a, r.b, "stroke=\"#1f5fd6\" stroke-width=\"3.5\""); break;
        case RuleKind::ShareLevel:
          line(r.a, r.b, "stroke=\"#1f5fd6\" stroke-width=\"3.5\" stroke-dasharray=\"8,3\"");
          break;
        case RuleKind::SameSide:  // a side choice, not an edge of the graph
        case RuleKind::Below: break;
      }
    }
  } else {
    for (const NodePair& p : o.overlaps) line(p.a, p.b, "stroke=\"#999\" stroke-width=\"1.5\" stroke-dasharray=\"5,4\"");
    for (const NodePair& p : o.contacts) line(p.a, p.b, "stroke=\"#1f5fd6\" stroke-width=\"3.5\"");
    for (const NodePair& p : o.joints) line(p.a, p.b, "stroke=\"black\" stroke-width=\"2\"");
  }
  for (const NodeId n : nodes) {
    const bool mark = std::find(marked.begin(), marked.end(), n) != marked.end();
    svg += fmt::format(
        "<circle{} cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"14\" fill=\"{}\" stroke=\"{}\" stroke-width=\"{}\"/>\n<text x=\"{:.1f}\" "
        "y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n",
        mark ? " class=\"conflict\"" : "", at[n].x, at[n].y, colour[n], mark ? "#e00000" : "black", mark ? 4 : 1, at[n].x,
        at[n].y + 28, node_name(n));
  }
  return svg + "</svg>\n";
}

}  // namespace mechfab
