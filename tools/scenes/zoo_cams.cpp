// Zoo mechanisms: cams, together with the Geneva
// drive and the ratchet, the other mechanisms that move by contact.  Each
// builder returns a Design; zoo_cams() lists them in README order.
//
// The arithmetic follows the Python operation by operation (same order, same
// loop counts) so that the .phn text is what it was.
#include <algorithm>
#include <cmath>
#include <cstddef>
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

// ---------------------------------------------------------------------------
// Shapes a user draws for these (as polygons, world coordinates)
// ---------------------------------------------------------------------------

// n+1 points on the circle (centre, r) from angle a0 to a1 (radians).
Loop arc(P centre, double r, double a0, double a1, int n) {
  Loop out;
  for (int i = 0; i < n + 1; ++i) out.push_back(polar(r, a0 + (a1 - a0) * i / static_cast<double>(n), centre));
  return out;
}

// The pear-shaped cam: the convex hull of a base circle about the axle and a
// smaller nose circle 'nose_dist' away in direction 'nose_angle' (two circles
// joined by their outer tangents).  CCW outline.
Loop pear_cam(P centre, double r_base, double nose_dist, double r_nose, double nose_angle, int n_base = 36,
              int n_nose = 14) {
  const double alpha = std::asin((r_base - r_nose) / nose_dist);  // tangent lines' tilt
  const double half = PI / 2 - alpha;                              // tangent points, from the nose axis
  const P nose_c = polar(nose_dist, nose_angle, centre);
  Loop pts = arc(nose_c, r_nose, nose_angle - half, nose_angle + half, n_nose);
  const Loop back = arc(centre, r_base, nose_angle + half, nose_angle + 2 * PI - half, n_base);
  pts.insert(pts.end(), back.begin() + 1, back.end() - 1);
  return pts;
}

// Saw-tooth ratchet wheel that is driven clockwise: each tooth's back rises
// in a straight line from the root to the tip going CCW, then the radial face
// drops back to the root.  'phase' is the world angle of one radial face.
Loop ratchet_loop(P centre, int z, double r_tip, double r_root, double phase) {
  Loop pts;
  const double pitch = 2 * PI / z;
  for (int i = 0; i < z; ++i) {
    const double f = phase + i * pitch;       // radial face of tooth i
    pts.push_back(polar(r_root, f, centre));  // root at the foot of the face
    for (const double t : {0.25, 0.5, 0.75})  // the back, root -> next tip
      pts.push_back(lerp(polar(r_root, f, centre), polar(r_tip, f + pitch, centre), t));
    pts.push_back(polar(r_tip, f + pitch, centre));  // tip, top of the next face
  }
  return pts;
}

// A straight pawl from its pivot to a square nose ('back' past the pivot);
// the nose edge is perpendicular to the pawl's axis.
Loop pawl_loop(P pivot, P nose, double width, double back = 0.15) {
  const P u = mul(sub(nose, pivot), 1.0 / dist(nose, pivot));
  const P n{-u.y * width / 2, u.x * width / 2};
  const P b = sub(pivot, mul(u, back));
  return {add(b, n), sub(b, n), sub(nose, n), add(nose, n)};
}

// Turn the pawl outline about its pivot away from the obstacle (a world
// shape) until it is 'gap' clear of it.
Loop lift_off(const Loop& loop, P pivot, const Shape& obstacle, double gap, bool ccw = true) {
  const double step = radians(0.05) * (ccw ? 1 : -1);
  Loop cur = loop;
  for (int i = 0; i < 4000; ++i) {
    if (!shapes_overlap({cur}, obstacle) && shapes_min_distance({cur}, obstacle, 0.2) >= gap) return cur;
    for (P& p : cur) p = add(pivot, rot(sub(p, pivot), step));
  }
  throw std::runtime_error("pawl cannot be lifted clear");
}

// ---------------------------------------------------------------------------
// Scenes
// ---------------------------------------------------------------------------

