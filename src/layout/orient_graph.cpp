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
    case RuleKind::ShareLevel: return fmt::format("{} shares a level with {}", node_name(r.a), node_name(r.b));
    case RuleKind::SameSide:
      return fmt::format("{} and {} on one side of {}", node_name(r.a), node_name(r.b), node_name(r.pivot));
    case RuleKind::Below: return fmt::format("{} below {}", node_name(r.a), node_name(r.b));
    case RuleKind::Fuse: return fmt::format("{} fused with {} (one rigid body)", node_name(r.a), node_name(r.b));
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
    for (const NodePair& r : o.rigid) rigid_.insert(key(r.a, r.b));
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
        // A forced inclusion between parts with no edge (unrelated, or in contact only).
        if (std::none_of(edges_.begin(), edges_.end(), [&](const Edge& e) { return key(e.a, e.b) == key(f.a, f.b); })) {
          edges_.push_back({f.a, f.b, false});
          adjacent.insert(key(f.a, f.b));
        }
        // The chassis holding a part it touches between its walls keeps the contact (above).
        if (f.a == kChassisNode && contacts_.contains(key(f.a, f.b))) rails_and_overlap_.insert(key(f.a, f.b));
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
      if (it == edges_.end()) continue;
      if (rigid_.contains(key(l.a, l.b))) fuse({l.a, l.b}, l.reason);
      else layer({l.a, l.b}, it->hinge_set, l.reason);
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
    build_index_caches();
    reset_orientation();
    auto order = ordered_edges();
    std::size_t i = 0;
    while (i < order.size()) {
      if (deadline.expired()) {  // --time-limit-s: large scenes meet many contradictions
        out.interrupted = true;
        return out;
      }
      const Edge e = order[i];
      if (removed_.contains(key(e.a, e.b))) {
        ++i;
        continue;
      }
      std::string why_not[2];
      std::optional<std::pair<NodeId, NodeId>> best;
      int best_cost = 0;
      const std::pair<NodeId, NodeId> options[2] = {{e.a, e.b}, {e.b, e.a}};
      for (int k = 0; k < 2; ++k) {
        const auto [from, to] = options[k];
        why_not[k] = reject(from, to);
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
        commit(*best);
        reasons_[*best] = reason_for(e, best->first, best->second);
        free_[*best] = reasons_[*best].ends_with("free choice (shortest inclusion chains)");
        ++i;
        continue;
      }
      const std::string contradiction =
          fmt::format("contradiction on the {} edge {}–{}: {} ⊃ {} {}; {} ⊃ {} {}",
                      e.hinge_set ? "joint (H)" : "overlap (O)", node_name(e.a), node_name(e.b), node_name(e.a),
                      node_name(e.b), why_not[0], node_name(e.b), node_name(e.a), why_not[1]);
      // Rigid partners need no inclusion: on common or adjacent levels they print as one
      // solid. The fusion constrains no other pair, so the walk goes on without a restart.
      if (rigid_.contains(key(e.a, e.b)) && !forced_include_.contains(key(e.a, e.b))) {
        fuse({e.a, e.b}, contradiction);
        ++i;
        continue;
      }
      // Beyond the paper, in its spirit (layering on joints makes fragile axles): when a
      // joint edge is blocked by "X detaches (Y, K)" and X–K is an overlap edge, layer X
      // with K instead; that drops the detachment and leaves the joint to inclusion.
      if (forced_include_.contains(key(e.a, e.b)))
        for (const Requirement& r : requirements_)
          if (key(r.from, r.to) == key(e.a, e.b) && r.why.starts_with("forced"))
            out.broken_forced.push_back({RuleKind::Include, r.from, r.to, "forced, but it cannot hold: " + contradiction, false});
      std::set<Pair> changed;
      if (const auto alt = overlap_to_layer_instead(e)) {
        changed = layer(*alt, false, fmt::format("layered instead of the joint {}–{} ({})", node_name(e.a),
                                                 node_name(e.b), contradiction));
      } else {
        changed = layer({e.a, e.b}, e.hinge_set, contradiction);
      }
      ++out.restarts;
      // The paper restarts the orientation from scratch. Restarting walks the same edges in
      // the same order and makes the same choices for as long as the walk so far is left
      // valid by the new layering and holds none of the pairs it changed (every check is
      // monotone in the inclusions), so the walk goes back only that far: the same result,
      // without re-orienting hundreds of edges after each contradiction (Trebuchet: 221
      // parts, 1201 overlaps; gun: 2960 detachments).
      rewind(changed);
      order = ordered_edges();
      std::vector<Pair> kept;  // sorted
      kept.reserve(oriented_.size());
      for (const auto& [from, to] : oriented_) kept.push_back(key(from, to));
      std::sort(kept.begin(), kept.end());
      i = 0;
      while (i < order.size() && (removed_.contains(key(order[i].a, order[i].b)) ||
                                  std::binary_search(kept.begin(), kept.end(), key(order[i].a, order[i].b))))
        ++i;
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
    for (const Rule& r : fused_) {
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
  // Removes the edge of rigid partners and fuses them instead (RuleKind::Fuse).
  void fuse(Pair p, std::string reason) {
    removed_.insert(key(p.first, p.second));
    fused_.push_back({RuleKind::Fuse, std::min(p.first, p.second), std::max(p.first, p.second),
                      "one rigid body, printed as one solid on common or adjacent levels: " + std::move(reason), false});
  }

  // Removes the edge, adds the layering rule (no common descendant from now on) and drops
  // the detachment constraints between the two parts.
  // Returns the pairs it changed: the layered one and those that lost a requirement.
  std::set<Pair> layer(Pair p, bool hinge, std::string reason) {
    removed_.insert(key(p.first, p.second));
    layered_.push_back({hinge ? RuleKind::LayerHinge : RuleKind::LayerOverlap, std::min(p.first, p.second),
                        std::max(p.first, p.second), std::move(reason), false});
    if (n_ != 0) cache_layering(layered_.size() - 1);  // (before the index exists, run() caches them all)
    const NodeId x = p.first, y = p.second;
    std::set<Pair> changed{key(x, y)};
    std::erase_if(requirements_, [&](const Requirement& r) {
      const bool dropped =
          r.detachment && ((r.detachment->detacher == x && (r.detachment->a == y || r.detachment->b == y)) ||
                           (r.detachment->detacher == y && (r.detachment->a == x || r.detachment->b == x)));
      if (dropped) changed.insert(key(r.from, r.to));
      return dropped;
    });
    return changed;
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
    std::vector<Pair> with_constraint;  // sorted: built once per restart, looked up per edge
    with_constraint.reserve(requirements_.size());
    for (const Requirement& r : requirements_) with_constraint.push_back(key(r.from, r.to));
    std::sort(with_constraint.begin(), with_constraint.end());
    auto constrained = [&](const Edge& e) {
      return std::binary_search(with_constraint.begin(), with_constraint.end(), key(e.a, e.b));
    };
    auto group = [&](const Edge& e) {
      if (e.a == kChassisNode || e.b == kChassisNode) return 0;
      return (e.hinge_set ? 1 : 3) + (constrained(e) ? 0 : 1);
    };
    // Each edge's group looked up once (the sort would look it up per comparison).
    std::vector<std::pair<int, std::size_t>> by;  // (group, index in edges_)
    by.reserve(edges_.size());
    for (std::size_t k = 0; k < edges_.size(); ++k) by.push_back({group(edges_[k]), k});
    std::stable_sort(by.begin(), by.end(), [&](const auto& x, const auto& y) {
      const Edge &ex = edges_[x.second], &ey = edges_[y.second];
      return x.first != y.first ? x.first < y.first : key(ex.a, ex.b) < key(ey.a, ey.b);
    });
    std::vector<Edge> out;
    out.reserve(edges_.size());
    for (const auto& [g, k] : by) out.push_back(edges_[k]);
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
  std::string reject(NodeId from, NodeId to) const {
    if (to == kChassisNode) return "(the chassis includes everything)";
    for (const Requirement& r : requirements_)
      if (r.from == to && r.to == from) return fmt::format("(contradicts '{}')", r.why);
    return violation_if_added(from, to);
  }

  // Dense indices for bitset reachability (nodes are few: parts + chassis).
  int idx(NodeId n) const { return index_.at(n); }

  std::vector<std::vector<int>> children() const {
    std::vector<std::vector<int>> kids(universe_.size());
    for (const auto& [from, to] : oriented_) kids[static_cast<std::size_t>(idx(from))].push_back(idx(to));
    return kids;
  }

  // Descendant sets: one row of w_ words per node.
  std::uint64_t* row(std::vector<std::uint64_t>& d, int i) const { return d.data() + static_cast<std::size_t>(i) * w_; }
  const std::uint64_t* row(const std::vector<std::uint64_t>& d, int i) const {
    return d.data() + static_cast<std::size_t>(i) * w_;
  }
  bool has(const std::vector<std::uint64_t>& d, int i, int j) const { return (row(d, i)[j / 64] >> (j % 64)) & 1u; }

  void build_index_caches() {
    n_ = universe_.size();
    w_ = (n_ + 63) / 64;
    contact_idx_.clear();
    touching_.assign(n_ * w_, 0);
    for (const Pair& c : contacts_) {
      const int a = idx(c.first), b = idx(c.second);
      contact_idx_.push_back({a, b, rails_and_overlap_.contains(c), c});
      row(touching_, a)[b / 64] |= std::uint64_t{1} << (b % 64);
      row(touching_, b)[a / 64] |= std::uint64_t{1} << (a % 64);
    }
    rebuild_layer_caches();
  }

  // The index caches of layered_: its pairs, and the hinge checks, grouped by hinge layering
  // and side (u, v) in layered_'s order, each group's checks in layered_'s order.
  void rebuild_layer_caches() {
    if (n_ == 0) return;  // layerings forced before the index exists are cached by run()
    layered_idx_.clear();
    hinge_groups_.clear();
    for (std::size_t k = 0; k < layered_.size(); ++k) cache_layering(k);
  }
  // Adds layered_[k], the last one cached so far + 1, to the caches: the same caches as a
  // rebuild, at the cost of one pass over layered_ (gun.phz: 1368 layerings, 234 by hinge).
  void cache_layering(std::size_t k) {
    const Rule& nl = layered_[k];
    layered_idx_.push_back({idx(nl.a), idx(nl.b)});
    for (HingeGroup& g : hinge_groups_)
      if (nl.a == g.v || nl.b == g.v) {
        const NodeId p = nl.a == g.v ? nl.b : nl.a;
        g.checks.push_back({idx(p), idx(g.u), g.u, g.v, p});
      }
    if (nl.kind != RuleKind::LayerHinge) return;
    for (const auto& [u, v] : {std::pair{nl.a, nl.b}, std::pair{nl.b, nl.a}}) {
      HingeGroup g{u, v, {}};
      for (std::size_t j = 0; j <= k; ++j) {
        const Rule& l = layered_[j];
        if (j == k || (l.a != v && l.b != v)) continue;
        const NodeId p = l.a == v ? l.b : l.a;
        g.checks.push_back({idx(p), idx(u), u, v, p});
      }
      hinge_groups_.push_back(std::move(g));
    }
  }

  void reset_orientation() {
    oriented_.clear();
    desc_.assign(n_ * w_, 0);
  }

  // The descendant rows after adding from ⊃ to (the graph stays acyclic): every ancestor
  // of `from`, and `from`, gains `to` and its descendants. `changed` marks the rows that grew.
  void add_edge(std::vector<std::uint64_t>& d, int f, int t, std::vector<char>* changed) const {
    std::vector<std::uint64_t> gain(row(d, t), row(d, t) + w_);
    gain[static_cast<std::size_t>(t / 64)] |= std::uint64_t{1} << (t % 64);
    for (std::size_t x = 0; x < n_; ++x) {
      const int xi = static_cast<int>(x);
      if (xi != f && !has(d, xi, f)) continue;
      std::uint64_t* r = row(d, xi);
      bool grew = false;
      for (std::size_t k = 0; k < w_; ++k) {
        grew |= (gain[k] & ~r[k]) != 0;
        r[k] |= gain[k];
      }
      if (changed && grew) (*changed)[x] = 1;
    }
  }

  void commit(std::pair<NodeId, NodeId> edge) {
    oriented_.push_back(edge);
    add_edge(desc_, idx(edge.first), idx(edge.second), nullptr);
  }

  // The walk made of the first m inclusions of `walk`.
  void truncate(const std::vector<std::pair<NodeId, NodeId>>& walk, std::size_t m) {
    oriented_.assign(walk.begin(), walk.begin() + static_cast<std::ptrdiff_t>(m));
    desc_.assign(n_ * w_, 0);
    for (const auto& [from, to] : oriented_) add_edge(desc_, idx(from), idx(to), nullptr);
  }

  // The first violation, in a fixed order of checks, of the committed inclusions plus
  // from ⊃ to: no cycle, no inclusion path between interacting parts, no common descendant
  // (following C edges) for a layered pair. The committed inclusions violate nothing, so
  // only the checks that read a grown descendant row can fail.
  std::string violation_if_added(NodeId from, NodeId to) const {
    const int f = idx(from), t = idx(to);
    if (f == t || has(desc_, t, f)) return "(would make an inclusion cycle)";
    std::vector<std::uint64_t> d = desc_;
    std::vector<char> changed(n_, 0);
    add_edge(d, f, t, &changed);
    return violation_in(d, &changed);
  }

  // The same checks over descendant rows `d`: all of them, or only those reading a row
  // marked in `changed`.
  std::string violation_in(const std::vector<std::uint64_t>& d, const std::vector<char>* changed) const {
    auto grew = [&](int i) { return !changed || (*changed)[static_cast<std::size_t>(i)]; };
    for (const ContactIdx& c : contact_idx_)
      if (!c.rails && (grew(c.a) || grew(c.b)) && (has(d, c.a, c.b) || has(d, c.b, c.a)))
        return fmt::format("(would put interacting {} and {} on one inclusion path)", node_name(c.pair.first),
                           node_name(c.pair.second));
    std::vector<std::uint64_t> p(w_), q(w_);
    for (std::size_t li = 0; li < layered_.size(); ++li) {
      const Rule& l = layered_[li];
      const auto [a, b] = layered_idx_[li];
      if (!grew(a) && !grew(b)) continue;
      if (has(d, a, b) || has(d, b, a)) return fmt::format("(would nest layered {} and {})", node_name(l.a), node_name(l.b));
      for (std::size_t word = 0; word < w_; ++word)
        if (const std::uint64_t common = row(d, a)[word] & row(d, b)[word]; common != 0)
          return fmt::format("(would give layered {} and {} the common descendant {})", node_name(l.a), node_name(l.b),
                             node_name(universe_[word * 64 + static_cast<std::size_t>(std::countr_zero(common))]));
      // P = a and its descendants, Q = b and its: is there a contact from P into Q?
      std::copy(row(d, a), row(d, a) + w_, p.begin());
      std::copy(row(d, b), row(d, b) + w_, q.begin());
      p[static_cast<std::size_t>(a / 64)] |= std::uint64_t{1} << (a % 64);
      q[static_cast<std::size_t>(b / 64)] |= std::uint64_t{1} << (b % 64);
      bool maybe = false;
      for (std::size_t u = 0; u < n_ && !maybe; ++u) {
        if (!((p[u / 64] >> (u % 64)) & 1u)) continue;
        const std::uint64_t* tu = row(touching_, static_cast<int>(u));
        for (std::size_t k = 0; k < w_ && !maybe; ++k) maybe = (tu[k] & q[k]) != 0;
      }
      if (!maybe) continue;
      auto in = [](const std::vector<std::uint64_t>& s, int i) { return (s[static_cast<std::size_t>(i / 64)] >> (i % 64)) & 1u; };
      for (const ContactIdx& c : contact_idx_) {
        if (c.pair == key(l.a, l.b)) continue;
        if ((in(p, c.a) && in(q, c.b)) || (in(p, c.b) && in(q, c.a)))
          return fmt::format("(layered {} and {} would include interacting {} and {})", node_name(l.a), node_name(l.b),
                             node_name(c.pair.first), node_name(c.pair.second));
      }
    }
    // Hinge layering puts two parts on adjacent levels: if one of them is strictly inside a
    // part P, the other reaches into P's levels, so it cannot also be layered with P.
    for (const HingeGroup& g : hinge_groups_)
      for (const HingeCheck& h : g.checks)
        if (grew(h.p) && has(d, h.p, h.u))
          return fmt::format("(would put {} inside {}, which {} is layered with while adjacent to {})",
                             node_name(h.u_node), node_name(h.p_node), node_name(h.v_node), node_name(h.u_node));
    return "";
  }

  // After a layering: keeps the longest start of the walk that a restart would make again,
  // choice for choice (run() then goes on from the first edge the walk has not decided).
  // Layering only drops requirements, so an edge's group can only move it later in the
  // order: the edges before the first undecided one stay the same. A restart could choose
  // otherwise at the first inclusion whose pair is the layered one or lost a requirement
  // (its choice, its reason or its place may change), and past the point where the kept
  // inclusions break the new layering (validity is monotone in the walk's length: binary
  // search).
  void rewind(const std::set<Pair>& changed) {
    std::size_t m = oriented_.size();
    for (std::size_t j = 0; j < oriented_.size(); ++j)
      if (changed.contains(key(oriented_[j].first, oriented_[j].second))) {
        m = j;
        break;
      }
    const std::vector<std::pair<NodeId, NodeId>> walk = oriented_;
    if (m < walk.size()) truncate(walk, m);
    if (violation_in(desc_, nullptr).empty()) return;
    std::size_t lo = 0, hi = m;  // the longest valid walk has lo inclusions
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo + 1) / 2;
      truncate(walk, mid);
      if (violation_in(desc_, nullptr).empty()) lo = mid;
      else hi = mid - 1;
    }
    truncate(walk, lo);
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
  std::vector<Rule> fused_;             // rigid partners' edges (fuse())
  std::set<Pair> rigid_;                // Observations::rigid
  std::vector<std::pair<NodeId, NodeId>> oriented_;
  std::map<std::pair<NodeId, NodeId>, std::string> reasons_;
  std::map<std::pair<NodeId, NodeId>, bool> free_;
  std::set<Pair> wall_;  // implicit chassis O edges
  std::set<Pair> rails_and_overlap_;  // chassis–part pairs in C and in O or H (see the constructor)
  std::set<Pair> forced_include_;
  std::vector<NodeId> universe_;
  std::map<NodeId, int> index_;
  // Dense caches of the above for the checks (built by run()).
  struct ContactIdx {
    int a = 0, b = 0;
    bool rails = false;  // in rails_and_overlap_
    Pair pair;
  };
  struct HingeCheck {  // u must not be inside p (see violation_in)
    int p = 0, u = 0;
    NodeId u_node = 0, v_node = 0, p_node = 0;
  };
  std::size_t n_ = 0, w_ = 0;
  std::vector<ContactIdx> contact_idx_;          // contacts_, in its order
  std::vector<std::uint64_t> touching_;          // contact adjacency rows
  std::vector<std::pair<int, int>> layered_idx_;  // layered_, in its order
  struct HingeGroup {  // the checks of one hinge layering's side: u adjacent to v
    NodeId u = 0, v = 0;
    std::vector<HingeCheck> checks;
  };
  std::vector<HingeGroup> hinge_groups_;
  std::vector<std::uint64_t> desc_;  // descendants in the committed orientation
};

}  // namespace

