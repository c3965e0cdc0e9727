#pragma once
/// Deterministic dumps of stage outputs (JSON, SVG) written by `build`.
#include <string>

#include "mechfab/observations.hpp"
#include "mechfab/scene.hpp"
#include "mechfab/trajectory.hpp"

namespace mechfab {

/// `trajectory.json` (mechfab.trajectory/1): frames, poses, contacts, background loads.
[[nodiscard]] std::string trajectory_to_json(const Trajectory& trajectory);

/// `observations.json` (mechfab.observations/1): every set, pairs named by part, with the
/// frame where each was first seen.
[[nodiscard]] std::string observations_to_json(const Observations& observations, const Scene& scene);

/// `graph.svg`: the mechanism graph (parts in scene colours, edges by kind).
[[nodiscard]] std::string graph_to_svg(const Observations& observations, const Scene& scene);

}  // namespace mechfab
