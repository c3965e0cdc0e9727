// Outline checks: crossings and point location, in plain double arithmetic.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <fmt/format.h>

#include "mechfab/polygon.hpp"

namespace mechfab {
namespace {

double cross(Vec2 o, Vec2 a, Vec2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }
double dot(Vec2 o, Vec2 a, Vec2 b) { return (a.x - o.x) * (b.x - o.x) + (a.y - o.y) * (b.y - o.y); }

// Edges [a,b] and [c,d] cross at a point interior to both, or overlap along a length.
// Touching (a shared end point, an end point lying on the other edge) is not a crossing.
bool segments_cross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  if (d1 == 0 && d2 == 0) {  // collinear: overlap of the projections onto [a,b]
    const double len2 = dot(a, b, b);
    if (len2 == 0) return false;
    const double t0 = dot(a, b, c) / len2, t1 = dot(a, b, d) / len2;
    const double lo = std::max(0.0, std::min(t0, t1)), hi = std::min(1.0, std::max(t0, t1));
    return hi - lo > 1e-12;
  }
  return false;
}

struct Edge {
  std::size_t loop, index;
  Vec2 a, b;
};

}  // namespace

std::optional<std::string> find_crossing(const std::vector<Loop>& loops) {
  std::vector<Edge> edges;
  Box2 box;
  for (std::size_t l = 0; l < loops.size(); ++l) {
    for (std::size_t i = 0, n = loops[l].size(); i < n; ++i) {
      const Vec2 a = loops[l][i], b = loops[l][(i + 1) % n];
      edges.push_back({l, i, a, b});
      box.min = {std::min(box.min.x, a.x), std::min(box.min.y, a.y)};
      box.max = {std::max(box.max.x, a.x), std::max(box.max.y, a.y)};
    }
  }
  if (edges.empty()) return std::nullopt;
  const double w = std::max(box.width(), 1e-300), h = std::max(box.height(), 1e-300);
  const int cells = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(edges.size()))), 1, 1024);
  const double cw = w / cells, ch = h / cells;
  // Clamped in floating point first: a huge or non-finite coordinate must not overflow the cast.
  auto cell_of = [&](double v, double lo, double size) {
    const double t = (v - lo) / size;
    return t >= 0 ? static_cast<int>(std::min(t, static_cast<double>(cells - 1))) : 0;
  };
  std::unordered_map<long long, std::vector<std::size_t>> grid;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const Edge& E = edges[e];
    const int x0 = cell_of(std::min(E.a.x, E.b.x), box.min.x, cw), x1 = cell_of(std::max(E.a.x, E.b.x), box.min.x, cw);
    const int y0 = cell_of(std::min(E.a.y, E.b.y), box.min.y, ch), y1 = cell_of(std::max(E.a.y, E.b.y), box.min.y, ch);
    for (int x = x0; x <= x1; ++x)
      for (int y = y0; y <= y1; ++y) grid[static_cast<long long>(x) * 4096 + y].push_back(e);
  }
  std::optional<std::pair<std::size_t, std::size_t>> first;  // smallest pair: deterministic message
  for (const auto& cell : grid) {
    const auto& list = cell.second;
    for (std::size_t i = 0; i < list.size(); ++i) {
      for (std::size_t j = i + 1; j < list.size(); ++j) {
        const std::size_t pe = std::min(list[i], list[j]), qe = std::max(list[i], list[j]);
        if (first && std::pair(pe, qe) >= *first) continue;
        if (segments_cross(edges[pe].a, edges[pe].b, edges[qe].a, edges[qe].b)) first = std::pair(pe, qe);
      }
    }
  }
  if (!first) return std::nullopt;
  const Edge& p = edges[first->first];
  const Edge& q = edges[first->second];
  return p.loop == q.loop ? fmt::format("edges {} and {} of loop {} cross", p.index, q.index, p.loop)
                          : fmt::format("loop {} edge {} crosses loop {} edge {}", p.loop, p.index, q.loop, q.index);
}

int locate_point(Vec2 p, const Loop& loop, double tolerance) {
  bool inside = false;
  for (std::size_t i = 0, n = loop.size(), j = n - 1; i < n; j = i++) {
    const Vec2 a = loop[i], b = loop[j];
    const double len2 = dot(a, b, b);
    const double t = len2 > 0 ? std::clamp(dot(a, b, p) / len2, 0.0, 1.0) : 0.0;
    const double dx = a.x + t * (b.x - a.x) - p.x, dy = a.y + t * (b.y - a.y) - p.y;
    if (dx * dx + dy * dy <= tolerance * tolerance) return 0;
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) inside = !inside;
  }
  return inside ? 1 : -1;
}

}  // namespace mechfab