// Four-slot Geneva drive (external).  With the centre distance C the pin
// circle has radius a = C sin(45 deg) so the pin enters and leaves each slot
// along the slot's axis (no shock): the wheel turns 90 deg during a quarter
// turn of the driver and is held by the locking disc for the other three
// quarters (the disc runs in the concave arc between two slots; the crescent
// cut in the disc lets the wheel's horns pass while it indexes).
Design geneva_drive() {
  Design sc("geneva-drive", "Geneva drive",
            "four-slot Geneva drive: a motor wheel with a pin and a crescent locking disc "
            "indexes a slotted wheel 90 deg per turn and locks it in between");
  const P Dc{-1.2, 4.0};  // driver axle (Python D)
  const P W{1.2, 4.0};    // wheel axle
  const double Cd = dist(Dc, W);           // centre distance (Python C)
  const double a = Cd * std::sin(PI / 4);  // pin circle radius (1.697)
  const double R = Cd * std::cos(PI / 4);  // wheel radius at the slot mouths (1.697)
  const double rp = 0.15;                  // pin radius
  const double hw = rp + GUIDE_GAP;        // half width of a slot
  const double r_bot = (Cd - a) - rp - 0.05;  // slot bottom (pin's deepest inner edge + 0.05)
  // outer radius of the wheel: the horns stop 0.05 short of where the slot
  // edges leave the pin circle, as real wheels truncate them; drawn to that
  // point, their tips carved by the locking disc (which rattles in its arc)
  // were a wall's width at 150 mm and the print was refused or not as the
  // simulation's rattle happened to fall (145 mm: refused)
  const double R_out = scenes::hypot(R, rp) - 0.05;
  const double R_lock = 1.40;       // locking disc radius
  const double rho = R_lock + 0.05;  // concave locking arcs of the wheel
  // wheel at rest: the lobe between the slots at 135 and 225 deg faces the driver
  std::vector<double> slots;
  for (int k = 0; k < 4; ++k) slots.push_back(radians(45 + 90 * k));

  // Outline radius of the lobe whose bisector is 'bis' along the ray beta
  // from W: the outer circle cut by the concave arc centred C away.
  auto lobe_radius = [&](double beta, double bis) {
    const double dlt = beta - bis;
    const double s = Cd * std::sin(dlt);
    if (std::abs(s) >= rho || std::cos(dlt) <= 0) return R_out;
    const double r1 = Cd * std::cos(dlt) - std::sqrt(rho * rho - s * s);
    return std::min(R_out, r1);
  };

  // Point where the slot edge (offset side*hw from the slot axis sig) leaves
  // the lobe 'bis' (bisection on t along the edge).
  auto edge_exit = [&](double sig, int side, double bis) {
    const P u = polar(1.0, sig);
    const P nrm = polar(1.0, sig + PI / 2);
    double lo = r_bot;
    double hi = R_out + 0.5;
    for (int i = 0; i < 60; ++i) {
      const double t = (lo + hi) / 2;
      const P p = add(mul(u, t), mul(nrm, side * hw));
      const double r = scenes::hypot(p.x, p.y);
      const double beta = std::atan2(p.y, p.x);
      if (r < lobe_radius(beta, bis))
        lo = t;
      else
        hi = t;
    }
    return add(mul(u, lo), mul(nrm, side * hw));
  };

  Loop loop;
  for (const double sig : slots) {
    const P u = polar(1.0, sig);
    const P nrm = polar(1.0, sig + PI / 2);
    const double bis_prev = sig - PI / 4;
    const double bis_next = sig + PI / 4;
    const P e_in = edge_exit(sig, -1, bis_prev);
    const P e_out = edge_exit(sig, +1, bis_next);
    loop.push_back(e_in);
    loop.push_back(add(mul(u, r_bot), mul(nrm, -hw)));
    loop.push_back(add(mul(u, r_bot), mul(nrm, hw)));
    loop.push_back(e_out);
    // lobe from this slot's +hw edge to the next slot's -hw edge
    const P nxt = edge_exit(sig + PI / 2, -1, bis_next);
    const double b0 = std::atan2(e_out.y, e_out.x);
    double b1 = std::atan2(nxt.y, nxt.x);
    while (b1 < b0) b1 += 2 * PI;
    const int n = 40;
    for (int i = 1; i < n; ++i) {
      const double beta = b0 + (b1 - b0) * i / n;
      loop.push_back(polar(lobe_radius(beta, bis_next), beta));
    }
  }
  Loop wheel_loop;
  for (const P& p : loop) wheel_loop.push_back(add(W, p));
  Geom& wheel = sc.polygon("geneva-wheel", {wheel_loop}, BLUE, NEW, A);
  sc.hinge(wheel, nullptr, W);

  // driver: a disc on the motor, the pin and the locking disc welded on it
  const double pin_dir = PI;  // pin opposite the wheel at rest
  Geom& drive = sc.circle("drive-wheel", Dc, a + rp + 0.15, ORANGE, NEW, B);
  sc.hinge(drive, nullptr, Dc, motor(1.5, true, 500.0));
  const P pc = polar(a, pin_dir, Dc);
  Geom& pin = sc.circle("pin", pc, rp, YELLOW, drive, A);
  sc.fix(pin, drive, pc);
  // crescent: the locking disc with a circular cut on the pin side, centred
  // where the wheel axle is when the pin is half way through a slot
  const P cut_c = polar(Cd, pin_dir, Dc);
  const double cut_r = R_out + 0.12;
  // the cut circle meets the disc circle at +-gam from the pin direction
  const double cg = (py_pow(R_lock, 2.0) + py_pow(Cd, 2.0) - py_pow(cut_r, 2.0)) / (2 * R_lock * Cd);
  const double gam = std::acos(cg);
  Loop disc_pts = arc(Dc, R_lock, pin_dir + gam, pin_dir + 2 * PI - gam, 60);
  // the cut's arc, from the lower meeting point back to the upper one
  const P p_lo = disc_pts.back();
  const P p_hi = disc_pts.front();
  const double c0 = angle_of(sub(p_lo, cut_c));
  double c1 = angle_of(sub(p_hi, cut_c));
  while (c1 > c0) c1 -= 2 * PI;
  const Loop cut = arc(cut_c, cut_r, c0, c1, 24);
  disc_pts.insert(disc_pts.end(), cut.begin() + 1, cut.end() - 1);
  Geom& lock = sc.polygon("locking-disc", {disc_pts}, RED, drive, A);
  sc.fix(lock, drive, Dc);
  base(sc, {0.0, 1.0});
  return sc;
}

