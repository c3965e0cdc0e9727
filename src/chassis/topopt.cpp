// 2D minimum-compliance topology optimisation (paper §6; SIMP after Bendsøe 1989, density
// filter and optimality criteria as in the topology optimisation literature), written from the
// equations:
//
//   min_x  c(ρ) = Σ_t f_tᵀ u_t,  K(ρ) u_t = f_t,  K(ρ) = Σ_e ρ_e^p K_e,
//   ρ = H x / Hs (density filter, passive elements overridden),
//   Σ_{e design} ρ_e = V* ,  ρ_min ≤ x ≤ 1.
//
// The many load frames of a mechanism are folded into few equivalent cases: with F the m×T
// matrix of the forces on the m loaded dofs, c = trace(K⁻¹ F Fᵀ) and the sensitivities only
// depend on F Fᵀ = Σ_k λ_k v_k v_kᵀ, so solving for g_k = √λ_k v_k (k ≤ m) gives exactly the
// same compliance and gradient with ≤ m solves per iteration instead of T.
#include "mechfab/topopt.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <optional>
#include <string>

#include "cholmod_adapter.hpp"

namespace mechfab {
namespace {

using chassis::LowerPattern;
using chassis::SpdSolver;

// The element-to-pattern map holds 64 ints per element: 250 000 elements (500 × 500) is 64 MB.
constexpr long kMaxElements = 250'000;
constexpr double kMaxFilterRadius = 64.0;
// An element whose physical density is within 1 % of rho_min is void for `skip_void_elements`.
constexpr double kVoidSlack = 1.01;
// A stiffness system is reused for a smaller element set while it has at most this many times
// its elements (see reusable()).
constexpr double kReuseSlack = 1.25;
// Eigenvalues of F Fᵀ below this fraction of the largest are round-off of a lower rank.
constexpr double kRankTolerance = 1e-12;
// The equivalent cases leave out the smallest eigenvalues of F Fᵀ whose sum is at most this
// fraction of its trace (Σ_t |f_t|², the load energy of every frame): the directions that
// almost no frame loads. rack-slider's 25 803 frames then give 71 cases instead of 142, half
// the work of each iteration's solve.
constexpr double kLoadTail = 1e-6;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// ρ^p, with the usual p = 3 (and p − 1 = 2) without a pow call per element.
double simp(double rho, double p) {
  if (p == 3.0) return rho * rho * rho;
  if (p == 2.0) return rho * rho;
  return std::pow(rho, p);
}

// ---------------------------------------------------------------------------------------------
// Grid numbering

struct Grid {
  int nx = 0, ny = 0;
  [[nodiscard]] int elements() const { return nx * ny; }
  [[nodiscard]] int nodes() const { return (nx + 1) * (ny + 1); }
  [[nodiscard]] int dofs() const { return 2 * nodes(); }
  [[nodiscard]] std::array<int, 4> element_nodes(int e) const {
    const int i = e % nx, j = e / nx;
    const int n0 = j * (nx + 1) + i;
    return {n0, n0 + 1, n0 + nx + 2, n0 + nx + 1};
  }
  [[nodiscard]] std::array<int, 8> element_dofs(int e) const {
    const auto n = element_nodes(e);
    return {2 * n[0], 2 * n[0] + 1, 2 * n[1], 2 * n[1] + 1, 2 * n[2], 2 * n[2] + 1, 2 * n[3], 2 * n[3] + 1};
  }
};

// The fixed dofs hold a connected elastic body iff they leave no rigid motion
// u = (a − θ y, b + θ x): some x and some y are fixed, and not all fixed x-dofs lie on one
// horizontal line while all fixed y-dofs lie on one vertical line (that would leave the rotation
// about the crossing point). Exact on node indices, no determinant round-off.
struct RigidSupport {
  bool has_x = false, has_y = false, x_rows_differ = false, y_columns_differ = false;
  int x_row = 0, y_column = 0;
  void add(int dof, int nx) {
    const int node = dof / 2, i = node % (nx + 1), j = node / (nx + 1);
    if (dof % 2 == 0) {
      if (has_x && j != x_row) x_rows_differ = true;
      has_x = true;
      x_row = j;
    } else {
      if (has_y && i != y_column) y_columns_differ = true;
      has_y = true;
      y_column = i;
    }
  }
  [[nodiscard]] bool holds() const { return has_x && has_y && (x_rows_differ || y_columns_differ); }
};

// ---------------------------------------------------------------------------------------------
// Validation

Result<void> validate_material(const TopOptProblem& p) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (p.nx < 1 || p.ny < 1 || static_cast<long>(p.nx) * p.ny > kMaxElements)
    return make_error(ErrorCode::BadInput, "topology optimisation: grid " + std::to_string(p.nx) + "x" +
                                               std::to_string(p.ny) + " is empty or larger than " +
                                               std::to_string(kMaxElements) + " elements");
  if (!positive(p.h_mm) || !positive(p.thickness_mm) || !positive(p.young_mpa))
    return make_error(ErrorCode::BadInput, "topology optimisation: element size, thickness and Young's modulus must be "
                                           "positive and finite");
  if (!std::isfinite(p.poisson) || p.poisson <= -1.0 || p.poisson >= 0.5)
    return make_error(ErrorCode::BadInput, "topology optimisation: Poisson ratio " + num(p.poisson) + " not in (-1, 0.5)");
  if (!std::isfinite(p.penal) || p.penal < 1.0 || p.penal > 10.0)
    return make_error(ErrorCode::BadInput, "topology optimisation: penalty " + num(p.penal) + " not in [1, 10]");
  if (!std::isfinite(p.rho_min) || p.rho_min <= 0.0 || p.rho_min >= 1.0)
    return make_error(ErrorCode::BadInput, "topology optimisation: rho_min " + num(p.rho_min) + " not in (0, 1)");
  if (!p.passive.empty() && p.passive.size() != static_cast<std::size_t>(p.nx) * static_cast<std::size_t>(p.ny))
    return make_error(ErrorCode::BadInput, "topology optimisation: " + std::to_string(p.passive.size()) +
                                               " passive flags for " + std::to_string(p.nx * p.ny) + " elements");
  for (const auto v : p.passive)
    if (v > kVoidElement)
      return make_error(ErrorCode::BadInput, "topology optimisation: passive flag " + std::to_string(v) + " is not 0, 1 or 2");
  const Grid g{p.nx, p.ny};
  RigidSupport support;
  for (const int d : p.fixed_dofs) {
    if (d < 0 || d >= g.dofs())
      return make_error(ErrorCode::BadInput, "topology optimisation: fixed dof " + std::to_string(d) + " out of range");
    support.add(d, p.nx);
  }
  if (!support.holds())
    return make_error(ErrorCode::BadInput, "topology optimisation: the fixed dofs do not hold the grid against rigid "
                                           "motion (the stiffness matrix would be singular)");
  for (std::size_t t = 0; t < p.loads.size(); ++t)
    for (const auto& [dof, force] : p.loads[t]) {
      if (dof < 0 || dof >= g.dofs())
        return make_error(ErrorCode::BadInput, "topology optimisation: load case " + std::to_string(t) + " dof " +
                                                   std::to_string(dof) + " out of range");
      if (!std::isfinite(force))
        return make_error(ErrorCode::BadInput, "topology optimisation: load case " + std::to_string(t) + " force is not finite");
    }
  return {};
}

Result<void> validate_density(const TopOptProblem& p, const std::vector<double>& density) {
  if (density.size() != static_cast<std::size_t>(p.nx) * static_cast<std::size_t>(p.ny))
    return make_error(ErrorCode::BadInput, "topology optimisation: " + std::to_string(density.size()) +
                                               " densities for " + std::to_string(p.nx * p.ny) + " elements");
  for (const double r : density)
    if (!std::isfinite(r) || r <= 0.0 || r > 1.0)
      return make_error(ErrorCode::BadInput, "topology optimisation: density " + num(r) + " not in (0, 1]");
  return {};
}

Result<void> validate_optimisation(const TopOptProblem& p) {
  if (!std::isfinite(p.filter_radius) || p.filter_radius <= 0.0 || p.filter_radius > kMaxFilterRadius)
    return make_error(ErrorCode::BadInput, "topology optimisation: filter radius " + num(p.filter_radius) +
                                               " not in (0, " + num(kMaxFilterRadius) + "]");
  if (!std::isfinite(p.volume_fraction) || p.volume_fraction <= 0.0 || p.volume_fraction > 1.0)
    return make_error(ErrorCode::BadInput, "topology optimisation: volume fraction " + num(p.volume_fraction) +
                                               " not in (0, 1]");
  if (p.max_iterations < 1)
    return make_error(ErrorCode::BadInput, "topology optimisation: max_iterations must be at least 1");
  if (!std::isfinite(p.tolerance) || p.tolerance < 0.0)
    return make_error(ErrorCode::BadInput, "topology optimisation: tolerance must be finite and non-negative");
  if (!std::isfinite(p.move_limit) || p.move_limit <= 0.0 || p.move_limit > 1.0)
    return make_error(ErrorCode::BadInput, "topology optimisation: move limit " + num(p.move_limit) + " not in (0, 1]");
  if (!std::isfinite(p.damping) || p.damping <= 0.0 || p.damping > 1.0)
    return make_error(ErrorCode::BadInput, "topology optimisation: damping " + num(p.damping) + " not in (0, 1]");
  return {};
}

std::vector<char> fixed_mask(const TopOptProblem& p) {
  std::vector<char> fixed(static_cast<std::size_t>(Grid{p.nx, p.ny}.dofs()), 0);
  for (const int d : p.fixed_dofs) fixed[static_cast<std::size_t>(d)] = 1;
  return fixed;
}

// ---------------------------------------------------------------------------------------------
// Load cases restricted to the loaded free dofs

struct LoadSet {
  std::vector<int> dofs;       // loaded free dofs, ascending
  std::vector<double> forces;  // count × dofs.size(), case after case
  int count = 0;
};

LoadSet direct_loads(const TopOptProblem& p, const std::vector<char>& fixed) {
  LoadSet s;
  for (const auto& c : p.loads)
    for (const auto& [dof, force] : c)
      if (!fixed[static_cast<std::size_t>(dof)] && force != 0.0) s.dofs.push_back(dof);
  std::sort(s.dofs.begin(), s.dofs.end());
  s.dofs.erase(std::unique(s.dofs.begin(), s.dofs.end()), s.dofs.end());
  const std::size_t m = s.dofs.size();
  s.count = static_cast<int>(p.loads.size());
  s.forces.assign(m * p.loads.size(), 0.0);
  for (std::size_t t = 0; t < p.loads.size(); ++t)
    for (const auto& [dof, force] : p.loads[t]) {
      const auto it = std::lower_bound(s.dofs.begin(), s.dofs.end(), dof);
      if (it != s.dofs.end() && *it == dof) s.forces[t * m + static_cast<std::size_t>(it - s.dofs.begin())] += force;
    }
  return s;
}

// F Fᵀ = Σ_k λ_k v_k v_kᵀ on the loaded dofs; the cases √λ_k v_k have the same F Fᵀ.
Result<LoadSet> equivalent_loads(const LoadSet& direct) {
  const std::size_t m = direct.dofs.size();
  std::vector<double> fft(m * m, 0.0);
  for (int t = 0; t < direct.count; ++t) {
    const double* f = direct.forces.data() + static_cast<std::size_t>(t) * m;
    for (std::size_t a = 0; a < m; ++a)
      for (std::size_t b = 0; b < m; ++b) fft[a * m + b] += f[a] * f[b];
  }
  auto eig = chassis::symmetric_eigen(static_cast<int>(m), fft);
  if (!eig) return std::unexpected(eig.error());
  LoadSet s;
  s.dofs = direct.dofs;
  const double largest = m ? std::max(0.0, eig->values.back()) : 0.0;
  double trace = 0.0;
  for (const double v : eig->values) trace += std::max(0.0, v);
  // The eigenvalues come in ascending order: the tail left out is a prefix.
  double tail = 0.0;
  std::size_t from = 0;
  while (from < m && tail + std::max(0.0, eig->values[from]) <= kLoadTail * trace) tail += std::max(0.0, eig->values[from++]);
  for (std::size_t k = from; k < m; ++k) {
    const double lambda = eig->values[k];
    if (!(lambda > kRankTolerance * largest)) continue;
    const double scale = std::sqrt(lambda);
    for (std::size_t a = 0; a < m; ++a) s.forces.push_back(scale * eig->vectors[k * m + a]);
    ++s.count;
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Stiffness system on a set of elements: a fixed sparsity pattern, the map from element
// matrix entries to pattern slots, and the symbolic factorisation — built once per element set
// and reused by every factorisation with that set (the pattern does not depend on ρ).

class StiffnessSystem {
 public:
  static Result<StiffnessSystem> build(const Grid& g, const std::vector<char>& fixed, const std::vector<char>& kept,
                                       const std::array<double, 64>& ke) {
    StiffnessSystem s;
    s.grid_ = g;
    s.ke_ = ke;
    s.kept_ = kept;
    std::vector<char> node_in(static_cast<std::size_t>(g.nodes()), 0);
    for (int e = 0; e < g.elements(); ++e)
      if (kept[static_cast<std::size_t>(e)]) {
        s.elements_.push_back(e);
        for (const int n : g.element_nodes(e)) node_in[static_cast<std::size_t>(n)] = 1;
      }
    s.free_.assign(static_cast<std::size_t>(g.dofs()), -1);
    int n_free = 0;
    for (int d = 0; d < g.dofs(); ++d)
      if (node_in[static_cast<std::size_t>(d / 2)] && !fixed[static_cast<std::size_t>(d)]) s.free_[static_cast<std::size_t>(d)] = n_free++;
    if (n_free == 0) return make_error(ErrorCode::BadInput, "topology optimisation: every dof is fixed");

    // Column of free dof d: the free dofs ≥ d of the nodes that share a kept element with d's
    // node. Nodes are visited in index order and dofs are numbered in that order, so columns
    // come out in order and rows sorted.
    LowerPattern& p = s.pattern_;
    p.n = n_free;
    p.column_start.reserve(static_cast<std::size_t>(n_free) + 1);
    p.column_start.push_back(0);
    const int w = g.nx + 1;
    for (int a = 0; a < g.nodes(); ++a) {
      if (!node_in[static_cast<std::size_t>(a)]) continue;
      const int ia = a % w, ja = a / w;
      std::array<int, 16> near{};
      int count = 0;
      for (int dj = -1; dj <= 0; ++dj)
        for (int di = -1; di <= 0; ++di) {
          const int i = ia + di, j = ja + dj;
          if (i < 0 || j < 0 || i >= g.nx || j >= g.ny || !kept[static_cast<std::size_t>(j * g.nx + i)]) continue;
          for (const int b : g.element_nodes(j * g.nx + i))
            if (b >= a) near[static_cast<std::size_t>(count++)] = b;
        }
      std::sort(near.begin(), near.begin() + count);
      count = static_cast<int>(std::unique(near.begin(), near.begin() + count) - near.begin());
      for (int c = 0; c < 2; ++c) {
        const int d = 2 * a + c;
        if (s.free_[static_cast<std::size_t>(d)] < 0) continue;
        for (int k = 0; k < count; ++k)
          for (int cb = 0; cb < 2; ++cb) {
            const int d2 = 2 * near[static_cast<std::size_t>(k)] + cb;
            if (d2 >= d && s.free_[static_cast<std::size_t>(d2)] >= 0) p.rows.push_back(s.free_[static_cast<std::size_t>(d2)]);
          }
        p.column_start.push_back(static_cast<int>(p.rows.size()));
      }
    }

    s.scatter_.assign(s.elements_.size() * 64, -1);
    for (std::size_t k = 0; k < s.elements_.size(); ++k) {
      const auto dofs = g.element_dofs(s.elements_[k]);
      for (int a = 0; a < 8; ++a)
        for (int b = 0; b < 8; ++b) {
          const int r = s.free_[static_cast<std::size_t>(dofs[static_cast<std::size_t>(a)])];
          const int c = s.free_[static_cast<std::size_t>(dofs[static_cast<std::size_t>(b)])];
          if (r < 0 || c < 0 || r < c) continue;
          const auto first = p.rows.begin() + p.column_start[static_cast<std::size_t>(c)];
          const auto last = p.rows.begin() + p.column_start[static_cast<std::size_t>(c) + 1];
          const auto it = std::lower_bound(first, last, r);
          if (it == last || *it != r) return make_error(ErrorCode::Internal, "stiffness pattern misses an element entry");
          s.scatter_[k * 64 + static_cast<std::size_t>(a * 8 + b)] = static_cast<int>(it - p.rows.begin());
        }
    }
    s.values_.assign(p.rows.size(), 0.0);
    if (auto r = s.solver_.analyze(p); !r) return std::unexpected(r.error());
    return s;
  }

  [[nodiscard]] const std::vector<char>& kept() const { return kept_; }
  [[nodiscard]] const std::vector<int>& elements() const { return elements_; }

  // K = Σ_e scale[e] K_e over the kept elements, factorised.
  Result<void> factorize(const std::vector<double>& scale) {
    std::fill(values_.begin(), values_.end(), 0.0);
    for (std::size_t k = 0; k < elements_.size(); ++k) {
      const double s = scale[static_cast<std::size_t>(elements_[k])];
      const int* slot = scatter_.data() + k * 64;
      for (int t = 0; t < 64; ++t)
        if (slot[t] >= 0) values_[static_cast<std::size_t>(slot[t])] += s * ke_[static_cast<std::size_t>(t)];
    }
    return solver_.factorize(values_);
  }

  // Displacements on every dof (case after case, dofs() each) of the load cases.
  Result<std::vector<double>> solve(const LoadSet& loads) {
    const auto n = static_cast<std::size_t>(pattern_.n), m = loads.dofs.size();
    const auto cases = static_cast<std::size_t>(loads.count);
    std::vector<double> rhs(n * cases, 0.0);
    for (std::size_t a = 0; a < m; ++a) {
      const int row = free_[static_cast<std::size_t>(loads.dofs[a])];
      if (row < 0) return make_error(ErrorCode::Internal, "a loaded dof is outside the stiffness system");
      for (std::size_t t = 0; t < cases; ++t) rhs[t * n + static_cast<std::size_t>(row)] = loads.forces[t * m + a];
    }
    if (auto r = solver_.solve(rhs, loads.count); !r) return std::unexpected(r.error());
    const auto nd = static_cast<std::size_t>(grid_.dofs());
    std::vector<double> u(nd * cases, 0.0);
    for (std::size_t d = 0; d < nd; ++d) {
      const int row = free_[d];
      if (row < 0) continue;
      for (std::size_t t = 0; t < cases; ++t) u[t * nd + d] = rhs[t * n + static_cast<std::size_t>(row)];
    }
    for (const double v : u)
      if (!std::isfinite(v)) return make_error(ErrorCode::Internal, "the displacement solve produced a non-finite value");
    return u;
  }

 private:
  Grid grid_;
  std::array<double, 64> ke_{};
  std::vector<char> kept_;
  std::vector<int> elements_;
  std::vector<int> free_;
  LowerPattern pattern_;
  std::vector<int> scatter_;
  std::vector<double> values_;
  SpdSolver solver_;
};

// Compliance Σ f·u and, per kept element, the strain energy sum Σ_cases u_eᵀ K_e u_e (of the
// solid element; the element's own energy is ρ^p times it).
struct Energies {
  double compliance = 0;
  std::vector<double> element;
};

Result<Energies> solve_energies(StiffnessSystem& system, const Grid& g, const std::vector<double>& density, double penal,
                                const std::array<double, 64>& ke, const LoadSet& loads) {
  std::vector<double> scale(density.size());
  for (std::size_t e = 0; e < density.size(); ++e) scale[e] = simp(density[e], penal);
  if (auto r = system.factorize(scale); !r) return std::unexpected(r.error());
  auto u = system.solve(loads);
  if (!u) return std::unexpected(u.error());
  Energies out;
  out.element.assign(density.size(), 0.0);
  const auto nd = static_cast<std::size_t>(g.dofs()), m = loads.dofs.size();
  for (std::size_t t = 0; t < static_cast<std::size_t>(loads.count); ++t) {
    const double* ut = u->data() + t * nd;
    for (std::size_t a = 0; a < m; ++a) out.compliance += loads.forces[t * m + a] * ut[loads.dofs[a]];
    for (const int e : system.elements()) {
      const auto dofs = g.element_dofs(e);
      std::array<double, 8> ue{};
      for (int a = 0; a < 8; ++a) ue[static_cast<std::size_t>(a)] = ut[dofs[static_cast<std::size_t>(a)]];
      double energy = 0;
      for (int a = 0; a < 8; ++a) {
        double row = 0;
        for (int b = 0; b < 8; ++b) row += ke[static_cast<std::size_t>(a * 8 + b)] * ue[static_cast<std::size_t>(b)];
        energy += ue[static_cast<std::size_t>(a)] * row;
      }
      out.element[static_cast<std::size_t>(e)] += energy;
    }
  }
  if (!std::isfinite(out.compliance) || out.compliance < 0)
    return make_error(ErrorCode::Internal, "the compliance is not a finite non-negative number");
  return out;
}

// ---------------------------------------------------------------------------------------------
// Density filter ρ̃_e = Σ_j w_ej x_j / Σ_j w_ej, w_ej = max(0, r − |c_e − c_j|) (centres in elements).

class DensityFilter {
 public:
  DensityFilter(const Grid& g, double radius) : grid_(g) {
    const int reach = static_cast<int>(std::ceil(radius));
    for (int dj = -reach; dj <= reach; ++dj)
      for (int di = -reach; di <= reach; ++di) {
        const double w = radius - std::hypot(di, dj);
        if (w > 0) stencil_.push_back({di, dj, w});
      }
    sum_.assign(static_cast<std::size_t>(g.elements()), 0.0);
    const std::vector<double> ones(sum_.size(), 1.0);
    weigh(ones, sum_);
  }

  [[nodiscard]] std::vector<double> apply(const std::vector<double>& x) const {
    std::vector<double> y(x.size(), 0.0);
    weigh(x, y);
    for (std::size_t e = 0; e < y.size(); ++e) y[e] /= sum_[e];
    return y;
  }

  // ∂/∂x_j of Σ_e g_e ρ̃_e: Σ_e w_ej g_e / Σ_k w_ek (the weights are symmetric).
  [[nodiscard]] std::vector<double> transpose(const std::vector<double>& g) const {
    std::vector<double> scaled(g.size()), y(g.size(), 0.0);
    for (std::size_t e = 0; e < g.size(); ++e) scaled[e] = g[e] / sum_[e];
    weigh(scaled, y);
    return y;
  }

 private:
  struct Tap {
    int di, dj;
    double w;
  };
  void weigh(const std::vector<double>& x, std::vector<double>& y) const {
    for (int j = 0; j < grid_.ny; ++j)
      for (int i = 0; i < grid_.nx; ++i) {
        double s = 0;
        for (const Tap& t : stencil_) {
          const int a = i + t.di, b = j + t.dj;
          if (a >= 0 && b >= 0 && a < grid_.nx && b < grid_.ny) s += t.w * x[static_cast<std::size_t>(b * grid_.nx + a)];
        }
        y[static_cast<std::size_t>(j * grid_.nx + i)] += s;
      }
  }
  Grid grid_;
  std::vector<Tap> stencil_;
  std::vector<double> sum_;
};

// ---------------------------------------------------------------------------------------------
// Skipping void elements (TopOptProblem::skip_void_elements)
//
// Kept: the elements above rho_min, plus the elements around the loaded nodes; then every
// 4-connected piece of them that the fixed dofs do not hold is dropped (it would make K
// singular; in the full grid it hangs on ρ_min^p material and carries nothing). Edge-sharing
// elements form a rigid piece, so a held piece has a positive definite stiffness whatever the
// densities. No ring of void is kept around the structure: the filter already spreads a grey
// border around solid design variables, and the growth of the structure comes through the
// filter from the sensitivities of kept elements; a void element's own sensitivity, ρ_min^(p−1)
// times a solid one, never moves it off its bound (measured: keeping a ring changed nothing in
// the benchmark's search and cost a third more time).
// Returns nothing when the full grid must be used (a loaded node lies on a dropped piece).
std::optional<std::vector<char>> kept_elements(const Grid& g, const std::vector<double>& density, double rho_min,
                                               const std::vector<char>& fixed, const LoadSet& loads) {
  const int nx = g.nx, ny = g.ny, ne = g.elements();
  std::vector<char> kept(static_cast<std::size_t>(ne), 0);
  const double threshold = rho_min * kVoidSlack;
  for (std::size_t e = 0; e < kept.size(); ++e) kept[e] = density[e] > threshold;
  std::vector<int> loaded_nodes;
  for (const int d : loads.dofs) loaded_nodes.push_back(d / 2);
  for (const int n : loaded_nodes) {
    const int i = n % (nx + 1), j = n / (nx + 1);
    for (int b = std::max(0, j - 1); b <= std::min(ny - 1, j); ++b)
      for (int a = std::max(0, i - 1); a <= std::min(nx - 1, i); ++a) kept[static_cast<std::size_t>(b * nx + a)] = 1;
  }
  // Pieces: flood fill over edge neighbours; drop those without a full support.
  std::vector<int> piece(static_cast<std::size_t>(ne), -1), stack, members;
  int pieces = 0;
  for (int seed = 0; seed < ne; ++seed) {
    if (!kept[static_cast<std::size_t>(seed)] || piece[static_cast<std::size_t>(seed)] >= 0) continue;
    RigidSupport support;
    members.clear();
    stack.assign(1, seed);
    piece[static_cast<std::size_t>(seed)] = pieces;
    while (!stack.empty()) {
      const int e = stack.back();
      stack.pop_back();
      members.push_back(e);
      for (const int d : g.element_dofs(e))
        if (fixed[static_cast<std::size_t>(d)]) support.add(d, nx);
      const int i = e % nx, j = e / nx;
      const int nb[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[1] < 0 || q[0] >= nx || q[1] >= ny) continue;
        const int f = q[1] * nx + q[0];
        if (kept[static_cast<std::size_t>(f)] && piece[static_cast<std::size_t>(f)] < 0) {
          piece[static_cast<std::size_t>(f)] = pieces;
          stack.push_back(f);
        }
      }
    }
    ++pieces;
    if (!support.holds())
      for (const int e : members) kept[static_cast<std::size_t>(e)] = 0;
  }
  // Every loaded node must still belong to a kept element.
  for (const int n : loaded_nodes) {
    const int i = n % (nx + 1), j = n / (nx + 1);
    bool on = false;
    for (int b = std::max(0, j - 1); b <= std::min(ny - 1, j); ++b)
      for (int a = std::max(0, i - 1); a <= std::min(nx - 1, i); ++a) on = on || kept[static_cast<std::size_t>(b * nx + a)];
    if (!on) return std::nullopt;
  }
  return kept;
}

// A system built on element set `have` serves the set `want` if it contains it and is not much
// larger: any set that passed kept_elements stays positive definite whatever the densities (they
// are all ≥ ρ_min), and the extra elements only make the solve more exact. Re-analysing the
// pattern (AMD ordering, symbolic factorisation) at every small change of the void set cost a
// third as much as the factorisations themselves (205 rebuilds in 350 iterations on the
// benchmark; 26 with this rule, the results unchanged).
bool reusable(const std::vector<char>& have, const std::vector<char>& want) {
  std::size_t n_have = 0, n_want = 0;
  for (std::size_t e = 0; e < want.size(); ++e) {
    if (want[e] && !have[e]) return false;
    n_have += have[e] != 0;
    n_want += want[e] != 0;
  }
  return static_cast<double>(n_have) <= kReuseSlack * static_cast<double>(n_want);
}

// ---------------------------------------------------------------------------------------------
// Optimality criteria: x_new = clamp(x (−∂c/∂x / (λ ∂V/∂x))^η, x ± move, [ρ_min, 1]), λ by
// a bracketing search so that the physical volume Σ dv_j x_j meets the target (the filtered
// volume is linear in x, so no filtering inside the search).

std::vector<double> oc_update(const std::vector<double>& x, const std::vector<double>& dc, const std::vector<double>& dv,
                              const std::vector<char>& design, double target, const TopOptProblem& p) {
  const std::size_t n = x.size();
  // x_j (B_j / λ)^η = a_j λ^(−η) with a_j = x_j B_j^η: one pow per λ instead of one per element.
  std::vector<double> a(n, 0.0), lo(n), hi(n);
  double largest = 0, fixed_volume = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (!design[j]) {
      fixed_volume += dv[j] * x[j];
      continue;
    }
    const double ratio = dv[j] > 0 ? std::max(0.0, -dc[j]) / dv[j] : 0.0;
    largest = std::max(largest, ratio);
    a[j] = x[j] * (p.damping == 0.5 ? std::sqrt(ratio) : std::pow(ratio, p.damping));
    lo[j] = std::max(p.rho_min, x[j] - p.move_limit);
    hi[j] = std::min(1.0, x[j] + p.move_limit);
  }
  if (!(largest > 0)) return x;  // no sensitivity at all: nothing to improve
  // With s = λ^(−η) the volume V(s) = Σ dv_j clamp(a_j s, lo_j, hi_j) is piecewise linear and
  // increasing: regula falsi (Illinois) on s finds the multiplier in a handful of sweeps where
  // bisection on λ to the same volume precision takes 30-40 (and each sweep visits every
  // element). Every fourth step is a geometric bisection, so huge brackets still shrink.
  std::vector<double> out = x;
  const auto volume_at = [&](double scale) {
    double v = fixed_volume;
    for (std::size_t j = 0; j < n; ++j) {
      if (!design[j]) continue;
      out[j] = std::clamp(a[j] * scale, lo[j], hi[j]);
      v += dv[j] * out[j];
    }
    return v;
  };
  double s_lo = std::numeric_limits<double>::infinity(), s_hi = 0;
  for (std::size_t j = 0; j < n; ++j)
    if (design[j] && a[j] > 0) {
      s_lo = std::min(s_lo, lo[j] / a[j]);  // below: every element on its lower bound
      s_hi = std::max(s_hi, hi[j] / a[j]);  // above: every element on its upper bound
    }
  double v_lo = volume_at(s_lo) - target;
  if (v_lo >= 0) return out;  // even the least material exceeds the target
  double v_hi = volume_at(s_hi) - target;
  if (v_hi <= 0) return out;  // even the most material stays below it
  const double tolerance = 1e-10 * std::max(target, 1e-300);
  int kept_side = 0;
  double v = v_hi;
  for (int k = 0; k < 200 && std::abs(v) > tolerance && s_hi - s_lo > 1e-14 * s_hi; ++k) {
    double s = (s_lo * v_hi - s_hi * v_lo) / (v_hi - v_lo);
    if (k % 4 == 3 || !(s > s_lo && s < s_hi)) s = s_lo > 0 ? std::sqrt(s_lo * s_hi) : 0.5 * (s_lo + s_hi);
    v = volume_at(s) - target;
    if (v < 0) {
      if (kept_side == 1) v_hi *= 0.5;  // Illinois: the high end stayed twice
      s_lo = s, v_lo = v, kept_side = 1;
    } else {
      if (kept_side == -1) v_lo *= 0.5;
      s_hi = s, v_hi = v, kept_side = -1;
    }
  }
  if (v > tolerance) volume_at(s_lo);  // the side that does not exceed the target
  return out;
}

struct Prepared {
  Grid grid;
  std::vector<char> fixed;
  std::array<double, 64> ke{};
  LoadSet loads;  // equivalent cases
};

Result<Prepared> prepare(const TopOptProblem& p) {
  if (auto r = validate_material(p); !r) return std::unexpected(r.error());
  if (auto r = validate_optimisation(p); !r) return std::unexpected(r.error());
  Prepared out;
  out.grid = Grid{p.nx, p.ny};
  out.fixed = fixed_mask(p);
  out.ke = element_stiffness(p.young_mpa, p.poisson, p.thickness_mm);
  auto eq = equivalent_loads(direct_loads(p, out.fixed));
  if (!eq) return std::unexpected(eq.error());
  if (eq->count == 0)
    return make_error(ErrorCode::BadInput, "topology optimisation: no load acts on a free dof (nothing to optimise)");
  out.loads = std::move(*eq);
  return out;
}

// One optimisation on a prepared problem. `system` is reused while reusable() allows, across
// calls too (search_area passes the same cache to every optimisation).
Result<TopOptResult> run_optimisation(const TopOptProblem& p, const Prepared& prep, const std::vector<double>* warm_start,
                                      std::optional<StiffnessSystem>& system) {
  const Grid& g = prep.grid;
  const auto ne = static_cast<std::size_t>(g.elements());
  const auto kind = [&](std::size_t e) { return p.passive.empty() ? kDesignElement : p.passive[e]; };
  std::vector<char> design(ne);
  std::size_t n_design = 0;
  for (std::size_t e = 0; e < ne; ++e) n_design += (design[e] = kind(e) == kDesignElement);
  if (n_design == 0) return make_error(ErrorCode::BadInput, "topology optimisation: every element is passive");
  if (warm_start && warm_start->size() != ne)
    return make_error(ErrorCode::BadInput, "topology optimisation: warm start has " + std::to_string(warm_start->size()) +
                                               " values for " + std::to_string(ne) + " elements");

  std::vector<double> x(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    if (kind(e) == kSolidElement) x[e] = 1.0;
    else if (kind(e) == kVoidElement) x[e] = p.rho_min;
    else if (warm_start) {
      const double w = (*warm_start)[e];
      if (!std::isfinite(w)) return make_error(ErrorCode::BadInput, "topology optimisation: warm start is not finite");
      x[e] = std::clamp(w, p.rho_min, 1.0);
    } else x[e] = std::max(p.volume_fraction, p.rho_min);
  }

  const DensityFilter filter(g, p.filter_radius);
  std::vector<double> design_indicator(ne);
  for (std::size_t e = 0; e < ne; ++e) design_indicator[e] = design[e];
  const std::vector<double> dv = filter.transpose(design_indicator);
  const double target = p.volume_fraction * static_cast<double>(n_design);
  const std::vector<char> everything(ne, 1);

  TopOptResult out;
  out.equivalent_load_cases = prep.loads.count;
  double change = std::numeric_limits<double>::infinity();
  for (int it = 1;; ++it) {
    if (p.deadline.expired())
      return make_error(ErrorCode::TimeLimit, "the chassis optimisation stopped at iteration " + std::to_string(it));
    std::vector<double> rho = filter.apply(x);
    for (std::size_t e = 0; e < ne; ++e)
      if (!design[e]) rho[e] = x[e];

    std::optional<std::vector<char>> kept;
    if (p.skip_void_elements) kept = kept_elements(g, rho, p.rho_min, prep.fixed, prep.loads);
    const std::vector<char>& want = kept ? *kept : everything;
    if (!system || !reusable(system->kept(), want)) {
      auto s = StiffnessSystem::build(g, prep.fixed, want, prep.ke);
      if (!s) return std::unexpected(s.error());
      system.emplace(std::move(*s));
    }
    auto energies = solve_energies(*system, g, rho, p.penal, prep.ke, prep.loads);
    if (!energies) return std::unexpected(energies.error());

    out.compliance_history.push_back(energies->compliance);
    out.iterations = it;
    out.compliance = energies->compliance;
    out.density = rho;
    out.design = x;
    out.converged = it > 1 && change < p.tolerance;
    if (out.converged || it >= p.max_iterations) break;

    std::vector<double> dc(ne, 0.0);
    for (std::size_t e = 0; e < ne; ++e)
      if (design[e]) dc[e] = -p.penal * simp(rho[e], p.penal - 1.0) * energies->element[e];
    std::vector<double> x_new = oc_update(x, filter.transpose(dc), dv, design, target, p);
    change = 0;
    for (std::size_t e = 0; e < ne; ++e) change = std::max(change, std::abs(x_new[e] - x[e]));
    x = std::move(x_new);
  }
  return out;
}

Result<ComplianceEvaluation> evaluate_full(const TopOptProblem& p, const std::vector<double>& density, const LoadSet& loads,
                                           const Prepared& prep) {
  const std::vector<char> everything(density.size(), 1);
  auto system = StiffnessSystem::build(prep.grid, prep.fixed, everything, prep.ke);
  if (!system) return std::unexpected(system.error());
  auto en = solve_energies(*system, prep.grid, density, p.penal, prep.ke, loads);
  if (!en) return std::unexpected(en.error());
  ComplianceEvaluation out;
  out.compliance = en->compliance;
  out.solves = loads.count;
  out.sensitivity = std::move(en->element);
  for (std::size_t e = 0; e < density.size(); ++e) out.sensitivity[e] *= -p.penal * std::pow(density[e], p.penal - 1.0);
  return out;
}

Result<Prepared> prepare_fem(const TopOptProblem& p, const std::vector<double>& density) {
  if (auto r = validate_material(p); !r) return std::unexpected(r.error());
  if (auto r = validate_density(p, density); !r) return std::unexpected(r.error());
  Prepared prep;
  prep.grid = Grid{p.nx, p.ny};
  prep.fixed = fixed_mask(p);
  prep.ke = element_stiffness(p.young_mpa, p.poisson, p.thickness_mm);
  return prep;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::array<double, 64> element_stiffness(double young, double poisson, double thickness) {
  // K = t ∫∫ Bᵀ D B over the unit square; B scales as 1/h and the area as h², so K does not
  // depend on h. The integrand is at most quadratic in each coordinate: 2×2 Gauss is exact.
  const double f = young / (1.0 - poisson * poisson);
  const double d[3][3] = {{f, f * poisson, 0}, {f * poisson, f, 0}, {0, 0, f * (1.0 - poisson) / 2.0}};
  const double corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const double g = 0.5 / std::sqrt(3.0);
  const double points[2] = {0.5 - g, 0.5 + g};
  std::array<double, 64> k{};
  for (const double s : points)
    for (const double t : points) {
      double b[3][8] = {};
      for (int a = 0; a < 4; ++a) {
        const double ls = corner[a][0] ? s : 1.0 - s, lt = corner[a][1] ? t : 1.0 - t;
        const double dx = (corner[a][0] ? 1.0 : -1.0) * lt;  // ∂N_a/∂x
        const double dy = (corner[a][1] ? 1.0 : -1.0) * ls;  // ∂N_a/∂y
        b[0][2 * a] = dx;
        b[1][2 * a + 1] = dy;
        b[2][2 * a] = dy;
        b[2][2 * a + 1] = dx;
      }
      for (int r = 0; r < 8; ++r)
        for (int c = 0; c < 8; ++c) {
          double v = 0;
          for (int m = 0; m < 3; ++m)
            for (int q = 0; q < 3; ++q) v += b[m][r] * d[m][q] * b[q][c];
          k[static_cast<std::size_t>(r * 8 + c)] += 0.25 * thickness * v;  // Gauss weight (1/2)² per point
        }
    }
  return k;
}

Result<std::vector<std::vector<double>>> solve_all(const TopOptProblem& problem, const std::vector<double>& density) {
  auto prep = prepare_fem(problem, density);
  if (!prep) return std::unexpected(prep.error());
  const LoadSet loads = direct_loads(problem, prep->fixed);
  std::vector<std::vector<double>> out;
  if (loads.count == 0) return out;
  auto system = StiffnessSystem::build(prep->grid, prep->fixed, std::vector<char>(density.size(), 1), prep->ke);
  if (!system) return std::unexpected(system.error());
  std::vector<double> scale(density.size());
  for (std::size_t e = 0; e < density.size(); ++e) scale[e] = std::pow(density[e], problem.penal);
  if (auto r = system->factorize(scale); !r) return std::unexpected(r.error());
  auto u = system->solve(loads);
  if (!u) return std::unexpected(u.error());
  const auto nd = static_cast<std::size_t>(prep->grid.dofs());
  for (std::size_t t = 0; t < static_cast<std::size_t>(loads.count); ++t)
    out.emplace_back(u->begin() + static_cast<std::ptrdiff_t>(t * nd), u->begin() + static_cast<std::ptrdiff_t>((t + 1) * nd));
  return out;
}

Result<double> compliance(const TopOptProblem& problem, const std::vector<double>& density) {
  auto u = solve_all(problem, density);
  if (!u) return std::unexpected(u.error());
  double c = 0;
  for (std::size_t t = 0; t < u->size(); ++t)
    for (const auto& [dof, force] : problem.loads[t]) c += force * (*u)[t][static_cast<std::size_t>(dof)];
  return c;
}

Result<ComplianceEvaluation> evaluate_compliance(const TopOptProblem& problem, const std::vector<double>& density,
                                                 LoadReduction reduction) {
  auto prep = prepare_fem(problem, density);
  if (!prep) return std::unexpected(prep.error());
  LoadSet loads = direct_loads(problem, prep->fixed);
  if (reduction == LoadReduction::Equivalent) {
    auto eq = equivalent_loads(loads);
    if (!eq) return std::unexpected(eq.error());
    loads = std::move(*eq);
  }
  if (loads.count == 0 || loads.dofs.empty()) {
    ComplianceEvaluation none;
    none.sensitivity.assign(density.size(), 0.0);
    return none;
  }
  return evaluate_full(problem, density, loads, *prep);
}

Result<TopOptResult> optimize_topology(const TopOptProblem& problem, const std::vector<double>* warm_start) {
  auto prep = prepare(problem);
  if (!prep) return std::unexpected(prep.error());
  std::optional<StiffnessSystem> system;
  return run_optimisation(problem, *prep, warm_start, system);
}

std::vector<double> box_smoothed(int nx, int ny, const std::vector<double>& density) {
  std::vector<double> out(density.size(), 0.0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      double sum = 0.0;
      int n = 0;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int a = i + di, b = j + dj;
          if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
          sum += density[static_cast<std::size_t>(b * nx + a)];
          ++n;
        }
      out[static_cast<std::size_t>(j * nx + i)] = sum / n;
    }
  return out;
}

Result<bool> groups_connected(int nx, int ny, const std::vector<double>& density,
                              const std::vector<std::vector<int>>& must_connect, double iso) {
  if (nx < 1 || ny < 1 || density.size() != static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny))
    return make_error(ErrorCode::BadInput, "connectivity: density size does not match the grid");
  if (!std::isfinite(iso)) return make_error(ErrorCode::BadInput, "connectivity: iso value is not finite");
  for (const auto& group : must_connect) {
    if (group.empty()) return make_error(ErrorCode::BadInput, "connectivity: empty element group");
    for (const int e : group)
      if (e < 0 || static_cast<std::size_t>(e) >= density.size())
        return make_error(ErrorCode::BadInput, "connectivity: element " + std::to_string(e) + " out of range");
  }
  const std::size_t ne = density.size();
  std::vector<int> label(ne, -1), stack;
  int labels = 0;
  for (std::size_t seed = 0; seed < ne; ++seed) {
    if (label[seed] >= 0 || !(density[seed] >= iso)) continue;
    label[seed] = labels;
    stack.assign(1, static_cast<int>(seed));
    while (!stack.empty()) {
      const int e = stack.back();
      stack.pop_back();
      const int i = e % nx, j = e / nx;
      const int nb[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[1] < 0 || q[0] >= nx || q[1] >= ny) continue;
        const auto f = static_cast<std::size_t>(q[1] * nx + q[0]);
        if (label[f] < 0 && density[f] >= iso) {
          label[f] = labels;
          stack.push_back(static_cast<int>(f));
        }
      }
    }
    ++labels;
  }
  // A component serves every group iff each group has an element in it.
  std::vector<int> hits(static_cast<std::size_t>(labels), 0), seen(static_cast<std::size_t>(labels), -1);
  for (std::size_t g = 0; g < must_connect.size(); ++g)
    for (const int e : must_connect[g]) {
      const int l = label[static_cast<std::size_t>(e)];
      if (l < 0 || seen[static_cast<std::size_t>(l)] == static_cast<int>(g)) continue;
      seen[static_cast<std::size_t>(l)] = static_cast<int>(g);
      ++hits[static_cast<std::size_t>(l)];
    }
  return must_connect.empty() || std::any_of(hits.begin(), hits.end(), [&](int h) {
           return h == static_cast<int>(must_connect.size());
         });
}

