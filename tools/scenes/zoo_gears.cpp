// Zoo mechanisms: gears.  Each builder returns a
// Design; zoo_gears() lists them in README order.
//
// The external involute gears are design.hpp's GearSpec (module 0.12 m,
// 20 deg, THIN = half of the 0.025 m flank gap).  The racks, ring gears and
// the elliptical gears below have their own tooth generators (textbook
// geometry, written here): every flank is moved back by THIN along its
// normal, so a pair made of any of them and a GearSpec gear has 0.025 m of
// play per flank at rest, more than Box2D's 2 x 0.01 m polygon skin.
//
// The arithmetic follows the Python operation by operation (same order, same
// loop counts) so that the .phn text is what it was.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "design.hpp"
#include "zoo.hpp"
#include "zoo_common.hpp"

namespace mechfab::scenes {
namespace {

using namespace zoo;  // NOLINT: A..F, motor, glued, rail, base as in the Python's star import

const double ALPHA = radians(20.0);  // pressure angle, as GearSpec

double inv(double a) { return std::tan(a) - a; }

// ---------------------------------------------------------------------------
// Tooth generators
// ---------------------------------------------------------------------------

// Toothed edge of a straight rack in its own frame: u along the pitch line,
// v across it, teeth pointing to +v (the tips at v = add*m, the roots at
// v = -ded*m).  Teeth are centred at u = first_tooth + k*pi*m; the edge runs
// at the tip level from u0 to u1 with a tooth space wherever a whole space
// fits.  Straight flanks at the pressure angle, each moved back by 'thin'
// along its normal.  Returns the edge points (u, v) in order of increasing u.
Loop rack_edge(double m, double u0, double u1, double first_tooth, double thin = THIN,
               double add_ = 1.0, double ded = 1.25) {
  const double p = PI * m;
  const double ta = std::tan(ALPHA);
  const double w = p / 4.0 - thin / std::cos(ALPHA);  // half tooth thickness on the pitch line
  auto hw = [&](double v) { return w - v * ta; };     // half tooth width at height v
  Loop pts{{u0, add_ * m}};
  double k = std::ceil((u0 - first_tooth) / p - 1.0);  // an integer (Python int)
  while (true) {
    const double c0 = first_tooth + k * p;            // teeth around space k
    const double c1 = first_tooth + (k + 1) * p;
    if (c0 + hw(add_ * m) < u0) {
      k += 1;
      continue;
    }
    if (c1 - hw(add_ * m) > u1) break;
    pts.push_back({c0 + hw(add_ * m), add_ * m});
    pts.push_back({c0 + hw(-ded * m), -ded * m});
    pts.push_back({c1 - hw(-ded * m), -ded * m});
    pts.push_back({c1 - hw(add_ * m), add_ * m});
    k += 1;
  }
  pts.push_back({u1, add_ * m});
  return pts;
}

// Toothed hole of an internal (ring) gear with z teeth: its teeth point
// inwards, tips at R - add*m, space bottoms at R + ded*m (R = m z / 2).  The
// flanks are involutes of the base circle R cos(20 deg): a ring tooth has the
// shape of the tooth space of an external gear, so its half angle at radius
// rho is pi/2z - inv(20) + inv(alpha_rho) - thin/rb.  'phase' is the world
// angle of the axis of ring tooth 0.  Returns the loop (CCW; Design::polygon
// turns holes CW).
Loop ring_hole(double m, int z, double phase, P centre, double thin = THIN, double add_ = 1.0,
               double ded = 1.25, int n_flank = 8) {
  const double R = m * z / 2.0;
  const double rb = R * std::cos(ALPHA);
  const double r_tip = R - add_ * m;
  const double r_root = R + ded * m;
  if (r_tip < rb) throw std::runtime_error("ring tooth tips inside the base circle");
  auto tau = [&](double rho) {
    return PI / (2 * z) - inv(ALPHA) + inv(std::acos(rb / rho)) - thin / rb;
  };
  if (PI / z - tau(r_root) < 0.02 / r_root) throw std::runtime_error("tooth space pointed at the root");
  std::vector<double> radii;
  for (int i = 0; i < n_flank; ++i) radii.push_back(r_root + (r_tip - r_root) * i / (n_flank - 1.0));
  Loop pts;
  for (int k = 0; k < z; ++k) {
    const double c = phase + 2 * PI * k / z;
    for (const double rho : radii) pts.push_back(polar(rho, c - tau(rho), centre));  // flank in, root -> tip
    pts.push_back(polar(r_tip, c, centre));                                           // tip
    for (auto it = radii.rbegin(); it != radii.rend(); ++it)                         // flank out, tip -> root
      pts.push_back(polar(*it, c + tau(*it), centre));
    const double a0 = c + tau(r_root);
    const double a1 = c + 2 * PI / z - tau(r_root);
    for (const double t : {1.0 / 3, 2.0 / 3}) pts.push_back(polar(r_root, a0 + (a1 - a0) * t, centre));  // space bottom
  }
  return pts;
}

// Tooth-axis angle of a ring gear (z_ring teeth, centre c_ring) that meshes
// centred with the GearSpec pinion inside it (tooth axis phi_p, centre c_p).
// The pitch circles touch on the ray from the ring centre through the pinion
// centre; there a pinion tooth sits mid-way in a ring tooth space, both
// measured along the common pitch point direction.
double internal_mating_phase(const GearSpec& spec, double phi_p, P c_p, int z_ring, P c_ring) {
  const double beta = angle_of(sub(c_p, c_ring));
  const double t_p = py_mod(spec.z * (phi_p - beta) / (2 * PI), 1.0);
  return beta + 2 * PI * py_mod(t_p + 0.5, 1.0) / z_ring;
}

double internal_phase_error(const GearSpec& spec, double phi_p, P c_p, int z_ring, double phi_r, P c_ring) {
  const double beta = angle_of(sub(c_p, c_ring));
  const double t_p = spec.z * (phi_p - beta) / (2 * PI);
  const double t_r = z_ring * (phi_r - beta) / (2 * PI);
  const double e = py_mod(t_r - t_p - 0.5, 1.0);
  return std::min(e, 1.0 - e);
}

// GearSpec outline with only teeth 0..keep-1 (tooth k's axis at
// phase + k*2pi/z, CCW); the rest of the rim is cut down to r_blank, below
// the root circle, so that the mating rack runs free there.  With lead_tip
// the tip of the last tooth (the leading one when turning CCW) is cut down to
// that radius.
Loop mutilated_outline(const GearSpec& spec, double phase, P centre, int keep, double r_blank,
                       std::optional<double> lead_tip = std::nullopt) {
  const Loop full = spec.outline(phase, {0.0, 0.0});
  const std::size_t per = full.size() / static_cast<std::size_t>(spec.z);
  Loop pts;
  for (int k = 0; k < keep; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    Loop blk(full.begin() + static_cast<std::ptrdiff_t>(ku * per),
             full.begin() + static_cast<std::ptrdiff_t>((ku + 1) * per));
    if (lead_tip && k == keep - 1) {
      for (P& q : blk)
        if (!(scenes::hypot(q.x, q.y) <= *lead_tip)) q = mul(q, *lead_tip / scenes::hypot(q.x, q.y));
    }
    // drop the last root arc of the last tooth kept
    const std::size_t n = k < keep - 1 ? blk.size() : blk.size() - 2;
    pts.insert(pts.end(), blk.begin(), blk.begin() + static_cast<std::ptrdiff_t>(n));
  }
  const double a_last = angle_of(pts.back());
  double a_first = angle_of(pts.front());
  while (a_first < a_last) a_first += 2 * PI;
  const double d = 0.35 * (spec.pitch_angle / 2);
  pts.push_back(polar(spec.rf, a_last + d));
  const int n = std::max(8, static_cast<int>((a_first - a_last) / 0.12));
  for (int i = 0; i < n + 1; ++i) pts.push_back(polar(r_blank, a_last + d + (a_first - a_last - 2 * d) * i / n));
  pts.push_back(polar(spec.rf, a_first - d));
  for (P& q : pts) q = add(centre, q);
  return pts;
}

double dot2(P a, P b) { return a.x * b.x + a.y * b.y; }

// Pitch point, unit tangent (CCW) and outward normal at one arc length.
struct Frame {
  P pt;
  P t;
  P n;
};

// Elliptical pitch curve turning about a focus: r(phi) = a(1-e^2)/(1+e cos phi),
// phi from the near vertex (periapsis).  N teeth (odd, so that two equal
// gears mesh: tooth at periapsis, space at apoapsis) spaced evenly by arc
// length.  Each flank is the envelope of a straight-sided rack cutter rolling
// on the pitch curve: for the rack touching the pitch curve at arc s, the
// generated point is the foot of the perpendicular from the pitch point P(s)
// onto the cutter flank (law of gearing).  Two pitch curves that roll on each
// other and are cut by the same rack are conjugate.
class EllipseGear {
 public:
  EllipseGear(double a, double e, int N, double thin = THIN, double addendum = 1.0, double ded = 1.25,
              int n_tab = 6000)
      : a_(a), e_(e), N_(N), thin_(thin), add_(addendum), ded_(ded) {
    // arc length table over phi
    for (int i = 0; i < n_tab + 1; ++i) phis_.push_back(2 * PI * i / n_tab);
    Loop pts;
    for (const double f : phis_) pts.push_back(pitch_point(f));
    s_tab_.push_back(0.0);
    for (std::size_t i = 1; i < pts.size(); ++i) s_tab_.push_back(s_tab_.back() + dist(pts[i - 1], pts[i]));
    perimeter_ = s_tab_.back();
    p_ = perimeter_ / N;
    m_ = p_ / PI;
  }

