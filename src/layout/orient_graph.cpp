// Graph orientation (paper §4.3): inclusion-first, layering on contradictions.
//
// Nodes are few (≤ a few hundred), so reachability is recomputed by depth-first search
// for each candidate orientation instead of maintaining a transitive closure: simpler, and
// far below a millisecond per edge at these sizes.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "mechfab/layout.hpp"

namespace mechfab {

std::string describe(const Rule& r) {
  switch (r.kind) {
    case RuleKind::Include: return fmt::format("{} includes {}", node_name(r.a), node_name(r.b));
    case RuleKind::LayerOverlap: return fmt::format("{} layered with {} (overlap)", node_name(r.a), node_name(r.b));
    case RuleKind::LayerHinge: return fmt::format("{} layered with {} (hinge, adjacent)", node_name(r.a), node_name(r.b));
    case RuleKind::Interact: return fmt::format("{} interacts with {}", node_name(r.a), node_name(r.b));
    case RuleKind::SameSide:
      return fmt::format("{} and {} on one side of {}", node_name(r.a), node_name(r.b), node_name(r.pivot));
  }
  return "?";
}

namespace {

using Pair = std::pair<NodeId, NodeId>;
Pair key(NodeId a, NodeId b) { return {std::min(a, b), std::max(a, b)}; }

struct Edge {
  NodeId a = 0, b = 0;
  bool hinge_set = false;  // in H (else O)
};

// A required orientation (from ⊃ to) and the observation that requires it.
struct Requirement {
  NodeId from = 0, to = 0;
  std::string why;
  std::optional<Detachment> detachment;  // dropped when its pair gets layered
};

class Orienter {
 public:
  Orienter(const Observations& o, const std::vector<PresetLayering>& preset, const std::vector<ForcedRule>& forced)
      : obs_(o) {
    for (const NodePair& c : o.contacts) contacts_.insert(key(c.a, c.b));
    std::set<Pair> h, adjacent;
    for (const NodePair& p : o.joints) {
      edges_.push_back({p.a, p.b, true});
      h.insert(key(p.a, p.b));
      adjacent.insert(key(p.a, p.b));
      if (p.a == kChassisNode && contacts_.contains(key(p.a, p.b))) rails_and_overlap_.insert(key(p.a, p.b));
    }
    for (const NodePair& p : o.overlaps)
      if (!h.contains(key(p.a, p.b))) {
        edges_.push_back({p.a, p.b, false});
        adjacent.insert(key(p.a, p.b));
        // The chassis is one node for every background geom: a part can pass over some of
        // them (another collision layer), or turn on a background hinge, and slide on or
        // rest against others. The chassis stands every background geom at every level
        // between its walls, cut only by the paths of the parts at each height, so the
        // part's own path leaves the geoms it touches where they are: inclusion keeps that
        // contact (lock, See-Saw_vs._Gears, Two_Scissor_… had no layout while a contact
        // forbade it). The joints' case is above.
        if (p.a == kChassisNode && contacts_.contains(key(p.a, p.b))) rails_and_overlap_.insert(key(p.a, p.b));
      }
    for (const NodePair& p : o.contacts) adjacent.insert(key(p.a, p.b));
    // The background wall lies behind every part: the chassis overlaps all of them.
    const bool chassis = std::any_of(adjacent.begin(), adjacent.end(), [](const Pair& p) { return p.first == kChassisNode; });
    if (chassis)
      for (const NodeId p : o.parts)
        if (!adjacent.contains(key(kChassisNode, p))) {
          edges_.push_back({kChassisNode, p, false});
          wall_.insert(key(kChassisNode, p));
        }
    for (const ForcedRule& f : forced) {
      if (f.kind == ForcedRule::Kind::Include) {
        if (!adjacent.contains(key(f.a, f.b))) {  // a forced inclusion between unrelated parts
          edges_.push_back({f.a, f.b, false});
          adjacent.insert(key(f.a, f.b));
        }
        requirements_.push_back({f.a, f.b, fmt::format("forced by {}", f.source), {}});
        forced_include_.insert(key(f.a, f.b));
        continue;
      }
      const auto it = std::find_if(edges_.begin(), edges_.end(), [&](const Edge& e) { return key(e.a, e.b) == key(f.a, f.b); });
      const bool hinge = it != edges_.end() && it->hinge_set;
      if (it == edges_.end()) edges_.push_back({f.a, f.b, false});
      layer({f.a, f.b}, hinge,
            fmt::format("forced {} by {}", f.kind == ForcedRule::Kind::Layer ? "layering" : "no inclusion", f.source));
    }
    for (const PresetLayering& l : preset) {
      const auto it = std::find_if(edges_.begin(), edges_.end(), [&](const Edge& e) { return key(e.a, e.b) == key(l.a, l.b); });
      if (it != edges_.end()) layer({l.a, l.b}, it->hinge_set, l.reason);
    }
    std::set<NodeId> all(o.parts.begin(), o.parts.end());
    all.insert(kChassisNode);
    for (const Edge& e : edges_) all.insert({e.a, e.b});
    for (const Pair& c : contacts_) all.insert({c.first, c.second});
    universe_.assign(all.begin(), all.end());
    for (std::size_t i = 0; i < universe_.size(); ++i) index_[universe_[i]] = static_cast<int>(i);
    for (const Erasure& e : o.erasures)
      requirements_.push_back({e.eraser, e.erased, fmt::format("{} erases {}", node_name(e.eraser), node_name(e.erased)), {}});
    for (const Detachment& d : o.detachments) {
      const std::string why = fmt::format("{} detaches ({}, {})", node_name(d.detacher), node_name(d.a), node_name(d.b));
      if (d.a == kChassisNode || d.b == kChassisNode) {
        // The detaching part is the most included: the axle exists on both sides of it.
        const NodeId part = d.a == kChassisNode ? d.b : d.a;
        requirements_.push_back({part, d.detacher, why, d});
        requirements_.push_back({kChassisNode, d.detacher, why, d});
      } else {
        requirements_.push_back({d.detacher, d.a, why, d});
        requirements_.push_back({d.detacher, d.b, why, d});
      }
    }
  }

