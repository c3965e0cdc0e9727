#pragma once
/// The `verify` stage (beyond the paper): the printed solids replayed through every
/// recorded frame. Clearances between solids that must not touch, contacts that must still
/// happen, hinges that must hold and turn, and printability. Millimetres.
#include <optional>
#include <string>
#include <vector>

#include "mechfab/chassis.hpp"
#include "mechfab/error.hpp"
#include "mechfab/geometry.hpp"
#include "mechfab/layout.hpp"
#include "mechfab/observations.hpp"
#include "mechfab/scene.hpp"
#include "mechfab/trajectory.hpp"

namespace mechfab {

struct VerifyOptions {
  GeometryOptions geometry;
  double bed_x_mm = 200.0;  ///< `--bed-mm`
  double bed_y_mm = 200.0;
  /// A pair of distinct bodies closer than its required clearance minus this fails the
  /// verification (the sampled sweeps carve to within a few µm of the clearance).
  double clearance_tolerance_mm = 0.05;
  /// Frames are skipped only where the pair is proven no closer than the smallest distance
  /// found so far minus this: each pair's minimum is exact to within it.
  double exact_to_mm = 0.01;
  /// A part whose thinnest feature is narrower than `--min-wall-mm` less this fails.
  double feature_tolerance_mm = 0.05;
  Deadline deadline;        ///< `--time-limit-s`: checked per pair and height (TimeLimit once passed)
  Progress progress;        ///< the pairs replayed so far
};

/// A part's thinnest feature (wall, tooth, spike, neck) on its sections, with its rigid
/// partners (`thinnest_feature` in polygon.hpp: an opening by a disc that wide leaves no
/// more than 3 (min_wall/2)² uncovered), measured up to twice `--min-wall-mm`.
struct PartFeature {
  NodeId part = 0;
  double thinnest_mm = 0.0;  ///< 2 × min_wall when nothing is thinner than that
  double z_mm = 0.0;         ///< where (when thinner than the cap)
};

/// The smallest distance between two solids over the motion, at a height both occupy.
struct PairClearance {
  NodeId a = 0, b = 0;    ///< kChassisNode for the chassis
  double min_mm = 0.0;    ///< in the plane (0 and `collision` when they interpenetrate)
  int frame = 0;          ///< where the minimum is
  double z_mm = 0.0;      ///< at which height
  int level = 0;          ///< the depth level of that height
  bool collision = false;
  int frames_checked = 0; ///< frames evaluated exactly (the others are proven no closer)
  /// What this pair must keep: `--clearance-mm`, or half of it for a pair in designed
  /// contact (C: meshing teeth, a cam and its follower), each of which keeps half the
  /// clearance from the other's path and whose gap at the simulated contacts is checked
  /// in `ContactCheck`.
  double required_mm = 0.0;
  bool deficit = false;   ///< min_mm < required_mm - clearance_tolerance_mm
};

struct ContactCheck {
  NodeId a = 0, b = 0;
  bool ok = false;
  double gap_mm = 0.0;    ///< smallest in-plane distance at a common height over the motion
  double z_mm = 0.0;
};

struct HingeCheck {
  NodeId owner = 0, other = 0;
  JointKind kind = JointKind::IncludedHinge;
  bool axle = false;        ///< the axle is there over the other part's depth
  bool attached = false;    ///< joined to its owner (on both sides for an inclusion)
  bool hole_clear = false;  ///< the other part leaves the clearance around it
  /// Layered hinges (an axle ending in the part at the other end of its stack): mesh faces of either part inside the
  /// joint that look down more than 45° from vertical, which print as unsupported overhangs.
  int steep_faces = 0;
  int joint_faces = 0;      ///< faces inside the joint that were looked at
  int cone_faces = 0;       ///< layered hinges: faces of the axle's 45° head inside the part at its end
  /// Nothing lets the part slide off its axle along z: for an inclusion the owner's material
  /// on both sides of it, for a layered hinge the axle's conical head inside the part at the
  /// far end of its stack (and the owner at the near end), for a background hinge the chassis
  /// walls on both sides.
  bool held = false;
  bool ok() const { return axle && attached && hole_clear && steep_faces == 0 && held; }
};

/// A rigid body (one Algodoo body: a part and the partners fused to it) as printed, in the
/// assembled pose: its solid pieces and which of them touch or overlap (face to face counts).
struct BodyCheck {
  std::vector<NodeId> parts;               ///< sorted
  int pieces = 0;                          ///< connected solids; 1 when it prints in one piece
  std::vector<std::string> piece_names;    ///< one per piece when more than one, e.g. "P10 (z 4.40–6.40 mm)"
};

struct Verification {
  std::vector<PairClearance> pairs;  ///< pairs that share a height and come near each other
  std::vector<ContactCheck> contacts;
  std::vector<HingeCheck> hinges;
  std::vector<BodyCheck> bodies;     ///< every rigid body with a solid
  int bodies_in_pieces = 0;          ///< bodies that would not print as one connected solid
  /// The largest distance the simulation let the two anchors of a hinge drift apart (Box2D's
  /// joint error under load). The printed axle holds them together, so a hinged pair is
  /// replayed turning about its axle, without that drift.
  double max_hinge_drift_mm = 0.0;
  double min_clearance_mm = 0.0;     ///< over all pairs
  /// Between solids above one another that come near in the plane; none when no solids
  /// are stacked that way.
  std::optional<double> min_depth_gap_mm;
  Vec2 footprint_mm;                 ///< the assembly's bounding box in the plane
  bool fits_bed = false;
  int collisions = 0;
  int clearance_deficits = 0;        ///< pairs closer than they must be (collisions included)
  double clearance_mm = 0.0;         ///< the rule checked (`--clearance-mm`) ...
  double clearance_tolerance_mm = 0.0;  ///< ... less this tolerance
  int lost_contacts = 0;
  int bad_hinges = 0;
  int unheld_axles = 0;              ///< hinges whose part could slide off its axle along z
  std::vector<PartFeature> features; ///< per part with a mesh
  std::optional<double> thinnest_feature_mm;  ///< over all parts (none without parts)
  int thin_features = 0;             ///< parts with a feature thinner than `--min-wall-mm`
  /// The independent check (CGAL, exact): pairs placed as meshes at the frame where they came
  /// closest, and how many of those disagree with the slab replay (a disagreement fails).
  int mesh_check_frames = 0;
  int mesh_check_disagreements = 0;
  std::vector<std::string> failures;  ///< in words: what failed, where
  bool ok() const { return failures.empty(); }
};

[[nodiscard]] Result<Verification> verify(const Scene& scene, const Trajectory& trajectory,
                                          const Observations& observations, const Geometry& geometry,
                                          const Chassis* chassis, const VerifyOptions& options);

/// Smallest distance between two regions (0 when they overlap), in their unit.
[[nodiscard]] double region_distance(const Region& a, const Region& b);

}  // namespace mechfab
