#pragma once
/// Deterministic dumps of stage outputs (JSON, SVG) written by `build`.
#include <string>
#include <string_view>
#include <utility>

#include "mechfab/chassis.hpp"
#include "mechfab/geometry.hpp"
#include "mechfab/layout.hpp"
#include "mechfab/observations.hpp"
#include "mechfab/scene.hpp"
#include "mechfab/trajectory.hpp"

namespace mechfab {

/// `trajectory.json` (mechfab.trajectory/1): frames, poses, contacts, background loads.
[[nodiscard]] std::string trajectory_to_json(const Trajectory& trajectory);

/// `observations.json` (mechfab.observations/1): every set, pairs named by part, with the
/// frame where each was first seen.
[[nodiscard]] std::string observations_to_json(const Observations& observations, const Scene& scene);

/// `graph.svg`: the mechanism graph (parts in scene colours, edges by kind). With an
/// orientation (after the layout stage): inclusion edges as arrows from the including part,
/// layering edges in red, interactions in blue (Figure 3 middle). `marked` nodes (the parts
/// of an infeasible layout's conflict) get a red ring.
[[nodiscard]] std::string graph_to_svg(const Observations& observations, const Scene& scene,
                                       const Orientation* orientation = nullptr,
                                       const std::vector<NodeId>& marked = {});

/// `layout.json` (mechfab.layout/1): intervals, every rule with its provenance, solver status.
[[nodiscard]] std::string layout_to_json(const Orientation& orientation, const Layout& layout);

/// Readers of the JSON dumps above: `X_from_json(X_to_json(x))` gives back x as dumped (a
/// dump of what is read is byte-identical to the text). BadInput (with the key) when the
/// text is not such a dump.
[[nodiscard]] Result<Trajectory> trajectory_from_json(std::string_view text);
[[nodiscard]] Result<Observations> observations_from_json(std::string_view text);
/// The layout dump holds the orientation's rules and restarts (not its free-choice marks)
/// and the layout; the orientation's nodes are the intervals' nodes.
[[nodiscard]] Result<std::pair<Orientation, Layout>> layout_from_json(std::string_view text);

/// `geometry.json` (mechfab.geometry/1): each part's solid (its slabs, levels, pose at rest,
/// volume, fins, thickenings, problems), the joints and drives built, the warnings. Loops are
/// flat coordinate arrays (mm); meshes are not dumped (each is mesh_stack() of its slabs).
[[nodiscard]] std::string geometry_to_json(const Geometry& geometry);
/// `chassis.json` (mechfab.chassis/1): the optimisation grid and densities, the outline,
/// base and posts, the axles and motor mounts, and the wall slabs (the mesh as above).
[[nodiscard]] std::string chassis_to_json(const Chassis& chassis);
/// Their readers, as above: the meshes are made again from the slabs.
[[nodiscard]] Result<Geometry> geometry_from_json(std::string_view text);
[[nodiscard]] Result<Chassis> chassis_from_json(std::string_view text);

/// `depth.svg`: each part's interval as a bar over the levels.
[[nodiscard]] std::string depth_to_svg(const Orientation& orientation, const Layout& layout, const Scene& scene);

}  // namespace mechfab
