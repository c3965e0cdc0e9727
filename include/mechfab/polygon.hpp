#pragma once
/// The 2D polygon kernel shared by every stage (Clipper behind src/polygon/clipper_adapter.cpp).
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "mechfab/scene.hpp"

namespace mechfab {

/// A simple polygon: outer loop CCW, holes CW, no two edges crossing.
struct PolygonWithHoles {
  Loop outer;
  std::vector<Loop> holes;
};

/// Fills `loops` with the non-zero winding rule (how Algodoo fills a self-crossing outline)
/// and returns the simple polygons that result. Coordinates are snapped to `precision`
/// (the same unit as the loops) for the exact integer arithmetic of the clipper.
[[nodiscard]] std::vector<PolygonWithHoles> resolve_nonzero(const std::vector<Loop>& loops,
                                                            double precision = 1e-9);

}  // namespace mechfab

namespace mechfab {

/// The first pair of edges that cross (at a point interior to both) or overlap along a
/// length, described in words; nullopt for a simple or merely self-touching outline
/// (loops sharing a vertex or a vertex lying on an edge, as Algodoo's own saves do).
/// Uses a uniform grid over the edges: about n·k tests for n edges instead of n²/2.
[[nodiscard]] std::optional<std::string> find_crossing(const std::vector<Loop>& loops);

/// +1 inside `loop`, 0 within `tolerance` of its boundary, -1 outside.
[[nodiscard]] int locate_point(Vec2 p, const Loop& loop, double tolerance);

}  // namespace mechfab

namespace mechfab {

/// Splits a polygon (loop 0 outer, further loops holes) into convex pieces of at most
/// `max_vertices` vertices, CCW. For collision shapes; the union equals the polygon.
[[nodiscard]] std::vector<Loop> convex_decomposition(const std::vector<Loop>& loops, std::size_t max_vertices = 8);

/// A planar region as loops filled with the non-zero rule (outer CCW, holes CW).
using Region = std::vector<Loop>;

/// A rigid placement: rotate by `angle_rad` then translate by (x_m, y_m).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double angle_rad = 0.0;
  friend bool operator==(const Pose2&, const Pose2&) = default;
};

/// An angle brought into [-pi, pi] (rad), as std::remainder(angle, 2 pi) gives it up to
/// rounding, at a fraction of its cost (the sweeps and the verification call it per frame).
/// Angles beyond 1e15 turns, infinite or NaN go to std::remainder (a cast of them is undefined).
[[nodiscard]] inline double wrapped_angle_rad(double angle_rad) {
  constexpr double kTurn = 6.283185307179586;
  const double turns = angle_rad * (1.0 / kTurn);  // rounded by a cast, which compiles inline
  if (!(std::fabs(turns) < 1e15)) return std::remainder(angle_rad, kTurn);
  return angle_rad - kTurn * static_cast<double>(static_cast<long long>(turns + (turns >= 0.0 ? 0.5 : -0.5)));
}

[[nodiscard]] Vec2 apply(const Pose2& pose, Vec2 p);
[[nodiscard]] Pose2 compose(const Pose2& a, const Pose2& b);  ///< a ∘ b: first b, then a
[[nodiscard]] Pose2 inverse(const Pose2& pose);
[[nodiscard]] Region transformed(const Region& region, const Pose2& pose);
/// The pose with its translation times `k` (scene metres to millimetres at print scale).
[[nodiscard]] Pose2 scaled(Pose2 pose, double k);
/// A geom's filled outline in its frame, times `k` (the union: a self-intersecting polygon
/// filled as Algodoo fills it).
[[nodiscard]] Region scaled_outline(const Geom& geom, double k, int circle_segments = 96);

/// Total filled area of a region (sum of signed loop areas).
[[nodiscard]] double region_area(const Region& region);
[[nodiscard]] Region intersection(const Region& a, const Region& b);
[[nodiscard]] Region difference(const Region& a, const Region& b);
/// Union of many regions (the time sweep of a part is the union of its poses).
[[nodiscard]] Region union_of(const std::vector<Region>& regions);
/// The region grown by `delta` (shrunk when negative), round corners within
/// `arc_tolerance` of true arcs. Same length unit as the region.
[[nodiscard]] Region offset(const Region& region, double delta, double arc_tolerance);
/// Union of a region's pieces, simplified: no boundary point moves more than `distance`
/// (Douglas–Peucker per loop), duplicate and collinear vertices dropped. Same length unit
/// as the region. `strictly_simple`: no
/// loop touches itself or another (slower: quadratic on large regions).
[[nodiscard]] Region cleaned(const Region& region, double distance, bool strictly_simple = false);
/// The loop with every point rounded to the region kernel's grid, exactly as the kernel's
/// own results are (a loop used next to kernel results must be on the same grid).
[[nodiscard]] Loop on_grid(const Loop& loop);
/// Douglas–Peucker simplification of a closed loop: no removed vertex lies farther than
/// `tolerance` from the result. Keeps at least 3 vertices.
[[nodiscard]] Loop simplified(const Loop& loop, double tolerance);

