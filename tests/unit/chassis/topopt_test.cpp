// Topology optimisation core of the chassis stage: element stiffness, FE solves against one
// factorisation, equivalent load cases, the MBB beam against the published compliance, and the
// area search.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "mechfab/topopt.hpp"

namespace mechfab {
namespace {

int node(const TopOptProblem& p, int i, int j) { return j * (p.nx + 1) + i; }
int xdof(const TopOptProblem& p, int i, int j) { return 2 * node(p, i, j); }
int ydof(const TopOptProblem& p, int i, int j) { return 2 * node(p, i, j) + 1; }

// Eigenvalues of a symmetric matrix by cyclic Jacobi rotations (test-only, no Eigen here).
std::vector<double> jacobi_eigenvalues(std::vector<double> a, int n) {
  for (int sweep = 0; sweep < 100; ++sweep) {
    double off = 0;
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q) off += a[p * n + q] * a[p * n + q];
    if (off < 1e-30) break;
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q) {
        if (std::abs(a[p * n + q]) < 1e-300) continue;
        const double theta = (a[q * n + q] - a[p * n + p]) / (2 * a[p * n + q]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < n; ++k) {  // columns p, q
          const double akp = a[k * n + p], akq = a[k * n + q];
          a[k * n + p] = c * akp - s * akq;
          a[k * n + q] = s * akp + c * akq;
        }
        for (int k = 0; k < n; ++k) {  // rows p, q
          const double apk = a[p * n + k], aqk = a[q * n + k];
          a[p * n + k] = c * apk - s * aqk;
          a[q * n + k] = s * apk + c * aqk;
        }
      }
  }
  std::vector<double> d(n);
  for (int k = 0; k < n; ++k) d[k] = a[k * n + k];
  std::sort(d.begin(), d.end());
  return d;
}

TEST(ElementStiffness, SymmetricPositiveSemidefiniteWithThreeRigidModes) {
  for (const double nu : {0.0, 0.3, 0.35, 0.49}) {
    const auto k = element_stiffness(2300.0, nu, 1.5);
    for (int r = 0; r < 8; ++r)
      for (int c = 0; c < 8; ++c) EXPECT_NEAR(k[r * 8 + c], k[c * 8 + r], 1e-12 * k[0]);
    const auto ev = jacobi_eigenvalues(std::vector<double>(k.begin(), k.end()), 8);
    const double largest = ev.back();
    for (int m = 0; m < 3; ++m) EXPECT_NEAR(ev[m], 0.0, 1e-10 * largest) << "nu " << nu;
    for (int m = 3; m < 8; ++m) EXPECT_GT(ev[m], 1e-3 * largest) << "nu " << nu << " eigenvalue " << m;
    // The null space is the rigid motions: both translations and the rotation (−y, x) about a corner.
    const double corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    double modes[3][8];
    for (int a = 0; a < 4; ++a) {
      modes[0][2 * a] = 1, modes[0][2 * a + 1] = 0;
      modes[1][2 * a] = 0, modes[1][2 * a + 1] = 1;
      modes[2][2 * a] = -corner[a][1], modes[2][2 * a + 1] = corner[a][0];
    }
    for (const auto& m : modes)
      for (int r = 0; r < 8; ++r) {
        double f = 0;
        for (int c = 0; c < 8; ++c) f += k[r * 8 + c] * m[c];
        EXPECT_NEAR(f, 0.0, 1e-12 * largest);
      }
  }
  // Linear in E and thickness; the diagonal term is E t (1/2 − ν/6) / (1 − ν²) for the square.
  const auto a = element_stiffness(1.0, 0.3, 1.0), b = element_stiffness(3.0, 0.3, 2.0);
  for (int t = 0; t < 64; ++t) EXPECT_NEAR(b[t], 6.0 * a[t], 1e-12);
  EXPECT_NEAR(a[0], (0.5 - 0.3 / 6.0) / (1 - 0.09), 1e-12);
}

