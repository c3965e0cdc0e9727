// Kinematics and scene checks of the mechfab example generator (ported from
// the Python generator this library replaced).  Operation order follows it
// line by line so that the sweep (and the collideSet bits it assigns) is
// what it was.  Units: metres, radians, seconds.
#include "kinematics.hpp"

#include <fmt/core.h>
#include <fmt/printf.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

namespace mechfab::scenes {
namespace {

constexpr double INF = std::numeric_limits<double>::infinity();

// Python's max() over a non-empty sequence: keeps the first item unless a
// later one compares greater.
double py_max(const std::vector<double>& v) {
  double m = v.front();
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] > m) m = v[i];
  return m;
}

// Largest |r| of the residuals, 0 when there are none.
double max_abs(const std::vector<double>& res) {
  if (res.empty()) return 0.0;
  std::vector<double> a(res.size());
  for (std::size_t i = 0; i < res.size(); ++i) a[i] = std::fabs(res[i]);
  return py_max(a);
}

// The (x, y) component k of a point.
double comp(P p, int k) { return k == 0 ? p.x : p.y; }

}  // namespace

// ---------------------------------------------------------------------------
// Linear algebra
// ---------------------------------------------------------------------------

double SparseRow::get(int k) const {
  for (const auto& [c, v] : items)
    if (c == k) return v;
  return 0.0;
}

void SparseRow::set(int k, double v) {
  for (auto& [c, w] : items)
    if (c == k) {
      w = v;
      return;
    }
  items.emplace_back(k, v);
}

std::vector<double> solve_linear(std::vector<std::vector<double>> A, const std::vector<double>& b) {
  const std::size_t n = A.size();
  std::vector<std::vector<double>>& M = A;
  for (std::size_t i = 0; i < n; ++i) M[i].push_back(b[i]);
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t p = c;  // first row of largest |M[r][c]|
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::fabs(M[r][c]) > std::fabs(M[p][c])) p = r;
    if (std::fabs(M[p][c]) < 1e-300) throw std::domain_error("singular matrix");
    std::swap(M[c], M[p]);
    const double inv = 1.0 / M[c][c];
    for (std::size_t r = c + 1; r < n; ++r) {
      const double f = M[r][c] * inv;
      if (f != 0.0) {
        std::vector<double>& row_r = M[r];
        const std::vector<double>& row_c = M[c];
        for (std::size_t k = c; k <= n; ++k) row_r[k] -= f * row_c[k];
      }
    }
  }
  std::vector<double> x(n, 0.0);
  for (std::size_t r = n; r-- > 0;) {
    double s = 0.0;
    for (std::size_t k = r + 1; k < n; ++k) s += M[r][k] * x[k];
    x[r] = (M[r][n] - s) / M[r][r];
  }
  return x;
}

// ---------------------------------------------------------------------------
// Kinematics
// ---------------------------------------------------------------------------

Kinematics::Kinematics(const Design& design) : sc(&design), bodies(design.moving_bodies()) {
  for (std::size_t i = 0; i < bodies.size(); ++i) index[bodies[i]] = static_cast<int>(i);
  n = 3 * static_cast<int>(bodies.size());
  const auto mot = design.motors();
  main = mot.empty() ? nullptr : mot.front();
}

int Kinematics::col(int body) const { return body == 0 ? -1 : 3 * index.at(body); }

P Kinematics::xform(const std::vector<double>& q, int c, P p) {
  if (c < 0) return p;
  const double tx = q[c], ty = q[c + 1], th = q[c + 2];
  const double cs = std::cos(th), sn = std::sin(th);
  return {cs * p.x - sn * p.y + tx, sn * p.x + cs * p.y + ty};
}

P Kinematics::dxform(const std::vector<double>& q, int c, P p) {
  const double th = q[c + 2];
  const double cs = std::cos(th), sn = std::sin(th);
  return {-sn * p.x - cs * p.y, cs * p.x - sn * p.y};
}

