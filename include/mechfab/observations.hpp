#pragma once
/// The `analyze` stage: what the simulated motion says about the parts (paper §4.1).
#include <string>
#include <vector>

#include "mechfab/deadline.hpp"
#include "mechfab/error.hpp"
#include "mechfab/scene.hpp"
#include "mechfab/trajectory.hpp"

namespace mechfab {

/// Node of the mechanism graph: a fabricated moving part, named by its geomID, or the
/// chassis (`kChassisNode` = 0: the background and every fabricated geom of body 0).
using NodeId = GeomId;
inline constexpr NodeId kChassisNode = 0;

/// An unordered pair of nodes (a < b) and the first frame where it was seen.
struct NodePair {
  NodeId a = 0;
  NodeId b = 0;
  int first_frame = 0;
  friend bool operator==(const NodePair&, const NodePair&) = default;
};

/// `eraser`'s time sweep, in `erased`'s frame, covers `erased` (paper §4.1).
struct Erasure {
  NodeId eraser = 0;
  NodeId erased = 0;
  friend bool operator==(const Erasure&, const Erasure&) = default;
};

/// The union of the sweeps of several parts covers `erased`, while no single one does
/// (the paper's stated limitation; the layout falls back to layering).
struct CumulativeErasure {
  std::vector<NodeId> erasers;
  NodeId erased = 0;
  friend bool operator==(const CumulativeErasure&, const CumulativeErasure&) = default;
};

/// `detacher`'s sweep crosses the axle disc of the joint between `a` and `b`.
struct Detachment {
  NodeId detacher = 0;
  NodeId a = 0;
  NodeId b = 0;
  int axle = 0;         ///< index into `Observations::axles`
  int first_frame = 0;
  friend bool operator==(const Detachment&, const Detachment&) = default;
};

/// One pin: the joints whose anchors coincide at rest and the parts they join. Three parts
/// on one pin are one axle with three parts; in the graph each joint stays an H edge.
struct Axle {
  Vec2 rest_m;                 ///< world position at rest
  std::vector<int> joints;     ///< indices into `Trajectory::joints`
  std::vector<NodeId> nodes;   ///< sorted
  bool fixed = false;          ///< made of fixed joints only
};

struct Observations {
  std::vector<NodeId> parts;              ///< fabricated moving parts, scene order
  std::vector<NodePair> joints;           ///< H: joined by a hinge or fixed joint (chassis included)
  std::vector<NodePair> overlaps;         ///< O: outlines overlap with positive area at some frame
  std::vector<NodePair> contacts;         ///< C: in contact at some frame
  std::vector<Erasure> erasures;
  std::vector<CumulativeErasure> cumulative_erasures;
  std::vector<Detachment> detachments;
  std::vector<Axle> axles;
  std::vector<std::vector<NodeId>> free_assemblies;  ///< H-components without the chassis
  std::vector<std::string> invariant_violations;     ///< O ∩ C ≠ ∅, H ⊄ O, in words
  /// Pairs whose outlines never overlap or touch but pass closer than the clearance at some
  /// frame (first frame seen). Printed side by side they would fuse, so they interact: each
  /// is also in O (parts that do not push each other) or in C (parts that do).
  std::vector<NodePair> near_passes;
  /// The joints in H between parts of one rigid body (overlapping geoms of one Algodoo
  /// body): they never move apart, and they print as one solid when on common or adjacent
  /// levels (RuleKind::Fuse), so no inclusion or layering is needed between them.
  std::vector<NodePair> rigid;
};

struct AnalyzeOptions {
  double axle_m = 0.005;        ///< axle diameter in scene metres (5 mm at print scale)
  /// Gap the geometry keeps between a moving part's path and an axle, scene metres: a path
  /// within axle_m / 2 + path_margin_m of a joint detaches it. Default: 0.4 mm clearance
  /// plus the 0.2 mm sweep step, at 1000 mm per metre.
  double path_margin_m = 0.0006;
  /// The in-plane gap the printed parts keep (`--clearance-mm`), scene metres: outlines that
  /// pass closer than this without overlapping or touching are `near_passes`.
  double clearance_m = 0.0004;
  /// The geometry may grow a part by a disc of this radius around each of its hinges (a
  /// bulge where the outline is narrower than the axle needs), scene metres: near passes are
  /// looked for on the outline with those discs. Default: 2.5 + 0.4 + 0.8 mm at 1000 mm/m.
  double bulge_radius_m = 0.0037;
  double scale_mm_per_m = 1000.0;
  double erase_area_fraction = 0.005;  ///< uncovered area below this fraction still erases
  double sweep_sample_m = 0.0005;      ///< pose spacing for sweep unions, scene metres
  /// The build's deadline (`--time-limit-s`), checked per pair of geoms (overlaps, rigid
  /// partners, erasures) and per axle and geom (detachments): TimeLimit once passed.
  Deadline deadline;
};

/// "P5" for part 5, "chassis" for the chassis node.
[[nodiscard]] std::string node_name(NodeId node);

/// Two outlines that push each other but interpenetrate in a pose (gears drawn into each
/// other): the common region, world coordinates in scene metres, and its area at print scale.
struct RestOverlap {
  GeomId a = 0;  ///< a < b
  GeomId b = 0;
  double area_mm2 = 0.0;
  Region region_m;
};

/// The pairs of outlines that collide with each other and interpenetrate by more than 1 mm²
/// of print in `poses` (one per geom, scene order; the scene's own when empty). Real saves
/// have them often: Algodoo pushes such parts apart in its first steps, and so does the
/// pipeline (simulate's `settle_pairs`) before it records the motion.
[[nodiscard]] Result<std::vector<RestOverlap>> rest_overlaps(const Scene& scene, double scale_mm_per_m,
                                                             const std::vector<Pose2>& poses = {});

/// The refusal (NotFabricable) for overlaps at rest, naming the geoms in the maker's words;
/// `settled`: they stayed after the settling phase.
[[nodiscard]] Error rest_overlap_error(const Scene& scene, const std::vector<RestOverlap>& overlaps, bool settled);

/// Computes the observation sets. NotFabricable when parts that collide interpenetrate in
/// the trajectory's first frame.
[[nodiscard]] Result<Observations> observe(const Scene& scene, const Trajectory& trajectory,
                                           const AnalyzeOptions& options, Diagnostics& diagnostics);

}  // namespace mechfab
