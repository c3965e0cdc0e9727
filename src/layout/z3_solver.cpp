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
#include <map>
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
  ComponentSolver(const std::vector<NodeId>& nodes, std::vector<const Rule*> rules, int top)
      : nodes_(nodes), rules_(std::move(rules)), solver_(ctx_), objective_(ctx_.int_val(0)), tracks_(ctx_) {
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
  Result<void> solve(double deadline_s, Clock::time_point start, bool first_answer, Layout& out, bool& infeasible) {
    infeasible = false;
    std::optional<std::map<NodeId, Interval>> best;
    long best_value = 0;
    bool proven = false;
    z3::expr_vector assumptions = tracks_;
    for (;;) {
      const double left_s = deadline_s - std::chrono::duration<double>(Clock::now() - start).count();
      if (left_s <= 0) break;
      z3::params p(ctx_);
      p.set("timeout", static_cast<unsigned>(std::max(1.0, left_s * 1000.0)));
      solver_.set(p);
      const z3::check_result r = solver_.check(assumptions);
      if (r == z3::unknown) break;
      if (r == z3::unsat) {
        if (!best) {
          infeasible = true;
          conflict_ = minimal_conflict(deadline_s, start);
        }
        proven = best.has_value();
        break;
      }
      const z3::model m = solver_.get_model();
      std::map<NodeId, Interval> iv;
      long value = 0;
      for (const NodeId n : nodes_) {
        const Interval i{m.eval(l_.at(n), true).get_numeral_int(), m.eval(h_.at(n), true).get_numeral_int()};
        iv[n] = i;
        value += i.h - i.l;
      }
      best = std::move(iv);
      best_value = value;
      if (first_answer) break;
      solver_.add(objective_ <= static_cast<int>(value - 1));  // tighten: any better answer?
    }
    if (infeasible) return {};
    if (!best) return make_error(ErrorCode::TimeLimit, "the depth solver found no answer within its time limit");
    for (const auto& [n, i] : *best) out.intervals[n] = i;
    out.objective += best_value;
    out.bound += proven ? best_value : inclusion_lower_bound(rules_, nodes_);
    if (!proven) out.status = LayoutStatus::Feasible;
    return {};
  }

  std::vector<const Rule*> conflict() const { return conflict_; }

 private:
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
  z3::context ctx_;
  z3::solver solver_;
  z3::expr objective_;
  z3::expr_vector tracks_;
  std::vector<z3::expr> rule_exprs_, bounds_;  // each rule's constraint (tracked by tracks_), each node's bounds
  std::map<NodeId, z3::expr> l_, h_;
  std::vector<const Rule*> conflict_;
};

}  // namespace

Result<Layout> solve_depths_z3(const Orientation& orientation, const SolveOptions& options) {
  const auto start = Clock::now();
  Layout out;
  const int top = 2 * static_cast<int>(orientation.nodes.size());
  try {
    for (const auto& nodes : rule_components(orientation)) {
      std::set<NodeId> in(nodes.begin(), nodes.end());
      std::vector<const Rule*> rules;
      for (const Rule& r : orientation.rules)
        if (in.contains(r.a)) rules.push_back(&r);
      ++out.components;
      ComponentSolver solver(nodes, rules, top);
      bool infeasible = false;
      if (auto r = solver.solve(options.time_limit_s, start, options.first_answer, out, infeasible); !r) return std::unexpected(r.error());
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
