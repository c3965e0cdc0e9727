// The mechfab example scenes (ported from the Python generator this library
// replaced): eleven Algodoo scenes reproducing the examples of Hergel &
// Lefebvre, "3D Fabrication of 2D Mechanisms" (2015).  Each scene is checked
// (static checks, kinematic sweep, intents) before its .phn file is written;
// a scene that fails is not written and an old copy is removed.
// Units: metres, radians.
#include <fmt/core.h>
#include <fmt/printf.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "design.hpp"
#include "generators.hpp"
#include "kinematics.hpp"

namespace mechfab::scenes {
namespace {

// Python's "%d" % i for the numbered part names.
std::string num(const char* prefix, int i) { return fmt::format("{}{}", prefix, i); }

// A motor (speed rad/s, ccw, torque N*m).
Motor motor(double speed, bool ccw, double torque) { return Motor{speed, ccw, torque}; }

// Ellipse as a polygon loop of n points, starting on the +x axis.
Loop ellipse_loop(P center, double rx, double ry, int n = 20) {
  Loop out;
  for (int i = 0; i < n; ++i)
    out.push_back(
        {center.x + rx * std::cos(2 * PI * i / n), center.y + ry * std::sin(2 * PI * i / n)});
  return out;
}

// ---------------------------------------------------------------------------
// Scenes
// ---------------------------------------------------------------------------

// Two involute spur gears on background hinges, motor on the small one.
Design scene_gear_pair() {
  Design sc("gear-pair", "Gear pair",
            "two involute spur gears (z=15 and z=25, module 0.12 m) on background "
            "hinges, motor on the small gear");
  const GearSpec s1(0.12, 15, THIN), s2(0.12, 25, THIN);
  const P c1{-1.2, 3.0};
  const P c2 = mesh_centre(s1, c1, s2, 0.0);
  const double ph1 = 0.0;                                // pinion tooth on the centre line
  const double ph2 = mating_phase(s1, ph1, c1, s2, c2);  // -> wheel gap on the centre line
  Geom& pinion = sc.gear("pinion", s1, c1, ph1, ORANGE);
  Geom& wheel = sc.gear("wheel", s2, c2, ph2, BLUE);
  sc.hinge(pinion, nullptr, c1, motor(2.0, true, 150.0));
  sc.hinge(wheel, nullptr, c2);
  sc.mesh(pinion, wheel);
  sc.base_box({1.2, 0.9});
  sc.period = 2 * PI * 5 / 3;  // one full turn of the wheel
  sc.samples = 100;
  return sc;
}

// Paper Fig. 10 'Gear Train': A and B (z=32) overlap so much that each axle
// is inside the other gear; C (top) and D (bottom, z=16) both mesh with A and
// B: the cycle A-C-B-D-A.  The teeth close around the cycle iff
// (zA+zC) * asin(d/R) is a multiple of pi/2, hence d = R sin(k pi / (2 (zA+zC))).
Design scene_gear_train() {
  Design sc("gear-train", "Gear train",
            "cyclic gear train A-C-B-D-A; A and B overlap (each axle inside the other "
            "gear) on different collision layers, so they must be layered");
  const double m = 0.12;
  const int zab = 32, zcd = 16;  // ratio 2: the whole train repeats after two turns of C
  const GearSpec sa(m, zab, THIN), sc_(m, zcd, THIN);
  const double R = sa.r + sc_.r;
  const int k = 7;
  const double d = R * std::sin(k * PI / (2 * (zab + zcd)));
  const double h = std::sqrt(R * R - d * d);
  const double y0 = 4.9;
  const P cA{-d, y0}, cB{d, y0}, cC{0.0, y0 + h}, cD{0.0, y0 - h};
  const double phA = 0.0;
  const double phC = mating_phase(sa, phA, cA, sc_, cC);
  const double phB = mating_phase(sc_, phC, cC, sa, cB);
  const double phD = mating_phase(sa, phB, cB, sc_, cD);
  const double err = mesh_phase_error(sc_, phD, cD, sa, phA, cA);
  sc.notes.push_back(
      fmt::sprintf("gear cycle closes with phase error %.1e pitch (d=%.4f, axle "
                   "distance %.4f < root radius %.4f)",
                   err, d, 2 * d, sa.rf));
  Geom& A = sc.gear("A", sa, cA, phA, BLUE, NEW, 1);
  Geom& B = sc.gear("B", sa, cB, phB, GREEN, NEW, 2);
  Geom& C = sc.gear("C", sc_, cC, phC, ORANGE, NEW, 3);
  Geom& D = sc.gear("D", sc_, cD, phD, RED, NEW, 3);
  sc.hinge(C, nullptr, cC, motor(1.0, true, 200.0));
  const std::pair<Geom*, P> axles[3] = {{&A, cA}, {&B, cB}, {&D, cD}};
  for (const auto& [g, c] : axles) sc.hinge(*g, nullptr, c);
  sc.mesh(C, A);
  sc.mesh(C, B);
  sc.mesh(A, D);
  sc.mesh(B, D);
  const Geom* pa = &A;
  const Geom* pb = &B;
  const double rf = sa.rf;
  sc.intent("each central axle lies inside the other central gear during the whole turn",
            [=](const Checker& c) {
              bool ok = true;
              for (std::size_t i = 0; i < c.frames.size() && ok; ++i)
                ok = point_in_shape(cB, c.shape_at(i, *pa)) &&
                     point_in_shape(cA, c.shape_at(i, *pb));
              return std::pair{ok, fmt::sprintf("axle distance %.3f, root radius %.3f", 2 * d, rf)};
            });
  sc.intent("A and B overlap without sharing a collision layer", [=](const Checker& c) {
    const int ca = pa->collide.value_or(0), cb = pb->collide.value_or(0);
    return std::pair{shapes_overlap(c.rest.at(pa->gid), c.rest.at(pb->gid)) && !(ca & cb),
                     fmt::sprintf("collideSets %d / %d", ca, cb)};
  });
  sc.base_box({1.9, 0.8});
  sc.period = 4 * PI;  // two turns of C = one turn of A and B
  sc.samples = 96;
  return sc;
}

// Paper Figs. 1-2: a motor wheel is the common crank of two crank-rocker
// four-bars placed point-symmetrically about the wheel axle; in the folded
// position the arm passes across the wheel axle.
Design scene_wheel() {
  Design sc("wheel", "Wheel",
            "motor wheel driving two arms (crank-rocker four-bars) whose motion carries "
            "them across the wheel axle");
  const P W{0.0, 4.8};
  const double rc = 1.0, L = 3.2, r = 2.0, g = 3.2;
  Geom& wheel = sc.circle("wheel", W, 1.35, ORANGE);
  sc.hinge(wheel, nullptr, W, motor(0.8, true, 500.0));
  const double th0 = radians(60);
  const P P1 = polar(rc, th0, W);
  const P G1{W.x + g, W.y};
  const P Q1 = circle_intersection(P1, L, G1, r, true);
  // second four-bar = first one rotated by 180 degrees about the axle
  const P P2 = sub(mul(W, 2), P1), G2 = sub(mul(W, 2), G1), Q2 = sub(mul(W, 2), Q1);
  struct Side {
    const char* tag;
    P P_, Q, G;
    Color ca, cr;
  };
  for (const Side& s : {Side{"1", P1, Q1, G1, BLUE, GREEN}, Side{"2", P2, Q2, G2, RED, PURPLE}}) {
    Geom& arm = sc.bar(std::string("arm") + s.tag, s.P_, s.Q, 0.25, 0.15, s.ca);
    Geom& rocker = sc.bar(std::string("rocker") + s.tag, s.G, s.Q, 0.25, 0.15, s.cr);
    sc.hinge(arm, wheel, s.P_);
    sc.hinge(arm, rocker, s.Q);
    sc.hinge(rocker, nullptr, s.G);
    sc.add_fourbar(std::string("wheel-") + s.tag, W, s.P_, s.Q, s.G, wheel);
    const Geom* a = &arm;
    sc.intent(fmt::format("arm{} passes across the wheel axle", s.tag), [=](const Checker& c) {
      return std::pair{c.ever_inside(*a, nullptr, W),
                       std::string("folded position of its four-bar")};
    });
  }
  sc.base_box({0.0, 0.9}, 1.6, 0.4);
  return sc;
}

// Paper Fig. 3: one motor crank, three legs on pins 120 deg apart, each the
// coupler of a crank-rocker whose rocker hangs from a background pivot.
Design scene_three_leg() {
  Design sc("three-leg", "Three leg",
            "one motor crank, three legs on pins 120 deg apart, each guided by its own "
            "rocker (three crank-rocker four-bars); the legs overlap around the crank");
  const P O{0.0, 4.6};
  const double rc = 0.6, L = 2.6, r = 1.4, g = 2.4, foot = 1.5;
  Geom& crank = sc.circle("crank", O, 0.85, ORANGE);
  sc.hinge(crank, nullptr, O, motor(0.8, true, 500.0));
  const std::pair<Color, Color> cols[3] = {{BLUE, SKY}, {GREEN, LIME}, {RED, PINK}};
  const std::pair<int, bool> sides[3] = {{150, true}, {90, true}, {30, false}};
  std::vector<const Geom*> legs;
  for (int k = 0; k < 3; ++k) {
    const auto [psi, left] = sides[k];
    const P P_ = polar(rc, radians(90 + 120 * k), O);
    const P G = polar(g, radians(psi), O);
    const P Q = circle_intersection(P_, L, G, r, left);
    const P F = add(P_, mul(sub(P_, Q), foot / dist(P_, Q)));
    Geom& leg = sc.bar(num("leg", k + 1), Q, F, 0.25, 0.15, cols[k].first);
    Geom& rocker = sc.bar(num("rocker", k + 1), G, Q, 0.25, 0.15, cols[k].second);
    sc.hinge(leg, crank, P_);
    sc.hinge(leg, rocker, Q);
    sc.hinge(rocker, nullptr, G);
    sc.add_fourbar(num("leg", k + 1), O, P_, Q, G, crank);
    const Geom* lg = &leg;
    sc.intent(fmt::format("leg{} passes across the crank axle", k + 1), [=](const Checker& c) {
      return std::pair{c.ever_inside(*lg, nullptr, O), std::string("folded position")};
    });
    legs.push_back(&leg);
  }
  sc.intent("the three legs overlap each other during the motion", [=](const Checker& c) {
    bool ok = true;
    for (int i = 0; i < 3 && ok; ++i)
      for (int j = i + 1; j < 3 && ok; ++j) ok = overlaps_sometime(c, *legs[i], *legs[j]);
    return std::pair{ok, std::string("all 3 pairs")};
  });
  sc.base_box({2.6, 0.8});
  return sc;
}

// Paper Fig. 7 / 'EG flag': a free slider guided by two C-shaped channels
// glued to the background, driven as a scotch yoke by a gear pin in its slot.
Design scene_rack_slider() {
  Design sc("rack-slider", "Sliding part",
            "free slider (no joint) in C-shaped guides glued to the background, driven "
            "by a gear pin in its slot (scotch yoke)");
  const double m = 0.12;
  const GearSpec s1(m, 15, THIN), s2(m, 25, THIN);
  const P c1{0.0, 2.0};
  const P c2 = mesh_centre(s1, c1, s2, PI / 2);  // (0, 4.4)
  const double ph1 = PI / 2;
  const double ph2 = mating_phase(s1, ph1, c1, s2, c2);
  Geom& pinion = sc.gear("pinion", s1, c1, ph1, ORANGE, NEW, 1);
  Geom& crank = sc.gear("crankgear", s2, c2, ph2, BLUE, NEW, 1);
  sc.hinge(pinion, nullptr, c1, motor(2.0, true, 300.0));
  sc.hinge(crank, nullptr, c2);
  sc.mesh(pinion, crank);
  const double e = 0.75, rp = 0.12;
  const P pc{c2.x, c2.y + e};
  Geom& pin = sc.circle("pin", pc, rp, YELLOW, crank, 2);
  sc.fix(pin, crank, pc);
  // slider: yoke plate with a vertical slot + horizontal runner on top
  const double cx = c2.x, cy = c2.y;
  const double yb = cy - 1.2, rb = cy + 1.2, rt = cy + 1.5;
  const double half_run = 3.2, half_yoke = 0.4, half_slot = 0.16;
  const Loop outer = {{cx - half_yoke, yb}, {cx + half_yoke, yb}, {cx + half_yoke, rb},
                      {cx + half_run, rb},  {cx + half_run, rt},  {cx - half_run, rt},
                      {cx - half_run, rb},  {cx - half_yoke, rb}};
  const Loop slot = {{cx - half_slot, cy - 1.0},
                     {cx - half_slot, cy + 1.0},
                     {cx + half_slot, cy + 1.0},
                     {cx + half_slot, cy - 1.0}};
  Geom& slider = sc.polygon("slider", {outer, slot}, PINK, NEW, 2);
  sc.slider(slider, {1.0, 0.0});
  sc.pin_slot(pin, slider, c2, {0.0, 1.0});
  // C-shaped guides: rails 0.03 m above/below the runner, open to the gear
  const double gap = 0.03, t_rail = 0.25, x_in = 2.0, x_back = 4.3, t_back = 0.2;
  const double lo0 = rb - gap - t_rail, lo1 = rb - gap;
  const double hi0 = rt + gap, hi1 = rt + gap + t_rail;
  const Loop right = {{x_in, lo0}, {x_back, lo0},          {x_back, hi1},          {x_in, hi1},
                      {x_in, hi0}, {x_back - t_back, hi0}, {x_back - t_back, lo1}, {x_in, lo1}};
  Loop left;
  for (auto it = right.rbegin(); it != right.rend(); ++it) left.push_back(mirror_x(*it));
  const std::pair<std::string, const Loop*> guide_loops[2] = {{"guideR", &right},
                                                              {"guideL", &left}};
  for (const auto& [name, loop] : guide_loops) {
    Loop moved;
    for (const P p : *loop) moved.push_back({cx + p.x, p.y});
    Geom& gd = sc.polygon(name, {moved}, DARKBROWN, 0, 2);
    gd.glued = true;
    gd.role = "guide";
  }
  std::vector<const Geom*> guides;
  for (const Geom& g : sc.geoms)
    if (g.role == "guide") guides.push_back(&g);
  const Geom* sl = &slider;
  sc.intent("the slider stays captured in the guides for the whole turn", [=](const Checker& c) {
    double worst = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < c.frames.size(); ++k) {
      const BBox& bb = c.frames[k][static_cast<std::size_t>(sl->gid)].bb;
      const Geom* gl = guides.front();  // first guide of smallest / largest pos.x
      const Geom* gr = guides.front();
      for (const Geom* g : guides) {
        if (g->pos.x < gl->pos.x) gl = g;
        if (g->pos.x > gr->pos.x) gr = g;
      }
      const BBox& bl = c.frames[k][static_cast<std::size_t>(gl->gid)].bb;
      const BBox& br = c.frames[k][static_cast<std::size_t>(gr->gid)].bb;
      if (bb.x0 < bl.x0 || bb.x1 > br.x1)
        return std::pair{false, std::string("hits the back of a guide")};
      worst = std::min({worst, bl.x1 - bb.x0, bb.x1 - br.x0});
    }
    return std::pair{worst > 0.3, fmt::sprintf("runner inserted >= %.2f m in both guides", worst)};
  });
  sc.intent("the slider is free (no joint) and slides back and forth", [=](const Checker& c) {
    bool jointed = false;
    for (const Joint& j : c.sc->joints)
      if (j.g0 == sl || j.g1 == sl) jointed = true;
    const double stroke = travel(c, *sl, sl->pos).first;
    return std::pair{!jointed && std::fabs(stroke - 2 * e) < 1e-6,
                     fmt::sprintf("stroke %.3f m", stroke)};
  });
  sc.base_box({2.6, 0.8}, 1.2, 0.4);
  sc.period = 2 * PI * s2.z / s1.z;  // one turn of the crank gear
  sc.samples = 120;
  return sc;
}

// Paper Fig. 10 'Scissor': lazy tongs (3 X-cells) with no joint to the
// background, extended and contracted by two mirrored crank-rocker drivers
// (gears, rods) and held by a bracket; the drivers go into the sidecar.
Design scene_scissor() {
  Design sc("scissor", "Scissor",
            "lazy tongs (3 X-cells, no joint to the background) extended and contracted "
            "by excluded driver parts: two counter-rotating crank gears, two rods, a bracket");
  const P C1{2.6, 4.0};
  const double ell = 2.0, rc = 0.3, Lrod = 2.014, xg = 2.061;
  const GearSpec spec(0.12, 15, THIN);
  const P gU{C1.x - xg, C1.y - spec.r};  // drives the upper-left pin
  const P gD{C1.x - xg, C1.y + spec.r};
  const double phU = PI / 2;
  const double phD = mating_phase(spec, phU, gU, spec, gD);
  const double th0 = radians(-60);  // crank pin angle of gear U
  const P PU = polar(rc, th0, gU);
  const P PD{PU.x, 2 * C1.y - PU.y};  // mirror image
  const P Ltop = circle_intersection(PU, Lrod, C1, ell / 2, true);
  const P Lbot{Ltop.x, 2 * C1.y - Ltop.y};
  const double phi = PI - angle_of(sub(Ltop, C1));  // half opening angle of the cells
  const double w = ell * std::cos(phi), h = ell * std::sin(phi);
  sc.notes.push_back(fmt::sprintf("scissor half-angle at rest %.1f deg", degrees(phi)));
  const Color cols_a[3] = {BLUE, SKY, TEAL};
  const Color cols_b[3] = {ORANGE, YELLOW, CORAL};
  std::vector<Geom*> a, b;
  for (int i = 0; i < 3; ++i) {
    const P Ci{C1.x + i * w, C1.y};
    a.push_back(&sc.bar(num("a", i + 1), {Ci.x - w / 2, Ci.y - h / 2}, {Ci.x + w / 2, Ci.y + h / 2},
                        0.24, 0.15, cols_a[i]));
    b.push_back(&sc.bar(num("b", i + 1), {Ci.x - w / 2, Ci.y + h / 2}, {Ci.x + w / 2, Ci.y - h / 2},
                        0.24, 0.15, cols_b[i]));
    sc.hinge(*b[i], *a[i], Ci);
  }
  for (int i = 0; i < 2; ++i) {
    const P Ci{C1.x + i * w, C1.y};
    sc.hinge(*b[i + 1], *a[i], {Ci.x + w / 2, Ci.y + h / 2});
    sc.hinge(*a[i + 1], *b[i], {Ci.x + w / 2, Ci.y - h / 2});
  }
  // drivers
  Geom& gearU = sc.gear("driveU", spec, gU, phU, DRIVER, NEW, 1);
  Geom& gearD = sc.gear("driveD", spec, gD, phD, Color{0.46, 0.46, 0.50}, NEW, 1);
  sc.hinge(gearU, nullptr, gU, motor(0.6, true, 500.0));
  sc.hinge(gearD, nullptr, gD);
  sc.mesh(gearU, gearD);
  Geom& rodU = sc.bar("rodU", PU, Ltop, 0.24, 0.15, Color{0.30, 0.30, 0.34});
  Geom& rodD = sc.bar("rodD", PD, Lbot, 0.24, 0.15, Color{0.30, 0.30, 0.34});
  sc.hinge(rodU, gearU, PU);
  sc.hinge(rodD, gearD, PD);
  sc.hinge(rodU, *b[0], Ltop);
  sc.hinge(rodD, *a[0], Lbot);
  const P br0{C1.x - 1.25, C1.y}, br1{C1.x - 0.45, C1.y};
  Geom& bracket = sc.bar("bracket", br0, C1, 0.24, 0.15, Color{0.25, 0.25, 0.28});
  sc.hinge(bracket, nullptr, br0);
  sc.hinge(bracket, nullptr, br1);
  sc.hinge(*a[0], bracket, C1);
  sc.add_fourbar("upper", gU, PU, Ltop, C1, gearU);
  sc.add_fourbar("lower", gD, PD, Lbot, C1, gearD);
  sc.exclude = {&gearU, &gearD, &rodU, &rodD, &bracket};
  std::vector<const Geom*> bars(a.begin(), a.end());
  bars.insert(bars.end(), b.begin(), b.end());

  // horizontal span of the tongs at sample k
  auto span = [bars](const Checker& c, std::size_t k) {
    double hi = 0.0, lo = 0.0;
    for (std::size_t i = 0; i < bars.size(); ++i) {
      const BBox& bb = c.frames[k][static_cast<std::size_t>(bars[i]->gid)].bb;
      if (i == 0 || bb.x1 > hi) hi = bb.x1;
      if (i == 0 || bb.x0 < lo) lo = bb.x0;
    }
    return hi - lo;
  };
  sc.intent("no scissor bar is hinged to the background", [bars](const Checker& c) {
    bool any = false;
    for (const Joint& j : c.sc->joints)
      if (j.g1 == nullptr && std::find(bars.begin(), bars.end(), j.g0) != bars.end()) any = true;
    return std::pair{!any, std::string("drivers only")};
  });
  sc.intent("the tongs extend and contract", [span](const Checker& c) {
    double mx = 0.0, mn = 0.0;
    for (std::size_t k = 0; k < c.frames.size(); ++k) {
      const double s = span(c, k);
      if (k == 0 || s > mx) mx = s;
      if (k == 0 || s < mn) mn = s;
    }
    return std::pair{mx > 1.3 * mn, fmt::sprintf("span %.2f .. %.2f m", mn, mx)};
  });
  sc.notes.push_back(
      "no base box: after excluding the drivers nothing is attached to "
      "the background (the paper's Scissor needs no chassis)");
  sc.samples = 72;
  return sc;
}

// Paper Fig. 4 left: A sweeps a full disc and covers the still bar B.
Design scene_erase() {
  Design sc("erase", "Erase",
            "bar A turning on a motor sweeps over the still bar B (own balanced hinge) "
            "and covers it entirely: A erases B");
  const P O{0.0, 3.6};
  Geom& A = sc.box("A", O, 3.2, 0.3, 0.0, ORANGE);
  sc.hinge(A, nullptr, O, motor(1.0, true, 100.0));
  const P cB = polar(0.75, radians(35), O);
  Geom& B = sc.box("B", cB, 1.1, 0.25, radians(125), BLUE);
  sc.hinge(B, nullptr, cB);
  sc.still(B);
  const Geom* pa = &A;
  const Geom* pb = &B;
  sc.intent("A's sweep covers B entirely (A erases B)", [=](const Checker& c) {
    return std::pair{c.covers(*pa, *pb) == 1.0,
                     fmt::sprintf("%.0f%% of B's sample points", 100 * c.covers(*pa, *pb))};
  });
  sc.intent("B does not cover A's axle", [=](const Checker& c) {
    return std::pair{!c.ever_inside(*pb, nullptr, O), std::string()};
  });
  sc.base_box({0.0, 1.0});
  return sc;
}

// Paper Fig. 4 right: A sweeps across the hinge between B and C.
Design scene_detach() {
  Design sc("detach", "Detach",
            "bar A turning on a motor sweeps across the hinge between the hanging bars "
            "B and C: A detaches B and C");
  const P O{0.0, 3.6};
  Geom& A = sc.box("A", O, 3.2, 0.3, 0.0, ORANGE);
  sc.hinge(A, nullptr, O, motor(1.0, true, 100.0));
  const P PB{0.55, 6.0}, H{0.55, 4.25}, Cend{0.55, 1.75};
  Geom& B = sc.bar("B", PB, H, 0.25, 0.15, BLUE);
  Geom& C = sc.bar("C", H, Cend, 0.25, 0.15, GREEN);
  sc.hinge(B, nullptr, PB);
  sc.hinge(C, B, H);
  sc.still(B);
  sc.still(C);
  const Geom* pa = &A;
  const Geom* pb = &B;
  const Geom* pc = &C;
  sc.intent("A sweeps across the B-C hinge (A detaches B and C)", [=](const Checker& c) {
    return std::pair{c.ever_inside(*pa, nullptr, H),
                     fmt::sprintf("hinge at (%.2f, %.2f)", H.x, H.y)};
  });
  sc.intent("A erases neither B nor C", [=](const Checker& c) {
    return std::pair{
        c.covers(*pa, *pb) < 1.0 && c.covers(*pa, *pc) < 1.0,
        fmt::sprintf("covers %.0f%% / %.0f%%", 100 * c.covers(*pa, *pb), 100 * c.covers(*pa, *pc))};
  });
  sc.base_box({-1.2, 0.9}, 1.2, 0.4);
  return sc;
}

// Paper Fig. 6: bars A and B welded into one carrier turning on a background
// motor; gear C turns on A (motor) and drives gear D on B.  The weld lies at
// the mesh point, so no assignment of depth intervals exists: expected to be
// infeasible for mechfab.
Design scene_four_bars() {
  Design sc("four-bars", "Four bars (unsolvable)",
            "carrier bars A+B welded at the mesh point of gears C (on A) and D (on B); "
            "the gears sweep across the weld and must mesh in one plane: expected to be "
            "infeasible (paper Fig. 6)");
  const double m = 0.12;
  const GearSpec s(m, 16, THIN);
  const P O{0.0, 6.3};
  const P EA = add(O, {2.0, 0.0});
  const P EB = mesh_centre(s, EA, s, 0.0);
  const P X = lerp(EA, EB, 0.5);  // the mesh point: inside both gears' discs
  const double phC = 0.0;
  const double phD = mating_phase(s, phC, EA, s, EB);
  Geom& A = sc.bar("A", O, add(X, {0.2, 0.0}), 0.3, 0.15, ORANGE);
  Geom& B = sc.bar("B", add(EA, {-0.2, 0.0}), EB, 0.3, 0.15, YELLOW, A);
  sc.fix(B, A, X);
  Geom& C = sc.gear("C", s, EA, phC, BLUE, NEW, 1);
  Geom& D = sc.gear("D", s, EB, phD, GREEN, NEW, 1);
  sc.hinge(A, nullptr, O, motor(0.5, true, 400.0));
  sc.hinge(C, A, EA, motor(1.0, true, 150.0));
  sc.hinge(D, B, EB);
  sc.mesh(C, D, &A);
  const Geom* pa = &A;
  const Geom* pb = &B;
  for (const Geom* g : {&C, &D}) {
    sc.intent(g->name + " sweeps across the fixed joint between A and B", [=](const Checker& c) {
      return std::pair{c.ever_inside(*g, pa, X), std::string("weld at the mesh point")};
    });
    sc.intent(g->name + " stays clear of A's background axle", [=](const Checker& c) {
      return std::pair{!c.ever_inside(*g, nullptr, O), std::string()};
    });
  }
  sc.intent("B passes over C's hinge on A", [=](const Checker& c) {
    return std::pair{c.ever_inside(*pb, pa, EA), std::string()};
  });
  sc.base_box({4.6, 0.9}, 1.2, 0.4);
  sc.samples = 144;
  return sc;
}

// Paper Fig. 11 (front view, mirror symmetric about x = 0): motor gear M
// drives L, which meshes with its mirror R; rods from their crank pins rock
// the inner wings W1, the outer wings W2 are held by links K.  Body, head and
// tail plates sit balanced on background hinges (still).
Design scene_eagle() {
  Design sc("eagle", "Eagle",
            "flapping-wing automaton: motor gear -> two counter-rotating crank gears -> "
            "rods -> two-piece wings; body, head and tail plates (paper Fig. 11)");
  const double m = 0.12;
  const GearSpec sM(m, 16, THIN), sLR(m, 16, THIN);  // 1:1, one turn is one period
  const double yg = 3.6;
  const P cL{-sLR.r, yg}, cR{sLR.r, yg};
  const P cM = mesh_centre(sLR, cL, sM, radians(225));
  const double phL = 0.0;
  const double phR = mating_phase(sLR, phL, cL, sLR, cR);
  const double phM = mating_phase(sLR, phL, cL, sM, cM);
  Geom& M = sc.gear("M", sM, cM, phM, ORANGE);
  Geom& L = sc.gear("L", sLR, cL, phL, BLUE);
  Geom& R = sc.gear("R", sLR, cR, phR, SKY);
  sc.hinge(M, nullptr, cM, motor(2.0, true, 600.0));
  sc.hinge(L, nullptr, cL);
  sc.hinge(R, nullptr, cR);
  sc.mesh(M, L);
  sc.mesh(L, R);
  // left wing at rest: inner wing W1 horizontal
  const double rc = 0.5, rod_len = 2.75, arm = 1.3;
  const P S{-0.65, 6.2};             // shoulder (background pivot of W1)
  const P A1 = add(S, {-arm, 0.0});  // rod joint on W1
  const P E = add(S, {-2.3, 0.0});   // elbow: W1 - W2 hinge
  const P T = add(S, {0.0, 0.75});   // background pivot of the link K
  const P B = add(E, {0.1, 0.75});   // K - W2 hinge
  const P Pn = circle_intersection(cL, rc, A1, rod_len, false);
  const Loop wing_pts = {{0.18, -0.18}, {0.28, 0.9},  {-1.2, 1.05},
                         {-2.5, 0.75},  {-2.3, 0.35}, {-1.0, -0.3}};
  std::map<std::string, std::array<Geom*, 4>> parts;
  const std::tuple<std::string, Geom*, P> wing_sides[2] = {{"L", &L, cL}, {"R", &R, cR}};
  for (const auto& [side, gear, cg] : wing_sides) {
    const bool is_r = side == "R";
    auto mir = [is_r](P p) { return is_r ? mirror_x(p) : p; };
    const P s_ = mir(S), a1 = mir(A1), e = mir(E), t = mir(T), b = mir(B), pin = mir(Pn);
    Loop loop;
    for (const P p : wing_pts) loop.push_back(mir(add(E, p)));
    if (is_r) std::reverse(loop.begin(), loop.end());
    Geom& rod = sc.bar("rod" + side, pin, a1, 0.25, 0.15, YELLOW);
    Geom& w1 = sc.bar("W1" + side, s_, e, 0.3, 0.15, Color{0.55, 0.38, 0.24});
    Geom& w2 = sc.polygon("W2" + side, {loop}, Color{0.72, 0.55, 0.36});
    Geom& k = sc.bar("K" + side, t, b, 0.22, 0.15, Color{0.85, 0.75, 0.55});
    sc.hinge(rod, *gear, pin);
    sc.hinge(rod, w1, a1);
    sc.hinge(w1, nullptr, s_);
    sc.hinge(w2, w1, e);
    sc.hinge(k, nullptr, t);
    sc.hinge(w2, k, b);
    sc.add_fourbar("wing" + side, cg, pin, a1, s_, *gear);
    parts[side] = {&rod, &w1, &w2, &k};
  }
  // still plates: body, head (+ beak, eyes), tail (+ talons)
  Geom& body = sc.polygon(
      "body",
      {{{-0.38, 4.95}, {0.38, 4.95}, {0.38, 6.75}, {0.2, 7.05}, {-0.2, 7.05}, {-0.38, 6.75}}},
      CREAM);
  Geom& head = sc.polygon("head", {ellipse_loop({0.0, 7.6}, 0.42, 0.4)}, Color{0.97, 0.97, 0.95});
  Geom& beak = sc.polygon("beak", {{{-0.16, 7.42}, {0.16, 7.42}, {0.0, 6.98}}}, YELLOW, head);
  std::vector<Geom*> eyes;
  const std::pair<std::string, double> eye_x[2] = {{"L", -0.16}, {"R", 0.16}};
  for (const auto& [s_, x] : eye_x)
    eyes.push_back(&sc.circle("eye" + s_, {x, 7.7}, 0.1, Color{0.15, 0.12, 0.1}, head));
  Geom& tail = sc.polygon("tail", {{{-0.25, 2.3}, {0.25, 2.3}, {0.6, 1.25}, {-0.6, 1.25}}},
                          Color{0.60, 0.45, 0.30});
  std::vector<Geom*> talons;
  const std::pair<std::string, double> talon_x[2] = {{"L", -0.4}, {"R", 0.4}};
  for (const auto& [s_, x] : talon_x)
    talons.push_back(
        &sc.polygon("talon" + s_, {{{x - 0.15, 1.45}, {x + 0.15, 1.45}, {x, 1.0}}}, YELLOW, tail));
  sc.fix(beak, head, {0.0, 7.3});
  for (Geom* e_ : eyes) sc.fix(*e_, head, e_->pos);
  for (Geom* t_ : talons) sc.fix(*t_, tail, {t_->pos.x, 1.35});
  for (Geom* g : {&body, &head, &tail}) {  // hinge at the centre of mass: balanced
    sc.hinge(*g, nullptr, sc.body_com(g->body));
    sc.still(*g);
  }
  const Geom* w1l = parts["L"][1];
  const Geom* w1r = parts["R"][1];
  const Geom* w2l = parts["L"][2];
  const Loop outline = w2l->world_shape()[0];
  P tip = outline.front();  // first vertex of smallest x
  for (const P p : outline)
    if (p.x < tip.x) tip = p;
  sc.intent("left and right wings move as mirror images", [=](const Checker& c) {
    double worst = 0.0;
    for (std::size_t k = 0; k < c.frames.size(); ++k) {
      const double v = std::fabs(body_angle(c, k, *w1l) + body_angle(c, k, *w1r));
      if (k == 0 || v > worst) worst = v;
    }
    return std::pair{worst < 1e-7, std::string()};
  });
  sc.intent("the wings flap (wing tip rises and falls > 1 m)", [=](const Checker& c) {
    double hi = 0.0, lo = 0.0;
    for (std::size_t k = 0; k < c.frames.size(); ++k) {
      const double v = body_angle(c, k, *w1l);
      if (k == 0 || v > hi) hi = v;
      if (k == 0 || v < lo) lo = v;
    }
    return std::pair{travel(c, *w2l, tip).second > 1.0,
                     fmt::sprintf("tip travel %.2f m, inner wing swing %.0f deg",
                                  travel(c, *w2l, tip).second, degrees(hi - lo))};
  });
  sc.base_box({2.2, 0.8}, 1.2, 0.4);
  sc.period = 2 * PI * sLR.z / sM.z;  // one turn of the crank gears
  sc.samples = 96;
  return sc;
}

// Paper Fig. 12 (side view, facing +x): one motor gear M drives the back and
// front crank gears K and F; each carries two pins 180 deg apart for the
// near and far limbs (arms = crank-rocker four-bars, hind legs = Watt
// six-bars).  Body and head plates are balanced on background hinges.
Design scene_frogger() {
  Design sc("frogger", "Frogger",
            "frog walker: one motor gear, two crank gears steering two arms (four-bars) "
            "and two hind legs (six-bars), near and far limbs 180 deg apart (paper Fig. 12)");
  const double m = 0.12;
  const GearSpec spec(m, 15, THIN);
  const P cM{0.0, 3.4};
  const P cK = mesh_centre(spec, cM, spec, PI);   // back crank gear
  const P cF = mesh_centre(spec, cM, spec, 0.0);  // front crank gear
  const double phM = 0.0;
  const double phK = mating_phase(spec, phM, cM, spec, cK);
  const double phF = mating_phase(spec, phM, cM, spec, cF);
  Geom& M = sc.gear("M", spec, cM, phM, ORANGE);
  Geom& K = sc.gear("K", spec, cK, phK, Color{0.85, 0.45, 0.25});
  Geom& F = sc.gear("F", spec, cF, phF, Color{0.95, 0.68, 0.30});
  sc.hinge(M, nullptr, cM, motor(1.6, true, 800.0));
  sc.hinge(K, nullptr, cK);
  sc.hinge(F, nullptr, cF);
  sc.mesh(M, K);
  sc.mesh(M, F);
  const double rc = 0.45;
  // arm geometry
  const P Ga = add(cF, {0.9, 1.4});
  const double ra = 1.1, La = 1.8, hand = 1.2;
  // hind leg geometry
  const P G1 = add(cK, {-1.3, 1.3});
  const double r1 = 1.2, Lt = 1.9, ext = 0.9;
  const P G2 = add(cK, {-2.7, -1.1});
  const double Ls = 2.5, ab = 1.0, L2 = 1.4;
  const std::map<std::string, std::array<Color, 4>> leg_cols = {
      {"near",
       {Color{0.20, 0.55, 0.25}, Color{0.30, 0.66, 0.33}, Color{0.42, 0.75, 0.38},
        Color{0.55, 0.82, 0.45}}},
      {"far",
       {Color{0.20, 0.42, 0.48}, Color{0.28, 0.55, 0.58}, Color{0.40, 0.64, 0.66},
        Color{0.52, 0.74, 0.74}}}};
  std::vector<std::pair<std::string, std::array<const Geom*, 4>>>
      limbs;  // (fore, palm, thigh, foot)
  const std::pair<std::string, double> limb_sides[2] = {{"near", radians(100)},
                                                        {"far", radians(280)}};
  for (const auto& [side, th] : limb_sides) {
    const auto& [c1, c2, c3, c4] = leg_cols.at(side);
    // --- arm: pin on F, elbow Q on the rocker, hand below the pin
    P P_ = polar(rc, th, cF);
    const P Q = circle_intersection(P_, La, Ga, ra, true);
    const P H = add(P_, mul(sub(P_, Q), hand / La));
    Geom& fore = sc.bar("forearm-" + side, Q, H, 0.25, 0.15, c1);
    Geom& arock = sc.bar("armrocker-" + side, Ga, Q, 0.22, 0.15, c2);
    Geom& palm = sc.polygon(
        "hand-" + side,
        {{add(H, {-0.25, -0.2}), add(H, {0.35, -0.2}), add(H, {0.15, 0.12}), add(H, {-0.1, 0.12})}},
        c3, fore);
    sc.fix(palm, fore, add(H, {0.0, -0.03}));
    sc.hinge(fore, F, P_);
    sc.hinge(fore, arock, Q);
    sc.hinge(arock, nullptr, Ga);
    sc.add_fourbar("arm-" + side, cF, P_, Q, Ga, F);
    // --- hind leg: pin on K, knee on the rocker, ankle beyond the knee
    P_ = polar(rc, th, cK);
    const P Qk = circle_intersection(P_, Lt, G1, r1, true);
    const P A = add(Qk, mul(sub(Qk, P_), ext / Lt));
    Geom& thigh = sc.bar("thigh-" + side, P_, A, 0.25, 0.15, c1);
    Geom& lrock = sc.bar("legrocker-" + side, G1, Qk, 0.22, 0.15, c2);
    sc.hinge(thigh, K, P_);
    sc.hinge(thigh, lrock, Qk);
    sc.hinge(lrock, nullptr, G1);
    sc.add_fourbar("leg-" + side, cK, P_, Qk, G1, K);
    // shin hangs from the ankle forward under the hip, steered by a link from
    // G2 below the ankle path (a dyad)
    const P Bp = circle_intersection(A, ab, G2, L2, true);
    const P Ft = add(A, mul(sub(Bp, A), Ls / ab));
    Geom& shin = sc.bar("shin-" + side, A, Ft, 0.22, 0.15, c3);
    Geom& link = sc.bar("link-" + side, G2, Bp, 0.22, 0.15, c4);
    Geom& foot = sc.polygon("foot-" + side,
                            {{add(Ft, {-0.15, -0.22}), add(Ft, {0.7, -0.22}), add(Ft, {0.45, 0.1}),
                              add(Ft, {-0.1, 0.15})}},
                            c4, shin);
    sc.fix(foot, shin, add(Ft, {0.0, -0.04}));
    sc.hinge(shin, thigh, A);
    sc.hinge(link, shin, Bp);
    sc.hinge(link, nullptr, G2);
    limbs.emplace_back(side, std::array<const Geom*, 4>{&fore, &palm, &thigh, &foot});
  }
  // body, head (+ eyes, pupils), belly spots: still plates on balanced hinges
  Geom& body = sc.polygon("body",
                          {{{-3.6, 5.7},
                            {-2.8, 5.05},
                            {1.1, 5.05},
                            {1.4, 6.0},
                            {2.4, 6.3},
                            {2.0, 6.9},
                            {-1.0, 7.1},
                            {-3.2, 6.6}}},
                          Color{0.45, 0.72, 0.30});
  std::vector<Geom*> spots;
  const P spot_c[3] = {{-2.2, 6.2}, {-0.9, 6.5}, {0.5, 6.3}};
  for (int i = 0; i < 3; ++i)
    spots.push_back(&sc.circle(num("spot", i), spot_c[i], 0.16, Color{0.30, 0.55, 0.22}, body));
  Geom& head =
      sc.polygon("head", {ellipse_loop({2.9, 6.35}, 0.75, 0.5, 24)}, Color{0.50, 0.78, 0.34});
  std::vector<Geom*> eyes;
  const P eye_c[2] = {{2.65, 6.75}, {3.15, 6.75}};
  for (int i = 0; i < 2; ++i)
    eyes.push_back(&sc.circle(num("eye", i), eye_c[i], 0.2, Color{0.98, 0.95, 0.70}, head));
  std::vector<Geom*> pupils;
  for (int i = 0; i < 2; ++i)
    pupils.push_back(&sc.circle(num("pupil", i),
                                add(eyes[static_cast<std::size_t>(i)]->pos, {0.05, 0.02}), 0.08,
                                Color{0.1, 0.1, 0.1}, head));
  for (Geom* sp : spots) sc.fix(*sp, body, sp->pos);
  for (Geom* e : eyes) sc.fix(*e, head, add(e->pos, {0.0, -0.1}));
  for (std::size_t i = 0; i < pupils.size(); ++i) sc.fix(*pupils[i], *eyes[i], pupils[i]->pos);
  for (Geom* g : {&body, &head}) {
    sc.hinge(*g, nullptr, sc.body_com(g->body));
    sc.still(*g);
  }
  // smallest path (larger of width and height) of the hands and feet
  auto smallest_path = [limbs](const Checker& c) {
    bool first = true;
    double best = 0.0;
    for (const auto& [side, lb] : limbs)
      for (const Geom* g : {lb[1], lb[3]}) {
        const auto [tw, th] = travel(c, *g, g->pos);
        const double v = th > tw ? th : tw;
        if (first || v < best) best = v;
        first = false;
      }
    return best;
  };
  sc.intent("hands and feet move (path > 0.5 m)", [smallest_path](const Checker& c) {
    return std::pair{smallest_path(c) > 0.5,
                     fmt::sprintf("smallest path %.2f m", smallest_path(c))};
  });
  sc.intent(
      "near and far limbs overlap (the cranks must become crankshafts)", [limbs](const Checker& c) {
        const auto& near = limbs[0].second;
        const auto& far = limbs[1].second;
        return std::pair{
            overlaps_sometime(c, *near[0], *far[0]) && overlaps_sometime(c, *near[2], *far[2]),
            std::string("forearms, thighs")};
      });
  sc.base_box({0.0, 0.8}, 1.2, 0.4);
  sc.samples = 96;
  return sc;
}

// ---------------------------------------------------------------------------
// Driver
// ---------------------------------------------------------------------------

// The scenes in README order.
const std::vector<std::pair<std::string, std::function<Design()>>>& scenes_list() {
  static const std::vector<std::pair<std::string, std::function<Design()>>> list = {
      {"gear-pair", scene_gear_pair},
      {"gear-train", scene_gear_train},
      {"wheel", scene_wheel},
      {"three-leg", scene_three_leg},
      {"rack-slider", scene_rack_slider},
      {"scissor", scene_scissor},
      {"erase", scene_erase},
      {"detach", scene_detach},
      {"four-bars", scene_four_bars},
      {"eagle", scene_eagle},
      {"frogger", scene_frogger},
  };
  return list;
}

// Scenes that must have at least this many parts (the paper's complex ones).
const std::map<std::string, int> MIN_GEOMS = {{"eagle", 15}, {"frogger", 25}};

// examples/README.md: one table row per scene written.
void write_readme(const std::vector<std::pair<std::string, std::string>>& built,
                  const std::string& out_dir) {
  std::vector<std::string> lines = {
      "# mechfab examples",
      "",
      "Algodoo 2.1 scenes (`.phn`, Thyme text) reproducing the examples of Hergel & "
      "Lefebvre, *3D Fabrication of 2D Mechanisms* (2015).",
      "They are generated by `build/mechfab-scenes examples` (which also checks them: "
      "ids, outlines, anchors, gear clearances, four-bar conditions and a kinematic "
      "sweep of one period); do not edit them by hand.",
      "",
      "| file | what it shows |",
      "| --- | --- |"};
  for (const auto& [name, comment] : built)
    lines.push_back(fmt::format("| `{}.phn` | {} |", name, comment));
  lines.insert(lines.end(),
               {"",
                "`scissor.mechfab.json` is the settings sidecar of `scissor.phn`: it lists "
                "the geomIDs of the driver parts (crank gears, rods, bracket) to exclude "
                "from fabrication after the simulation.",
                "",
                "Conventions: metres at Algodoo scale (mechfab rescales to 150 mm), gravity "
                "on, mechanisms hang on the background wall (no ground plane), the small brown "
                "box glued to the background (collideSet 0, nothing hinged to it) marks the "
                "base of the chassis; `scissor.phn` has none since nothing of it is attached to "
                "the background once the drivers are excluded. Involute gears: module 0.12 m, "
                "20 deg pressure angle, 0.025 m gap per flank at rest (more than the 2 x 0.01 m "
                "polygon skin of Box2D). Parts that overlap without interacting have disjoint "
                "collideSets; gears, the slider, its pin and guides share a layer.",
                ""});
  std::string text;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i > 0) text += '\n';
    text += lines[i];
  }
  write_text_file((std::filesystem::path(out_dir) / "README.md").string(), text);
}

}  // namespace

