// Clipper 6.4.2 adapter: the only file that includes <polyclipping/clipper.hpp>.
#include <algorithm>
#include <cmath>

#include <polyclipping/clipper.hpp>

#include "mechfab/polygon.hpp"

namespace mechfab {
namespace {

ClipperLib::Path to_path(const Loop& loop, double scale) {
  ClipperLib::Path path;
  path.reserve(loop.size());
  for (const Vec2& p : loop)
    path.emplace_back(static_cast<ClipperLib::cInt>(std::llround(p.x * scale)),
                      static_cast<ClipperLib::cInt>(std::llround(p.y * scale)));
  return path;
}

Loop to_loop(const ClipperLib::Path& path, double inv_scale) {
  Loop loop;
  loop.reserve(path.size());
  for (const ClipperLib::IntPoint& p : path)
    loop.push_back({static_cast<double>(p.X) * inv_scale, static_cast<double>(p.Y) * inv_scale});
  return loop;
}

void orient(Loop& loop, bool ccw) {
  if ((signed_area(loop) > 0) != ccw) std::reverse(loop.begin(), loop.end());
}

// Outer nodes become polygons; their children are holes; a hole's children are new outers.
void collect(const ClipperLib::PolyNode& node, double inv_scale, std::vector<PolygonWithHoles>& out) {
  for (const ClipperLib::PolyNode* child : node.Childs) {
    PolygonWithHoles poly;
    poly.outer = to_loop(child->Contour, inv_scale);
    orient(poly.outer, true);
    for (const ClipperLib::PolyNode* hole : child->Childs) {
      Loop h = to_loop(hole->Contour, inv_scale);
      orient(h, false);
      poly.holes.push_back(std::move(h));
      collect(*hole, inv_scale, out);
    }
    out.push_back(std::move(poly));
  }
}

// One fixed grid for every region operation: 1e-8 m (10 nm), far below anything printable,
// and coordinates up to 1e5 m stay inside Clipper's 62-bit range.
constexpr double kScale = 1e8;

ClipperLib::Paths to_paths(const Region& region) {
  ClipperLib::Paths out;
  out.reserve(region.size());
  for (const Loop& l : region) out.push_back(to_path(l, kScale));
  return out;
}

Region to_region(const ClipperLib::Paths& paths) {
  Region out;
  out.reserve(paths.size());
  for (const auto& p : paths) out.push_back(to_loop(p, 1.0 / kScale));
  return out;
}

Region boolean(const Region& a, const Region& b, ClipperLib::ClipType type) {
  ClipperLib::Clipper clipper;
  clipper.AddPaths(to_paths(a), ClipperLib::ptSubject, true);
  clipper.AddPaths(to_paths(b), ClipperLib::ptClip, true);
  ClipperLib::Paths out;
  clipper.Execute(type, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  return to_region(out);
}

}  // namespace

Region intersection(const Region& a, const Region& b) { return boolean(a, b, ClipperLib::ctIntersection); }
Region difference(const Region& a, const Region& b) { return boolean(a, b, ClipperLib::ctDifference); }

Region union_of(const std::vector<Region>& regions) {
  // Pairwise reduction keeps each Clipper call small: a sweep of thousands of poses as one
  // call is much slower than a balanced tree of unions.
  std::vector<ClipperLib::Paths> level;
  level.reserve(regions.size());
  for (const Region& r : regions) level.push_back(to_paths(r));
  while (level.size() > 1) {
    std::vector<ClipperLib::Paths> next;
    next.reserve(level.size() / 2 + 1);
    for (std::size_t i = 0; i < level.size(); i += 2) {
      ClipperLib::Clipper clipper;
      clipper.AddPaths(level[i], ClipperLib::ptSubject, true);
      if (i + 1 < level.size()) clipper.AddPaths(level[i + 1], ClipperLib::ptClip, true);
      ClipperLib::Paths out;
      clipper.Execute(ClipperLib::ctUnion, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
      next.push_back(std::move(out));
    }
    level = std::move(next);
  }
  return level.empty() ? Region{} : to_region(level.front());
}

std::vector<PolygonWithHoles> resolve_nonzero(const std::vector<Loop>& loops, double precision) {
  const double scale = 1.0 / precision;
  ClipperLib::Clipper clipper;
  for (const Loop& loop : loops) clipper.AddPath(to_path(loop, scale), ClipperLib::ptSubject, true);
  ClipperLib::PolyTree tree;
  clipper.Execute(ClipperLib::ctUnion, tree, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  std::vector<PolygonWithHoles> out;
  collect(tree, precision, out);
  return out;
}

// The union of a region's own loops under the non-zero rule (not "strictly simple": that
// clean-up is quadratic on large sweeps and nothing here needs it).
ClipperLib::Paths normalised(const ClipperLib::Paths& paths) {
  ClipperLib::Clipper clipper;
  clipper.AddPaths(paths, ClipperLib::ptSubject, true);
  ClipperLib::Paths out;
  clipper.Execute(ClipperLib::ctUnion, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  return out;
}

Region offset(const Region& region, double delta, double arc_tolerance) {
  ClipperLib::ClipperOffset off(2.0, std::max(arc_tolerance, 1.0 / kScale) * kScale);
  // Normalise first: offsetting overlapping loops would add them up.
  const ClipperLib::Paths simple = normalised(to_paths(region));
  off.AddPaths(simple, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
  ClipperLib::Paths out;
  off.Execute(out, delta * kScale);
  return to_region(out);
}

Loop on_grid(const Loop& loop) { return to_loop(to_path(loop, kScale), 1.0 / kScale); }

namespace {

// Clipper's clean-up at `distance`, then the union (or, `strictly_simple`, loops that touch
// nothing), without the loops that cleaning reduced to fewer than three vertices.
Region finish_clean(ClipperLib::Paths paths, double distance, bool strictly_simple) {
  ClipperLib::CleanPolygons(paths, distance * kScale);
  ClipperLib::Paths out;
  if (strictly_simple) {
    ClipperLib::SimplifyPolygons(paths, out, ClipperLib::pftNonZero);
  } else {
    out = normalised(paths);
  }
  out.erase(std::remove_if(out.begin(), out.end(), [](const ClipperLib::Path& p) { return p.size() < 3; }), out.end());
  return to_region(out);
}

}  // namespace

Region cleaned(const Region& region, double distance, bool strictly_simple) {
  // Clipper's CleanPolygons is not used at `distance` itself: it drops a vertex near its
  // neighbours' chord, then judges the next against the new chord, so on a densely sampled
  // curve (a sweep's union: 10^5 vertices 10^-3 mm apart) the deviation adds up. A disc swept
  // through a turn came back as a 16-gon 0.45 mm inside the true arc, and the chassis cut by
  // it came 0.15 mm from a crank that must keep 0.4 mm. Douglas–Peucker bounds the deviation
  // by `distance`, as does merging vertices closer than it; Clipper then cleans at a
  // micrometre only (spikes that turn back within a few grid steps, near duplicates), where
  // its rules cannot add up to anything that matters. Below a micrometre it is used alone.
  constexpr double kClipperOnlyMm = 1e-6;
  ClipperLib::Paths simple = normalised(to_paths(region));
  if (distance <= kClipperOnlyMm) return finish_clean(std::move(simple), distance, strictly_simple);
  Region loops = to_region(simple);
  for (Loop& l : loops) {
    l = simplified(l, distance);
    // Vertices within `distance` of the last one kept merge into it (each dropped vertex is
    // that close to a kept one): no two survive closer than float precision can store.
    Loop merged;
    for (const Vec2& p : l)
      if (merged.empty() || std::hypot(p.x - merged.back().x, p.y - merged.back().y) > distance) merged.push_back(p);
    while (merged.size() > 3 && std::hypot(merged.front().x - merged.back().x, merged.front().y - merged.back().y) <= distance)
      merged.pop_back();
    l = std::move(merged);
  }
  return finish_clean(to_paths(loops), kClipperOnlyMm, strictly_simple);
}

}  // namespace mechfab
