#pragma once
/// Printing a piece flat, without support (issue 19): what a solid standing on the bed needs
/// support for, read from its mesh, and the way to lay it on the bed so that it needs none.
/// Millimetres, z up from the bed.
#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "mechfab/error.hpp"
#include "mechfab/geometry.hpp"

namespace mechfab {

/// A rigid motion in space: x' = R x + t, R a rotation (row-major).
struct Pose3 {
  std::array<double, 9> rotation{1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  Vec3 translation;
  friend bool operator==(const Pose3&, const Pose3&) = default;
};

[[nodiscard]] Vec3 apply(const Pose3& pose, Vec3 p);
[[nodiscard]] Pose3 compose(const Pose3& a, const Pose3& b);  ///< a ∘ b: first b, then a
[[nodiscard]] Pose3 inverse(const Pose3& pose);
/// The mesh moved by `pose`; its triangles keep their vertices (and so their orientation).
[[nodiscard]] Mesh posed(const Mesh& mesh, const Pose3& pose);

/// What a filament printer builds without support, in the terms of the common rules.
struct SupportRules {
  /// A face looking down more than this from the vertical needs support, unless it is a
  /// bridge; a 45° cone prints.
  double max_overhang_deg = 45.0;
  /// A horizontal face looking down prints as a bridge when, in some direction, every line
  /// across it runs from material below to material below, no longer than this.
  double max_bridge_mm = 10.0;
  double bed_tolerance_mm = 0.01;  ///< faces this close to the bed lie on it
};

/// The area below which what needs support is noise of the mesh, not a feature: a 0.1 mm
/// square, a quarter of a 0.4 mm line each way, below what a slicer prints at all (the
/// sliver facets of a cone whose rings the region kernel rounded: 5e-4 mm² on jansen-leg).
inline constexpr double kSupportAreaNoiseMm2 = 0.01;
/// A ceiling narrower than this on average (twice its area over its rim's length) is a
/// sliver that the region kernel's rounding leaves between two slabs meant to be equal
/// (1e-3 mm² along a 3500 mm² chassis wall): an eighth of a 0.4 mm line, nothing a slicer
/// prints or holds up.
inline constexpr double kSliverWidthMm = 0.05;

/// What a closed mesh standing on the bed (its lowest point at z = 0) needs support for.
struct SupportCheck {
  /// The projected area of the faces that need support: looking down more than the rule
  /// allows, not on the bed, and not part of a ceiling that prints as a bridge.
  double overhang_area_mm2 = 0.0;
  int bridges = 0;                 ///< ceilings that print as bridges
  double bridged_area_mm2 = 0.0;   ///< their area
  double longest_bridge_mm = 0.0;  ///< the longest line of those bridges, in their best direction
  double bed_area_mm2 = 0.0;       ///< the area lying on the bed
  double slivers_mm2 = 0.0;        ///< ceilings left out as slivers (`kSliverWidthMm`)
  [[nodiscard]] bool needs_support() const { return overhang_area_mm2 > kSupportAreaNoiseMm2; }
};

/// Reads `mesh` as it stands (the bed at z = 0). A ceiling (faces looking straight down at
/// one height) is a bridge when, in one direction, every line across it ends on both sides
/// on an edge where the solid goes on downwards; its sides may be free.
[[nodiscard]] SupportCheck check_support(const Mesh& mesh, const SupportRules& rules = {});

/// A mesh laid on the bed: `pose` takes the mesh as given onto the bed (lowest point at
/// z = 0, its footprint's bounds centred on x = y = 0).
struct LaidFlat {
  Pose3 pose;
  Mesh mesh;            ///< the mesh so placed
  SupportCheck support;
  double face_area_mm2 = 0.0;  ///< the area of the flat face it stands on
};

/// Lays `mesh` (closed) on its largest flat face that needs no support; when each one needs
/// some, on the one that needs least. Only faces the whole solid lies on one side of are
/// tried (a face in a pocket cannot stand on the bed).
[[nodiscard]] LaidFlat lay_flat(const Mesh& mesh, const SupportRules& rules = {});

/// How the pieces of a kit fit together: fits for a 0.4 mm nozzle.
struct KitOptions {
  SupportRules rules;
  double peg_mm = 2.4;            ///< a square peg's side: one square peg keeps two pieces from turning
  double min_peg_mm = 1.2;        ///< the thinnest peg tried where a wider one finds no room (three lines of 0.4 mm)
  double peg_fit_mm = 0.1;        ///< the gap on each side of a peg in its socket, and at its end: a push fit
  double peg_depth_mm = 2.0;      ///< how far a peg goes into its socket
  double min_peg_depth_mm = 1.0;  ///< the shallowest socket that still holds
  double wall_mm = 0.8;           ///< material kept round a socket and beyond its end
  /// Where no peg finds room the faces are glued; less common area than this (a 2 × 2 mm
  /// patch) does not hold.
  double min_glue_area_mm2 = 4.0;
};

/// One printed piece of a kit: consecutive slabs of a part's solid (or of the chassis'),
/// printed on its bottom as assembled (upright) or on its top (flipped).
struct KitPiece {
  NodeId part = 0;           ///< kChassisNode for the chassis
  std::string name;          ///< the part's name; "P5.1", "P5.2", ... from the bottom up when it is cut
  std::string solid;         ///< the solid it is cut from: "P5", a fused body "P5+P8", "chassis"
  std::size_t first_slab = 0, last_slab = 0;  ///< in the part's slabs
  /// Those slabs (the part's frame, the heights as assembled); once joined to the part's
  /// other pieces, less its sockets and with its pegs.
  std::vector<Slab> slabs;
  Pose2 rest_mm;             ///< the part's frame -> the world, as assembled
  double z0_mm = 0.0, z1_mm = 0.0;  ///< its bottom and top as assembled
  bool flipped = false;      ///< printed upside down
  bool prints_either_way = false;  ///< it needs no support upright nor flipped
  Pose3 print_pose;          ///< as assembled (part frame) -> as printed (on the bed, centred on x = y = 0)
  Mesh mesh;                 ///< as printed
  SupportCheck support;      ///< as printed
};

/// Cuts a solid between its slabs into pieces that each print upright or flipped without
/// support (`check_support` on each piece's mesh), never across `cuts` (slab indices a
/// piece must start at): the fewest joints no peg can make (a cut where the smallest peg
/// finds no room; a thin piece, too thin for the shallowest socket at either cut face, cut
/// at both or unable to lie with its cut face up), and of those the fewest pieces. Each
/// piece the way up with more area on the bed. A piece of one slab always
/// prints (a prism stands on its face; a tapered slab on its wider face). Internal when a
/// piece does not mesh.
[[nodiscard]] Result<std::vector<KitPiece>> cut_for_flat_print(NodeId part, const std::string& name,
                                                               const std::vector<Slab>& slabs, Pose2 rest_mm,
                                                               const std::vector<std::size_t>& cuts,
                                                               const KitOptions& options);

/// The order to put the pieces together in, each lowered straight down onto those already
/// placed: a piece goes after every piece with material below its own somewhere (a slab
/// wholly lower, overlapping it in the world's plane by more than `kAssemblyOverlapMm2`),
/// and among the pieces free to go, the lowest first. Pieces that each rest on another of
/// them cannot be assembled so: `stuck` lists them, `order` holds the pieces placed before.
struct Assembly {
  std::vector<std::size_t> order;  ///< indices into the pieces
  std::vector<std::vector<std::size_t>> rests_on;  ///< per piece: the pieces with material below its own
  std::vector<std::size_t> stuck;
};
inline constexpr double kAssemblyOverlapMm2 = 0.01;
[[nodiscard]] Assembly assembly_order(const std::vector<KitPiece>& pieces);

/// How two pieces of one part are joined at their cut.
enum class PegKind {
  OnLower,  ///< pegs stand on the lower piece (its cut face is its top as printed)
  OnUpper,  ///< pegs hang from the upper piece (printed flipped, its cut face up)
  Dowel,    ///< both cut faces lie on the bed as printed: separate pegs (dowels), a socket in each piece
  Glue,     ///< no peg finds room (a bar narrower than a peg, its socket and their walls): glued face to face
};

/// The pieces of one part that meet at a cut, and the pegs that join them there.
struct KitJoint {
  NodeId part = 0;
  std::size_t lower = 0, upper = 0;  ///< pieces
  double z_mm = 0.0;                 ///< the cut, as assembled
  PegKind kind = PegKind::OnLower;
  double side_mm = 0.0;              ///< the pegs' side (0: no peg found room)
  double depth_mm = 0.0;             ///< how deep each socket is
  std::vector<Vec2> pegs_mm;         ///< peg centres, the part's frame; one per patch the two pieces meet on
  std::vector<std::size_t> dowels;   ///< Dowel: the pieces that are the pegs
  double glue_area_mm2 = 0.0;        ///< Glue: the area the two faces meet on
};

/// A solid to make a kit of: a part's (or the chassis') slabs and rest pose.
struct KitSolid {
  NodeId part = 0;
  std::string name;
  std::vector<Slab> slabs;
  Pose2 rest_mm;
};

/// Parts of one rigid body that touch face to face (the verification's `kTouch`, float32
/// meshes) are closed across this gap when fused.
inline constexpr double kFuseMm = 5e-3;

/// The parts of one rigid body (fused in the design) as one solid: their slabs placed as
/// assembled (`rest_mm` identity: the world), united at every height, parts that touch face
/// to face closed across `kFuseMm`; named "P5+P8". A tapered slab (a knob's cone) that
/// another part's slab shares a height with cannot be united: NotFabricable, in the
/// maker's words. One part: itself.
[[nodiscard]] Result<KitSolid> fuse_solids(const std::vector<KitSolid>& parts);

struct KitPlan {
  std::vector<KitPiece> pieces;  ///< solid by solid, each bottom up; then the dowels
  std::vector<KitJoint> joints;
  Assembly assembly;
  std::vector<std::string> problems;  ///< why the kit cannot be put together, in the maker's words
};

/// Every solid cut into pieces that print flat (`cut_for_flat_print`) and the order that
/// assembles them (`assembly_order`). Two pieces that each rest on the other are cut apart
/// where one of them passes from below the other to above it (at a slab boundary between),
/// and the plan made again, until the pieces can be assembled or no such cut is left.
/// Then the pieces of each part are joined where they meet (`KitJoint`): on each patch they
/// meet on, a square peg of `peg_mm` (or thinner, down to `min_peg_mm`) with a socket
/// `peg_depth_mm` deep (or shallower, down to `min_peg_depth_mm`) in prism slabs, a wall
/// round it and beyond its end. The peg stands on the piece whose cut face is up as
/// printed; when neither's is, it is a separate dowel. A cut that no peg finds room on is
/// glued (`PegKind::Glue`); one that meets on less than `min_glue_area_mm2`, or a piece
/// that needs support once joined, is a problem.
[[nodiscard]] Result<KitPlan> plan_kit(const std::vector<KitSolid>& solids, const KitOptions& options = {});

/// `--print`: the mechanism printed assembled, with supports (the paper's way), or as a kit
/// of pieces that print flat without support and go together by hand.
enum class PrintMode { InPlace, Kit };

/// Where a piece goes on the printer: its plate, and where on it its printed pose (centred
/// on x = y = 0) is moved to, after a quarter turn about z when `turned`.
struct KitPlacement {
  int plate = 0;
  Vec2 at_mm;
  bool turned = false;
};

/// A kit ready to print: the plan and every piece's place on the plates.
struct Kit {
  KitPlan plan;
  std::vector<KitPlacement> placements;  ///< per piece
  int plates = 0;
  Vec2 bed_mm;
  double gap_mm = 0.0;
  std::vector<std::string> problems;     ///< a piece larger than the bed, a body that cannot be fused, in the maker's words
  std::map<std::string, Color> colors;   ///< per solid: its part's colour (a fused body's first part's), the chassis'
  double plan_ms = 0.0;

