#pragma once
/// The 2D polygon kernel shared by every stage (Clipper behind src/polygon/clipper_adapter.cpp).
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