// A clamped cantilever (left edge fully fixed) with a parabolic shear load P at the free end.
TopOptProblem cantilever(double length, double height, double h, double load) {
  TopOptProblem p;
  p.nx = static_cast<int>(std::lround(length / h));
  p.ny = static_cast<int>(std::lround(height / h));
  p.h_mm = h;
  for (int j = 0; j <= p.ny; ++j) p.fixed_dofs.insert(p.fixed_dofs.end(), {xdof(p, 0, j), ydof(p, 0, j)});
  std::vector<std::pair<int, double>> f;
  double sum = 0;
  for (int j = 0; j <= p.ny; ++j) {
    const double eta = 2.0 * j / p.ny - 1.0;
    const double w = 1.0 - eta * eta;
    if (w > 0) {
      f.emplace_back(ydof(p, p.nx, j), w);
      sum += w;
    }
  }
  for (auto& [d, v] : f) v *= -load / sum;
  p.loads = {f};
  return p;
}

TEST(Fem, CantileverTipDeflectionMatchesTimoshenkoBeam) {
  // 200 mm × 20 mm, 1 mm thick, ABS (E = 2300 MPa, ν = 0.35), 10 N at the tip, 0.5 mm elements
  // (400 × 40). Timoshenko beam: δ = P L³ / (3 E I) + P L / (κ G A), I = t H³ / 12, A = t H,
  // G = E / (2 (1 + ν)), κ = 5/6 for a rectangle (plane stress uses E itself).
  const double L = 200, H = 20, t = 1, P = 10, E = 2300, nu = 0.35;
  TopOptProblem p = cantilever(L, H, 0.5, P);
  p.young_mpa = E, p.poisson = nu, p.thickness_mm = t;
  const std::vector<double> solid(static_cast<std::size_t>(p.nx * p.ny), 1.0);
  auto u = solve_all(p, solid);
  ASSERT_TRUE(u.has_value()) << u.error().message;
  ASSERT_EQ(u->size(), 1u);
  double tip = 0;
  for (int j = 0; j <= p.ny; ++j) tip += (*u)[0][ydof(p, p.nx, j)] / (p.ny + 1);
  const double I = t * H * H * H / 12, G = E / (2 * (1 + nu));
  const double bending = P * L * L * L / (3 * E * I), shear = P * L / (5.0 / 6.0 * G * t * H);
  EXPECT_NEAR(-tip, bending + shear, 0.02 * (bending + shear)) << "bending " << bending << " shear " << shear;
  // The compliance is the work of the load: P times the load-weighted tip deflection.
  auto c = compliance(p, solid);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(*c, P * (bending + shear), 0.02 * P * (bending + shear));
}

// A small clamped plate with several load cases and a non-uniform density.
TopOptProblem plate_with_cases(int cases, std::mt19937& rng) {
  TopOptProblem p;
  p.nx = 24, p.ny = 12;
  for (int j = 0; j <= p.ny; ++j) p.fixed_dofs.insert(p.fixed_dofs.end(), {xdof(p, 0, j), ydof(p, 0, j)});
  const int loaded[4][2] = {{24, 0}, {24, 12}, {12, 6}, {18, 9}};
  std::uniform_real_distribution<double> force(-5.0, 5.0);
  for (int t = 0; t < cases; ++t) {
    std::vector<std::pair<int, double>> f;
    for (const auto& n : loaded) {
      f.emplace_back(xdof(p, n[0], n[1]), force(rng));
      f.emplace_back(ydof(p, n[0], n[1]), force(rng));
    }
    f.emplace_back(ydof(p, 0, 3), 100.0);  // on a fixed dof: no work, ignored
    p.loads.push_back(f);
  }
  return p;
}

std::vector<double> random_density(const TopOptProblem& p, std::mt19937& rng) {
  std::uniform_real_distribution<double> d(0.05, 1.0);
  std::vector<double> rho(static_cast<std::size_t>(p.nx * p.ny));
  for (auto& r : rho) r = d(rng);
  return rho;
}

TEST(Fem, AllCasesAgainstOneFactorisationEqualEachCaseAlone) {
  std::mt19937 rng(7);
  const TopOptProblem p = plate_with_cases(6, rng);
  const auto rho = random_density(p, rng);
  auto all = solve_all(p, rho);
  ASSERT_TRUE(all.has_value()) << all.error().message;
  ASSERT_EQ(all->size(), 6u);
  for (std::size_t t = 0; t < 6; ++t) {
    TopOptProblem one = p;
    one.loads = {p.loads[t]};
    auto alone = solve_all(one, rho);
    ASSERT_TRUE(alone.has_value());
    double scale = 0;
    for (const double v : (*alone)[0]) scale = std::max(scale, std::abs(v));
    ASSERT_GT(scale, 0.0);
    for (std::size_t d = 0; d < (*alone)[0].size(); ++d) EXPECT_NEAR((*all)[t][d], (*alone)[0][d], 1e-10 * scale);
    for (const int d : p.fixed_dofs) EXPECT_EQ((*all)[t][d], 0.0);
  }
}

