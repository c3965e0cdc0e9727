// Scenes of the end-to-end tests (tests/e2e/hostile_inputs_test.cpp), as Thyme text: small
// valid scenes that push the build to its limits (a part that falls away, extreme speeds and
// densities, a motion that never repeats, a 10 000-vertex polygon, hundreds of parts). The
// text is terse (one statement per line, only the properties that matter) and fixed byte for
// byte: the tests check the file:line positions of their messages. The malformed and hostile
// byte strings that are not scenes stay in the tests.
#pragma once

#include <string>

namespace mechfab::scenes::test_scenes {

// ---- statements (one line each, ending in '\n') -----------------------------------------

// The Sim statement: gravity on, `gravity` m/s^2 straight down, 60 Hz.
std::string sim(double gravity = 9.8);
// A box of geomID `id` on body `body` (0: the background) at (x, y) metres, w x h metres.
std::string box(int id, long body, double x, double y, double w, double h, double density = 2.0,
                bool glued = false, int collide = 1);
// A circle of geomID `id` on body `body` at (x, y) metres, radius r metres.
std::string circle(int id, long body, double x, double y, double r, double density = 2.0,
                   int collide = 1);
// A hinge between geom g0 (anchor (x0, y0) in its frame) and geom g1 (anchor (x1, y1));
// g1 = 0: the background, anchor in world coordinates. `torque` is Thyme text ("+inf").
std::string hinge(int g0, double x0, double y0, int g1, double x1, double y1, bool motor = false,
                  double speed = 1.0, const std::string& torque = "100");

// ---- scenes -------------------------------------------------------------------------------

// A wheel on a motor, and a block beside it that nothing holds (geom 2, line 3): it falls
// out of the scene.
std::string falling_scene();
// The largest motor speed and torque and the most extreme densities validation accepts, a
// chain whipped around by them under 1000 g.
std::string whip_scene();
// A frictionless pendulum released from the horizontal: it swings for ever, and with no
// motor no period is ever detected.
std::string pendulum_scene();
// A 10 000-vertex wavy disc (geom 2) on a motor.
std::string big_polygon_scene();
// `parts` wheels on a grid, each on its own background hinge, the first on a motor.
std::string many_parts_scene(int parts);

}  // namespace mechfab::scenes::test_scenes
