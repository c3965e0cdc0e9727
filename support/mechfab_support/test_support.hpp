#pragma once
// Helpers shared by the test suites.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "mechfab/read_scene.hpp"

namespace mechfab::test {

inline std::filesystem::path source_dir() { return MECHFAB_SOURCE_DIR; }
inline std::filesystem::path shared_dir() { return MECHFAB_SHARED_DIR; }

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A test name for an example file: "three-leg.phn" -> "three_leg" (gtest names are identifiers).
inline std::string example_test_name(std::string file) {
  file = file.substr(0, file.find('.'));
  for (char& c : file)
    if (c == '-') c = '_';
  return file;
}

// Parses Thyme text that must be valid.
inline Scene scene_of(std::string_view text) {
  Diagnostics d;
  auto s = scene_from_thyme(text, "test.phn", d);
  if (!s) throw std::runtime_error(to_string(s.error()));
  return *s;
}

// Decodes standard base64 (the report embeds its images and meshes so).
inline std::string unbase64(const std::string& s) {
  auto digit = [](char c) -> std::uint32_t {
    if (c >= 'A' && c <= 'Z') return static_cast<std::uint32_t>(c - 'A');
    if (c >= 'a' && c <= 'z') return static_cast<std::uint32_t>(c - 'a' + 26);
    if (c >= '0' && c <= '9') return static_cast<std::uint32_t>(c - '0' + 52);
    return c == '+' ? 62u : 63u;
  };
  std::string out;
  for (std::size_t i = 0; i + 3 < s.size(); i += 4) {
    const std::uint32_t v = digit(s[i]) << 18 | digit(s[i + 1]) << 12 | (s[i + 2] == '=' ? 0 : digit(s[i + 2]) << 6) |
                            (s[i + 3] == '=' ? 0 : digit(s[i + 3]));
    out += static_cast<char>(v >> 16);
    if (s[i + 2] != '=') out += static_cast<char>((v >> 8) & 0xFF);
    if (s[i + 3] != '=') out += static_cast<char>(v & 0xFF);
  }
  return out;
}

}  // namespace mechfab::test
