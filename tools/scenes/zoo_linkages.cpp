// Zoo mechanisms: linkages.  Everything is
// bars and hinges with one motor crank; no part is meant to touch another,
// so every link stays on the default layer A and only links that cross a
// link they are not hinged to were moved to another layer, as a user does
// after seeing them catch.  Each hinge joins two geoms (or a geom and the
// background), as Algodoo's hinge tool makes them: where three links share a
// pin there are two hinges at that point.  Units: metres, world frame.
//
// Python locals named like a type or a layer constant (P, F) are renamed
// (P_, Fp, Ft); everything else keeps the Python names.
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "zoo.hpp"
#include "zoo_common.hpp"

namespace mechfab::scenes {

namespace {

using namespace zoo;  // NOLINT: the layer constants and drawing helpers

constexpr double BAR_W = 0.25;  // bar width: hinge anchors 0.125 m from the long edges

// -- small drawing and geometry helpers --------------------------------------

// The intersection of two circles closest to the point 'near' (the assembly
// branch the drawing is in).
P meet(P c0, double r0, P c1, double r1, P near) {
  const P a = circle_intersection(c0, r0, c1, r1, true);
  const P b = circle_intersection(c0, r0, c1, r1, false);
  return dist(a, near) <= dist(b, near) ? a : b;
}

// A motor crank drawn as a bar from its background axle O to its pin P.
Geom& crank_bar(Design& sc, const std::string& name, P O, P P_, double speed = 1.5,
                bool ccw = true, double torque = 400.0, int collide = A, Color color = ORANGE,
                double width = 0.3, double ext = 0.2) {
  Geom& g = sc.bar(name, O, P_, width, ext, color, NEW, collide);
  sc.hinge(g, nullptr, O, motor(speed, ccw, torque));
  return g;
}

// The drive of a rocker: crank axle M, crank radius a, rod length b.
struct Drive {
  P M;
  double a;
  double b;
};

// A centred crank-rocker that swings the arm of length e about G between the
// angles psi1 and psi2 (radians): the crank axle M lies on the line through
// the two extreme arm tips, D beyond the psi2 tip; crank radius a = half the
// chord, rod b = D + a.
Drive drive_for(P G, double e, double psi1, double psi2, double Dd) {
  const P T1 = polar(e, psi1, G);
  const P T2 = polar(e, psi2, G);
  const P u = mul(sub(T2, T1), 1.0 / dist(T1, T2));
  const double a = dist(T1, T2) / 2;
  return {add(T2, mul(u, Dd)), a, Dd + a};
}

// Outline (world CCW loop) of a bar along the polyline pts, 'ext' past the
// end points, mitred at the bends.
Loop bent_bar_loop(const std::vector<P>& pts, double width = BAR_W, double ext = 0.15) {
  const size_t n = pts.size();
  std::vector<P> dirs;
  for (size_t i = 0; i + 1 < n; ++i) {
    dirs.push_back(mul(sub(pts[i + 1], pts[i]), 1.0 / dist(pts[i], pts[i + 1])));
  }
  std::vector<P> ends;
  ends.push_back(sub(pts[0], mul(dirs[0], ext)));
  for (size_t i = 1; i + 1 < n; ++i) {
    ends.push_back(pts[i]);
  }
  ends.push_back(add(pts[n - 1], mul(dirs.back(), ext)));
  const double h = width / 2;
  Loop left;
  Loop right;
  for (size_t i = 0; i < ends.size(); ++i) {
    const P p = ends[i];
    if (i == 0 || i == n - 1) {
      const P d = i == 0 ? dirs[0] : dirs.back();
      const P nrm{-d.y, d.x};
      left.push_back(add(p, mul(nrm, h)));
      right.push_back(sub(p, mul(nrm, h)));
      continue;
    }
    const P d0 = dirs[i - 1];
    const P d1 = dirs[i];
    const P n0{-d0.y, d0.x};
    const P n1{-d1.y, d1.x};
    P m = add(n0, n1);
    m = mul(m, 1.0 / hypot(m.x, m.y));
    const double k = h / (m.x * n0.x + m.y * n0.y);  // mitre length
    left.push_back(add(p, mul(m, k)));
    right.push_back(sub(p, mul(m, k)));
  }
  Loop out = right;
  out.insert(out.end(), left.rbegin(), left.rend());
  return out;
}

Geom& bent_bar(Design& sc, const std::string& name, const std::vector<P>& pts, Color color,
               int collide = A, double width = BAR_W, double ext = 0.15) {
  return sc.polygon(name, {bent_bar_loop(pts, width, ext)}, color, NEW, collide);
}

// -- 1. crank-rocker -----------------------------------------------------------

Design crank_rocker() {
  Design sc("crank-rocker", "Crank-rocker",
            "Grashof four-bar (crank 1, coupler 3, rocker 2.5, ground 3 m): the motor turns "
            "the short crank fully round and the rocker swings on its background hinge");
  const P O{0.0, 3.4};
  const P G{3.0, 3.4};
  const double a = 1.0;
  const double b = 3.0;
  const double c = 2.5;
  const P P_ = add(O, {0.0, a});
  const P Q = meet(P_, b, G, c, {3.2, 5.8});
  Geom& crank = crank_bar(sc, "crank", O, P_);
  Geom& coupler = sc.bar("coupler", P_, Q, BAR_W, 0.15, BLUE, NEW, A);
  Geom& rocker = sc.bar("rocker", G, Q, BAR_W, 0.15, GREEN, NEW, A);
  sc.hinge(coupler, crank, P_);
  sc.hinge(coupler, rocker, Q);
  sc.hinge(rocker, nullptr, G);
  sc.add_fourbar("crank-rocker", O, P_, Q, G, crank);
  base(sc, {1.5, 0.9});
  return sc;
}

// -- 2. double-rocker ----------------------------------------------------------

Design double_rocker() {
  Design sc("double-rocker", "Double-rocker",
            "Grashof double-rocker (coupler shortest: ground 3.6, rockers 3 and 2.6, coupler "
            "1.4 m) whose left rocker is swung by a short motor crank through a rod, so both "
            "rockers swing");
  const P G1{-1.8, 2.4};
  const P G2{1.8, 2.4};
  const double c1 = 3.0;
  const double c2 = 2.6;
  const double b = 1.4;
  const double e = 2.0;  // where the drive rod grips rocker 1
  const double psi1 = radians(35);
  const double psi2 = radians(65);
  const auto [M, a, rod_len] = drive_for(G1, e, psi1, psi2, 2.0);
  const P K = polar(a, radians(-60), M);  // crank pin at rest
  const P T = meet(K, rod_len, G1, e, polar(e, (psi1 + psi2) / 2, G1));
  const double th1 = angle_of(sub(T, G1));
  const P Q1 = polar(c1, th1, G1);
  const P Q2 = meet(Q1, b, G2, c2, add(G2, {-0.9, 2.4}));
  Geom& crank = crank_bar(sc, "crank", M, K);
  Geom& rod = sc.bar("rod", K, T, BAR_W, 0.15, BLUE, NEW, A);
  Geom& r1 = sc.bar("rocker1", G1, Q1, BAR_W, 0.15, GREEN, NEW, A);
  Geom& cp = sc.bar("coupler", Q1, Q2, BAR_W, 0.15, PURPLE, NEW, A);
  Geom& r2 = sc.bar("rocker2", G2, Q2, BAR_W, 0.15, TEAL, NEW, A);
  sc.hinge(rod, crank, K);
  sc.hinge(rod, r1, T);
  sc.hinge(r1, nullptr, G1);
  sc.hinge(cp, r1, Q1);
  sc.hinge(cp, r2, Q2);
  sc.hinge(r2, nullptr, G2);
  sc.add_fourbar("drive", M, K, T, G1, crank);  // the drive is a crank-rocker
  base(sc, {0.0, 0.9});
  return sc;
}

// -- 3. Chebyshev's lambda -----------------------------------------------------

Design chebyshev_lambda() {
  Design sc("chebyshev-lambda", "Chebyshev lambda",
            "Chebyshev's lambda linkage (crank 1, coupler 2.5 extended to 5, rocker 2.5, "
            "ground 2; x1.1 m) hanging from the background: the foot at the coupler's end "
            "traces a D whose straight side (the one nearest the pivots) takes half a turn");
  const double s = 1.1;
  const P O1{0.0, 6.6};  // crank axle, rocker pivot
  const P O2{2 * s, 6.6};
  const P A_ = polar(s, radians(200), O1);  // crank pin at rest
  const P B_ = meet(A_, 2.5 * s, O2, 2.5 * s, add(O2, {0.0, -2.5 * s}));
  const P P_ = add(B_, sub(B_, A_));  // the foot, 5 s from the crank pin
  Geom& crank = crank_bar(sc, "crank", O1, A_);
  Geom& coupler = sc.bar("coupler", A_, P_, BAR_W, 0.15, BLUE, NEW, A);
  Geom& rocker = sc.bar("rocker", O2, B_, BAR_W, 0.15, GREEN, NEW, A);
  sc.hinge(coupler, crank, A_);
  sc.hinge(coupler, rocker, B_);
  sc.hinge(rocker, nullptr, O2);
  // a Grashof crank-rocker with the crank shortest, but its transmission
  // angle drops to 23 deg: not declared with add_fourbar (its checker would
  // refuse the textbook proportions)
  base(sc, {-2.6, 0.9});
  return sc;
}

// -- 4. Theo Jansen's leg --------------------------------------------------------

// A rigid triangle of three bars welded at its corners (fixjoints), the way a
// user glues rods into a truss.  Bars P0-P1, P0-P2, P1-P2; the first one
// carries the body.  Returns the three bars.
std::array<Geom*, 3> welded_triangle(Design& sc, const std::array<std::string, 3>& names, P P0,
                                     P P1, P P2, Color color, int collide = A) {
  Geom& b01 = sc.bar(names[0], P0, P1, BAR_W, 0.15, color, NEW, collide);
  Geom& b02 = sc.bar(names[1], P0, P2, BAR_W, 0.15, color, b01, collide);
  Geom& b12 = sc.bar(names[2], P1, P2, BAR_W, 0.15, color, b01, collide);
  sc.fix(b02, b01, P0);
  sc.fix(b12, b01, P1);
  sc.fix(b12, b02, P2);
  return {&b01, &b02, &b12};
}

Design jansen_leg() {
  Design sc("jansen-leg", "Jansen leg",
            "one Theo Jansen leg (the Holy Numbers, 1 unit = 5 cm) on a motor crank: two "
            "welded-rod triangles and four rods; the foot traces the flat-bottomed "
            "Strandbeest stride");
  const double k_ = 0.05;
  const double a = k_ * 38.0;
  const double b = k_ * 41.5;
  const double c = k_ * 39.3;
  const double d = k_ * 40.1;
  const double e = k_ * 55.8;
  const double f = k_ * 39.4;
  const double g = k_ * 36.7;
  const double h = k_ * 65.7;
  const double i = k_ * 49.0;
  const double j = k_ * 50.0;
  const double k = k_ * 61.9;
  const double l = k_ * 7.8;
  const double m = k_ * 15.0;
  const P O{5.8, 6.0};
  const P Y = add(O, {-a, -l});            // the frame pivot
  const P X = polar(m, radians(30), O);    // crank pin at rest
  const P U = meet(X, j, Y, b, add(O, {-1.5, 1.6}));
  const P W = meet(Y, d, U, e, add(O, {-3.8, 0.1}));
  const P L2 = meet(X, k, Y, c, add(O, {-1.1, -2.2}));
  const P L1 = meet(W, f, L2, g, add(O, {-2.8, -1.6}));
  const P Ft = meet(L1, h, L2, i, add(O, {-1.5, -4.6}));
  Geom& crank = crank_bar(sc, "crank", O, X);
  // layers: the two triangles and the crank on A; the rods that cross them
  // or share a pin with a rod they are not hinged to on B and C
  Geom& rj = sc.bar("rod-j", X, U, BAR_W, 0.15, BLUE, NEW, C);
  Geom& rk = sc.bar("rod-k", X, L2, BAR_W, 0.15, SKY, NEW, B);
  const auto hip = welded_triangle(sc, {"hip-b", "hip-d", "hip-e"}, Y, U, W, GREEN);
  Geom& tb = *hip[0];
  Geom& td = *hip[1];
  Geom& rc = sc.bar("rod-c", Y, L2, BAR_W, 0.15, TEAL, NEW, C);
  Geom& rf = sc.bar("rod-f", W, L1, BAR_W, 0.15, LIME, NEW, B);
  Geom& lg = *welded_triangle(sc, {"shin-g", "shin-h", "shin-i"}, L1, L2, Ft, RED)[0];
  sc.hinge(rj, crank, X);
  sc.hinge(rk, crank, X);
  sc.hinge(tb, nullptr, Y);
  sc.hinge(rc, tb, Y);
  sc.hinge(rj, tb, U);
  sc.hinge(rf, td, W);
  sc.hinge(rf, lg, L1);
  sc.hinge(rk, lg, L2);
  sc.hinge(rc, lg, L2);
  // both crank loops (X-U-Y and X-L2-Y) are Grashof crank-rockers with the
  // crank shortest, but with transmission angles down to 28 and 9 deg: not
  // declared with add_fourbar (its checker would refuse the Holy Numbers)
  base(sc, add(O, {1.6, -4.2}));
  return sc;
}

// -- 5. Klann's leg ------------------------------------------------------------

// Joint positions of a Klann leg (leg retracted), from the usual
// mechanicalspider drawing: crank axle 12, rocker pivots 14 and 15 on the
// frame, crank pin 23, coupler-rocker 34, coupler-leg 36, leg-rocker 56, foot.
const std::map<std::string, P>& klann() {
  static const std::map<std::string, P> points = {
      {"J12", {41.395, 26.641}}, {"J14", {27.690, 19.705}}, {"J15", {27.690, 31.092}},
      {"J23", {46.756, 27.872}}, {"J34", {32.223, 24.547}}, {"J36", {21.602, 24.375}},
      {"J56", {23.149, 38.227}}, {"FOOT", {23.771, 0.003}}};
  return points;
}

Design klann_leg() {
  Design sc("klann-leg", "Klann leg",
            "one Klann leg on a motor crank: crank-rocker whose bent coupler drives the bent "
            "leg, the leg's top held by a second rocker; the foot steps along a long flat "
            "stroke and lifts on the return");
  const double k_ = 0.15;
  const P off{0.6, 1.35};
  std::map<std::string, P> Pt;
  for (const auto& [n, v] : klann()) {
    Pt[n] = add(off, mul(v, k_));
  }
  Geom& crank = crank_bar(sc, "crank", Pt["J12"], Pt["J23"], 1.5, false);
  Geom& coupler = bent_bar(sc, "coupler", {Pt["J23"], Pt["J34"], Pt["J36"]}, BLUE, A);
  Geom& r4 = sc.bar("rocker-low", Pt["J14"], Pt["J34"], BAR_W, 0.15, GREEN, NEW, A);
  Geom& r5 = sc.bar("rocker-high", Pt["J15"], Pt["J56"], BAR_W, 0.15, TEAL, NEW, A);
  Geom& leg = bent_bar(sc, "leg", {Pt["J56"], Pt["J36"], Pt["FOOT"]}, RED, A);
  sc.hinge(coupler, crank, Pt["J23"]);
  sc.hinge(r4, nullptr, Pt["J14"]);
  sc.hinge(coupler, r4, Pt["J34"]);
  sc.hinge(r5, nullptr, Pt["J15"]);
  sc.hinge(leg, r5, Pt["J56"]);
  sc.hinge(leg, coupler, Pt["J36"]);
  sc.add_fourbar("crank-rocker", Pt["J12"], Pt["J23"], Pt["J34"], Pt["J14"], crank);
  base(sc, {7.0, 1.0});
  return sc;
}

// -- 6. pantograph ---------------------------------------------------------------

Design pantograph() {
  Design sc("pantograph", "Pantograph",
            "pantograph (two 2.8 m arms, two 1.4 m links: a parallelogram with an extended "
            "arm, fixed pivot on the background) whose input pin rides on the rod of a small "
            "crank-rocker: the pen point traces the input's loop scaled x2");
  const double Ls = 1.4;  // short links; long arms 2 Ls
  // the drive: crank-rocker (crank 0.4, rod 1.6, rocker 1.2, ground 1.7), input
  // pin at the middle of the rod
  const P M{2.6, 1.8};
  const P Gd = add(M, {1.7, 0.0});
  const double a = 0.4;
  const double b = 1.6;
  const double c = 1.2;
  const P K = polar(a, radians(120), M);
  const P R = meet(K, b, Gd, c, add(Gd, {0.0, c}));
  const P I = lerp(K, R, 0.5);
  const P Fp = add(I, {-1.8, 0.6});         // the fixed pivot
  const P O_ = add(Fp, mul(sub(I, Fp), 2.0));  // the pen point
  const P Q = meet(Fp, 2 * Ls, O_, 2 * Ls, add(lerp(Fp, O_, 0.5), {0.0, 2.0}));
  const P Mq = lerp(Fp, Q, 0.5);
  const P Nq = lerp(Q, O_, 0.5);
  Geom& crank = crank_bar(sc, "crank", M, K);
  Geom& rod = sc.bar("rod", K, R, BAR_W, 0.15, BLUE, NEW, A);
  Geom& rocker = sc.bar("rocker", Gd, R, BAR_W, 0.15, GREEN, NEW, A);
  // the pantograph sweeps over the drive: its bars go on layer B
  Geom& arm1 = sc.bar("arm-fixed", Fp, Q, BAR_W, 0.15, PURPLE, NEW, B);
  Geom& arm2 = sc.bar("arm-pen", Q, O_, BAR_W, 0.15, PINK, NEW, B);
  Geom& l1 = sc.bar("link-1", Mq, I, BAR_W, 0.15, TEAL, NEW, B);
  Geom& l2 = sc.bar("link-2", Nq, I, BAR_W, 0.15, LIME, NEW, B);
  sc.hinge(rod, crank, K);
  sc.hinge(rod, rocker, R);
  sc.hinge(rocker, nullptr, Gd);
  sc.add_fourbar("drive", M, K, R, Gd, crank);
  sc.hinge(arm1, nullptr, Fp);
  sc.hinge(arm2, arm1, Q);
  sc.hinge(l1, arm1, Mq);
  sc.hinge(l2, arm2, Nq);
  sc.hinge(l2, l1, I);
  sc.hinge(rod, l1, I);
  base(sc, {0.0, 0.9});
  return sc;
}

// -- 7. Peaucellier-Lipkin --------------------------------------------------------

Design peaucellier_lipkin() {
  Design sc("peaucellier-lipkin", "Peaucellier-Lipkin",
            "Peaucellier-Lipkin inversor (arms 3, rhombus 1.2, input link 1.2 m) whose "
            "input link is rocked +-40 deg by a motor crank and rod (a crank-rocker): the "
            "far rhombus corner runs up and down an exact straight line");
  const P O{0.6, 4.0};  // the arms' background pivot
  const double l = 3.0;  // arms, rhombus side, input link
  const double s = 1.2;
  const double r = 1.2;
  const P Qp = add(O, {r, 0.0});  // input link pivot, r from O
  const double e = 0.8;           // the rod grips the input link e from Qp
  const auto [M, a, rod_len] = drive_for(Qp, e, radians(40), radians(-40), 2.0);
  const P K = polar(a, radians(180), M);  // crank pin at rest
  const P T = meet(K, rod_len, Qp, e, add(Qp, {e, 0.0}));
  const double phi = angle_of(sub(T, Qp));
  const P C_ = polar(r, phi, Qp);
  const P A_ = meet(O, l, C_, s, add(O, {2.6, 1.2}));
  const P B_ = meet(O, l, C_, s, add(O, {2.6, -1.2}));
  const P P_ = meet(A_, s, B_, s, add(O, {3.5, 0.0}));
  // layers: the drive (crank, rod, input link) on B, arms and the near
  // rhombus sides on A, the far rhombus sides on C
  Geom& crank = crank_bar(sc, "crank", M, K, 1.5, true, 400.0, B);
  Geom& rod = sc.bar("rod", K, T, BAR_W, 0.15, BLUE, NEW, B);
  Geom& inp = sc.bar("input", Qp, C_, BAR_W, 0.15, GREEN, NEW, B);
  Geom& armA = sc.bar("arm-a", O, A_, BAR_W, 0.15, PURPLE, NEW, A);
  Geom& armB = sc.bar("arm-b", O, B_, BAR_W, 0.15, PURPLE, NEW, A);
  Geom& ca = sc.bar("rhomb-ca", C_, A_, BAR_W, 0.15, TEAL, NEW, A);
  Geom& cb = sc.bar("rhomb-cb", C_, B_, BAR_W, 0.15, TEAL, NEW, A);
  Geom& ap = sc.bar("rhomb-ap", A_, P_, BAR_W, 0.15, SKY, NEW, C);
  Geom& bp = sc.bar("rhomb-bp", B_, P_, BAR_W, 0.15, SKY, NEW, C);
  sc.hinge(rod, crank, K);
  sc.hinge(rod, inp, T);
  sc.hinge(inp, nullptr, Qp);
  sc.add_fourbar("drive", M, K, T, Qp, crank);
  sc.hinge(armA, nullptr, O);
  sc.hinge(armB, armA, O);
  sc.hinge(ca, inp, C_);
  sc.hinge(cb, ca, C_);
  sc.hinge(ca, armA, A_);
  sc.hinge(ap, armA, A_);
  sc.hinge(cb, armB, B_);
  sc.hinge(bp, armB, B_);
  sc.hinge(bp, ap, P_);
  base(sc, {-1.2, 1.0});
  return sc;
}

// -- 8. windshield wiper --------------------------------------------------------

Design windshield_wiper() {
  Design sc("windshield-wiper", "Windshield wiper",
            "car wiper linkage: a motor crank and connecting rod rock the first wiper's "
            "lever (a crank-rocker), a tie rod joins the two equal levers (a parallelogram), "
            "so both 3 m wiper arms swing +-40 deg in step");
  const P W1{-2.0, 3.2};  // wiper pivots
  const P W2{2.0, 3.2};
  const double lev = 0.8;  // lever below the pivot, arm above it
  const double arm = 3.0;
  const double down = -PI / 2;
  const auto [M, a, rod_len] =
      drive_for(W1, lev, down + radians(40), down - radians(40), 1.6);
  const P K = polar(a, radians(90), M);  // crank pin at rest
  const P L1 = meet(K, rod_len, W1, lev, add(W1, {0.0, -lev}));
  const double th = angle_of(sub(L1, W1));  // lever angle at rest
  const P L2 = polar(lev, th, W2);
  const P T1 = polar(arm, th + PI, W1);
  const P T2 = polar(arm, th + PI, W2);
  Geom& crank = crank_bar(sc, "crank", M, K);
  Geom& rod = sc.bar("rod", K, L1, BAR_W, 0.15, BLUE, NEW, A);
  Geom& w1 = sc.bar("wiper1", L1, T1, BAR_W, 0.15, SLATE, NEW, A);
  Geom& w2 = sc.bar("wiper2", L2, T2, BAR_W, 0.15, SLATE, NEW, A);
  Geom& tie = sc.bar("tie-rod", L1, L2, BAR_W, 0.15, GREEN, NEW, B);
  sc.hinge(rod, crank, K);
  sc.hinge(w1, nullptr, W1);
  sc.hinge(rod, w1, L1);
  sc.add_fourbar("drive", M, K, L1, W1, crank);
  sc.hinge(w2, nullptr, W2);
  sc.hinge(tie, w1, L1);
  sc.hinge(tie, w2, L2);
  base(sc, {0.0, 1.0});
  return sc;
}

}  // namespace

std::vector<SceneEntry> zoo_linkages() {
  return {{"crank-rocker", crank_rocker},
          {"double-rocker", double_rocker},
          {"chebyshev-lambda", chebyshev_lambda},
          {"jansen-leg", jansen_leg},
          {"klann-leg", klann_leg},
          {"pantograph", pantograph},
          {"peaucellier-lipkin", peaucellier_lipkin},
          {"windshield-wiper", windshield_wiper}};
}

}  // namespace mechfab::scenes
