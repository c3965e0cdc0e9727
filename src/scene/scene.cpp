// Small geometric helpers over the scene model.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "mechfab/read_scene.hpp"
#include "mechfab/scene.hpp"

namespace mechfab {

std::string to_string(const SourceLocation& location) {
  if (location.file.empty()) return {};
  if (location.line <= 0) return location.file;
  if (location.column <= 0) return fmt::format("{}:{}", location.file, location.line);
  return fmt::format("{}:{}:{}", location.file, location.line, location.column);
}

std::string to_string(const Error& error) {
  const std::string where = to_string(error.location);
  return where.empty() ? error.message : fmt::format("{}: {}", where, error.message);
}

double signed_area(const Loop& loop) {
  double a = 0.0;
  for (std::size_t i = 0, n = loop.size(); i < n; ++i) {
    const Vec2 p = loop[i], q = loop[(i + 1) % n];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * a;
}

std::vector<Loop> local_outline(const Geom& geom, int circle_segments) {
  switch (geom.kind) {
    case ShapeKind::Box: {
      const double hx = 0.5 * geom.size_m.x, hy = 0.5 * geom.size_m.y;
      return {Loop{{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}}};
    }
    case ShapeKind::Circle: {
      Loop l;
      const int n = std::max(circle_segments, 3);
      l.reserve(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) {
        const double a = 2.0 * std::numbers::pi * i / n;
        l.push_back({geom.radius_m * std::cos(a), geom.radius_m * std::sin(a)});
      }
      return {std::move(l)};
    }
    case ShapeKind::Polygon:
      return geom.loops_m;
  }
  return {};
}

Box2 world_bounds(const Geom& geom) {
  Box2 b;
  if (geom.kind == ShapeKind::Circle) {
    b.min = {geom.pos_m.x - geom.radius_m, geom.pos_m.y - geom.radius_m};
    b.max = {geom.pos_m.x + geom.radius_m, geom.pos_m.y + geom.radius_m};
    return b;
  }
  const double c = std::cos(geom.angle_rad), s = std::sin(geom.angle_rad);
  for (const Loop& loop : local_outline(geom)) {
    for (const Vec2& p : loop) {
      const Vec2 w{geom.pos_m.x + c * p.x - s * p.y, geom.pos_m.y + s * p.x + c * p.y};
      b.min = {std::min(b.min.x, w.x), std::min(b.min.y, w.y)};
      b.max = {std::max(b.max.x, w.x), std::max(b.max.y, w.y)};
    }
  }
  return b;
}

bool is_excluded(const Scene& scene, GeomId id) {
  return std::find(scene.excluded.begin(), scene.excluded.end(), id) != scene.excluded.end();
}

bool is_background(const Scene& scene, GeomId id) {
  if (id == 0) return true;
  const auto it = std::find_if(scene.geoms.begin(), scene.geoms.end(), [&](const Geom& g) { return g.id == id; });
  return it == scene.geoms.end() || is_background(*it);
}

}  // namespace mechfab