TEST(Fem, EquivalentLoadCasesGiveTheDirectSumOfComplianceAndSensitivities) {
  std::mt19937 rng(11);
  const TopOptProblem p = plate_with_cases(50, rng);  // T = 50 cases on m = 8 free dofs
  const auto rho = random_density(p, rng);
  auto direct = evaluate_compliance(p, rho, LoadReduction::Direct);
  auto equivalent = evaluate_compliance(p, rho, LoadReduction::Equivalent);
  auto sum = compliance(p, rho);
  ASSERT_TRUE(direct && equivalent && sum);
  EXPECT_EQ(direct->solves, 50);
  EXPECT_EQ(equivalent->solves, 8);
  EXPECT_GT(*sum, 0.0);
  EXPECT_NEAR(direct->compliance, *sum, 1e-10 * *sum);
  EXPECT_NEAR(equivalent->compliance, *sum, 1e-9 * *sum);
  double largest = 0;
  for (const double s : direct->sensitivity) largest = std::max(largest, std::abs(s));
  for (std::size_t e = 0; e < rho.size(); ++e) {
    EXPECT_LE(direct->sensitivity[e], 0.0);
    EXPECT_NEAR(equivalent->sensitivity[e], direct->sensitivity[e], 1e-9 * largest);
  }

  // Rank-deficient frames: every case a combination of two fixed force patterns -> 2 solves.
  TopOptProblem low = p;
  std::uniform_real_distribution<double> coef(-1.0, 1.0);
  for (auto& c : low.loads) {
    const double a = coef(rng), b = coef(rng);
    for (std::size_t k = 0; k < c.size(); ++k) c[k].second = a * p.loads[0][k].second + b * p.loads[1][k].second;
  }
  auto low_eq = evaluate_compliance(low, rho, LoadReduction::Equivalent);
  auto low_sum = compliance(low, rho);
  ASSERT_TRUE(low_eq && low_sum);
  EXPECT_EQ(low_eq->solves, 2);
  EXPECT_NEAR(low_eq->compliance, *low_sum, 1e-9 * *low_sum);
}

// A direction that almost no frame loads (rack-slider: 142 directions, 71 of them carry all
// but a millionth of the load energy) is left out of the equivalent cases: one solve fewer,
// the compliance and sensitivities within that millionth.
TEST(Fem, EquivalentLoadCasesLeaveOutADirectionAlmostNoFrameLoads) {
  std::mt19937 rng(5);
  TopOptProblem p = plate_with_cases(50, rng);  // 8 free loaded dofs, every one loaded
  // One more loaded dof, pushed in one frame only, with 1e-8 of the frames' load energy.
  double energy = 0;  // of the free dofs (the push on a fixed one does no work)
  for (const auto& c : p.loads)
    for (const auto& [dof, f] : c)
      if (dof != ydof(p, 0, 3)) energy += f * f;
  p.loads[7].emplace_back(xdof(p, 6, 6), std::sqrt(1e-8 * energy));
  const auto rho = random_density(p, rng);
  auto direct = evaluate_compliance(p, rho, LoadReduction::Direct);
  auto equivalent = evaluate_compliance(p, rho, LoadReduction::Equivalent);
  ASSERT_TRUE(direct && equivalent);
  EXPECT_EQ(equivalent->solves, 8) << "the ninth direction carries 1e-8 of the load energy";
  EXPECT_LT(equivalent->compliance, direct->compliance);
  EXPECT_NEAR(equivalent->compliance, direct->compliance, 1e-6 * direct->compliance);
  double largest = 0;
  for (const double s : direct->sensitivity) largest = std::max(largest, std::abs(s));
  for (std::size_t e = 0; e < rho.size(); ++e) EXPECT_NEAR(equivalent->sensitivity[e], direct->sensitivity[e], 1e-6 * largest);
  // With a thousandth of the energy it counts.
  p.loads[7].back().second = std::sqrt(1e-3 * energy);
  auto kept = evaluate_compliance(p, rho, LoadReduction::Equivalent);
  ASSERT_TRUE(kept.has_value());
  EXPECT_EQ(kept->solves, 9);
}