// Ratchet and pawl.  A crank-rocker four-bar rocks a lever about the ratchet
// wheel's axle; the driving pawl hinged on the lever lies on the teeth by
// gravity and pushes a radial face on the clockwise stroke, rides back over
// the teeth on the return stroke.  A holding pawl hinged to the background on
// the left drops into the teeth and stops the wheel turning back.  Both pawls
// point along the teeth (nose to pivot against the wheel's forward motion,
// tilted outwards) so that a loaded pawl is pulled into its notch.
Design ratchet_pawl() {
  Design sc("ratchet-pawl", "Ratchet and pawl",
            "a crank rocks a lever carrying a driving pawl; a holding pawl on the background "
            "falls into the teeth by gravity: the ratchet wheel advances one way only");
  const P O{-0.8, 3.2};
  const int z = 10;
  const double r_tip = 1.2;
  const double r_root = 0.9;
  const double pitch = 2 * PI / z;
  const double lam0 = radians(90);  // lever direction at rest (mid swing)
  const double L_lever = 2.3;
  const double r_crank = 0.95;
  const double L_rod = 2.0;
  const double tilt = radians(24);  // pawls tilted outwards from the tangent
  const double r_nose = r_root + 0.13;
  const double drive_nose_ang = lam0 - radians(30);
  const double phase = drive_nose_ang - radians(4);  // a radial face just behind the nose
  const Loop wheel_loop = ratchet_loop(O, z, r_tip, r_root, phase);
  Geom& wheel = sc.polygon("ratchet-wheel", {wheel_loop}, BLUE, NEW, A);
  sc.hinge(wheel, nullptr, O);
  const Shape wshape{wheel_loop};
  // the lever on the wheel's axle, and the crank-rocker driving it
  const P Lp = polar(L_lever, lam0, O);
  const P Cc = add(Lp, polar(L_rod, lam0 - PI / 2));
  const P Pc = circle_intersection(Cc, r_crank, Lp, L_rod, false);
  Geom& crank = crank_disc(sc, "crank", Cc, r_crank + 0.25, 1.5, C, ORANGE, true, 600.0);
  Geom& rod = sc.bar("rod", Pc, Lp, 0.22, 0.15, GREEN, NEW, C);
  Geom& lever = sc.bar("lever", O, Lp, 0.3, 0.15, PURPLE, NEW, B);
  sc.hinge(rod, crank, Pc);
  sc.hinge(rod, lever, Lp);
  sc.hinge(lever, nullptr, O);
  // driving pawl on the lever, resting in the notch ahead of a face
  const P nose = polar(r_nose, drive_nose_ang, O);
  const P drive_pivot = polar(1.55, lam0, O);
  const Loop dl = lift_off(pawl_loop(drive_pivot, nose, 0.24), drive_pivot, wshape, 0.02);
  Geom& dpawl = sc.polygon("drive-pawl", {dl}, RED, NEW, A);
  sc.hinge(dpawl, lever, drive_pivot);
  // holding pawl hinged to the background, nose in the notch near 160 deg
  // (Python round(): half to even, as nearbyint in the default rounding mode)
  const double k = std::nearbyint((radians(160) - phase) / pitch);
  const double hold_nose_ang = phase + k * pitch + radians(4);
  const P hnose = polar(r_nose, hold_nose_ang, O);
  const P hpivot = add(hnose, polar(1.0, hold_nose_ang + PI / 2 - tilt));
  const Loop hl = lift_off(pawl_loop(hpivot, hnose, 0.24), hpivot, wshape, 0.02);
  Geom& hpawl = sc.polygon("holding-pawl", {hl}, ORANGE, NEW, A);
  sc.hinge(hpawl, nullptr, hpivot);
  base(sc, {-0.4, 1.0});
  return sc;
}

