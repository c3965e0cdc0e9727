// Slab stacks to closed triangle meshes, and the checks on meshes.
//
// Each slab contributes ruled walls, one per loop edge; each interface between two slabs
// (or a slab and nothing) contributes the caps: A \ B facing up and B \ A facing down,
// where A is the region just below and B just above. A closed, consistently oriented mesh
// needs every edge at an interface to be shared exactly: the walls' rings and the caps'
// loops are therefore all refined by the same point set (every vertex of A, B and both
// caps, snapped together within a snap distance), splitting any edge that passes within that
// distance of a point. The caps are then triangulated on exactly those points.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <numeric>
#include <unordered_map>

#include <fmt/format.h>

#include "cgal_adapter.hpp"
#include "mechfab/geometry.hpp"

namespace mechfab {
namespace {

// mm: 50 grid steps of the region kernel (1e-8, clipper_adapter.cpp). A rounded
// intersection point can be a grid step or two off the edges it lies on, and the same
// intersection computed in two operations can land a few steps apart; snapping them
// together (and cancelling the zero-width pieces that folds into caps) keeps every edge
// shared.
// mesh_stack tries the smallest first and grows it only when the result is not closed.
// The largest is above float32's resolution at the size of a print (a few µm at 100 mm), so
// that points that would coincide once written as float32 are one point already.
constexpr double kSnaps[] = {2e-8, 5e-7, 5e-6, 5e-5};

// Points of one interface, snapped together, with a uniform grid for edge queries.
class PointSet {
 public:
  // `snap_mm`: points closer than this are one point, and a point this close to an edge
  // splits it (one of kSnaps).
  PointSet(double cell, double snap_mm) : cell_(cell), snap_(snap_mm) {}

  // The representative of p: the first point added within the snap distance of it, or p itself. The
  // slabs' own rings are added first, so cap points snap onto them.
  Vec2 add(Vec2 p) {
    const auto [cx, cy] = cell_of(p);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        auto it = grid_.find(key(cx + dx, cy + dy));
        if (it == grid_.end()) continue;
        for (const int i : it->second)
          if (std::hypot(points_[static_cast<std::size_t>(i)].x - p.x, points_[static_cast<std::size_t>(i)].y - p.y) <=
              snap_)
            return points_[static_cast<std::size_t>(i)];
      }
    grid_[key(cx, cy)].push_back(static_cast<int>(points_.size()));
    points_.push_back(p);
    return p;
  }

  // Points strictly inside segment ab (within the snap distance of it, not at its ends), ordered a->b.
  std::vector<Vec2> on_segment(Vec2 a, Vec2 b) const {
    std::vector<std::pair<double, int>> hits;
    const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
    if (l2 <= 0.0) return {};
    const auto [x0, y0] = cell_of({std::min(a.x, b.x) - snap_, std::min(a.y, b.y) - snap_});
    const auto [x1, y1] = cell_of({std::max(a.x, b.x) + snap_, std::max(a.y, b.y) + snap_});
    const double len = std::sqrt(l2);
    // Long edges over many cells: walk only the cells near the segment.
    for (std::int64_t cx = x0; cx <= x1; ++cx)
      for (std::int64_t cy = y0; cy <= y1; ++cy) {
        if (x1 - x0 > 2 && y1 - y0 > 2) {
          const Vec2 c{(static_cast<double>(cx) + 0.5) * cell_, (static_cast<double>(cy) + 0.5) * cell_};
          const double dist = std::fabs((c.x - a.x) * dy - (c.y - a.y) * dx) / len;
          if (dist > cell_) continue;
        }
        auto it = grid_.find(key(cx, cy));
        if (it == grid_.end()) continue;
        for (const int i : it->second) {
          const Vec2 p = points_[static_cast<std::size_t>(i)];
          if (p == a || p == b) continue;
          const double t = ((p.x - a.x) * dx + (p.y - a.y) * dy) / l2;
          if (t <= 0.0 || t >= 1.0) continue;
          const double dist = std::fabs((p.x - a.x) * dy - (p.y - a.y) * dx) / len;
          if (dist <= snap_) hits.push_back({t, i});
        }
      }
    // Order along the segment; ties (points a grid step apart across it) by index, and each
    // point once (hash buckets of two cells may coincide).
    std::sort(hits.begin(), hits.end());
    hits.erase(std::unique(hits.begin(), hits.end(), [](const auto& u, const auto& v) { return u.second == v.second; }),
               hits.end());
    std::vector<Vec2> out;
    std::vector<int> used;
    for (const auto& h : hits) {
      if (std::find(used.begin(), used.end(), h.second) != used.end()) continue;
      used.push_back(h.second);
      out.push_back(points_[static_cast<std::size_t>(h.second)]);
    }
    return out;
  }

