#pragma once
// The depth problem of the layout stage (paper §4.4, `src/layout/z3_solver.cpp`) written as
// MiniZinc, to compare mechfab's solver with a generic CP solver (Gecode through MiniZinc).
// The same model: per node integers 0 <= l <= h <= top (top = 2 × nodes), the same rule kinds
// (include, layer by overlap, layer by hinge, interact, same side of a pivot) with the
// semantics of `check_layout`, the objective Σ (h − l) minimised. Z3
// solves the independent components one after the other; this model holds them all (the
// optimum is the same sum).
#include <filesystem>
#include <string>
#include <vector>

#include "mechfab/layout.hpp"

namespace mechfab::bench {

/// The model text (data-independent) and the data (.dzn) of one orientation.
struct MiniZincModel {
  std::string mzn;
  std::string dzn;
  std::vector<NodeId> nodes;  ///< index i (1-based) in the model is nodes[i - 1]
};
[[nodiscard]] MiniZincModel depth_model_minizinc(const Orientation& orientation);

/// What `minizinc --solver gecode` answered.
struct MiniZincRun {
  bool ran = false;          ///< the process ran and printed something we understood
  std::string status;        ///< "optimal", "feasible" (limit hit), "infeasible", "unknown", "error"
  long objective = -1;       ///< the last solution's Σ (h − l)
  double wall_ms = 0.0;      ///< the whole minizinc process (compilation to FlatZinc included)
  double flat_ms = 0.0;      ///< MiniZinc → FlatZinc
  double solve_ms = 0.0;     ///< Gecode's own solve time
  double best_ms = 0.0;      ///< from the start until the last (best) solution was printed
  long peak_rss_kb = 0;      ///< largest waited-for child's ru_maxrss so far (this one, unless an earlier child was bigger)
  std::string output;        ///< the tail of the output, for errors
};

/// Writes `model.mzn` and `data.dzn` into `dir` and runs
/// `minizinc --solver gecode --statistics --intermediate --output-time --time-limit <ms>`.
[[nodiscard]] MiniZincRun solve_minizinc(const MiniZincModel& model, const std::filesystem::path& dir,
                                         double time_limit_s);

/// True when `minizinc` runs and lists the Gecode solver.
[[nodiscard]] bool minizinc_has_gecode();

}  // namespace mechfab::bench