Result<AreaSearchResult> search_area(TopOptProblem base, const std::vector<std::vector<int>>& must_connect, double iso,
                                     double start_fraction, const AreaSearchOptions& options) {
  if (!std::isfinite(start_fraction) || start_fraction <= 0.0 || start_fraction > 1.0)
    return make_error(ErrorCode::BadInput, "area search: start fraction " + num(start_fraction) + " not in (0, 1]");
  if (!std::isfinite(iso) || iso <= 0.0 || iso > 1.0)
    return make_error(ErrorCode::BadInput, "area search: iso value " + num(iso) + " not in (0, 1]");
  if (!std::isfinite(options.step) || options.step <= 0.0 || options.step >= 1.0 ||
      !std::isfinite(options.relative_precision) || options.relative_precision <= 0.0 ||
      options.start_max_iterations < 1 || options.warm_max_iterations < 1 || options.max_optimizations < 1)
    return make_error(ErrorCode::BadInput, "area search: step must be in (0, 1), precision positive, limits at least 1");
  if (must_connect.empty()) return make_error(ErrorCode::BadInput, "area search: no element group to connect");

  base.volume_fraction = start_fraction;
  auto prep = prepare(base);
  if (!prep) return std::unexpected(prep.error());
  std::size_t n_design = 0;
  for (std::size_t e = 0; e < static_cast<std::size_t>(base.nx * base.ny); ++e)
    n_design += base.passive.empty() || base.passive[e] == kDesignElement;
  // The stiffness system (pattern, ordering) is shared by all optimisations of the search.
  std::optional<StiffnessSystem> system;

  AreaSearchResult out;
  const auto run = [&](double fraction, const std::vector<double>* warm) -> Result<bool> {
    TopOptProblem p = base;
    p.volume_fraction = fraction;
    p.max_iterations = std::min(p.max_iterations, warm ? options.warm_max_iterations : options.start_max_iterations);
    auto r = run_optimisation(p, *prep, warm, system);
    if (!r) return std::unexpected(r.error());
    ++out.optimizations;
    out.iterations += r->iterations;
    auto connected = groups_connected(base.nx, base.ny,
                                      options.smoothed ? box_smoothed(base.nx, base.ny, r->density) : r->density,
                                      must_connect, iso);
    if (!connected) return std::unexpected(connected.error());
    if (*connected || !warm) {  // the first result is kept even when it is disconnected
      out.density = std::move(r->density);
      out.design = std::move(r->design);
      out.volume_fraction = fraction;
      out.compliance = r->compliance;
      out.connected = *connected;
    }
    return *connected;
  };

  auto first = run(start_fraction, nullptr);
  if (!first) return std::unexpected(first.error());
  double connected_at = start_fraction, disconnected_at = 0;
  if (!*first) {
    // Connectivity is a requirement: geometric steps up from the start until the groups are
    // joined (every design element solid joins them all), warm-started from the last try.
    disconnected_at = start_fraction;
    bool joined = false;
    while (!joined && disconnected_at < 1.0 && out.optimizations < options.max_optimizations) {
      const double f = std::min(1.0, disconnected_at / options.step);
      const std::vector<double> warm = out.design;
      auto c = run(f, &warm);
      if (!c) return std::unexpected(c.error());
      if (*c) connected_at = f, joined = true;
      else disconnected_at = f;
    }
    if (!joined) return out;
  } else {
    // Geometric steps down until the structure disconnects (or the target is under one element).
    while (out.optimizations < options.max_optimizations) {
      const double f = connected_at * options.step;
      if (f * static_cast<double>(n_design) < 1.0) break;
      const std::vector<double> warm = out.design;
      auto c = run(f, &warm);
      if (!c) return std::unexpected(c.error());
      if (!*c) {
        disconnected_at = f;
        break;
      }
      connected_at = f;
    }
  }
  // Bisection (geometric mean: the bracket spans a ratio) between connected and disconnected.
  while (disconnected_at > 0 && out.optimizations < options.max_optimizations &&
         connected_at - disconnected_at > options.relative_precision * connected_at) {
    const double f = std::sqrt(connected_at * disconnected_at);
    const std::vector<double> warm = out.design;
    auto c = run(f, &warm);
    if (!c) return std::unexpected(c.error());
    (*c ? connected_at : disconnected_at) = f;
  }
  out.disconnected_fraction = disconnected_at;
  return out;
}

}  // namespace mechfab
