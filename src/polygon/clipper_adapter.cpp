// Clipper 6.4.2 adapter: the only file that includes <polyclipping/clipper.hpp>.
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

}  // namespace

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

}  // namespace mechfab
