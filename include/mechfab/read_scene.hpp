#pragma once
/// The `read` stage: an Algodoo scene (.phz, .phn) or a native JSON scene into a `Scene`.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mechfab/error.hpp"
#include "mechfab/scene.hpp"

namespace mechfab {

enum class SceneFormat { Phz, Phn, Json };

/// "phz", "phn" or "json".
[[nodiscard]] std::string_view to_string(SceneFormat format);

/// The format named by a file's extension (case-insensitive); BadUsage when unknown.
[[nodiscard]] Result<SceneFormat> format_from_path(const std::filesystem::path& path);

struct ReadOptions {
  std::size_t max_file_bytes = 64u * 1024u * 1024u;      ///< on-disk size cap
  std::size_t max_unpacked_bytes = 64u * 1024u * 1024u;  ///< cap on scene.phn inside a .phz
};

/// Reads and validates a scene file. Warnings (ignored object kinds, recentred
/// polygons, ...) go to `diagnostics`. Every failure is a BadInput error with a location.
[[nodiscard]] Result<Scene> read_scene(const std::filesystem::path& path, const ReadOptions& options,
                                       Diagnostics& diagnostics);

/// Builds a scene from Thyme text (the contents of a .phn). `file` names it in messages.
[[nodiscard]] Result<Scene> scene_from_thyme(std::string_view text, std::string_view file,
                                             Diagnostics& diagnostics);

/// Extracts `scene.phn` from the bytes of a .phz archive, refusing members larger than
/// `max_unpacked_bytes`. Nothing is written to disk.
[[nodiscard]] Result<std::string> unpack_phz(std::string_view archive_bytes, std::string_view file,
                                             std::size_t max_unpacked_bytes);

/// Packs Thyme text as a .phz archive (a zip whose only member is `scene.phn`).
[[nodiscard]] Result<std::string> pack_phz(std::string_view scene_text);

/// Checks a scene for what mechfab cannot use: non-finite or absurd numbers, degenerate,
/// zero-size or self-intersecting outlines, duplicate geomIDs, joints naming missing geoms,
/// exclusions naming missing geoms. Returns the first problem as a BadInput error.
[[nodiscard]] Result<void> validate_scene(const Scene& scene);

/// Thyme text for a scene, readable by Algodoo 2.1 and by `scene_from_thyme`.
[[nodiscard]] std::string scene_to_thyme(const Scene& scene);

}  // namespace mechfab
