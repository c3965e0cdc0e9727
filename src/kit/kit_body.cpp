// A rigid body of several parts made one solid for the kit: its parts' slabs, placed as
// assembled, united level by level.
#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "mechfab/kit.hpp"
#include "mechfab/observations.hpp"
#include "mechfab/polygon.hpp"

namespace mechfab {

Result<KitSolid> fuse_solids(const std::vector<KitSolid>& parts) {
  if (parts.empty()) return make_error(ErrorCode::Internal, "fuse_solids: no part");
  if (parts.size() == 1) return parts.front();
  constexpr double kEps = 1e-9;
  KitSolid out;
  out.part = parts.front().part;
  for (const KitSolid& p : parts) out.name += (out.name.empty() ? "" : "+") + p.name;
  // Every part's slabs in the world (the fused solid's frame), and every height one starts
  // or ends at.
  std::vector<std::vector<Slab>> world(parts.size());
  std::vector<double> zs;
  for (std::size_t i = 0; i < parts.size(); ++i)
    for (const Slab& s : parts[i].slabs) {
      world[i].push_back({s.z0_mm, s.z1_mm, transformed(s.bottom, parts[i].rest_mm), transformed(s.top, parts[i].rest_mm)});
      zs.push_back(s.z0_mm);
      zs.push_back(s.z1_mm);
    }
  std::sort(zs.begin(), zs.end());
  zs.erase(std::unique(zs.begin(), zs.end(), [](double a, double b) { return b - a < kEps; }), zs.end());
  for (std::size_t k = 0; k + 1 < zs.size(); ++k) {
    const double lo = zs[k], hi = zs[k + 1];
    std::vector<Region> prisms;
    std::vector<std::size_t> owners;
    const Slab* tapered = nullptr;
    std::size_t tapered_part = 0;
    for (std::size_t i = 0; i < parts.size(); ++i)
      for (const Slab& s : world[i]) {
        if (s.z0_mm > lo + kEps || s.z1_mm < hi - kEps) continue;
        owners.push_back(i);
        if (s.bottom == s.top) {
          prisms.push_back(s.bottom);
        } else {
          tapered = &s;
          tapered_part = i;
        }
      }
    if (owners.empty()) continue;
    if (tapered) {
      // A tapered slab cannot be cut in height, nor united with another part's slab.
      if (owners.size() > 1 || tapered->z0_mm < lo - kEps || tapered->z1_mm > hi + kEps) {
        std::string others;
        for (const std::size_t i : owners)
          if (i != tapered_part) others += (others.empty() ? "" : ", ") + parts[i].name;
        if (others.empty())
          for (std::size_t i = 0; i < parts.size(); ++i)
            if (i != tapered_part) others += (others.empty() ? "" : ", ") + parts[i].name;
        return make_error(ErrorCode::NotFabricable,
                          fmt::format("{} is fused to {} where it tapers (z {:.1f}-{:.1f} mm): the kit cannot make them "
                                      "one piece there; glue them",
                                      parts[tapered_part].name, others, tapered->z0_mm, tapered->z1_mm));
      }
      out.slabs.push_back(*tapered);
      continue;
    }
    // Parts that touch face to face come within float precision of each other: where their
    // union falls apart, it is closed by kFuseMm so that they make one solid.
    Region r = prisms.size() == 1 ? prisms.front() : union_of(prisms);
    if (prisms.size() > 1 && region_pieces(r).size() > 1) {
      std::vector<Region> grown;
      for (const Region& p : prisms) grown.push_back(offset(p, kFuseMm, 1e-3));
      r = offset(union_of(grown), -kFuseMm, 1e-3);
    }
    if (!out.slabs.empty() && std::fabs(out.slabs.back().z1_mm - lo) < kEps && out.slabs.back().bottom == out.slabs.back().top &&
        out.slabs.back().bottom == r) {
      out.slabs.back().z1_mm = hi;
      continue;
    }
    out.slabs.push_back({lo, hi, r, r});
  }
  return out;
}

Result<Kit> make_kit(const Geometry& geometry, const std::vector<Slab>* chassis_slabs,
                     const std::vector<std::vector<NodeId>>& bodies, const KitOptions& options, Vec2 bed_mm,
                     double gap_mm) {
  std::map<NodeId, std::size_t> body_of;
  for (std::size_t b = 0; b < bodies.size(); ++b)
    if (bodies[b].size() > 1)
      for (const NodeId n : bodies[b]) body_of[n] = b;
  std::vector<KitSolid> solids;
  std::vector<std::vector<KitSolid>> fused_parts(bodies.size());
  std::map<std::string, Color> colors;
  for (const PartSolid& p : geometry.parts) {
    if (p.mesh.triangles.empty()) continue;  // absorbed by a rigid partner
    if (const auto b = body_of.find(p.node); b != body_of.end()) {
      fused_parts[b->second].push_back({p.node, p.name, p.slabs, p.rest_mm});
      continue;
    }
    solids.push_back({p.node, p.name, p.slabs, p.rest_mm});
    colors[p.name] = p.color;
  }
  std::vector<std::string> unfused;
  for (std::size_t b = 0; b < fused_parts.size(); ++b) {
    if (fused_parts[b].empty()) continue;
    // In the body's order (the verification's: by node), so that its name is the same.
    const auto rank = [&](const KitSolid& s) { return std::find(bodies[b].begin(), bodies[b].end(), s.part) - bodies[b].begin(); };
    std::stable_sort(fused_parts[b].begin(), fused_parts[b].end(),
                     [&](const KitSolid& x, const KitSolid& y) { return rank(x) < rank(y); });
    Color color{1.0, 1.0, 1.0, 1.0};  // its first part's
    for (const PartSolid& p : geometry.parts)
      if (p.node == fused_parts[b].front().part) color = p.color;
    auto fused = fuse_solids(fused_parts[b]);
    if (!fused) {
      if (fused.error().code != ErrorCode::NotFabricable) return std::unexpected(fused.error());
      unfused.push_back(fused.error().message);
      continue;
    }
    colors[fused->name] = color;
    solids.push_back(std::move(*fused));
  }
  if (chassis_slabs) {
    solids.push_back({kChassisNode, "chassis", *chassis_slabs, Pose2{}});
    colors["chassis"] = Color{0.55, 0.36, 0.17, 1.0};
  }
  auto plan = plan_kit(solids, options);
  if (!plan) return std::unexpected(plan.error());
  Kit kit = pack_kit(std::move(*plan), bed_mm, gap_mm);
  kit.problems.insert(kit.problems.begin(), unfused.begin(), unfused.end());
  kit.colors = std::move(colors);
  return kit;
}

}  // namespace mechfab
