// Z3 adapter: the only file that includes <z3++.h>.
//
// Z3 is used as a plain SMT solver in a bound-tightening loop (objective ≤ best − 1 until
// unsatisfiable): each answer is a model Z3 found, re-checked by check_layout, and the
// optimum is proven by the final unsat. Z3's own `optimize` engine was avoided: it returned
// a wrong optimum on one such instance (issue 4). Each rule has a tracking literal so that
// an infeasible problem yields an unsat core, minimised by deletion filtering.
#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include <fmt/format.h>
#include <z3++.h>

#include "mechfab/layout.hpp"

namespace mechfab {
namespace {

using Clock = std::chrono::steady_clock;

// Σ over nodes of 2 × (longest inclusion chain below it): each strict inclusion adds one
// level on each side.
long inclusion_lower_bound(const std::vector<const Rule*>& rules, const std::vector<NodeId>& nodes) {
  std::map<NodeId, int> memo;
  std::function<int(NodeId)> depth = [&](NodeId n) -> int {
    if (auto it = memo.find(n); it != memo.end()) return it->second;
    memo[n] = 0;
    int best = 0;
    for (const Rule* r : rules)
      if (r->kind == RuleKind::Include && r->a == n) best = std::max(best, 1 + depth(r->b));
    return memo[n] = best;
  };
  long lb = 0;
  for (const NodeId n : nodes) lb += 2L * depth(n);
  return lb;
}

class ComponentSolver {
 public:
  // `bisect`: the optimum is searched by halving [inclusion bound, first answer] rather than
  // by tightening one level at a time (the held groups, whose first answers can be far off).
  // A Z3 context takes tens of milliseconds to make: the solvers of one depth problem share one.
  ComponentSolver(z3::context& ctx, const std::vector<NodeId>& nodes, std::vector<const Rule*> rules, int top,
                  bool bisect = false)
      : nodes_(nodes), rules_(std::move(rules)), bisect_(bisect), ctx_(ctx),
        solver_(bisect ? z3::solver(ctx_, z3::solver::simple()) : z3::solver(ctx_)), objective_(ctx_.int_val(0)),
        tracks_(ctx_) {
    for (const NodeId n : nodes_) {
      const z3::expr l = ctx_.int_const(fmt::format("l_{}", n).c_str());
      const z3::expr h = ctx_.int_const(fmt::format("h_{}", n).c_str());
      l_.emplace(n, l);
      h_.emplace(n, h);
      solver_.add(l >= 0 && l <= h && h <= top);
      bounds_.push_back(l >= 0 && l <= h && h <= top);
      objective_ = objective_ + (h - l);
    }
    for (std::size_t k = 0; k < rules_.size(); ++k) {
      const Rule& r = *rules_[k];
      const z3::expr la = l_.at(r.a), ha = h_.at(r.a), lb = l_.at(r.b), hb = h_.at(r.b);
      z3::expr c(ctx_);
      switch (r.kind) {
        case RuleKind::Include: c = la < lb && ha > hb; break;
        case RuleKind::LayerOverlap: c = la > hb + 1 || lb > ha + 1; break;
        case RuleKind::LayerHinge: c = la == hb + 1 || lb == ha + 1; break;
        case RuleKind::Interact: c = la == lb || la == hb || ha == lb || ha == hb; break;
        case RuleKind::ShareLevel: c = la <= hb && lb <= ha; break;
        case RuleKind::Below: c = ha < lb; break;
        case RuleKind::Fuse: c = la <= hb + 1 && lb <= ha + 1; break;
        case RuleKind::SameSide: {
          const z3::expr lp = l_.at(r.pivot), hp = h_.at(r.pivot);
          c = (ha < lp && hb < lp) || (la > hp && lb > hp);
          break;
        }
      }
      const z3::expr t = ctx_.bool_const(fmt::format("rule_{}", k).c_str());
      solver_.add(z3::implies(t, c));
      tracks_.push_back(t);
      rule_exprs_.push_back(c);
    }
  }

  // Returns the best intervals found; `optimal` tells whether the optimum was proven.
  Result<void> solve(double deadline_s, Clock::time_point start, bool first_answer, bool explain, Layout& out,
                     bool& infeasible) {
    Answer a = optimise(deadline_s, start, first_answer, explain);
    infeasible = a.infeasible;
    if (infeasible) return {};
    if (!a.best) return make_error(ErrorCode::TimeLimit, "the depth solver found no answer within its time limit");
    for (const auto& [n, i] : *a.best) out.intervals[n] = i;
    out.objective += a.value;
    out.bound += a.proven ? a.value : inclusion_lower_bound(rules_, nodes_);
    if (!a.proven) out.status = LayoutStatus::Feasible;
    return {};
  }

