#pragma once
/// The native JSON scene format (`mechfab.scene/1`, see docs/scene-format.md) and the
/// per-scene settings sidecar (`mechfab.settings/1`).
#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mechfab/error.hpp"
#include "mechfab/scene.hpp"

namespace mechfab {

inline constexpr std::string_view kSceneSchema = "mechfab.scene/1";
inline constexpr std::string_view kSettingsSchema = "mechfab.settings/1";

/// Deterministic, pretty-printed JSON for a scene; doubles in shortest round-trip form.
[[nodiscard]] std::string scene_to_json(const Scene& scene);

/// Parses a `mechfab.scene/1` document. Errors name the JSON path and, for syntax
/// errors, file:line:col. The scene is not validated here (see `validate_scene`).
[[nodiscard]] Result<Scene> scene_from_json(std::string_view text, std::string_view file);

/// Per-scene settings, from a sidecar file and the command line.
struct SceneSettings {
  std::vector<GeomId> exclude_geoms;               ///< geomIDs not to fabricate
  std::vector<std::array<int, 3>> exclude_colors;  ///< 8-bit RGB; geoms of that colour
};

/// Parses a `mechfab.settings/1` sidecar:
/// `{"schema": "mechfab.settings/1", "exclude": {"geoms": [57, 58], "colors": ["#ff00ff"]}}`.
[[nodiscard]] Result<SceneSettings> settings_from_json(std::string_view text, std::string_view file);

/// "#rrggbb" -> {r, g, b}; BadUsage when malformed.
[[nodiscard]] Result<std::array<int, 3>> parse_hex_color(std::string_view text);

/// The sidecar that belongs to a scene: `dir/name.mechfab.json` for `dir/name.phn`.
[[nodiscard]] std::filesystem::path sidecar_path(const std::filesystem::path& scene_path);

/// Marks the geoms named by `settings` as excluded (appended to `scene.excluded`, no
/// duplicates, in geom order). A listed geomID missing from the scene is BadInput.
[[nodiscard]] Result<Scene> apply_settings(Scene scene, const SceneSettings& settings);

struct ForcedRule;

/// Parses `--constraints FILE` (`mechfab.constraints/1`):
/// `{"schema": "mechfab.constraints/1", "rules": [{"include": ["P5", "P6"]}, {"layer": ["P7", 8]},
/// {"no-include": ["chassis", "P9"]}]}`. Parts are "P<geomID>", a geomID, or "chassis".
/// Unknown parts and contradictory rules for one pair are BadInput.
[[nodiscard]] Result<std::vector<ForcedRule>> constraints_from_json(std::string_view text, std::string_view file,
                                                                    const Scene& scene);

}  // namespace mechfab