void Kinematics::equations(const std::vector<double>& q, double t, std::vector<double>& res,
                           std::vector<SparseRow>& rows) const {
  res.clear();
  rows.clear();
  // sum of k * th_body = target
  auto angle_eq = [&](std::initializer_list<std::pair<int, double>> coeffs, double target,
                      const std::pair<int, double>* extra = nullptr) {
    double r = -target;
    SparseRow row;
    auto term = [&](int body, double k) {
      const int c = col(body);
      if (c >= 0) {
        r += k * q[c + 2];
        row.set(c + 2, row.get(c + 2) + k);
      }
    };
    for (const auto& [body, k] : coeffs) term(body, k);
    if (extra) term(extra->first, extra->second);
    res.push_back(r);
    rows.push_back(std::move(row));
  };

  for (const Joint& j : sc->joints) {
    if (j.kind != "hinge") continue;
    const int b0 = j.g0->body;
    const int b1 = j.g1 == nullptr ? 0 : j.g1->body;
    if (b0 == b1) continue;
    const int c0 = col(b0), c1 = col(b1);
    const P x0 = xform(q, c0, j.wpos);
    const P x1 = xform(q, c1, j.wpos);
    for (int k = 0; k < 2; ++k) {
      SparseRow row;
      if (c0 >= 0) {
        row.set(c0 + k, 1.0);
        row.set(c0 + 2, comp(dxform(q, c0, j.wpos), k));
      }
      if (c1 >= 0) {
        row.set(c1 + k, row.get(c1 + k) - 1.0);
        row.set(c1 + 2, row.get(c1 + 2) - comp(dxform(q, c1, j.wpos), k));
      }
      res.push_back(comp(x0, k) - comp(x1, k));
      rows.push_back(std::move(row));
    }
    if (j.motor) {
      const double sgn = j.ccw ? 1.0 : -1.0;
      angle_eq({{b0, 1.0}, {b1, -1.0}}, sgn * j.speed * t);
    }
  }
  for (const auto& [g1, g2] : sc->meshes) {
    const auto it = sc->mesh_carriers.find({g1, g2});
    if (it != sc->mesh_carriers.end()) {
      const std::pair<int, double> carrier{it->second->body,
                                           -static_cast<double>(g1->gear->z + g2->gear->z)};
      angle_eq({{g1->body, static_cast<double>(g1->gear->z)},
                {g2->body, static_cast<double>(g2->gear->z)}},
               0.0, &carrier);
    } else {
      angle_eq({{g1->body, static_cast<double>(g1->gear->z)},
                {g2->body, static_cast<double>(g2->gear->z)}},
               0.0);
    }
  }
  std::set<int> done;
  for (const Geom& g : sc->geoms) {
    if (g.role == "still" && !done.contains(g.body)) {
      done.insert(g.body);
      angle_eq({{g.body, 1.0}}, 0.0);
    }
  }
  for (const SliderSpec& s : sc->sliders) {
    angle_eq({{s.g->body, 1.0}}, 0.0);
    const int c = col(s.g->body);
    const P nn{-s.direction.y, s.direction.x};
    res.push_back(nn.x * q[c] + nn.y * q[c + 1]);
    SparseRow row;
    row.set(c, nn.x);
    row.set(c + 1, nn.y);
    rows.push_back(std::move(row));
  }
  for (const PinSlot& ps : sc->pin_slots) {
    const int cp = col(ps.pin->body), cs = col(ps.slider->body);
    const P n0{-ps.direction.y, ps.direction.x};
    const double th = q[cs + 2];
    const P nv = rot(n0, th);
    const P dn = rot(n0, th + PI / 2);
    const P xp = xform(q, cp, ps.pin->pos);
    const P xs = xform(q, cs, ps.point);
    const P diff = sub(xp, xs);
    res.push_back(dot(nv, diff));
    SparseRow row;
    const P dxp = dxform(q, cp, ps.pin->pos);
    row.set(cp, nv.x);
    row.set(cp + 1, nv.y);
    row.set(cp + 2, dot(nv, dxp));
    const P dxs = dxform(q, cs, ps.point);
    row.set(cs, row.get(cs) - nv.x);
    row.set(cs + 1, row.get(cs + 1) - nv.y);
    row.set(cs + 2, row.get(cs + 2) - dot(nv, dxs) + dot(dn, diff));
    rows.push_back(std::move(row));
  }
}