  Orientation run(const Deadline& deadline) {
    Orientation out;
    for (;;) {
      const auto order = ordered_edges();
      oriented_.clear();
      bool restarted = false;
      for (const Edge& e : order) {
        if (deadline.expired()) {  // --time-limit-s: large scenes restart many times
          out.interrupted = true;
          return out;
        }
        if (removed_.contains(key(e.a, e.b))) continue;
        std::string why_not[2];
        std::optional<std::pair<NodeId, NodeId>> best;
        int best_cost = 0;
        const std::pair<NodeId, NodeId> options[2] = {{e.a, e.b}, {e.b, e.a}};
        for (int k = 0; k < 2; ++k) {
          const auto [from, to] = options[k];
          why_not[k] = reject(e, from, to);
          if (!why_not[k].empty()) continue;
          oriented_.push_back({from, to});
          const int cost = longest_sum(e.a, e.b);
          oriented_.pop_back();
          if (!best || cost < best_cost) {
            best = options[k];
            best_cost = cost;
          }
        }
        if (best) {
          oriented_.push_back(*best);
          reasons_[*best] = reason_for(e, best->first, best->second);
          free_[*best] = reasons_[*best].ends_with("free choice (shortest inclusion chains)");
          continue;
        }
        const std::string contradiction =
            fmt::format("contradiction on the {} edge {}–{}: {} ⊃ {} {}; {} ⊃ {} {}",
                        e.hinge_set ? "joint (H)" : "overlap (O)", node_name(e.a), node_name(e.b), node_name(e.a),
                        node_name(e.b), why_not[0], node_name(e.b), node_name(e.a), why_not[1]);
        // Beyond the paper, in its spirit (layering on joints makes fragile axles): when a
        // joint edge is blocked by "X detaches (Y, K)" and X–K is an overlap edge, layer X
        // with K instead; that drops the detachment and leaves the joint to inclusion.
        if (forced_include_.contains(key(e.a, e.b)))
          for (const Requirement& r : requirements_)
            if (key(r.from, r.to) == key(e.a, e.b) && r.why.starts_with("forced"))
              out.broken_forced.push_back({RuleKind::Include, r.from, r.to, "forced, but it cannot hold: " + contradiction, false});
        if (const auto alt = overlap_to_layer_instead(e)) {
          layer(*alt, false, fmt::format("layered instead of the joint {}–{} ({})", node_name(e.a), node_name(e.b),
                                         contradiction));
        } else {
          layer({e.a, e.b}, e.hinge_set, contradiction);
        }
        ++out.restarts;
        restarted = true;
        break;
      }
      if (!restarted) break;
    }
    std::set<NodeId> nodes(obs_.parts.begin(), obs_.parts.end());
    for (const auto& [from, to] : oriented_) {
      out.rules.push_back({RuleKind::Include, from, to, reasons_[{from, to}], free_[{from, to}]});
      nodes.insert(from);
      nodes.insert(to);
    }
    for (const Rule& r : layered_) {
      out.rules.push_back(r);
      nodes.insert(r.a);
      nodes.insert(r.b);
    }
    for (const NodePair& c : obs_.contacts) {
      // A part the chassis includes lies between its walls, where every background geom
      // stands: its contact with them needs no rule of its own.
      const bool between_walls = rails_and_overlap_.contains(key(c.a, c.b)) &&
                                 std::find(oriented_.begin(), oriented_.end(), std::pair{c.a, c.b}) != oriented_.end();
      if (between_walls) continue;
      out.rules.push_back({RuleKind::Interact, c.a, c.b, fmt::format("contact (C), first seen at frame {}", c.first_frame)});
      nodes.insert(c.a);
      nodes.insert(c.b);
    }
    out.nodes.assign(nodes.begin(), nodes.end());
    add_background_axle_sides(obs_, out);
    return out;
  }