  [[nodiscard]] double r(double phi) const { return a_ * (1 - py_pow(e_, 2.0)) / (1 + e_ * std::cos(phi)); }

  [[nodiscard]] P pitch_point(double phi) const { return polar(r(phi), phi); }

  [[nodiscard]] double phi_of_s(double s) const {
    s = py_mod(s, perimeter_);
    std::size_t lo = 0;
    std::size_t hi = s_tab_.size() - 1;
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      if (s_tab_[mid] <= s)
        lo = mid;
      else
        hi = mid;
    }
    const double f = (s - s_tab_[lo]) / (s_tab_[hi] - s_tab_[lo]);
    return phis_[lo] + f * (phis_[hi] - phis_[lo]);
  }

  // Pitch point, unit tangent (CCW) and outward normal at arc s.
  [[nodiscard]] Frame frame(double s) const {
    const double phi = phi_of_s(s);
    const double rr = r(phi);
    const double dr = a_ * (1 - py_pow(e_, 2.0)) * e_ * std::sin(phi) / py_pow(1 + e_ * std::cos(phi), 2.0);
    P t{dr * std::cos(phi) - rr * std::sin(phi), dr * std::sin(phi) + rr * std::cos(phi)};
    const double L = scenes::hypot(t.x, t.y);
    t = {t.x / L, t.y / L};
    return {polar(rr, phi), t, {t.y, -t.x}};
  }

