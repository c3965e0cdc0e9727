#pragma once
// Helpers shared by the test suites.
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

}  // namespace mechfab::test
