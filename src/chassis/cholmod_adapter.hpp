#pragma once
/// The chassis stage's linear algebra, behind one adapter (src/chassis/cholmod_adapter.cpp is
/// the only file that includes Eigen or CHOLMOD): a sparse symmetric positive definite solver
/// that analyses a pattern once and factorises many value sets with it, and a small dense
/// symmetric eigen-decomposition.
#include <memory>
#include <span>
#include <vector>

#include "mechfab/error.hpp"

namespace mechfab::chassis {

/// Sparsity of the lower triangle (row ≥ column) of a symmetric n×n matrix, compressed by
/// columns: rows of column c are rows[column_start[c] .. column_start[c+1]), sorted, diagonal
/// included.
struct LowerPattern {
  int n = 0;
  std::vector<int> column_start;  ///< n + 1 entries
  std::vector<int> rows;          ///< column_start[n] entries
};

/// Sparse Cholesky (LDLᵀ) solver: `analyze` a pattern (fill-reducing ordering and symbolic
/// factorisation), then `factorize` value sets in that pattern and `solve` against the factor.
class SpdSolver {
 public:
  SpdSolver();
  ~SpdSolver();
  SpdSolver(SpdSolver&&) noexcept;
  SpdSolver& operator=(SpdSolver&&) noexcept;
  SpdSolver(const SpdSolver&) = delete;
  SpdSolver& operator=(const SpdSolver&) = delete;

  /// Internal error if the pattern is malformed or CHOLMOD fails.
  [[nodiscard]] Result<void> analyze(const LowerPattern& pattern);
  /// `values[k]` belongs to `pattern.rows[k]`. BadInput if the matrix is not positive definite.
  [[nodiscard]] Result<void> factorize(std::span<const double> values);
  /// `columns` holds `count` right-hand sides of length n one after the other; each is
  /// replaced by its solution.
  [[nodiscard]] Result<void> solve(std::span<double> columns, int count);
  [[nodiscard]] int size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Eigen-decomposition of a dense symmetric matrix.
struct SymmetricEigen {
  std::vector<double> values;   ///< n eigenvalues, ascending
  std::vector<double> vectors;  ///< n×n, column k (entries k·n .. k·n+n) is the unit eigenvector of values[k]
};

/// `matrix`: n×n, row-major (symmetric, so column-major too). Internal error if it does not converge.
[[nodiscard]] Result<SymmetricEigen> symmetric_eigen(int n, std::span<const double> matrix);

}  // namespace mechfab::chassis