  // Point of the flank that crosses the pitch curve at arc uk, at cutter
  // height v (v > 0 outside the pitch curve); side -1 = flank on the low-arc
  // side of its tooth, +1 = high-arc side.
  [[nodiscard]] P flank(double uk, int side, double v) const {
    const double sa = std::sin(ALPHA);
    const double ca = std::cos(ALPHA);
    const double delta = -side * v / (sa * ca);  // rolling position s = uk + delta
    const Frame fr = frame(uk + delta);
    // foot of the perpendicular from the pitch point onto the cutter flank
    return add(fr.pt, add(mul(fr.t, -delta * ca * ca), mul(fr.n, -side * delta * sa * ca)));
  }

  // Where the tip corner of the cutter flank crossing the pitch curve at arc
  // uk is, with the cutter touching the pitch curve at arc s (its path is the
  // trochoid that cuts the root fillet).
  [[nodiscard]] P corner(double uk, int side, double s) const {
    const double uc = uk + side * ded_ * m_ * std::tan(ALPHA);
    const Frame fr = frame(s);
    return add(fr.pt, add(mul(fr.t, uc - s), mul(fr.n, -ded_ * m_)));
  }

  // Arc of the pitch point whose normal passes through X, and the height of X
  // above the pitch curve along that normal.
  [[nodiscard]] std::pair<double, double> project(P X, double s_guess) const {
    double s = s_guess;
    for (int i = 0; i < 8; ++i) {
      const Frame fr = frame(s);
      s += dot2(sub(X, fr.pt), fr.t);
    }
    const Frame fr = frame(s);
    return {s, dot2(sub(X, fr.pt), fr.n)};
  }

