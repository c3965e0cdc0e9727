// Repairs of an infeasible layout (issue 18, item 2): the smallest sets of changes to the
// design, among the observations behind the minimal conflict, after which a layout exists.
#include <algorithm>
#include <chrono>
#include <set>

#include <fmt/format.h>

#include "mechfab/layout.hpp"
#include "mechfab/stage_io.hpp"

namespace mechfab {
namespace {

using Clock = std::chrono::steady_clock;

std::pair<NodeId, NodeId> key(NodeId a, NodeId b) { return {std::min(a, b), std::max(a, b)}; }

// The observations with `change` undone.
Observations without(const Observations& obs, const DesignChange& change) {
  Observations o = obs;
  const auto pair = key(change.a, change.b);
  auto same = [&](const NodePair& p) { return key(p.a, p.b) == pair; };
  switch (change.kind) {
    case DesignChange::Kind::NoContact: std::erase_if(o.contacts, same); break;
    case DesignChange::Kind::NoOverlap:
      // Outlines that never pass over each other: no overlap, so neither erases the other,
      // and neither crosses a hinge of the other.
      std::erase_if(o.overlaps, same);
      std::erase_if(o.erasures, [&](const Erasure& e) { return key(e.eraser, e.erased) == pair; });
      std::erase_if(o.detachments, [&](const Detachment& d) {
        return (d.detacher == change.a && (d.a == change.b || d.b == change.b)) ||
               (d.detacher == change.b && (d.a == change.a || d.b == change.a));
      });
      break;
    case DesignChange::Kind::NoCrossing:
      std::erase_if(o.detachments, [&](const Detachment& d) {
        return d.detacher == change.by && key(d.a, d.b) == pair;
      });
      break;
  }
  return o;
}

}  // namespace

std::string describe(const DesignChange& change) {
  const std::string a = node_name(change.a), b = node_name(change.b);
  switch (change.kind) {
    case DesignChange::Kind::NoContact:
      return fmt::format("{} and {} no longer touch (where their contact is not what drives the motion, as a gear "
                         "mesh or a cam does: move one of them away from the other in Algodoo)",
                         a, b);
    case DesignChange::Kind::NoOverlap:
      return fmt::format("{} and {} no longer pass over each other (move one of them so that their outlines never "
                         "overlap over the motion)",
                         a, b);
    case DesignChange::Kind::NoCrossing:
      return fmt::format("the path of {} no longer crosses the hinge of {} and {} (move that hinge, or shorten {} so "
                         "that it stays clear of it)",
                         node_name(change.by), a, b, node_name(change.by));
  }
  return "?";
}

std::vector<DesignChange> repair_candidates(const Observations& observations, const Layout& infeasible) {
  std::set<NodeId> in;  // the conflict's parts
  for (const Rule& r : infeasible.conflict) {
    in.insert({r.a, r.b});
    if (r.kind == RuleKind::SameSide) in.insert(r.pivot);
  }
  auto inside = [&](NodeId n) { return in.contains(n); };
  std::set<std::pair<NodeId, NodeId>> joined;
  for (const NodePair& j : observations.joints) joined.insert(key(j.a, j.b));
  // Overlaps first, then hinge crossings, then contacts: a contact is often what drives the
  // motion (a gear mesh, a cam), an overlap or a crossing seldom is.
  std::vector<DesignChange> out;
  // (A joint's overlap is the joint; a part over the background passes over the wall behind
  // it whatever the maker moves, so neither is offered.)
  for (const NodePair& p : observations.overlaps)
    if (inside(p.a) && inside(p.b) && !joined.contains(key(p.a, p.b)) && p.a != kChassisNode)
      out.push_back({DesignChange::Kind::NoOverlap, p.a, p.b, 0});
  std::set<std::tuple<NodeId, NodeId, NodeId>> seen;
  for (const Detachment& d : observations.detachments)
    if (inside(d.detacher) && (inside(d.a) || d.a == kChassisNode) && (inside(d.b) || d.b == kChassisNode) &&
        seen.insert({d.detacher, d.a, d.b}).second)
      out.push_back({DesignChange::Kind::NoCrossing, d.a, d.b, d.detacher});
  for (const NodePair& c : observations.contacts)
    if (inside(c.a) && inside(c.b)) out.push_back({DesignChange::Kind::NoContact, c.a, c.b, 0});
  return out;
}

Result<LayoutRepairs> layout_repairs(const Observations& observations, const Layout& infeasible,
                                     const SolveOptions& options, LayoutMode mode, const std::vector<ForcedRule>& forced,
                                     const RepairOptions& repair) {
  LayoutRepairs out;
  out.candidates = repair_candidates(observations, infeasible);
  const auto t0 = Clock::now();
  const auto left_s = [&] {
    const double spent = std::chrono::duration<double>(Clock::now() - t0).count();
    return std::min(repair.budget_s - spent, options.deadline.remaining_s());
  };
  // Feasible with these changes? (A time limit counts as not shown feasible.)
  auto feasible = [&](const std::vector<DesignChange>& changes) -> Result<bool> {
    Observations o = observations;
    for (const DesignChange& c : changes) o = without(o, c);
    SolveOptions so = options;
    so.first_answer = true;
    // Each attempt (orientation, retries and solves) within its own share of the budget.
    const double attempt_s = std::max(0.01, std::min({options.time_limit_s, repair.solve_s, left_s()}));
    so.time_limit_s = attempt_s;
    so.deadline = Deadline::after(attempt_s);
    ++out.tried;
    auto r = layout_mechanism(o, so, mode, forced);
    if (!r) {
      if (r.error().code == ErrorCode::TimeLimit) return false;
      return std::unexpected(r.error());
    }
    return r->layout.status != LayoutStatus::Infeasible && r->orientation.broken_forced.empty();
  };
  const std::size_t n = out.candidates.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (left_s() <= 0.0) {
      out.stopped = true;
      return out;
    }
    auto ok = feasible({out.candidates[i]});
    if (!ok) return std::unexpected(ok.error());
    if (*ok) out.repairs.push_back({out.candidates[i]});
  }
  if (!out.repairs.empty() || repair.max_changes < 2) return out;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = i + 1; k < n; ++k) {
      if (left_s() <= 0.0) {
        out.stopped = true;
        return out;
      }
      auto ok = feasible({out.candidates[i], out.candidates[k]});
      if (!ok) return std::unexpected(ok.error());
      if (*ok) out.repairs.push_back({out.candidates[i], out.candidates[k]});
    }
  return out;
}

}  // namespace mechfab
