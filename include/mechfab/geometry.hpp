#pragma once
/// The `geometry` stage (paper §5): each part as a stack of 2D slabs carved by the time
/// sweeps of the parts it includes or touches, with print-in-place axles and fins; and
/// the triangle meshes made from those stacks. Units: millimetres at print scale, z up
/// from the build plate; every solid is in its own part frame (the scene geom's frame
/// scaled to mm) and `rest_mm` places it as assembled.
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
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
  friend bool operator==(const Slab&, const Slab&) = default;
};

/// The cross-section of a slab at height z (ruled walls: corresponding vertices interpolate).
[[nodiscard]] Region slab_section(const Slab& slab, double z_mm);
/// The slab whose open z-range holds z (nullptr: none).
[[nodiscard]] const Slab* slab_at(const std::vector<Slab>& slabs, double z_mm);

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
/// What a slicer must hold up under an in-place print: the area, projected on the bed, of
/// the faces that look down more than `max_angle_deg` from the vertical, but those lying on
/// the bed (`bed_z_mm`, within 0.01 mm), in mm² (issue 19, item 3).
[[nodiscard]] double overhang_area_mm2(const Mesh& mesh, double bed_z_mm = 0.0, double max_angle_deg = 45.0);
/// Connected pieces (triangles sharing a vertex).
[[nodiscard]] int mesh_components(const Mesh& mesh);
/// Those pieces: each closed shell of positive volume with its triangles (inner cavities are
/// not pieces). Each keeps the whole vertex list.
[[nodiscard]] std::vector<Mesh> mesh_shells(const Mesh& mesh);

/// A slab stack meshed and measured as the stages keep a solid: its mesh, volume, whether it
/// is a closed 2-manifold as computed and as written (float32), and its connected pieces.
struct MeasuredMesh {
  Mesh mesh;
  double volume_mm3 = 0.0;
  bool closed_manifold = false;
  int components = 0;
};
[[nodiscard]] Result<MeasuredMesh> mesh_and_measure(const std::vector<Slab>& slabs);
/// Whether two non-adjacent triangles intersect (CGAL, exact predicates).
[[nodiscard]] bool mesh_self_intersects(const Mesh& mesh);
/// Whether two closed meshes meet (a face of each intersects, or one encloses the other):
/// CGAL, exact predicates. The verification's independent check of its slab replay.
[[nodiscard]] bool meshes_intersect(const Mesh& a, const Mesh& b);
/// The mesh moved by a planar pose (x, y in mm; angle about z).
[[nodiscard]] Mesh posed(const Mesh& mesh, const Pose2& pose_mm);
/// The mesh as STL and 3MF store it, made so: the vertices that round to one float32 point
/// merged (the first one kept) and the triangles that collapse with the edge between them
/// dropped. A part turned into its place in the assembly can bring two vertices of its own
/// closed mesh within float32's resolution of each other.
[[nodiscard]] Mesh welded_as_float32(const Mesh& mesh);

/// How the printed mechanism is turned where Algodoo's motor turned it (`--drive`).
enum class DriveKind {
  None,    ///< no drive: the motor's part turns on the chassis' axle like any other
  Handle,  ///< the part's own shaft up through the top wall, ending in a knob with a crank pin
  Socket,  ///< the shaft ends in a hub with a 3 mm D-shaft socket, under a mount for an N20 gear motor
};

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
  /// `--drive`: what a hand or a motor turns the printed mechanism by (see `Drive`). The
  /// library builds none unless asked; `mechfab build` asks for a handle.
  DriveKind drive = DriveKind::None;
  /// Parts whose drive is not to be built, with the reason (the build found that the drive
  /// leaves the chassis in pieces or fails the verification, and keeps the chassis' axle).
  std::map<NodeId, std::string> refused_drives;
  /// The build's deadline (`--time-limit-s`), checked before each sweep, each part's solid
  /// and each mesh: TimeLimit once passed. The chassis and verify stages check their own.
  Deadline deadline;
  Progress progress;  ///< the parts swept, built and meshed so far
  /// Threads for the sweeps (0: the machine's cores, at most 4). The result is the same
  /// whatever the count (each sweep is computed on its own and merged in a fixed order).
  unsigned threads = 0;
};