  [[nodiscard]] P offset(double s, double h) const {
    const Frame fr = frame(s);
    return add(fr.pt, mul(fr.n, h));
  }

  // Outline in the gear's own frame (focus at the origin, periapsis on +x),
  // CCW.  Per tooth: fillet (cutter corner trochoid), flank from the cutter
  // tip up to the gear's tip height, tip along the pitch curve offset by
  // add*m, the other flank and fillet, root along the offset -ded*m.
  [[nodiscard]] Loop outline(int nf = 9) const {
    const double m = m_;
    const double w = p_ / 4.0 - thin_ / std::cos(ALPHA);
    const double sa = std::sin(ALPHA);
    const double ca = std::cos(ALPHA);
    const double top = add_ * m;

    auto v_top = [&](double uk, int side) {
      double lo = 0.0;
      double hi = top;
      for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (lo + hi);
        if (project(flank(uk, side, mid), uk).second < top)
          lo = mid;
        else
          hi = mid;
      }
      return lo;
    };
    // corner path from the root (s = corner's own arc) to the flank's lowest
    // point (s = uk + side * ded m / (sin cos))
    auto fillet = [&](double uk, int side) {
      const double s_root = uk + side * ded_ * m * std::tan(ALPHA);
      const double s_flank = uk + side * ded_ * m / (sa * ca);
      Loop out;
      for (const double f : {0.0, 0.35, 0.7}) out.push_back(corner(uk, side, s_root + (s_flank - s_root) * f));
      return out;
    };
    Loop pts;
    for (int k = 0; k < N_; ++k) {
      const double uc = k * p_;
      const double ul = uc - w;
      const double ur = uc + w;
      const double vl = v_top(ul, -1);
      const double vr = v_top(ur, +1);
      std::vector<double> vsl;
      std::vector<double> vsr;
      for (int i = 0; i < nf; ++i) {
        vsl.push_back(-ded_ * m + (vl + ded_ * m) * i / (nf - 1.0));
        vsr.push_back(-ded_ * m + (vr + ded_ * m) * i / (nf - 1.0));
      }
      Loop left = fillet(ul, -1);
      for (const double v : vsl) left.push_back(flank(ul, -1, v));
      Loop right;
      for (auto it = vsr.rbegin(); it != vsr.rend(); ++it) right.push_back(flank(ur, +1, *it));
      const Loop fr = fillet(ur, +1);
      right.insert(right.end(), fr.rbegin(), fr.rend());
      const double sl = project(left.back(), ul).first;
      const double sr = project(right.front(), ur).first;
      Loop tip;
      for (const double f : {1.0 / 3, 2.0 / 3}) tip.push_back(offset(sl + (sr - sl) * f, top));
      const double s0 = ur + ded_ * m * std::tan(ALPHA);
      const double s1 = uc + p_ - w - ded_ * m * std::tan(ALPHA);
      Loop root;
      for (const double f : {1.0 / 3, 2.0 / 3}) root.push_back(offset(s0 + (s1 - s0) * f, -ded_ * m));
      for (const Loop* part : {&left, &tip, &right, &root}) pts.insert(pts.end(), part->begin(), part->end());
    }
    return pts;
  }

 private:
  double a_;
  double e_;
  int N_;
  double thin_;
  double add_;
  double ded_;
  std::vector<double> phis_;
  std::vector<double> s_tab_;
  double perimeter_ = 0.0;  // Python self.P: length of the pitch curve
  double p_ = 0.0;          // circular pitch along the pitch curve
  double m_ = 0.0;          // its module
};

Loop circle_loop_ccw(P c, double r, int n) {
  Loop out;
  for (int i = 0; i < n; ++i) out.push_back(polar(r, 2 * PI * i / n, c));
  return out;
}

// ---------------------------------------------------------------------------
// Scenes
// ---------------------------------------------------------------------------

