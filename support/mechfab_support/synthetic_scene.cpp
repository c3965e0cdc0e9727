// Synthetic mechanisms as scenes: see synthetic_scene.hpp. Designed in world metres; each
// geom's outline is in its own frame, hinge anchors in the geoms' frames (world for the
// background), as the read stage produces them.
#include "mechfab_support/synthetic_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace mechfab::bench {
namespace {

constexpr double kPi = std::numbers::pi;

Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
Vec2 operator*(Vec2 a, double s) { return {a.x * s, a.y * s}; }
double norm(Vec2 a) { return std::hypot(a.x, a.y); }
Vec2 polar(double r, double angle) { return {r * std::cos(angle), r * std::sin(angle)}; }
Vec2 rotate(Vec2 p, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * p.x - s * p.y, s * p.x + c * p.y};
}

// The intersection of circle (c0, r0) and circle (c1, r1) on the left of c0 -> c1.
Vec2 circle_intersection(Vec2 c0, double r0, Vec2 c1, double r1) {
  const double d = norm(c1 - c0);
  if (d > r0 + r1 || d < std::fabs(r0 - r1)) throw std::logic_error("synthetic four-bar does not close");
  const double a = (r0 * r0 - r1 * r1 + d * d) / (2 * d);
  const double h = std::sqrt(std::max(0.0, r0 * r0 - a * a));
  const Vec2 u = (c1 - c0) * (1.0 / d);
  return c0 + u * a + Vec2{-u.y, u.x} * h;
}

// Involute spur gear (20° pressure angle, addendum m, dedendum 1.25 m), flanks moved back by
// `thin` along their normal (backlash), CCW, centred on the origin, tooth 0 along +x.
Loop gear_outline(double m, int z, double thin) {
  const double alpha = 20.0 * kPi / 180.0;
  const double r = m * z / 2.0, rb = r * std::cos(alpha), ra = r + m, rf = r - 1.25 * m;
  const double pitch = 2 * kPi / z;
  auto inv = [](double a) { return std::tan(a) - a; };
  auto half = [&](double rho) {  // half the angular thickness of a tooth at radius rho >= rb
    return kPi / (2.0 * z) + inv(alpha) - inv(std::acos(std::min(1.0, rb / rho))) - thin / rb;
  };
  const double rho0 = std::max(rb, rf);
  constexpr int kFlank = 8;
  Loop out;
  for (int k = 0; k < z; ++k) {
    const double axis = k * pitch;
    if (rf < rb) out.push_back(polar(rf, axis - half(rb)));  // radial flank below the base circle
    for (int i = 0; i < kFlank; ++i) {
      const double rho = rho0 + (ra - rho0) * i / (kFlank - 1.0);
      out.push_back(polar(rho, axis - half(rho)));
    }
    out.push_back(polar(ra, axis));
    for (int i = kFlank - 1; i >= 0; --i) {
      const double rho = rho0 + (ra - rho0) * i / (kFlank - 1.0);
      out.push_back(polar(rho, axis + half(rho)));
    }
    const double root_from = axis + half(rho0), root_to = axis + pitch - half(rho0);
    if (rf < rb) out.push_back(polar(rf, root_from));
    for (int i = 1; i <= 2; ++i) out.push_back(polar(rf, root_from + (root_to - root_from) * i / 3.0));
  }
  return out;
}

class Builder {
 public:
  Scene scene;

  GeomId gear(Vec2 centre, double phase, std::uint32_t collide, Color color) {
    static const Loop outline = gear_outline(kModule, kTeeth, kThin);
    Geom g = base(color);
    g.kind = ShapeKind::Polygon;
    g.loops_m = {outline};
    g.pos_m = centre;
    g.angle_rad = phase;
    g.collide_set = collide;
    g.restitution = 0.0;
    return add(std::move(g));
  }

  // A bar from a to b (hinge points), `width` wide, ends 0.5 width beyond the points.
  GeomId bar(Vec2 a, Vec2 b, std::uint32_t collide, Color color, double width = 0.3) {
    Geom g = base(color);
    g.kind = ShapeKind::Box;
    g.size_m = {norm(b - a) + width, width};
    g.pos_m = (a + b) * 0.5;
    g.angle_rad = std::atan2(b.y - a.y, b.x - a.x);
    g.collide_set = collide;
    return add(std::move(g));
  }

