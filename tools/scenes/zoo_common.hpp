// Drawing helpers shared by the zoo modules: the handful of shapes an Algodoo user reaches for (a disc hinged to the
// background with a motor, a pair of glued rails, a base block) with the
// layers set by hand.
//
// Collision layers are Algodoo's collideSet bits: A = 1, B = 2, C = 4 ...
// Geoms hinged to each other do not collide; geoms of one rigid body do not
// either.  Units are Algodoo's metres; mechfab rescales the model to 150 mm.
#pragma once

#include <string>
#include <utility>

#include "design.hpp"

namespace mechfab::scenes::zoo {

inline constexpr int A = 1;
inline constexpr int B = 2;
inline constexpr int C = 4;
inline constexpr int D = 8;
inline constexpr int E = 16;
inline constexpr int F = 32;

// Play between a slider and its glued rails, metres (~0.6 mm printed).
inline constexpr double GUIDE_GAP = 0.03;

// A hinge motor (speed rad/s, ccw, torque N*m) with the zoo's defaults.
Motor motor(double speed = 1.5, bool ccw = true, double torque = 400.0);

// Glue a geom to the background (body 0), as Algodoo's 'glue to background' does.
Geom& glued(Geom& g, const std::string& role = "guide");

// A glued rail: the box from (x0, y0) to (x1, y1).
Geom& rail(Design& sc, const std::string& name, double x0, double x1, double y0, double y1,
           int collide = A, Color color = DARKBROWN);

// Two glued rails above and below a channel from y_lo to y_hi (the slider's
// edges), 'gap' of play on each side.  Returns (low rail, high rail).
std::pair<Geom*, Geom*> rails_around(Design& sc, const std::string& name, double x0, double x1,
                                     double y_lo, double y_hi, double thickness = 0.25,
                                     int collide = A, double gap = GUIDE_GAP);

// A disc hinged to the background at its centre with a motor.
Geom& crank_disc(Design& sc, const std::string& name, P centre, double radius, double speed = 1.5,
                 int collide = A, Color color = ORANGE, bool ccw = true, double torque = 400.0);

// The chassis base box.
Geom& base(Design& sc, P centre, double w = 1.2, double h = 0.4);

}  // namespace mechfab::scenes::zoo