constexpr double M = 0.12;  // module of every gear here, metres

// A motor turns one way, so a plain pinion and a finite rack would run the
// rack out of its guides.  The classic remedy that keeps running is the stamp
// mill / drop hammer: the pinion keeps only 3 of its 18 teeth (the rest of its
// rim is cut down below the root circle), lifts the vertical rack while they
// mesh and lets go of it when the toothless part comes round; the rack falls
// back under gravity onto a glued anvil and waits there for the first tooth of
// the next turn.  The rack slides on two pins glued to the background that run
// in a long slot in its body (compact: side rails would need a rack twice as
// long because the teeth face the pinion).  A rack waiting at rest is not
// where a meshing rack would be, so the leading tooth's tip is cut down to
// r + m/4 and the anvil holds the rack where that tooth's flank meets the rack
// tooth tip at the start of the line of action (leading tooth 26 deg before
// the centre line): the first push is along the line of action, not a
// tip-on-corner knock.
Design rack_pinion() {
  Design sc("rack-pinion", "Rack and sector pinion (drop stamp)",
            "motor pinion with 3 of 18 teeth lifts a vertical rack sliding on two glued "
            "pins in its slot, then lets it fall back onto a glued anvil");
  const GearSpec sp(M, 18, THIN);
  const int keep = 3;
  const P Cp{0.0, 5.6};
  const double p = PI * M;
  const double th_wait = radians(-26.0);                  // leading tooth when it meets the rack
  const double lead0 = radians(-100.0);                   // leading tooth at rest
  const double phase = lead0 - (keep - 1) * sp.pitch_angle;  // tooth 0 = trailing tooth
  Geom& pinion = sc.polygon("pinion", {mutilated_outline(sp, phase, Cp, keep, sp.rf - 0.1, sp.r + 0.25 * M)},
                            ORANGE, NEW, A);
  sc.hinge(pinion, nullptr, Cp, motor(1.0, true, 800.0));
  // rack: pitch line x = r, teeth pointing -x; at rest the space the leading
  // tooth enters is where a meshing rack would be for that tooth at th_wait
  const double y_space = Cp.y + sp.r * th_wait;
  const double x_tip = sp.r - M;
  const double x_root = sp.r + 1.25 * M;
  const double wall = 0.24;
  const double slot_w = 0.36;
  const double pin_r = 0.15;
  const double x_s0 = x_root + wall;
  const double x_s1 = x_s0 + slot_w;
  const double x_back = x_s1 + wall;
  const double y_top = Cp.y + 1.2;
  const double y_bot = y_space - 2.6 - 2 * p;
  const double first = y_space + p / 2;  // a tooth above the first space
  const Loop edge = rack_edge(M, y_space - 2.2, first + p / 2, first - 12 * p);  // plain below
  Loop outer{{x_tip, y_bot}};
  for (const P& uv : edge) {  // rack frame (u, v) -> world (r - v, u)
    const P q{sp.r - uv.y, uv.x};
    if (q.y > y_bot) outer.push_back(q);
  }
  outer.push_back({x_tip, y_top});
  outer.push_back({x_back, y_top});
  outer.push_back({x_back, y_bot});
  std::erase_if(outer, [&](const P& q) { return !(q.y <= y_top); });
  const Loop slot{{x_s0, y_bot + 0.3}, {x_s1, y_bot + 0.3}, {x_s1, y_top - 0.3}, {x_s0, y_top - 0.3}};
  sc.polygon("rack", {outer, slot}, BLUE, NEW, A);
  const double x_pin = 0.5 * (x_s0 + x_s1);
  const std::pair<const char*, double> pins[] = {{"pin-high", y_top - 0.3 - 0.05 - pin_r},
                                                 {"pin-low", y_top - 0.3 - 0.05 - pin_r - 2.2}};
  for (const auto& [name, y] : pins) glued(sc.circle(name, {x_pin, y}, pin_r, DARKBROWN, 0, A));
  rail(sc, "anvil", x_tip - 0.2, x_back + 0.2, y_bot - 0.5, y_bot, A);
  base(sc, {-1.2, y_bot - 0.3});
  return sc;
}