  /// Everything that keeps the kit from being made: the plan's problems, then the packing's
  /// and the fusing's (`problems`). Empty when the kit can be printed.
  [[nodiscard]] std::vector<std::string> all_problems() const;
};

/// The kit of a built mechanism: every part with a mesh, each rigid body of several parts
/// (`bodies`, NodeIds; the fused solid's name lists them in that order) fused into one
/// solid (`fuse_solids`), and the chassis (its slabs, in
/// the world, when there is one); planned (`plan_kit`) and packed (`pack_kit`). A body that
/// cannot be fused is one of `problems`, and its parts are left out.
[[nodiscard]] Result<Kit> make_kit(const Geometry& geometry, const std::vector<Slab>* chassis_slabs,
                                   const std::vector<std::vector<NodeId>>& bodies, const KitOptions& options, Vec2 bed_mm,
                                   double gap_mm);

/// Packs the pieces onto plates of `bed_mm`, `gap_mm` apart and from the edges: shelves
/// filled first fit, the tallest pieces first, each laid with its longer side along x
/// when that fits (else turned); a new plate when no plate has room.
[[nodiscard]] Kit pack_kit(KitPlan plan, Vec2 bed_mm, double gap_mm);

/// The piece's part frame (as assembled) -> its place on its plate (the plate's corner at
/// the origin).
[[nodiscard]] Pose3 plate_pose(const KitPiece& piece, const KitPlacement& placement);
/// The plate -> the world as assembled: where `plate_pose` put the piece, back into the
/// mechanism.
[[nodiscard]] Pose3 assembly_pose(const KitPiece& piece, const KitPlacement& placement);

/// The assembly steps: runs of pieces in the assembly order that start at one height and
/// none of which rests on another of the run; each step lists piece indices.
[[nodiscard]] std::vector<std::vector<std::size_t>> assembly_steps(const KitPlan& plan);

/// `kit.json` (`mechfab.kit/1`): the plates, every piece (its part, plate, poses, support
/// check, file), the joints with their pegs, and the assembly steps.
[[nodiscard]] std::string kit_to_json(const Kit& kit, const KitOptions& options);

}  // namespace mechfab
