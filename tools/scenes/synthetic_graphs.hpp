#pragma once
// Synthetic mechanisms at the observation level (graphs, not scenes: no shape, no motion), for
// the layout's benchmarks and tests: a chassis, chains of
// four-bar linkages (joints), gear chains (contacts), and bars that overlap their neighbours
// (overlaps that force inclusion and, where they cross joints, layering). Deterministic per
// (parts, seed).
#include <algorithm>
#include <random>
#include <set>

#include "mechfab/observations.hpp"

namespace mechfab::scenes {

inline Observations synthetic_mechanism(int parts, unsigned seed = 7) {
  std::mt19937 rng(seed);
  Observations o;
  for (int i = 1; i <= parts; ++i) o.parts.push_back(i);
  auto pair = [](NodeId a, NodeId b, int f) { return NodePair{std::min(a, b), std::max(a, b), f}; };
  std::set<std::pair<NodeId, NodeId>> used;
  auto fresh = [&](NodeId a, NodeId b) { return a != b && used.insert({std::min(a, b), std::max(a, b)}).second; };
  for (int i = 1; i <= parts; ++i) {
    const int kind = i % 3;
    if (kind == 0 && fresh(kChassisNode, i)) {  // a crank or gear on the background
      o.joints.push_back(pair(kChassisNode, i, 0));
      o.axles.push_back({{static_cast<double>(i), 0.0}, {}, {kChassisNode, static_cast<NodeId>(i)}, false});
    } else if (kind == 1 && i > 1 && fresh(i - 1, i)) {  // a link hinged to the previous part
      o.joints.push_back(pair(i - 1, i, 0));
      o.axles.push_back({{static_cast<double>(i), 1.0}, {}, {static_cast<NodeId>(i - 1), static_cast<NodeId>(i)}, false});
    } else if (kind == 2 && i > 2 && fresh(i - 2, i)) {  // a gear meshing with an earlier gear
      o.contacts.push_back(pair(i - 2, i, 0));
    }
  }
  // Overlaps between nearby parts; a few detachments and erasures.
  std::uniform_int_distribution<int> near(1, 4);
  for (int i = 1; i <= parts; ++i) {
    const int j = i + near(rng);
    if (j <= parts && fresh(i, j)) o.overlaps.push_back(pair(i, j, 0));
  }
  for (const Axle& a : o.axles) {
    const NodeId hi = a.nodes.back();
    if (hi + 2 <= parts && rng() % 4 == 0) o.detachments.push_back({hi + 2, a.nodes.front(), hi, 0, 0});
  }
  for (const NodePair& p : o.overlaps)
    if (rng() % 6 == 0) o.erasures.push_back({p.b, p.a});
  std::sort(o.joints.begin(), o.joints.end(), [](const NodePair& x, const NodePair& y) { return std::pair(x.a, x.b) < std::pair(y.a, y.b); });
  return o;
}

}  // namespace mechfab::scenes
