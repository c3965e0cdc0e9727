// The depth problem without any solver: rule semantics, the independent checker.
#include <algorithm>
#include <functional>
#include <map>
#include <optional>
#include <set>

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mechfab/layout.hpp"
#include "mechfab/stage_io.hpp"

namespace mechfab {

std::string_view to_string(LayoutStatus status) {
  switch (status) {
    case LayoutStatus::Optimal: return "optimal";
    case LayoutStatus::Feasible: return "feasible";
    case LayoutStatus::Infeasible: return "infeasible";
  }
  return "?";
}

std::vector<std::vector<NodeId>> rule_components(const Orientation& o) {
  std::map<NodeId, NodeId> parent;
  for (const NodeId n : o.nodes) parent[n] = n;
  std::function<NodeId(NodeId)> find = [&](NodeId x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
  for (const Rule& r : o.rules) {
    parent[find(r.a)] = find(r.b);
    if (r.kind == RuleKind::SameSide) parent[find(r.pivot)] = find(r.b);
  }
  std::map<NodeId, std::vector<NodeId>> groups;
  for (const NodeId n : o.nodes) groups[find(n)].push_back(n);
  std::vector<std::vector<NodeId>> out;
  for (auto& [root, g] : groups) out.push_back(std::move(g));
  return out;
}

Result<Layout> solve_depths(const Orientation& orientation, const SolveOptions& options) {
  return options.solver == DepthSolver::Cbc ? solve_depths_cbc(orientation, options) : solve_depths_z3(orientation, options);
}

std::optional<std::string> check_layout(const Orientation& orientation, const Layout& layout) {
  if (layout.status == LayoutStatus::Infeasible) return std::nullopt;
  const int top = 2 * static_cast<int>(orientation.nodes.size());
  for (const NodeId n : orientation.nodes) {
    const auto it = layout.intervals.find(n);
    if (it == layout.intervals.end()) return fmt::format("{} has no interval", node_name(n));
    const Interval i = it->second;
    if (i.l < 0 || i.l > i.h || i.h > top)
      return fmt::format("{} has the interval [{}, {}] outside 0 <= l <= h <= {}", node_name(n), i.l, i.h, top);
  }
  long objective = 0;
  for (const auto& [n, i] : layout.intervals) objective += i.h - i.l;
  if (objective != layout.objective)
    return fmt::format("the reported objective {} is not the intervals' total {}", layout.objective, objective);
  for (const Rule& r : orientation.rules) {
    const auto ia = layout.intervals.find(r.a), ib = layout.intervals.find(r.b);
    if (ia == layout.intervals.end() || ib == layout.intervals.end())
      return fmt::format("{} names a part without an interval", describe(r));
    const Interval a = ia->second, b = ib->second;
    bool ok = true;
    switch (r.kind) {
      case RuleKind::Include: ok = a.l < b.l && a.h > b.h; break;
      case RuleKind::LayerOverlap: ok = a.l > b.h + 1 || b.l > a.h + 1; break;
      case RuleKind::LayerHinge: ok = a.l == b.h + 1 || b.l == a.h + 1; break;
      case RuleKind::Interact: ok = a.l == b.l || a.l == b.h || a.h == b.l || a.h == b.h; break;
      case RuleKind::ShareLevel: ok = a.l <= b.h && b.l <= a.h; break;
      case RuleKind::Below: ok = a.h < b.l; break;
      case RuleKind::Fuse: ok = a.l <= b.h + 1 && b.l <= a.h + 1; break;
      case RuleKind::SameSide: {
        const auto p = layout.intervals.find(r.pivot);
        if (p == layout.intervals.end()) return fmt::format("{} names {}, which has no interval", describe(r), node_name(r.pivot));
        ok = (a.h < p->second.l && b.h < p->second.l) || (a.l > p->second.h && b.l > p->second.h);
        if (!ok)
          return fmt::format("{} does not hold: {} = [{}, {}], {} = [{}, {}], {} = [{}, {}]", describe(r), node_name(r.a),
                             a.l, a.h, node_name(r.b), b.l, b.h, node_name(r.pivot), p->second.l, p->second.h);
        break;
      }
    }
    if (!ok)
      return fmt::format("{} does not hold: {} = [{}, {}], {} = [{}, {}]", describe(r), node_name(r.a), a.l, a.h,
                         node_name(r.b), b.l, b.h);
  }
  return std::nullopt;
}

}  // namespace mechfab

#include <chrono>

namespace mechfab {

Orientation layering_baseline(const Observations& observations) {
  Orientation o;
  std::set<std::pair<NodeId, NodeId>> seen, contact;
  std::set<NodeId> nodes(observations.parts.begin(), observations.parts.end());
  for (const NodePair& c : observations.contacts) contact.insert({c.a, c.b});
  auto add = [&](const NodePair& p, bool joint) {
    if (!seen.insert({p.a, p.b}).second) return;
    nodes.insert({p.a, p.b});
    if (p.a == kChassisNode)
      o.rules.push_back({RuleKind::Include, kChassisNode, p.b,
                         fmt::format("baseline: the chassis holds {} between its walls", node_name(p.b)), false});
    else
      o.rules.push_back({joint ? RuleKind::LayerHinge : RuleKind::LayerOverlap, p.a, p.b,
                         fmt::format("baseline: {} {}–{} layered", joint ? "joint" : "overlap", node_name(p.a),
                                     node_name(p.b)),
                         false});
  };
  for (const NodePair& p : observations.joints) add(p, true);
  for (const NodePair& p : observations.overlaps) add(p, false);
  // A contact's parts are nodes too: a part that only slides on the background (glue.phz,
  // slide.phz) brings the chassis in, which then holds every part, as it does otherwise.
  for (const NodePair& c : observations.contacts) nodes.insert({c.a, c.b});
  if (nodes.contains(kChassisNode))
    for (const NodeId p : observations.parts)
      if (!contact.contains({kChassisNode, p})) add({kChassisNode, p, 0}, false);
  for (const NodePair& c : observations.contacts)
    o.rules.push_back({RuleKind::Interact, c.a, c.b, fmt::format("contact (C), first seen at frame {}", c.first_frame), false});
  // Prior work does not guard background axles (no add_background_axle_sides): the
  // verification says when its layout leaves a part on a cut axle.
  o.nodes.assign(nodes.begin(), nodes.end());
  return o;
}

namespace {

// The depth solve, in a child process that is killed when it overruns its time limit.
// Z3 does not heed its own timeout (nor an interrupt) in every phase: on a 1000-part scene a
// check given 10 s ran for four minutes. The child sends back the layout dump
// (layout_to_json) or the error; the parent waits at most the limit and a grace period.
Result<Layout> solve_depths_within(const Orientation& orientation, const SolveOptions& options) {
  int fds[2];
  if (pipe(fds) != 0) return solve_depths(orientation, options);  // no pipe: solve here, unbounded
  const pid_t child = fork();
  if (child < 0) {
    close(fds[0]);
    close(fds[1]);
    return solve_depths(orientation, options);
  }
  if (child == 0) {
    close(fds[0]);
    std::string out;  // 'L' and the layout dump, or 'E', the error code's digit and its message
    try {
      auto r = solve_depths(orientation, options);
      out = r ? fmt::format("L{}", layout_to_json(orientation, *r))
              : fmt::format("E{}{}", static_cast<int>(r.error().code), r.error().message);
    } catch (const std::exception& e) {
      out = fmt::format("E{}the depth solver failed: {}", static_cast<int>(ErrorCode::Internal), e.what());
    }
    for (std::size_t at = 0; at < out.size();) {
      const ssize_t n = write(fds[1], out.data() + at, out.size() - at);
      if (n <= 0) _exit(1);
      at += static_cast<std::size_t>(n);
    }
    _exit(0);
  }
  close(fds[1]);
  using Clock = std::chrono::steady_clock;
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(options.time_limit_s * 1.1 + 2.0));
  std::string text;
  bool overran = false;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
    if (left <= 0) {
      overran = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    char buf[65536];
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // the child is done
    text.append(buf, static_cast<std::size_t>(n));
  }
  close(fds[0]);
  if (overran) kill(child, SIGKILL);
  int status = 0;
  while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (overran) return make_error(ErrorCode::TimeLimit, "the depth solver found no answer within its time limit");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || text.empty())
    return make_error(ErrorCode::Internal,
                      WIFSIGNALED(status) ? fmt::format("the depth solver stopped on signal {}", WTERMSIG(status))
                                          : std::string("the depth solver stopped without an answer"));
  if (text[0] == 'E' && text.size() >= 2) {
    const int code = text[1] - '0';
    return make_error(code >= 0 && code <= static_cast<int>(ErrorCode::TimeLimit) ? static_cast<ErrorCode>(code)
                                                                                    : ErrorCode::Internal,
                      text.substr(2));
  }
  auto back = layout_from_json(std::string_view(text).substr(1));
  if (!back) return make_error(ErrorCode::Internal, "the depth solver's answer could not be read: " + back.error().message);
  Layout layout = std::move(back->second);
  // The dump does not hold the free-choice marks; the conflict's rules are the orientation's.
  for (Rule& c : layout.conflict)
    for (const Rule& r : orientation.rules)
      if (r.kind == c.kind && r.a == c.a && r.b == c.b && r.pivot == c.pivot && r.reason == c.reason) {
        c.free_choice = r.free_choice;
        break;
      }
  return layout;
}

}  // namespace