/// How much a sampled sweep is dilated beyond the clearance so that it covers the
/// continuous motion: every recorded frame is within `sweep_step_mm` of a sampled placement,
/// the motion between frames within `sample_mm / 2` of a frame, and the rounded offset and
/// the clean-up may each move the boundary in by up to 10 µm and 2 µm.
[[nodiscard]] inline double sweep_allowance_mm(const GeometryOptions& o) {
  return o.sweep_step_mm + 0.5 * o.sample_mm + 0.012;
}

/// `Drive`: the motor's part turning on its own shaft in the chassis walls (owner: the part,
/// other: kChassisNode).
enum class JointKind { IncludedHinge, LayeredHinge, Fixed, Background, Drive };

/// A joint as built in 3D.
struct BuiltJoint {
  JointKind kind = JointKind::IncludedHinge;
  NodeId owner = 0;  ///< the part the axle belongs to (kChassisNode: the chassis')
  NodeId other = 0;  ///< the part it passes through (or the fused part)
  Vec2 world_mm;     ///< position at rest
  double z0_mm = 0.0, z1_mm = 0.0;  ///< the axle's extent along z
  bool bulged = false;              ///< a local bulge was added around it
  friend bool operator==(const BuiltJoint&, const BuiltJoint&) = default;
};

/// The drive of one motor between a part and the background: the part's own shaft, from the
/// bed (or from the part, when another part's path crosses below it) up through the
/// chassis' top wall and a bearing sleeve on it, ending above them in a knob with a crank
/// pin (a 45° cone under it, so it prints without support) or in a socket hub. The chassis
/// cuts its bearing holes (the shaft's disc with the clearance), stands the sleeve on its
/// top wall and builds no axle there. Millimetres.
struct Drive {
  NodeId part = 0;                  ///< the part the motor turns
  DriveKind kind = DriveKind::Handle;
  Vec2 world_mm;                    ///< the axis, at rest
  bool built = false;
  std::string reason;               ///< why not built, in the maker's words
  double shaft_z0_mm = 0.0;         ///< the shaft's bottom (0: it stands on the bed)
  double top_wall_z1_mm = 0.0;      ///< the top of the chassis' top wall it passes through
  /// The top of the bearing sleeve the chassis stands on its top wall round the shaft (the
  /// wall and the sleeve make a bearing `bearing_z1_mm - top_wall_z1_mm + t` long).
  double bearing_z1_mm = 0.0;
  double head_z0_mm = 0.0;          ///< where the knob's (hub's) cone starts, one spacing above the sleeve
  double head_z1_mm = 0.0;          ///< the top of the knob and its pin (of the hub)
  double head_radius_mm = 0.0;      ///< the knob's (hub's) radius
  Vec2 pin_mm;                      ///< the crank pin's centre in the part frame (handle)
  double pin_radius_mm = 0.0;
  double socket_depth_mm = 0.0;     ///< socket: the D-hole's depth from the hub's top
  friend bool operator==(const Drive&, const Drive&) = default;
};

/// `--drive socket`: an N20 gear motor (gearbox 12 × 10 mm, output shaft Ø3 mm with a flat,
/// 10 mm long) stands on a mount the chassis builds above its top wall: a block with a well
/// round the drive's hub, and on it a pocket the gearbox slides into (with a fit), its face
/// `face_gap_mm` above the hub so that the shaft reaches into the socket. Millimetres.
struct MotorMountSize {
  static constexpr double gearbox_x_mm = 12.0, gearbox_y_mm = 10.0;
  static constexpr double fit_mm = 0.2;           ///< each side of the gearbox, in the pocket
  static constexpr double wall_mm = 2.0;          ///< the pocket's walls
  static constexpr double face_gap_mm = 2.5;      ///< the gearbox face above the hub's top
  static constexpr double pocket_depth_mm = 8.0;  ///< how much of the gearbox the pocket holds
  static constexpr double half_x_mm = 0.5 * gearbox_x_mm + fit_mm + wall_mm;
  static constexpr double half_y_mm = 0.5 * gearbox_y_mm + fit_mm + wall_mm;
};

