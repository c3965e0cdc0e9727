// CBC 2.10 adapter: the only file that includes COIN-OR headers.
//
// The depth problem as a mixed-integer program: l_i, h_i integer in [0, 2N]; each
// disjunctive rule gets binaries and big-M rows with M = 2N + 2, the tightest M for which
// every disjunct can be switched off. Measured against Z3 in docs/performance.md; Z3 stays
// the default (see there). Infeasibility is explained by the Z3 path (unsat cores), so an
// infeasible component is re-solved there.
#include <chrono>
#include <cmath>
#include <map>
#include <set>

#include <CbcModel.hpp>
#include <CoinPackedVector.hpp>
#include <OsiClpSolverInterface.hpp>
#include <fmt/format.h>

#include "mechfab/layout.hpp"

namespace mechfab {
namespace {

using Clock = std::chrono::steady_clock;

class Mip {
 public:
  explicit Mip(int top) : top_(top), m_(top + 2.0) {}

  int add_var(double lo, double hi, double cost) {
    si_.addCol(CoinPackedVector(), lo, hi, cost);
    const int c = si_.getNumCols() - 1;
    si_.setInteger(c);
    return c;
  }
  // Σ coef·x in [lo, hi]
  void row(std::initializer_list<std::pair<int, double>> terms, double lo, double hi) {
    CoinPackedVector v;
    for (const auto& [c, k] : terms) v.insert(c, k);
    si_.addRow(v, lo, hi);
  }

  void node(NodeId n) {
    l_[n] = add_var(0, top_, -1.0);
    h_[n] = add_var(0, top_, 1.0);
    row({{l_[n], 1}, {h_[n], -1}}, -kInf, 0);  // l <= h
  }

  void rule(const Rule& r) {
    const int la = l_.at(r.a), ha = h_.at(r.a), lb = l_.at(r.b), hb = h_.at(r.b);
    switch (r.kind) {
      case RuleKind::Include:
        row({{la, 1}, {lb, -1}}, -kInf, -1);  // l_a < l_b
        row({{hb, 1}, {ha, -1}}, -kInf, -1);  // h_a > h_b
        break;
      case RuleKind::LayerOverlap: {
        const int y = add_var(0, 1, 0);  // y = 0: a above b; y = 1: b above a
        row({{la, 1}, {hb, -1}, {y, m_}}, 2, kInf);
        row({{lb, 1}, {ha, -1}, {y, -m_}}, 2 - m_, kInf);
        break;
      }
      case RuleKind::LayerHinge: {
        const int y = add_var(0, 1, 0);
        row({{la, 1}, {hb, -1}, {y, -m_}}, -kInf, 1);
        row({{la, 1}, {hb, -1}, {y, m_}}, 1, kInf);
        row({{lb, 1}, {ha, -1}, {y, m_}}, -kInf, 1 + m_);
        row({{lb, 1}, {ha, -1}, {y, -m_}}, 1 - m_, kInf);
        break;
      }
      case RuleKind::Interact: {
        const std::pair<int, int> options[4] = {{la, lb}, {la, hb}, {ha, lb}, {ha, hb}};
        CoinPackedVector one;
        for (const auto& [u, v] : options) {
          const int z = add_var(0, 1, 0);
          one.insert(z, 1.0);
          row({{u, 1}, {v, -1}, {z, m_}}, -kInf, m_);
          row({{u, 1}, {v, -1}, {z, -m_}}, -m_, kInf);
        }
        si_.addRow(one, 1, kInf);
        break;
      }
      case RuleKind::ShareLevel:
        row({{la, 1}, {hb, -1}}, -kInf, 0);
        row({{lb, 1}, {ha, -1}}, -kInf, 0);
        break;
      case RuleKind::Below: row({{ha, 1}, {lb, -1}}, -kInf, -1); break;
      case RuleKind::Fuse:
        row({{la, 1}, {hb, -1}}, -kInf, 1);
        row({{lb, 1}, {ha, -1}}, -kInf, 1);
        break;
      case RuleKind::SameSide: {
        const int lp = l_.at(r.pivot), hp = h_.at(r.pivot);
        const int y = add_var(0, 1, 0);  // y = 0: both below the pivot; y = 1: both above it
        for (const int h : {ha, hb}) row({{h, 1}, {lp, -1}, {y, -m_}}, -kInf, -1);  // h < l_p unless y
        for (const int l : {la, lb}) row({{l, 1}, {hp, -1}, {y, -m_}}, 1 - m_, kInf);  // l > h_p if y
        break;
      }
    }
  }

  OsiClpSolverInterface& solver() { return si_; }
  const std::map<NodeId, int>& l() const { return l_; }
  const std::map<NodeId, int>& h() const { return h_; }

 private:
  static constexpr double kInf = 1e30;
  int top_;
  double m_;
  OsiClpSolverInterface si_;
  std::map<NodeId, int> l_, h_;
};

}  // namespace

Result<Layout> solve_depths_cbc(const Orientation& orientation, const SolveOptions& options) {
  const auto start = Clock::now();
  Layout out;
  const int top = 2 * static_cast<int>(orientation.nodes.size());
  for (const auto& nodes : rule_components(orientation)) {
    ++out.components;
    Mip mip(top);
    for (const NodeId n : nodes) mip.node(n);
    const std::set<NodeId> in(nodes.begin(), nodes.end());
    for (const Rule& r : orientation.rules)
      if (in.contains(r.a)) mip.rule(r);
    CbcModel model(mip.solver());
    model.setLogLevel(0);
    model.messageHandler()->setLogLevel(0);
    model.solver()->messageHandler()->setLogLevel(0);
    const double left = options.time_limit_s - std::chrono::duration<double>(Clock::now() - start).count();
    model.setMaximumSeconds(std::max(0.01, left));
    if (options.first_answer) model.setMaximumSolutions(1);
    model.branchAndBound();
    if (model.isProvenInfeasible()) {
      // Explanations come from the Z3 path (unsat cores).
      auto z3 = solve_depths_z3(orientation, options);
      if (z3) z3->solve_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      return z3;
    }
    const double* x = model.bestSolution();
    if (!x) return make_error(ErrorCode::TimeLimit, "CBC found no answer within its time limit");
    long value = 0;
    for (const NodeId n : nodes) {
      const Interval i{static_cast<int>(std::lround(x[mip.l().at(n)])), static_cast<int>(std::lround(x[mip.h().at(n)]))};
      out.intervals[n] = i;
      value += i.h - i.l;
    }
    out.objective += value;
    const bool proven = model.isProvenOptimal();
    out.bound += proven ? value : static_cast<long>(std::ceil(model.getBestPossibleObjValue() - 1e-6));
    if (!proven) out.status = LayoutStatus::Feasible;
  }
  out.solve_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  if (auto bad = check_layout(orientation, out))
    return make_error(ErrorCode::Internal, fmt::format("CBC's answer violates a rule: {}", *bad));
  return out;
}

}  // namespace mechfab
