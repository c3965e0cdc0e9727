#pragma once
/// The numerical core of the chassis stage (paper §6): 2D topology optimisation of a grid of
/// square plane-stress elements for minimum compliance over many load cases (SIMP, density
/// filter, optimality criteria), and the search for the smallest area that still connects the
/// axles to the base.
///
/// Units: any consistent set; the defaults and the names assume millimetres for lengths, newtons
/// for forces and MPa (= N/mm²) for the Young's modulus, so displacements come out in mm and
/// compliance (f·u, work of the loads) in N·mm.
///
/// Grid: element (i, j), 0 ≤ i < nx, 0 ≤ j < ny, is the square [i h, (i+1) h] × [j h, (j+1) h],
/// index j·nx + i. Node (i, j), 0 ≤ i ≤ nx, 0 ≤ j ≤ ny, is the point (i h, j h), index
/// n = j·(nx+1) + i; its degrees of freedom are 2n (x) and 2n + 1 (y).
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "mechfab/deadline.hpp"
#include "mechfab/error.hpp"

namespace mechfab {

/// Values of `TopOptProblem::passive`, per element.
inline constexpr std::uint8_t kDesignElement = 0;  ///< free design variable
inline constexpr std::uint8_t kSolidElement = 1;   ///< held at density 1
inline constexpr std::uint8_t kVoidElement = 2;    ///< held at density rho_min

/// A topology optimisation problem on a regular grid (see the file comment for numbering).
struct TopOptProblem {
  int nx = 0, ny = 0;             ///< elements along x and y
  double h_mm = 2.0;              ///< element size
  double thickness_mm = 1.0;      ///< plane-stress thickness
  double young_mpa = 2300.0;      ///< Young's modulus of the solid (ABS)
  double poisson = 0.35;          ///< Poisson ratio, in (-1, 0.5)
  double penal = 3.0;             ///< SIMP penalty p: element stiffness ρ^p K_e
  double rho_min = 1e-3;          ///< lower density bound, in (0, 1): keeps K non-singular
  double filter_radius = 1.5;     ///< density filter radius in elements (weights r − distance)
  /// Per element (index j·nx + i): kDesignElement, kSolidElement or kVoidElement; empty = every element is design.
  std::vector<std::uint8_t> passive;
  /// Fixed degrees of freedom (2·node + c, c = 0 for x, 1 for y); they must hold the grid
  /// against the three rigid motions, or K is singular (BadInput).
  std::vector<int> fixed_dofs;
  /// Load cases: per case, (dof, force in N) pairs; repeated dofs add up; forces on fixed dofs
  /// do no work and are ignored.
  std::vector<std::vector<std::pair<int, double>>> loads;
  /// Target mean physical density over the *design* elements only (passive solid and void
  /// elements are not counted), in (0, 1].
  double volume_fraction = 0.5;
  int max_iterations = 200;       ///< upper bound on FE evaluations (iterations) of one optimisation
  double tolerance = 0.01;        ///< stop when the largest design-variable change is below
  double move_limit = 0.2;        ///< optimality-criteria move limit per iteration
  double damping = 0.5;           ///< optimality-criteria exponent η in x·B^η
  /// Leave out of the stiffness matrix the elements at rho_min (within 1 %; stiffness
  /// ρ_min^p ≈ 1e-9 of solid) and the pieces that the fixed dofs do not hold. Their sensitivity
  /// is then taken as 0 (the optimality criteria keep such elements at rho_min unless the filter
  /// pulls them up, as with the full matrix). Changes the compliance by about ρ_min^p relative
  /// and makes low-volume problems several times faster; false = always the full grid.
  bool skip_void_elements = true;
  /// The build's deadline (`--time-limit-s`), checked every iteration: TimeLimit once passed.
  Deadline deadline;
};

/// Output of `optimize_topology`.
struct TopOptResult {
  std::vector<double> density;  ///< physical (filtered, passive applied) densities per element
  std::vector<double> design;   ///< design variables per element (what `warm_start` takes)
  double compliance = 0;        ///< Σ_t f_t·u_t of `density`, N·mm
  int iterations = 0;           ///< FE evaluations (one factorisation each)
  std::vector<double> compliance_history;  ///< compliance at every evaluation
  int equivalent_load_cases = 0;  ///< solves per iteration (rank of F Fᵀ on the loaded dofs)
  bool converged = false;       ///< stopped by `tolerance` rather than `max_iterations`
};

/// Minimum-compliance topology: SIMP with `penal`, density filter, optimality-criteria update
/// (move limit, damping) with a bracketing search on the Lagrange multiplier of the volume
/// constraint (bisection safeguarding regula falsi, to a relative volume error of 1e-10),
/// passive elements held. Each iteration evaluates the current design (one factorisation), then
/// updates it; it stops once the largest change of the previous update is below `tolerance`, so
/// the returned density is the last evaluated one and meets the volume constraint. The T load cases are replaced by the ≤ m equivalent cases √λ_k v_k of
/// the eigen-decomposition of F Fᵀ on the m loaded dofs: the same compliance trace(K⁻¹ F Fᵀ)
/// and sensitivities with one factorisation and ≤ m solves per iteration.
/// `warm_start`: design variables per element (e.g. `TopOptResult::design`), clamped into
/// [rho_min, 1]; null = uniform `volume_fraction`.
/// Errors: BadInput for inconsistent sizes, out-of-range dofs or parameters, NaN, no load, a grid
/// that the fixed dofs do not hold; Internal if the factorisation fails anyway.
[[nodiscard]] Result<TopOptResult> optimize_topology(const TopOptProblem& problem,
                                                     const std::vector<double>* warm_start = nullptr);

/// 8×8 stiffness (row-major) of a square bilinear (Q4) plane-stress element with Young's
/// modulus `young`, Poisson ratio `poisson` and thickness `thickness`, integrated exactly (2×2
/// Gauss). Independent of the element size. Local dofs: (x, y) of the corners (0,0), (1,0),
/// (1,1), (0,1) in that order, i.e. nodes (i,j), (i+1,j), (i+1,j+1), (i,j+1) of element (i, j).
[[nodiscard]] std::array<double, 64> element_stiffness(double young, double poisson, double thickness);

/// Displacements (every dof, mm; 0 on fixed dofs) for every load case of `problem`, with element
/// stiffness density[e]^penal K_e: K(ρ) is assembled and factorised once and every case is solved
/// against that factor. `density`: nx·ny values in (0, 1] (`passive` is not applied here).
[[nodiscard]] Result<std::vector<std::vector<double>>> solve_all(const TopOptProblem& problem,
                                                                 const std::vector<double>& density);

/// Σ_t f_t·u_t over every load case (direct sum, via `solve_all`), N·mm.
[[nodiscard]] Result<double> compliance(const TopOptProblem& problem, const std::vector<double>& density);

/// How `evaluate_compliance` treats the load cases.
enum class LoadReduction {
  Direct,      ///< one solve per load case
  Equivalent,  ///< one solve per eigenvalue of F Fᵀ on the loaded dofs, less the smallest that carry ≤ 1e-6 of its trace
};

/// Compliance and its gradient at a density field (the full grid, no element skipped).
struct ComplianceEvaluation {
  double compliance = 0;            ///< Σ_t f_t·u_t, N·mm
  std::vector<double> sensitivity;  ///< ∂compliance/∂density[e] per element
  int solves = 0;                   ///< right-hand sides solved
};

/// Compliance and sensitivities −p ρ_e^(p−1) Σ u_eᵀ K_e u_e at `density` (nx·ny values in (0, 1]).
[[nodiscard]] Result<ComplianceEvaluation> evaluate_compliance(const TopOptProblem& problem,
                                                               const std::vector<double>& density,
                                                               LoadReduction reduction = LoadReduction::Equivalent);

/// How `search_area` steps the volume fraction down.
struct AreaSearchOptions {
  double step = 0.6;               ///< geometric factor of the step-down phase, in (0, 1)
  double relative_precision = 0.1; ///< bisect until (connected − disconnected) ≤ this × connected
  /// Iteration limit of the first optimisation (and `base.max_iterations`). It only has to
  /// settle the topology the others start from: on the 75×75 benchmark its compliance is within
  /// 2 % of the 200-iteration value after 80 iterations, and the search's answer is the same.
  int start_max_iterations = 80;
  int warm_max_iterations = 30;    ///< iteration limit of the warm-started optimisations
  int max_optimizations = 16;      ///< hard cap on full optimisations
  /// Judge connectivity on the 3x3 box-smoothed densities (`box_smoothed`), the field the
  /// chassis is contoured from, rather than on the physical densities.
  bool smoothed = false;
};

/// The densities averaged over each element's 3x3 neighbourhood (within the grid).
[[nodiscard]] std::vector<double> box_smoothed(int nx, int ny, const std::vector<double>& density);

/// Output of `search_area`.
struct AreaSearchResult {
  std::vector<double> density;      ///< physical densities of the kept optimisation
  std::vector<double> design;       ///< its design variables
  double volume_fraction = 0;       ///< its volume fraction (of the design elements)
  double compliance = 0;            ///< its compliance, N·mm
  /// Smallest fraction tried that disconnected (0 if none did): the answer lies in
  /// (disconnected_fraction, volume_fraction].
  double disconnected_fraction = 0;
  int optimizations = 0;            ///< optimize_topology runs
  int iterations = 0;               ///< FE evaluations over all of them
  bool connected = false;           ///< false: no fraction tried joined the groups (the first result is returned)
};

/// Whether every group of `must_connect` (element indices) has an element in one common
/// 4-connected component of {e : density[e] ≥ iso}. BadInput for an empty group, an index out
/// of range or a density of the wrong size.
[[nodiscard]] Result<bool> groups_connected(int nx, int ny, const std::vector<double>& density,
                                            const std::vector<std::vector<int>>& must_connect, double iso);

/// The paper's area search: optimise at `start_fraction` of the design elements, then lower the
/// volume fraction until the structure disconnects (`groups_connected` at `iso`) and keep the
/// last connected one. Geometric steps down (`options.step`), then bisection between the last
/// connected and the first disconnected fraction down to `options.relative_precision`; each
/// optimisation after the first is warm-started from the last connected design with
/// `options.warm_max_iterations`, the first runs `options.start_max_iterations` (both capped by
/// `base.max_iterations`). `base.volume_fraction` is ignored. The stiffness pattern and its
/// ordering are shared by all the optimisations while the structure's element set allows.
/// When `start_fraction` leaves the groups apart, the search steps up instead (by
/// 1 / `options.step`, up to every design element) until they join, then bisects between the
/// last disconnected and the first connected fraction: connectivity is a requirement.
/// `connected` is false only when `options.max_optimizations` ran out first.
[[nodiscard]] Result<AreaSearchResult> search_area(TopOptProblem base, const std::vector<std::vector<int>>& must_connect,
                                                   double iso = 0.25, double start_fraction = 0.10,
                                                   const AreaSearchOptions& options = {});

}  // namespace mechfab