int generate_examples(const std::string& out_dir_arg, const std::set<std::string>& only,
                      bool quiet) {
  namespace fs = std::filesystem;
  const std::string out_dir = fs::path(out_dir_arg).lexically_normal().string();
  fs::create_directories(out_dir);
  struct Row {
    std::string name;
    Counts cnt;
    std::vector<GearRow> gears;
    std::optional<std::array<double, 4>> extent;
    bool ok = false;
  };
  std::vector<std::pair<std::string, std::string>> built;  // (name, comment) of the scenes written
  std::vector<std::string> failed;
  std::vector<Row> table;
  for (const auto& [name, make] : scenes_list()) {
    if (!only.empty() && !only.contains(name)) continue;
    fmt::print("== {}\n", name);
    const std::string path = (fs::path(out_dir) / (name + ".phn")).string();
    Row row{name, {}, {}, std::nullopt, false};
    try {
      Design sc = make();
      Checker chk(sc, !quiet);
      chk.run();
      row.cnt = counts(sc);
      if (const auto it = MIN_GEOMS.find(name); it != MIN_GEOMS.end() && row.cnt.geoms < it->second)
        chk.fail(fmt::sprintf("only %d geoms (need %d)", row.cnt.geoms, it->second));
      if (chk.errors.empty()) {
        const std::string text = write_phn(sc);
        write_text_file(path, text);
        chk.check_readback(text);
        if (const auto side = write_sidecar(sc, out_dir)) fmt::print("    wrote {}\n", *side);
      }
      for (const std::string& n : sc.notes) fmt::print("    note: {}\n", n);
      for (const std::string& e : chk.errors) fmt::print("    ERROR: {}\n", e);
      row.ok = chk.errors.empty();
      row.gears = chk.gears;
      if (chk.has_extent) row.extent = chk.extent;
      if (row.ok) built.emplace_back(sc.name, sc.comment);
    } catch (const std::exception& ex) {  // a construction or solver failure
      fmt::print("    ERROR: {}\n", ex.what());
      row.ok = false;
    }
    if (!row.ok) {
      failed.push_back(name);
      std::error_code ec;
      fs::remove(path, ec);  // never leave a file that failed its checks
    }
    table.push_back(std::move(row));
  }
  if (only.empty()) write_readme(built, out_dir);
  fmt::print("\n");
  fmt::print("{}\n", fmt::sprintf("%-12s %5s %6s %6s %4s %6s %4s  %-25s %s", "scene", "geoms",
                                  "bodies", "hinges", "fix", "motors", "ok", "extent (m)",
                                  "gear clearance rest/rolling (m)"));
  for (const Row& r : table) {
    const std::string e = !r.extent ? std::string("-")
                                    : fmt::sprintf("%.1f..%.1f x %.1f..%.1f", (*r.extent)[0],
                                                   (*r.extent)[2], (*r.extent)[1], (*r.extent)[3]);
    std::string gc;
    for (std::size_t i = 0; i < r.gears.size(); ++i) {
      if (i > 0) gc += ' ';
      gc += fmt::sprintf("%.3f/%.3f", r.gears[i].d_rest, r.gears[i].d_min);
    }
    fmt::print("{}\n", fmt::sprintf("%-12s %5d %6d %6d %4d %6d %4s  %-25s %s", r.name, r.cnt.geoms,
                                    r.cnt.bodies, r.cnt.hinges, r.cnt.fixjoints, r.cnt.motors,
                                    r.ok ? "yes" : "NO", e, gc));
  }
  if (!failed.empty()) {
    std::string list;
    for (std::size_t i = 0; i < failed.size(); ++i) {
      if (i > 0) list += ", ";
      list += failed[i];
    }
    fmt::print("FAILED: {}\n", list);
    return 1;
  }
  return 0;
}

}  // namespace mechfab::scenes
