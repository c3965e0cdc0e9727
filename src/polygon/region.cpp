// Poses and region helpers that need no clipper.
#include <algorithm>
#include <limits>
#include <cmath>
#include <numbers>

#include "mechfab/polygon.hpp"

namespace mechfab {

Vec2 apply(const Pose2& pose, Vec2 p) {
  const double c = std::cos(pose.angle_rad), s = std::sin(pose.angle_rad);
  return {pose.x_m + c * p.x - s * p.y, pose.y_m + s * p.x + c * p.y};
}

Pose2 compose(const Pose2& a, const Pose2& b) {
  const Vec2 t = apply(a, {b.x_m, b.y_m});
  return {t.x, t.y, a.angle_rad + b.angle_rad};
}

Pose2 inverse(const Pose2& pose) {
  const double c = std::cos(pose.angle_rad), s = std::sin(pose.angle_rad);
  return {-(c * pose.x_m + s * pose.y_m), -(-s * pose.x_m + c * pose.y_m), -pose.angle_rad};
}

Pose2 scaled(Pose2 pose, double k) {
  pose.x_m *= k;
  pose.y_m *= k;
  return pose;
}

Region scaled_outline(const Geom& geom, double k, int circle_segments) {
  Region out;
  for (Loop loop : local_outline(geom, circle_segments)) {
    for (Vec2& p : loop) p = {p.x * k, p.y * k};
    out.push_back(std::move(loop));
  }
  return union_of({out});
}

Region transformed(const Region& region, const Pose2& pose) {
  Region out = region;
  const double c = std::cos(pose.angle_rad), s = std::sin(pose.angle_rad);
  for (Loop& l : out)
    for (Vec2& p : l) p = {pose.x_m + c * p.x - s * p.y, pose.y_m + s * p.x + c * p.y};
  return out;
}

double region_area(const Region& region) {
  double a = 0;
  for (const Loop& l : region) a += signed_area(l);
  return a;
}

Region without_specks(const Region& region, double min_area_mm2) {
  Region out;
  out.reserve(region.size());
  for (const Loop& l : region)
    if (std::fabs(signed_area(l)) >= min_area_mm2) out.push_back(l);
  return out;
}

Box2 bounds(const Region& region) {
  Box2 b;
  for (const Loop& l : region)
    for (const Vec2& p : l) {
      b.min = {std::min(b.min.x, p.x), std::min(b.min.y, p.y)};
      b.max = {std::max(b.max.x, p.x), std::max(b.max.y, p.y)};
    }
  return b;
}

bool regions_meet(const Region& a, const Region& b, double grow, double min_area) {
  const Box2 ba = bounds(a), bb = bounds(b);
  if (ba.max.x + grow < bb.min.x || bb.max.x + grow < ba.min.x || ba.max.y + grow < bb.min.y ||
      bb.max.y + grow < ba.min.y)
    return false;
  return region_area(intersection(grow > 0 ? offset(a, grow, 1e-3) : a, b)) > min_area;
}

double radius_of(const Region& region) {
  double m = 0.0;
  for (const Loop& l : region)
    for (const Vec2& p : l) m = std::max(m, std::hypot(p.x, p.y));
  return m;
}

Loop circle(Vec2 centre, double radius, int segments, Turn turn) {
  Loop l;
  l.reserve(static_cast<std::size_t>(std::max(segments, 0)));
  const double rr = radius / std::cos(std::numbers::pi / segments);
  for (int k = 0; k < segments; ++k) {
    const double step = 2.0 * std::numbers::pi * k / segments, a = turn == Turn::Cw ? -step : step;
    l.push_back({centre.x + rr * std::cos(a), centre.y + rr * std::sin(a)});
  }
  return on_grid(l);
}

bool inside_region(Vec2 q, const Region& region) {
  int winding = 0;
  for (const Loop& l : region)
    for (std::size_t k = 0, n = l.size(); k < n; ++k) winding += winding_step(q, l[k], l[(k + 1) % n]);
  return winding != 0;
}

bool regions_meet(const Region& a, const Region& b) {
  const Box2 ba = bounds(a), bb = bounds(b);
  if (ba.max.x < bb.min.x || bb.max.x < ba.min.x || ba.max.y < bb.min.y || bb.max.y < ba.min.y) return false;
  auto side = [](Vec2 p, Vec2 q, Vec2 r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
  for (const Loop& la : a)
    for (std::size_t i = 0, n = la.size(); i < n; ++i) {
      const Vec2 p = la[i], q = la[(i + 1) % n];
      const double x0 = std::min(p.x, q.x), x1 = std::max(p.x, q.x), y0 = std::min(p.y, q.y), y1 = std::max(p.y, q.y);
      if (x1 < bb.min.x || x0 > bb.max.x || y1 < bb.min.y || y0 > bb.max.y) continue;
      for (const Loop& lb : b)
        for (std::size_t j = 0, m = lb.size(); j < m; ++j) {
          const Vec2 r = lb[j], s = lb[(j + 1) % m];
          if (std::max(r.x, s.x) < x0 || std::min(r.x, s.x) > x1 || std::max(r.y, s.y) < y0 || std::min(r.y, s.y) > y1)
            continue;
          // Apart only when one segment lies strictly on one side of the other's line.
          const double d1 = side(p, q, r), d2 = side(p, q, s), d3 = side(r, s, p), d4 = side(r, s, q);
          if (!(d1 * d2 > 0.0 || d3 * d4 > 0.0)) return true;
        }
    }
  // No boundaries meet: each loop of one lies wholly inside or outside the other.
  for (const auto& [x, y] : {std::pair{&a, &b}, std::pair{&b, &a}})
    for (const Loop& l : *x)
      if (!l.empty() && inside_region(l.front(), *y)) return true;
  return false;
}

bool is_convex(const Loop& l) {
  const std::size_t n = l.size();
  if (n < 3) return false;
  double twice_area = 0.0;
  for (std::size_t k = 0; k < n; ++k) twice_area += l[k].x * l[(k + 1) % n].y - l[(k + 1) % n].x * l[k].y;
  if (!(twice_area > 0.0)) return false;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = l[k], b = l[(k + 1) % n], c = l[(k + 2) % n];
    const double ux = b.x - a.x, uy = b.y - a.y, vx = c.x - b.x, vy = c.y - b.y;
    if (ux * vy - uy * vx < -1e-12 * std::sqrt((ux * ux + uy * uy) * (vx * vx + vy * vy))) return false;
  }
  return true;
}

// Sutherland-Hodgman: a concave subject leaves edges of zero area, never a wrong area.
double clipped_area(const Loop& subject, const Loop& b) {
  std::vector<Vec2> poly(subject.begin(), subject.end()), next;
  for (std::size_t j = 0, m = b.size(); j < m && !poly.empty(); ++j) {
    const Vec2 r = b[j], s = b[(j + 1) % m];
    auto side = [&](Vec2 p) { return (s.x - r.x) * (p.y - r.y) - (s.y - r.y) * (p.x - r.x); };  // > 0: inside
    next.clear();
    for (std::size_t i = 0, n = poly.size(); i < n; ++i) {
      const Vec2 p = poly[i], q = poly[(i + 1) % n];
      const double dp = side(p), dq = side(q);
      if (dp >= 0.0) next.push_back(p);
      if ((dp >= 0.0) != (dq >= 0.0)) {
        const double t = dp / (dp - dq);
        next.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
      }
    }
    poly.swap(next);
  }
  double twice = 0.0;
  for (std::size_t k = 0, n = poly.size(); k < n; ++k)
    twice += poly[k].x * poly[(k + 1) % n].y - poly[(k + 1) % n].x * poly[k].y;
  return std::fabs(0.5 * twice);
}

}  // namespace mechfab