std::vector<std::vector<double>> Kinematics::normal_matrix(
    const std::vector<SparseRow>& rows) const {
  std::vector<std::vector<double>> A(static_cast<std::size_t>(n),
                                     std::vector<double>(static_cast<std::size_t>(n), 0.0));
  for (const SparseRow& row : rows)
    for (const auto& [i, a] : row.items) {
      std::vector<double>& Ai = A[static_cast<std::size_t>(i)];
      for (const auto& [k, b] : row.items) Ai[static_cast<std::size_t>(k)] += a * b;
    }
  return A;
}

std::tuple<std::vector<double>, double, std::vector<SparseRow>> Kinematics::solve(
    std::vector<double> q, double t, int iters) const {
  std::vector<double> res;
  std::vector<SparseRow> rows;
  for (int it = 0; it < iters; ++it) {
    equations(q, t, res, rows);
    if (max_abs(res) < 1e-12) break;
    auto A = normal_matrix(rows);
    std::vector<double> g(static_cast<std::size_t>(n), 0.0);
    for (std::size_t r = 0; r < res.size() && r < rows.size(); ++r)
      for (const auto& [i, a] : rows[r].items) g[static_cast<std::size_t>(i)] -= a * res[r];
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) A[i][i] += 1e-12;
    const auto dq = solve_linear(std::move(A), g);
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = q[i] + dq[i];
  }
  equations(q, t, res, rows);
  const double err = max_abs(res);
  return {std::move(q), err, std::move(rows)};
}

double Kinematics::min_singular(const std::vector<SparseRow>& rows) const {
  const auto A = normal_matrix(rows);
  if (n == 0) return 1.0;
  std::vector<double> x(static_cast<std::size_t>(n), 1.0 / std::sqrt(static_cast<double>(n)));
  double lam = 0.0;
  for (int it = 0; it < 12; ++it) {
    std::vector<double> y;
    try {
      y = solve_linear(A, x);
    } catch (const std::domain_error&) {
      return 0.0;
    }
    double s = 0.0;
    for (double v : y) s += v * v;
    const double ny = std::sqrt(s);
    if (ny == 0) return 0.0;
    lam = 1.0 / ny;
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = y[i] / ny;
  }
  return std::sqrt(std::max(lam, 0.0));
}

Kinematics::Sweep Kinematics::sweep() const {
  const double speed = main != nullptr ? main->speed : 1.0;
  const double T = sc->period / speed;
  std::vector<double> q(static_cast<std::size_t>(n), 0.0);
  std::vector<double> prev;
  bool have_prev = false;
  Sweep out;
  out.worst_sv = INF;
  for (int k = 0; k <= sc->samples; ++k) {
    const double t = T * k / sc->samples;
    std::vector<double> guess = q;
    if (have_prev)  // linear predictor
      for (std::size_t i = 0; i < q.size(); ++i) guess[i] = 2 * q[i] - prev[i];
    auto [qn, err, rows] = solve(guess, t);
    if (err > 1e-8)  // retry from the previous pose
      std::tie(qn, err, rows) = solve(q, t, 60);
    prev = std::move(q);
    have_prev = true;
    q = std::move(qn);
    out.worst_err = std::max(out.worst_err, err);
    if (k % 3 == 0) out.worst_sv = std::min(out.worst_sv, min_singular(rows));
    out.poses.emplace_back(t, q);
  }
  return out;
}

Pose Kinematics::body_xform(const std::vector<double>& q, int body) const {
  const int c = col(body);
  if (c < 0) return {0.0, 0.0, 0.0};
  return {q[c], q[c + 1], q[c + 2]};
}

// ---------------------------------------------------------------------------
// Checker
// ---------------------------------------------------------------------------

Checker::Checker(Design& design, bool verbose_) : sc(&design), verbose(verbose_) {}

void Checker::fail(const std::string& msg) { errors.push_back(msg); }

void Checker::log(const std::string& msg) const {
  if (verbose) fmt::print("    {}\n", msg);
}

