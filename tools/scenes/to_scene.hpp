// A Design as the core's Scene: the scene `mechfab build` reads from the design's .phn file.
// It is the core's own reader (scene_from_thyme) on the text write_phn writes, so what a test
// or a benchmark gets here is what a build of the written file gets.
#pragma once

#include "design.hpp"
#include "mechfab/error.hpp"
#include "mechfab/scene.hpp"

namespace mechfab::scenes {

// The scene read from write_phn(d), named "<d.name>.phn" in locations (d finished). The
// reader's warnings go to `diagnostics`; a reader error is thrown as std::runtime_error with
// its message ("file:line:col: ...").
[[nodiscard]] mechfab::Scene to_scene(const Design& d, Diagnostics& diagnostics);
// The same, warnings dropped.
[[nodiscard]] mechfab::Scene to_scene(const Design& d);

}  // namespace mechfab::scenes