 private:
  std::pair<std::int64_t, std::int64_t> cell_of(Vec2 p) const {
    return {static_cast<std::int64_t>(std::floor(p.x / cell_)), static_cast<std::int64_t>(std::floor(p.y / cell_))};
  }
  static std::uint64_t key(std::int64_t x, std::int64_t y) {
    return (static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull) ^ static_cast<std::uint64_t>(y);
  }
  double cell_;
  double snap_;
  std::vector<Vec2> points_;
  std::unordered_map<std::uint64_t, std::vector<int>> grid_;
};

// A loop refined at one interface: the points, and where each original vertex landed.
struct Ring {
  std::vector<Vec2> points;
  std::vector<std::size_t> at;  // at[k]: index in `points` of original vertex k
};

Ring refine(const Loop& loop, const PointSet& ps, const std::vector<Vec2>& snapped) {
  Ring r;
  const std::size_t n = loop.size();
  for (std::size_t k = 0; k < n; ++k) {
    r.at.push_back(r.points.size());
    r.points.push_back(snapped[k]);
    for (const Vec2& p : ps.on_segment(snapped[k], snapped[(k + 1) % n])) r.points.push_back(p);
  }
  return r;
}

class VertexPool {
 public:
  int id(Vec2 p, double z) {
    const std::array<double, 3> k{p.x, p.y, z};
    auto [it, fresh] = index_.try_emplace(k, static_cast<int>(mesh_.vertices.size()));
    if (fresh) mesh_.vertices.push_back({p.x, p.y, z});
    return it->second;
  }
  void tri(int a, int b, int c) {
    if (a != b && b != c && a != c) mesh_.triangles.push_back({a, b, c});
  }
  Mesh take() { return std::move(mesh_); }

 private:
  Mesh mesh_;
  std::map<std::array<double, 3>, int> index_;
};

double region_extent(const std::vector<Slab>& slabs) {
  double e = 1.0;
  for (const Slab& s : slabs)
    for (const Region* r : {&s.bottom, &s.top})
      for (const Loop& l : *r)
        for (const Vec2& p : l) e = std::max({e, std::fabs(p.x), std::fabs(p.y)});
  return e;
}

struct Interface {
  const Region* below = nullptr;  // top of the slab under it
  const Region* above = nullptr;  // bottom of the slab over it
  double z = 0.0;
  std::vector<Ring> below_rings, above_rings;
};

Result<Mesh> mesh_stack_once(const std::vector<Slab>& input, double snap_mm);

}  // namespace

Region slab_section(const Slab& s, double z) {
  if (s.bottom == s.top) return s.bottom;
  const double t = std::clamp((z - s.z0_mm) / (s.z1_mm - s.z0_mm), 0.0, 1.0);
  Region out = s.bottom;
  for (std::size_t l = 0; l < out.size(); ++l)
    for (std::size_t k = 0; k < out[l].size(); ++k) {
      out[l][k].x += t * (s.top[l][k].x - s.bottom[l][k].x);
      out[l][k].y += t * (s.top[l][k].y - s.bottom[l][k].y);
    }
  return out;
}

const Slab* slab_at(const std::vector<Slab>& slabs, double z) {
  for (const Slab& s : slabs)
    if (z > s.z0_mm && z < s.z1_mm) return &s;
  return nullptr;
}