namespace mechfab {
namespace {

// Squared: a nearest edge is found without a square root per edge.
double segment_distance2(Vec2 p, Vec2 a, Vec2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  const double t = len2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
  const double ex = a.x + t * dx - p.x, ey = a.y + t * dy - p.y;
  return ex * ex + ey * ey;
}
double segment_distance(Vec2 p, Vec2 a, Vec2 b) { return std::sqrt(segment_distance2(p, a, b)); }

void douglas_peucker(const Loop& l, std::size_t i, std::size_t j, double tol, std::vector<bool>& keep) {
  // Iterative on an explicit stack: outlines of 10 000 vertices must not recurse that deep.
  std::vector<std::pair<std::size_t, std::size_t>> stack{{i, j}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    double worst = -1;
    std::size_t at = a;
    for (std::size_t k = a + 1; k < b; ++k) {
      const double d = segment_distance(l[k], l[a], l[b % l.size()]);
      if (d > worst) {
        worst = d;
        at = k;
      }
    }
    if (worst > tol) {
      keep[at] = true;
      stack.push_back({a, at});
      stack.push_back({at, b});
    }
  }
}

}  // namespace

Loop simplified(const Loop& loop, double tolerance) {
  const std::size_t n = loop.size();
  if (n <= 4) return loop;
  // Split the closed loop at vertex 0 and the vertex farthest from it.
  std::size_t far = 0;
  double best = -1;
  for (std::size_t k = 1; k < n; ++k) {
    const double d = std::hypot(loop[k].x - loop[0].x, loop[k].y - loop[0].y);
    if (d > best) {
      best = d;
      far = k;
    }
  }
  std::vector<bool> keep(n, false);
  keep[0] = keep[far] = true;
  douglas_peucker(loop, 0, far, tolerance, keep);
  douglas_peucker(loop, far, n, tolerance, keep);
  Loop out;
  for (std::size_t k = 0; k < n; ++k)
    if (keep[k]) out.push_back(loop[k]);
  return out.size() >= 3 ? out : loop;
}

namespace {

// One Sutherland–Hodgman pass: keep the side where `inside` holds.
template <class Inside, class Cross>
Loop clip_pass(const Loop& in, Inside inside, Cross cross) {
  Loop out;
  const std::size_t n = in.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = in[i], b = in[(i + 1) % n];
    const bool ia = inside(a), ib = inside(b);
    if (ia) out.push_back(a);
    if (ia != ib) out.push_back(cross(a, b));
  }
  return out;
}

}  // namespace

