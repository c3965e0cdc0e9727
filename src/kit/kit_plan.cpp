// A kit's pieces: each solid cut between its slabs into pieces that print flat without
// support, and the order that puts them together from below.
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <queue>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mechfab/kit.hpp"
#include "mechfab/parallel.hpp"

namespace mechfab {

namespace {

// Whether a region is empty or only slivers narrower than kSliverWidthMm on average (what
// check_support leaves out of a ceiling).
bool only_slivers(const Region& region) {
  for (const Region& piece : region_pieces(region)) {
    double rim = 0.0;
    for (const Loop& l : piece)
      for (std::size_t i = 0; i < l.size(); ++i) rim += std::hypot(l[(i + 1) % l.size()].x - l[i].x, l[(i + 1) % l.size()].y - l[i].y);
    if (rim > 0.0 && 2.0 * region_area(piece) / rim >= kSliverWidthMm) return false;
  }
  return true;
}

// The piece as printed from its slabs: upright (its bottom on the bed) or flipped (half a
// turn about x, its top on the bed), centred on x = y = 0, and what it needs support for.
// `mesh`: the mesh of its slabs, as assembled (one for both ways up).
void finish_piece(KitPiece& p, const Mesh& mesh, const SupportRules& rules) {
  Box2 box;
  double z0 = 1e300, z1 = -1e300;
  for (const Slab& s : p.slabs) {
    z0 = std::min(z0, s.z0_mm);
    z1 = std::max(z1, s.z1_mm);
    for (const Region* r : {&s.bottom, &s.top}) {
      const Box2 b = bounds(*r);
      box.min = {std::min(box.min.x, b.min.x), std::min(box.min.y, b.min.y)};
      box.max = {std::max(box.max.x, b.max.x), std::max(box.max.y, b.max.y)};
    }
  }
  const double cx = 0.5 * (box.min.x + box.max.x), cy = 0.5 * (box.min.y + box.max.y);
  p.print_pose = Pose3{};
  if (p.flipped) {
    p.print_pose.rotation = {1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0};
    p.print_pose.translation = {-cx, cy, z1};
  } else {
    p.print_pose.translation = {-cx, -cy, -z0};
  }
  p.mesh = posed(mesh, p.print_pose);
  for (Vec3& v : p.mesh.vertices)
    if (std::abs(v.z) < 1e-9) v.z = 0.0;  // the face on the bed exactly at 0
  p.support = check_support(p.mesh, rules);
}

// Slabs first..last as one piece, printed one way up. `meshes` keeps each span's mesh, made
// once for both ways up.
using SpanMeshes = std::map<std::pair<std::size_t, std::size_t>, Mesh>;
Result<KitPiece> printed_piece(const std::vector<Slab>& slabs, std::size_t first, std::size_t last, bool flipped,
                               const SupportRules& rules, SpanMeshes& meshes) {
  KitPiece p;
  p.first_slab = first;
  p.last_slab = last;
  p.slabs.assign(slabs.begin() + static_cast<std::ptrdiff_t>(first), slabs.begin() + static_cast<std::ptrdiff_t>(last) + 1);
  p.z0_mm = p.slabs.front().z0_mm;
  p.z1_mm = p.slabs.back().z1_mm;
  p.flipped = flipped;
  auto known = meshes.find({first, last});
  if (known == meshes.end()) {
    auto mesh = mesh_stack(p.slabs);
    if (!mesh) return std::unexpected(mesh.error());
    known = meshes.emplace(std::pair{first, last}, std::move(*mesh)).first;
  }
  finish_piece(p, known->second, rules);
  return p;
}

}  // namespace

Result<std::vector<KitPiece>> cut_for_flat_print(NodeId part, const std::string& name, const std::vector<Slab>& slabs,
                                                 Pose2 rest_mm, const std::vector<std::size_t>& cuts,
                                                 const KitOptions& options) {
  const std::size_t n = slabs.size();
  // What needs support is local: a face of a slab's walls, or a ceiling where one slab
  // meets the next, held by the walls of the slab on the other side. So a piece prints one
  // way when each slab alone does and each pair of neighbours does: checked once each.
  SpanMeshes meshes;
  auto prints = [&](std::size_t i, std::size_t j, bool flipped) -> Result<bool> {
    auto p = printed_piece(slabs, i, j, flipped, options.rules, meshes);
    if (!p) return std::unexpected(p.error());
    return !p->support.needs_support();
  };
  // Prisms spare the meshes: one alone prints both ways, and on a prism below that holds all
  // of it, a prism prints upright (no ceiling between them); flipped, the other way round.
  auto prism_slab = [&](std::size_t k) { return slabs[k].bottom == slabs[k].top; };
  std::vector<std::array<char, 2>> alone(n), pair(n, {1, 1});  // [upright, flipped]
  for (std::size_t k = 0; k < n; ++k)
    for (const int w : {0, 1}) {
      const auto sw = static_cast<std::size_t>(w);
      if (prism_slab(k)) {
        alone[k][sw] = 1;
      } else {
        auto one = prints(k, k, w == 1);
        if (!one) return std::unexpected(one.error());
        alone[k][sw] = *one;
      }
      if (k == 0) continue;
      // Upright, the ceiling between k - 1 and k is what of k overhangs k - 1.
      const Region& upper = w == 0 ? slabs[k].bottom : slabs[k - 1].top;
      const Region& lower = w == 0 ? slabs[k - 1].top : slabs[k].bottom;
      if (prism_slab(k - 1) && prism_slab(k) && only_slivers(difference(upper, lower))) continue;
      auto two = prints(k - 1, k, w == 1);
      if (!two) return std::unexpected(two.error());
      pair[k][sw] = *two;
    }
  auto is_cut = [&](std::size_t k) { return std::find(cuts.begin(), cuts.end(), k) != cuts.end(); };
  // reach[w][i]: the highest slab a piece from slab i printed way w goes up to (i - 1: none).
  std::array<std::vector<std::ptrdiff_t>, 2> reach;
  for (const int w : {0, 1}) {
    auto& r = reach[static_cast<std::size_t>(w)];
    r.assign(n, 0);
    for (std::size_t i = n; i-- > 0;) {
      const auto sw = static_cast<std::size_t>(w);
      if (!alone[i][sw]) {
        r[i] = static_cast<std::ptrdiff_t>(i) - 1;
      } else if (i + 1 < n && pair[i + 1][sw] && !is_cut(i + 1) && alone[i + 1][sw]) {
        r[i] = r[i + 1];
      } else {
        r[i] = static_cast<std::ptrdiff_t>(i);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (reach[0][i] < static_cast<std::ptrdiff_t>(i) && reach[1][i] < static_cast<std::ptrdiff_t>(i))
      // one slab that needs support both ways: not a stack the geometry makes
      return make_error(ErrorCode::Internal, fmt::format("{}: its slab at z {:.2f}-{:.2f} mm prints neither way up "
                                                         "without support",
                                                         name, slabs[i].z0_mm, slabs[i].z1_mm));
  auto reaches = [&](std::size_t i, std::size_t j, int w) {
    return reach[static_cast<std::size_t>(w)][i] >= static_cast<std::ptrdiff_t>(j);
  };
  // A cut at slab k is good when a peg of the smallest size finds room where the two
  // slabs meet (the socket's depth is seen when the pieces are joined).
  const double keep = options.min_peg_mm / std::sqrt(2.0) + options.peg_fit_mm + options.wall_mm;
  std::vector<char> bad_cut(n, 0);
  for (std::size_t k = 1; k < n; ++k)
    bad_cut[k] = region_area(offset(intersection(slabs[k - 1].top, slabs[k].bottom), -keep, 0.01)) <= 0.0;
  // A piece holds a socket at a cut face when it is prisms for the shallowest socket and
  // its wall beyond from there. A piece that holds none at either face is thin: pegs must
  // stand on it at each cut face, and so each of them must be up as printed: it is a bad
  // piece when it is cut at both faces (one of them lies on the bed), or at one face and
  // cannot be printed with that face up.
  const double socket_reach = options.min_peg_depth_mm + options.wall_mm;
  auto holds_socket = [&](std::size_t i, std::size_t j, bool at_bottom) {
    double depth = 0.0;
    for (std::size_t m = 0; m <= j - i && depth < socket_reach - 1e-9; ++m) {
      const std::size_t k = at_bottom ? i + m : j - m;
      if (!prism_slab(k)) break;
      depth += slabs[k].z1_mm - slabs[k].z0_mm;
    }
    return depth >= socket_reach - 1e-9;
  };
  auto bad_piece = [&](std::size_t i, std::size_t j) {
    if (holds_socket(i, j, true) || holds_socket(i, j, false)) return false;
    const bool cut_below = i > 0, cut_above = j + 1 < n;
    if (cut_below && cut_above) return true;
    if (cut_below) return !reaches(i, j, 1);  // its bottom up: flipped
    if (cut_above) return !reaches(i, j, 0);  // its top up: upright
    return false;
  };
  // The fewest bad cuts and thin pieces (each a joint with no peg: glue), and of those the
  // fewest pieces (dynamic programming over the cut before each slab); of equal ones, the
  // lower pieces longest.
  std::vector<std::pair<std::size_t, std::size_t>> best(n + 1, {SIZE_MAX, SIZE_MAX});
  std::vector<std::size_t> from(n + 1, 0);
  best[0] = {0, 0};
  for (std::size_t k = 1; k <= n; ++k)
    for (std::size_t i = 0; i < k; ++i) {
      if ((!reaches(i, k - 1, 0) && !reaches(i, k - 1, 1)) || best[i].first == SIZE_MAX) continue;
      const std::size_t bad = (i > 0 && bad_cut[i] ? 1 : 0) + (bad_piece(i, k - 1) ? 1 : 0);
      const std::pair<std::size_t, std::size_t> c{best[i].first + bad, best[i].second + 1};
      if (c <= best[k]) best[k] = c, from[k] = i;
    }
  std::vector<std::pair<std::size_t, std::size_t>> spans;
  for (std::size_t k = n; k > 0; k = from[k]) spans.emplace_back(from[k], k - 1);
  std::reverse(spans.begin(), spans.end());
  std::vector<KitPiece> pieces;
  for (const auto& [i, j] : spans) {
    // The way up with more area on the bed, of those it prints.
    const bool up = reaches(i, j, 0), down = reaches(i, j, 1);
    const bool flipped = !up || (down && region_area(slabs[j].top) > region_area(slabs[i].bottom));
    auto p = printed_piece(slabs, i, j, flipped, options.rules, meshes);
    if (!p) return std::unexpected(p.error());
    p->prints_either_way = up && down;
    p->part = part;
    p->rest_mm = rest_mm;
    pieces.push_back(std::move(*p));
  }
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    pieces[k].name = pieces.size() > 1 ? fmt::format("{}.{}", name, k + 1) : name;
    pieces[k].solid = name;
  }
  return pieces;
}

namespace {

// A slab's footprint in the world (a tapered slab: both its faces).
struct Footprint {
  double z0 = 0.0, z1 = 0.0;
  Region region;
  Box2 box;
};

std::vector<Footprint> footprints(const KitPiece& piece) {
  std::vector<Footprint> out;
  for (const Slab& s : piece.slabs) {
    Region r = transformed(s.bottom, piece.rest_mm);
    if (s.top != s.bottom) r = union_of({r, transformed(s.top, piece.rest_mm)});
    const Box2 box = bounds(r);
    out.push_back({s.z0_mm, s.z1_mm, std::move(r), box});
  }
  return out;
}

// `a` wholly lower than `b`, and over it in the plane.
bool under(const Footprint& a, const Footprint& b) {
  constexpr double kTouchMm = 1e-6;
  if (a.z1 > b.z0 + kTouchMm) return false;
  if (a.box.max.x < b.box.min.x || b.box.max.x < a.box.min.x || a.box.max.y < b.box.min.y || b.box.max.y < a.box.min.y)
    return false;
  return region_area(intersection(a.region, b.region)) > kAssemblyOverlapMm2;
}

bool below(const std::vector<Footprint>& a, const std::vector<Footprint>& b) {
  for (const Footprint& fa : a)
    for (const Footprint& fb : b)
      if (under(fa, fb)) return true;
  return false;
}

// Where `a` can be cut so that one piece lies under `b` and the other over it: the slab
// index (in a's solid) the upper piece starts at, when a's slabs under b all lie below its
// slabs over b.
std::optional<std::size_t> cut_apart(const KitPiece& a, const std::vector<Footprint>& fa,
                                     const std::vector<Footprint>& fb) {
  std::optional<std::size_t> last_under, first_over;
  for (std::size_t i = 0; i < fa.size(); ++i)
    for (const Footprint& f : fb) {
      if (under(fa[i], f)) last_under = std::max(last_under.value_or(0), i);
      if (under(f, fa[i])) first_over = std::min(first_over.value_or(fa.size()), i);
    }
  if (!last_under || !first_over || *last_under >= *first_over) return std::nullopt;
  return a.first_slab + *last_under + 1;
}

}  // namespace

Assembly assembly_order(const std::vector<KitPiece>& pieces) {
  const std::size_t n = pieces.size();
  std::vector<std::vector<Footprint>> feet(n);
  for (std::size_t i = 0; i < n; ++i) feet[i] = footprints(pieces[i]);
  Assembly out;
  out.rests_on.resize(n);
  std::vector<int> waiting(n, 0);
  std::vector<std::vector<std::size_t>> above(n);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b)
      if (a != b && below(feet[a], feet[b])) {
        out.rests_on[b].push_back(a);
        above[a].push_back(b);
        ++waiting[b];
      }
  // The lowest free piece first; ties in the order of the list.
  auto later = [&](std::size_t a, std::size_t b) {
    return pieces[a].z0_mm != pieces[b].z0_mm ? pieces[a].z0_mm > pieces[b].z0_mm : a > b;
  };
  std::priority_queue<std::size_t, std::vector<std::size_t>, decltype(later)> ready(later);
  for (std::size_t i = 0; i < n; ++i)
    if (waiting[i] == 0) ready.push(i);
  while (!ready.empty()) {
    const std::size_t i = ready.top();
    ready.pop();
    out.order.push_back(i);
    for (const std::size_t b : above[i])
      if (--waiting[b] == 0) ready.push(b);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (waiting[i] > 0) out.stuck.push_back(i);
  return out;
}

namespace {

Slab prism(double z0, double z1, Region r) { return {z0, z1, r, std::move(r)}; }

Loop square(Vec2 c, double side) {
  const double h = 0.5 * side;
  return on_grid({{c.x - h, c.y - h}, {c.x + h, c.y - h}, {c.x + h, c.y + h}, {c.x - h, c.y + h}});
}

// The region every prism slab of `p` covers from the cut face (its bottom when `from_bottom`,
// else its top) to `reach` into it; nullopt when the piece is not that thick in prisms there.
std::optional<Region> room_from(const KitPiece& p, bool from_bottom, double reach) {
  constexpr double kEps = 1e-9;
  const double face = from_bottom ? p.z0_mm : p.z1_mm;
  std::optional<Region> room;
  double covered = 0.0;
  for (std::size_t k = 0; k < p.slabs.size(); ++k) {
    const Slab& s = p.slabs[from_bottom ? k : p.slabs.size() - 1 - k];
    if (from_bottom ? s.z0_mm >= face + reach - kEps : s.z1_mm <= face - reach + kEps) break;
    if (s.bottom != s.top) return std::nullopt;  // a tapered slab: sockets stay in prisms
    room = room ? intersection(*room, s.bottom) : s.bottom;
    covered = from_bottom ? s.z1_mm - face : face - s.z0_mm;
  }
  if (!room || covered < reach - kEps) return std::nullopt;
  return room;
}

// The centre of a region's largest piece when it lies inside it, else a point of its rim.
Vec2 inner_point(const Region& region) {
  const std::vector<Region> pieces = region_pieces(region);
  if (pieces.empty() || pieces.front().empty()) return {};
  std::size_t best = 0;
  for (std::size_t k = 1; k < pieces.size(); ++k)
    if (region_area(pieces[k]) > region_area(pieces[best])) best = k;
  double a = 0.0, cx = 0.0, cy = 0.0;
  const Loop& outer = pieces[best].front();
  for (std::size_t i = 0; i < outer.size(); ++i) {
    const Vec2 p = outer[i], q = outer[(i + 1) % outer.size()];
    const double w = p.x * q.y - q.x * p.y;
    a += w;
    cx += (p.x + q.x) * w;
    cy += (p.y + q.y) * w;
  }
  const Vec2 c{cx / (3.0 * a), cy / (3.0 * a)};
  return a != 0.0 && inside_region(c, pieces[best]) ? c : outer.front();
}

// Cuts the sockets (each peg's square grown by the fit) into `p` from its cut face to `depth`.
void cut_sockets(KitPiece& p, bool from_bottom, double depth, const Region& sockets) {
  constexpr double kSameMm = 1e-6;  // a socket's end this close to a slab boundary is on it
  const double face = from_bottom ? p.z0_mm : p.z1_mm;
  double end = from_bottom ? face + depth : face - depth;
  std::vector<Slab> out;
  for (const Slab& s : p.slabs) {
    if (std::abs(s.z0_mm - end) < kSameMm) end = s.z0_mm;
    if (std::abs(s.z1_mm - end) < kSameMm) end = s.z1_mm;
  }
  for (const Slab& s : p.slabs) {
    if (s.z0_mm < end && end < s.z1_mm) {  // split where the socket ends (a prism: room_from saw to it)
      out.push_back(prism(s.z0_mm, end, s.bottom));
      out.push_back(prism(end, s.z1_mm, s.bottom));
    } else {
      out.push_back(s);
    }
  }
  for (Slab& s : out)
    if (from_bottom ? s.z1_mm <= end : s.z0_mm >= end) s = prism(s.z0_mm, s.z1_mm, difference(s.bottom, sockets));
  p.slabs = std::move(out);
}

Result<void> join_pieces(KitPlan& plan, const KitOptions& o) {
  const std::size_t solid_pieces = plan.pieces.size();
  std::vector<bool> changed(solid_pieces, false);
  std::vector<KitPiece> dowels;  // appended once every joint is made (the pieces are referenced meanwhile)
  for (std::size_t lower = 0; lower + 1 < solid_pieces; ++lower) {
    const std::size_t upper = lower + 1;
    KitPiece &a = plan.pieces[lower], &b = plan.pieces[upper];
    if (a.part != b.part || a.name == b.name || a.last_slab + 1 != b.first_slab) continue;
    KitJoint j;
    j.part = a.part;
    j.lower = lower;
    j.upper = upper;
    j.z_mm = b.z0_mm;
    // The peg stands on the piece whose cut face is up as printed. A piece that prints
    // either way is turned so that its cut face is up, rather than use separate dowels.
    if (a.flipped && !b.flipped && b.prints_either_way) {
      b.flipped = true;
      changed[upper] = true;
    }
    const bool lower_joined_below = lower > 0 && plan.pieces[lower - 1].part == a.part &&
                                    plan.pieces[lower - 1].last_slab + 1 == a.first_slab;
    if (a.flipped && !b.flipped && a.prints_either_way && !lower_joined_below) {
      a.flipped = false;
      changed[lower] = true;
    }
    const Region meet = intersection(a.slabs.back().top, b.slabs.front().bottom);
    // For one way of pegging: the widest peg, in the deepest socket that leaves a wall beyond
    // its end, that finds room on some patch the pieces meet on (its corner, its fit and a
    // wall inside both pieces); one peg on each patch with room for it.
    struct Pegging {
      PegKind kind;
      double depth = 0.0, side = 0.0;
      std::vector<Vec2> at;
    };
    auto pegging = [&](PegKind kind) -> std::optional<Pegging> {
      for (double side = o.peg_mm; side >= o.min_peg_mm - 1e-9; side -= 0.4) {
        const double keep = side / std::sqrt(2.0) + o.peg_fit_mm + o.wall_mm;
        for (double depth = o.peg_depth_mm; depth >= o.min_peg_depth_mm - 1e-9; depth -= 0.25) {
          const auto in_a = kind != PegKind::OnLower ? room_from(a, false, depth + o.wall_mm) : std::optional<Region>(meet);
          const auto in_b = kind != PegKind::OnUpper ? room_from(b, true, depth + o.wall_mm) : std::optional<Region>(meet);
          if (!in_a || !in_b) continue;
          const Region room = intersection(*in_a, *in_b);
          Pegging p{kind, depth, side, {}};
          for (const Region& patch : region_pieces(meet)) {
            const Region spot = offset(intersection(patch, room), -keep, 0.01);
            if (region_area(spot) > 0.0) p.at.push_back(inner_point(spot));
          }
          if (!p.at.empty()) return p;
        }
      }
      return std::nullopt;
    };
    std::optional<Pegging> best;
    if (!a.flipped) best = pegging(PegKind::OnLower);
    if (b.flipped)
      if (auto p = pegging(PegKind::OnUpper); p && (!best || std::pair{p->side, p->depth} > std::pair{best->side, best->depth}))
        best = std::move(p);
    if (a.flipped && !b.flipped) best = pegging(PegKind::Dowel);
    // No room that way: an upper piece that prints either way turned so its cut face is up
    // (the peg on it), or a lower one (not pegged below yet) so its cut face is up.
    if (!best && !b.flipped && b.prints_either_way)
      if (auto p = pegging(PegKind::OnUpper)) {
        b.flipped = true;
        changed[upper] = true;
        best = std::move(p);
      }
    if (!best && a.flipped && a.prints_either_way && !lower_joined_below)
      if (auto p = pegging(PegKind::OnLower)) {
        a.flipped = false;
        changed[lower] = true;
        best = std::move(p);
      }
    if (!best) {
      // No peg finds room: the two faces are glued, when they meet on enough to hold.
      j.kind = PegKind::Glue;
      j.glue_area_mm2 = region_area(meet);
      if (j.glue_area_mm2 < o.min_glue_area_mm2)
        plan.problems.push_back(fmt::format("{} and {} meet on {:.1f} mm² only: too little for a {:.1f} mm peg in a "
                                            "socket {:.1f} mm deep with a {:.1f} mm wall round it, or for glue to hold "
                                            "(at least {:.0f} mm²)",
                                            a.name, b.name, j.glue_area_mm2, o.min_peg_mm, o.min_peg_depth_mm, o.wall_mm,
                                            o.min_glue_area_mm2));
      plan.joints.push_back(std::move(j));
      continue;
    }
    j.kind = best->kind;
    j.depth_mm = best->depth;
    j.side_mm = best->side;
    j.pegs_mm = best->at;
    Region pegs, sockets;
    for (const Vec2 c : j.pegs_mm) {
      pegs.push_back(square(c, j.side_mm));
      sockets.push_back(square(c, j.side_mm + 2.0 * o.peg_fit_mm));
    }
    const double length = j.depth_mm - o.peg_fit_mm;  // a gap at the peg's end
    if (j.kind == PegKind::OnLower) {
      cut_sockets(b, true, j.depth_mm, sockets);
      a.slabs.push_back(prism(j.z_mm, j.z_mm + length, pegs));
    } else if (j.kind == PegKind::OnUpper) {
      cut_sockets(a, false, j.depth_mm, sockets);
      b.slabs.insert(b.slabs.begin(), prism(j.z_mm - length, j.z_mm, pegs));
    } else {
      cut_sockets(a, false, j.depth_mm, sockets);
      cut_sockets(b, true, j.depth_mm, sockets);
      const std::string& part_name = a.solid;
      for (const Vec2 c : j.pegs_mm) {
        KitPiece d;
        d.part = a.part;
        d.solid = a.solid;
        d.name = fmt::format("{}.peg{}", part_name,
                             std::count_if(dowels.begin(), dowels.end(), [&](const KitPiece& q) { return q.part == a.part; }) + 1);
        d.rest_mm = a.rest_mm;
        d.z0_mm = j.z_mm - length;
        d.z1_mm = j.z_mm + length;
        d.slabs = {prism(d.z0_mm, d.z1_mm, {square(c, j.side_mm)})};
        j.dowels.push_back(solid_pieces + dowels.size());
        dowels.push_back(std::move(d));
      }
    }
    changed[lower] = changed[upper] = true;
    plan.joints.push_back(std::move(j));
  }
  for (KitPiece& d : dowels) plan.pieces.push_back(std::move(d));
  for (std::size_t i = 0; i < plan.pieces.size(); ++i) {
    if (i < solid_pieces && !changed[i]) continue;
    KitPiece& p = plan.pieces[i];
    auto mesh = mesh_stack(p.slabs);
    if (!mesh) return std::unexpected(mesh.error());
    finish_piece(p, *mesh, o.rules);
    if (p.support.needs_support())
      plan.problems.push_back(fmt::format("{} needs support once its pegs and sockets are made ({:.1f} mm²)", p.name,
                                          p.support.overhang_area_mm2));
  }
  plan.assembly = assembly_order(plan.pieces);
  if (!plan.assembly.stuck.empty()) {
    std::vector<std::string> stuck;
    for (const std::size_t i : plan.assembly.stuck) stuck.push_back(plan.pieces[i].name);
    plan.problems.push_back(fmt::format("with their pegs, {} rest on each other in a ring", fmt::join(stuck, ", ")));
  }
  return {};
}

}  // namespace

Result<KitPlan> plan_kit(const std::vector<KitSolid>& solids, const KitOptions& options) {
  const std::size_t n = solids.size();
  std::vector<std::vector<std::size_t>> cuts(n);
  // Each solid's pieces, cut again only when its cuts change; the solids in parallel, the
  // last (the chassis, the largest) first.
  std::vector<std::vector<KitPiece>> cut_pieces(n);
  std::vector<bool> stale(n, true);
  for (;;) {
    const auto cut_one = [&](std::size_t k) -> Result<void> {
      const std::size_t s = n - 1 - k;
      if (!stale[s]) return {};
      auto pieces = cut_for_flat_print(solids[s].part, solids[s].name, solids[s].slabs, solids[s].rest_mm, cuts[s], options);
      if (!pieces) return std::unexpected(pieces.error());
      cut_pieces[s] = std::move(*pieces);
      return {};
    };
    if (auto done = parallel_for(n, 0, cut_one); !done) return std::unexpected(done.error());
    std::fill(stale.begin(), stale.end(), false);
    KitPlan plan;
    std::vector<std::size_t> solid_of;
    for (std::size_t s = 0; s < n; ++s)
      for (const KitPiece& p : cut_pieces[s]) {
        plan.pieces.push_back(p);
        solid_of.push_back(s);
      }
    plan.assembly = assembly_order(plan.pieces);
    if (plan.assembly.stuck.empty()) {
      if (auto joined = join_pieces(plan, options); !joined) return std::unexpected(joined.error());
      return plan;
    }
    // Two stuck pieces that each rest on the other: cut one where it passes from under the
    // other to over it. Each round cuts at least one more slab boundary, so this ends.
    const auto& rests = plan.assembly.rests_on;
    auto on = [&](std::size_t a, std::size_t b) { return std::find(rests[a].begin(), rests[a].end(), b) != rests[a].end(); };
    bool cut = false;
    std::vector<std::pair<std::string, std::string>> locked;
    for (const std::size_t a : plan.assembly.stuck)
      for (const std::size_t b : plan.assembly.stuck) {
        if (a >= b || !on(a, b) || !on(b, a)) continue;
        const auto fa = footprints(plan.pieces[a]), fb = footprints(plan.pieces[b]);
        std::optional<std::size_t> at = cut_apart(plan.pieces[a], fa, fb);
        std::size_t s = solid_of[a];
        if (!at) at = cut_apart(plan.pieces[b], fb, fa), s = solid_of[b];
        if (!at) {
          locked.emplace_back(plan.pieces[a].name, plan.pieces[b].name);
          continue;
        }
        if (std::find(cuts[s].begin(), cuts[s].end(), *at) == cuts[s].end()) {
          cuts[s].push_back(*at);
          stale[s] = true;
          cut = true;
        }
      }
    if (cut) continue;
    std::vector<std::string> stuck;
    for (const std::size_t i : plan.assembly.stuck) stuck.push_back(plan.pieces[i].name);
    for (const auto& [a, b] : locked)
      plan.problems.push_back(fmt::format("{} and {} interlock: each has material below the other's, and no cut "
                                          "between their levels parts them, so neither can be put in place first",
                                          a, b));
    plan.problems.push_back(fmt::format("the kit cannot be put together by lowering each piece into place: {} {} "
                                        "on each other in a ring",
                                        fmt::join(stuck, ", "), stuck.size() == 1 ? "rests" : "rest"));
    return plan;
  }
}

}  // namespace mechfab