// A flat-footed follower: a vertical rod with a foot box welded under it, its
// foot's underside at y_foot, and two rails glued either side of the rod from
// just above the foot's highest position.  Returns (foot, rod).
std::pair<Geom*, Geom*> follower_in_guides(Design& sc, const std::string& name, double x, double y_foot,
                                           double foot_w, double lift, double rod_len = 2.8, double rod_w = 0.3,
                                           double foot_h = 0.25, double guide_len = 1.5, int collide = A,
                                           Color color = GREEN) {
  Geom& foot = sc.box(name + "-foot", {x, y_foot + foot_h / 2}, foot_w, foot_h, 0.0, color, NEW, collide);
  const double y_rod0 = y_foot + foot_h / 2;  // the rod overlaps the foot it is welded to
  Geom& rod = sc.box(name + "-rod", {x, y_rod0 + rod_len / 2}, rod_w, rod_len, 0.0, color, foot, collide);
  sc.fix(rod, foot, {x, y_foot + 0.75 * foot_h});
  const double g0 = y_foot + foot_h + lift + 0.15;
  const double g1 = g0 + guide_len;
  const double x_in = rod_w / 2 + GUIDE_GAP;
  rail(sc, name + "-guide-left", x - x_in - 0.25, x - x_in, g0, g1, collide);
  rail(sc, name + "-guide-right", x + x_in, x + x_in + 0.25, g0, g1, collide);
  return {&foot, &rod};
}

// Eccentric cam and flat-faced follower: a disc hinged off its centre on the
// motor lifts a vertical rod with a flat foot by twice the eccentricity; the
// rod slides in two rails glued to the background and falls back on the cam
// by gravity.
Design cam_flat_follower() {
  Design sc("cam-flat-follower", "Cam and flat follower",
            "a motor eccentric disc lifts a flat-footed rod sliding in glued guides; the rod "
            "falls back on the cam by gravity");
  const P O{0.0, 3.0};
  const double R = 0.9;
  const double e = 0.4;
  Geom& cam = sc.circle("eccentric-cam", {O.x, O.y - e}, R, ORANGE, NEW, A);
  sc.hinge(cam, nullptr, O, motor(1.5, true, 400.0));
  const double y_foot = O.y - e + R + 0.02;  // lowest position, 0.02 above the cam
  follower_in_guides(sc, "follower", O.x, y_foot, 1.4, 2 * e);
  base(sc, {2.0, 1.0});
  return sc;
}