  // A hinge at world point w between geom a and geom b (0: the background).
  void hinge(GeomId a, GeomId b, Vec2 w, double motor_speed = 0.0, double torque = 0.0) {
    Hinge h;
    h.geom0 = a;
    h.geom1 = b;
    h.anchor0_m = local(a, w);
    h.anchor1_m = local(b, w);
    h.motor = motor_speed != 0.0;
    h.motor_speed_rad_s = motor_speed;
    h.motor_torque_nm = torque;
    h.impulse_limit = std::numeric_limits<double>::infinity();
    scene.hinges.push_back(h);
  }

  // The base block glued to the background, below everything.
  void base_box() {
    Box2 box;
    for (const Geom& g : scene.geoms) {
      const Box2 b = world_bounds(g);
      box.min = {std::min(box.min.x, b.min.x), std::min(box.min.y, b.min.y)};
      box.max = {std::max(box.max.x, b.max.x), std::max(box.max.y, b.max.y)};
    }
    Geom g = base({0.55, 0.35, 0.2, 1.0});
    g.kind = ShapeKind::Box;
    g.size_m = {std::min(3.0, box.width()), 0.4};
    g.pos_m = {(box.min.x + box.max.x) / 2, box.min.y - 0.6};
    g.body = 0;
    g.glued = true;
    g.collide_set = 0;
    add(std::move(g));
  }

  static constexpr double kModule = 0.12;
  static constexpr int kTeeth = 15;
  static constexpr double kThin = 0.0125;  // 0.025 m gap per flank between meshing gears
  static constexpr double kPitchRadius = kModule * kTeeth / 2.0;
  static constexpr double kTipRadius = kPitchRadius + kModule;

  // Phase of a gear at `direction` from a gear of phase `phase0`, so that they mesh (a tooth
  // of one faces a gap of the other on the line of centres).
  static double mating_phase(double phase0, double direction) {
    const double pitch = 2 * kPi / kTeeth;
    return std::fmod(direction + kPi + (direction - phase0) - pitch / 2.0 + 8 * kPi, pitch);
  }

 private:
  GeomId add(Geom g) {
    const GeomId id = g.id;
    scene.geoms.emplace_back(std::move(g));
    return id;
  }

  Geom base(Color color) {
    Geom g;
    g.id = next_id_++;
    g.body = g.id;
    g.color = color;
    return g;
  }

  Vec2 local(GeomId id, Vec2 w) const {
    if (id == kBackgroundGeom) return w;
    const auto it = std::find_if(scene.geoms.begin(), scene.geoms.end(), [&](const Geom& g) { return g.id == id; });
    return rotate(w - it->pos_m, -it->angle_rad);
  }

  GeomId next_id_ = 1;
};

Color palette(int k) {
  static const Color colors[] = {{0.95, 0.55, 0.15, 1}, {0.2, 0.45, 0.85, 1}, {0.3, 0.7, 0.35, 1},
                                 {0.8, 0.25, 0.3, 1},   {0.55, 0.35, 0.75, 1}, {0.9, 0.8, 0.2, 1}};
  return colors[k % 6];
}

// Modules in a near-square grid: (column, row) of module k out of n.
std::pair<int, int> cell(int k, int n, double aspect) {
  const int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(n / aspect))));
  return {k % cols, k / cols};
}

void gear_chains(Builder& b, int parts) {
  constexpr int kChain = 5;
  const int chains = (parts + kChain - 1) / kChain;
  const double d = 2 * Builder::kPitchRadius;
  const double chain_w = (kChain - 1) * d + 2 * Builder::kTipRadius + 0.5, row_h = 2 * Builder::kTipRadius + 0.5;
  for (int c = 0; c < chains; ++c) {
    const auto [col, row] = cell(c, chains, chain_w / row_h);
    const Vec2 origin{col * chain_w, row * row_h};
    double phase = 0.0;
    for (int i = 0; i < kChain; ++i) {
      const Vec2 centre = origin + Vec2{i * d, 0.0};
      if (i > 0) phase = Builder::mating_phase(phase, 0.0);
      const GeomId g = b.gear(centre, phase, 1, palette(i));
      if (i == 0) b.hinge(g, kBackgroundGeom, centre, 1.0, 300.0);
      else b.hinge(g, kBackgroundGeom, centre);
    }
  }
}

