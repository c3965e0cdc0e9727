#pragma once
/// The `chassis` stage (paper §6): a 2D outline found by topology optimisation over every
/// simulated frame's background joint forces, made into two walls that sandwich the
/// mechanism, joined by the base block, posts where no part passes, and the background
/// axles. Millimetres, world frame (the chassis does not move), z as in the geometry stage.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mechfab/deadline.hpp"
#include "mechfab/error.hpp"
#include "mechfab/geometry.hpp"
#include "mechfab/layout.hpp"
#include "mechfab/observations.hpp"
#include "mechfab/scene.hpp"
#include "mechfab/trajectory.hpp"

namespace mechfab {

struct ChassisOptions {
  GeometryOptions geometry;  ///< scale, levels, clearance, axle, walls (as for the parts)
  double res_mm = 2.0;       ///< `--chassis-res-mm`: one grid element
  double margin_mm = 6.0;    ///< design domain beyond everything the mechanism reaches
  double ring_mm = 2.0;      ///< solid ring around each background axle hole, beyond the axle
  double iso = 0.25;         ///< contour level of the smoothed densities
  double start_fraction = 0.10;
  int max_elements = 40000;  ///< a finer grid is coarsened (with a warning)
  Deadline deadline;         ///< `--time-limit-s`: checked per part sweep and every optimisation iteration (TimeLimit once passed)
  Progress progress;         ///< the parts swept (the first half), then the optimisation and the solid
};

struct ChassisAxle {
  NodeId part = 0;      ///< the part turning on it
  Vec2 world_mm;
  Vec2 max_force_n;     ///< the largest reaction over the motion (for the figure)
  std::vector<std::pair<double, double>> z_mm;  ///< pieces of the axle along z (cut by parts crossing it)
  std::vector<NodeId> crossed_by;               ///< the parts whose paths cut it
  /// The part's own shaft turns in bearing holes of the walls here (a drive, see `Drive`):
  /// no axle of the chassis, `z_mm` empty.
  bool driven = false;
};

/// A motor mount over a drive's socket (`--drive socket`, see `MotorMountSize`).
struct MotorMount {
  NodeId part = 0;          ///< the part whose hub the motor turns
  Vec2 world_mm;            ///< the axis
  double z0_mm = 0.0;       ///< on the top wall
  double shelf_z_mm = 0.0;  ///< where the gearbox face rests
  double z1_mm = 0.0;       ///< the top of the pocket
  Region footprint_mm;      ///< world
};

struct Chassis {
  bool present = false;
  std::string absent_reason;  ///< when not present
  // The optimisation (for the report and chassis-density.png).
  int nx = 0, ny = 0;
  double res_mm = 0.0;
  Vec2 origin_mm;
  std::vector<double> density;        ///< per element, j * nx + i
  std::vector<std::uint8_t> passive;  ///< 0 design, 1 solid
  double area_fraction = 0.0;
  bool connected = false;
  int optimizations = 0;
  double compliance = 0.0;
  int load_frames = 0;
  bool base_from_scene = false;       ///< supports on the scene's base geoms (else the bottom edge)
  // The shape.
  Region outline_mm;                  ///< the wall outline (holes kept)
  Region base_mm;                     ///< background geoms (the base block, guides)
  Region posts_mm;                    ///< where no part ever passes: columns joining the walls
  std::vector<ChassisAxle> axles;
  std::vector<MotorMount> mounts;     ///< above the top wall (`--drive socket`)
  int lo = 0, hi = 0;                 ///< wall levels
  std::vector<Slab> slabs;
  Mesh mesh;
  double volume_mm3 = 0.0;
  bool closed_manifold = false;
  int components = 0;
  std::vector<std::string> problems;
  std::vector<std::string> warnings;
  /// When the chassis is in pieces: the parts whose paths cut the loose pieces off (their
  /// sweeps at the pieces' heights meet them), sorted. The build lays out again with the
  /// chassis holding them strictly between its walls.
  std::vector<NodeId> cut_off_by;
  double optimize_ms = 0.0;
};

/// Builds the chassis. Not present (and not an error) when nothing is joined to the
/// background. Problems (a chassis in pieces, an axle held by nothing) are in `problems`.
[[nodiscard]] Result<Chassis> build_chassis(const Scene& scene, const Trajectory& trajectory,
                                            const Observations& observations, const Layout& layout,
                                            const Geometry& geometry, const ChassisOptions& options,
                                            Diagnostics& diagnostics);

/// The world sweep of `shape` (part frame, mm) of trajectory geom `index`, when the part turns
/// about a point fixed in the world (`pivot_mm`, in its frame; drift at most 0.05 mm) through
/// at least a full turn: the annulus between the nearest and the farthest point of the shape
/// from it, dilated by the clearance, `sweep_allowance_mm` and the drift, its polygons drawn
/// so that the true annulus lies inside them. nullopt for any other motion (the chassis then
/// unions sampled placements).
[[nodiscard]] std::optional<Region> turning_sweep(const Region& shape, const Trajectory& trajectory, std::size_t index,
                                                  const GeometryOptions& options, Vec2 pivot_mm);

/// `chassis.svg`: outline, axles (with their largest force) and base, in mm.
[[nodiscard]] std::string chassis_to_svg(const Chassis& chassis);
/// `chassis-density.png` (paper Fig. 8): densities in grey, solid passive elements brown,
/// the final outline in blue, axles red with their largest force.
[[nodiscard]] std::string chassis_density_png(const Chassis& chassis);

}  // namespace mechfab
