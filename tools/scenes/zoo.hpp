// The mechfab zoo: classic mechanisms drawn the way an Algodoo user draws them.  Each module
// (zoo_sliders.cpp, zoo_linkages.cpp, zoo_gears.cpp, zoo_cams.cpp) lists its
// scenes in README order.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "design.hpp"

namespace mechfab::scenes {

// One scene of a generator: its file name (without .phn) and its builder.
struct SceneEntry {
  std::string name;
  std::function<Design()> make;
};

std::vector<SceneEntry> zoo_sliders();
std::vector<SceneEntry> zoo_linkages();
std::vector<SceneEntry> zoo_gears();
std::vector<SceneEntry> zoo_cams();

// All zoo scenes in README order (sliders, linkages, gears, cams); throws
// std::logic_error when two share a name.
std::vector<SceneEntry> zoo_all();

// Why a mechanism that prints has no handle (zoo.HANDLE_NOTES; empty today).
const std::map<std::string, std::string>& zoo_handle_notes();
// Why a mechanism is refused, in a maker's words (zoo.NOTES; empty today).
const std::map<std::string, std::string>& zoo_notes();

}  // namespace mechfab::scenes