Region clipped_to_box(const Region& region, const Box2& box) {
  // A region with holes is cut exactly: clipped loop by loop, a hole's clipped copy runs
  // along the box's edges, and a union of many such copies (a ring gear's sweep around the
  // pinion inside it) came out as one filled loop, carving the whole pinion away.
  if (region.size() > 1)
    return intersection(region, {{box.min, {box.max.x, box.min.y}, box.max, {box.min.x, box.max.y}}});
  Region out;
  for (const Loop& l : region) {
    Loop c = l;
    auto at_x = [](double x) {
      return [x](Vec2 a, Vec2 b) { return Vec2{x, a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x)}; };
    };
    auto at_y = [](double y) {
      return [y](Vec2 a, Vec2 b) { return Vec2{a.x + (b.x - a.x) * (y - a.y) / (b.y - a.y), y}; };
    };
    c = clip_pass(c, [&](Vec2 p) { return p.x >= box.min.x; }, at_x(box.min.x));
    if (c.size() >= 3) c = clip_pass(c, [&](Vec2 p) { return p.x <= box.max.x; }, at_x(box.max.x));
    if (c.size() >= 3) c = clip_pass(c, [&](Vec2 p) { return p.y >= box.min.y; }, at_y(box.min.y));
    if (c.size() >= 3) c = clip_pass(c, [&](Vec2 p) { return p.y <= box.max.y; }, at_y(box.max.y));
    if (c.size() >= 3) out.push_back(std::move(c));
  }
  return out;
}

std::vector<Region> region_pieces(const Region& r) {
  std::vector<Region> out;
  std::vector<const Loop*> holes;
  for (const Loop& l : r) {
    if (region_area({l}) > 0.0) out.push_back({l});
    else holes.push_back(&l);
  }
  for (const Loop* h : holes) {
    // The smallest outer loop around the hole owns it.
    Region* owner = nullptr;
    double best = 1e300;
    for (Region& o : out)
      if (inside_region(h->front(), {o.front()}) && region_area({o.front()}) < best) best = region_area({o.front()}), owner = &o;
    if (owner) owner->push_back(*h);
  }
  return out;
}

bool has_feature_thinner_than(const Region& region, double width, double min_area) {
  if (region.empty() || !(width > 0.0)) return false;
  const double r = 0.5 * width;
  const double arc = 0.01 * r;  // round joins within 1 % of the radius: few vertices
  const Region opened = offset(offset(region, -r, arc), r, arc);
  for (const Region& piece : region_pieces(difference(region, opened)))
    if (region_area(piece) > min_area) return true;
  return false;
}

double thinnest_feature(const Region& region, double cap, double min_area) {
  if (region.empty() || !has_feature_thinner_than(region, cap, min_area)) return cap;
  double lo = 0.0, hi = cap;  // no feature thinner than lo; one thinner than hi
  for (int k = 0; k < 7; ++k) {
    const double mid = 0.5 * (lo + hi);
    (has_feature_thinner_than(region, mid, min_area) ? hi : lo) = mid;
  }
  return lo;
}

double distance_to_region(Vec2 q, const Region& region) {
  if (inside_region(q, region)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (const Loop& l : region)
    for (std::size_t k = 0, n = l.size(); k < n; ++k) best = std::min(best, segment_distance2(q, l[k], l[(k + 1) % n]));
  return std::sqrt(best);
}

double region_gap(const Region& a, const Region& b) {
  if (regions_meet(a, b)) return 0.0;
  double best = std::numeric_limits<double>::infinity();  // squared
  // A vertex, or an edge, whose box is farther than the best so far is passed over.
  auto box_distance2 = [](Vec2 v, double x0, double y0, double x1, double y1) {
    const double dx = std::max({0.0, x0 - v.x, v.x - x1}), dy = std::max({0.0, y0 - v.y, v.y - y1});
    return dx * dx + dy * dy;
  };
  for (const auto& [from, to] : {std::pair{&a, &b}, std::pair{&b, &a}}) {
    const Box2 box = bounds(*to);
    for (const Loop& l : *from)
      for (const Vec2& v : l) {
        if (box_distance2(v, box.min.x, box.min.y, box.max.x, box.max.y) >= best) continue;
        for (const Loop& m : *to)
          for (std::size_t k = 0, n = m.size(); k < n; ++k) {
            const Vec2 p = m[k], q = m[(k + 1) % n];
            if (box_distance2(v, std::min(p.x, q.x), std::min(p.y, q.y), std::max(p.x, q.x), std::max(p.y, q.y)) >= best)
              continue;
            best = std::min(best, segment_distance2(v, p, q));
          }
      }
  }
  return std::sqrt(best);
}

}  // namespace mechfab
