// mechfab scene library: numerics, geometry, gears and the Design model
// (ported from the Python generator this library replaced; operation order
// follows it, so that every float of the bundled files is what it was).
#include "design.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

namespace mechfab::scenes {

// ---------------------------------------------------------------------------
// Python-compatible numerics
// ---------------------------------------------------------------------------

// math.radians: x * (pi / 180).
double radians(double deg) {
  const double deg_to_rad = PI / 180.0;
  return deg * deg_to_rad;
}

// math.degrees: x * (180 / pi).
double degrees(double rad) {
  const double rad_to_deg = 180.0 / PI;
  return rad * rad_to_deg;
}

// math.hypot(x, y): CPython 3.11's vector_norm for two coordinates
// (lossless scaling, Dekker-split squares, compensated sums, one
// differential correction of the square root).
double hypot(double x, double y) {
  const double vec[2] = {std::fabs(x), std::fabs(y)};
  const double max = vec[0] > vec[1] ? vec[0] : vec[1];
  if (std::isinf(max)) {
    return max;
  }
  if (std::isnan(x) || std::isnan(y)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (max == 0.0) {
    return max;
  }
  int max_e = 0;
  std::frexp(max, &max_e);
  if (max_e < -1023) {  // subnormal range: plain scaled sum, as CPython
    double csum = 1.0;
    double frac1 = 0.0;
    for (double v : vec) {
      double t = v / max;
      t = t * t;
      const double oldcsum = csum;
      csum += t;
      frac1 += (oldcsum - csum) + t;
    }
    return max * std::sqrt(csum - 1.0 + frac1);
  }
  const double t27 = 134217729.0;  // 2**27 + 1
  const double scale = std::ldexp(1.0, -max_e);
  double csum = 1.0;
  double frac1 = 0.0;
  double frac2 = 0.0;
  double frac3 = 0.0;
  for (double v : vec) {
    double t = v * scale;
    const double tt = t * t27;
    const double hi = tt - (tt - t);
    const double lo = t - hi;
    t = hi * hi;
    double oldcsum = csum;
    csum += t;
    frac1 += (oldcsum - csum) + t;
    t = 2.0 * hi * lo;
    oldcsum = csum;
    csum += t;
    frac2 += (oldcsum - csum) + t;
    frac3 += lo * lo;
  }
  const double h = std::sqrt(csum - 1.0 + (frac1 + frac2 + frac3));
  const double tt = h * t27;
  const double hi = tt - (tt - h);
  const double lo = h - hi;
  double t = -hi * hi;
  double oldcsum = csum;
  csum += t;
  frac1 += (oldcsum - csum) + t;
  t = -2.0 * hi * lo;
  oldcsum = csum;
  csum += t;
  frac2 += (oldcsum - csum) + t;
  t = -lo * lo;
  oldcsum = csum;
  csum += t;
  frac3 += (oldcsum - csum) + t;
  t = csum - 1.0 + (frac1 + frac2 + frac3);
  return (h + t / (2.0 * h)) / scale;
}

// Python float a % b: fmod, then moved into the sign of b.
double py_mod(double a, double b) {
  double m = std::fmod(a, b);
  if (m != 0.0) {
    if ((b < 0) != (m < 0)) {
      m += b;
    }
  } else {
    m = std::copysign(0.0, b);
  }
  return m;
}

// CPython float_pow for finite operands: negative bases with integer
// exponents go through |x| (negated for odd exponents), then libm pow.
double py_pow(double x, double y) {
  if (y == 0.0) {
    return 1.0;
  }
  bool negate = false;
  if (x < 0.0 && y == std::floor(y)) {
    x = -x;
    negate = std::fmod(std::fabs(y), 2.0) == 1.0;
  }
  if (x == 1.0) {
    return negate ? -1.0 : 1.0;
  }
  const double r = std::pow(x, y);
  return negate ? -r : r;
}

// ---------------------------------------------------------------------------
// Small 2D vector helpers
// ---------------------------------------------------------------------------

P add(P a, P b) { return {a.x + b.x, a.y + b.y}; }
P sub(P a, P b) { return {a.x - b.x, a.y - b.y}; }
P mul(P a, double s) { return {a.x * s, a.y * s}; }
double dot(P a, P b) { return a.x * b.x + a.y * b.y; }
double cross(P a, P b) { return a.x * b.y - a.y * b.x; }
double dist(P a, P b) { return hypot(a.x - b.x, a.y - b.y); }

P rot(P p, double ang) {
  const double c = std::cos(ang);
  const double s = std::sin(ang);
  return {c * p.x - s * p.y, s * p.x + c * p.y};
}

P polar(double r, double ang, P center) {
  return {center.x + r * std::cos(ang), center.y + r * std::sin(ang)};
}

P lerp(P a, P b, double t) { return {a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t}; }

double angle_of(P v) { return std::atan2(v.y, v.x); }

P mirror_x(P p, double x0) { return {2 * x0 - p.x, p.y}; }

P circle_intersection(P c0, double r0, P c1, double r1, bool left) {
  const double d = dist(c0, c1);
  if (d > r0 + r1 || d < std::fabs(r0 - r1) || d == 0) {
    throw std::runtime_error("circles do not intersect");
  }
  const double a = (r0 * r0 - r1 * r1 + d * d) / (2 * d);
  const double h = std::sqrt(std::max(r0 * r0 - a * a, 0.0));
  const P u = mul(sub(c1, c0), 1.0 / d);
  const P base = add(c0, mul(u, a));
  const P n{-u.y, u.x};
  return add(base, mul(n, left ? h : -h));
}

// ---------------------------------------------------------------------------
// Polygon geometry
// ---------------------------------------------------------------------------

namespace {

// Python min(a, b) / max(a, b): the first argument unless the second is
// strictly smaller / larger.
double pmin(double a, double b) { return b < a ? b : a; }
double pmax(double a, double b) { return b > a ? b : a; }

}  // namespace

double loop_area(const Loop& loop) {
  double s = 0.0;
  const size_t n = loop.size();
  for (size_t i = 0; i < n; ++i) {
    const P p0 = loop[i];
    const P p1 = loop[(i + 1) % n];
    s += p0.x * p1.y - p1.x * p0.y;
  }
  return 0.5 * s;
}

std::pair<double, P> shape_area_centroid(const Shape& loops) {
  double a_tot = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  for (const Loop& loop : loops) {
    const size_t n = loop.size();
    for (size_t i = 0; i < n; ++i) {
      const P p0 = loop[i];
      const P p1 = loop[(i + 1) % n];
      const double c = p0.x * p1.y - p1.x * p0.y;
      a_tot += c;
      cx += (p0.x + p1.x) * c;
      cy += (p0.y + p1.y) * c;
    }
  }
  a_tot *= 0.5;
  return {a_tot, P{cx / (6 * a_tot), cy / (6 * a_tot)}};
}

bool point_in_shape(P p, const Shape& loops) {
  const double x = p.x;
  const double y = p.y;
  bool inside = false;
  for (const Loop& loop : loops) {
    const size_t n = loop.size();
    if (n == 0) {
      continue;
    }
    size_t j = n - 1;
    for (size_t i = 0; i < n; ++i) {
      const double xi = loop[i].x;
      const double yi = loop[i].y;
      const double xj = loop[j].x;
      const double yj = loop[j].y;
      if ((yi > y) != (yj > y)) {
        const double xc = xi + (y - yi) * (xj - xi) / (yj - yi);
        if (xc > x) {
          inside = !inside;
        }
      }
      j = i;
    }
  }
  return inside;
}

double point_seg_dist(P p, P a, P b) {
  const P ab = sub(b, a);
  const double l2 = dot(ab, ab);
  const double t = l2 == 0 ? 0.0 : pmax(0.0, pmin(1.0, dot(sub(p, a), ab) / l2));
  return dist(p, add(a, mul(ab, t)));
}

double dist_to_boundary(P p, const Shape& loops) {
  double best = std::numeric_limits<double>::infinity();
  for (const Loop& loop : loops) {
    const size_t n = loop.size();
    for (size_t i = 0; i < n; ++i) {
      best = pmin(best, point_seg_dist(p, loop[i], loop[(i + 1) % n]));
    }
  }
  return best;
}

double orient(P a, P b, P c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

bool segments_cross(P a, P b, P c, P d) {
  const double o1 = orient(a, b, c);
  const double o2 = orient(a, b, d);
  const double o3 = orient(c, d, a);
  const double o4 = orient(c, d, b);
  return ((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0)) && o1 != 0 && o2 != 0 && o3 != 0 &&
         o4 != 0;
}

bool segments_touch(P a, P b, P c, P d, double eps) {
  const double o1 = orient(a, b, c);
  const double o2 = orient(a, b, d);
  const double o3 = orient(c, d, a);
  const double o4 = orient(c, d, b);
  if (((o1 > eps && o2 < -eps) || (o1 < -eps && o2 > eps)) &&
      ((o3 > eps && o4 < -eps) || (o3 < -eps && o4 > eps))) {
    return true;
  }
  // r collinear with pq, within its box?
  auto on_seg = [eps](P p, P q, P r) {
    return pmin(p.x, q.x) - eps <= r.x && r.x <= pmax(p.x, q.x) + eps &&
           pmin(p.y, q.y) - eps <= r.y && r.y <= pmax(p.y, q.y) + eps;
  };
  if (std::fabs(o1) <= eps && on_seg(a, b, c)) {
    return true;
  }
  if (std::fabs(o2) <= eps && on_seg(a, b, d)) {
    return true;
  }
  if (std::fabs(o3) <= eps && on_seg(c, d, a)) {
    return true;
  }
  if (std::fabs(o4) <= eps && on_seg(c, d, b)) {
    return true;
  }
  return false;
}

BBox shape_bbox(const Shape& loops) {
  bool first = true;
  BBox b;
  for (const Loop& lp : loops) {
    for (const P& p : lp) {
      if (first) {
        b = {p.x, p.y, p.x, p.y};
        first = false;
        continue;
      }
      b.x0 = pmin(b.x0, p.x);
      b.y0 = pmin(b.y0, p.y);
      b.x1 = pmax(b.x1, p.x);
      b.y1 = pmax(b.y1, p.y);
    }
  }
  if (first) {
    throw std::runtime_error("shape_bbox of an empty shape");
  }
  return b;
}

double bbox_gap(const BBox& b0, const BBox& b1) {
  const double dx = pmax(pmax(b0.x0 - b1.x1, b1.x0 - b0.x1), 0.0);
  const double dy = pmax(pmax(b0.y0 - b1.y1, b1.y0 - b0.y1), 0.0);
  return hypot(dx, dy);
}

std::vector<std::pair<P, P>> edges_near(const Shape& loops, const BBox& box, double margin) {
  const double x0 = box.x0 - margin;
  const double y0 = box.y0 - margin;
  const double x1 = box.x1 + margin;
  const double y1 = box.y1 + margin;
  std::vector<std::pair<P, P>> out;
  for (const Loop& lp : loops) {
    const size_t n = lp.size();
    for (size_t i = 0; i < n; ++i) {
      const P a = lp[i];
      const P b = lp[(i + 1) % n];
      if (pmax(a.x, b.x) < x0 || pmin(a.x, b.x) > x1 || pmax(a.y, b.y) < y0 ||
          pmin(a.y, b.y) > y1) {
        continue;
      }
      out.emplace_back(a, b);
    }
  }
  return out;
}

bool shapes_overlap(const Shape& s0, const Shape& s1, const std::optional<BBox>& bb0_in,
                    const std::optional<BBox>& bb1_in) {
  const BBox bb0 = bb0_in ? *bb0_in : shape_bbox(s0);
  const BBox bb1 = bb1_in ? *bb1_in : shape_bbox(s1);
  if (bbox_gap(bb0, bb1) > 0) {
    return false;
  }
  const BBox inter{pmax(bb0.x0, bb1.x0), pmax(bb0.y0, bb1.y0), pmin(bb0.x1, bb1.x1),
                   pmin(bb0.y1, bb1.y1)};
  const auto e0 = edges_near(s0, inter, 1e-9);
  const auto e1 = edges_near(s1, inter, 1e-9);
  for (const auto& [a, b] : e0) {
    const double ax0 = pmin(a.x, b.x);
    const double ax1 = pmax(a.x, b.x);
    const double ay0 = pmin(a.y, b.y);
    const double ay1 = pmax(a.y, b.y);
    for (const auto& [c, d] : e1) {
      if (pmax(c.x, d.x) < ax0 || pmin(c.x, d.x) > ax1 || pmax(c.y, d.y) < ay0 ||
          pmin(c.y, d.y) > ay1) {
        continue;
      }
      if (segments_cross(a, b, c, d)) {
        return true;
      }
    }
  }
  // no crossing: containment?  test a few vertices of each loop
  const std::pair<const Shape*, const Shape*> pairs[2] = {{&s0, &s1}, {&s1, &s0}};
  for (const auto& [sa, sb] : pairs) {
    for (const Loop& lp : *sa) {
      const size_t m = std::min<size_t>(3, lp.size());
      for (size_t i = 0; i < m; ++i) {
        if (dist_to_boundary(lp[i], *sb) > 1e-9) {
          if (point_in_shape(lp[i], *sb)) {
            return true;
          }
          break;
        }
      }
    }
  }
  return false;
}

double shapes_min_distance(const Shape& s0, const Shape& s1, double limit) {
  const BBox bb0 = shape_bbox(s0);
  const BBox bb1 = shape_bbox(s1);
  if (bbox_gap(bb0, bb1) >= limit) {
    return limit;
  }
  double best = limit;
  struct Side {
    const Shape* sa;
    const Shape* sb;
    const BBox* bba;
    const BBox* bbb;
  };
  const Side sides[2] = {{&s0, &s1, &bb0, &bb1}, {&s1, &s0, &bb1, &bb0}};
  for (const Side& sd : sides) {
    const auto ea = edges_near(*sd.sa, *sd.bbb, limit);
    const auto eb = edges_near(*sd.sb, *sd.bba, limit);
    for (const auto& edge : ea) {
      const P p = edge.first;
      for (const auto& [c, d] : eb) {
        if (pmin(c.x, d.x) - best > p.x || pmax(c.x, d.x) + best < p.x ||
            pmin(c.y, d.y) - best > p.y || pmax(c.y, d.y) + best < p.y) {
          continue;
        }
        const double dd = point_seg_dist(p, c, d);
        if (dd < best) {
          best = dd;
        }
      }
    }
  }
  return best;
}

bool loop_is_simple(const Shape& loops) {
  struct Edge {
    double x0, x1;
    size_t li, i, n;
    P a, b;
  };
  std::vector<Edge> edges;
  for (size_t li = 0; li < loops.size(); ++li) {
    const Loop& lp = loops[li];
    const size_t n = lp.size();
    for (size_t i = 0; i < n; ++i) {
      const P a = lp[i];
      const P b = lp[(i + 1) % n];
      if (a == b) {
        return false;
      }
      edges.push_back({pmin(a.x, b.x), pmax(a.x, b.x), li, i, n, a, b});
    }
  }
  // Python sorts the tuples (x0, x1, li, i, ...); (li, i) is unique
  std::sort(edges.begin(), edges.end(), [](const Edge& e, const Edge& f) {
    return std::tie(e.x0, e.x1, e.li, e.i) < std::tie(f.x0, f.x1, f.li, f.i);
  });
  for (size_t k = 0; k < edges.size(); ++k) {
    const Edge& ek = edges[k];
    for (size_t m = k + 1; m < edges.size(); ++m) {
      const Edge& em = edges[m];
      if (em.x0 > ek.x1) {
        break;
      }
      const size_t n = ek.n;
      const size_t i = ek.i;
      const size_t j = em.i;
      if (ek.li == em.li && (j == (i + 1) % n || i == (j + 1) % n)) {
        // adjacent edges: only reject folding back onto each other
        const bool next = j == (i + 1) % n;
        const P shared = next ? ek.b : ek.a;
        const P p = next ? ek.a : ek.b;
        const P q = next ? em.b : em.a;
        if (std::fabs(orient(shared, p, q)) < 1e-14 && dot(sub(p, shared), sub(q, shared)) > 0) {
          return false;
        }
        continue;
      }
      if (segments_touch(ek.a, ek.b, em.a, em.b)) {
        return false;
      }
    }
  }
  return true;
}

Loop rect_loop(double cx, double cy, double w, double h) {
  return {{cx - w / 2, cy - h / 2},
          {cx + w / 2, cy - h / 2},
          {cx + w / 2, cy + h / 2},
          {cx - w / 2, cy + h / 2}};
}

Loop circle_loop(P center, double r, int n, bool circumscribed) {
  const double rr = circumscribed ? r / std::cos(PI / n) : r;
  Loop out;
  out.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    out.push_back(polar(rr, 2 * PI * i / n, center));
  }
  return out;
}

Shape place_shape(const Shape& shape, const Pose& pose) {
  if (pose.tx == 0 && pose.ty == 0 && pose.th == 0) {
    return shape;
  }
  const double cs = std::cos(pose.th);
  const double sn = std::sin(pose.th);
  Shape out;
  out.reserve(shape.size());
  for (const Loop& lp : shape) {
    Loop l;
    l.reserve(lp.size());
    for (const P& p : lp) {
      l.push_back({cs * p.x - sn * p.y + pose.tx, sn * p.x + cs * p.y + pose.ty});
    }
    out.push_back(std::move(l));
  }
  return out;
}

// ---------------------------------------------------------------------------
// Involute spur gear
// ---------------------------------------------------------------------------

const double PRESSURE_ANGLE = radians(20.0);

double involute_fn(double a) { return std::tan(a) - a; }

GearSpec::GearSpec(double m_, int z_, double thin_)
    : m(m_),
      z(z_),
      thin(thin_),
      r(m_ * z_ / 2.0),
      rb(r * std::cos(PRESSURE_ANGLE)),
      ra(r + m_),
      rf(r - 1.25 * m_),
      pitch_angle(2 * PI / z_) {}

double GearSpec::half_angle(double rho) const {
  const double a_rho = std::acos(pmin(1.0, rb / rho));
  return (PI / (2 * z) + involute_fn(PRESSURE_ANGLE) - involute_fn(a_rho) - thin / rb);
}

Loop GearSpec::outline(double phase, P center, int n_flank) const {
  const double rho0 = pmax(rb, rf);             // involute starts here
  const double fil = 0.15 * m;                  // root fillet size
  const double rho_lo = pmax(rho0, rf + fil);   // lowest flank point used
  const double th_lo = half_angle(pmax(rho0, rb));  // radial flank below rb
  if (half_angle(ra) <= 0.02 / ra) {
    throw std::runtime_error(fmt::format("pointed teeth (z={})", z));
  }
  // radii of the flank points
  std::vector<double> radii;
  for (int k = 0; k < n_flank; ++k) {
    const double t = k / (n_flank - 1.0);
    radii.push_back(rho_lo + (ra - rho_lo) * t);
  }
  auto flank_angle = [&](double rho) { return rho >= rb ? half_angle(rho) : th_lo; };

  // one tooth in its own frame (tooth axis along +x), CCW order
  Loop tooth;
  // fillet from the root circle into the right flank (angle < 0 side)
  const double corner0 = rf;
  const double corner1 = rf < rb ? -th_lo : -half_angle(rf);
  const P root_pt = polar(rf, corner1 - fil / rf);
  const P flank_pt = polar(rho_lo, -flank_angle(rho_lo));
  const P cpt = polar(corner0, corner1);
  auto bezier = [&](double t) {
    // quadratic Bezier root_pt -> cpt -> flank_pt approximates the arc
    return add(add(mul(root_pt, py_pow(1 - t, 2.0)), mul(cpt, 2 * t * (1 - t))),
               mul(flank_pt, t * t));
  };
  for (double t : {0.0, 0.35, 0.7}) {
    tooth.push_back(bezier(t));
  }
  for (double rho : radii) {  // right flank, going up
    tooth.push_back(polar(rho, -flank_angle(rho)));
  }
  const double th_a = half_angle(ra);
  for (int k : {1, 2}) {  // tip arc
    tooth.push_back(polar(ra, -th_a + 2 * th_a * k / 3.0));
  }
  for (auto it = radii.rbegin(); it != radii.rend(); ++it) {  // left flank, going down
    tooth.push_back(polar(*it, flank_angle(*it)));
  }
  for (double t : {0.7, 0.35, 0.0}) {  // mirrored fillet
    const P p = bezier(t);
    tooth.push_back({p.x, -p.y});
  }
  // root arc to the next tooth: intermediate points
  const double a_end = -(corner1 - fil / rf);  // angle of last fillet point
  const double a_next = pitch_angle + (corner1 - fil / rf);
  for (int k : {1, 2}) {
    tooth.push_back(polar(rf, a_end + (a_next - a_end) * k / 3.0));
  }
  Loop pts;
  pts.reserve(tooth.size() * static_cast<size_t>(z));
  for (int i = 0; i < z; ++i) {
    const double ang = phase + i * pitch_angle;
    for (const P& p : tooth) {
      const P q = rot(p, ang);
      pts.push_back({center.x + q.x, center.y + q.y});
    }
  }
  return pts;
}

double tooth_phase_fraction(int z, double phi, double beta) {
  return py_mod(z * (phi - beta) / (2 * PI), 1.0);
}

double mating_phase(const GearSpec& spec1, double phi1, P c1, const GearSpec& spec2, P c2) {
  const double beta = angle_of(sub(c2, c1));
  const double t1 = tooth_phase_fraction(spec1.z, phi1, beta);
  const double t2 = py_mod(0.5 - t1, 1.0);
  return beta + PI + 2 * PI * t2 / spec2.z;
}

double mesh_phase_error(const GearSpec& spec1, double phi1, P c1, const GearSpec& spec2, double phi2,
                        P c2) {
  const double beta = angle_of(sub(c2, c1));
  const double t = tooth_phase_fraction(spec1.z, phi1, beta) +
                   tooth_phase_fraction(spec2.z, phi2, beta + PI);
  const double e = py_mod(t - 0.5, 1.0);
  return pmin(e, 1.0 - e);
}

P mesh_centre(const GearSpec& spec1, P c1, const GearSpec& spec2, double direction) {
  return polar(spec1.r + spec2.r, direction, c1);
}

// ---------------------------------------------------------------------------
// Number formatting
// ---------------------------------------------------------------------------

double rnd(double x) {
  if (!std::isfinite(x)) {
    return x;
  }
  // round(x, 10): correctly rounded decimal string, read back
  const std::string s = fmt::format("{:.10f}", x);
  const double v = std::strtod(s.c_str(), nullptr);
  return v == 0 ? 0.0 : v;
}

std::string fmt_num(double x) {
  if (x == std::numeric_limits<double>::infinity()) {
    return "+inf";
  }
  std::string s = fmt::format("{:.10f}", rnd(x));
  while (!s.empty() && s.back() == '0') {
    s.pop_back();
  }
  while (!s.empty() && s.back() == '.') {
    s.pop_back();
  }
  if (s == "-0" || s.empty()) {
    return std::string(1, '0');
  }
  return s;
}

std::string fmt_num(int x) { return std::to_string(x); }

std::string fmt_num(bool x) { return x ? "true" : "false"; }

std::string fmt_vec(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) {
    if (i > 0) {
      s += ", ";
    }
    s += fmt_num(v[i]);
  }
  return s + "]";
}

std::string fmt_vec(P p) { return fmt_vec(std::vector<double>{p.x, p.y}); }

// ---------------------------------------------------------------------------
// Scene model
// ---------------------------------------------------------------------------

Geom::Geom(std::string kind_, std::string name_, Color color_)
    : kind(std::move(kind_)), name(std::move(name_)), color(color_) {}

P Geom::to_world(P p) const { return add(pos, rot(p, angle)); }

P Geom::to_local(P w) const { return rot(sub(w, pos), -angle); }

Shape Geom::world_shape(int n_circle) const {
  if (kind == "box") {
    Loop l;
    for (const P& p : rect_loop(0, 0, size[0], size[1])) {
      l.push_back(to_world(p));
    }
    return {l};
  }
  if (kind == "circle") {
    return {circle_loop(pos, radius, n_circle)};
  }
  Shape out;
  for (const Loop& lp : loops) {
    Loop l;
    l.reserve(lp.size());
    for (const P& p : lp) {
      l.push_back(to_world(p));
    }
    out.push_back(std::move(l));
  }
  return out;
}

std::pair<bool, double> Geom::contains(P w, double margin) const {
  if (kind == "circle") {
    const double d = radius - dist(w, pos);
    return {d >= margin, d};
  }
  const Shape shape = world_shape();
  const bool inside = point_in_shape(w, shape);
  const double d = dist_to_boundary(w, shape);
  return {inside && d >= margin, inside ? d : -d};
}

Joint::Joint(std::string kind_, Geom* g0_, Geom* g1_, P wpos_)
    : kind(std::move(kind_)), g0(g0_), g1(g1_), wpos(wpos_) {}

P Fourbar::at(char key) const {
  switch (key) {
    case 'O':
      return O;
    case 'P':
      return P_;
    case 'Q':
      return Q;
    case 'G':
      return G;
    default:
      throw std::invalid_argument("four-bar point key");
  }
}

Design::Design(std::string name_, std::string title_, std::string comment_)
    : name(std::move(name_)), title(std::move(title_)), comment(std::move(comment_)) {
  const std::pair<P, double> planes_at[4] = {{{-1000.0, 0.0}, 0.0},
                                             {{0.0, -1000.0}, PI / 2},
                                             {{1000.0, 0.0}, PI},
                                             {{0.0, 1000.0}, -PI / 2}};
  for (const auto& [pos, ang] : planes_at) {
    const int gid = new_gid();
    const int eid = new_eid();
    planes.push_back({gid, eid, pos, ang});
  }
}

int Design::new_gid() { return next_gid_++; }

int Design::new_eid() { return next_eid_++; }

Geom& Design::add_geom(Geom g, BodyArg body, std::optional<int> collide) {
  g.gid = new_gid();
  g.eid = new_eid();
  z_ += 1;
  g.zdepth = z_;
  const auto& v = body.value();
  if (std::holds_alternative<NewBody>(v)) {
    g.body = g.eid;  // Algodoo uses an entity id as body id
  } else if (std::holds_alternative<const Geom*>(v)) {
    g.body = std::get<const Geom*>(v)->body;  // welded to that geom's rigid body
  } else {
    g.body = std::get<int>(v);
  }
  g.collide = collide;
  geoms.push_back(std::move(g));
  return geoms.back();
}

Geom& Design::box(const std::string& gname, P center, double w, double h, double angle, Color color,
                  BodyArg body, std::optional<int> collide) {
  Geom g("box", gname, color);
  g.pos = center;
  g.angle = angle;
  g.size = {w, h};
  return add_geom(std::move(g), body, collide);
}

Geom& Design::bar(const std::string& gname, P p, P q, double width, double ext, Color color,
                  BodyArg body, std::optional<int> collide) {
  const P c = lerp(p, q, 0.5);
  return box(gname, c, dist(p, q) + 2 * ext, width, angle_of(sub(q, p)), color, body, collide);
}

Geom& Design::circle(const std::string& gname, P center, double r, Color color, BodyArg body,
                     std::optional<int> collide) {
  Geom g("circle", gname, color);
  g.pos = center;
  g.radius = r;
  return add_geom(std::move(g), body, collide);
}

Geom& Design::polygon(const std::string& gname, const Shape& world_loops_in, Color color,
                      BodyArg body, std::optional<int> collide) {
  // normalise orientation: outer loop CCW, holes CW
  Shape world_loops;
  for (size_t i = 0; i < world_loops_in.size(); ++i) {
    Loop lp = world_loops_in[i];
    if ((loop_area(lp) > 0) != (i == 0)) {
      std::reverse(lp.begin(), lp.end());
    }
    world_loops.push_back(std::move(lp));
  }
  P c = shape_area_centroid(world_loops).second;
  c = {rnd(c.x), rnd(c.y)};
  Shape loops;
  for (const Loop& lp : world_loops) {
    Loop l;
    l.reserve(lp.size());
    for (const P& p : lp) {
      l.push_back({rnd(p.x - c.x), rnd(p.y - c.y)});
    }
    loops.push_back(std::move(l));
  }
  // recentre once more on the rounded coordinates (error ~1e-11)
  const P c2 = shape_area_centroid(loops).second;
  Geom g("polygon", gname, color);
  g.pos = {c.x + c2.x, c.y + c2.y};
  for (const Loop& lp : loops) {
    Loop l;
    l.reserve(lp.size());
    for (const P& p : lp) {
      l.push_back({rnd(p.x - c2.x), rnd(p.y - c2.y)});
    }
    g.loops.push_back(std::move(l));
  }
  return add_geom(std::move(g), body, collide);
}

Geom& Design::gear(const std::string& gname, const GearSpec& spec, P center, double phase,
                   Color color, BodyArg body, std::optional<int> collide, int n_flank) {
  Geom& g = polygon(gname, {spec.outline(phase, center, n_flank)}, color, body, collide);
  g.gear = spec;
  g.gear_phase = phase;
  g.gear_center = center;
  return g;
}

Geom& Design::base_box(P center, double w, double h) {
  Geom& g = box("base", center, w, h, 0.0, BROWN, 0, 0);
  g.glued = true;
  g.role = "base";
  return g;
}

Joint& Design::hinge(Geom& g0, Geom* g1, P wpos, std::optional<Motor> motor, Color color) {
  Joint j("hinge", &g0, g1, wpos);
  j.eid = new_eid();
  j.color = color;
  if (motor) {
    j.motor = true;
    j.speed = motor->speed;
    j.ccw = motor->ccw;
    j.torque = motor->torque;
    j.color = MOTOR_COLOR;
  }
  joints.push_back(std::move(j));
  return joints.back();
}

Joint& Design::hinge(Geom& g0, Geom& g1, P wpos, std::optional<Motor> motor, Color color) {
  return hinge(g0, &g1, wpos, motor, color);
}

Joint& Design::fix(Geom& g0, Geom* g1, P wpos) {
  Joint j("fix", &g0, g1, wpos);
  j.eid = new_eid();
  joints.push_back(std::move(j));
  return joints.back();
}

Joint& Design::fix(Geom& g0, Geom& g1, P wpos) { return fix(g0, &g1, wpos); }

void Design::mesh(Geom& g1, Geom& g2, const Geom* carrier) {
  meshes.emplace_back(&g1, &g2);
  if (carrier != nullptr) {
    mesh_carriers[{&g1, &g2}] = carrier;
  }
}

void Design::still(Geom& g) { g.role = "still"; }

void Design::slider(Geom& g, P direction) { sliders.push_back({&g, direction}); }

void Design::pin_slot(Geom& pin, Geom& slider_geom, P point, P direction) {
  pin_slots.push_back({&pin, &slider_geom, point, direction});
}

void Design::intent(const std::string& description, Intent fn) {
  intents.push_back({description, std::move(fn)});
}

void Design::add_fourbar(const std::string& fb_name, P O, P P_, P Q, P G, const Geom& crank_geom) {
  fourbars.push_back({fb_name, O, P_, Q, G, &crank_geom});
}

void Design::finish() {
  for (Joint& j : joints) {
    const P l0 = j.g0->to_local(j.wpos);
    j.p0 = {rnd(l0.x), rnd(l0.y)};
    if (j.g1 == nullptr) {
      j.p1 = {rnd(j.wpos.x), rnd(j.wpos.y)};
    } else {
      const P l1 = j.g1->to_local(j.wpos);
      j.p1 = {rnd(l1.x), rnd(l1.y)};
    }
  }
  for (Geom& g : geoms) {
    g.pos = {rnd(g.pos.x), rnd(g.pos.y)};
    g.angle = rnd(g.angle);
  }
}

P Design::body_com(int body) const {
  double m = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  for (const Geom& g : geoms) {
    if (g.body != body) {
      continue;
    }
    double a = 0.0;
    if (g.kind == "box") {
      a = g.size[0] * g.size[1];
    } else if (g.kind == "circle") {
      a = PI * py_pow(g.radius, 2.0);
    } else {
      a = shape_area_centroid(g.loops).first;
    }
    a *= g.density;
    m += a;
    cx += a * g.pos.x;
    cy += a * g.pos.y;
  }
  return {cx / m, cy / m};
}

std::vector<int> Design::moving_bodies() const {
  std::vector<int> out;
  for (const Geom& g : geoms) {
    if (g.body != 0 && std::find(out.begin(), out.end(), g.body) == out.end()) {
      out.push_back(g.body);
    }
  }
  return out;
}

std::vector<const Joint*> Design::motors() const {
  std::vector<const Joint*> out;
  for (const Joint& j : joints) {
    if (j.kind == "hinge" && j.motor) {
      out.push_back(&j);
    }
  }
  return out;
}

std::set<std::pair<int, int>> Design::hinged_pairs() const {
  std::set<std::pair<int, int>> s;
  for (const Joint& j : joints) {
    if (j.kind == "hinge" && j.g1 != nullptr) {
      s.insert({j.g0->gid, j.g1->gid});
      s.insert({j.g1->gid, j.g0->gid});
    }
  }
  return s;
}

}  // namespace mechfab::scenes
