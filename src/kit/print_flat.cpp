// Printing a piece flat: what a mesh standing on the bed needs support for (steep faces,
// ceilings too wide to bridge), and the flat face to lay it on so that it needs none.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
#include <tuple>
#include <unordered_map>

#include "mechfab/kit.hpp"

namespace mechfab {

Vec3 apply(const Pose3& pose, Vec3 p) {
  const auto& r = pose.rotation;
  return {r[0] * p.x + r[1] * p.y + r[2] * p.z + pose.translation.x,
          r[3] * p.x + r[4] * p.y + r[5] * p.z + pose.translation.y,
          r[6] * p.x + r[7] * p.y + r[8] * p.z + pose.translation.z};
}

Pose3 compose(const Pose3& a, const Pose3& b) {
  Pose3 out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0.0;
      for (int k = 0; k < 3; ++k) s += a.rotation[static_cast<std::size_t>(3 * i + k)] * b.rotation[static_cast<std::size_t>(3 * k + j)];
      out.rotation[static_cast<std::size_t>(3 * i + j)] = s;
    }
  Pose3 turn_only = a;
  turn_only.translation = {};
  const Vec3 t = apply(turn_only, b.translation);
  out.translation = {t.x + a.translation.x, t.y + a.translation.y, t.z + a.translation.z};
  return out;
}

Pose3 inverse(const Pose3& pose) {
  Pose3 out;
  const auto& r = pose.rotation;
  out.rotation = {r[0], r[3], r[6], r[1], r[4], r[7], r[2], r[5], r[8]};
  const Vec3 t = apply(out, pose.translation);
  out.translation = {-t.x, -t.y, -t.z};
  return out;
}

Mesh posed(const Mesh& mesh, const Pose3& pose) {
  Mesh out = mesh;
  for (Vec3& v : out.vertices) v = apply(pose, v);
  return out;
}

namespace {

Vec3 sub(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double norm(Vec3 a) { return std::sqrt(dot(a, a)); }

// A triangle's normal scaled by twice its area (outward for a counter-clockwise triangle).
Vec3 area_normal(const Mesh& m, const std::array<int, 3>& t) {
  const Vec3& a = m.vertices[static_cast<std::size_t>(t[0])];
  return cross(sub(m.vertices[static_cast<std::size_t>(t[1])], a), sub(m.vertices[static_cast<std::size_t>(t[2])], a));
}

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

// An edge of a ceiling's rim, in the plane: `held` when the solid goes on downwards from it
// (a wall below it), so that a bridge line can end there.
struct RimEdge {
  Vec2 a, b;
  bool held = false;
};

// The longest line across the ceiling bounded by `rim`, along the direction at angle `turn`,
// when every such line ends on held edges at both sides; nullopt when one ends on a free
// edge. Lines are taken across the rim's extent at most 0.05 mm apart (at least 8, at most
// 400 of them).
std::optional<double> bridge_span(const std::vector<RimEdge>& rim, double turn) {
  const double c = std::cos(turn), s = std::sin(turn);
  // Turned so that the direction is +x: (x, y) -> (c x + s y, -s x + c y).
  auto turned = [&](Vec2 p) { return Vec2{c * p.x + s * p.y, -s * p.x + c * p.y}; };
  double y0 = 1e300, y1 = -1e300;
  std::vector<std::pair<Vec2, Vec2>> edges;
  edges.reserve(rim.size());
  for (const RimEdge& e : rim) {
    edges.emplace_back(turned(e.a), turned(e.b));
    y0 = std::min({y0, edges.back().first.y, edges.back().second.y});
    y1 = std::max({y1, edges.back().first.y, edges.back().second.y});
  }
  if (!(y1 > y0)) return 0.0;
  const int lines = std::clamp(static_cast<int>(std::ceil((y1 - y0) / 0.05)), 8, 400);
  const double h = (y1 - y0) / lines;
  // Crossings per line: the x where an edge crosses it and whether that edge is held.
  std::vector<std::vector<std::pair<double, bool>>> at(static_cast<std::size_t>(lines));
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const auto& [a, b] = edges[k];
    const double lo = std::min(a.y, b.y), hi = std::max(a.y, b.y);
    const int first = std::max(0, static_cast<int>(std::ceil((lo - y0) / h - 0.5)));
    const int last = std::min(lines - 1, static_cast<int>(std::floor((hi - y0) / h - 0.5)));
    for (int i = first; i <= last; ++i) {
      const double y = y0 + (i + 0.5) * h;
      if ((a.y <= y) == (b.y <= y)) continue;  // half-open: a line through a vertex counts once
      const double x = a.x + (b.x - a.x) * (y - a.y) / (b.y - a.y);
      at[static_cast<std::size_t>(i)].emplace_back(x, rim[k].held);
    }
  }
  double span = 0.0;
  for (auto& xs : at) {
    std::sort(xs.begin(), xs.end());
    for (std::size_t i = 0; i + 1 < xs.size(); i += 2) {
      if (!xs[i].second || !xs[i + 1].second) return std::nullopt;
      span = std::max(span, xs[i + 1].first - xs[i].first);
    }
  }
  return span;
}

}  // namespace

