// A Design through the core's Thyme reader: see to_scene.hpp.
#include "to_scene.hpp"

#include <stdexcept>
#include <string>
#include <utility>

#include "mechfab/read_scene.hpp"

namespace mechfab::scenes {

mechfab::Scene to_scene(const Design& d, Diagnostics& diagnostics) {
  const std::string file = d.name + ".phn";
  Result<mechfab::Scene> scene = scene_from_thyme(write_phn(d), file, diagnostics);
  if (!scene) {
    throw std::runtime_error(mechfab::to_string(scene.error()));
  }
  return std::move(*scene);
}

mechfab::Scene to_scene(const Design& d) {
  Diagnostics diagnostics;
  return to_scene(d, diagnostics);
}

}  // namespace mechfab::scenes