/// The region cut to a box. A single loop is clipped by Sutherland–Hodgman (no clipper call;
/// it may come back with edges along the box, which the non-zero rule of the other operations
/// fills correctly); a region with holes is intersected exactly (clipped holes along the box's
/// edges did not survive a union of many of them).
[[nodiscard]] Region clipped_to_box(const Region& region, const Box2& box);
/// The region without its loops of less than `min_area_mm2` (in absolute value): specks and
/// pinholes far below what a printer resolves, which unions and differences leave along
/// boundaries that nearly coincide, and which a cap triangulation turns into triangles of no
/// area (the mesh then fails to close).
[[nodiscard]] Region without_specks(const Region& region, double min_area_mm2);
/// A region's connected pieces: each outer loop with the holes whose smallest enclosing
/// outer loop it is.
[[nodiscard]] std::vector<Region> region_pieces(const Region& region);
/// Whether the region has a feature (wall, tooth, spike, neck) thinner than `width`: an
/// opening by a disc of that diameter (shrink by width/2, grow back) leaves a piece of more
/// than `min_area` of the region uncovered. Monotone in `width`. A wall of width t and
/// length L is a piece of t·L once width > t; a convex corner of angle θ leaves
/// (width/2)²·(cot(θ/2) − (π − θ)/2), so corners count only once that exceeds `min_area`.
[[nodiscard]] bool has_feature_thinner_than(const Region& region, double width, double min_area);
/// The widest w ≤ `cap` with no feature thinner than w (bisection to within cap / 128);
/// `cap` when there is none thinner than that. Same length unit as the region.
[[nodiscard]] double thinnest_feature(const Region& region, double cap, double min_area);

/// Axis-aligned bounds of a region.
[[nodiscard]] Box2 bounds(const Region& region);
/// Whether `a`, grown by `grow` (0: as it is), and `b` have more than `min_area` in common:
/// two faces that overlap, or touch within `grow`. Bounds that are further apart say no
/// at once.
[[nodiscard]] bool regions_meet(const Region& a, const Region& b, double grow, double min_area);
/// Farthest loop point from the origin of the region's frame (0 for an empty region).
[[nodiscard]] double radius_of(const Region& region);

/// Which way a generated loop turns: counter-clockwise (an outer loop) or clockwise (a hole).
enum class Turn { Ccw, Cw };
/// The regular polygon of `segments` vertices circumscribing the circle (centre, radius):
/// the true circle lies inside it. Its first vertex is at angle 0; on the kernel's grid.
[[nodiscard]] Loop circle(Vec2 centre, double radius, int segments = 48, Turn turn = Turn::Ccw);

/// Where the edge a→b crosses the horizontal line at height y: the crossing's x and +1 for
/// an edge going up, -1 going down; nullopt when it does not cross. Half-open in y (an end
/// exactly at y counts as below the line), so a line through a vertex crosses one of its
/// two edges, and a closed loop is crossed as often upwards as downwards.
struct EdgeCrossing {
  double x = 0.0;
  int direction = 0;
};
[[nodiscard]] inline std::optional<EdgeCrossing> crossing_at_height(Vec2 a, Vec2 b, double y) {
  if ((a.y <= y) == (b.y <= y)) return std::nullopt;
  return EdgeCrossing{a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y), b.y > a.y ? 1 : -1};
}
/// The edge a→b's share of the winding number of the loop at q: its signed crossing of the
/// ray from q towards +x (a crossing exactly at q does not count). Inline: the grids of the
/// verify stage sum it in their innermost loop.
[[nodiscard]] inline int winding_step(Vec2 q, Vec2 a, Vec2 b) {
  const std::optional<EdgeCrossing> c = crossing_at_height(a, b, q.y);
  return c && c->x > q.x ? c->direction : 0;
}
/// Whether q lies in the region by the non-zero rule every `Region` is filled with (the
/// winding number of its loops at q, summed, is not 0). A point on the boundary comes out
/// either way; use `locate_point` where the boundary matters.
[[nodiscard]] bool inside_region(Vec2 q, const Region& region);
/// Distance from q to the region: 0 inside (non-zero rule), else to its nearest edge.
[[nodiscard]] double distance_to_region(Vec2 q, const Region& region);
/// Whether two regions may share a point: false only when they are proven apart (no edge of
/// one touches an edge of the other, and no loop of one lies inside the other). Edges that
/// touch or are collinear count as meeting. No allocation: a test before `intersection`.
[[nodiscard]] bool regions_meet(const Region& a, const Region& b);
/// The distance between two regions: 0 where `regions_meet`, else the least distance from a
/// vertex of one to an edge of the other (where disjoint polygons come closest).
[[nodiscard]] double region_gap(const Region& a, const Region& b);
/// Whether the loop is convex and counter-clockwise (collinear vertices allowed).
[[nodiscard]] bool is_convex(const Loop& loop);
/// The area of the intersection of a simple loop (either orientation, convex or not) and a
/// convex CCW loop (`is_convex`), by clipping the first by each edge of the second in
/// doubles: the cheap path where `intersection` would be a Clipper call per frame.
[[nodiscard]] double clipped_area(const Loop& subject, const Loop& convex);

}  // namespace mechfab
