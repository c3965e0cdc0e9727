// The end-to-end tests' scenes as Thyme text: see test_scenes.hpp. Numbers are written by
// fmt's shortest round-trip form ("{}"), the polygon's vertices with 6 decimals.
#include "test_scenes.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

namespace mechfab::scenes::test_scenes {

std::string sim(double gravity) {
  return fmt::format(
      "Sim -> {{ gravitySwitch = true; gravityStrength = {}; gravityAngleOffset = 0; frequency = 60 }};\n",
      gravity);
}

std::string box(int id, long body, double x, double y, double w, double h, double density, bool glued,
                int collide) {
  return fmt::format(
      "Scene.addBox {{ geomID := {}; body := {}; pos := [{}, {}]; angle := 0; size := [{}, {}]; "
      "density := {}; friction := 0.5; collideSet := {}; glued := {} }};\n",
      id, body, x, y, w, h, density, collide, glued ? "true" : "false");
}

std::string circle(int id, long body, double x, double y, double r, double density, int collide) {
  return fmt::format(
      "Scene.addCircle {{ geomID := {}; body := {}; pos := [{}, {}]; radius := {}; density := {}; "
      "collideSet := {} }};\n",
      id, body, x, y, r, density, collide);
}

std::string hinge(int g0, double x0, double y0, int g1, double x1, double y1, bool motor, double speed,
                  const std::string& torque) {
  return fmt::format(
      "Scene.addHinge {{ geom0 := {}; geom0pos := [{}, {}]; geom1 := {}; geom1pos := [{}, {}]; "
      "motor := {}; motorSpeed := {}; motorTorque := {}; impulseLimit := +inf }};\n",
      g0, x0, y0, g1, x1, y1, motor ? "true" : "false", speed, torque);
}

std::string falling_scene() {
  return sim() + box(1, 0, 0, 0, 4, 0.5, 2.0, true) + box(2, 2, -6, 3, 1, 1) +
         box(3, 3, 3, 3, 1, 1, 2.0, false, 2) + hinge(3, 0, 0, 0, 3, 3, true);
}

std::string whip_scene() {
  return sim(1e4) + box(1, 0, 0, 0, 4, 0.5, 2.0, true) + circle(2, 2, 0, 2, 0.5, 1e-9) +
         box(3, 3, 1.5, 2, 2, 0.2, 1e6) + box(4, 4, 3.0, 2, 1, 0.1, 1e-9) +
         hinge(2, 0, 0, 0, 0, 2, true, 1e4, "+inf") + hinge(3, -1, 0, 2, 0.5, 0) +
         hinge(4, -0.5, 0, 3, 1, 0) + hinge(4, 0.5, 0, 0, 3.5, 2);
}

std::string pendulum_scene() {
  return sim() + box(1, 0, 0, 0, 4, 0.5, 2.0, true) + box(2, 2, 1, 3, 2, 0.2) + hinge(2, -1, 0, 0, 0, 3);
}

std::string big_polygon_scene() {
  constexpr int kVertices = 10000;
  std::string pts;
  for (int k = 0; k < kVertices; ++k) {
    const double a_rad = 2 * std::numbers::pi * k / kVertices;
    const double r_m = 1 + 0.05 * std::sin(40 * a_rad);
    pts += fmt::format("{}[{:.6f}, {:.6f}]", k != 0 ? ", " : "", r_m * std::cos(a_rad), r_m * std::sin(a_rad));
  }
  return sim() + box(1, 0, 0, -3, 4, 0.5, 2.0, true) +
         fmt::format(
             "Scene.addPolygon {{ geomID := 2; body := 2; pos := [0, 0]; surfaces := [[{}]]; collideSet := 1 }};\n",
             pts) +
         hinge(2, 0, 0, 0, 0, 0, true);
}

std::string many_parts_scene(int parts) {
  std::string s = sim() + box(1, 0, 0, -1, 200, 0.5, 2.0, true);
  for (int k = 0; k < parts; ++k) {
    const int id = k + 2;
    const double x_m = (k % 40) * 1.5, y_m = (k / 40) * 1.5;
    s += circle(id, id, x_m, y_m, 0.4, 2.0, 2) + hinge(id, 0, 0, 0, x_m, y_m, k == 0);
  }
  return s;
}

}  // namespace mechfab::scenes::test_scenes