SupportCheck check_support(const Mesh& mesh, const SupportRules& rules) {
  SupportCheck out;
  const double steep = -std::sin(rules.max_overhang_deg * std::numbers::pi / 180.0);
  std::unordered_map<std::uint64_t, std::vector<int>> by_edge;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      by_edge[edge_key(mesh.triangles[t][static_cast<std::size_t>(k)], mesh.triangles[t][static_cast<std::size_t>((k + 1) % 3)])]
          .push_back(static_cast<int>(t));
  // Ceilings: the triangles looking straight down, by height.
  constexpr double kFlatMm = 1e-6;  // a triangle this flat in z is horizontal
  std::map<std::int64_t, std::vector<int>> ceilings;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3 n = area_normal(mesh, tri);
    const double len = norm(n);
    if (len == 0.0 || n.z / len >= steep) continue;
    double z0 = 1e300, z1 = -1e300;
    for (const int v : tri) z0 = std::min(z0, mesh.vertices[static_cast<std::size_t>(v)].z),
                            z1 = std::max(z1, mesh.vertices[static_cast<std::size_t>(v)].z);
    if (z1 <= rules.bed_tolerance_mm) {
      out.bed_area_mm2 += -0.5 * n.z;
      continue;
    }
    if (z1 - z0 > kFlatMm) {
      out.overhang_area_mm2 += -0.5 * n.z;  // steep, not flat: no bridge holds it
      continue;
    }
    ceilings[std::llround(z0 / 1e-5)].push_back(static_cast<int>(t));
  }
  for (const auto& [height, tris] : ceilings) {
    // The ceiling's pieces: triangles joined by an edge.
    std::unordered_map<int, int> index;
    for (std::size_t i = 0; i < tris.size(); ++i) index[tris[i]] = static_cast<int>(i);
    std::vector<int> parent(tris.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int i) {
      while (parent[static_cast<std::size_t>(i)] != i) i = parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
      return i;
    };
    std::vector<std::tuple<int, RimEdge>> rim;  // (triangle, edge)
    const double z = height * 1e-5;
    for (std::size_t i = 0; i < tris.size(); ++i) {
      const auto& tri = mesh.triangles[static_cast<std::size_t>(tris[i])];
      for (int k = 0; k < 3; ++k) {
        const int a = tri[static_cast<std::size_t>(k)], b = tri[static_cast<std::size_t>((k + 1) % 3)];
        const auto& users = by_edge[edge_key(a, b)];
        int across = -1;
        for (const int u : users)
          if (u != tris[i]) across = u;
        if (across >= 0 && index.contains(across)) {
          parent[static_cast<std::size_t>(find(static_cast<int>(i)))] = find(index[across]);
          continue;
        }
        bool held = false;  // the solid goes on below this edge
        if (across >= 0)
          for (const int v : mesh.triangles[static_cast<std::size_t>(across)])
            if (v != a && v != b) held = mesh.vertices[static_cast<std::size_t>(v)].z < z - kFlatMm;
        const Vec3 &pa = mesh.vertices[static_cast<std::size_t>(a)], &pb = mesh.vertices[static_cast<std::size_t>(b)];
        rim.emplace_back(static_cast<int>(i), RimEdge{{pa.x, pa.y}, {pb.x, pb.y}, held});
      }
    }
    std::map<int, std::pair<double, std::vector<RimEdge>>> pieces;  // root -> (area, rim)
    for (std::size_t i = 0; i < tris.size(); ++i)
      pieces[find(static_cast<int>(i))].first += -0.5 * area_normal(mesh, mesh.triangles[static_cast<std::size_t>(tris[i])]).z;
    for (const auto& [i, e] : rim) pieces[find(i)].second.push_back(e);
    for (const auto& [root, piece] : pieces) {
      const auto& [area, edges] = piece;
      // A sliver the region kernel's rounding leaves between two slabs that are meant to
      // be the same: narrower on average than kSliverWidthMm, it is no ceiling to print.
      double rim_mm = 0.0;
      for (const RimEdge& e : edges) rim_mm += std::hypot(e.b.x - e.a.x, e.b.y - e.a.y);
      if (rim_mm > 0.0 && 2.0 * area / rim_mm < kSliverWidthMm) {
        out.slivers_mm2 += area;
        continue;
      }
      // The best direction: every line held at both ends, the longest of them shortest.
      std::optional<double> best;
      for (int deg = 0; deg < 180; deg += 2)
        if (const auto span = bridge_span(edges, deg * std::numbers::pi / 180.0); span && (!best || *span < *best))
          best = span;
      if (best && *best <= rules.max_bridge_mm) {
        ++out.bridges;
        out.bridged_area_mm2 += area;
        out.longest_bridge_mm = std::max(out.longest_bridge_mm, *best);
      } else {
        out.overhang_area_mm2 += area;
      }
    }
  }
  return out;
}