TEST(Fem, SensitivitiesMatchFiniteDifferences) {
  std::mt19937 rng(3);
  const TopOptProblem p = plate_with_cases(5, rng);
  const auto rho = random_density(p, rng);
  auto ev = evaluate_compliance(p, rho);
  ASSERT_TRUE(ev.has_value());
  for (const int e : {0, 13, 100, 200, 287}) {
    const double step = 1e-5;
    auto plus = rho, minus = rho;
    plus[e] += step, minus[e] -= step;
    auto cp = compliance(p, plus), cm = compliance(p, minus);
    ASSERT_TRUE(cp && cm);
    const double fd = (*cp - *cm) / (2 * step);
    EXPECT_NEAR(ev->sensitivity[e], fd, 1e-5 * std::abs(fd) + 1e-9 * ev->compliance) << "element " << e;
  }
}

// Sigmund's MBB half-beam as in Andreassen et al. 2011 (Struct Multidisc Optim 43:1-16), §3
// and Fig. 3: 60 × 20 unit elements, volume fraction 0.5, penalty 3, filter radius 2.4 (0.04 ×
// nelx), E = 1, ν = 0.3, unit thickness, unit load down at the top-left node; symmetry (x held)
// on the left edge and a roller (y held) at the bottom-right node; OC with move 0.2 and η = 0.5
// until the largest change is below 0.01. Published compliance with the density filter:
// c = 233.71 (216.81 with the sensitivity filter). Differences from that code: classic SIMP on
// [ρ_min = 1e-3, 1] instead of E_min = 1e-9 on [0, 1] (the same void stiffness) and the
// bisection tolerance; we get 233.91 (+0.09 %), 1 % allows for round-off in the 148 iterations.
TopOptProblem mbb() {
  TopOptProblem p;
  p.nx = 60, p.ny = 20, p.h_mm = 1, p.thickness_mm = 1, p.young_mpa = 1, p.poisson = 0.3;
  p.penal = 3, p.filter_radius = 2.4, p.volume_fraction = 0.5, p.rho_min = 1e-3;
  p.max_iterations = 1000, p.tolerance = 0.01;
  for (int j = 0; j <= p.ny; ++j) p.fixed_dofs.push_back(xdof(p, 0, j));
  p.fixed_dofs.push_back(ydof(p, p.nx, 0));
  p.loads = {{{ydof(p, 0, p.ny), -1.0}}};
  return p;
}

TEST(TopOpt, MbbBeamMatchesThePublishedComplianceAndConverges) {
  auto r = optimize_topology(mbb());
  ASSERT_TRUE(r.has_value()) << r.error().message;
  EXPECT_TRUE(r->converged);
  EXPECT_LT(r->iterations, 1000);
  EXPECT_EQ(r->equivalent_load_cases, 1);
  EXPECT_NEAR(r->compliance, 233.71, 0.01 * 233.71) << "after " << r->iterations << " iterations";
  double design_mean = 0;
  for (const double d : r->density) design_mean += d / static_cast<double>(r->density.size());
  EXPECT_NEAR(design_mean, 0.5, 1e-3);  // the volume constraint on the physical densities
  ASSERT_EQ(r->compliance_history.size(), static_cast<std::size_t>(r->iterations));
  EXPECT_DOUBLE_EQ(r->compliance_history.back(), r->compliance);
  // The grey start is far less stiff; after the first five iterations compliance only falls.
  EXPECT_GT(r->compliance_history.front(), 4.0 * r->compliance);
  for (std::size_t k = 5; k < r->compliance_history.size(); ++k)
    EXPECT_LE(r->compliance_history[k], r->compliance_history[k - 1] * (1 + 1e-6)) << "iteration " << k + 1;
  // The published layout: a solid chord along the bottom edge, material under the load and on
  // the roller, holes inside.
  const TopOptProblem p = mbb();
  double bottom = 0;
  for (int i = 0; i < p.nx; ++i) bottom += r->density[i] / p.nx;
  EXPECT_GT(bottom, 0.95);
  EXPECT_GT(r->density[(p.ny - 1) * p.nx], 0.9);
  EXPECT_GT(r->density[p.nx - 1], 0.9);
  const auto holes = std::count_if(r->density.begin(), r->density.end(), [](double d) { return d < 0.01; });
  EXPECT_GT(holes, static_cast<long>(r->density.size() / 5));
  // The reported compliance is that of the reported density.
  auto check = compliance(mbb(), r->density);
  ASSERT_TRUE(check.has_value());
  EXPECT_NEAR(*check, r->compliance, 1e-6 * r->compliance);
}

