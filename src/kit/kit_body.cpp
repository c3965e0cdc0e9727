// A rigid body of several parts made one solid for the kit: its parts' slabs, placed as
// assembled, united level by level.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "mechfab/kit.hpp"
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
    // Parts that touch face to face come within float precision of each other: the union is
    // closed by kFuseMm so that they make one solid.
    Region r = prisms.size() == 1 ? prisms.front()
                                  : offset(union_of([&] {
                                             std::vector<Region> grown;
                                             for (const Region& p : prisms) grown.push_back(offset(p, kFuseMm, 1e-3));
                                             return grown;
                                           }()),
                                           -kFuseMm, 1e-3);
    if (!out.slabs.empty() && std::fabs(out.slabs.back().z1_mm - lo) < kEps && out.slabs.back().bottom == out.slabs.back().top &&
        out.slabs.back().bottom == r) {
      out.slabs.back().z1_mm = hi;
      continue;
    }
    out.slabs.push_back({lo, hi, r, r});
  }
  return out;
}

}  // namespace mechfab