  struct Answer {
    std::optional<std::map<NodeId, Interval>> best;
    long value = 0;
    bool proven = false, infeasible = false;
  };
  // The best answer with every node on levels lo..hi; the solver is left as it was.
  Answer optimise_within(int lo, int hi, double deadline_s, Clock::time_point start) {
    solver_.push();
    for (const NodeId n : nodes_) solver_.add(l_.at(n) >= lo && h_.at(n) <= hi);
    Answer a = optimise(deadline_s, start, false, false);
    solver_.pop();
    return a;
  }

  std::vector<const Rule*> conflict() const { return conflict_; }

 private:
  // The bound-tightening loop: models of ever smaller objective until unsat (proven) or the
  // time runs out; the unsat core of a problem with no answer when `explain`.
  Answer optimise(double deadline_s, Clock::time_point start, bool first_answer, bool explain) {
    Answer a;
    z3::expr_vector assumptions = tracks_;
    auto check = [&]() {
      const double left_s = deadline_s - std::chrono::duration<double>(Clock::now() - start).count();
      if (left_s <= 0) return z3::unknown;
      z3::params p(ctx_);
      p.set("timeout", static_cast<unsigned>(std::max(1.0, left_s * 1000.0)));
      solver_.set(p);
      return solver_.check(assumptions);
    };
    auto take = [&]() {
      const z3::model m = solver_.get_model();
      std::map<NodeId, Interval> iv;
      long value = 0;
      for (const NodeId n : nodes_) {
        const Interval i{m.eval(l_.at(n), true).get_numeral_int(), m.eval(h_.at(n), true).get_numeral_int()};
        iv[n] = i;
        value += i.h - i.l;
      }
      a.best = std::move(iv);
      a.value = value;
    };
    const z3::check_result first = check();
    if (first == z3::unknown) return a;
    if (first == z3::unsat) {
      a.infeasible = true;
      if (explain) conflict_ = minimal_conflict(deadline_s, start);
      return a;
    }
    take();
    if (first_answer) return a;
    if (bisect_) {
      // The optimum lies in [lo, a.value]: halve the range, each half bound in its own scope.
      long lo = inclusion_lower_bound(rules_, nodes_);
      while (lo < a.value) {
        const long mid = lo + (a.value - lo) / 2;
        solver_.push();
        solver_.add(objective_ <= static_cast<int>(mid));
        const z3::check_result r = check();
        if (r == z3::sat) take();
        solver_.pop();
        if (r == z3::unknown) return a;
        if (r == z3::unsat) lo = mid + 1;
      }
      a.proven = true;
      return a;
    }
    for (;;) {
      solver_.add(objective_ <= static_cast<int>(a.value - 1));  // tighten: any better answer?
      const z3::check_result r = check();
      if (r == z3::unknown) break;
      if (r == z3::unsat) {
        a.proven = true;
        break;
      }
      take();
    }
    return a;
  }

  // Unsat core of the rule literals, then deletion filtering to a minimal subset.
  std::vector<const Rule*> minimal_conflict(double deadline_s, Clock::time_point start) {
    // The core of the check that just failed (no objective bound was added yet), then
    // deletion filtering on a copy, each check within what is left of the time limit (a
    // check that runs out keeps its rule: the conflict stays true, only less small).
    std::vector<std::size_t> core;
    {
      const z3::expr_vector c = solver_.unsat_core();
      std::map<unsigned, std::size_t> track_of;
      for (std::size_t k = 0; k < rules_.size(); ++k) track_of[tracks_[static_cast<int>(k)].id()] = k;
      for (unsigned i = 0; i < c.size(); ++i)
        if (const auto it = track_of.find(c[i].id()); it != track_of.end()) core.push_back(it->second);
      std::sort(core.begin(), core.end());
    }
    // The filtering works on the core's rules alone (and the bounds): whether a subset of
    // them can hold does not depend on the rules left out, and each check is then small.
    z3::solver s(ctx_);
    for (const z3::expr& b : bounds_) s.add(b);
    for (const std::size_t k : core) s.add(z3::implies(tracks_[static_cast<int>(k)], rule_exprs_[k]));
    for (std::size_t i = 0; i < core.size();) {
      const double left_s = deadline_s - std::chrono::duration<double>(Clock::now() - start).count();
      if (left_s <= 0) break;
      z3::params p(ctx_);
      p.set("timeout", static_cast<unsigned>(std::max(1.0, left_s * 1000.0)));
      s.set(p);
      z3::expr_vector trial(ctx_);
      for (std::size_t j = 0; j < core.size(); ++j)
        if (j != i) trial.push_back(tracks_[static_cast<int>(core[j])]);
      if (s.check(trial) == z3::unsat) core.erase(core.begin() + static_cast<long>(i));
      else ++i;
    }
    std::vector<const Rule*> out;
    for (const std::size_t k : core) out.push_back(rules_[k]);
    return out;
  }

