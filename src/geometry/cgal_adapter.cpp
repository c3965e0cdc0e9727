// CGAL adapter: nothing else in mechfab includes CGAL (it is header-only and heavy to
// compile). Exact predicates, inexact constructions: no construction is used, so the
// answers are exact for the given double coordinates.
#include "cgal_adapter.hpp"

// CGAL's containers trip -Wnull-dereference when inlined here (false positives inside
// CGAL's own iterators); the rest of mechfab keeps the warning.
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/intersection.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <deque>

namespace mechfab::cgal {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<int, K>;  // nesting depth, -1 unknown
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::No_constraint_intersection_tag>;

// Nesting depth of every face: 0 outside everything, +1 across each constraint.
void mark_depths(Cdt& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info() = -1;
  std::deque<std::pair<Cdt::Face_handle, int>> border{{cdt.infinite_face(), 0}};
  while (!border.empty()) {
    auto [start, depth] = border.front();
    border.pop_front();
    if (start->info() != -1) continue;
    std::deque<Cdt::Face_handle> queue{start};
    start->info() = depth;
    while (!queue.empty()) {
      const Cdt::Face_handle f = queue.front();
      queue.pop_front();
      for (int i = 0; i < 3; ++i) {
        const Cdt::Face_handle n = f->neighbor(i);
        if (n->info() != -1) continue;
        if (cdt.is_constrained({f, i})) {
          border.push_back({n, depth + 1});
        } else {
          n->info() = depth;
          queue.push_back(n);
        }
      }
    }
  }
}

}  // namespace

std::optional<std::vector<std::array<int, 3>>> triangulate_edges(const std::vector<IdPoint>& points,
                                                                const std::vector<std::pair<int, int>>& edges) {
  Cdt cdt;
  try {
    std::vector<Cdt::Vertex_handle> vh;
    vh.reserve(points.size());
    for (const IdPoint& q : points) {
      Cdt::Vertex_handle v = cdt.insert(K::Point_2(q.p.x, q.p.y));
      v->info() = q.id;
      vh.push_back(v);
    }
    for (const auto& [a, b] : edges) {
      const auto va = vh[static_cast<std::size_t>(a)], vb = vh[static_cast<std::size_t>(b)];
      if (va != vb) cdt.insert_constraint(va, vb);
    }
  } catch (const std::exception&) {
    return std::nullopt;  // crossing constraints
  }
  mark_depths(cdt);
  std::vector<std::array<int, 3>> out;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    if (f->info() % 2 == 1) out.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
  return out;
}

using SM = CGAL::Surface_mesh<K::Point_3>;

// The mesh as a CGAL surface; nullopt when it is not a valid one (a face CGAL refuses).
std::optional<SM> surface(const Mesh& mesh) {
  SM sm;
  std::vector<SM::Vertex_index> v;
  v.reserve(mesh.vertices.size());
  for (const Vec3& p : mesh.vertices) v.push_back(sm.add_vertex(K::Point_3(p.x, p.y, p.z)));
  for (const auto& t : mesh.triangles) {
    const auto f = sm.add_face(v[static_cast<std::size_t>(t[0])], v[static_cast<std::size_t>(t[1])],
                               v[static_cast<std::size_t>(t[2])]);
    if (f == SM::null_face()) return std::nullopt;
  }
  return sm;
}

bool self_intersects(const Mesh& mesh) {
  const auto sm = surface(mesh);
  if (!sm) return true;  // not a valid surface: treat as broken
  return CGAL::Polygon_mesh_processing::does_self_intersect(*sm);
}

bool meshes_intersect(const Mesh& a, const Mesh& b) {
  const auto sa = surface(a), sb = surface(b);
  if (!sa || !sb) return true;  // not valid surfaces: cannot be told apart, report a meeting
  const bool closed = CGAL::is_closed(*sa) && CGAL::is_closed(*sb);
  return CGAL::Polygon_mesh_processing::do_intersect(
      *sa, *sb, CGAL::parameters::do_overlap_test_of_bounded_sides(closed), CGAL::parameters::default_values());
}

}  // namespace mechfab::cgal
