// Scene validation: what the later stages may assume about a scene.
//
// Bounds are generous on purpose (a 100 km scene is absurd, a 1 µm one too): they exist to
// keep non-finite or overflowing numbers out of the simulation and the geometry, not to
// judge taste.
#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <unordered_map>

#include <fmt/format.h>

#include "mechfab/polygon.hpp"
#include "mechfab/read_scene.hpp"

namespace mechfab {
namespace {

constexpr double kMaxCoordM = 1.0e5;   // 100 km
constexpr double kMinSizeM = 1.0e-6;   // 1 µm
constexpr double kMaxAbsAngle = 1.0e6;

std::unexpected<Error> bad(const SourceLocation& where, std::string message) {
  return std::unexpected(Error{ErrorCode::BadInput, std::move(message), where});
}

bool finite_in(double v, double limit) { return std::isfinite(v) && std::fabs(v) <= limit; }

Result<void> validate_outline(const Geom& g) {
  const SourceLocation& at = g.location;
  if (g.loops_m.empty()) return bad(at, fmt::format("polygon {} has no outline", g.id));
  for (std::size_t l = 0; l < g.loops_m.size(); ++l) {
    const Loop& loop = g.loops_m[l];
    if (loop.size() < 3)
      return bad(at, fmt::format("polygon {}: loop {} has {} vertices, at least 3 are needed", g.id, l, loop.size()));
    for (const Vec2& p : loop)
      if (!finite_in(p.x, kMaxCoordM) || !finite_in(p.y, kMaxCoordM))
        return bad(at, fmt::format("polygon {}: vertex ({}, {}) is not a finite coordinate within {} m", g.id, p.x,
                                   p.y, kMaxCoordM));
    for (std::size_t i = 0; i < loop.size(); ++i)
      if (loop[i] == loop[(i + 1) % loop.size()])
        return bad(at, fmt::format("polygon {}: loop {} repeats vertex {} (a zero-length edge)", g.id, l, i));
  }
  Box2 b;
  for (const Vec2& p : g.loops_m.front()) {
    b.min = {std::min(b.min.x, p.x), std::min(b.min.y, p.y)};
    b.max = {std::max(b.max.x, p.x), std::max(b.max.y, p.y)};
  }
  const double size = std::max(b.width(), b.height());
  if (std::fabs(signed_area(g.loops_m.front())) <= 1e-9 * size * size || size < kMinSizeM)
    return bad(at, fmt::format("polygon {} has zero area (a degenerate outline)", g.id));
  if (auto why = find_crossing(g.loops_m))
    return bad(at, fmt::format("polygon {} is self-intersecting: {}", g.id, *why));
  for (std::size_t l = 1; l < g.loops_m.size(); ++l)
    for (const Vec2& p : g.loops_m[l])
      if (locate_point(p, g.loops_m.front(), 1e-9 * size) < 0)
        return bad(at, fmt::format("polygon {}: hole {} lies outside the outer loop", g.id, l));
  return {};
}

Result<void> validate_geom(const Geom& g) {
  const SourceLocation& at = g.location;
  if (!finite_in(g.pos_m.x, kMaxCoordM) || !finite_in(g.pos_m.y, kMaxCoordM))
    return bad(at, fmt::format("geom {}: position ({}, {}) is not finite or beyond {} m", g.id, g.pos_m.x, g.pos_m.y,
                               kMaxCoordM));
  if (!finite_in(g.angle_rad, kMaxAbsAngle)) return bad(at, fmt::format("geom {}: angle {} is not usable", g.id, g.angle_rad));
  if (!std::isfinite(g.density_kg_m2) || g.density_kg_m2 < 0 || g.density_kg_m2 > 1e6)
    return bad(at, fmt::format("geom {}: density {} is not a usable value", g.id, g.density_kg_m2));
  if (std::isnan(g.friction) || g.friction < 0)  // Algodoo allows +inf ("infinite friction")
    return bad(at, fmt::format("geom {}: friction {} is not a usable value", g.id, g.friction));
  if (!std::isfinite(g.restitution) || g.restitution < 0 || g.restitution > 1e6)
    return bad(at, fmt::format("geom {}: restitution {} is not a usable value", g.id, g.restitution));
  for (double c : g.color)
    if (!std::isfinite(c)) return bad(at, fmt::format("geom {}: colour is not finite", g.id));
  switch (g.kind) {
    case ShapeKind::Box:
      if (!finite_in(g.size_m.x, kMaxCoordM) || !finite_in(g.size_m.y, kMaxCoordM) || g.size_m.x < kMinSizeM ||
          g.size_m.y < kMinSizeM)
        return bad(at, fmt::format("box {}: size [{}, {}] must be finite and between {} m and {} m", g.id, g.size_m.x,
                                   g.size_m.y, kMinSizeM, kMaxCoordM));
      return {};
    case ShapeKind::Circle:
      if (!finite_in(g.radius_m, kMaxCoordM) || g.radius_m < kMinSizeM)
        return bad(at, fmt::format("circle {}: radius {} must be finite and between {} m and {} m", g.id, g.radius_m,
                                   kMinSizeM, kMaxCoordM));
      return {};
    case ShapeKind::Polygon:
      return validate_outline(g);
  }
  return {};
}

template <class Joint>
Result<void> validate_ends(const Joint& j, const std::set<GeomId>& ids, std::string_view what) {
  for (const GeomId id : {j.geom0, j.geom1})
    if (id != kBackgroundGeom && !ids.contains(id))
      return bad(j.location, fmt::format("{} names geom {}, which is not in the scene", what, id));
  if (j.geom0 == j.geom1)
    return bad(j.location, fmt::format("{} joins geom {} to itself", what, j.geom0));
  for (const Vec2 p : {j.anchor0_m, j.anchor1_m})
    if (!finite_in(p.x, kMaxCoordM) || !finite_in(p.y, kMaxCoordM))
      return bad(j.location, fmt::format("{} anchor ({}, {}) is not finite or beyond {} m", what, p.x, p.y, kMaxCoordM));
  return {};
}

}  // namespace

Result<void> validate_scene(const Scene& scene) {
  if (!finite_in(scene.gravity_m_s2.x, 1e4) || !finite_in(scene.gravity_m_s2.y, 1e4))
    return bad({}, fmt::format("gravity ({}, {}) m/s² is not usable", scene.gravity_m_s2.x, scene.gravity_m_s2.y));
  std::set<GeomId> ids;
  for (const Geom& g : scene.geoms) {
    if (!ids.insert(g.id).second) return bad(g.location, fmt::format("duplicate geomID {}", g.id));
    if (auto r = validate_geom(g); !r) return r;
  }
  for (const Hinge& h : scene.hinges) {
    if (auto r = validate_ends(h, ids, "hinge"); !r) return r;
    if (!std::isfinite(h.motor_speed_rad_s) || std::fabs(h.motor_speed_rad_s) > 1e4)
      return bad(h.location, fmt::format("hinge motor speed {} rad/s is not usable", h.motor_speed_rad_s));
    if (std::isnan(h.motor_torque_nm) || h.motor_torque_nm < 0)
      return bad(h.location, fmt::format("hinge motor torque {} N·m is not usable", h.motor_torque_nm));
    if (std::isnan(h.impulse_limit) || h.impulse_limit < 0)
      return bad(h.location, fmt::format("hinge impulse limit {} is not usable", h.impulse_limit));
  }
  for (const FixJoint& j : scene.fixjoints)
    if (auto r = validate_ends(j, ids, "fixjoint"); !r) return r;
  for (const GeomId id : scene.excluded)
    if (!ids.contains(id)) return bad({}, fmt::format("excluded geom {} is not in the scene", id));
  return {};
}

}  // namespace mechfab