 private:
  // Removes the edge, adds the layering rule (no common descendant from now on) and drops
  // the detachment constraints between the two parts.
  void layer(Pair p, bool hinge, std::string reason) {
    removed_.insert(key(p.first, p.second));
    layered_.push_back({hinge ? RuleKind::LayerHinge : RuleKind::LayerOverlap, std::min(p.first, p.second),
                        std::max(p.first, p.second), std::move(reason), false});
    const NodeId x = p.first, y = p.second;
    std::erase_if(requirements_, [&](const Requirement& r) {
      return r.detachment && ((r.detachment->detacher == x && (r.detachment->a == y || r.detachment->b == y)) ||
                              (r.detachment->detacher == y && (r.detachment->a == x || r.detachment->b == x)));
    });
  }

  // For a blocked edge: a pair (detacher, other part of the detached joint) whose layering
  // would lift a detachment requirement that blocks one orientation of the edge. Layered,
  // the detacher lies on other levels than the joint's part, so it cuts the pin only on one
  // side of it, and the includer holds the pin on the other. Not for a pair joined by a
  // hinge (that is the joint layering this avoids) or in contact (they must share a level).
  std::optional<Pair> overlap_to_layer_instead(const Edge& e) const {
    for (const Requirement& r : requirements_) {
      if (!r.detachment || key(r.from, r.to) != key(e.a, e.b)) continue;
      const Detachment& d = *r.detachment;
      const NodeId other = d.a == e.a || d.a == e.b ? d.b : d.a;
      if (other == e.a || other == e.b || other == kChassisNode) continue;
      const Pair p = key(d.detacher, other);
      const bool hinged = std::any_of(edges_.begin(), edges_.end(), [&](const Edge& x) { return x.hinge_set && key(x.a, x.b) == p; });
      if (!hinged && !contacts_.contains(p) && !removed_.contains(p) && !forced_include_.contains(p))
        return Pair{d.detacher, other};
    }
    return std::nullopt;
  }

  // Chassis edges first, then H with a constraint, H without, O with, O without.
  std::vector<Edge> ordered_edges() const {
    std::set<Pair> with_constraint;
    for (const Requirement& r : requirements_) with_constraint.insert(key(r.from, r.to));
    auto constrained = [&](const Edge& e) { return with_constraint.contains(key(e.a, e.b)); };
    auto group = [&](const Edge& e) {
      if (e.a == kChassisNode || e.b == kChassisNode) return 0;
      return (e.hinge_set ? 1 : 3) + (constrained(e) ? 0 : 1);
    };
    std::vector<Edge> out = edges_;
    std::stable_sort(out.begin(), out.end(), [&](const Edge& x, const Edge& y) {
      const int gx = group(x), gy = group(y);
      return gx != gy ? gx < gy : key(x.a, x.b) < key(y.a, y.b);
    });
    return out;
  }

  // L(a) + L(b): longest inclusion paths from a and from b in the oriented graph.
  int longest_sum(NodeId a, NodeId b) const {
    const auto kids = children();
    std::vector<int> memo(universe_.size(), -1);
    std::function<int(int)> go = [&](int x) -> int {
      int& m = memo[static_cast<std::size_t>(x)];
      if (m >= 0) return m;
      m = 0;  // the graph is acyclic; this only guards against surprises
      int best = 0;
      for (const int c : kids[static_cast<std::size_t>(x)]) best = std::max(best, 1 + go(c));
      return m = best;
    };
    return go(idx(a)) + go(idx(b));
  }