LaidFlat lay_flat(const Mesh& mesh, const SupportRules& rules) {
  // Flat faces: the triangles of one plane (unit normal and offset, rounded), by area.
  std::map<std::tuple<std::int64_t, std::int64_t, std::int64_t, std::int64_t>, std::pair<double, Vec3>> planes;
  for (const auto& tri : mesh.triangles) {
    const Vec3 n = area_normal(mesh, tri);
    const double len = norm(n);
    if (len == 0.0) continue;
    const Vec3 u{n.x / len, n.y / len, n.z / len};
    const double d = dot(u, mesh.vertices[static_cast<std::size_t>(tri[0])]);
    auto& [area, normal] = planes[{std::llround(u.x * 1e6), std::llround(u.y * 1e6), std::llround(u.z * 1e6), std::llround(d * 1e4)}];
    area += 0.5 * len;
    normal = u;
  }
  std::vector<std::pair<double, Vec3>> faces;
  for (const auto& [key, face] : planes) {
    double highest = -1e300;  // the solid lies below the face's plane, seen along its normal
    for (const Vec3& v : mesh.vertices) highest = std::max(highest, dot(face.second, v));
    if (highest <= std::get<3>(key) * 1e-4 + 1e-4) faces.push_back(face);
  }
  std::stable_sort(faces.begin(), faces.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  auto laid = [&](Vec3 n, double area) {
    // The turn that takes n to -z (Rodrigues), then the lowest point onto the bed.
    Pose3 pose;
    const Vec3 m{0.0, 0.0, -1.0}, v = cross(n, m);
    const double c = dot(n, m);
    if (c < -1.0 + 1e-12) {
      pose.rotation = {1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0};
    } else if (c < 1.0 - 1e-12) {
      const double k = 1.0 / (1.0 + c);
      pose.rotation = {1.0 - k * (v.y * v.y + v.z * v.z), -v.z + k * v.x * v.y, v.y + k * v.x * v.z,
                       v.z + k * v.x * v.y, 1.0 - k * (v.x * v.x + v.z * v.z), -v.x + k * v.y * v.z,
                       -v.y + k * v.x * v.z, v.x + k * v.y * v.z, 1.0 - k * (v.x * v.x + v.y * v.y)};
    }
    Mesh turned = posed(mesh, pose);
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Vec3& p : turned.vertices) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    Pose3 shift;
    shift.translation = {-0.5 * (lo.x + hi.x), -0.5 * (lo.y + hi.y), -lo.z};
    LaidFlat out;
    out.pose = compose(shift, pose);
    out.mesh = posed(mesh, out.pose);
    for (Vec3& p : out.mesh.vertices)
      if (std::abs(p.z) < 1e-9) p.z = 0.0;  // the face on the bed exactly at 0
    out.support = check_support(out.mesh, rules);
    out.face_area_mm2 = area;
    return out;
  };
  std::optional<LaidFlat> best;
  constexpr std::size_t kFacesTried = 24;  // the largest flat faces: a part's own faces are few
  for (std::size_t i = 0; i < faces.size() && i < kFacesTried; ++i) {
    LaidFlat candidate = laid(faces[i].second, faces[i].first);
    if (!candidate.support.needs_support()) return candidate;
    if (!best || candidate.support.overhang_area_mm2 < best->support.overhang_area_mm2) best = std::move(candidate);
  }
  return best ? std::move(*best) : laid({0.0, 0.0, -1.0}, 0.0);
}

}  // namespace mechfab