void Checker::run_sweep() {
  kin = std::make_unique<Kinematics>(*sc);
  Kinematics::Sweep sw = kin->sweep();
  poses = std::move(sw.poses);
  sweep_residual = sw.worst_err;
  sweep_min_sv = sw.worst_sv;
  log(
      fmt::sprintf("kinematic sweep: %d bodies, %d samples, max residual %.1e, "
                   "min singular value %.3f",
                   kin->bodies.size(), poses.size(), sw.worst_err, sw.worst_sv));
  if (sw.worst_err > 1e-7)
    fail(
        fmt::sprintf("kinematic sweep does not converge (residual %.1e): locked or "
                     "singular mechanism",
                     sw.worst_err));
  if (sw.worst_sv < 2e-3)
    fail(fmt::sprintf("singular/underconstrained pose in sweep (sigma_min %.1e)", sw.worst_sv));
  rest = rest_shapes(*sc);
  int max_gid = 0;
  for (const Geom& g : sc->geoms) max_gid = std::max(max_gid, g.gid);
  frames.clear();
  frames.reserve(poses.size());
  for (const auto& [t, q] : poses) {
    std::vector<Placed> shapes(static_cast<std::size_t>(max_gid) + 1);
    for (const Geom& g : sc->geoms) {
      const Pose pose = kin->body_xform(q, g.body);
      Shape s = place_shape(rest.at(g.gid), pose);
      const BBox bb = shape_bbox(s);
      shapes[static_cast<std::size_t>(g.gid)] = Placed{std::move(s), bb};
    }
    frames.push_back(std::move(shapes));
  }
}

void Checker::assign_collide_sets() {
  std::vector<Geom*> autos;
  for (Geom& g : sc->geoms)
    if (!g.collide.has_value()) autos.push_back(&g);
  if (autos.empty()) return;
  std::map<int, std::set<int>> nbr;
  std::map<int, const Geom*> byid;
  for (const Geom& g : sc->geoms) {
    nbr[g.gid];
    byid[g.gid] = &g;
  }
  for (const auto& [a, b] : pair_candidates(*sc)) {
    if (a->collide.has_value() && b->collide.has_value()) continue;
    for (const auto& fr : frames) {
      const Placed& pa = fr[static_cast<std::size_t>(a->gid)];
      const Placed& pb = fr[static_cast<std::size_t>(b->gid)];
      if (bbox_gap(pa.bb, pb.bb) > CONFLICT_MARGIN) continue;
      if (shapes_overlap(pa.s, pb.s, pa.bb, pb.bb) ||
          shapes_min_distance(pa.s, pb.s, CONFLICT_MARGIN) < CONFLICT_MARGIN) {
        nbr[a->gid].insert(b->gid);
        nbr[b->gid].insert(a->gid);
        break;
      }
    }
  }
  // most constrained first, then by gid (a stable sort on (-degree, gid))
  std::vector<Geom*> order = autos;
  std::stable_sort(order.begin(), order.end(), [&](const Geom* x, const Geom* y) {
    const auto nx = nbr[x->gid].size(), ny = nbr[y->gid].size();
    if (nx != ny) return nx > ny;
    return x->gid < y->gid;
  });
  for (Geom* g : order) {
    int used = 0;
    for (int h : nbr[g->gid]) {
      const auto& c = byid[h]->collide;
      if (c.has_value() && *c != 0) used |= *c;
    }
    bool found = false;
    for (int bit = 1; bit < 10; ++bit) {
      if (!(used & (1 << bit))) {
        g->collide = 1 << bit;
        found = true;
        break;
      }
    }
    if (!found) {
      g->collide = 0;
      sc->notes.push_back(g->name + ": no free collision layer, collideSet 0");
    }
  }
}