  // Why `from ⊃ to` is not possible now ("" when it is).
  std::string reject(const Edge& e, NodeId from, NodeId to) {
    if (to == kChassisNode) return "(the chassis includes everything)";
    for (const Requirement& r : requirements_)
      if (r.from == to && r.to == from) return fmt::format("(contradicts '{}')", r.why);
    oriented_.push_back({from, to});
    const std::string why = violation();
    oriented_.pop_back();
    (void)e;
    return why;
  }

  // Checks the tentative orientation: no cycle, no inclusion path between interacting
  // parts, no common descendant (following C edges) for a layered pair.
  // Dense indices for bitset reachability (nodes are few: parts + chassis).
  int idx(NodeId n) const { return index_.at(n); }

  std::vector<std::vector<int>> children() const {
    std::vector<std::vector<int>> kids(universe_.size());
    for (const auto& [from, to] : oriented_) kids[static_cast<std::size_t>(idx(from))].push_back(idx(to));
    return kids;
  }

  // Checks the tentative orientation (the last oriented edge): no cycle, no inclusion path
  // between interacting parts, no common descendant (following C edges) for a layered pair.
  // Descendant sets are bitsets computed once per check in post-order.
  std::string violation() const {
    const std::size_t n = universe_.size(), w = (n + 63) / 64;
    const auto kids = children();
    {
      const auto [from, to] = oriented_.back();
      if (from == to) return "(would make an inclusion cycle)";
      std::vector<char> seen(n, 0);
      std::vector<int> stack{idx(to)};
      while (!stack.empty()) {  // only the tentative edge can close a cycle
        const int x = stack.back();
        stack.pop_back();
        if (x == idx(from)) return "(would make an inclusion cycle)";
        for (const int c : kids[static_cast<std::size_t>(x)])
          if (!seen[static_cast<std::size_t>(c)]) {
            seen[static_cast<std::size_t>(c)] = 1;
            stack.push_back(c);
          }
      }
    }
    std::vector<std::uint64_t> desc(n * w, 0);
    auto bits = [&](int i) { return desc.data() + static_cast<std::size_t>(i) * w; };
    auto has = [&](int i, int j) { return (bits(i)[j / 64] >> (j % 64)) & 1u; };
    {
      std::vector<char> state(n, 0);  // 0 new, 1 open, 2 done
      for (std::size_t root = 0; root < n; ++root) {
        if (state[root]) continue;
        std::vector<std::pair<int, std::size_t>> stack{{static_cast<int>(root), 0}};
        state[root] = 1;
        while (!stack.empty()) {
          auto& [x, k] = stack.back();
          const auto& ks = kids[static_cast<std::size_t>(x)];
          if (k < ks.size()) {
            const int c = ks[k++];
            if (!state[static_cast<std::size_t>(c)]) {
              state[static_cast<std::size_t>(c)] = 1;
              stack.push_back({c, 0});
            }
            continue;
          }
          for (const int c : ks) {
            bits(x)[c / 64] |= std::uint64_t{1} << (c % 64);
            for (std::size_t word = 0; word < w; ++word) bits(x)[word] |= bits(c)[word];
          }
          state[static_cast<std::size_t>(x)] = 2;
          stack.pop_back();
        }
      }
    }
    for (const Pair& c : contacts_)
      if (!rails_and_overlap_.contains(c) && (has(idx(c.first), idx(c.second)) || has(idx(c.second), idx(c.first))))
        return fmt::format("(would put interacting {} and {} on one inclusion path)", node_name(c.first),
                           node_name(c.second));
    for (const Rule& l : layered_) {
      const int a = idx(l.a), b = idx(l.b);
      if (has(a, b) || has(b, a)) return fmt::format("(would nest layered {} and {})", node_name(l.a), node_name(l.b));
      for (std::size_t word = 0; word < w; ++word)
        if (const std::uint64_t common = bits(a)[word] & bits(b)[word]; common != 0)
          return fmt::format("(would give layered {} and {} the common descendant {})", node_name(l.a), node_name(l.b),
                             node_name(universe_[word * 64 + static_cast<std::size_t>(std::countr_zero(common))]));
      auto in_p = [&](NodeId u) { return u == l.a || has(a, idx(u)); };
      auto in_q = [&](NodeId v) { return v == l.b || has(b, idx(v)); };
      for (const Pair& c : contacts_) {
        if (key(c.first, c.second) == key(l.a, l.b)) continue;
        if ((in_p(c.first) && in_q(c.second)) || (in_p(c.second) && in_q(c.first)))
          return fmt::format("(layered {} and {} would include interacting {} and {})", node_name(l.a), node_name(l.b),
                             node_name(c.first), node_name(c.second));
      }
    }
    // Hinge layering puts two parts on adjacent levels: if one of them is strictly inside a
    // part P, the other reaches into P's levels, so it cannot also be layered with P.
    for (const Rule& hl : layered_) {
      if (hl.kind != RuleKind::LayerHinge) continue;
      for (const auto& [u, v] : {std::pair{hl.a, hl.b}, std::pair{hl.b, hl.a}})
        for (const Rule& l : layered_) {
          if (&l == &hl || (l.a != v && l.b != v)) continue;
          const NodeId p = l.a == v ? l.b : l.a;
          if (has(idx(p), idx(u)))
            return fmt::format("(would put {} inside {}, which {} is layered with while adjacent to {})", node_name(u),
                               node_name(p), node_name(v), node_name(u));
        }
    }
    return "";
  }