std::vector<BodyPiece> body_pieces(const std::vector<const PartSolid*>& parts) {
  std::vector<BodyPiece> pieces;
  for (std::size_t i = 0; i < parts.size(); ++i)
    for (const Slab& s : parts[i]->slabs) {
      // A ruled slab's top has the bottom's loops, moved: the same pieces, in the same order.
      const std::vector<Region> bottoms = region_pieces(s.bottom), tops = region_pieces(s.top);
      for (std::size_t q = 0; q < bottoms.size(); ++q)
        pieces.push_back({i, s.z0_mm, s.z1_mm, transformed(bottoms[q], parts[i]->rest_mm),
                          transformed(q < tops.size() ? tops[q] : bottoms[q], parts[i]->rest_mm), 0});
    }
  std::vector<std::size_t> root(pieces.size());
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](std::size_t x) {
    while (root[x] != x) x = root[x] = root[root[x]];
    return x;
  };
  auto meets = [](const Region& a, const Region& b, double grow) { return regions_meet(a, b, grow, kBodyJoinAreaMm2); };
  for (std::size_t a = 0; a < pieces.size(); ++a)
    for (std::size_t b = a + 1; b < pieces.size(); ++b) {
      if (find(a) == find(b)) continue;
      const BodyPiece &p = pieces[a], &q = pieces[b];
      bool joined = false;
      if (std::fabs(p.z1_mm - q.z0_mm) < 1e-6) joined = meets(p.top, q.bottom, 0.0);
      else if (std::fabs(q.z1_mm - p.z0_mm) < 1e-6) joined = meets(q.top, p.bottom, 0.0);
      else if (p.part != q.part && std::min(p.z1_mm, q.z1_mm) - std::max(p.z0_mm, q.z0_mm) > 1e-6)
        joined = meets(p.bottom, q.bottom, kBodyTouchMm) || meets(p.top, q.top, kBodyTouchMm);
      if (joined) root[find(a)] = find(b);
    }
  for (std::size_t k = 0; k < pieces.size(); ++k) pieces[k].component = find(k);
  return pieces;
}

Result<Mesh> mesh_stack(const std::vector<Slab>& input) {
  auto closed = [](const Result<Mesh>& m) { return m && is_closed_manifold(*m) && is_closed_manifold_as_float32(*m); };
  Result<Mesh> last = make_error(ErrorCode::Internal, "no mesh");
  for (const double snap : kSnaps) {
    last = mesh_stack_once(input, snap);
    if (closed(last)) return last;
  }
  // Last, the prisms closed by a micrometre (dilated, then eroded back) and made strictly
  // simple: a union of boundaries that nearly coincide can leave loops that touch at a vertex
  // (rack-pinion at --size-mm 100: a hole pinched where the slider's fin runs along its
  // outline), which no snap undoes, and the walls there are used twice. The closing joins
  // material across the pinch by a bridge of that width; nothing else moves by more. Specks
  // (loops under 1e-5 mm², 3 µm square) go too.
  constexpr double kCloseMm = 1e-3, kSimpleMm = 1e-4;
  std::vector<Slab> simple = input;
  bool changed = false;
  for (Slab& s : simple)
    if (s.bottom == s.top) {
      Region r = without_specks(cleaned(offset(offset(s.bottom, kCloseMm, kCloseMm), -kCloseMm, kCloseMm), kSimpleMm, true), 1e-5);
      changed = changed || r != s.bottom;
      s.top = s.bottom = std::move(r);
    }
  if (!changed) return last;
  for (const double snap : kSnaps) {
    auto m = mesh_stack_once(simple, snap);
    if (closed(m)) return m;
  }
  return last;
}