namespace {

Result<LayoutResult> layout_rules(const Observations& observations, const SolveOptions& options, LayoutMode mode,
                                  const std::vector<ForcedRule>& forced) {
  using Clock = std::chrono::steady_clock;
  LayoutResult out;
  if (mode == LayoutMode::Layering) {
    const auto t0 = Clock::now();
    out.orientation = layering_baseline(observations);
    out.orient_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    auto layout = solve_depths_within(out.orientation, options);
    if (!layout) return std::unexpected(layout.error());
    out.layout = std::move(*layout);
    return out;
  }
  std::vector<PresetLayering> preset;
  std::set<std::pair<NodeId, NodeId>> share;  // contacts relaxed to ShareLevel so far
  std::optional<LayoutResult> strict;  // the infeasible answer before the first relaxation
  // A relaxation that runs out of time leaves the answer with the paper's rule, saying so.
  auto unsettled = [&](const Error& e) -> Result<LayoutResult> {
    if (!strict || e.code != ErrorCode::TimeLimit) return std::unexpected(e);
    std::vector<std::string> pairs;
    for (const auto& [a, b] : share)
      if (pairs.size() < 6) pairs.push_back(fmt::format("{}–{}", node_name(a), node_name(b)));
    if (share.size() > pairs.size()) pairs.push_back(fmt::format("{} more", share.size() - pairs.size()));
    strict->unsettled = fmt::format("whether the contacts {} may meet at any common level (not only at an end level "
                                    "of both) was not settled within --solver-time-s",
                                    fmt::join(pairs, ", "));
    return std::move(*strict);
  };
  const auto start = Clock::now();
  for (;;) {
    const auto t0 = Clock::now();
    out.orientation = orient_graph(observations, preset, forced, options.deadline);
    for (Rule& r : out.orientation.rules)
      if (r.kind == RuleKind::Interact && share.contains({r.a, r.b})) {
        r.kind = RuleKind::ShareLevel;
        r.reason += "; at any common level: meeting at an end level of both could not hold";
      }
    if (out.orientation.interrupted)
      return unsettled(Error{
          ErrorCode::TimeLimit,
          out.retries == 0
              ? fmt::format("stopped while orienting the graph, after {} restarts", out.orientation.restarts)
              : fmt::format("stopped while orienting the graph again (after {} infeasible depth problems, each "
                            "retried with a choice layered or a contact relaxed), {} restarts into that round",
                            out.retries, out.orientation.restarts),
          {}});
    if (!out.orientation.broken_forced.empty()) {
      // The user's rule cannot be kept: say so instead of silently layering it.
      out.layout = Layout{};
      out.layout.status = LayoutStatus::Infeasible;
      out.layout.conflict = out.orientation.broken_forced;
      return out;
    }
    out.orient_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    // What is left of --solver-time-s (and of the build's deadline) for the next solve.
    auto left = [&] {
      SolveOptions o = options;
      o.time_limit_s = std::max(0.01, std::min(options.deadline.remaining_s(),
                                               options.time_limit_s -
                                                   std::chrono::duration<double>(Clock::now() - start).count()));
      return o;
    };
    // First the problem with every contact relaxed to sharing any level, for its first
    // answer only. The paper's ends rule implies that relaxation, so when it has no answer
    // the rules have none either, and its conflict is theirs: shown fast where proving it
    // with the 4-way contact disjunctions outlasts any time limit (rainingmen.phz: 23215
    // contacts; infeasible in 3 s relaxed, unsettled in 30 s as it was).
    Orientation relaxed = out.orientation;
    bool any_contact = false;
    for (Rule& r : relaxed.rules)
      if (r.kind == RuleKind::Interact) {
        r.kind = RuleKind::ShareLevel;
        any_contact = true;
      }
    bool strict_needed = true;
    if (any_contact) {
      SolveOptions check = left();
      check.first_answer = true;
      check.solver = DepthSolver::Z3;  // its unsat cores explain an infeasible answer
      auto pre = solve_depths_within(relaxed, check);
      if (pre && pre->status == LayoutStatus::Infeasible) {
        out.layout = std::move(*pre);
        strict_needed = false;
      }
    }
    if (strict_needed) {
      auto layout = solve_depths_within(out.orientation, left());
      if (!layout) return unsettled(layout.error());
      out.layout = std::move(*layout);
    }
    if (out.layout.status != LayoutStatus::Infeasible) return out;
    // Beyond the paper: a free-choice inclusion in the conflict can be layered instead.
    const auto free = std::find_if(out.layout.conflict.begin(), out.layout.conflict.end(),
                                   [](const Rule& r) { return r.kind == RuleKind::Include && r.free_choice; });
    if (free == out.layout.conflict.end()) {
      // Then the paper's own relaxation (its §4.4: parts interact wherever they share a
      // level, the ends rule is only a simplification): the contacts in the conflict may
      // meet at any common level. The verification checks each contact in 3D.
      if (!strict) strict = out;
      bool more = false;
      for (const Rule& r : out.layout.conflict)
        if (r.kind == RuleKind::Interact) more |= share.insert({r.a, r.b}).second;
      if (!more) return out;
      ++out.retries;
      continue;
    }
    preset.push_back({free->a, free->b,
                      fmt::format("layered because the depth problem was infeasible with the free choice '{}'",
                                  describe(*free))});
    ++out.retries;
  }
}

}  // namespace

