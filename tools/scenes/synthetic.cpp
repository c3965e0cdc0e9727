// Synthetic bench mechanisms as Designs: see synthetic.hpp. Designed in world metres with
// the library's Design (gears are GearSpec polygons, bars are Design::bar boxes), so the
// .phn text comes from the one writer, write_phn, like every other scene of the library.
#include "synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

namespace mechfab::scenes {
namespace {

// The gears of every family: module 0.12 m, 15 teeth, each flank moved back by THIN
// (GEAR_GAP = 0.025 m of play per flank between two meshing gears at rest).
constexpr double kModuleM = 0.12;
constexpr int kTeeth = 15;

const GearSpec& gear_spec() {
  static const GearSpec spec(kModuleM, kTeeth, THIN);
  return spec;
}

// Six part colours, taken in turn.
Color palette(int k) {
  static constexpr Color kColors[] = {{0.95, 0.55, 0.15}, {0.2, 0.45, 0.85}, {0.3, 0.7, 0.35},
                                      {0.8, 0.25, 0.3},   {0.55, 0.35, 0.75}, {0.9, 0.8, 0.2}};
  return kColors[k % 6];
}

// Modules in a near-square grid: (column, row) of module k out of n, a module being
// `aspect` times wider than high.
std::pair<int, int> cell(int k, int n, double aspect) {
  const int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(n / aspect))));
  return {k % cols, k / cols};
}

// A gear of the synthetic spec on its own body, colliding on layer A; restitution 0 (the
// teeth knock less). Six points per flank (the examples' gears have ten): 330 vertices a
// gear, about the 315 of the bench's gears before they were made here, so that the bench's
// figures stay comparable.
Geom& add_gear(Design& d, const std::string& name, P centre_m, double phase_rad, Color color) {
  Geom& g = d.gear(name, gear_spec(), centre_m, phase_rad, color, NEW, 1, 6);
  g.restitution = 0.0;
  return g;
}

// A bar between the hinge points p and q, `width_m` wide, its ends half a width beyond the
// points, colliding with nothing.
Geom& add_bar(Design& d, const std::string& name, P p_m, P q_m, double width_m, Color color) {
  return d.bar(name, p_m, q_m, width_m, width_m / 2.0, color, NEW, 0);
}

// The base block glued to the background, 0.6 m below the lowest point of the geoms, as
// wide as they are (3 m at most), centred under them.
void add_base(Design& d) {
  BBox box{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
           -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const Geom& g : d.geoms) {
    const BBox b = shape_bbox(g.world_shape());
    box = {std::min(box.x0, b.x0), std::min(box.y0, b.y0), std::max(box.x1, b.x1),
           std::max(box.y1, b.y1)};
  }
  d.base_box({(box.x0 + box.x1) / 2, box.y0 - 0.6}, std::min(3.0, box.x1 - box.x0), 0.4);
}

// Chains of five gears in rows, each gear on a background hinge, the first of each chain on
// a motor (1 rad/s, 300 N*m).
void gear_chains(Design& d, int parts) {
  constexpr int kChain = 5;
  const GearSpec& spec = gear_spec();
  const int chains = (parts + kChain - 1) / kChain;
  const double centres_m = 2 * spec.r;  // between neighbours in a chain
  const double chain_w_m = (kChain - 1) * centres_m + 2 * spec.ra + 0.5;
  const double row_h_m = 2 * spec.ra + 0.5;
  for (int c = 0; c < chains; ++c) {
    const auto [col, row] = cell(c, chains, chain_w_m / row_h_m);
    const P origin{col * chain_w_m, row * row_h_m};
    Geom* previous = nullptr;
    double phase_rad = 0.0;
    for (int i = 0; i < kChain; ++i) {
      const P centre = add(origin, {i * centres_m, 0.0});
      if (previous != nullptr) {
        phase_rad = mating_phase(spec, phase_rad, previous->gear_center, spec, centre);
      }
      Geom& g = add_gear(d, fmt::format("chain{}-gear{}", c, i), centre, phase_rad, palette(i));
      if (i == 0) {
        d.hinge(g, nullptr, centre, Motor{1.0, true, 300.0});
      } else {
        d.hinge(g, nullptr, centre);
        d.mesh(*previous, g);
      }
      previous = &g;
    }
  }
}