namespace {

Result<Mesh> mesh_stack_once(const std::vector<Slab>& input, double snap_mm) {
  // Near-spikes (a boundary that turns back within a grid step) are zero-width slivers the
  // region kernel can leave; cleaning within kClean removes them. Tapered slabs keep their
  // loops as given (their vertex correspondence matters; they are plain circles).
  constexpr double kClean = 3e-8;
  std::vector<Slab> slabs = input;
  for (Slab& s : slabs)
    if (s.bottom == s.top) s.top = s.bottom = cleaned(s.bottom, kClean, true);
  slabs.erase(std::remove_if(slabs.begin(), slabs.end(), [](const Slab& s) { return s.bottom.empty(); }), slabs.end());
  for (std::size_t k = 0; k < slabs.size(); ++k) {
    const Slab& s = slabs[k];
    if (!(s.z1_mm > s.z0_mm) || s.bottom.size() != s.top.size())
      return make_error(ErrorCode::Internal, fmt::format("slab {}: empty z range or bottom/top loop mismatch", k));
    for (std::size_t l = 0; l < s.bottom.size(); ++l)
      if (s.bottom[l].size() != s.top[l].size() || s.bottom[l].size() < 3)
        return make_error(ErrorCode::Internal, fmt::format("slab {} loop {}: bottom and top vertex counts differ", k, l));
    if (k > 0 && s.z0_mm < slabs[k - 1].z1_mm) return make_error(ErrorCode::Internal, fmt::format("slab {} (z {} to {} mm) overlaps the one below (up to {} mm)", k, s.z0_mm, s.z1_mm, slabs[k - 1].z1_mm));
  }
  // Interfaces: where a slab starts or ends; two slabs that touch share one.
  std::vector<Interface> faces;
  std::vector<std::size_t> bottom_of(slabs.size()), top_of(slabs.size());
  static const Region kEmpty;
  for (std::size_t k = 0; k < slabs.size(); ++k) {
    if (k > 0 && slabs[k].z0_mm == slabs[k - 1].z1_mm) {
      faces.back().above = &slabs[k].bottom;
    } else {
      faces.push_back({&kEmpty, &slabs[k].bottom, slabs[k].z0_mm, {}, {}});
    }
    bottom_of[k] = faces.size() - 1;
    faces.push_back({&slabs[k].top, &kEmpty, slabs[k].z1_mm, {}, {}});
    top_of[k] = faces.size() - 1;
  }
  const double cell = std::max(1e-3, region_extent(slabs) / 512.0);
  VertexPool pool;
  for (Interface& f : faces) {
    const Region up = cleaned(difference(*f.below, *f.above), kClean, true);    // faces +z
    const Region down = cleaned(difference(*f.above, *f.below), kClean, true);  // faces -z
    PointSet ps(cell, snap_mm);
    auto snap_all = [&](const Region& r) {
      std::vector<std::vector<Vec2>> out;
      for (const Loop& l : r) {
        std::vector<Vec2> s;
        s.reserve(l.size());
        for (const Vec2& p : l) s.push_back(ps.add(p));
        out.push_back(std::move(s));
      }
      return out;
    };
    const auto sb = snap_all(*f.below), sa = snap_all(*f.above), su = snap_all(up), sd = snap_all(down);
    for (std::size_t l = 0; l < f.below->size(); ++l) f.below_rings.push_back(refine((*f.below)[l], ps, sb[l]));
    for (std::size_t l = 0; l < f.above->size(); ++l) f.above_rings.push_back(refine((*f.above)[l], ps, sa[l]));
    for (const auto& [cap, snapped, facing_up] : {std::tuple{&up, &su, true}, std::tuple{&down, &sd, false}}) {
      // The cap's boundary as directed edges between pool vertices. Snapping and refining
      // can make a loop run back along itself (a zero-width spike or channel): an edge and
      // its reverse then cancel, which leaves the region as it is.
      std::map<std::pair<int, int>, int> count;
      std::vector<cgal::IdPoint> points;
      std::map<int, int> slot;  // pool id -> index in points
      auto point = [&](Vec2 p) {
        const int id = pool.id(p, f.z);
        auto [it, fresh] = slot.try_emplace(id, static_cast<int>(points.size()));
        if (fresh) points.push_back({p, id});
        return it->second;
      };
      for (std::size_t l = 0; l < cap->size(); ++l) {
        const Ring r = refine((*cap)[l], ps, (*snapped)[l]);
        const std::size_t n = r.points.size();
        for (std::size_t k = 0; k < n; ++k) {
          const int a0 = point(r.points[k]), b0 = point(r.points[(k + 1) % n]);
          if (a0 == b0) continue;
          auto rev = count.find({b0, a0});
          if (rev != count.end() && rev->second > 0) {
            if (--rev->second == 0) count.erase(rev);
          } else {
            ++count[{a0, b0}];
          }
        }
      }
      if (count.empty()) continue;
      std::vector<std::pair<int, int>> edges;
      for (const auto& [e, n] : count)
        for (int k = 0; k < n; ++k) edges.push_back(e);
      auto tris = cgal::triangulate_edges(points, edges);
      if (!tris) return make_error(ErrorCode::Internal, fmt::format("cap at z = {:.3f} mm: its loops cross", f.z));
      for (const auto& t : *tris) {
        if (facing_up) pool.tri(t[0], t[1], t[2]);
        else pool.tri(t[0], t[2], t[1]);
      }
    }
  }
  // Walls: zip the bottom chain of each edge to its top chain.
  for (std::size_t k = 0; k < slabs.size(); ++k) {
    const Interface& fb = faces[bottom_of[k]];
    const Interface& ft = faces[top_of[k]];
    for (std::size_t l = 0; l < slabs[k].bottom.size(); ++l) {
      const Ring& rb = fb.above_rings[l];
      const Ring& rt = ft.below_rings[l];
      const std::size_t n = slabs[k].bottom[l].size();
      for (std::size_t e = 0; e < n; ++e) {
        auto chain = [&](const Ring& r) {
          std::vector<Vec2> c;
          const std::size_t from = r.at[e], to = e + 1 < n ? r.at[e + 1] : r.points.size();
          for (std::size_t i = from; i < to; ++i) c.push_back(r.points[i]);
          c.push_back(e + 1 < n ? r.points[r.at[e + 1]] : r.points[0]);
          return c;
        };
        const std::vector<Vec2> p = chain(rb), q = chain(rt);
        auto param = [](const std::vector<Vec2>& c, std::size_t i) {
          const double dx = c.back().x - c.front().x, dy = c.back().y - c.front().y, l2 = dx * dx + dy * dy;
          if (l2 <= 0.0) return 0.0;
          return ((c[i].x - c.front().x) * dx + (c[i].y - c.front().y) * dy) / l2;
        };
        std::size_t i = 0, j = 0;
        while (i + 1 < p.size() || j + 1 < q.size()) {
          const bool advance_bottom =
              j + 1 >= q.size() || (i + 1 < p.size() && param(p, i + 1) <= param(q, j + 1));
          if (advance_bottom) {
            pool.tri(pool.id(p[i], fb.z), pool.id(p[i + 1], fb.z), pool.id(q[j], ft.z));
            ++i;
          } else {
            pool.tri(pool.id(p[i], fb.z), pool.id(q[j + 1], ft.z), pool.id(q[j], ft.z));
            ++j;
          }
        }
      }
    }
  }
  return pool.take();
}

}  // namespace

