#pragma once
/// The `simulate` stage: the scene moved by Box2D through one period of its motion.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mechfab/deadline.hpp"
#include "mechfab/error.hpp"
#include "mechfab/polygon.hpp"
#include "mechfab/scene.hpp"

namespace mechfab {

struct SimulateOptions {
  bool gravity = true;           ///< `--no-gravity` turns the scene's gravity off
  double max_time_s = 30.0;      ///< stop here when no period is found
  double step_s = 1.0 / 240.0;   ///< fixed physics step (sub-steps of Algodoo's 60 Hz)
  /// Frames are recorded so that between two consecutive ones no point of any part moves
  /// more than this relative to any other part (and to the background), in scene metres.
  /// The pipeline sets it from `sample_mm` (0.2 mm at print scale).
  double sample_m = 0.002;
  /// Scene metres -> millimetres at print scale (for messages and the length unit of the
  /// physics world, see box2d_adapter.cpp).
  double scale_mm_per_m = 1000.0;
  /// Safety cap on recorded frames (memory); reaching it stops with stop_reason "max_frames".
  std::size_t max_frames = 60000;
  /// The same cap on recorded poses (frames × geoms): every later stage works per frame and
  /// geom, and trajectory.json holds each pose. 196414_.phz (679 geoms, a fast wheel) had
  /// reached 60000 frames after 4 s of motion: a 1.8 GB trajectory.json, 29 s of analysis.
  std::size_t max_poses = 12'000'000;
  /// The build's deadline (`--time-limit-s`), checked every physics step: TimeLimit once passed.
  Deadline deadline;
  Progress progress;  ///< the simulated time (or frames) so far, of the most that may be recorded
  /// Geom pairs that push each other but interpenetrate at rest (observations'
  /// `rest_overlaps`). When any is given, or a joint is stretched as saved
  /// (TrajectoryJoint::saved_gap_m), the scene settles first, as Algodoo does in its first
  /// steps: gravity and motors off, velocities zeroed every step, Box2D pushes the pairs
  /// apart and pulls the joints' ends together. The motion is recorded from the settled poses.
  std::vector<std::pair<GeomId, GeomId>> settle_pairs;
  double settle_max_s = 2.0;  ///< the settling phase ends here at the latest
};

/// How far the settling phase moved one geom (its farthest outline point), scene metres.
struct SettleMove {
  GeomId geom = 0;
  double moved_m = 0.0;
  friend bool operator==(const SettleMove&, const SettleMove&) = default;
};

/// A touching contact between two geoms in one frame.
struct FrameContact {
  GeomId a = 0;  ///< a < b
  GeomId b = 0;
  friend bool operator==(const FrameContact&, const FrameContact&) = default;
};

/// Reaction of the background on one of its joints in one frame.
struct JointLoad {
  int joint = 0;        ///< index into `Trajectory::joints`
  Vec2 force_n;         ///< force the joint applies to the moving side, newtons
  Vec2 point_m;         ///< world position of the joint anchor
};

/// Push of a background geom (a rail, a stop, a cylinder wall) on a moving geom touching
/// it in one frame: the contact's normal and friction impulses of the last physics step over
/// the step. The chassis carries it as it carries the joints' reactions.
struct ContactLoad {
  GeomId background = 0;  ///< the background geom
  GeomId part = 0;        ///< the moving geom it touches
  Vec2 force_n;           ///< force the background geom applies to the part, newtons
  Vec2 point_m;           ///< world point of the contact (its manifold points, weighted by impulse)
};

struct Frame {
  double time_s = 0.0;
  std::vector<Pose2> poses;            ///< per geom, in `Trajectory::geoms` order
  std::vector<FrameContact> contacts;  ///< sorted, unique
  std::vector<JointLoad> loads;        ///< background joints only
  std::vector<ContactLoad> contact_loads;  ///< background geoms touching moving ones, by (background, part)
};

/// A joint as the trajectory refers to it.
struct TrajectoryJoint {
  enum class Kind { Hinge, Fixed };
  Kind kind = Kind::Hinge;
  int index = 0;  ///< into scene.hinges or scene.fixjoints
  GeomId geom0 = 0;
  GeomId geom1 = 0;
  bool background = false;  ///< one side is the background (geom 0 or a body-0 geom)
  /// How far apart its two anchors were as saved, scene metres: a scene saved in mid-motion
  /// can hold a joint stretched. Beyond 0.05 mm of print the scene settles first and closes
  /// it, as Algodoo does; 0 when the anchors agree.
  double saved_gap_m = 0.0;
};

/// Whether any of `joints` was stretched as saved (saved_gap_m > 0): the scene settles first.
[[nodiscard]] inline bool any_stretched(const std::vector<TrajectoryJoint>& joints) {
  for (const TrajectoryJoint& j : joints)
    if (j.saved_gap_m > 0) return true;
  return false;
}

struct Trajectory {
  std::vector<GeomId> geoms;              ///< every geom of the scene, in scene order
  std::vector<TrajectoryJoint> joints;    ///< every joint of the scene (joints within one rigid body included)
  std::vector<Frame> frames;              ///< frame 0 is the rest pose
  double duration_s = 0.0;
  bool period_found = false;
  double period_start_s = 0.0;            ///< the configuration at the end returns to this time
  double max_relative_step_m = 0.0;       ///< largest relative motion between consecutive frames
  bool moved = false;                     ///< some part moved more than `sample_m`
  std::string stop_reason;                ///< "period", "max_time", "at_rest" or "max_frames"
  /// The settling phase before frame 0 (SimulateOptions::settle_pairs, stretched joints): its length and the
  /// geoms it moved by more than 1 µm of print, farthest first. Empty when it did not settle.
  double settle_s = 0.0;
  std::vector<SettleMove> settled;
};

/// Runs the simulation. Errors: NotFabricable when the simulation explodes (non-finite or
/// runaway poses), with the time and the geom.
[[nodiscard]] Result<Trajectory> simulate(const Scene& scene, const SimulateOptions& options,
                                          Diagnostics& diagnostics);

}  // namespace mechfab