// Driver, idler and driven gear in a row on background hinges: the idler
// changes only the sense of the output (driver and driven turn the same way)
// and leaves the ratio z1/z3 = 15/30.
Design gear_idler() {
  Design sc("gear-idler", "Gear train with an idler",
            "driver (z=15, motor), idler (z=20) and driven gear (z=30) on background "
            "hinges; the output turns the same way as the driver at half its speed");
  const GearSpec s1(M, 15, THIN);
  const GearSpec s2(M, 20, THIN);
  const GearSpec s3(M, 30, THIN);
  const P c1{-2.5, 3.0};
  const P c2 = mesh_centre(s1, c1, s2, radians(20.0));
  const P c3 = mesh_centre(s2, c2, s3, radians(-15.0));
  const double ph1 = 0.0;
  const double ph2 = mating_phase(s1, ph1, c1, s2, c2);
  const double ph3 = mating_phase(s2, ph2, c2, s3, c3);
  Geom& g1 = sc.gear("driver", s1, c1, ph1, ORANGE, NEW, A);
  Geom& g2 = sc.gear("idler", s2, c2, ph2, GREEN, NEW, A);
  Geom& g3 = sc.gear("driven", s3, c3, ph3, BLUE, NEW, A);
  sc.hinge(g1, nullptr, c1, motor(1.5, true, 400.0));
  sc.hinge(g2, nullptr, c2);
  sc.hinge(g3, nullptr, c3);
  base(sc, {0.0, 1.0});
  return sc;
}

// A z=18 pinion meshing inside a z=36 ring gear.  The ring is one polygon, an
// outer circle with the toothed hole; its teeth are stub teeth (addendum 0.8
// module) as usual for internal gears, which keeps their tips clear of the
// pinion's flank below its base circle.  A ring has no material at its
// centre, so, as a user does, a spoke bar is welded across it and hinged to
// the background there; the spoke sweeps over the pinion and its axle, so it
// is on its own layer.
Design internal_gear() {
  Design sc("internal-gear", "Internal gear",
            "z=18 motor pinion inside a z=36 ring gear (polygon with a toothed hole) "
            "carried by a welded spoke; both on background hinges, same sense, ratio 1/2");
  const GearSpec sp(M, 18, THIN);
  const int zr = 36;
  const double R = M * zr / 2;
  const P Cr{0.0, 3.6};
  const P Cp{Cr.x + R - sp.r, Cr.y};
  const double php = 0.0;
  const double phr = internal_mating_phase(sp, php, Cp, zr, Cr);
  const double r_out = R + 1.25 * M + 0.35;
  Geom& ring = sc.polygon("ring", {circle_loop_ccw(Cr, r_out, 96), ring_hole(M, zr, phr, Cr, THIN, 0.8)}, BLUE,
                          NEW, A);
  Geom& pinion = sc.gear("pinion", sp, Cp, php, ORANGE, NEW, A);
  const double ang = radians(90.0);
  const P e0 = polar(r_out - 0.12, ang, Cr);
  const P e1 = polar(r_out - 0.12, ang + PI, Cr);
  Geom& spoke = sc.bar("spoke", e0, e1, 0.3, 0.0, SLATE, ring, B);
  sc.fix(spoke, ring, polar(r_out - 0.15, ang, Cr));
  sc.hinge(pinion, nullptr, Cp, motor(1.5, true, 400.0));
  sc.hinge(spoke, nullptr, Cr);
  base(sc, {0.0, 0.6});
  return sc;
}

