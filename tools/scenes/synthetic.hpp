// Synthetic mechanisms for scripts/bench (bench/stage_bench.cpp), as Designs: real scenes
// (geoms, hinges, motors) that go through the whole pipeline. Like every scene, `build`
// scales them to fit 150 mm, so more parts are smaller parts at print. Deterministic per
// (family, parts).
//
// - gears:    rows of gear chains: five involute spur gears (GearSpec, module 0.12 m,
//             z = 15, THIN backlash) on background hinges, the first of each chain on a
//             motor; contacts only.
// - fourbars: rows of crank-rocker four-bar linkages (crank on a motor, coupler, rocker on
//             the background), neighbours close enough that a rocker sweeps over the next
//             crank and coupler: overlaps between linkages.
// - mixed:    modules of a motor gear A driving gear B, B the crank of a four-bar whose
//             coupler crosses both gears and whose rocker turns on an axle inside gear A's
//             disc (gear A passes over it): overlaps that force inclusions (B holds its
//             coupler) and layerings (A against the rocker), contacts between the gears.
//
// Gears collide on layer A, bars on none; one glued base box on the background, below
// everything, collides with nothing.
#pragma once

#include <string>
#include <string_view>

#include "design.hpp"

namespace mechfab::scenes {

enum class Family { Gears, FourBars, Mixed };

// "gears", "fourbars" or "mixed".
[[nodiscard]] std::string_view to_string(Family family);
// The family named `name` into `out`; false (out untouched) for an unknown name.
[[nodiscard]] bool family_from_string(std::string_view name, Family& out);

// The design's name, "synthetic-<family>-<parts>" (its .phn file is this plus ".phn").
[[nodiscard]] std::string synthetic_name(Family family, int parts);

// A finished design of about `parts` moving parts (rounded up to whole modules: 5 gears,
// 3 bars, 4 parts), plus the base box. Throws std::invalid_argument when parts < 1.
[[nodiscard]] Design synthetic_design(Family family, int parts);

}  // namespace mechfab::scenes
