// The `read` stage: file -> bytes -> Scene -> validated Scene.
#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "mechfab/read_scene.hpp"
#include "mechfab/scene_json.hpp"

namespace mechfab {

std::string_view to_string(SceneFormat format) {
  switch (format) {
    case SceneFormat::Phz: return "phz";
    case SceneFormat::Phn: return "phn";
    case SceneFormat::Json: return "json";
  }
  return "?";
}

Result<SceneFormat> format_from_path(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".phz") return SceneFormat::Phz;
  if (ext == ".phn") return SceneFormat::Phn;
  if (ext == ".json") return SceneFormat::Json;
  return make_error(ErrorCode::BadUsage,
                    fmt::format("'{}': unknown scene format '{}' (use .phz, .phn or .json)", path.string(), ext));
}

Result<Scene> read_scene(const std::filesystem::path& path, const ReadOptions& options, Diagnostics& diagnostics) {
  const std::string name = path.string();
  const SourceLocation where{name, 0, 0};
  auto format = format_from_path(path);
  if (!format) return std::unexpected(Error{ErrorCode::BadInput, format.error().message, where});
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return make_error(ErrorCode::BadInput, "no such file (or not a regular file)", where);
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return make_error(ErrorCode::BadInput, fmt::format("cannot read: {}", ec.message()), where);
  if (size > options.max_file_bytes)
    return make_error(ErrorCode::BadInput,
                      fmt::format("the file is {} bytes, more than the {} bytes accepted", size, options.max_file_bytes),
                      where);
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::BadInput, "cannot open the file", where);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) return make_error(ErrorCode::BadInput, "cannot read the whole file", where);

  // Content wins over the extension for archives: a .phn that is really a zip is read as one.
  const bool is_zip = bytes.starts_with("PK\x03\x04") || bytes.starts_with("PK\x05\x06");
  Result<Scene> scene = make_error(ErrorCode::Internal, "unreachable");
  if (*format == SceneFormat::Json) {
    scene = scene_from_json(bytes, name);
  } else if (*format == SceneFormat::Phz || is_zip) {
    auto text = unpack_phz(bytes, name, options.max_unpacked_bytes);
    if (!text) return std::unexpected(text.error());
    scene = scene_from_thyme(*text, name + "/scene.phn", diagnostics);
  } else {
    scene = scene_from_thyme(bytes, name, diagnostics);
  }
  if (!scene) return scene;
  if (auto ok = validate_scene(*scene); !ok) {
    Error e = ok.error();
    if (e.location.file.empty()) e.location = where;
    return std::unexpected(std::move(e));
  }
  return scene;
}

}  // namespace mechfab
