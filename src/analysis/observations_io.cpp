// observations.json (mechfab.observations/1) and graph.svg.
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mechfab/stage_io.hpp"
#include "../io/node_names.hpp"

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
  doc["rigid"] = pairs(o.rigid);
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
    if (doc.contains("rigid")) o.rigid = pairs_of(doc.at("rigid"));  // (absent before it existed)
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
  // A layered drawing (readable at 30 parts): the chassis on the top row; with an
  // orientation each part one row below the lowest part that includes it (the inclusion
  // tree read downwards), without one by joint distance from the chassis; the order in each
  // row by the barycentre of the neighbours in the rows around it, a few sweeps each way.
  std::vector<NodeId> nodes{kChassisNode};
  nodes.insert(nodes.end(), o.parts.begin(), o.parts.end());
  std::vector<std::pair<NodeId, NodeId>> edges;  // what is drawn, for the order
  if (orientation) {
    for (const Rule& r : orientation->rules)
      if (r.kind != RuleKind::SameSide && r.kind != RuleKind::Below) edges.push_back({r.a, r.b});
  } else {
    for (const auto* list : {&o.joints, &o.overlaps, &o.contacts})
      for (const NodePair& p : *list) edges.push_back({p.a, p.b});
  }
  std::map<NodeId, int> rank;
  for (const NodeId n : nodes) rank[n] = n == kChassisNode ? 0 : 1;
  if (orientation) {
    for (std::size_t pass = 0; pass < nodes.size(); ++pass) {  // longest inclusion chain (a DAG)
      bool moved = false;
      for (const Rule& r : orientation->rules)
        if (r.kind == RuleKind::Include && rank.contains(r.a) && rank.contains(r.b) && rank[r.b] < rank[r.a] + 1)
          rank[r.b] = rank[r.a] + 1, moved = true;
      if (!moved) break;
    }
  } else {
    std::map<NodeId, int> d{{kChassisNode, 0}};
    std::vector<NodeId> queue{kChassisNode};
    for (std::size_t k = 0; k < queue.size(); ++k)
      for (const NodePair& j : o.joints)
        for (const auto& [x, y] : {std::pair{j.a, j.b}, std::pair{j.b, j.a}})
          if (x == queue[k] && !d.contains(y)) d[y] = d[x] + 1, queue.push_back(y);
    for (const auto& [n, v] : d)
      if (rank.contains(n)) rank[n] = std::max(v, n == kChassisNode ? 0 : 1);
  }
  int rows = 0;
  for (const auto& [n, r] : rank) rows = std::max(rows, r + 1);
  std::vector<std::vector<NodeId>> row(static_cast<std::size_t>(rows));
  for (const NodeId n : nodes) row[static_cast<std::size_t>(rank[n])].push_back(n);
  std::map<NodeId, double> pos;  // the place in its row
  auto renumber = [&] {
    for (const auto& r : row)
      for (std::size_t i = 0; i < r.size(); ++i) pos[r[i]] = static_cast<double>(i) - 0.5 * static_cast<double>(r.size() - 1);
  };
  renumber();
  for (int sweep = 0; sweep < 8; ++sweep) {
    const bool down = sweep % 2 == 0;
    for (int k = down ? 1 : rows - 2; down ? k < rows : k >= 0; k += down ? 1 : -1) {
      auto& r = row[static_cast<std::size_t>(k)];
      std::map<NodeId, double> bary;
      for (const NodeId n : r) {
        double sum = 0;
        int count = 0;
        for (const auto& [a, b] : edges) {
          const NodeId other = a == n ? b : b == n ? a : n;
          if (other == n || !rank.contains(other) || std::abs(rank[other] - k) != 1) continue;
          sum += pos[other];
          ++count;
        }
        bary[n] = count ? sum / count : pos[n];
      }
      std::stable_sort(r.begin(), r.end(), [&](NodeId x, NodeId y) { return bary[x] < bary[y]; });
      renumber();
    }
  }
  std::size_t widest = 1;
  for (const auto& r : row) widest = std::max(widest, r.size());
  const double gap = 58, row_gap = 96, width = std::max(640.0, gap * static_cast<double>(widest) + 80);
  const double height = 70 + row_gap * (rows - 1) + 60;
  std::map<NodeId, Vec2> at;
  for (int k = 0; k < rows; ++k)
    for (const NodeId n : row[static_cast<std::size_t>(k)]) at[n] = {width / 2 + gap * pos[n], 70 + row_gap * k};
  std::map<NodeId, std::string> colour{{kChassisNode, "#8b5a2b"}};
  auto channel = [](double c) { return static_cast<int>(std::lround(std::clamp(c, 0.0, 1.0) * 255)); };
  for (const Geom& g : scene.geoms)
    colour.try_emplace(g.id, fmt::format("#{:02x}{:02x}{:02x}", channel(g.color[0]), channel(g.color[1]), channel(g.color[2])));
  const char* legend = orientation ? "inclusion A -> B: A includes B (black arrow; those that follow from others "
                                     "left out), layering (red), interaction (blue)"
                                   : "H joint (black), O overlap (dashed grey), C contact (blue)";
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" viewBox=\"0 0 {0:.0f} {1:.0f}\" "
      "font-family=\"sans-serif\" font-size=\"11\">\n<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"22\" "
      "refY=\"5\" markerWidth=\"8\" markerHeight=\"8\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\"/></marker></defs>\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"10\" y=\"18\">mechanism graph: {2}</text>\n",
      width, height, legend);
  // Two nodes of one row are joined by an arc above it (a straight line would run through
  // the nodes between them).
  auto line = [&](NodeId a, NodeId b, const char* style) {
    if (!at.contains(a) || !at.contains(b)) return;
    if (rank[a] == rank[b]) {
      const double lift = 14 + 0.25 * std::fabs(at[a].x - at[b].x);
      svg += fmt::format("<path d=\"M{:.1f},{:.1f} Q{:.1f},{:.1f} {:.1f},{:.1f}\" fill=\"none\" {}/>\n", at[a].x, at[a].y,
                         0.5 * (at[a].x + at[b].x), at[a].y - lift, at[b].x, at[b].y, style);
      return;
    }
    svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" {}/>\n", at[a].x, at[a].y, at[b].x,
                       at[b].y, style);
  };
  // Inclusions that follow from others (the chassis includes what its parts include) are
  // left out of the drawing: the arrows read as the inclusion tree.
  std::map<NodeId, std::set<NodeId>> below;  // what each node includes, directly or not
  if (orientation) {
    std::map<NodeId, std::vector<NodeId>> children;
    for (const Rule& r : orientation->rules)
      if (r.kind == RuleKind::Include) children[r.a].push_back(r.b);
    std::function<const std::set<NodeId>&(NodeId)> reach = [&](NodeId n) -> const std::set<NodeId>& {
      if (auto it = below.find(n); it != below.end()) return it->second;
      std::set<NodeId> out;
      below[n] = {};  // (a cycle cannot occur; this only guards the recursion)
      for (const NodeId c : children[n]) {
        out.insert(c);
        const std::set<NodeId>& more = reach(c);
        out.insert(more.begin(), more.end());
      }
      return below[n] = std::move(out);
    };
    for (const NodeId n : nodes) reach(n);
  }
  auto implied = [&](const Rule& r) {
    for (const Rule& x : orientation->rules)
      if (x.kind == RuleKind::Include && x.a == r.a && x.b != r.b && below[x.b].contains(r.b)) return true;
    return false;
  };
  if (orientation) {
    for (const Rule& r : orientation->rules) {
      switch (r.kind) {
        case RuleKind::Include:
          if (!implied(r)) line(r.a, r.b, "stroke=\"black\" stroke-width=\"1.5\" marker-end=\"url(#arrow)\"");
          break;
        case RuleKind::LayerOverlap:
        case RuleKind::LayerHinge: line(r.a, r.b, "stroke=\"#d62728\" stroke-width=\"3\""); break;
        case RuleKind::Interact: line(r.a, r.b, "stroke=\"#1f5fd6\" stroke-width=\"3.5\""); break;
        case RuleKind::ShareLevel:
          line(r.a, r.b, "stroke=\"#1f5fd6\" stroke-width=\"3.5\" stroke-dasharray=\"8,3\"");
          break;
        case RuleKind::Fuse: line(r.a, r.b, "stroke=\"#555\" stroke-width=\"3\" stroke-dasharray=\"2,3\""); break;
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
        "<circle{} data-part=\"{}\" cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"12\" fill=\"{}\" stroke=\"{}\" stroke-width=\"{}\"/>\n<text "
        "x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" paint-order=\"stroke\" stroke=\"white\" stroke-width=\"3\">{}</text>\n",
        mark ? " class=\"conflict\"" : "", node_name(n), at[n].x, at[n].y, colour[n], mark ? "#e00000" : "black", mark ? 4 : 1, at[n].x,
        at[n].y + 26, node_name(n));
  }
  return svg + "</svg>\n";
}

}  // namespace mechfab
