#pragma once
// Synthetic mechanisms as real scenes (geoms, hinges, motors) that go through the whole
// pipeline, for scripts/bench. Like every scene, `build` scales them to fit 150 mm, so more
// parts are smaller parts at print. Deterministic per (family, parts).
//
// - gears:    rows of gear chains: five involute spur gears (z = 15, module 0.12 m) on
//             background hinges, the first of each chain on a motor; contacts only.
// - fourbars: rows of crank-rocker four-bar linkages (crank on a motor, coupler, rocker on
//             the background), neighbours close enough that a rocker sweeps over the next
//             crank and coupler: overlaps between linkages.
// - mixed:    modules of a motor gear A driving gear B, B the crank of a four-bar whose
//             coupler crosses both gears and whose rocker turns on an axle inside gear A's
//             disc (gear A passes over it): overlaps that force inclusions (B holds its
//             coupler) and layerings (A against the rocker), contacts between the gears.
#include <string>
#include <string_view>

#include "mechfab/scene.hpp"

namespace mechfab::bench {

enum class Family { Gears, FourBars, Mixed };

[[nodiscard]] std::string_view to_string(Family family);
[[nodiscard]] bool family_from_string(std::string_view name, Family& out);

/// A scene of about `parts` moving parts (rounded up to whole modules: 5 gears, 3 bars,
/// 4 parts), plus one glued base box on the background.
[[nodiscard]] Scene synthetic_scene(Family family, int parts);

}  // namespace mechfab::bench