void Checker::check_sweep_collisions() {
  contacts.clear();
  for (const auto& [a, b] : pair_candidates(*sc)) {
    if (!(a->collide.value_or(0) & b->collide.value_or(0))) continue;
    double closest = 1.0;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const Placed& pa = frames[k][static_cast<std::size_t>(a->gid)];
      const Placed& pb = frames[k][static_cast<std::size_t>(b->gid)];
      if (bbox_gap(pa.bb, pb.bb) > 0.3) continue;
      if (shapes_overlap(pa.s, pb.s, pa.bb, pb.bb)) {
        fail(fmt::sprintf("%s and %s (collide %d/%d) overlap at sample %d", a->name, b->name,
                          a->collide.value_or(0), b->collide.value_or(0), k));
        closest = 0.0;
        break;
      }
      closest = std::min(closest, shapes_min_distance(pa.s, pb.s, 0.3));
    }
    if (closest < 0.3) contacts[{a->name, b->name}] = closest;
  }
  for (const auto& [names, d] : contacts)
    log(fmt::sprintf("closest approach over the sweep %-14s - %-14s %.4f m", names.first,
                     names.second, d));
  // Python's min()/max() over (frame, geom) in that order
  bool first = true;
  double low = 0.0, ex0 = 0.0, ex1 = 0.0, ex2 = 0.0;
  for (const auto& fr : frames)
    for (const Geom& g : sc->geoms) {
      const BBox& bb = fr[static_cast<std::size_t>(g.gid)].bb;
      if (first) {
        low = bb.y0;
        ex0 = bb.x0;
        ex1 = bb.x1;
        ex2 = bb.y1;
        first = false;
        continue;
      }
      if (bb.y0 < low) low = bb.y0;
      if (bb.x0 < ex0) ex0 = bb.x0;
      if (bb.x1 > ex1) ex1 = bb.x1;
      if (bb.y1 > ex2) ex2 = bb.y1;
    }
  ymin = low;
  if (low < Y_MIN) fail(fmt::sprintf("a part goes down to y = %.3f (< %.1f)", low, Y_MIN));
  extent = {ex0, low, ex1, ex2};
  has_extent = true;
  for (const Geom& base : sc->geoms) {
    if (base.role != "base") continue;
    const Placed& pb = frames[0][static_cast<std::size_t>(base.gid)];
    for (const Geom& g : sc->geoms) {
      if (g.body == 0) continue;
      for (const auto& fr : frames) {
        const Placed& pg = fr[static_cast<std::size_t>(g.gid)];
        if (bbox_gap(pb.bb, pg.bb) < 0.05 && (shapes_overlap(pb.s, pg.s, pb.bb, pg.bb) ||
                                              shapes_min_distance(pb.s, pg.s, 0.05) < 0.05)) {
          fail("base box is within 5 cm of " + g.name + " during the motion");
          break;
        }
      }
    }
  }
}

void Checker::check_still_parts() {
  std::map<int, std::vector<const Geom*>> own;
  for (const Geom& g : sc->geoms) own[g.body].push_back(&g);
  for (const Geom& g : sc->geoms) {
    if (g.role != "still") continue;
    for (const Joint& j : sc->joints) {
      if (j.kind != "hinge" || j.g0->body == g.body || (j.g1 != nullptr && j.g1->body == g.body))
        continue;
      double worst = INF;
      for (std::size_t k = 0; k < poses.size() && k < frames.size(); ++k) {
        const P w = Kinematics::xform(poses[k].second, kin->col(j.g0->body), j.wpos);
        for (const Geom* h : own[g.body]) {
          const Shape& s = frames[k][static_cast<std::size_t>(h->gid)].s;
          double d = dist_to_boundary(w, s);
          if (point_in_shape(w, s)) d = -d;
          worst = std::min(worst, d);
        }
      }
      if (worst < AXLE_CLEARANCE)
        fail(fmt::sprintf("still part %s comes within %.2f m of the hinge %s-%s", g.name, worst,
                          j.g0->name, j.g1 == nullptr ? std::string("bg") : j.g1->name));
    }
  }
}