// Pear cam and roller rocker: the roller (a circle hinged to the end of a
// rocker arm) rests on the cam by the weight of the arm; the arm is pivoted
// on the background and swings up as the nose passes.
Design cam_roller_rocker() {
  Design sc("cam-roller-rocker", "Cam and roller rocker",
            "a motor pear-shaped cam lifts a roller hinged to the end of a rocker arm pivoted "
            "on the background; gravity keeps the roller on the cam");
  const P O{0.0, 3.0};
  const double r_base = 0.8;  // lift 0.8
  const double nose_d = 1.15;
  const double r_nose = 0.45;
  Geom& cam = sc.polygon("cam", {pear_cam(O, r_base, nose_d, r_nose, -PI / 2)}, ORANGE, NEW, A);
  sc.hinge(cam, nullptr, O, motor(1.5, true, 400.0));
  const double r_roll = 0.3;
  const P G{-2.6, 4.5};
  const P Rc = circle_intersection(O, r_base + r_roll + 0.02, G, 2.6, false);
  Geom& arm = sc.bar("rocker", G, Rc, 0.25, 0.15, BLUE, NEW, B);
  sc.hinge(arm, nullptr, G);
  Geom& roller = sc.circle("roller", Rc, r_roll, YELLOW, NEW, A);
  sc.hinge(roller, arm, Rc);
  base(sc, {-2.0, 1.0});
  return sc;
}

// The automaton's camshaft drawn in the plane: three equal gears in a row on
// background hinges, the motor on the left one, each with a pear cam welded
// on it; the cams' noses are set so that the three flat-footed followers
// (rods in glued guides, falling back by gravity) rise one after the other,
// left, middle, right, a third of a turn apart.  The middle gear turns the
// other way, which a symmetric cam does not mind.
Design cam_shaft() {
  Design sc("cam-shaft", "Camshaft",
            "one motor drives three gear-linked cams at different phases; three flat-footed "
            "rods in glued guides rise one after the other and fall back by gravity");
  const GearSpec spec(0.1, 24, THIN);
  const double y0 = 2.6;
  const std::vector<P> cs{{-2 * spec.r, y0}, {0.0, y0}, {2 * spec.r, y0}};
  std::vector<double> ph{0.0};
  ph.push_back(mating_phase(spec, ph[0], cs[0], spec, cs[1]));
  ph.push_back(mating_phase(spec, ph[1], cs[1], spec, cs[2]));
  const Color cols[] = {BLUE, GREEN, PURPLE};
  std::vector<Geom*> gears;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    Geom& g = sc.gear(fmt::format("gear{}", i + 1), spec, cs[i], ph[i], cols[i], NEW, A);
    sc.hinge(g, nullptr, cs[i], i == 0 ? std::optional<Motor>(motor(1.5, true, 600.0)) : std::nullopt);
    gears.push_back(&g);
  }
  // cams: nose up (full lift) when the motor has turned 180, 300 and 420 deg
  const double r_base = 0.5;  // lift 0.55, reach 1.05
  const double nose_d = 0.75;
  const double r_nose = 0.3;
  const int sense[] = {1, -1, 1};  // gear 2 turns the other way
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const P c = cs[i];
    const double nose = PI / 2 - sense[i] * radians(180 + 120 * static_cast<int>(i));
    const Loop loop = pear_cam(c, r_base, nose_d, r_nose, nose);
    Geom& cam = sc.polygon(fmt::format("cam{}", i + 1), {loop}, ORANGE, *gears[i], B);
    sc.fix(cam, *gears[i], c);
    // the foot as wide as the contact point travels (the top of the cam)
    double reach = 0.0;
    for (int k = 0; k < 360; ++k) {
      P top{};
      bool have = false;
      for (const P& p : loop) {  // Python max(key=y): the first highest point
        const P q = add(c, rot(sub(p, c), radians(k)));
        if (!have || q.y > top.y) {
          top = q;
          have = true;
        }
      }
      reach = std::max(reach, std::abs(top.x - c.x));
    }
    double y_top = loop.front().y;
    for (const P& p : loop) y_top = std::max(y_top, p.y);
    follower_in_guides(sc, fmt::format("follower{}", i + 1), c.x, y_top + 0.02, 2 * reach + 0.3,
                       r_nose + nose_d - r_base, 2.8, 0.3, 0.25, 1.5, B, cols[i]);
  }
  base(sc, {0.0, 0.7});
  return sc;
}

}  // namespace

std::vector<SceneEntry> zoo_cams() {
  return {
      {"geneva-drive", geneva_drive},
      {"ratchet-pawl", ratchet_pawl},
      {"cam-flat-follower", cam_flat_follower},
      {"cam-roller-rocker", cam_roller_rocker},
      {"cam-shaft", cam_shaft},
  };
}

}  // namespace mechfab::scenes