// Crank-rocker four-bar: crank a on a motor at o, coupler l, rocker r on the background at
// o + (g, 0); Grashof with the crank shortest (1 + 3.2 <= 3.2 + 2).
void four_bars(Builder& b, int parts) {
  constexpr double a = 1.0, l = 3.2, r = 2.0, g = 3.2;
  const int modules = (parts + 2) / 3;
  const double pitch_x = 5.0, pitch_y = 5.5;  // the rocker reaches over the next crank
  for (int k = 0; k < modules; ++k) {
    const auto [col, row] = cell(k, modules, pitch_x / pitch_y);
    const Vec2 o{col * pitch_x, row * pitch_y};
    const Vec2 gnd = o + Vec2{g, 0.0};
    const Vec2 p = o + polar(a, kPi / 3 + 0.4 * k);
    const Vec2 q = circle_intersection(p, l, gnd, r);
    const GeomId crank = b.bar(o, p, 0, palette(3 * k));
    const GeomId coupler = b.bar(p, q, 0, palette(3 * k + 1));
    const GeomId rocker = b.bar(gnd, q, 0, palette(3 * k + 2));
    b.hinge(crank, kBackgroundGeom, o, 1.0, 500.0);
    b.hinge(coupler, crank, p);
    b.hinge(coupler, rocker, q);
    b.hinge(rocker, kBackgroundGeom, gnd);
  }
}

// Gear A (motor) drives gear B; B is the crank (pin at 0.6 m) of a four-bar whose rocker
// turns on the background at a point over gear A.
void mixed(Builder& b, int parts) {
  const int modules = (parts + 3) / 4;
  const double pitch_x = 4.2, pitch_y = 4.0;
  constexpr double a = 0.6, l = 2.3, r = 1.2;
  for (int k = 0; k < modules; ++k) {
    const auto [col, row] = cell(k, modules, pitch_x / pitch_y);
    const Vec2 ca{col * pitch_x, row * pitch_y};
    const Vec2 cb = ca + Vec2{2 * Builder::kPitchRadius, 0.0};
    const double phase_a = 0.0, phase_b = Builder::mating_phase(phase_a, 0.0);
    const GeomId ga = b.gear(ca, phase_a, 1, palette(k));
    const GeomId gb = b.gear(cb, phase_b, 1, palette(k + 1));
    const Vec2 gnd = ca + Vec2{-0.2, 1.0};
    const Vec2 p = cb + polar(a, kPi / 2 + 0.5 * k);
    const Vec2 q = circle_intersection(gnd, r, p, l);
    const GeomId coupler = b.bar(p, q, 0, palette(k + 2), 0.25);
    const GeomId rocker = b.bar(gnd, q, 0, palette(k + 3), 0.25);
    b.hinge(ga, kBackgroundGeom, ca, 1.0, 400.0);
    b.hinge(gb, kBackgroundGeom, cb);
    b.hinge(coupler, gb, p);
    b.hinge(coupler, rocker, q);
    b.hinge(rocker, kBackgroundGeom, gnd);
  }
}

}  // namespace

std::string_view to_string(Family family) {
  switch (family) {
    case Family::Gears: return "gears";
    case Family::FourBars: return "fourbars";
    case Family::Mixed: return "mixed";
  }
  return "?";
}

bool family_from_string(std::string_view name, Family& out) {
  for (const Family f : {Family::Gears, Family::FourBars, Family::Mixed})
    if (to_string(f) == name) {
      out = f;
      return true;
    }
  return false;
}

Scene synthetic_scene(Family family, int parts) {
  Builder b;
  b.scene.title = std::string("synthetic ") + std::string(to_string(family));
  switch (family) {
    case Family::Gears: gear_chains(b, parts); break;
    case Family::FourBars: four_bars(b, parts); break;
    case Family::Mixed: mixed(b, parts); break;
  }
  b.base_box();
  return std::move(b.scene);
}

}  // namespace mechfab::bench