// Sun z=15 (motor), three planets z=15 on a carrier, fixed ring z=45 (stub
// teeth, addendum 0.8 module) glued to the background.  (15 + 45) / 3 = 20,
// so three planets 120 deg apart all mesh; carrier / sun = 15 / 60 = 1/4,
// planets turn -2 times per carrier turn.  The carrier (a three-armed plate
// hinged to the background on the sun's axis) lies over the sun and the
// planets, so it is on its own layer.
Design planetary() {
  Design sc("planetary", "Planetary gear set",
            "sun (z=15, motor), three planets (z=15) hinged to a carrier, fixed ring "
            "(z=45) glued to the background; carrier turns at 1/4 of the sun");
  const int zs = 15;
  const int zp = 15;
  const int zr = 45;
  const GearSpec ss(M, zs, THIN);
  const GearSpec spl(M, zp, THIN);
  const double R = M * zr / 2;
  const P Ctr{0.0, 4.0};
  const double phr = 0.0;
  const double r_out = R + 1.25 * M + 0.35;
  Geom& ring = sc.polygon("ring", {circle_loop_ccw(Ctr, r_out, 120), ring_hole(M, zr, phr, Ctr, THIN, 0.8)},
                          DARKBROWN, 0, A);
  glued(ring);
  const double a = ss.r + spl.r;
  std::vector<P> cps;
  for (int k = 0; k < 3; ++k) cps.push_back(polar(a, radians(90 + 120 * k), Ctr));
  // planet phases from the ring, the sun's from planet 0
  std::vector<double> phps;
  for (const P& cp : cps) {
    const double beta = angle_of(sub(cp, Ctr));
    const double t_r = py_mod(zr * (phr - beta) / (2 * PI), 1.0);
    phps.push_back(beta + 2 * PI * py_mod(t_r - 0.5, 1.0) / zp);
  }
  for (std::size_t k = 0; k < cps.size(); ++k)
    if (!(internal_phase_error(spl, phps[k], cps[k], zr, phr, Ctr) < 1e-9))
      throw std::logic_error("planetary: planet does not mesh with the ring");
  const double phs = mating_phase(spl, phps[0], cps[0], ss, Ctr);
  for (std::size_t k = 0; k < cps.size(); ++k) {
    const double err = mesh_phase_error(ss, phs, Ctr, spl, phps[k], cps[k]);
    if (!(err < 1e-9)) throw std::logic_error(fmt::format("planetary: sun phase error {}", err));
  }
  Geom& sun = sc.gear("sun", ss, Ctr, phs, ORANGE, NEW, A);
  sc.hinge(sun, nullptr, Ctr, motor(2.0, true, 600.0));
  Loop arm;
  for (int k = 0; k < 3; ++k) {
    const double t0 = radians(90 + 120 * k);
    const std::pair<double, double> corners[] = {{-0.16, a + 0.32}, {0.16, a + 0.32}, {0.5, 0.55}};
    for (const auto& [da, rr] : corners) arm.push_back(polar(rr, rr > 1 ? t0 + da : t0 + 1.05, Ctr));
  }
  Geom& carrier = sc.polygon("carrier", {arm}, PURPLE, NEW, B);
  sc.hinge(carrier, nullptr, Ctr);
  const Color cols[] = {GREEN, TEAL, LIME};
  for (std::size_t k = 0; k < cps.size(); ++k) {
    Geom& pl = sc.gear(fmt::format("planet{}", k + 1), spl, cps[k], phps[k], cols[k], NEW, A);
    sc.hinge(pl, carrier, cps[k]);
  }
  base(sc, {0.0, 0.4});
  return sc;
}

// Two equal elliptical gears (a = 1.6 m, e = 0.4), each turning about a
// focus, centre distance 2a: the pitch ellipses roll on each other, the ratio
// swinging between (1-e)/(1+e) and (1+e)/(1-e) each turn (quick return).
// 25 teeth (odd: tooth at the near vertex of one meets the space at the far
// vertex of the other), spaced by arc length and cut by rolling a rack cutter
// on the pitch curve, so the pair is conjugate all round.
Design elliptical_gears() {
  Design sc("elliptical-gears", "Elliptical gears",
            "two equal elliptical gears (25 teeth) turning about their foci, 2a apart; "
            "the driven one turns 0.43..2.33 times as fast as the motor one over each turn");
  const double a = 1.6;
  const double e = 0.4;
  const int N = 25;
  const EllipseGear eg(a, e, N);
  const Loop out = eg.outline();
  const P O1{-a, 3.4};
  const P O2{a, 3.4};
  Loop l1;
  Loop l2;
  for (const P& q : out) {
    l1.push_back(add(O1, q));
    l2.push_back(add(O2, q));
  }
  Geom& g1 = sc.polygon("driver", {l1}, ORANGE, NEW, A);
  Geom& g2 = sc.polygon("driven", {l2}, BLUE, NEW, A);
  sc.hinge(g1, nullptr, O1, motor(1.0, true, 500.0));
  sc.hinge(g2, nullptr, O2);
  base(sc, {0.0, 0.8});
  return sc;
}