  const std::vector<NodeId>& nodes_;
  std::vector<const Rule*> rules_;
  bool bisect_ = false;
  z3::context& ctx_;
  z3::solver solver_;
  z3::expr objective_;
  z3::expr_vector tracks_;
  std::vector<z3::expr> rule_exprs_, bounds_;  // each rule's constraint (tracked by tracks_), each node's bounds
  std::map<NodeId, z3::expr> l_, h_;
  std::vector<const Rule*> conflict_;
};

// Groups up to this many nodes are solved on Z3's simple solver (no preprocessing: a check
// costs about 0.2 ms instead of 4), halving the objective's range; larger ones on the default
// solver, tightening one level at a time, which does better on them within a time limit.
constexpr std::size_t kSmallGroup = 40;

// A node that holds every other node of a component between its walls, by inclusions alone,
// and has no other rule: the chassis, in most mechanisms. Its interval may be taken as
// [0, w] (moving a whole component changes no rule and not the objective), and then the
// other nodes need only lie on levels 1..w-1: they fall into groups that no rule joins, each
// solved on its own.
std::optional<NodeId> holder_of_all(const std::vector<NodeId>& nodes, const std::vector<const Rule*>& rules) {
  if (nodes.size() < 3) return std::nullopt;
  std::map<NodeId, std::vector<NodeId>> inside;
  for (const Rule* r : rules)
    if (r->kind == RuleKind::Include) inside[r->a].push_back(r->b);
  for (const NodeId h : nodes) {
    const bool only_includes = std::all_of(rules.begin(), rules.end(), [&](const Rule* r) {
      const bool names = r->a == h || r->b == h || (r->kind == RuleKind::SameSide && r->pivot == h);
      return !names || (r->kind == RuleKind::Include && r->a == h);
    });
    if (!only_includes) continue;
    std::set<NodeId> reached;
    std::vector<NodeId> todo{h};
    while (!todo.empty()) {
      const NodeId n = todo.back();
      todo.pop_back();
      for (const NodeId c : inside[n])
        if (reached.insert(c).second) todo.push_back(c);
    }
    if (reached.size() + 1 == nodes.size() && !reached.contains(h)) return h;
  }
  return std::nullopt;
}

// The component held by `holder`, solved as holder [0, w] and its groups on levels 1..w-1:
// the total is w + Σ f_g(w), where f_g, a group's optimum, does not grow with w and is its
// unbounded optimum U_g from the span of that answer on. So w runs up from the holder's
// inclusion bound until w + Σ U_g reaches the best total: every larger w is worse. Nothing
// is written unless it returns `Solved`: with one group only (conditioning on the holder gains
// nothing) the whole component is solved at once; when a group has no answer at all, so has
// the component, and it is solved whole for its conflict when one is asked for.
enum class Held { Solved, OneGroup, Infeasible };

Result<Held> solve_held(z3::context& ctx, NodeId holder, const std::vector<NodeId>& nodes, const std::vector<const Rule*>& rules, int top,
                        double deadline_s, Clock::time_point start, Layout& out) {
  std::map<NodeId, NodeId> parent;
  for (const NodeId n : nodes)
    if (n != holder) parent[n] = n;
  std::function<NodeId(NodeId)> find = [&](NodeId x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
  for (const Rule* r : rules) {
    if (r->a == holder) continue;
    parent[find(r->a)] = find(r->b);
    if (r->kind == RuleKind::SameSide) parent[find(r->pivot)] = find(r->b);
  }
  std::map<NodeId, std::size_t> group_of;
  std::vector<std::vector<NodeId>> groups;
  for (const NodeId n : nodes) {
    if (n == holder) continue;
    const auto [it, fresh] = group_of.emplace(find(n), groups.size());
    if (fresh) groups.emplace_back();
    groups[it->second].push_back(n);
  }
  // One group: conditioning on the holder gains nothing over the whole model.
  if (groups.size() < 2) return Held::OneGroup;
  std::vector<std::vector<const Rule*>> group_rules(groups.size());
  for (const Rule* r : rules)
    if (r->a != holder) group_rules[group_of.at(find(r->a))].push_back(r);
  std::vector<std::unique_ptr<ComponentSolver>> solvers;
  std::vector<ComponentSolver::Answer> unbounded;
  long sum_unbounded = 0;
  std::vector<int> span;  // of each group's unbounded answer
  bool proven = true;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    // Small groups on Z3's simple solver, halving; large ones as the whole model is solved.
    const bool small = groups[g].size() <= kSmallGroup;
    solvers.push_back(std::make_unique<ComponentSolver>(ctx, groups[g], group_rules[g], top, small));
    ComponentSolver::Answer a = solvers.back()->optimise_within(1, top - 1, deadline_s, start);
    if (a.infeasible) return Held::Infeasible;
    if (!a.best) return make_error(ErrorCode::TimeLimit, "the depth solver found no answer within its time limit");
    int lo = top, hi = 0;
    for (const auto& [n, i] : *a.best) lo = std::min(lo, i.l), hi = std::max(hi, i.h);
    span.push_back(hi - lo);
    sum_unbounded += a.value;
    proven = proven && a.proven;
    unbounded.push_back(std::move(a));
  }
  // The answer at w = the widest span + 2: every group's unbounded answer, moved onto levels 1..
  auto moved = [](const std::map<NodeId, Interval>& iv) {
    int lo = std::numeric_limits<int>::max();
    for (const auto& [n, i] : iv) lo = std::min(lo, i.l);
    std::map<NodeId, Interval> m;
    for (const auto& [n, i] : iv) m[n] = {i.l - lo + 1, i.h - lo + 1};
    return m;
  };
  int best_w = *std::max_element(span.begin(), span.end()) + 2;
  long best = best_w + sum_unbounded;
  std::vector<std::map<NodeId, Interval>> unbounded_iv;
  for (const ComponentSolver::Answer& a : unbounded) unbounded_iv.push_back(moved(*a.best));
  std::vector<std::map<NodeId, Interval>> best_iv = unbounded_iv;
  const int w_lo = static_cast<int>(inclusion_lower_bound(rules, {holder}));
  int w = std::max(w_lo, 2);
  for (; proven && w < best_w && w + sum_unbounded < best; ++w) {
    long total = w;
    std::vector<std::map<NodeId, Interval>> iv(groups.size());
    bool fits = true;
    for (std::size_t g = 0; g < groups.size() && fits; ++g) {
      if (span[g] <= w - 2) {  // the unbounded answer fits as it is
        iv[g] = unbounded_iv[g];
        total += unbounded[g].value;
        continue;
      }
      ComponentSolver::Answer a = solvers[g]->optimise_within(1, w - 1, deadline_s, start);
      if (a.infeasible) fits = false;
      else if (!a.best || !a.proven) proven = false, fits = a.best.has_value();
      if (!fits) break;
      iv[g] = *a.best;
      total += a.value;
    }
    if (fits && total < best) best = total, best_w = w, best_iv = std::move(iv);
  }
  out.intervals[holder] = {0, best_w};
  for (const auto& iv : best_iv)
    for (const auto& [n, i] : iv) out.intervals[n] = i;
  out.objective += best;
  if (proven) out.bound += best;
  else {
    out.bound += std::max<long>(inclusion_lower_bound(rules, nodes), std::max(w_lo, 2) + sum_unbounded);
    out.status = LayoutStatus::Feasible;
  }
  return Held::Solved;
}

}  // namespace

Result<Layout> solve_depths_z3(const Orientation& orientation, const SolveOptions& options) {
  const auto start = Clock::now();
  Layout out;
  const int top = 2 * static_cast<int>(orientation.nodes.size());
  try {
    z3::context ctx;
    for (const auto& nodes : rule_components(orientation)) {
      std::set<NodeId> in(nodes.begin(), nodes.end());
      std::vector<const Rule*> rules;
      for (const Rule& r : orientation.rules)
        if (in.contains(r.a)) rules.push_back(&r);
      ++out.components;
      if (const auto holder = options.first_answer ? std::nullopt : holder_of_all(nodes, rules)) {
        auto held = solve_held(ctx, *holder, nodes, rules, top, options.time_limit_s, start, out);
        if (!held) return std::unexpected(held.error());
        if (*held == Held::Solved) continue;
        if (*held == Held::Infeasible && !options.explain) {  // a group has no answer: so has the component
          out.status = LayoutStatus::Infeasible;
          out.intervals.clear();
          break;
        }
      }
      ComponentSolver solver(ctx, nodes, rules, top);
      bool infeasible = false;
      if (auto r = solver.solve(options.time_limit_s, start, options.first_answer, options.explain, out, infeasible); !r) return std::unexpected(r.error());
      if (infeasible) {
        out.status = LayoutStatus::Infeasible;
        out.intervals.clear();
        for (const Rule* r : solver.conflict()) out.conflict.push_back(*r);
        break;
      }
    }
  } catch (const z3::exception& e) {
    return make_error(ErrorCode::Internal, fmt::format("the depth solver failed: {}", e.msg()));
  }
  out.solve_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  if (out.status != LayoutStatus::Infeasible)
    if (auto bad = check_layout(orientation, out))
      return make_error(ErrorCode::Internal, fmt::format("the depth solver's answer violates a rule: {}", *bad));
  return out;
}

}  // namespace mechfab