  std::string reason_for(const Edge& e, NodeId from, NodeId to) const {
    const std::string edge =
        wall_.contains(key(e.a, e.b))
            ? fmt::format("chassis wall behind {}", node_name(e.a == kChassisNode ? e.b : e.a))
            : fmt::format("{} edge {}–{}", e.hinge_set ? "joint (H)" : "overlap (O)", node_name(e.a), node_name(e.b));
    for (const Requirement& r : requirements_)
      if (r.from == from && r.to == to) return fmt::format("{}, oriented by '{}'", edge, r.why);
    if (from == kChassisNode) return edge + ", the chassis includes everything";
    return edge + ", free choice (shortest inclusion chains)";
  }

  const Observations& obs_;
  std::set<Pair> contacts_;
  std::vector<Edge> edges_;
  std::vector<Requirement> requirements_;
  std::set<Pair> removed_;
  std::vector<Rule> layered_;
  std::vector<std::pair<NodeId, NodeId>> oriented_;
  std::map<std::pair<NodeId, NodeId>, std::string> reasons_;
  std::map<std::pair<NodeId, NodeId>, bool> free_;
  std::set<Pair> wall_;  // implicit chassis O edges
  std::set<Pair> rails_and_overlap_;  // chassis–part pairs in C and in O or H (see the constructor)
  std::set<Pair> forced_include_;
  std::vector<NodeId> universe_;
  std::map<NodeId, int> index_;
};

}  // namespace

Orientation orient_graph(const Observations& observations, const std::vector<PresetLayering>& preset,
                         const std::vector<ForcedRule>& forced, const Deadline& deadline) {
  return Orienter(observations, preset, forced).run(deadline);
}

void add_background_axle_sides(const Observations& observations, Orientation& o) {
  std::set<Pair> layered;
  for (const Rule& r : o.rules)
    if (r.kind == RuleKind::LayerOverlap || r.kind == RuleKind::LayerHinge) layered.insert(key(r.a, r.b));
  std::map<NodeId, std::vector<NodeId>> crossers;  // part on a background hinge -> layered detachers
  for (const Detachment& d : observations.detachments) {
    if (d.a != kChassisNode && d.b != kChassisNode) continue;
    const NodeId part = d.a == kChassisNode ? d.b : d.a;
    if (!layered.contains(key(part, d.detacher))) continue;
    auto& v = crossers[part];
    if (std::find(v.begin(), v.end(), d.detacher) == v.end()) v.push_back(d.detacher);
  }
  for (auto& [part, v] : crossers) {
    std::sort(v.begin(), v.end());
    for (std::size_t k = 1; k < v.size(); ++k)
      o.rules.push_back({RuleKind::SameSide, v[0], v[k],
                         fmt::format("{} and {} cross the background hinge of {} and are layered with it: on one side "
                                     "of it, so that the chassis axle reaches {} from the other",
                                     node_name(v[0]), node_name(v[k]), node_name(part), node_name(part)),
                         false, part});
  }
}

HingeSupport hinge_support(const Observations& observations, const Orientation& orientation) {
  std::set<Pair> hinged;
  for (const Axle& axle : observations.axles) {
    if (axle.fixed) continue;
    for (std::size_t i = 0; i < axle.nodes.size(); ++i)
      for (std::size_t j = i + 1; j < axle.nodes.size(); ++j) hinged.insert(key(axle.nodes[i], axle.nodes[j]));
  }
  HingeSupport out;
  for (const NodePair& h : observations.joints) {
    if (!hinged.contains(key(h.a, h.b))) continue;
    ++out.total;
    const bool included = std::any_of(orientation.rules.begin(), orientation.rules.end(), [&](const Rule& r) {
      return r.kind == RuleKind::Include && key(r.a, r.b) == key(h.a, h.b);
    });
    out.both_sides += included;
  }
  return out;
}

}  // namespace mechfab