TEST(TopOpt, SkippingVoidElementsFollowsTheFullGrid) {
  TopOptProblem p = mbb();
  p.volume_fraction = 0.2, p.filter_radius = 1.5, p.max_iterations = 40, p.tolerance = 0;
  auto skip = optimize_topology(p);
  p.skip_void_elements = false;
  auto full = optimize_topology(p);
  ASSERT_TRUE(skip && full);
  ASSERT_EQ(skip->iterations, 40);
  ASSERT_EQ(full->iterations, 40);
  for (std::size_t k = 0; k < 40; ++k)
    EXPECT_NEAR(skip->compliance_history[k], full->compliance_history[k], 1e-5 * full->compliance_history[k]) << k;
  double worst = 0;
  for (std::size_t e = 0; e < skip->density.size(); ++e) worst = std::max(worst, std::abs(skip->density[e] - full->density[e]));
  EXPECT_LT(worst, 1e-3);
  // It does skip: a fifth of the volume leaves most of the beam void.
  const auto void_elements = std::count_if(full->density.begin(), full->density.end(), [&](double d) { return d < 1.01 * p.rho_min; });
  EXPECT_GT(void_elements, static_cast<long>(full->density.size() / 4));
}

TEST(TopOpt, PassiveElementsAndWarmStart) {
  TopOptProblem p = mbb();
  p.passive.assign(static_cast<std::size_t>(p.nx * p.ny), kDesignElement);
  for (int j = 5; j < 15; ++j)
    for (int i = 20; i < 30; ++i) p.passive[j * p.nx + i] = kVoidElement;
  for (int i = 40; i < 44; ++i) p.passive[10 * p.nx + i] = kSolidElement;
  auto r = optimize_topology(p);
  ASSERT_TRUE(r.has_value()) << r.error().message;
  double design_sum = 0;
  int design = 0;
  for (std::size_t e = 0; e < r->density.size(); ++e) {
    if (p.passive[e] == kVoidElement) {
      EXPECT_EQ(r->density[e], p.rho_min);
    } else if (p.passive[e] == kSolidElement) {
      EXPECT_EQ(r->density[e], 1.0);
    } else {
      design_sum += r->density[e];
      ++design;
    }
  }
  EXPECT_NEAR(design_sum / design, 0.5, 1e-3);  // passive elements are not counted
  // Restarting from the converged design stops at once and keeps the compliance.
  ASSERT_TRUE(r->converged);
  auto again = optimize_topology(p, &r->design);
  ASSERT_TRUE(again.has_value());
  EXPECT_LE(again->iterations, 3);
  EXPECT_TRUE(again->converged);
  EXPECT_NEAR(again->compliance, r->compliance, 0.01 * r->compliance);
}