void Checker::check_gears() {
  gears.clear();
  for (const auto& [g1, g2] : sc->meshes) {
    const GearSpec& s1 = *g1->gear;
    const GearSpec& s2 = *g2->gear;
    const P c1 = g1->gear_center, c2 = g2->gear_center;
    const double a = dist(c1, c2);
    if (std::fabs(a - (s1.r + s2.r)) > 1e-9 || std::fabs(s1.m - s2.m) > 1e-12)
      fail(fmt::sprintf("%s/%s: centre distance %.4f != m(z1+z2)/2", g1->name, g2->name, a));
    const double err = mesh_phase_error(s1, g1->gear_phase, c1, s2, g2->gear_phase, c2);
    if (err > 1e-6)
      fail(fmt::sprintf("%s/%s: teeth not centred (phase error %.3f pitch)", g1->name, g2->name,
                        err));
    const Shape& r1 = rest.at(g1->gid);
    const Shape& r2 = rest.at(g2->gid);
    double d_rest = shapes_min_distance(r1, r2, 0.3);
    if (shapes_overlap(r1, r2)) d_rest = 0.0;
    const double d_min = rolling_clearance(r1, c1, s1, r2, c2, s2, 0.0);
    // single-flank test: turn gear 2 until one flank nearly touches (3 mm),
    // then roll: conjugate involutes keep the gap, tip interference makes it collapse
    std::vector<double> flank;
    for (double sgn : {1.0, -1.0}) {
      double lo = 0.0, hi = sgn * 0.5 * s2.pitch_angle;
      for (int it = 0; it < 14; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double dd = gap_at(r1, c1, 0.0, r2, c2, mid);
        if (dd > 0.003)
          lo = mid;
        else
          hi = mid;
      }
      flank.push_back(rolling_clearance(r1, c1, s1, r2, c2, s2, lo, 24));
    }
    const double fmin = std::min(flank[0], flank[1]);
    if (!(0.005 <= d_rest && d_rest <= 0.05) || d_min < 0.005)
      fail(fmt::sprintf("%s/%s: bad clearance (rest %.4f, rolling min %.4f)", g1->name, g2->name,
                        d_rest, d_min));
    if (fmin < 0.002)
      fail(fmt::sprintf("%s/%s: flanks interfere when the backlash is taken up (%.4f m)", g1->name,
                        g2->name, fmin));
    gears.push_back(GearRow{g1->name, g2->name, s1.z, s2.z, s1.m, d_rest, d_min, fmin});
    log(
        fmt::sprintf("gear mesh %-8s z=%-3d - %-8s z=%-3d m=%.3f: clearance at rest %.4f m, "
                     "min while rolling %.4f m, single-flank rolling min %.4f m (from 0.003)",
                     g1->name, s1.z, g2->name, s2.z, s1.m, d_rest, d_min, fmin));
  }
}

P Checker::point_at(std::size_t k, const Geom& g, P p) const {
  return Kinematics::xform(poses[k].second, kin->col(g.body), p);
}

const Shape& Checker::shape_at(std::size_t k, const Geom& g) const {
  return frames[k][static_cast<std::size_t>(g.gid)].s;
}

double Checker::covers(const Geom& g, const Geom& h) const {
  return covers(g, h, sample_points(h));
}

double Checker::covers(const Geom& g, const Geom& h, const std::vector<P>& pts) const {
  int hit = 0;
  for (const P p : pts)
    for (std::size_t k = 0; k < frames.size(); ++k)
      if (point_in_shape(point_at(k, h, p), shape_at(k, g))) {
        ++hit;
        break;
      }
  return hit / static_cast<double>(pts.size());
}

bool Checker::ever_inside(const Geom& g, const Geom* h, P p) const {
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const P w = h == nullptr ? p : point_at(k, *h, p);
    if (point_in_shape(w, shape_at(k, g))) return true;
  }
  return false;
}

void Checker::check_intents() {
  for (const IntentSpec& in : sc->intents) {
    const auto [ok, detail] = in.fn(*this);
    log(fmt::sprintf("intent %-4s %s (%s)", ok ? "ok" : "FAIL", in.description, detail));
    if (!ok) fail("intent not met: " + in.description + " (" + detail + ")");
  }
}

void Checker::check_readback(const std::string& text) { scenes::check_readback(*sc, text, errors); }