// Crank-rocker four-bars in a grid: crank a on a motor (1 rad/s, 500 N*m) at o, coupler l,
// rocker r on the background at o + (g, 0); Grashof with the crank shortest
// (1 + 3.2 <= 3.2 + 2). The crank angle differs from module to module.
void four_bars(Design& d, int parts) {
  constexpr double kCrankM = 1.0, kCouplerM = 3.2, kRockerM = 2.0, kGroundM = 3.2;
  constexpr double kWidthM = 0.3;
  const int modules = (parts + 2) / 3;
  const double pitch_x_m = 5.0, pitch_y_m = 5.5;  // the rocker reaches over the next crank
  for (int k = 0; k < modules; ++k) {
    const auto [col, row] = cell(k, modules, pitch_x_m / pitch_y_m);
    const P o{col * pitch_x_m, row * pitch_y_m};
    const P gnd = add(o, {kGroundM, 0.0});
    const P p = polar(kCrankM, PI / 3 + 0.4 * k, o);
    const P q = circle_intersection(p, kCouplerM, gnd, kRockerM);
    const std::string name = fmt::format("fourbar{}", k);
    Geom& crank = add_bar(d, name + "-crank", o, p, kWidthM, palette(3 * k));
    Geom& coupler = add_bar(d, name + "-coupler", p, q, kWidthM, palette(3 * k + 1));
    Geom& rocker = add_bar(d, name + "-rocker", gnd, q, kWidthM, palette(3 * k + 2));
    d.hinge(crank, nullptr, o, Motor{1.0, true, 500.0});
    d.hinge(coupler, crank, p);
    d.hinge(coupler, rocker, q);
    d.hinge(rocker, nullptr, gnd);
    d.add_fourbar(name, o, p, q, gnd, crank);
  }
}

// Gear A (motor, 1 rad/s, 400 N*m) drives gear B; B is the crank (pin 0.6 m off its axle) of
// a four-bar whose rocker turns on the background at a point over gear A.
void mixed(Design& d, int parts) {
  constexpr double kCrankM = 0.6, kCouplerM = 2.3, kRockerM = 1.2;
  constexpr double kWidthM = 0.25;
  const GearSpec& spec = gear_spec();
  const int modules = (parts + 3) / 4;
  const double pitch_x_m = 4.2, pitch_y_m = 4.0;
  for (int k = 0; k < modules; ++k) {
    const auto [col, row] = cell(k, modules, pitch_x_m / pitch_y_m);
    const std::string name = fmt::format("module{}", k);
    const P ca{col * pitch_x_m, row * pitch_y_m};
    const P cb = mesh_centre(spec, ca, spec, 0.0);
    const double phase_a_rad = 0.0;
    const double phase_b_rad = mating_phase(spec, phase_a_rad, ca, spec, cb);
    Geom& ga = add_gear(d, name + "-gearA", ca, phase_a_rad, palette(k));
    Geom& gb = add_gear(d, name + "-gearB", cb, phase_b_rad, palette(k + 1));
    const P gnd = add(ca, {-0.2, 1.0});
    const P p = polar(kCrankM, PI / 2 + 0.5 * k, cb);
    const P q = circle_intersection(gnd, kRockerM, p, kCouplerM);
    Geom& coupler = add_bar(d, name + "-coupler", p, q, kWidthM, palette(k + 2));
    Geom& rocker = add_bar(d, name + "-rocker", gnd, q, kWidthM, palette(k + 3));
    d.hinge(ga, nullptr, ca, Motor{1.0, true, 400.0});
    d.hinge(gb, nullptr, cb);
    d.hinge(coupler, gb, p);
    d.hinge(coupler, rocker, q);
    d.hinge(rocker, nullptr, gnd);
    d.mesh(ga, gb);
    d.add_fourbar(name, cb, p, q, gnd, gb);
  }
}

}  // namespace

std::string_view to_string(Family family) {
  switch (family) {
    case Family::Gears:
      return "gears";
    case Family::FourBars:
      return "fourbars";
    case Family::Mixed:
      return "mixed";
  }
  return "?";
}

bool family_from_string(std::string_view name, Family& out) {
  for (const Family f : {Family::Gears, Family::FourBars, Family::Mixed}) {
    if (to_string(f) == name) {
      out = f;
      return true;
    }
  }
  return false;
}

std::string synthetic_name(Family family, int parts) {
  return fmt::format("synthetic-{}-{}", to_string(family), parts);
}

Design synthetic_design(Family family, int parts) {
  if (parts < 1) {
    throw std::invalid_argument(fmt::format("a synthetic mechanism needs at least 1 part, not {}", parts));
  }
  Design d(synthetic_name(family, parts), fmt::format("synthetic {}", to_string(family)),
           fmt::format("synthetic bench mechanism ({}, {} parts)", to_string(family), parts));
  switch (family) {
    case Family::Gears:
      gear_chains(d, parts);
      break;
    case Family::FourBars:
      four_bars(d, parts);
      break;
    case Family::Mixed:
      mixed(d, parts);
      break;
  }
  add_base(d);
  d.finish();
  return d;
}

}  // namespace mechfab::scenes