Result<LayoutResult> layout_mechanism(const Observations& observations, const SolveOptions& options, LayoutMode mode,
                                      const std::vector<ForcedRule>& forced, const std::vector<NodeId>& driven) {
  auto out = layout_rules(observations, options, mode, forced);
  if (!out || out->layout.status == LayoutStatus::Infeasible) return out;
  // A handle needs its shaft's way up to the top wall free: the paths that cross the driven
  // part's pivot above it would cut the shaft.
  // The rules that clear `part`'s shaft, when a path crosses its pivot above it.
  auto blocking = [&](NodeId part) -> std::optional<std::vector<Rule>> {
    const auto p = out->layout.intervals.find(part);
    if (p == out->layout.intervals.end()) return std::nullopt;
    std::vector<Rule> below;
    bool above = false;
    for (const NodeId d : pivot_crossers(observations, part)) {
      const auto q = out->layout.intervals.find(d);
      if (q == out->layout.intervals.end()) continue;
      above |= q->second.h >= p->second.l;
      below.push_back({RuleKind::Below, d, part,
                       fmt::format("the path of {} crosses the pivot where the motor turns {}: below it, so that the "
                                   "shaft of {} comes out through the top wall to its handle",
                                   node_name(d), node_name(part), node_name(part)),
                       false});
    }
    if (!above) return std::nullopt;
    return below;
  };
  // A path below the part cannot be one nested with it (the crank holding its own rod):
  // such a part stays blocked without a solve.
  std::map<NodeId, std::vector<NodeId>> inside;  // the inclusions of the layout the parts start from
  for (const Rule& r : out->orientation.rules)
    if (r.kind == RuleKind::Include) inside[r.a].push_back(r.b);
  auto nested = [&](NodeId a, NodeId b) {
    auto holds = [&](NodeId from, NodeId to) {
      std::set<NodeId> seen;
      std::vector<NodeId> todo{from};
      while (!todo.empty()) {
        const NodeId n = todo.back();
        todo.pop_back();
        for (const NodeId c : inside[n]) {
          if (c == to) return true;
          if (seen.insert(c).second) todo.push_back(c);
        }
      }
      return false;
    };
    return holds(a, b) || holds(b, a);
  };
  auto hopeless = [&](const std::vector<Rule>& below) {
    return std::any_of(below.begin(), below.end(), [&](const Rule& r) { return nested(r.a, r.b); });
  };
  std::vector<std::pair<NodeId, std::vector<Rule>>> blocked;  // driven parts, the rules that clear them
  for (const NodeId part : driven)
    if (auto rules = blocking(part)) blocked.emplace_back(part, std::move(*rules));
  // One solve with the rules of them all (fourbars-100: 34 driven parts, one solve instead of
  // 34); when that has no answer, part by part, each kept when its rules can hold.
  auto with = [&](const Orientation& base, const std::vector<const std::vector<Rule>*>& rules) {
    Orientation o = base;
    for (const auto* r : rules) o.rules.insert(o.rules.end(), r->begin(), r->end());
    SolveOptions left = options;
    left.time_limit_s = std::max(0.01, std::min(options.deadline.remaining_s(), options.time_limit_s));
    left.explain = false;  // a no keeps the layout before; its conflict is not shown
    return std::pair(o, solve_depths_within(o, left));
  };
  const bool any_hopeless = std::any_of(blocked.begin(), blocked.end(), [&](const auto& b) { return hopeless(b.second); });
  if (blocked.size() > 1 && !any_hopeless) {
    std::vector<const std::vector<Rule>*> all;
    for (const auto& [part, rules] : blocked) all.push_back(&rules);
    auto [o, again] = with(out->orientation, all);
    if (again && again->status != LayoutStatus::Infeasible) {
      out->orientation = std::move(o);
      out->layout = std::move(*again);
      for (const auto& [part, rules] : blocked) out->drives_cleared.push_back(part);
      return out;
    }
  }
  for (const NodeId part : driven) {
    const auto below = blocking(part);  // on the layout as the parts before left it
    if (!below) continue;
    if (hopeless(*below)) {
      out->drives_blocked.push_back(part);
      continue;
    }
    auto [o, again] = with(out->orientation, {&*below});
    if (!again) {
      if (again.error().code == ErrorCode::TimeLimit) {
        out->drives_blocked.push_back(part);
        continue;
      }
      return std::unexpected(again.error());
    }
    if (again->status == LayoutStatus::Infeasible) {
      out->drives_blocked.push_back(part);
      continue;
    }
    out->orientation = std::move(o);
    out->layout = std::move(*again);
    out->drives_cleared.push_back(part);
  }
  return out;
}

}  // namespace mechfab
