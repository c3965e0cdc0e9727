#pragma once
// Scenes made by hand for the geometry's tests (tests/unit/geometry/), with their motion,
// observations, orientation and layout given (nothing simulated or solved): only the parts'
// shapes and joints matter. Stage fixtures, not Designs: they are the core's Scene and stage
// outputs directly. Header-only; included as "scenes/hand_scenes.hpp".
#include <cmath>

#include "mechfab/layout.hpp"
#include "mechfab/observations.hpp"
#include "mechfab/scene.hpp"
#include "mechfab/trajectory.hpp"

namespace mechfab::test {

struct HandScene {
  Scene scene;
  Trajectory trajectory;
  Observations observations;
  Orientation orientation;
  Layout layout;
};

// A box geom of one Algodoo body, in scene metres.
inline Geom box_geom(GeomId id, Vec2 size_m, Vec2 pos_m, std::int64_t body) {
  Geom g;
  g.id = id;
  g.kind = ShapeKind::Box;
  g.size_m = size_m;
  g.body = body;
  g.pos_m = pos_m;
  return g;
}

// Three parts on one pin, drawn as two Algodoo hinges on one spot: A (geom 5), a slider
// `a_width_m` wide whose centre is the pin; B (6), a 30 mm bar with its end on the pin; C (7),
// a 15 mm bar between them (B stays whole past its reach). B's hinge with C is `b_offset_m`
// off C's hinge with A. B and C open like a scissor about the pin over `frames` frames (half a
// radian). A includes B and C, B includes C; A on levels 0–4, B on 1–3, C on 2.
inline HandScene three_parts_on_one_pin(double a_width_m, double b_offset_m, int frames) {
  HandScene h;
  Scene& scene = h.scene;
  auto box = [&](GeomId id, Vec2 size_m, Vec2 pos_m) { scene.geoms.push_back(box_geom(id, size_m, pos_m, id)); };
  box(5, {0.040, a_width_m}, {0.0, 0.0});
  box(6, {0.030, 0.006}, {0.0135, 0.0});
  box(7, {0.015, 0.006}, {0.006, 0.0});
  Hinge ac;
  ac.geom0 = 5, ac.geom1 = 7, ac.anchor0_m = {0.0, 0.0}, ac.anchor1_m = {-0.006, 0.0};
  Hinge bc;
  bc.geom0 = 6, bc.geom1 = 7, bc.anchor0_m = {-0.0135, b_offset_m}, bc.anchor1_m = {-0.006, b_offset_m};
  scene.hinges = {ac, bc};
  h.trajectory.geoms = {5, 6, 7};
  for (int k = 0; k <= frames; ++k) {
    const double a = 0.5 * k / frames;
    h.trajectory.frames.push_back(Frame{});
    h.trajectory.frames.back().time_s = 0.01 * k;
    h.trajectory.frames.back().poses = {Pose2{0, 0, 0}, Pose2{0.0135 * std::cos(a), 0.0135 * std::sin(a), a},
                                        Pose2{0.006 * std::cos(-a), 0.006 * std::sin(-a), -a}};
  }
  h.observations.parts = {5, 6, 7};
  h.observations.joints = {{5, 7, 0}, {6, 7, 0}};
  h.observations.overlaps = {{5, 6, 0}, {5, 7, 0}, {6, 7, 0}};
  h.orientation.nodes = {5, 6, 7};
  h.orientation.rules = {Rule{RuleKind::Include, 5, 6, "test", false, 0}, Rule{RuleKind::Include, 5, 7, "test", false, 0},
                         Rule{RuleKind::Include, 6, 7, "test", false, 0}};
  h.layout.intervals = {{5, {0, 4}}, {6, {1, 3}}, {7, {2, 2}}};
  return h;
}

}  // namespace mechfab::test