bool is_closed_manifold(const Mesh& mesh) {
  if (mesh.triangles.empty()) return false;
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.vertices[static_cast<std::size_t>(t[0])], &b = mesh.vertices[static_cast<std::size_t>(t[1])],
               &c = mesh.vertices[static_cast<std::size_t>(t[2])];
    const Vec3 u{b.x - a.x, b.y - a.y, b.z - a.z}, v{c.x - a.x, c.y - a.y, c.z - a.z};
    const double area2 = std::hypot(u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x);
    if (!(area2 > 1e-14)) return false;
    for (int k = 0; k < 3; ++k)
      if (++directed[{t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]}] > 1) return false;
  }
  for (const auto& [e, n] : directed) {
    auto it = directed.find({e.second, e.first});
    if (it == directed.end() || it->second != 1) return false;
  }
  return true;
}

namespace {

// The vertices as STL and 3MF store them: those that round to one float32 point become one
// vertex of `out` (rounded, or the first one as it was). Returns each vertex's new index.
std::vector<int> float32_points(const Mesh& mesh, Mesh& out, bool rounded) {
  std::map<std::array<float, 3>, int> index;
  std::vector<int> remap(mesh.vertices.size());
  for (std::size_t k = 0; k < mesh.vertices.size(); ++k) {
    const Vec3& v = mesh.vertices[k];
    const std::array<float, 3> key{static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
    auto [it, fresh] = index.try_emplace(key, static_cast<int>(out.vertices.size()));
    if (fresh)
      out.vertices.push_back(rounded ? Vec3{static_cast<double>(key[0]), static_cast<double>(key[1]),
                                            static_cast<double>(key[2])}
                                     : v);
    remap[k] = it->second;
  }
  return remap;
}

}  // namespace

bool is_closed_manifold_as_float32(const Mesh& mesh) {
  // The mesh as STL and 3MF store it: every coordinate rounded to float32, vertices that
  // round to one point merged.
  Mesh f;
  const std::vector<int> remap = float32_points(mesh, f, true);
  f.triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    const std::array<int, 3> u{remap[static_cast<std::size_t>(t[0])], remap[static_cast<std::size_t>(t[1])],
                               remap[static_cast<std::size_t>(t[2])]};
    if (u[0] == u[1] || u[1] == u[2] || u[0] == u[2]) return false;  // collapsed when written
    const Vec3 &a = f.vertices[static_cast<std::size_t>(u[0])], &b = f.vertices[static_cast<std::size_t>(u[1])],
               &c = f.vertices[static_cast<std::size_t>(u[2])];
    // The normal as a reader computes it from the float32 corners.
    const float ux = static_cast<float>(b.x - a.x), uy = static_cast<float>(b.y - a.y), uz = static_cast<float>(b.z - a.z);
    const float vx = static_cast<float>(c.x - a.x), vy = static_cast<float>(c.y - a.y), vz = static_cast<float>(c.z - a.z);
    const float nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    if (nx == 0.0f && ny == 0.0f && nz == 0.0f) return false;
    f.triangles.push_back(u);
  }
  return is_closed_manifold(f);
}