Orientation orient_graph(const Observations& observations, const std::vector<PresetLayering>& preset,
                         const std::vector<ForcedRule>& forced, const Deadline& deadline) {
  return Orienter(observations, preset, forced).run(deadline);
}

std::vector<NodeId> pivot_crossers(const Observations& observations, NodeId part) {
  std::vector<NodeId> out;
  for (const Detachment& d : observations.detachments)
    if ((d.a == kChassisNode && d.b == part) || (d.b == kChassisNode && d.a == part))
      if (std::find(out.begin(), out.end(), d.detacher) == out.end()) out.push_back(d.detacher);
  std::sort(out.begin(), out.end());
  return out;
}

void add_background_axle_sides(const Observations& observations, Orientation& o) {
  std::set<Pair> layered;
  for (const Rule& r : o.rules)
    if (r.kind == RuleKind::LayerOverlap || r.kind == RuleKind::LayerHinge) layered.insert(key(r.a, r.b));
  std::set<NodeId> pivoted;  // parts on a background hinge that some path crosses
  for (const Detachment& d : observations.detachments)
    if (d.a == kChassisNode || d.b == kChassisNode) pivoted.insert(d.a == kChassisNode ? d.b : d.a);
  for (const NodeId part : pivoted) {
    std::vector<NodeId> v = pivot_crossers(observations, part);  // those layered with it
    std::erase_if(v, [&](NodeId d) { return !layered.contains(key(part, d)); });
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
