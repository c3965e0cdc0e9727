// Zoo mechanisms: crank-sliders and their relatives: a crank, a rod or a slot, and a block that slides
// in guides glued to the background.  Units: metres, world frame.
//
// Python locals named like a type or a layer constant (P, C, D) are renamed
// (P_, Cs, Dpq); everything else keeps the Python names.
#include <cmath>

#include "zoo.hpp"
#include "zoo_common.hpp"

namespace mechfab::scenes {

namespace {

using namespace zoo;  // NOLINT: the layer constants and drawing helpers

// A motor crank drives a rod and a block sliding between two glued rails.
Design crank_slider() {
  Design sc("crank-slider", "Crank-slider",
            "a motor crank drives a rod and a block sliding between two rails glued to "
            "the background");
  const P O{0.0, 3.0};
  const double r_pin = 0.5;
  const double L = 2.4;
  Geom& crank = crank_disc(sc, "crank", O, 0.75, 1.5, A);
  const P P_ = add(O, {0.0, r_pin});
  const P Q{O.x + py_pow(py_pow(L, 2.0) - py_pow(r_pin, 2.0), 0.5), O.y};
  Geom& rod = sc.bar("rod", P_, Q, 0.22, 0.15, BLUE, NEW, B);
  const double blk_w = 0.9;
  const double blk_h = 0.6;
  Geom& block = sc.box("block", Q, blk_w, blk_h, 0.0, GREEN, NEW, A);
  sc.hinge(rod, crank, P_);
  sc.hinge(rod, block, Q);
  const double x0 = O.x + L - r_pin - blk_w / 2 - 0.3;
  const double x1 = O.x + L + r_pin + blk_w / 2 + 0.3;
  rails_around(sc, "rail", x0, x1, O.y - blk_h / 2, O.y + blk_h / 2, 0.25, A);
  base(sc, {0.0, 1.2});
  return sc;
}

// The same with the slider line half a crank radius above the crank centre.
Design offset_crank_slider() {
  Design sc("offset-crank-slider", "Offset crank-slider",
            "a motor crank drives a rod and a block sliding in glued rails whose line "
            "passes half a crank radius above the crank centre");
  const P O{0.0, 3.0};
  const double r_pin = 0.5;
  const double L = 2.4;
  const double e = 0.5 * r_pin;  // offset of the slider line
  Geom& crank = crank_disc(sc, "crank", O, 0.75, 1.5, A);
  const P P_ = add(O, {0.0, r_pin});
  const P Q{O.x + py_pow(py_pow(L, 2.0) - py_pow(r_pin - e, 2.0), 0.5), O.y + e};
  Geom& rod = sc.bar("rod", P_, Q, 0.22, 0.15, BLUE, NEW, B);
  const double blk_w = 0.9;
  const double blk_h = 0.6;
  Geom& block = sc.box("block", Q, blk_w, blk_h, 0.0, GREEN, NEW, A);
  sc.hinge(rod, crank, P_);
  sc.hinge(rod, block, Q);
  // block centre at the inner dead centre ... and at the outer one
  const double x_near = py_pow(py_pow(L - r_pin, 2.0) - py_pow(e, 2.0), 0.5);
  const double x_far = py_pow(py_pow(L + r_pin, 2.0) - py_pow(e, 2.0), 0.5);
  const double x0 = O.x + x_near - blk_w / 2 - 0.3;
  const double x1 = O.x + x_far + blk_w / 2 + 0.3;
  rails_around(sc, "rail", x0, x1, Q.y - blk_h / 2, Q.y + blk_h / 2, 0.25, A);
  base(sc, {0.0, 1.2});
  return sc;
}

// A crank arm, a connecting rod and a piston in a glued cylinder.
Design piston_engine() {
  Design sc("piston-engine", "Piston engine",
            "a motor crank arm, a connecting rod and a piston sliding up and down in a "
            "cylinder glued to the background, open at the crank end");
  const P O{0.0, 2.0};
  const double r_pin = 0.55;
  const double L = 2.2;
  const P P_ = add(O, {r_pin, 0.0});  // crank at 3 o'clock
  Geom& crank = sc.bar("crank", O, P_, 0.32, 0.2, ORANGE, NEW, A);
  sc.hinge(crank, nullptr, O, motor(1.5, true, 600.0));
  const P Q{O.x, O.y + py_pow(py_pow(L, 2.0) - py_pow(r_pin, 2.0), 0.5)};
  Geom& rod = sc.bar("rod", P_, Q, 0.24, 0.15, BLUE, NEW, B);
  const double pis_w = 1.0;
  const double pis_h = 0.8;
  Geom& piston = sc.box("piston", Q, pis_w, pis_h, 0.0, GREEN, NEW, A);
  sc.hinge(rod, crank, P_);
  sc.hinge(rod, piston, Q);
  // cylinder: an upside-down U glued to the background (walls and head)
  const double b = pis_w / 2 + GUIDE_GAP;  // bore half-width
  const double t_wall = 0.25;
  const double t_head = 0.3;
  const double y_open = O.y + 1.0;                              // open end, clear of the crank
  const double y_head = O.y + L + r_pin + pis_h / 2 + 0.15;     // head, 0.15 above the piston at TDC
  const Loop cyl = {{-b - t_wall, y_open}, {-b, y_open},         {-b, y_head},
                    {b, y_head},           {b, y_open},          {b + t_wall, y_open},
                    {b + t_wall, y_head + t_head}, {-b - t_wall, y_head + t_head}};
  Loop world;
  for (const P& p : cyl) {
    world.push_back({O.x + p.x, p.y});
  }
  glued(sc.polygon("cylinder", {world}, DARKBROWN, 0, A));
  base(sc, {0.0, 0.6});
  return sc;
}

// A crank pin runs in the slot of a yoke sliding in glued guides.
Design scotch_yoke() {
  Design sc("scotch-yoke", "Scotch yoke",
            "a pin on a motor crank runs in the slot of a free yoke that slides back "
            "and forth in guides glued to the background");
  const P O{0.0, 3.0};
  const double r_pin = 0.6;
  const double pin_r = 0.15;
  Geom& crank = crank_disc(sc, "crank", O, r_pin + pin_r + 0.1, 1.5, A);
  const P pc = add(O, {0.0, r_pin});  // pin at 12 o'clock: the yoke is centred
  Geom& pin = sc.circle("pin", pc, pin_r, YELLOW, crank, B);
  sc.fix(pin, crank, pc);
  // yoke: a frame with a vertical slot and a rod to each side on the centre line
  const double half_frame_w = 0.4;
  const double half_frame_h = 1.05;
  const double half_rod_len = 2.6;
  const double half_rod_h = 0.17;
  const double half_slot_w = pin_r + GUIDE_GAP;
  const double half_slot_h = r_pin + pin_r + 0.08;
  const double x = O.x;
  const double y = O.y;
  const Loop outer = {{-half_rod_len, -half_rod_h}, {-half_frame_w, -half_rod_h},
                      {-half_frame_w, -half_frame_h}, {half_frame_w, -half_frame_h},
                      {half_frame_w, -half_rod_h},  {half_rod_len, -half_rod_h},
                      {half_rod_len, half_rod_h},   {half_frame_w, half_rod_h},
                      {half_frame_w, half_frame_h}, {-half_frame_w, half_frame_h},
                      {-half_frame_w, half_rod_h},  {-half_rod_len, half_rod_h}};
  const Loop slot = {{-half_slot_w, -half_slot_h},
                     {-half_slot_w, half_slot_h},
                     {half_slot_w, half_slot_h},
                     {half_slot_w, -half_slot_h}};
  Shape yoke(2);
  for (const P& p : outer) {
    yoke[0].push_back({x + p.x, y + p.y});
  }
  for (const P& p : slot) {
    yoke[1].push_back({x + p.x, y + p.y});
  }
  sc.polygon("yoke", yoke, PINK, NEW, B);
  // guides: a pair of rails around each rod, clear of the frame's travel
  const double g_in = 1.2;
  const double g_out = 2.9;
  rails_around(sc, "guide-left", x - g_out, x - g_in, y - half_rod_h, y + half_rod_h, 0.25, B);
  rails_around(sc, "guide-right", x + g_in, x + g_out, y - half_rod_h, y + half_rod_h, 0.25, B);
  base(sc, {0.0, 1.2});
  return sc;
}

// Crank shaper: a slotted lever on the background drives a ram, slow one way, quick back.
Design quick_return() {
  Design sc("quick-return", "Quick-return (crank shaper)",
            "a pin on a motor crank slides in the slot of a lever pivoted on the "
            "background; a link from the lever top drives a ram in glued rails, slow "
            "one way and quick back");
  const P G{0.0, 1.0};  // lever pivot
  // r/d = 1/2: lever swings +-30 deg, 240:120 deg
  const double d = 1.3;
  const double r_pin = 0.65;
  const double pin_r = 0.15;
  const P O = add(G, {0.0, d});  // crank centre
  const double L_lever = 2.6;
  const double L_link = 1.5;
  Geom& crank = crank_disc(sc, "crank", O, r_pin + pin_r + 0.1, 1.5, A, ORANGE, true, 600.0);
  const P pc = add(O, {r_pin, 0.0});  // pin at 3 o'clock
  Geom& pin = sc.circle("pin", pc, pin_r, YELLOW, crank, B);
  sc.fix(pin, crank, pc);
  // slotted lever: a plate along G -> pin with a slot covering the pin's reach
  const P u = mul(sub(pc, G), 1.0 / dist(pc, G));
  const double ang = angle_of(u);
  const double half_w = pin_r + GUIDE_GAP + 0.2;
  const double s_lo = d - r_pin - pin_r - 0.1;
  const double s_hi = d + r_pin + pin_r + 0.1;
  const double hsw = pin_r + GUIDE_GAP;
  const Loop outer = {{-0.3, -half_w}, {L_lever + 0.2, -half_w}, {L_lever + 0.2, half_w},
                      {-0.3, half_w}};
  const Loop slot = {{s_lo, -hsw}, {s_lo, hsw}, {s_hi, hsw}, {s_hi, -hsw}};
  Shape lever_loops(2);
  for (const P& p : outer) {
    lever_loops[0].push_back(add(G, rot(p, ang)));
  }
  for (const P& p : slot) {
    lever_loops[1].push_back(add(G, rot(p, ang)));
  }
  Geom& lever = sc.polygon("lever", lever_loops, BLUE, NEW, B);
  sc.hinge(lever, nullptr, G);
  const P T = add(G, mul(u, L_lever));
  // ram: rides in rails above the lever's reach; the link crosses the low rail
  const double h = G.y + L_lever + 0.85;
  const P R{T.x + py_pow(py_pow(L_link, 2.0) - py_pow(h - T.y, 2.0), 0.5), h};
  Geom& link = sc.bar("link", T, R, 0.24, 0.15, PURPLE, NEW, C);
  const double ram_w = 1.8;
  const double ram_h = 0.5;
  Geom& ram = sc.box("ram", R, ram_w, ram_h, 0.0, GREEN, NEW, A);
  sc.hinge(link, lever, T);
  sc.hinge(link, ram, R);
  // ram travel: lever top at +-30 deg from vertical, link to the right
  const double alpha = std::asin(r_pin / d);
  double xs_min = 0.0;
  double xs_max = 0.0;
  bool first = true;
  for (int s : {-1, 1}) {
    const double Tx = G.x + s * L_lever * std::sin(alpha);
    const double Ty = G.y + L_lever * std::cos(alpha);
    const double xv = Tx + py_pow(py_pow(L_link, 2.0) - py_pow(h - Ty, 2.0), 0.5);
    // Python min(xs) / max(xs): keep the first of equal values
    if (first || xv < xs_min) {
      xs_min = xv;
    }
    if (first || xv > xs_max) {
      xs_max = xv;
    }
    first = false;
  }
  const double x0 = xs_min - ram_w / 2 - 0.3;
  const double x1 = xs_max + ram_w / 2 + 0.3;
  rails_around(sc, "rail", x0, x1, h - ram_h / 2, h + ram_h / 2, 0.25, A);
  base(sc, {2.6, 1.0});
  return sc;
}

// Eccentric and eccentric rod, as on a steam engine's valve gear: a motor
// sheave (a disc turning about a point off its centre) and a rod whose round
// strap lies over the whole sheave, hinged at the sheave's centre; the rod's
// far end slides a block in glued rails through twice the eccentricity.
Design eccentric_rod() {
  Design sc("eccentric-rod", "Eccentric and rod",
            "a motor sheave turning off its centre and a rod whose round strap covers it, "
            "hinged at the sheave's centre, slide a block in glued rails");
  const P O{0.0, 3.0};
  const double e = 0.4;  // eccentricity, sheave radius, rod length (m)
  const double R = 0.7;
  const double L = 2.6;
  const P Cs = add(O, {0.0, e});  // sheave centre, above the shaft at rest
  Geom& sheave = sc.circle("sheave", Cs, R, ORANGE, NEW, A);
  sc.hinge(sheave, nullptr, O, motor(1.5, true, 500.0));
  const P Q{O.x + py_pow(py_pow(L, 2.0) - py_pow(e, 2.0), 0.5), O.y};
  // the rod drawn in one stroke: the round strap and the bar to the block
  const double Rs = R + 0.15;
  const double w = 0.3;
  const double ext = 0.15;
  const P d = mul(sub(Q, Cs), 1.0 / dist(Q, Cs));
  const P n{-d.y, d.x};
  const double t0 = py_pow(py_pow(Rs, 2.0) - py_pow(w / 2, 2.0), 0.5);
  const P top = add(Cs, add(mul(n, w / 2), mul(d, t0)));
  const P bot = add(Cs, add(mul(n, -w / 2), mul(d, t0)));
  const double far = dist(Q, Cs) + ext;
  const double a_top = angle_of(sub(top, Cs));
  const double a_bot = angle_of(sub(bot, Cs));
  Loop outline = {bot, add(Cs, add(mul(n, -w / 2), mul(d, far))),
                  add(Cs, add(mul(n, w / 2), mul(d, far))), top};
  for (int i = 1; i < 48; ++i) {  // the strap arc
    outline.push_back(polar(Rs, a_top + (a_bot + 2 * PI - a_top) * i / 48, Cs));
  }
  Geom& rod = sc.polygon("eccentric-rod", {outline}, BLUE, NEW, B);
  const double blk_w = 0.9;
  const double blk_h = 0.6;
  Geom& block = sc.box("block", Q, blk_w, blk_h, 0.0, GREEN, NEW, A);
  sc.hinge(rod, sheave, Cs);
  sc.hinge(rod, block, Q);
  const double x0 = O.x + L - e - blk_w / 2 - 0.3;
  const double x1 = O.x + L + e + blk_w / 2 + 0.3;
  rails_around(sc, "rail", x0, x1, O.y - blk_h / 2, O.y + blk_h / 2, 0.25, A);
  base(sc, {0.0, 1.2});
  return sc;
}

// An oscillating ("wobbler") engine: the piston rod is hinged to a crank pin
// on a motor flywheel and slides in a cylinder that swings on a trunnion
// pivot in a lug under its wall, so the rod needs no guide of its own.
Design oscillating_engine() {
  Design sc("oscillating-engine", "Oscillating engine",
            "a crank pin on a motor flywheel drives a piston rod that slides in a "
            "cylinder swinging on a pivot under its wall");
  const P O{0.0, 3.0};
  const double r_pin = 0.5;  // crank pin radius, flywheel shaft to trunnion (m)
  const double d = 2.0;
  Geom& flywheel = crank_disc(sc, "flywheel", O, d + 0.3, 1.5, A);
  const P P_ = add(O, {0.0, r_pin});  // pin at 12 o'clock
  const P Q = add(O, {d, 0.0});       // trunnion, in a lug under the cylinder
  const double rod_w = 0.22;
  const double wall_t = 0.2;
  const double lug = 0.5;
  const double hw = rod_w / 2 + GUIDE_GAP;  // bore half-width
  const double e = hw + wall_t + lug / 2;   // the trunnion: e below the axis
  const double Dpq = dist(P_, Q);
  const double base_ang = angle_of(sub(Q, P_));
  const double ang = base_ang + std::asin(e / Dpq);  // axis through P with Q on its right
  const P u{std::cos(ang), std::sin(ang)};
  const P n{-u.y, u.x};
  const double s_q = dot(sub(Q, P_), u);  // the trunnion's foot on the axis, from P
  const double rod_len = 2.6;
  const P R_end = add(P_, mul(u, rod_len));
  Geom& rod = sc.bar("piston-rod", P_, R_end, rod_w, 0.15, BLUE, NEW, B);
  sc.hinge(rod, flywheel, P_);
  // the cylinder: two walls along the axis joined by a head past the rod's reach
  const double s0 = s_q - (d + 0.35);                           // mouth: past the crank shaft
  const double s1 = (rod_len + 0.15) - (d - r_pin) + s_q + 0.2;  // head: 0.2 past the rod
  auto at = [&](double s, double t) { return add(P_, add(mul(u, s), mul(n, t))); };
  const Loop outline = {at(s0, -hw - wall_t),
                        at(s_q - lug / 2, -hw - wall_t),
                        at(s_q - lug / 2, -hw - wall_t - lug),
                        at(s_q + lug / 2, -hw - wall_t - lug),
                        at(s_q + lug / 2, -hw - wall_t),
                        at(s1 + wall_t, -hw - wall_t),
                        at(s1 + wall_t, hw + wall_t),
                        at(s0, hw + wall_t),
                        at(s0, hw),
                        at(s1, hw),
                        at(s1, -hw),
                        at(s0, -hw)};
  Geom& cyl = sc.polygon("cylinder", {outline}, GREEN, NEW, B);
  sc.hinge(cyl, nullptr, Q);
  base(sc, {1.0, 1.2});
  return sc;
}

}  // namespace

std::vector<SceneEntry> zoo_sliders() {
  return {{"crank-slider", crank_slider},   {"offset-crank-slider", offset_crank_slider},
          {"piston-engine", piston_engine}, {"scotch-yoke", scotch_yoke},
          {"quick-return", quick_return},   {"eccentric-rod", eccentric_rod},
          {"oscillating-engine", oscillating_engine}};
}

}  // namespace mechfab::scenes