/// A part whose path splits another one (see `PartSolid::split_by`): carving by its sweep
/// leaves the other part's level empty or in more pieces than without it.
struct SplitCause {
  NodeId by = 0;                    ///< the part whose path cuts
  double z0_mm = 0.0, z1_mm = 0.0;  ///< the levels it cuts, bottom of the lowest to top of the highest
  int first_frame = -1, last_frame = -1;  ///< the first and last frame where its outline crosses the part's (-1: none)
  bool included = false;            ///< the carved part includes it (a layout rule): another layout may avoid the split
  /// The part whose carving by `by` cuts the piece off, when not the split part itself: a
  /// rigid partner beside a piece of a part fused inside it (0: the split part).
  NodeId carved = 0;
  friend bool operator==(const SplitCause&, const SplitCause&) = default;
};

/// A feature thinner than `--min-wall-mm` (a wall, tooth or spike) grown into the free
/// space the motion leaves around it, over one z-range of a part. Millimetres.
struct Thickening {
  double z0_mm = 0.0, z1_mm = 0.0;
  double thinnest_mm = 0.0;  ///< the thinnest feature there before
  double grown_mm = 0.0;     ///< the largest distance a thin piece grew by
  double added_mm2 = 0.0;    ///< area added at each height of the range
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
  NodeId absorbed_into = 0;  ///< wholly inside a rigid partner (that includes it, or that it gives way to): no mesh of its own
  std::vector<SplitCause> split_by;  ///< when carving splits it: the parts whose paths do it
  std::vector<Thickening> thickened;  ///< thin features grown into free space, bottom to top
  std::vector<std::string> problems;  ///< why this part cannot be printed as is
};

/// Less common area than this (mm²) does not join two pieces of a rigid body.
inline constexpr double kBodyJoinAreaMm2 = 1e-4;
/// Faces of two parts of a rigid body this close (mm) touch (the meshes are float32).
inline constexpr double kBodyTouchMm = 5e-3;

/// One connected piece of a slab of a rigid body's part, placed as assembled (world, at rest).
struct BodyPiece {
  std::size_t part = 0;  ///< index into the parts given to body_pieces
  double z0_mm = 0.0, z1_mm = 0.0;
  Region bottom, top;
  std::size_t component = 0;  ///< the connected solid it belongs to: the index of one of its pieces
};

/// The pieces of a rigid body printed as `parts`, and how they connect: a piece joins the one
/// it sits on where they have common area, and a piece of another part at a common height
/// where the two overlap or touch face to face. The geometry and the verification both judge
/// a body whole by it.
[[nodiscard]] std::vector<BodyPiece> body_pieces(const std::vector<const PartSolid*>& parts);

/// The geometry's plan (plan_parts): what each part is made of and what carves it, before any
/// sweep or carving is done. Plain data in millimetres, each part's in its own frame (as
/// `PartSolid`'s), z up from the bed; build_solids makes the solids from it alone (with the
/// scene's colours and the motion). It is dumped in geometry.json ("plan") and read back.
struct PlannedRound {  ///< a round hole cut through, or a round solid (an axle) added over, a z-range
  Vec2 centre_mm;
  double z0_mm = 0.0, z1_mm = 0.0;
  double r0_mm = 0.0, r1_mm = 0.0;  ///< the radius at z0 and at z1: tapered (a cone) when they differ
  friend bool operator==(const PlannedRound&, const PlannedRound&) = default;
};

struct PlannedRegion {  ///< material added (a fuse to a rigid partner, a fin) or cut out (a pocket) over a z-range
  double z0_mm = 0.0, z1_mm = 0.0;
  Region region;
  friend bool operator==(const PlannedRegion&, const PlannedRegion&) = default;
};

struct PlannedCut {  ///< carved, over a z-range, by the path of `by` (or, `exact`, by its outline at rest: a rigid partner)
  NodeId by = 0;
  double z0_mm = 0.0, z1_mm = 0.0;
  bool exact = false;
  friend bool operator==(const PlannedCut&, const PlannedCut&) = default;
};

