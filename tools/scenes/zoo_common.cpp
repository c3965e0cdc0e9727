// Drawing helpers shared by the zoo modules.
#include "zoo_common.hpp"

#include <cmath>

namespace mechfab::scenes::zoo {

Motor motor(double speed, bool ccw, double torque) { return {speed, ccw, torque}; }

Geom& glued(Geom& g, const std::string& role) {
  g.body = 0;
  g.glued = true;
  g.role = role;
  return g;
}

Geom& rail(Design& sc, const std::string& name, double x0, double x1, double y0, double y1,
           int collide, Color color) {
  Geom& g = sc.box(name, {(x0 + x1) / 2, (y0 + y1) / 2}, std::fabs(x1 - x0), std::fabs(y1 - y0),
                   0.0, color, 0, collide);
  return glued(g);
}

std::pair<Geom*, Geom*> rails_around(Design& sc, const std::string& name, double x0, double x1,
                                     double y_lo, double y_hi, double thickness, int collide,
                                     double gap) {
  Geom& lo = rail(sc, name + "-low", x0, x1, y_lo - gap - thickness, y_lo - gap, collide);
  Geom& hi = rail(sc, name + "-high", x0, x1, y_hi + gap, y_hi + gap + thickness, collide);
  return {&lo, &hi};
}

Geom& crank_disc(Design& sc, const std::string& name, P centre, double radius, double speed,
                 int collide, Color color, bool ccw, double torque) {
  Geom& g = sc.circle(name, centre, radius, color, NEW, collide);
  sc.hinge(g, nullptr, centre, motor(speed, ccw, torque));
  return g;
}

Geom& base(Design& sc, P centre, double w, double h) { return sc.base_box(centre, w, h); }

}  // namespace mechfab::scenes::zoo
