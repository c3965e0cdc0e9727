#pragma once
/// The scene model: what mechfab keeps of an Algodoo scene.
///
/// Units are the simulation's: metres, radians, seconds, kilograms (SI), y up, angles CCW.
/// Millimetres appear only where a name says so (`scale_mm_per_m`).
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "mechfab/error.hpp"

namespace mechfab {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
  friend bool operator==(const Vec2&, const Vec2&) = default;
};

/// A closed polygon loop; the last vertex connects back to the first.
using Loop = std::vector<Vec2>;

/// Algodoo's geomID: identifies a geom in the file; 0 stands for the background.
using GeomId = std::int64_t;
inline constexpr GeomId kBackgroundGeom = 0;

enum class ShapeKind { Box, Circle, Polygon };

/// RGBA colour, each channel in [0, 1].
using Color = std::array<double, 4>;

/// One Algodoo geom (box, circle or polygon): a part of the mechanism, or, with
/// `body == 0`, a piece of the background (the future chassis).
struct Geom {
  GeomId id = 0;
  ShapeKind kind = ShapeKind::Box;
  Vec2 size_m;            ///< Box: full width and height.
  double radius_m = 0.0;  ///< Circle: radius.
  /// Polygon: loop 0 is the outer boundary (CCW), further loops are holes (CW), in the
  /// geom's local frame with `polyTrans` already applied. Empty for boxes and circles.
  std::vector<Loop> loops_m;
  Vec2 pos_m;             ///< World position of the local origin (the centroid).
  double angle_rad = 0.0; ///< World rotation, CCW.
  std::int64_t body = 0;  ///< Rigid-body id: equal ids form one rigid body; 0 = background.
  bool glued = false;     ///< Glued: welded to its body (to the background when body is 0).
  std::uint32_t collide_set = 1;  ///< Collision layer bits A..J (bit 0 = A).
  bool hetero_collide = false;
  double density_kg_m2 = 2.0;
  double friction = 0.5;
  double restitution = 0.5;
  Color color{1.0, 1.0, 1.0, 1.0};
  SourceLocation location;  ///< Where the geom was defined (not part of equality).

  friend bool operator==(const Geom& a, const Geom& b) {
    return a.id == b.id && a.kind == b.kind && a.size_m == b.size_m && a.radius_m == b.radius_m &&
           a.loops_m == b.loops_m && a.pos_m == b.pos_m && a.angle_rad == b.angle_rad &&
           a.body == b.body && a.glued == b.glued && a.collide_set == b.collide_set &&
           a.hetero_collide == b.hetero_collide && a.density_kg_m2 == b.density_kg_m2 &&
           a.friction == b.friction && a.restitution == b.restitution && a.color == b.color;
  }
};

/// A hinge between two geoms (or a geom and the background, id 0).
struct Hinge {
  GeomId geom0 = 0;
  GeomId geom1 = 0;
  Vec2 anchor0_m;  ///< In geom0's local frame (world frame when geom0 is the background).
  Vec2 anchor1_m;  ///< In geom1's local frame (world frame when geom1 is the background).
  bool motor = false;
  /// Target of w(geom0) - w(geom1) in rad/s, signed: Algodoo stores a non-negative speed
  /// and `ccw`; positive here means counter-clockwise.
  double motor_speed_rad_s = 0.0;
  double motor_torque_nm = 0.0;
  double impulse_limit = 0.0;  ///< N·s; +inf means unbreakable.
  bool auto_brake = false;
  SourceLocation location;

  friend bool operator==(const Hinge& a, const Hinge& b) {
    return a.geom0 == b.geom0 && a.geom1 == b.geom1 && a.anchor0_m == b.anchor0_m &&
           a.anchor1_m == b.anchor1_m && a.motor == b.motor &&
           a.motor_speed_rad_s == b.motor_speed_rad_s && a.motor_torque_nm == b.motor_torque_nm &&
           a.impulse_limit == b.impulse_limit && a.auto_brake == b.auto_brake;
  }
};

/// A weld between two geoms (or a geom and the background, id 0).
struct FixJoint {
  GeomId geom0 = 0;
  GeomId geom1 = 0;
  Vec2 anchor0_m;
  Vec2 anchor1_m;
  SourceLocation location;

  friend bool operator==(const FixJoint& a, const FixJoint& b) {
    return a.geom0 == b.geom0 && a.geom1 == b.geom1 && a.anchor0_m == b.anchor0_m &&
           a.anchor1_m == b.anchor1_m;
  }
};

/// An infinite plane: the solid half-space behind the line through `pos_m` whose outward
/// normal is (cos angle, sin angle). Not a part; kept for the simulation.
struct Plane {
  GeomId id = 0;
  Vec2 pos_m;
  double angle_rad = 0.0;
  bool killer = false;
  std::uint32_t collide_set = 1023;
  friend bool operator==(const Plane&, const Plane&) = default;
};

/// Everything mechfab reads from a scene. Plain data: copy, compare and dump it freely.
struct Scene {
  std::string title;
  Vec2 gravity_m_s2{0.0, -9.8};
  std::vector<Geom> geoms;  ///< In file order.
  std::vector<Hinge> hinges;
  std::vector<FixJoint> fixjoints;
  std::vector<Plane> planes;
  /// Geoms that drive the simulation but are not fabricated (see `SceneSettings`).
  std::vector<GeomId> excluded;
  /// Kinds of objects present in the file that mechfab does not fabricate, with their
  /// counts ("spring", "water", "thruster", "laser", "pen", "widget", "script").
  std::map<std::string, int> unsupported;

  friend bool operator==(const Scene&, const Scene&) = default;
};

/// The outline of a geom in its local frame as polygon loops (boxes and circles are
/// converted; circles use `circle_segments` vertices). Loop 0 outer CCW, holes CW.
[[nodiscard]] std::vector<Loop> local_outline(const Geom& geom, int circle_segments = 64);

/// Axis-aligned bounding box in world coordinates (metres).
struct Box2 {
  Vec2 min{1e300, 1e300};
  Vec2 max{-1e300, -1e300};
  [[nodiscard]] bool empty() const { return min.x > max.x; }
  [[nodiscard]] double width() const { return empty() ? 0.0 : max.x - min.x; }
  [[nodiscard]] double height() const { return empty() ? 0.0 : max.y - min.y; }
};

/// World-space bounding box of a geom at its rest pose (circles exact).
[[nodiscard]] Box2 world_bounds(const Geom& geom);

/// Signed area (CCW positive) of a loop, in the loop's units squared.
[[nodiscard]] double signed_area(const Loop& loop);

/// True when `id` is listed in `scene.excluded`.
[[nodiscard]] bool is_excluded(const Scene& scene, GeomId id);

/// A geom that belongs to the background (the future chassis): body 0.
[[nodiscard]] inline bool is_background(const Geom& geom) { return geom.body == 0; }
/// A joint's side that is the background: geom 0 (a hinge to the world), a body-0 geom, or
/// an id the scene does not hold.
[[nodiscard]] bool is_background(const Scene& scene, GeomId id);

}  // namespace mechfab
