#pragma once
// The one file that includes CGAL (cgal_adapter.cpp): constrained triangulation of planar
// caps, the self-intersection test of meshes and the intersection test of two meshes.
#include <array>
#include <optional>
#include <vector>

#include "mechfab/geometry.hpp"

namespace mechfab::cgal {

struct IdPoint {
  Vec2 p;
  int id = 0;  ///< the caller's vertex index
};

/// Triangulates the region bounded by `edges` (pairs of indices into `points`; closed,
/// pairwise non-crossing; filled by parity; a point set may repeat a position, equal
/// positions are one vertex) using exactly those points, no new ones. Triangles CCW, as
/// caller ids. Empty optional when the edges cross (the triangulation would need new points).
[[nodiscard]] std::optional<std::vector<std::array<int, 3>>> triangulate_edges(const std::vector<IdPoint>& points,
                                                                              const std::vector<std::pair<int, int>>& edges);

/// Whether two triangles that share no vertex intersect, or two that do share one meet
/// elsewhere (CGAL's polygon mesh processing, exact predicates).
[[nodiscard]] bool self_intersects(const Mesh& mesh);

/// Whether two closed meshes meet: a face of one intersects a face of the other, or one
/// encloses the other (CGAL's polygon mesh processing, exact predicates).
[[nodiscard]] bool meshes_intersect(const Mesh& a, const Mesh& b);

}  // namespace mechfab::cgal
