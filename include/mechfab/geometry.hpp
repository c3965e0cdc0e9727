#pragma once
/// The `geometry` stage (paper §5): each part as a stack of 2D slabs carved by the time
/// sweeps of the parts it includes or touches, with print-in-place axles and fins; and
/// the triangle meshes made from those stacks. Units: millimetres at print scale, z up
/// from the build plate; every solid is in its own part frame (the scene geom's frame
/// scaled to mm) and `rest_mm` places it as assembled.
#include <array>
#include <string>
#include <vector>

#include "mechfab/deadline.hpp"
#include "mechfab/error.hpp"
#include "mechfab/layout.hpp"
#include "mechfab/observations.hpp"
#include "mechfab/polygon.hpp"
#include "mechfab/scene.hpp"
#include "mechfab/trajectory.hpp"

namespace mechfab {

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  friend bool operator==(const Vec3&, const Vec3&) = default;
};

/// An indexed triangle mesh; triangles are counter-clockwise seen from outside.
struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// One z-range of a solid: between z0 and z1 its cross-section goes from `bottom` to
/// `top`. Both have the same loops with the same vertex counts (vertex k of a bottom loop
/// is joined to vertex k of the matching top loop by a ruled wall); a prism has
/// bottom == top. Loops: outer CCW, holes CW, simple and pairwise disjoint.
struct Slab {
  double z0_mm = 0.0;
  double z1_mm = 0.0;
  Region bottom;
  Region top;
};

/// Mesh of a slab stack: closed and consistently oriented when the stack is valid.
[[nodiscard]] Result<Mesh> mesh_stack(const std::vector<Slab>& slabs);

/// Every undirected edge is used by exactly two triangles, once in each direction, and no
/// triangle has (near) zero area.
[[nodiscard]] bool is_closed_manifold(const Mesh& mesh);
/// The same, for the mesh as written to STL and 3MF: coordinates rounded to float32 and the
/// vertices that then coincide merged; a triangle that collapses or has a zero float32
/// normal fails it.
[[nodiscard]] bool is_closed_manifold_as_float32(const Mesh& mesh);
/// Enclosed volume (divergence theorem); positive for an outward-oriented closed mesh.
[[nodiscard]] double mesh_volume(const Mesh& mesh);
/// Connected pieces (triangles sharing a vertex).
[[nodiscard]] int mesh_components(const Mesh& mesh);
/// Those pieces: each closed shell of positive volume with its triangles (inner cavities are
/// not pieces). Each keeps the whole vertex list.
[[nodiscard]] std::vector<Mesh> mesh_shells(const Mesh& mesh);
/// Whether two non-adjacent triangles intersect (CGAL, exact predicates).
[[nodiscard]] bool mesh_self_intersects(const Mesh& mesh);
/// Whether two closed meshes meet (a face of each intersects, or one encloses the other):
/// CGAL, exact predicates. The verification's independent check of its slab replay.
[[nodiscard]] bool meshes_intersect(const Mesh& a, const Mesh& b);
/// The mesh moved by a planar pose (x, y in mm; angle about z).
[[nodiscard]] Mesh posed(const Mesh& mesh, const Pose2& pose_mm);

struct GeometryOptions {
  double scale_mm_per_m = 1000.0;  ///< scene metres -> print millimetres
  double thickness_mm = 2.0;       ///< t: one level
  double spacing_mm = 0.4;         ///< s: the gap between consecutive levels
  double clearance_mm = 0.4;       ///< in-plane gap kept from every sweep that carves a part
  double axle_mm = 5.0;            ///< axle diameter
  double min_wall_mm = 0.8;        ///< thinnest printable wall
  /// Relative poses used for a sweep are at most this far apart (largest point motion), and
  /// one within half of it of an earlier one is skipped; the sampled sweep is dilated by
  /// the clearance plus this step, so the clearance holds for the continuous motion.
  double sweep_step_mm = 0.2;
  /// The recorded frames' spacing (`--sample-mm`): between two frames no point of a part
  /// moves more than this relative to another, so the motion between them is within half
  /// of it of a recorded frame.
  double sample_mm = 0.2;
  /// The build's deadline (`--time-limit-s`), checked before each sweep, each part's solid
  /// and each mesh: TimeLimit once passed. The chassis and verify stages check their own.
  Deadline deadline;
};

/// How much a sampled sweep is dilated beyond the clearance so that it covers the
/// continuous motion: every recorded frame is within `sweep_step_mm` of a sampled placement,
/// the motion between frames within `sample_mm / 2` of a frame, and the rounded offset and
/// the clean-up may each move the boundary in by up to 10 µm and 2 µm.
[[nodiscard]] inline double sweep_allowance_mm(const GeometryOptions& o) {
  return o.sweep_step_mm + 0.5 * o.sample_mm + 0.012;
}

enum class JointKind { IncludedHinge, LayeredHinge, Fixed, Background };

/// A joint as built in 3D.
struct BuiltJoint {
  JointKind kind = JointKind::IncludedHinge;
  NodeId owner = 0;  ///< the part the axle belongs to (kChassisNode: the chassis')
  NodeId other = 0;  ///< the part it passes through (or the fused part)
  Vec2 world_mm;     ///< position at rest
  double z0_mm = 0.0, z1_mm = 0.0;  ///< the axle's extent along z
  bool bulged = false;              ///< a local bulge was added around it
};

struct PartSolid {
  NodeId node = 0;
  std::string name;
  Color color{1.0, 1.0, 1.0, 1.0};
  Pose2 rest_mm;            ///< part frame -> world at rest, mm
  int lo = 0, hi = 0;       ///< depth interval (levels)
  std::vector<Slab> slabs;  ///< bottom to top, merged where consecutive ones are equal
  Mesh mesh;                ///< in the part frame
  double volume_mm3 = 0.0;
  bool closed_manifold = false;
  int components = 0;
  double min_wall_mm = 0.0;   ///< thinnest wall found (0 when not measured)
  bool has_fins = false;
  Region fin;                 ///< part frame: the fin band (the chassis cuts its groove)
  double fin_z0_mm = 0.0, fin_z1_mm = 0.0;
  NodeId absorbed_into = 0;  ///< wholly inside a rigid partner that includes it: no mesh of its own
  std::vector<std::string> problems;  ///< why this part cannot be printed as is
};

struct Geometry {
  std::vector<PartSolid> parts;      ///< scene order
  std::vector<BuiltJoint> joints;
  std::vector<std::string> warnings; ///< e.g. a bulge that touches another part's path
  double sweeps_ms = 0.0;
  double solids_ms = 0.0;
  double meshes_ms = 0.0;
};

/// z of the bottom of `level` and of the top of a part spanning up to `level`, in mm.
[[nodiscard]] double level_bottom_mm(int level, const GeometryOptions& options);
[[nodiscard]] double level_top_mm(int level, const GeometryOptions& options);

/// Builds every part (not the chassis: see the chassis stage). A part that cannot be
/// printed (split in pieces, walls too thin, a mesh not closed) says why in its
/// `problems`; the caller refuses to write meshes then. Errors: NotFabricable without a
/// layout, Internal on a broken mesher invariant.
[[nodiscard]] Result<Geometry> build_geometry(const Scene& scene, const Trajectory& trajectory,
                                              const Observations& observations, const Orientation& orientation,
                                              const Layout& layout, const GeometryOptions& options,
                                              Diagnostics& diagnostics);

}  // namespace mechfab
