// Convex decomposition for the physics engine: ear-clipping triangulation (holes joined to
// the outer loop by bridges) followed by greedy merging of neighbouring pieces while the
// union stays convex and small (Hertel–Mehlhorn). Box2D needs convex pieces of at most 8
// vertices; the part's exact outline is kept elsewhere, this is for collisions only.
//
// Rejected alternative: slab (trapezoid) decomposition with Clipper is simpler but gives
// thousands of pieces for a gear, which slows every simulation step.
#include <algorithm>
#include <cmath>
#include <limits>

#include "mechfab/polygon.hpp"

namespace mechfab {
namespace {

double cross(Vec2 o, Vec2 a, Vec2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

bool in_triangle(Vec2 p, Vec2 a, Vec2 b, Vec2 c) {
  // Inclusive of the boundary: a vertex on an ear's edge blocks it (bridges duplicate vertices).
  return cross(a, b, p) >= 0 && cross(b, c, p) >= 0 && cross(c, a, p) >= 0;
}

// Joins each hole (CW) into the outer loop (CCW) through a bridge from the hole's rightmost
// vertex to a visible outer vertex, giving one weakly simple loop.
Loop join_holes(Loop outer, std::vector<Loop> holes) {
  std::sort(holes.begin(), holes.end(), [](const Loop& a, const Loop& b) {
    auto mx = [](const Loop& l) {
      double m = -std::numeric_limits<double>::infinity();
      for (const Vec2& p : l) m = std::max(m, p.x);
      return m;
    };
    return mx(a) > mx(b);
  });
  for (const Loop& hole : holes) {
    if (hole.size() < 3) continue;
    std::size_t hi = 0;
    for (std::size_t i = 1; i < hole.size(); ++i)
      if (hole[i].x > hole[hi].x || (hole[i].x == hole[hi].x && hole[i].y < hole[hi].y)) hi = i;
    const Vec2 m = hole[hi];
    // Nearest intersection of the ray m + t(1, 0) with the outer loop.
    double best_t = std::numeric_limits<double>::infinity();
    std::size_t edge = 0;
    for (std::size_t i = 0, n = outer.size(); i < n; ++i) {
      const Vec2 a = outer[i], b = outer[(i + 1) % n];
      if ((a.y > m.y) == (b.y > m.y) && !(a.y == m.y && b.y == m.y)) continue;
      if (a.y == b.y) continue;
      const double t = a.x + (m.y - a.y) * (b.x - a.x) / (b.y - a.y) - m.x;
      if (t >= 0 && t < best_t) {
        best_t = t;
        edge = i;
      }
    }
    if (!std::isfinite(best_t)) continue;  // not inside: nothing sensible to join
    const Vec2 hit{m.x + best_t, m.y};
    const std::size_t n = outer.size();
    std::size_t cand = outer[edge].x > outer[(edge + 1) % n].x ? edge : (edge + 1) % n;
    // A reflex outer vertex inside the triangle (m, hit, cand) may block the view: take the
    // one with the smallest angle to the ray.
    double best_angle = std::numeric_limits<double>::infinity();
    const Vec2 c = outer[cand];
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 p = outer[i];
      if (i == cand) continue;
      const Vec2 prev = outer[(i + n - 1) % n], next = outer[(i + 1) % n];
      if (cross(prev, p, next) > 0) continue;  // convex vertices cannot block
      const bool inside = c.y >= m.y ? in_triangle(p, m, hit, c) : in_triangle(p, m, c, hit);
      if (!inside) continue;
      const double angle = std::atan2(std::fabs(p.y - m.y), p.x - m.x);
      if (angle < best_angle) {
        best_angle = angle;
        cand = i;
      }
    }
    Loop merged;
    merged.reserve(outer.size() + hole.size() + 2);
    for (std::size_t i = 0; i <= cand; ++i) merged.push_back(outer[i]);
    for (std::size_t k = 0; k <= hole.size(); ++k) merged.push_back(hole[(hi + k) % hole.size()]);
    for (std::size_t i = cand; i < n; ++i) merged.push_back(outer[i]);
    outer = std::move(merged);
  }
  return outer;
}

// Ear clipping that cuts the ear with the shortest new edge first: the triangles stay
// compact, so the convex pieces merged from them are too. The first-ear rule fanned long
// thin triangles across a gear from one vertex, and their bounds overlapped every tooth of
// the gear meshing with it (Box2D made a pair of each such overlap). Only the two neighbours
// of a clipped ear change their status (Eberly, "Triangulation by ear clipping").
std::vector<std::array<Vec2, 3>> ear_clip(Loop loop) {
  std::vector<std::array<Vec2, 3>> out;
  const std::size_t n0 = loop.size();
  if (n0 < 3) return out;
  std::vector<std::size_t> prev(n0), next(n0);
  for (std::size_t i = 0; i < n0; ++i) {
    prev[i] = (i + n0 - 1) % n0;
    next[i] = (i + 1) % n0;
  }
  std::vector<char> ear(n0, 0);
  std::vector<double> score(n0, 0.0);
  auto update = [&](std::size_t k) {
    const Vec2 a = loop[prev[k]], b = loop[k], c = loop[next[k]];
    ear[k] = 0;
    if (cross(a, b, c) <= 0) return;
    for (std::size_t j = next[next[k]]; j != prev[k]; j = next[j]) {
      const Vec2 p = loop[j];
      if (p == a || p == b || p == c) continue;  // bridge duplicates
      if (in_triangle(p, a, b, c)) return;
    }
    ear[k] = 1;
    score[k] = (a.x - c.x) * (a.x - c.x) + (a.y - c.y) * (a.y - c.y);
  };
  for (std::size_t i = 0; i < n0; ++i) update(i);
  std::size_t left = n0, start = 0;
  auto remove = [&](std::size_t k) {
    next[prev[k]] = next[k];
    prev[next[k]] = prev[k];
    start = next[k];
    --left;
  };
  while (left > 3) {
    std::size_t best = n0, fallback = start;
    double best_score = std::numeric_limits<double>::infinity();
    double fallback_cross = -std::numeric_limits<double>::infinity();
    std::size_t k = start;
    for (std::size_t m = 0; m < left; ++m, k = next[k]) {
      if (ear[k] && score[k] < best_score) {
        best_score = score[k];
        best = k;
      }
      const double cr = cross(loop[prev[k]], loop[k], loop[next[k]]);
      if (cr > fallback_cross) {
        fallback_cross = cr;
        fallback = k;
      }
    }
    // A degenerate remainder has no ear: cut the most convex corner to make progress.
    const std::size_t cut = best != n0 ? best : fallback;
    const std::size_t a = prev[cut], c = next[cut];
    if (best != n0 || cross(loop[a], loop[cut], loop[c]) > 0) out.push_back({loop[a], loop[cut], loop[c]});
    remove(cut);
    update(a);
    update(c);
  }
  const std::size_t a = start, b = next[a], c = next[b];
  if (cross(loop[a], loop[b], loop[c]) > 0) out.push_back({loop[a], loop[b], loop[c]});
  return out;
}

bool convex(const Loop& l) {
  for (std::size_t i = 0, n = l.size(); i < n; ++i)
    if (cross(l[i], l[(i + 1) % n], l[(i + 2) % n]) < 0) return false;
  return true;
}

// Merges b into a across a shared edge (a[i], a[i+1]) == (b[j+1], b[j]); empty if none.
Loop merge(const Loop& a, const Loop& b) {
  for (std::size_t i = 0, n = a.size(); i < n; ++i) {
    const Vec2 p = a[i], q = a[(i + 1) % n];
    for (std::size_t j = 0, m = b.size(); j < m; ++j) {
      if (!(b[j] == q && b[(j + 1) % m] == p)) continue;
      Loop out;
      for (std::size_t k = 0; k <= i; ++k) out.push_back(a[k]);
      for (std::size_t k = 2; k < m; ++k) out.push_back(b[(j + k) % m]);
      for (std::size_t k = i + 1; k < n; ++k) out.push_back(a[k]);
      return out;
    }
  }
  return {};
}

}  // namespace

std::vector<Loop> convex_decomposition(const std::vector<Loop>& loops, std::size_t max_vertices) {
  if (loops.empty() || loops.front().size() < 3) return {};
  Loop outer = loops.front();
  if (signed_area(outer) < 0) std::reverse(outer.begin(), outer.end());
  std::vector<Loop> holes(loops.begin() + 1, loops.end());
  for (Loop& h : holes)
    if (signed_area(h) > 0) std::reverse(h.begin(), h.end());
  std::vector<Loop> pieces;
  for (const auto& t : ear_clip(join_holes(std::move(outer), std::move(holes)))) pieces.push_back({t[0], t[1], t[2]});
  // Greedy merging, repeated until nothing merges.
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      for (std::size_t j = i + 1; j < pieces.size(); ++j) {
        if (pieces[i].size() + pieces[j].size() - 2 > max_vertices) continue;
        Loop m = merge(pieces[i], pieces[j]);
        if (m.empty() || !convex(m)) continue;
        pieces[i] = std::move(m);
        pieces.erase(pieces.begin() + static_cast<long>(j));
        changed = true;
        --j;
      }
    }
  }
  return pieces;
}

}  // namespace mechfab
