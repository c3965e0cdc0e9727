#pragma once
/// Printing a piece flat, without support (issue 19): what a solid standing on the bed needs
/// support for, read from its mesh, and the way to lay it on the bed so that it needs none.
/// Millimetres, z up from the bed.
#include <array>
#include <vector>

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

/// The area below which what needs support is float noise of the mesh, not a feature
/// (a millionth of a 1 mm² square).
inline constexpr double kSupportAreaNoiseMm2 = 1e-6;

/// What a closed mesh standing on the bed (its lowest point at z = 0) needs support for.
struct SupportCheck {
  /// The projected area of the faces that need support: looking down more than the rule
  /// allows, not on the bed, and not part of a ceiling that prints as a bridge.
  double overhang_area_mm2 = 0.0;
  int bridges = 0;                 ///< ceilings that print as bridges
  double bridged_area_mm2 = 0.0;   ///< their area
  double longest_bridge_mm = 0.0;  ///< the longest line of those bridges, in their best direction
  double bed_area_mm2 = 0.0;       ///< the area lying on the bed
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

}  // namespace mechfab