// A waving puppet: the motor pinion (z=15) turns a sun-face gear (z=30) with
// its eyes and smile cut out of it; a crank pin on the face gear drives a rod
// to the puppet's shoulder lever (a crank-rocker four-bar: crank 0.6, rod 3.0,
// lever 1.2, ground 3.22 m), so the arm, bent at the shoulder, waves through
// ~60 deg once per turn of the face.  The puppet's body and head are glued to
// the background on a layer of their own (the lever and the rod pass over
// them); the arm is hinged to the body at the shoulder.
Design gear_puppet() {
  Design sc("gear-puppet", "Waving gear puppet",
            "motor pinion turns a sun-face gear (eyes and smile cut out); its crank pin "
            "and a rod make a puppet glued to the background wave its arm");
  const GearSpec sm(M, 15, THIN);
  const GearSpec sf(M, 30, THIN);
  const P O{0.0, 4.3};
  const P cM = mesh_centre(sf, O, sm, radians(-90.0));
  const double phF = 0.0;
  const double phM = mating_phase(sf, phF, O, sm, cM);
  Shape face_loops{sf.outline(phF, O)};
  for (const double x : {-0.55, 0.55}) face_loops.push_back(circle_loop_ccw(add(O, {x, 0.5}), 0.22, 24));  // eyes
  Loop smile;
  for (int ad = 215; ad < 330; ad += 10) smile.push_back(polar(1.15, radians(ad), O));
  for (int ad = 325; ad > 210; ad -= 10) smile.push_back(polar(0.85, radians(ad), O));
  face_loops.push_back(smile);
  Geom& face = sc.polygon("face-gear", face_loops, YELLOW, NEW, A);
  Geom& pinion = sc.gear("pinion", sm, cM, phM, ORANGE, NEW, A);
  sc.hinge(pinion, nullptr, cM, motor(1.5, true, 400.0));
  sc.hinge(face, nullptr, O);
  // puppet (glued decoration): body, head; shoulder S on the body's right
  const P S{3.2, 4.7};
  Geom& body = glued(sc.polygon("body", {{{2.3, 2.6}, {3.4, 2.6}, {3.3, 4.9}, {2.4, 4.9}}},
                                Color{0.35, 0.55, 0.80}, 0, D));
  glued(sc.circle("head", {2.85, 5.45}, 0.45, CREAM, 0, D));
  const double a_c = 0.6;
  const double b_c = 3.0;
  const double c_c = 1.2;
  const P Pc = polar(a_c, radians(-30.0), O);                 // crank pin at rest
  const P Q = circle_intersection(S, c_c, Pc, b_c, true);     // lever end, below S-P
  Geom& rod = sc.bar("rod", Pc, Q, 0.22, 0.15, RED, NEW, B);
  Geom& lever = sc.bar("lever", Q, S, 0.26, 0.15, CORAL, NEW, C);
  const double up = angle_of(sub(S, Q)) - radians(30.0);    // arm bent 30 deg at the shoulder
  const P H = polar(1.5, up, S);
  Geom& arm = sc.bar("arm", S, H, 0.26, 0.15, CORAL, lever, C);
  Geom& hand = sc.circle("hand", H, 0.24, CREAM, lever, C);
  sc.fix(arm, lever, S);
  sc.fix(hand, arm, H);
  sc.hinge(rod, face, Pc);
  sc.hinge(rod, lever, Q);
  sc.hinge(lever, body, S);
  sc.add_fourbar("wave", O, Pc, Q, S, face);
  base(sc, {3.6, 1.0});
  return sc;
}

}  // namespace

std::vector<SceneEntry> zoo_gears() {
  return {
      {"rack-pinion", rack_pinion},
      {"gear-idler", gear_idler},
      {"internal-gear", internal_gear},
      {"planetary", planetary},
      {"elliptical-gears", elliptical_gears},
      {"gear-puppet", gear_puppet},
  };
}

}  // namespace mechfab::scenes