struct PlannedBulge {  ///< material added round a hinge where the part is narrower than its axle needs
  NodeId partner = 0;  ///< the part on the other side of the hinge (kChassisNode: the chassis' axle)
  Vec2 centre_mm;
  double radius_mm = 0.0;
  Region added;        ///< what it added to the outline as drawn
  friend bool operator==(const PlannedBulge&, const PlannedBulge&) = default;
};

struct PartPlan {
  NodeId node = 0;
  std::int64_t body = 0;  ///< the Algodoo body (0: none): parts of one body are rigid partners
  Interval levels;
  Region outline;                     ///< as drawn, scaled, with the bulges
  std::vector<PlannedRound> holes;    ///< round holes (the clearance holes and cones of axles)
  std::vector<PlannedRound> discs;    ///< round solids (its axles, a drive's shaft and knob)
  std::vector<PlannedRegion> fuses;   ///< bridges to a rigid partner on the level below
  std::vector<PlannedRegion> pockets; ///< cavities (a motor socket's D-hole)
  std::vector<PlannedRegion> fin;     ///< at most one: the fin that keeps a sliding part at its depth
  std::vector<PlannedCut> cuts;       ///< in the order they are applied (paths, then exact outlines)
  std::vector<PlannedBulge> bulges;
  std::vector<std::string> problems;  ///< found while planning (a hinge with no axle, joints too close)
  friend bool operator==(const PartPlan&, const PartPlan&) = default;
};

struct PlannedPin {  ///< two parts on one pin: their sweeps turn them about it, drift taken out
  NodeId a = 0, b = 0;
  Vec2 at_a_mm, at_b_mm;  ///< the pin in each part's frame
  friend bool operator==(const PlannedPin&, const PlannedPin&) = default;
};

struct GeometryPlan {
  std::vector<PartPlan> parts;        ///< observation order
  std::vector<BuiltJoint> joints;
  std::vector<Drive> drives;
  std::vector<std::string> warnings;  ///< said while planning (a drive not built)
  std::vector<PlannedPin> pins;
  std::vector<std::pair<NodeId, NodeId>> includes;   ///< (a, b): a includes b, directly or not
  std::vector<std::pair<NodeId, NodeId>> gives_way;  ///< (a, b): rigid partner a gives way to b on their common levels
  std::vector<std::pair<NodeId, NodeId>> contacts;   ///< pairs in contact: each carved by the other with half the clearance
  std::vector<Vec2> layered_pins_mm;  ///< world, at rest: the pins between adjacent levels
  friend bool operator==(const GeometryPlan&, const GeometryPlan&) = default;
};

struct Geometry {
  std::vector<PartSolid> parts;      ///< scene order
  std::vector<BuiltJoint> joints;
  std::vector<Drive> drives;         ///< one per motor on the background (when a drive is asked for)
  std::vector<std::string> warnings; ///< e.g. a bulge that touches another part's path
  GeometryPlan plan;                 ///< what the solids were built from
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
/// Problems over all parts (`PartSolid::problems`): which of two builds of the same layout,
/// or of two layouts, leaves less to refuse.
[[nodiscard]] std::size_t problem_count(const Geometry& geometry);

/// The plan alone (see GeometryPlan), and the solids from a plan: build_geometry is
/// build_solids(plan_parts(...)), with a second plan whose layered pins point the other way
/// up where the first one's cones found no room. `upward_pins_mm`: those pins (world, at rest).
[[nodiscard]] Result<GeometryPlan> plan_parts(const Scene& scene, const Trajectory& trajectory,
                                              const Observations& observations, const Orientation& orientation,
                                              const Layout& layout, const GeometryOptions& options,
                                              const std::vector<Vec2>& upward_pins_mm = {});
[[nodiscard]] Result<Geometry> build_solids(const GeometryPlan& plan, const Scene& scene, const Trajectory& trajectory,
                                            const GeometryOptions& options);

[[nodiscard]] Result<Geometry> build_geometry(const Scene& scene, const Trajectory& trajectory,
                                              const Observations& observations, const Orientation& orientation,
                                              const Layout& layout, const GeometryOptions& options,
                                              Diagnostics& diagnostics);

}  // namespace mechfab
