// Scene -> Thyme text in the shape Algodoo 2.1 saves (FileVersion 21).
//
// Numbers are written in their shortest round-trip form, so reading the text back gives the
// same doubles: phn -> model -> phn -> model is exact.
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "mechfab/read_scene.hpp"

namespace mechfab {
namespace {

std::string num(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+inf" : "-inf";
  return fmt::format("{}", v);
}

std::string vec(Vec2 v) { return fmt::format("[{}, {}]", num(v.x), num(v.y)); }

std::string thyme_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') { out += '\\'; out += c; }
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out + "\"";
}

void geom_fields(std::string& out, const Geom& g) {
  out += fmt::format("    geomID := {};\n    body := {};\n    pos := {};\n    angle := {};\n", g.id, g.body,
                     vec(g.pos_m), num(g.angle_rad));
  out += fmt::format("    glued := {};\n    collideSet := {};\n    heteroCollide := {};\n", g.glued, g.collide_set,
                     g.hetero_collide);
  out += fmt::format("    density := {};\n    friction := {};\n    restitution := {};\n", num(g.density_kg_m2),
                     num(g.friction), num(g.restitution));
  out += fmt::format("    color := [{}, {}, {}, {}]", num(g.color[0]), num(g.color[1]), num(g.color[2]),
                     num(g.color[3]));
}

}  // namespace

std::string scene_to_thyme(const Scene& scene) {
  std::string out = "\xEF\xBB\xBF// FileVersion 21\n// Algodoo scene created by mechfab\n\n";
  out += fmt::format("FileInfo -> {{\n    title = {};\n    version = 21\n}};\n", thyme_string(scene.title));
  const double g = std::hypot(scene.gravity_m_s2.x, scene.gravity_m_s2.y);
  // Inverse of the reader: "down" rotated counter-clockwise by the offset, in degrees.
  const double offset_deg =
      g == 0 ? 0.0 : std::atan2(scene.gravity_m_s2.x, -scene.gravity_m_s2.y) * 180.0 / std::numbers::pi;
  out += fmt::format("Sim -> {{\n    gravitySwitch = {};\n    gravityStrength = {};\n    gravityAngleOffset = {}\n}};\n",
                     g != 0, num(g == 0 ? 9.8 : g), num(offset_deg));
  for (const Plane& p : scene.planes)
    out += fmt::format(
        "Scene.addPlane {{\n    geomID := {};\n    body := 0;\n    pos := {};\n    angle := {};\n    killer := {};\n"
        "    collideSet := {}\n}};\n",
        p.id, vec(p.pos_m), num(p.angle_rad), p.killer, p.collide_set);
  for (const Geom& geom : scene.geoms) {
    switch (geom.kind) {
      case ShapeKind::Box:
        out += fmt::format("Scene.addBox {{\n    size := {};\n", vec(geom.size_m));
        break;
      case ShapeKind::Circle:
        out += fmt::format("Scene.addCircle {{\n    radius := {};\n", num(geom.radius_m));
        break;
      case ShapeKind::Polygon: {
        out += "Scene.addPolygon {\n    surfaces := [";
        for (std::size_t l = 0; l < geom.loops_m.size(); ++l) {
          out += l ? ", [" : "[";
          for (std::size_t i = 0; i < geom.loops_m[l].size(); ++i) {
            if (i) out += ", ";
            out += vec(geom.loops_m[l][i]);
          }
          out += "]";
        }
        out += "];\n";
        break;
      }
    }
    geom_fields(out, geom);
    out += "\n};\n";
  }
  for (const Hinge& h : scene.hinges)
    out += fmt::format(
        "Scene.addHinge {{\n    geom0 := {};\n    geom1 := {};\n    geom0pos := {};\n    geom1pos := {};\n"
        "    motor := {};\n    motorSpeed := {};\n    ccw := {};\n    motorTorque := {};\n    impulseLimit := {};\n"
        "    autoBrake := {}\n}};\n",
        h.geom0, h.geom1, vec(h.anchor0_m), vec(h.anchor1_m), h.motor, num(std::fabs(h.motor_speed_rad_s)),
        h.motor_speed_rad_s > 0, num(h.motor_torque_nm), num(h.impulse_limit), h.auto_brake);
  for (const FixJoint& j : scene.fixjoints)
    out += fmt::format("Scene.addFixjoint {{\n    geom0 := {};\n    geom1 := {};\n    geom0pos := {};\n    geom1pos := {}\n}};\n",
                       j.geom0, j.geom1, vec(j.anchor0_m), vec(j.anchor1_m));
  return out;
}

}  // namespace mechfab