TEST(TopOpt, BadProblemsAreErrors) {
  const auto code = [](const TopOptProblem& p) {
    auto r = optimize_topology(p);
    return r ? std::optional<ErrorCode>() : std::optional<ErrorCode>(r.error().code);
  };
  const auto bad = std::optional<ErrorCode>(ErrorCode::BadInput);
  TopOptProblem p = mbb();
  p.max_iterations = 2;
  EXPECT_FALSE(code(p).has_value());
  { auto q = p; q.fixed_dofs.clear(); EXPECT_EQ(code(q), bad); }
  { auto q = p; q.fixed_dofs = {xdof(q, 0, 0), xdof(q, 3, 0), ydof(q, 0, 0)}; EXPECT_EQ(code(q), bad); }  // rotation free
  { auto q = p; q.fixed_dofs = {xdof(q, 0, 0), xdof(q, 0, 5)}; EXPECT_EQ(code(q), bad); }                 // y free
  { auto q = p; q.fixed_dofs.push_back(99999); EXPECT_EQ(code(q), bad); }
  { auto q = p; q.loads[0][0].second = std::nan(""); EXPECT_EQ(code(q), bad); }
  { auto q = p; q.loads[0][0].first = -1; EXPECT_EQ(code(q), bad); }
  { auto q = p; q.loads.clear(); EXPECT_EQ(code(q), bad); }
  { auto q = p; q.passive.assign(5, 0); EXPECT_EQ(code(q), bad); }
  { auto q = p; q.passive.assign(q.nx * q.ny, 1); EXPECT_EQ(code(q), bad); }  // nothing to design
  { auto q = p; q.rho_min = 0; EXPECT_EQ(code(q), bad); }
  { auto q = p; q.volume_fraction = std::nan(""); EXPECT_EQ(code(q), bad); }
  { auto q = p; q.poisson = 0.5; EXPECT_EQ(code(q), bad); }
  { auto q = p; q.nx = 0; EXPECT_EQ(code(q), bad); }
  { const std::vector<double> w(3, 0.5); auto r = optimize_topology(p, &w); ASSERT_FALSE(r); EXPECT_EQ(r.error().code, ErrorCode::BadInput); }
  { auto r = solve_all(p, std::vector<double>(10, 1.0)); ASSERT_FALSE(r); EXPECT_EQ(r.error().code, ErrorCode::BadInput); }
  { auto r = solve_all(p, std::vector<double>(p.nx * p.ny, 0.0)); ASSERT_FALSE(r); EXPECT_EQ(r.error().code, ErrorCode::BadInput); }
}

TEST(Connectivity, GroupsInOneComponent) {
  // 5 × 3 grid:   row 2: 1 1 0 1 1
  //               row 1: 1 0 0 0 1
  //               row 0: 1 1 1 1 1   (a U: the two top corners meet through the bottom)
  std::vector<double> d = {1, 1, 1, 1, 1, 1, 0, 0, 0, 1, 1, 1, 0, 1, 1};
  auto yes = groups_connected(5, 3, d, {{10}, {14}, {2}}, 0.5);
  ASSERT_TRUE(yes.has_value());
  EXPECT_TRUE(*yes);
  d[2] = 0;  // cut the bottom
  EXPECT_FALSE(*groups_connected(5, 3, d, {{10}, {14}}, 0.5));
  EXPECT_TRUE(*groups_connected(5, 3, d, {{10, 14}, {0}}, 0.5));  // a group touching either side
  d[2] = 0.4;
  EXPECT_TRUE(*groups_connected(5, 3, d, {{10}, {14}}, 0.25));  // iso decides
  // Diagonal contact is not 4-connected.
  EXPECT_FALSE(*groups_connected(2, 2, {1, 0, 0, 1}, {{0}, {3}}, 0.5));
  EXPECT_FALSE(groups_connected(2, 2, {1, 0, 0, 1}, {{}}, 0.5).has_value());
  EXPECT_FALSE(groups_connected(2, 2, {1, 0, 0, 1}, {{4}}, 0.5).has_value());
}

// Two axles in a 40 × 40 plate (2 mm elements), fixed along a base at the bottom; forces that
// turn with the frame like a crank. Rings of passive solid around each axle and the base row.
struct Chassis {
  TopOptProblem problem;
  std::vector<std::vector<int>> groups;
};

Chassis small_chassis() {
  Chassis c;
  TopOptProblem& p = c.problem;
  p.nx = 40, p.ny = 40, p.max_iterations = 80;
  p.passive.assign(static_cast<std::size_t>(p.nx * p.ny), kDesignElement);
  const int axles[2][2] = {{10, 30}, {30, 26}};
  for (const auto& a : axles) {
    std::vector<int> ring;
    for (int j = a[1] - 2; j < a[1] + 2; ++j)
      for (int i = a[0] - 2; i < a[0] + 2; ++i) {
        p.passive[j * p.nx + i] = kSolidElement;
        ring.push_back(j * p.nx + i);
      }
    c.groups.push_back(ring);
  }
  std::vector<int> base;
  for (int i = 15; i < 25; ++i) {
    p.passive[i] = kSolidElement;
    base.push_back(i);
  }
  c.groups.push_back(base);
  for (int i = 15; i <= 25; ++i) p.fixed_dofs.insert(p.fixed_dofs.end(), {xdof(p, i, 0), ydof(p, i, 0)});
  for (int t = 0; t < 24; ++t) {
    const double phase = 2 * std::numbers::pi * t / 24;
    std::vector<std::pair<int, double>> f;
    f.emplace_back(xdof(p, axles[0][0], axles[0][1]), 2.0 * std::cos(phase));
    f.emplace_back(ydof(p, axles[0][0], axles[0][1]), 2.0 * std::sin(phase) - 1.0);
    f.emplace_back(xdof(p, axles[1][0], axles[1][1]), -1.5 * std::sin(2 * phase));
    f.emplace_back(ydof(p, axles[1][0], axles[1][1]), 1.5 * std::cos(2 * phase));
    p.loads.push_back(f);
  }
  return c;
}