bool Checker::run() {
  sc->finish();
  check_ids(*sc, errors);
  check_polygons(*sc, errors);
  closure = check_joints(*sc, errors);
  fourbars = check_fourbars(*sc, errors, [this](const std::string& m) { log(m); });
  run_sweep();
  assign_collide_sets();
  check_rest_overlaps(*sc, rest, errors);
  check_still_parts();
  check_gears();
  check_sweep_collisions();
  check_intents();
  return errors.empty();
}

// ---------------------------------------------------------------------------
// Free helpers for the scene intents and the gear tests
// ---------------------------------------------------------------------------

bool overlaps_sometime(const Checker& chk, const Geom& g, const Geom& h) {
  for (const auto& fr : chk.frames) {
    const Placed& a = fr[static_cast<std::size_t>(g.gid)];
    const Placed& b = fr[static_cast<std::size_t>(h.gid)];
    if (shapes_overlap(a.s, b.s, a.bb, b.bb)) return true;
  }
  return false;
}

std::pair<double, double> travel(const Checker& chk, const Geom& g, P p) {
  std::vector<double> xs, ys;
  for (std::size_t k = 0; k < chk.frames.size(); ++k) {
    const P q = chk.point_at(k, g, p);
    xs.push_back(q.x);
    ys.push_back(q.y);
  }
  const auto [x0, x1] = std::minmax_element(xs.begin(), xs.end());
  const auto [y0, y1] = std::minmax_element(ys.begin(), ys.end());
  return {*x1 - *x0, *y1 - *y0};
}

double body_angle(const Checker& chk, std::size_t k, const Geom& g) {
  return chk.kin->body_xform(chk.poses[k].second, g.body).th;
}

std::vector<P> sample_points(const Geom& g, int n) {
  const Shape shape = g.world_shape(32);
  const Loop& outer = shape[0];
  const std::size_t step = std::max<std::size_t>(1, outer.size() / 16);
  std::vector<P> pts;
  for (std::size_t i = 0; i < outer.size(); i += step) pts.push_back(outer[i]);
  const BBox bb = shape_bbox(shape);
  for (int i = 1; i < n; ++i)
    for (int k = 1; k < n; ++k) {
      const P p{bb.x0 + (bb.x1 - bb.x0) * i / n, bb.y0 + (bb.y1 - bb.y0) * k / n};
      if (point_in_shape(p, shape)) pts.push_back(p);
    }
  return pts;
}

double gap_at(const Shape& r1, P c1, double th1, const Shape& r2, P c2, double th2) {
  const Shape a1 = place_shape(r1, rot_about(c1, th1));
  const Shape a2 = place_shape(r2, rot_about(c2, th2));
  if (shapes_overlap(a1, a2)) return 0.0;
  return shapes_min_distance(a1, a2, 0.3);
}

double rolling_clearance(const Shape& r1, P c1, const GearSpec& s1, const Shape& r2, P c2,
                         const GearSpec& s2, double offset2, int n, double pitches) {
  double best = gap_at(r1, c1, 0.0, r2, c2, offset2);
  for (int k = 1; k <= n; ++k) {
    const double th1 = pitches * s1.pitch_angle * k / n;
    best = std::min(best, gap_at(r1, c1, th1, r2, c2, offset2 - th1 * s1.z / s2.z));
    if (best == 0.0) break;
  }
  return best;
}

Pose rot_about(P c, double th) {
  const P r = rot(c, th);
  return {c.x - r.x, c.y - r.y, th};
}

Counts counts(const Design& sc) {
  Counts out;
  std::set<int> bodies;
  int hinges = 0;
  for (const Geom& g : sc.geoms) {
    if (g.role == "base") {
      ++out.base;
      continue;
    }
    ++out.geoms;
    if (g.body != 0) bodies.insert(g.body);
  }
  for (const Joint& j : sc.joints)
    if (j.kind == "hinge") {
      ++hinges;
      if (j.g1 == nullptr) ++out.bg_hinges;
    }
  out.bodies = static_cast<int>(bodies.size());
  out.hinges = hinges;
  out.fixjoints = static_cast<int>(sc.joints.size()) - hinges;
  out.motors = static_cast<int>(sc.motors().size());
  return out;
}

}  // namespace mechfab::scenes