double mesh_volume(const Mesh& mesh) {
  double v6 = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.vertices[static_cast<std::size_t>(t[0])], &b = mesh.vertices[static_cast<std::size_t>(t[1])],
               &c = mesh.vertices[static_cast<std::size_t>(t[2])];
    v6 += a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) + a.z * (b.x * c.y - b.y * c.x);
  }
  return v6 / 6.0;
}

double overhang_area_mm2(const Mesh& mesh, double bed_z_mm, double max_angle_deg) {
  // A face tilted past max_angle_deg from the vertical: its outward normal's z below -sin.
  const double limit = -std::sin(max_angle_deg * std::numbers::pi / 180.0);
  double area = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.vertices[static_cast<std::size_t>(t[0])], &b = mesh.vertices[static_cast<std::size_t>(t[1])],
               &c = mesh.vertices[static_cast<std::size_t>(t[2])];
    if (std::max({a.z, b.z, c.z}) <= bed_z_mm + 0.01) continue;  // on the bed
    const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z, vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    if (len == 0.0 || nz / len >= limit) continue;
    area += -0.5 * nz;  // the projected area (nz < 0)
  }
  return area;
}

int mesh_components(const Mesh& mesh) { return static_cast<int>(mesh_shells(mesh).size()); }

Result<MeasuredMesh> mesh_and_measure(const std::vector<Slab>& slabs) {
  auto mesh = mesh_stack(slabs);
  if (!mesh) return std::unexpected(mesh.error());
  MeasuredMesh out;
  out.mesh = std::move(*mesh);
  out.volume_mm3 = mesh_volume(out.mesh);
  out.closed_manifold = is_closed_manifold(out.mesh) && is_closed_manifold_as_float32(out.mesh);
  out.components = mesh_components(out.mesh);
  return out;
}

std::vector<Mesh> mesh_shells(const Mesh& mesh) {
  // Shells with positive volume: an inner cavity is a shell of the same solid.
  std::vector<int> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x)
      x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  for (const auto& t : mesh.triangles) {
    parent[static_cast<std::size_t>(find(t[1]))] = find(t[0]);
    parent[static_cast<std::size_t>(find(t[2]))] = find(t[0]);
  }
  std::map<int, Mesh> shells;
  for (const auto& t : mesh.triangles) {
    Mesh& m = shells[find(t[0])];
    if (m.vertices.empty()) m.vertices = mesh.vertices;
    m.triangles.push_back(t);
  }
  std::vector<Mesh> out;
  for (auto& [root, m] : shells)
    if (mesh_volume(m) > 0.0) out.push_back(std::move(m));
  return out;
}

bool mesh_self_intersects(const Mesh& mesh) { return cgal::self_intersects(mesh); }

bool meshes_intersect(const Mesh& a, const Mesh& b) { return cgal::meshes_intersect(a, b); }

Mesh welded_as_float32(const Mesh& mesh) {
  Mesh out;
  const std::vector<int> remap = float32_points(mesh, out, false);
  out.triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    const std::array<int, 3> u{remap[static_cast<std::size_t>(t[0])], remap[static_cast<std::size_t>(t[1])],
                               remap[static_cast<std::size_t>(t[2])]};
    if (u[0] == u[1] || u[1] == u[2] || u[0] == u[2]) continue;  // it collapses with the edge it had
    out.triangles.push_back(u);
  }
  return out;
}

Mesh posed(const Mesh& mesh, const Pose2& pose) {
  Mesh out = mesh;
  for (Vec3& v : out.vertices) {
    const Vec2 p = apply(pose, {v.x, v.y});
    v.x = p.x;
    v.y = p.y;
  }
  return out;
}

}  // namespace mechfab