TEST(AreaSearch, FindsTheSmallestConnectedStructureWithFewOptimisations) {
  const Chassis c = small_chassis();
  auto r = search_area(c.problem, c.groups, 0.25, 0.10);
  ASSERT_TRUE(r.has_value()) << r.error().message;
  EXPECT_TRUE(r->connected);
  auto ok = groups_connected(c.problem.nx, c.problem.ny, r->density, c.groups, 0.25);
  ASSERT_TRUE(ok.has_value());
  EXPECT_TRUE(*ok);
  EXPECT_LT(r->volume_fraction, 0.10);
  ASSERT_GT(r->disconnected_fraction, 0.0) << "the search never disconnected";
  EXPECT_LT(r->disconnected_fraction, r->volume_fraction);
  EXPECT_LE(r->volume_fraction - r->disconnected_fraction, 0.1 * r->volume_fraction + 1e-12);
  EXPECT_GT(r->compliance, 0.0);
  // A linear step-down with the final bracket width as its step would need this many runs to
  // reach the same answer (start, then one per step, then the disconnected one).
  const double step = r->volume_fraction - r->disconnected_fraction;
  const double linear = (0.10 - r->volume_fraction) / step + 2;
  EXPECT_LT(r->optimizations, linear / 2) << "optimizations " << r->optimizations << ", linear " << linear;
  // Volume of the kept result on the design elements.
  double sum = 0;
  int n = 0;
  for (std::size_t e = 0; e < r->density.size(); ++e)
    if (c.problem.passive[e] == kDesignElement) {
      sum += r->density[e];
      ++n;
    }
  EXPECT_NEAR(sum / n, r->volume_fraction, 1e-3);
}

// Connectivity is a requirement: a start too small to join the groups steps up until they
// join, then bisects back down between the last disconnected and the first connected try.
TEST(AreaSearch, StepsUpFromADisconnectedStart) {
  const Chassis c = small_chassis();
  auto r = search_area(c.problem, c.groups, 0.25, 0.004);  // ~6 elements cannot span 20 elements
  ASSERT_TRUE(r.has_value()) << r.error().message;
  EXPECT_TRUE(r->connected);
  EXPECT_GT(r->volume_fraction, 0.004);
  EXPECT_GT(r->disconnected_fraction, 0.004 - 1e-12);
  EXPECT_LT(r->disconnected_fraction, r->volume_fraction);
  EXPECT_GT(r->optimizations, 2);
  auto joined = groups_connected(c.problem.nx, c.problem.ny, r->density, c.groups, 0.25);
  ASSERT_TRUE(joined.has_value());
  EXPECT_TRUE(*joined);
  EXPECT_EQ(r->density.size(), c.problem.passive.size());
}

// Only when the optimisation budget runs out before the groups join is the result disconnected.
TEST(AreaSearch, ReportsADisconnectedStartWhenTheBudgetRunsOut) {
  const Chassis c = small_chassis();
  AreaSearchOptions one;
  one.max_optimizations = 1;
  auto r = search_area(c.problem, c.groups, 0.25, 0.004, one);
  ASSERT_TRUE(r.has_value()) << r.error().message;
  EXPECT_FALSE(r->connected);
  EXPECT_EQ(r->optimizations, 1);
  EXPECT_DOUBLE_EQ(r->volume_fraction, 0.004);
  EXPECT_EQ(r->density.size(), c.problem.passive.size());
  EXPECT_FALSE(search_area(c.problem, {}, 0.25, 0.1).has_value());
  EXPECT_FALSE(search_area(c.problem, c.groups, 0.25, 0.0).has_value());
}

}  // namespace
}  // namespace mechfab
