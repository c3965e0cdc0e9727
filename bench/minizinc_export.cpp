// MiniZinc export of the depth model and a runner for `minizinc --solver gecode`.
#include "minizinc_export.hpp"

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <string_view>

#include <fmt/format.h>

namespace mechfab::bench {
namespace {

// The kinds as numbered in the model: the order of RuleKind.
int kind_number(RuleKind kind) {
  switch (kind) {
    case RuleKind::Include: return 1;
    case RuleKind::LayerOverlap: return 2;
    case RuleKind::LayerHinge: return 3;
    case RuleKind::Interact: return 4;
    case RuleKind::SameSide: return 5;
    case RuleKind::ShareLevel: return 6;
    case RuleKind::Below: return 7;
    case RuleKind::Fuse: return 8;
  }
  return 0;  // rejected by the model's 1..8 domain
}

constexpr std::string_view kModel = R"(% mechfab depth model (paper §4.4), the same as src/layout/z3_solver.cpp.
int: n;                          % nodes: parts and the chassis
int: top;                        % 2 × n
int: m;                          % rules
set of int: NODE = 1..n;
set of int: RULE = 1..m;
array[RULE] of 1..8: kind;       % 1 include a ⊃ b, 2 layer (overlap), 3 layer (hinge), 4 interact,
                                 % 5 a and b on one side of pivot p, 6 share a level, 7 a below b,
                                 % 8 fused (one rigid body: common or adjacent levels)
array[RULE] of NODE: a;
array[RULE] of NODE: b;
array[RULE] of NODE: p;          % the pivot of kind 5 (unused otherwise)
array[NODE] of var 0..top: l;
array[NODE] of var 0..top: h;
constraint forall(i in NODE)(l[i] <= h[i]);
constraint forall(k in RULE where kind[k] = 1)(l[a[k]] < l[b[k]] /\ h[a[k]] > h[b[k]]);
constraint forall(k in RULE where kind[k] = 2)(l[a[k]] > h[b[k]] + 1 \/ l[b[k]] > h[a[k]] + 1);
constraint forall(k in RULE where kind[k] = 3)(l[a[k]] = h[b[k]] + 1 \/ l[b[k]] = h[a[k]] + 1);
constraint forall(k in RULE where kind[k] = 4)(l[a[k]] = l[b[k]] \/ l[a[k]] = h[b[k]] \/ h[a[k]] = l[b[k]] \/ h[a[k]] = h[b[k]]);
constraint forall(k in RULE where kind[k] = 5)((h[a[k]] < l[p[k]] /\ h[b[k]] < l[p[k]]) \/ (l[a[k]] > h[p[k]] /\ l[b[k]] > h[p[k]]));
constraint forall(k in RULE where kind[k] = 6)(l[a[k]] <= h[b[k]] /\ l[b[k]] <= h[a[k]]);
constraint forall(k in RULE where kind[k] = 7)(h[a[k]] < l[b[k]]);
constraint forall(k in RULE where kind[k] = 8)(l[a[k]] <= h[b[k]] + 1 /\ l[b[k]] <= h[a[k]] + 1);
var 0..n * top: objective = sum(i in NODE)(h[i] - l[i]);
solve minimize objective;
output ["objective=\(objective)\n"];
)";

std::string join(const std::vector<int>& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + std::to_string(v[i]);
  return out;
}

double stat_ms(const std::string& text, std::string_view key) {
  const std::string needle = fmt::format("%%%mzn-stat: {}=", key);
  const auto at = text.rfind(needle);
  if (at == std::string::npos) return 0.0;
  return std::atof(text.c_str() + at + needle.size()) * 1000.0;
}

}  // namespace

MiniZincModel depth_model_minizinc(const Orientation& orientation) {
  MiniZincModel out;
  out.mzn = std::string(kModel);
  out.nodes = orientation.nodes;
  std::map<NodeId, int> index;
  for (std::size_t i = 0; i < out.nodes.size(); ++i) index[out.nodes[i]] = static_cast<int>(i) + 1;
  std::vector<int> kind, a, b, pivot;
  for (const Rule& r : orientation.rules) {
    kind.push_back(kind_number(r.kind));
    a.push_back(index.at(r.a));
    b.push_back(index.at(r.b));
    pivot.push_back(index.at(r.kind == RuleKind::SameSide ? r.pivot : r.a));
  }
  const int n = static_cast<int>(out.nodes.size());
  out.dzn = fmt::format("n = {};\ntop = {};\nm = {};\nkind = [{}];\na = [{}];\nb = [{}];\np = [{}];\n", n, 2 * n,
                        kind.size(), join(kind), join(a), join(b), join(pivot));
  return out;
}

MiniZincRun solve_minizinc(const MiniZincModel& model, const std::filesystem::path& dir, double time_limit_s) {
  MiniZincRun run;
  std::filesystem::create_directories(dir);
  const auto mzn = dir / "model.mzn", dzn = dir / "data.dzn";
  std::ofstream(mzn) << model.mzn;
  std::ofstream(dzn) << model.dzn;
  const std::string command =
      fmt::format("minizinc --solver gecode --statistics --intermediate --output-time --time-limit {} '{}' '{}' 2>&1",
                  static_cast<long>(time_limit_s * 1000.0), mzn.string(), dzn.string());
  const auto t0 = std::chrono::steady_clock::now();
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) {
    run.status = "error";
    run.output = "cannot start minizinc";
    return run;
  }
  std::string text;
  char buffer[4096];
  for (std::size_t got; (got = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) text.append(buffer, got);
  const int rc = pclose(pipe);
  run.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);
  run.peak_rss_kb = usage.ru_maxrss;
  run.output = text.size() > 2000 ? text.substr(text.size() - 2000) : text;
  if (const auto at = text.rfind("objective="); at != std::string::npos) run.objective = std::atol(text.c_str() + at + 10);
  // "% time elapsed: 1.23 s" follows each solution: the last one is the time to the best.
  if (const auto at = text.rfind("% time elapsed: "); at != std::string::npos)
    run.best_ms = std::atof(text.c_str() + at + 16) * 1000.0;
  run.flat_ms = stat_ms(text, "flatTime");
  run.solve_ms = stat_ms(text, "solveTime");
  if (text.find("=====UNSATISFIABLE=====") != std::string::npos) run.status = "infeasible";
  else if (text.find("==========") != std::string::npos) run.status = "optimal";
  else if (run.objective >= 0) run.status = "feasible";
  else if (text.find("=====UNKNOWN=====") != std::string::npos) run.status = "unknown";
  else run.status = rc == 0 ? "unknown" : "error";
  run.ran = run.status != "error";
  return run;
}

bool minizinc_has_gecode() {
  FILE* pipe = popen("minizinc --solvers 2>/dev/null", "r");
  if (!pipe) return false;
  std::string text;
  char buffer[4096];
  for (std::size_t got; (got = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) text.append(buffer, got);
  return pclose(pipe) == 0 && text.find("org.gecode.gecode") != std::string::npos;
}

}  // namespace mechfab::bench
