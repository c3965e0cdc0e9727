// The only file with Eigen and CHOLMOD headers (see cholmod_adapter.hpp).
//
// Choice of factorisation, measured on the 75×75-element chassis grid (11 552 dofs, AMD
// ordering, 62 MFlop per factorisation) with Debian's reference BLAS: simplicial LDLᵀ ≈ 30 ms,
// simplicial LLᵀ ≈ 48 ms, supernodal LLᵀ 34–70 ms (its dense blocks are small on a 2D grid and
// the reference BLAS is slow), Eigen's own SimplicialLLT ≈ 30 ms. So: simplicial LDLᵀ, AMD only
// (METIS/NESDIS give the same fill here and take 20–30 ms to order instead of 3 ms; the
// optimiser re-orders whenever the set of skipped void elements changes).
#include "cholmod_adapter.hpp"

#include <algorithm>
#include <cmath>
#include <string>

// g++ 12 -O3 sees a "null pointer dereference" in Eigen's SparseCompressedBase::nonZeros()
// inlined into CholmodBase::factorize (a Ref built from a compressed matrix: the pointer is never
// null there). Silenced for these headers only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <Eigen/Sparse>
#pragma GCC diagnostic pop

namespace mechfab::chassis {

namespace {
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
}  // namespace

struct SpdSolver::Impl {
  SparseMatrix matrix;
  Eigen::CholmodSimplicialLDLT<SparseMatrix, Eigen::Lower> cholmod;
  bool analysed = false;
  bool factored = false;

  Impl() {
    cholmod_common& c = cholmod.cholmod();
    c.nmethods = 1;
    c.method[0].ordering = CHOLMOD_AMD;
    c.postorder = 1;
    c.print = 0;  // failures come back as our errors, not as lines on stderr
  }
};

SpdSolver::SpdSolver() : impl_(std::make_unique<Impl>()) {}
SpdSolver::~SpdSolver() = default;
SpdSolver::SpdSolver(SpdSolver&&) noexcept = default;
SpdSolver& SpdSolver::operator=(SpdSolver&&) noexcept = default;

int SpdSolver::size() const { return impl_->analysed ? static_cast<int>(impl_->matrix.rows()) : 0; }

Result<void> SpdSolver::analyze(const LowerPattern& p) {
  impl_->analysed = impl_->factored = false;
  const auto n = static_cast<std::size_t>(p.n);
  if (p.n <= 0 || p.column_start.size() != n + 1 || p.column_start.front() != 0 ||
      static_cast<std::size_t>(p.column_start.back()) != p.rows.size())
    return make_error(ErrorCode::Internal, "sparse solver: malformed pattern");
  for (int c = 0; c < p.n; ++c) {
    const int b = p.column_start[c], e = p.column_start[c + 1];
    if (e <= b || p.rows[b] != c || p.rows[e - 1] >= p.n)
      return make_error(ErrorCode::Internal, "sparse solver: column " + std::to_string(c) + " lacks its diagonal");
    for (int k = b + 1; k < e; ++k)
      if (p.rows[k] <= p.rows[k - 1])
        return make_error(ErrorCode::Internal, "sparse solver: unsorted rows in column " + std::to_string(c));
  }
  const std::vector<double> zeros(p.rows.size(), 0.0);
  impl_->matrix = Eigen::Map<const SparseMatrix>(p.n, p.n, static_cast<Eigen::Index>(p.rows.size()),
                                                 p.column_start.data(), p.rows.data(), zeros.data());
  impl_->cholmod.analyzePattern(impl_->matrix);
  if (impl_->cholmod.cholmod().status < CHOLMOD_OK)
    return make_error(ErrorCode::Internal,
                      "CHOLMOD analysis failed (status " + std::to_string(impl_->cholmod.cholmod().status) + ")");
  impl_->analysed = true;
  return {};
}

Result<void> SpdSolver::factorize(std::span<const double> values) {
  impl_->factored = false;
  if (!impl_->analysed || values.size() != static_cast<std::size_t>(impl_->matrix.nonZeros()))
    return make_error(ErrorCode::Internal, "sparse solver: factorize without a matching analysis");
  std::copy(values.begin(), values.end(), impl_->matrix.valuePtr());
  impl_->cholmod.factorize(impl_->matrix);
  if (impl_->cholmod.cholmod().status < CHOLMOD_OK)
    return make_error(ErrorCode::Internal,
                      "CHOLMOD factorisation failed (status " + std::to_string(impl_->cholmod.cholmod().status) + ")");
  if (impl_->cholmod.info() != Eigen::Success)
    return make_error(ErrorCode::BadInput, "the stiffness matrix is not positive definite (a part of the grid is not held)");
  impl_->factored = true;
  return {};
}

Result<void> SpdSolver::solve(std::span<double> columns, int count) {
  const auto n = static_cast<std::size_t>(size());
  if (!impl_->factored || count < 0 || columns.size() != n * static_cast<std::size_t>(count))
    return make_error(ErrorCode::Internal, "sparse solver: solve without a factor or with a wrong size");
  if (count == 0) return {};
  Eigen::Map<Eigen::MatrixXd> b(columns.data(), static_cast<Eigen::Index>(n), count);
  const Eigen::MatrixXd x = impl_->cholmod.solve(b);
  if (impl_->cholmod.info() != Eigen::Success || x.rows() != b.rows() || x.cols() != b.cols())
    return make_error(ErrorCode::Internal, "CHOLMOD solve failed");
  b = x;
  return {};
}

Result<SymmetricEigen> symmetric_eigen(int n, std::span<const double> matrix) {
  if (n < 0 || matrix.size() != static_cast<std::size_t>(n) * static_cast<std::size_t>(n))
    return make_error(ErrorCode::Internal, "symmetric_eigen: wrong matrix size");
  SymmetricEigen out;
  if (n == 0) return out;
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> a(matrix.data(), n, n);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(a);
  if (solver.info() != Eigen::Success) return make_error(ErrorCode::Internal, "symmetric_eigen did not converge");
  out.values.assign(solver.eigenvalues().data(), solver.eigenvalues().data() + n);
  out.vectors.assign(solver.eigenvectors().data(), solver.eigenvectors().data() + static_cast<std::ptrdiff_t>(n) * n);
  return out;
}

}  // namespace mechfab::chassis
