// Part solids (paper §5): each part is a stack of z-ranges, each with a 2D region in the
// part's frame (millimetres):
//   - the part's outline, grown by a bulge around each of its hinges where it is narrow;
//   - minus the time sweeps of the parts it includes that overlap it and of the parts it
//     touches, each dilated by the clearance in the plane (half of it between parts in
//     contact, which carve each other; plus the sampling bounds, so the sampled sweep
//     covers the continuous motion) and by the spacing in depth, over the depth range of
//     that part;
//   - with axles: a hinge between an including part and an included one gets an axle of
//     the includer through a clearance hole of the included part; a hinge between
//     adjacent (layered) parts gets an axle of the upper part down through the lower one,
//     ending in a 45° conical head in a matching conical hole (it locks both ways along z
//     and prints without support), or of the lower part up through the upper one when the
//     lower part has no room for the cone;
//   - rigidly joined parts (one Algodoo body) are fused: the includer is cut by the exact
//     outline of the included part (faces touch), layered ones are bridged across the gap.
// Levels: level k spans z in [(t+s)k, (t+s)k + t]; a part on [l, h] spans
// [(t+s)l, (t+s)(h+1) - s], the gaps between its own levels included.
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <iterator>
#include <map>
#include <numeric>
#include <numbers>
#include <optional>
#include <set>
#include <string_view>
#include <tuple>

#include <fmt/format.h>

#include "mechfab/geometry.hpp"
#include "mechfab/parallel.hpp"

namespace mechfab {

double level_bottom_mm(int level, const GeometryOptions& o) { return (o.thickness_mm + o.spacing_mm) * level; }
double level_top_mm(int level, const GeometryOptions& o) { return level_bottom_mm(level, o) + o.thickness_mm; }

namespace {

constexpr double kArcTol = 0.01;  // mm: round offsets within 10 µm of true arcs

Region scaled(const std::vector<Loop>& loops, double k) {
  Region out;
  for (const Loop& l : loops) {
    Loop s;
    s.reserve(l.size());
    for (const Vec2& p : l) s.push_back({p.x * k, p.y * k});
    out.push_back(std::move(s));
  }
  return out;
}

int outer_count(const Region& r) {
  int n = 0;
  for (const Loop& l : r)
    if (region_area({l}) > 0.0) ++n;
  return n;
}

// The wall check's test: how many pieces appear or vanish when the region is eroded by
// half of `width` (0: no wall or neck thinner than it).
int erosion_splits(const Region& r, double width) {
  return std::abs(outer_count(offset(r, -0.5 * width + 1e-3, kArcTol)) - outer_count(r));
}

struct Part {
  NodeId node = 0;
  std::size_t geom = 0;  // index in scene.geoms
  std::size_t traj = 0;  // index in trajectory.geoms
  std::int64_t body = 0;
  Region outline;        // part frame, mm (bulges included)
  Interval iv;
};

struct Hole {  // a round hole through a z-range; tapered when r0 != r1
  Vec2 c;
  double z0 = 0.0, z1 = 0.0;
  double r0 = 0.0, r1 = 0.0;  // radius at z0 and z1
};

struct Disc {  // a round solid (an axle) over a z-range; tapered when r0 != r1
  Vec2 c;
  double z0 = 0.0, z1 = 0.0;
  double r0 = 0.0, r1 = 0.0;
};

struct Fuse {  // extra material joining a rigid partner
  double z0 = 0.0, z1 = 0.0;
  Region region;
};

struct Pocket {  // a cavity of any shape over a z-range (a drive's D-socket)
  double z0 = 0.0, z1 = 0.0;
  Region region;
};

struct Cut {  // a carving over a z-range
  NodeId by = 0;
  double z0 = 0.0, z1 = 0.0;
};

// The sweeps of one build: (host, mover) -> the mover's path in the host's frame, dilated
// (sweep() below). Filled by the plan's fins and by the solids' carving, shared by both.
using SweepCache = std::map<std::pair<NodeId, NodeId>, Region>;

// What both phases read and share: the parts, the motion, the plan as maps by part, and the
// sweeps.
class Context {
 public:
  Context(const Scene& scene, const Trajectory& traj, const GeometryOptions& opt, SweepCache& sweeps)
      : scene_(scene), traj_(traj), o_(opt), sweeps_(sweeps) {}

 protected:
  static std::pair<NodeId, NodeId> key(NodeId a, NodeId b) { return {std::min(a, b), std::max(a, b)}; }

  // --time-limit-s, checked before each sweep, each part's solid and each mesh: one of
  // those is short next to the stage, so the stage ends soon after the deadline.
  // It also moves the progress on: sweeps, solids and meshes take about 60, 30 and 10 % of
  // the stage.
  Result<void> in_time(std::string_view work, std::size_t part) const {
    const double done = static_cast<double>(part) / static_cast<double>(std::max<std::size_t>(1, parts_.size()));
    o_.progress.set(work == "sweeps" ? 0.6 * done : work == "solid" ? 0.6 + 0.3 * done : 0.9 + 0.1 * done);
    if (!o_.deadline.expired()) return {};
    return make_error(ErrorCode::TimeLimit, fmt::format("stopped at the {} of {} (part {} of {})", work,
                                                        node_name(parts_[part].node), part + 1, parts_.size()));
  }

  bool includes(NodeId a, NodeId b) const {
    auto it = desc_.find(a);
    return it != desc_.end() && it->second.count(b) > 0;
  }
  bool rigid(const Part& a, const Part& b) const { return a.body != 0 && a.body == b.body; }
  // Included by a rigid partner: cut by its outline, so each piece left touches it (a piece
  // of B \ A for connected B borders A) and is held by it.
  bool fused_inside(const Part& p) const {
    return std::any_of(parts_.begin(), parts_.end(), [&](const Part& q) { return rigid(q, p) && includes(q.node, p.node); }) ||
           gives_way_.contains(p.node);
  }
  // Of rigid partners on common levels, neither nesting the other (RuleKind::Fuse): the one
  // that gives way there, cut by the other's outline so that the two touch face to face.
  // The part on fewer levels, the higher id on as many.
  bool gives_way(const Part& p, const Part& q) const {
    const int wp = p.iv.h - p.iv.l, wq = q.iv.h - q.iv.l;
    return wp != wq ? wp < wq : p.node > q.node;
  }
  const Part* part(NodeId n) const {
    auto it = index_.find(n);
    return it == index_.end() ? nullptr : &parts_[it->second];
  }
  double z_lo(const Part& p) const { return level_bottom_mm(p.iv.l, o_); }
  double z_hi(const Part& p) const { return level_top_mm(p.iv.h, o_); }

  // Pose of a part at a frame, translation in mm.
  Pose2 pose_mm(std::size_t frame, const Part& p) const {
    Pose2 q = traj_.frames[frame].poses[p.traj];
    q.x_m *= o_.scale_mm_per_m;
    q.y_m *= o_.scale_mm_per_m;
    return q;
  }

  // Where a scene anchor (in a geom's local frame, metres) lies in that part's frame, mm.
  Vec2 local_mm(Vec2 anchor_m) const { return {anchor_m.x * o_.scale_mm_per_m, anchor_m.y * o_.scale_mm_per_m}; }

  Vec2 world_rest(const Part& p, Vec2 local) const { return apply(pose_mm(0, p), local); }

  // The mover's outline where it sits at rest, in the host's frame (rigid partners).
  Region relative_outline(const Part& host, const Part& mover) const {
    return transformed(mover.outline, compose(inverse(pose_mm(0, host)), pose_mm(0, mover)));
  }

  // The sweep of `mover` in `host`'s frame, dilated: cached per ordered pair.
  // Relative poses are taken when the mover has moved `step` since the last placement kept
  // (largest point motion), so every recorded frame is within `step` of a kept placement; a
  // pose within step/2 of one already kept is skipped (periods of many turns repeat
  // themselves) and the frames after it are measured from that kept one. The union is
  // dilated by the clearance plus sweep_allowance_mm (the step, half the frame spacing, the
  // rounding), so the clearance holds against the continuous motion. Placements are cut to a box around
  // the host first: only what comes near it matters.
  const Region& sweep(const Part& host, const Part& mover) {
    const auto k = std::pair{host.node, mover.node};
    if (auto it = sweeps_.find(k); it != sweeps_.end()) return it->second;
    return sweeps_[k] = sweep_uncached(host, mover);
  }
  // Parts in contact (meshing gears, a cam and its follower) are both carved, each by the
  // other's sweep: each keeps half the clearance, so together they keep it once, not twice
  // (a gear pair would otherwise get 2 x (clearance + step) of backlash). Reads only what
  // the plan has settled (safe to run for several pairs at once).
  Region sweep_uncached(const Part& host, const Part& mover) const {
    const double share = contacts_.count(key(host.node, mover.node)) ? 0.5 : 1.0;
    return sweep_of(host, mover, mover.outline, share * o_.clearance_mm);
  }

  // The sweep of `shape` (in `mover`'s frame: its outline or material beyond it) in `host`'s
  // frame, dilated by `clearance_mm` plus sweep_allowance_mm. Not cached.
  Region sweep_of(const Part& host, const Part& mover, const Region& shape, double clearance_mm) const {
    const auto k = std::pair{host.node, mover.node};
    const double step = o_.sweep_step_mm, near = 0.5 * step;
    const double grow = clearance_mm + sweep_allowance_mm(o_);
    const double rm = std::max({1.0, radius_of(mover.outline), radius_of(shape)});
    const double rh = radius_of(host.outline);
    const Box2 hb = bounds(host.outline);
    const double margin = grow + 1.0;
    const Box2 window{{hb.min.x - margin, hb.min.y - margin}, {hb.max.x + margin, hb.max.y + margin}};
    auto metric = [&](const Pose2& u, const Pose2& v) {
      return std::hypot(u.x_m - v.x_m, u.y_m - v.y_m) +
             std::fabs(wrapped_angle_rad(u.angle_rad - v.angle_rad)) * rm;
    };
    const auto pin = pins_.find(k);
    std::vector<Region> placed;
    std::map<std::array<std::int64_t, 3>, std::vector<Pose2>> kept;  // by cell of size `near`
    Pose2 last;
    bool have_last = false;
    for (std::size_t f = 0; f < traj_.frames.size(); ++f) {
      const Pose2 a = pose_mm(f, host), b = pose_mm(f, mover);
      if (std::hypot(a.x_m - b.x_m, a.y_m - b.y_m) > rh + rm + margin) {
        have_last = false;
        continue;
      }
      Pose2 rel = compose(inverse(a), b);
      if (pin != pins_.end()) {  // turning about their pin, as the verification replays them
        const Vec2 q = apply(rel, pin->second.second);
        rel.x_m += pin->second.first.x - q.x;
        rel.y_m += pin->second.first.y - q.y;
      }
      if (have_last && f + 1 < traj_.frames.size() && metric(rel, last) < step) continue;
      last = rel;
      have_last = true;
      const double turn = wrapped_angle_rad(rel.angle_rad) * rm;
      const std::array<std::int64_t, 3> c{static_cast<std::int64_t>(std::floor(rel.x_m / near)),
                                          static_cast<std::int64_t>(std::floor(rel.y_m / near)),
                                          static_cast<std::int64_t>(std::floor(turn / near))};
      bool repeat = false;
      for (std::int64_t dx = -1; dx <= 1 && !repeat; ++dx)
        for (std::int64_t dy = -1; dy <= 1 && !repeat; ++dy)
          for (std::int64_t dt = -1; dt <= 1 && !repeat; ++dt) {
            auto it = kept.find({c[0] + dx, c[1] + dy, c[2] + dt});
            if (it == kept.end()) continue;
            for (const Pose2& q : it->second)
              if (metric(q, rel) < near) {
                repeat = true;
                last = q;  // the frames that follow are measured from a placement that is kept
                break;
              }
          }
      if (repeat) continue;
      kept[c].push_back(rel);
      Region r = transformed(shape, rel);
      const Box2 rb = bounds(r);
      if (rb.max.x < window.min.x || rb.min.x > window.max.x || rb.max.y < window.min.y || rb.min.y > window.max.y)
        continue;
      const bool inside = rb.min.x >= window.min.x && rb.max.x <= window.max.x && rb.min.y >= window.min.y &&
                          rb.max.y <= window.max.y;
      if (!inside) r = clipped_to_box(r, window);
      if (!r.empty()) placed.push_back(std::move(r));
    }
    Region u = union_of(placed);
    // Cleaning (vertices closer than 1 µm merged) may move the boundary in by that much.
    return cleaned(offset(cleaned(u, 1e-3), grow, kArcTol), 1e-3);
  }

  const Scene& scene_;
  const Trajectory& traj_;
  const GeometryOptions& o_;
  SweepCache& sweeps_;
  std::vector<Part> parts_;
  std::map<NodeId, std::size_t> index_;
  std::map<NodeId, std::set<NodeId>> desc_;  // part -> the parts it includes, directly or not
  std::set<std::pair<NodeId, NodeId>> contacts_;
  std::multimap<NodeId, NodeId> gives_way_;  // rigid partner -> the partners it gives way to on common levels (gives_way())
  std::map<std::pair<NodeId, NodeId>, std::pair<Vec2, Vec2>> pins_;  // (host, mover) -> the pin in each frame
  // The plan by part (GeometryPlan is it as a value: see Planner::plan, SolidBuilder::unpack).
  std::map<NodeId, std::vector<Hole>> holes_;
  std::map<NodeId, std::vector<Disc>> discs_;
  std::map<NodeId, std::vector<Fuse>> fuses_;
  std::map<NodeId, std::vector<Pocket>> pockets_;
  std::map<NodeId, Fuse> fins_;
  std::map<NodeId, std::vector<Cut>> cuts_, exact_cuts_;
  std::map<NodeId, std::vector<PlannedBulge>> bulges_;
  std::map<NodeId, std::vector<std::string>> problems_;
  std::vector<Vec2> layered_pins_;
  Geometry geo_;  // the joints, drives and warnings; the solids' parts
};

// The plan (plan_parts): the parts and their hinges, axles, bulges, fins, drives and cuts.
class Planner : Context {
 public:
  Planner(const Scene& scene, const Trajectory& traj, const Observations& obs, const Orientation& orientation,
          const Layout& layout, const GeometryOptions& opt, SweepCache& sweeps, std::vector<Vec2> upward_pins)
      : Context(scene, traj, opt, sweeps), obs_(obs), layout_(layout), upward_pins_(std::move(upward_pins)) {
    for (const Rule& r : orientation.rules) {
      if (r.kind == RuleKind::Include) kids_[r.a].insert(r.b);
      if (r.kind == RuleKind::LayerHinge) layered_hinge_.insert(key(r.a, r.b));
      if (r.kind == RuleKind::Fuse) fused_.insert(key(r.a, r.b));
    }
    for (const NodePair& p : obs.overlaps) overlaps_.insert(key(p.a, p.b));
    for (const NodePair& p : obs.contacts) contacts_.insert(key(p.a, p.b));
  }

  Result<GeometryPlan> run() {
    if (layout_.status == LayoutStatus::Infeasible)
      return make_error(ErrorCode::NotFabricable, "there is no layout to build the parts from");
    if (traj_.frames.empty()) return make_error(ErrorCode::Internal, "the trajectory has no frame");
    if (auto r = collect_parts(); !r) return std::unexpected(r.error());
    joints();
    pin_pairs();  // before any sweep (fins and drives take some)
    fins();
    drives();
    if (auto r = plan_cuts(); !r) return std::unexpected(r.error());
    crossed_pins();
    return plan();
  }

 private:
  Result<void> collect_parts() {
    std::map<GeomId, std::size_t> traj_index;
    for (std::size_t k = 0; k < traj_.geoms.size(); ++k) traj_index[traj_.geoms[k]] = k;
    for (const NodeId n : obs_.parts) {
      Part p;
      p.node = n;
      auto g = std::find_if(scene_.geoms.begin(), scene_.geoms.end(), [&](const Geom& x) { return x.id == n; });
      auto t = traj_index.find(n);
      auto iv = layout_.intervals.find(n);
      if (g == scene_.geoms.end() || t == traj_index.end() || iv == layout_.intervals.end())
        return make_error(ErrorCode::Internal, fmt::format("part {} is missing from the scene, trajectory or layout",
                                                           node_name(n)));
      p.geom = static_cast<std::size_t>(g - scene_.geoms.begin());
      p.traj = t->second;
      p.body = g->body;
      p.outline = cleaned(union_of({scaled(local_outline(*g, 96), o_.scale_mm_per_m)}), 1e-4);
      p.iv = iv->second;
      index_[n] = parts_.size();
      parts_.push_back(std::move(p));
    }
    for (auto& [n, kids] : kids_) {  // transitive closure (the graph is acyclic)
      std::vector<NodeId> stack(kids.begin(), kids.end());
      while (!stack.empty()) {
        const NodeId c = stack.back();
        stack.pop_back();
        if (auto it = kids_.find(c); it != kids_.end())
          for (const NodeId g : it->second)
            if (desc_[n].insert(g).second) stack.push_back(g);
      }
      for (const NodeId k : kids) desc_[n].insert(k);
    }
    return {};
  }

  void add_bulge(Part& p, Vec2 c, double r, NodeId partner) {
    const Region disc{circle(c, r)};
    Region added = difference(disc, p.outline);
    if (region_area(added) <= 1e-6) return;
    p.outline = union_of({p.outline, disc});
    bulges_[p.node].push_back({partner, c, r, std::move(added)});
  }

  // Hinges: ownership, holes, axles and bulges.
  void joints() {
    const double r = o_.axle_mm / 2.0, c = o_.clearance_mm, w = o_.min_wall_mm;
    head_ = std::min(1.0, 0.5 * o_.thickness_mm);        // 45° head: as high as it is wide
    std::vector<LayeredHinge> layered;
    std::vector<IncludedHinge> included;
    std::vector<std::pair<Part*, Vec2>> pivots;  // background hinges: the part and the point (world, rest)
    auto on_pivot = [&](const Part* q, Vec2 at) {
      return std::any_of(pivots.begin(), pivots.end(), [&](const auto& pv) {
        return pv.first == q && std::hypot(pv.second.x - at.x, pv.second.y - at.y) <= 0.5 * o_.axle_mm;
      });
    };
    // The chassis owns the axle at `world`; q turns on it through a clearance hole (at `at`,
    // in q's frame).
    auto onto_axle = [&](Part& q, Vec2 at, Vec2 world) {
      add_bulge(q, at, r + c + w, kChassisNode);
      holes_[q.node].push_back({at, z_lo(q) - 1.0, z_hi(q) + 1.0, r + c, r + c});
      geo_.joints.push_back({JointKind::Background, kChassisNode, q.node, world, z_lo(q), z_hi(q), false});
    };
    for (const Hinge& h : scene_.hinges) {
      const bool bg0 = is_background(scene_, h.geom0), bg1 = is_background(scene_, h.geom1);
      if (bg0 && bg1) continue;
      const GeomId g0 = bg0 ? h.geom1 : h.geom0;
      const Vec2 a0 = local_mm(bg0 ? h.anchor1_m : h.anchor0_m);
      Part* p0 = const_cast<Part*>(part(g0));
      if (!p0) {  // excluded
        if (h.motor && o_.drive != DriveKind::None)
          unbuilt_drives_.push_back(unbuilt(g0, world_rest_geom(g0, a0),
                                     fmt::format("the motor turns {}, which is not printed (excluded): the mechanism "
                                                 "is turned by hand at any part",
                                                 node_name(g0))));
        continue;
      }
      if (h.motor && !bg0 && !bg1 && o_.drive != DriveKind::None)
        unbuilt_drives_.push_back(unbuilt(g0, world_rest(*p0, a0),
                                   fmt::format("the motor is between {} and {}, which both move: a handle on it would "
                                               "ride along with them",
                                               node_name(h.geom0), node_name(h.geom1))));
      if (bg0 || bg1) {
        const Vec2 world = world_rest(*p0, a0);
        onto_axle(*p0, a0, world);
        pivots.push_back({p0, world});
        if (h.motor) motors_.push_back({p0, a0, world});
        // Its rigid partners that reach the pivot (a cam glued onto a gear, in one Algodoo
        // body) turn with it about that point: the chassis' axle passes through them too,
        // through a hole each, and holds them as it holds the part.
        for (Part& q : parts_) {
          if (&q == p0 || !rigid(q, *p0) || on_pivot(&q, world)) continue;
          const Vec2 at = apply(inverse(pose_mm(0, q)), world);
          if (distance_to_region(at, q.outline) > r + c + sweep_allowance_mm(o_)) continue;
          onto_axle(q, at, world);
          pivots.push_back({&q, world});
        }
        continue;
      }
      Part* p1 = const_cast<Part*>(part(h.geom1));
      if (!p1) continue;
      const Vec2 a1 = local_mm(h.anchor1_m);
      Part* owner = nullptr;
      Part* other = nullptr;
      Vec2 ao, at;
      if (includes(p0->node, p1->node)) {
        owner = p0, other = p1, ao = a0, at = a1;
      } else if (includes(p1->node, p0->node)) {
        owner = p1, other = p0, ao = a1, at = a0;
      }
      if (owner) {
        included.push_back({owner, other, ao, at, world_rest(*owner, ao)});
        continue;
      }
      if (layered_hinge_.count(key(p0->node, p1->node)) && (p0->iv.l == p1->iv.h + 1 || p1->iv.l == p0->iv.h + 1)) {
        const bool upper0 = p0->iv.l == p1->iv.h + 1;
        layered.push_back({upper0 ? p0 : p1, upper0 ? p1 : p0, world_rest(*p0, a0)});
        continue;
      }
      problems_[p0->node].push_back(fmt::format("its hinge with {} has no axle: the two are neither nested nor on "
                                                "adjacent levels",
                                                node_name(p1->node)));
    }
    one_pin_per_point(included);
    // A hinge at the point where one of its parts turns on the background (a second arm on
    // the first arm's pivot): both turn about that point relative to the chassis, so both
    // turn on the chassis' axle there, through a hole each; a pin of one of them would sit
    // where the axle is.
    std::set<std::pair<NodeId, std::pair<double, double>>> turned;  // parts already put on a pivot's axle
    auto onto_pivot = [&](Part* a, Part* b, Vec2 world) {
      if (!on_pivot(a, world) && !on_pivot(b, world)) return false;
      for (Part* q : {a, b}) {
        if (on_pivot(q, world) || !turned.insert({q->node, {world.x, world.y}}).second) continue;
        onto_axle(*q, apply(inverse(pose_mm(0, *q)), world), world);
      }
      return true;
    };
    std::erase_if(included, [&](const IncludedHinge& h) { return onto_pivot(h.owner, h.other, h.world); });
    // The same for two parts on adjacent levels (a ratchet wheel and its lever on one
    // background axle): a pin of the upper one would stand where the chassis' axle is.
    std::erase_if(layered, [&](const LayeredHinge& h) { return onto_pivot(h.upper, h.lower, h.world); });
    for (const IncludedHinge& h : included) {
      Part& owner = *h.owner;
      Part& other = *h.other;
      add_bulge(owner, h.at_owner, r + w, other.node);
      discs_[owner.node].push_back({h.at_owner, z_lo(other) - o_.spacing_mm, z_hi(other) + o_.spacing_mm, r, r});
      add_bulge(other, h.at_other, r + c + w, owner.node);
      holes_[other.node].push_back({h.at_other, z_lo(other) - 1.0, z_hi(other) + 1.0, r + c, r + c});
      geo_.joints.push_back({JointKind::IncludedHinge, owner.node, other.node, h.world, z_lo(other) - o_.spacing_mm,
                             z_hi(other) + o_.spacing_mm, false});
    }
    layered_pins(layered);
    for (auto& j : geo_.joints) j.bulged = bulges_.contains(j.other) || bulges_.contains(j.owner);
    crowded_joints();
  }

  // Two joints of one part so close that the hole of one cuts the other's hole or axle (or
  // leaves less than a wall between them): the axle would be cut, or the part would turn on
  // neither pin (Two_Scissor_Mechanisms_...phz: hinges 1.7 and 2.0 mm apart at print, with
  // 5 mm axles). Refused with the fix: move them apart, or a thinner axle where one fits.
  void crowded_joints() {
    const double r = o_.axle_mm / 2.0, w = o_.min_wall_mm;
    for (const Part& p : parts_) {
      struct Round {
        Vec2 c, world;
        double z0, z1, radius;
        bool hole;
      };
      std::vector<Round> rounds;
      const double lo = z_lo(p), hi = z_hi(p);
      for (const Hole& h : holes_[p.node])
        rounds.push_back({h.c, world_rest(p, h.c), std::max(h.z0, lo), std::min(h.z1, hi), std::max(h.r0, h.r1), true});
      for (const Disc& d : discs_[p.node])
        rounds.push_back({d.c, world_rest(p, d.c), std::max(d.z0, lo), std::min(d.z1, hi), std::max(d.r0, d.r1), false});
      auto partner = [&](Vec2 world) {  // of the part's joint there (the nearest)
        const BuiltJoint* best = nullptr;
        double best_d = 0.0;
        for (const BuiltJoint& j : geo_.joints) {
          const double d = std::hypot(j.world_mm.x - world.x, j.world_mm.y - world.y);
          if ((j.owner == p.node || j.other == p.node) && (!best || d < best_d)) best = &j, best_d = d;
        }
        return best ? node_name(best->owner == p.node ? best->other : best->owner) : std::string("another part");
      };
      std::set<std::pair<std::string, std::string>> said;
      for (std::size_t i = 0; i < rounds.size(); ++i)
        for (std::size_t k = i + 1; k < rounds.size(); ++k) {
          const Round &a = rounds[i], &b = rounds[k];
          const double d = std::hypot(a.c.x - b.c.x, a.c.y - b.c.y);
          if (d < 0.05 || (!a.hole && !b.hole) || std::min(a.z1, b.z1) - std::max(a.z0, b.z0) <= 1e-6) continue;
          if (d >= a.radius + b.radius + w) continue;
          std::string x = partner(a.world), y = partner(b.world);
          if (x > y) std::swap(x, y);
          if (!said.insert({x, y}).second) continue;
          // The thickest axle for which these two fit: each round is the axle's radius plus
          // what its kind adds (a hole's clearance, a cone's head).
          const double fits = std::floor((d - w - (a.radius - r) - (b.radius - r)) * 10.0) / 10.0;
          problems_[p.node].push_back(fmt::format(
              "its {} are {:.1f} mm apart, too close for {:.1f} mm axles: their holes and a {:.1f} mm "
              "wall between need {:.1f} mm; move them apart in Algodoo{}",
              x == y ? fmt::format("two joints with {}", x) : fmt::format("joints with {} and {}", x, y), d, o_.axle_mm, w,
              a.radius + b.radius + w,
              fits >= 1.5 ? fmt::format(", or build with --axle-mm {:.1f}", fits) : std::string()));
        }
    }
  }

  // A part's pin reaches a spacing beyond the levels of the part it holds, into the
  // includer's walls above and below; two pins of one part close together can then stand in
  // each other's part: the pin for C through B's material beside B's hole, where nothing
  // carves B for it (Two_Scissor_...: P255's pins for P263 and P330, 1.7 mm apart, P330's
  // reaching P263 between P263's levels). Refused as joints too close, with their fix.
  void crossed_pins() {
    const double r = o_.axle_mm / 2.0, c = o_.clearance_mm, w = o_.min_wall_mm;
    std::set<std::tuple<NodeId, NodeId, NodeId>> said;  // owner, the two parts it holds
    for (const BuiltJoint& held : geo_.joints) {
      if (held.kind != JointKind::IncludedHinge) continue;
      for (const BuiltJoint& pin : geo_.joints) {
        if (&pin == &held || pin.kind != JointKind::IncludedHinge || pin.owner != held.owner || pin.other == held.other)
          continue;
        const double d = std::hypot(pin.world_mm.x - held.world_mm.x, pin.world_mm.y - held.world_mm.y);
        if (d < 0.05 || d >= r + c + w + r) continue;
        const Part* through = part(held.other);  // the part `pin` may pass through
        if (!through) continue;
        const Part& b = *through;
        const double z0 = std::max(pin.z0_mm, z_lo(b)), z1 = std::min(pin.z1_mm, z_hi(b));
        if (z1 - z0 <= 1e-6) continue;
        const bool carved = std::any_of(cuts_[b.node].begin(), cuts_[b.node].end(), [&](const Cut& k) {
          return k.by == pin.other && k.z0 <= z0 + 1e-6 && k.z1 >= z1 - 1e-6;
        });
        if (carved) continue;
        const Vec2 at = apply(inverse(pose_mm(0, b)), pin.world_mm), hole = apply(inverse(pose_mm(0, b)), held.world_mm);
        const Region material = difference(b.outline, {circle(hole, r + c)});
        if (region_area(intersection({circle(at, r)}, material)) <= 1e-6) continue;
        std::string x = node_name(held.other), y = node_name(pin.other);
        if (x > y) std::swap(x, y);
        if (!said.insert({held.owner, std::min(held.other, pin.other), std::max(held.other, pin.other)}).second) continue;
        const double fits = std::floor((d - w - c) * 10.0) / 10.0;
        problems_[held.owner].push_back(fmt::format(
            "its joints with {} and {} are {:.1f} mm apart, too close for {:.1f} mm axles: the pin for {} passes "
            "through {} at z = {:.2f}–{:.2f} mm, beside {}'s own hole, and a hole, a pin and a {:.1f} mm wall between "
            "need {:.1f} mm; move them apart in Algodoo{}",
            x, y, d, o_.axle_mm, node_name(pin.other), node_name(b.node), z0, z1, node_name(b.node), w, r + c + w + r,
            fits >= 1.5 ? fmt::format(", or build with --axle-mm {:.1f}", fits) : std::string()));
      }
    }
  }

  struct IncludedHinge {
    Part* owner = nullptr;  // the including part: its pin goes through `other`
    Part* other = nullptr;
    Vec2 at_owner, at_other;  // the anchor in each part's frame, mm
    Vec2 world;               // at rest, mm
  };

  // Three or more parts turning about one point are drawn in Algodoo as two or more hinges on
  // one spot (a hinge joins two geoms). Built one by one, a part in the middle would get a
  // pin of its own for one hinge and the hole of another part's pin for the other, which
  // cuts its pin away. When one of the parts includes all the others, its pin is the axle of
  // them all: it passes through a hole in each (its depth range spans theirs).
  // "One spot" is within the clearance: the one pin moves a hinge by at most that much,
  // which the carving's clearance absorbs. Hinges further apart are distinct pins (a car's
  // two wheels on a body drawn 2 mm long at print were made one pin, and the wheels lost
  // each other); where their holes meet, crowded_joints refuses them with the fix.
  void one_pin_per_point(std::vector<IncludedHinge>& hinges) const {
    const double near = o_.clearance_mm;
    std::vector<std::size_t> group(hinges.size());
    std::iota(group.begin(), group.end(), 0);
    auto find = [&](std::size_t x) {
      while (group[x] != x) x = group[x] = group[group[x]];
      return x;
    };
    for (std::size_t i = 0; i < hinges.size(); ++i)
      for (std::size_t j = i + 1; j < hinges.size(); ++j) {
        const IncludedHinge &a = hinges[i], &b = hinges[j];
        const bool share = a.owner == b.owner || a.owner == b.other || a.other == b.owner || a.other == b.other;
        if (share && std::hypot(a.world.x - b.world.x, a.world.y - b.world.y) <= near) group[find(i)] = find(j);
      }
    std::map<std::size_t, std::vector<std::size_t>> groups;
    for (std::size_t i = 0; i < hinges.size(); ++i) groups[find(i)].push_back(i);
    std::vector<IncludedHinge> added;
    std::set<std::size_t> duplicate;  // a second hinge of the same two parts on the one pin
    for (const auto& [root, members] : groups) {
      if (members.size() < 2) continue;
      std::set<Part*> parts;
      for (const std::size_t i : members) parts.insert({hinges[i].owner, hinges[i].other});
      Part* axle = nullptr;
      for (Part* y : parts)
        if (std::all_of(parts.begin(), parts.end(), [&](Part* x) { return x == y || includes(y->node, x->node); }))
          axle = y;
      if (!axle) continue;
      // The pin stands where the axle part's own hinge puts it (Algodoo's hinges on one spot
      // are a fraction of a millimetre apart): one pin, one point, for every member.
      const auto own = std::find_if(members.begin(), members.end(), [&](std::size_t i) { return hinges[i].owner == axle; });
      const Vec2 world = hinges[own != members.end() ? *own : members.front()].world;
      const Vec2 at_axle = apply(inverse(pose_mm(0, *axle)), world);
      std::set<Part*> on_axle;  // parts the axle's pin already goes through
      for (const std::size_t i : members) {
        IncludedHinge& h = hinges[i];
        if (h.owner != axle) continue;
        h.world = world;
        h.at_owner = at_axle;
        if (!on_axle.insert(h.other).second) duplicate.insert(i);
      }
      for (const std::size_t i : members) {
        IncludedHinge& h = hinges[i];
        if (h.owner == axle) continue;
        // Re-owned: the part that owned it turns about the same point on the axle too, so
        // the axle's pin goes through it as well (one more disc of the pin, over its
        // levels, in a hole of its own). Scissor_Mechanism.phz's slider carried such a
        // pin over its middle bar's level only, an island in the sweep of the bar between.
        Part* former = h.owner;
        const Vec2 at_former = apply(inverse(pose_mm(0, *former)), world);  // its hole: round the pin at rest
        h.owner = axle;
        h.at_owner = at_axle;
        h.world = world;
        if (!on_axle.insert(h.other).second) duplicate.insert(i);
        if (on_axle.insert(former).second) added.push_back({axle, former, at_axle, at_former, world});
      }
    }
    std::vector<IncludedHinge> kept;
    for (std::size_t i = 0; i < hinges.size(); ++i)
      if (!duplicate.contains(i)) kept.push_back(hinges[i]);
    kept.insert(kept.end(), added.begin(), added.end());
    hinges = std::move(kept);
  }

  struct LayeredHinge {
    Part* upper = nullptr;
    Part* lower = nullptr;
    Vec2 world;  // at rest, mm
  };

  // Hinges between adjacent levels, grouped by pin: hinges at one place that share a part
  // (a pin carrying three or more parts on consecutive levels) get one axle. The highest
  // part owns it; it goes down through every other part of the pin and ends in a 45° cone
  // (as high as it is wide) in a matching conical hole at the bottom of the lowest one, so
  // the stack locks along z and prints without support; the others turn on it through holes.
  // A pin in `upward_pins_` (its cone found no room in the lowest part: see build_geometry)
  // is the other way up: the lowest part owns it, and its cone widens upward into a conical
  // hole at the top of the highest one (a 45° overhang, which prints as well).
  void layered_pins(const std::vector<LayeredHinge>& hinges) {
    const double r = o_.axle_mm / 2.0, cl = o_.clearance_mm * std::numbers::sqrt2, w = o_.min_wall_mm;
    std::vector<int> group(hinges.size());
    for (std::size_t i = 0; i < hinges.size(); ++i) group[i] = static_cast<int>(i);
    auto find = [&](int x) {
      while (group[static_cast<std::size_t>(x)] != x) x = group[static_cast<std::size_t>(x)];
      return x;
    };
    for (std::size_t i = 0; i < hinges.size(); ++i)
      for (std::size_t j = i + 1; j < hinges.size(); ++j) {
        const auto &a = hinges[i], &b = hinges[j];
        const bool share = a.upper == b.upper || a.upper == b.lower || a.lower == b.upper || a.lower == b.lower;
        if (share && std::hypot(a.world.x - b.world.x, a.world.y - b.world.y) < 0.05)
          group[static_cast<std::size_t>(find(static_cast<int>(j)))] = find(static_cast<int>(i));
      }
    std::map<int, std::vector<const LayeredHinge*>> pins;
    for (std::size_t i = 0; i < hinges.size(); ++i) pins[find(static_cast<int>(i))].push_back(&hinges[i]);
    for (const auto& [root, pin] : pins) {
      std::vector<Part*> parts;
      for (const LayeredHinge* h : pin)
        for (Part* p : {h->upper, h->lower})
          if (std::find(parts.begin(), parts.end(), p) == parts.end()) parts.push_back(p);
      std::sort(parts.begin(), parts.end(), [](const Part* a, const Part* b) { return a->iv.l < b->iv.l; });
      if (parts.size() < 2) continue;  // (a hinge has two parts)
      Part* top = parts.back();
      Part* bottom = parts.front();
      const Vec2 world = pin.front()->world;
      layered_pins_.push_back(world);
      const bool upward = std::any_of(upward_pins_.begin(), upward_pins_.end(), [&](Vec2 u) {
        return std::hypot(u.x - world.x, u.y - world.y) < 0.05;
      });
      Part* owner = upward ? bottom : top;  // the pin's owner; `cone` takes its head
      Part* cone = upward ? top : bottom;
      const Vec2 at_owner = apply(inverse(pose_mm(0, *owner)), world);
      // The pin spans [z0, z1]: from the cone's end of the stack to the owner's own material.
      const double z0 = upward ? z_hi(*bottom) : z_lo(*bottom), z1 = upward ? z_hi(*top) : z_lo(*top);
      add_bulge(*owner, at_owner, r + w, parts[upward ? 1 : parts.size() - 2]->node);
      if (upward) {
        discs_[owner->node].push_back({at_owner, z0, z1 - head_, r, r});
        discs_[owner->node].push_back({at_owner, z1 - head_, z1, r, r + head_});
      } else {
        discs_[owner->node].push_back({at_owner, z0, z0 + head_, r + head_, r});
        discs_[owner->node].push_back({at_owner, z0 + head_, z1, r, r});
      }
      for (Part* p : parts) {
        if (p == owner) continue;
        const Vec2 at = apply(inverse(pose_mm(0, *p)), world);
        if (p == cone) {
          add_bulge(*p, at, r + head_ + cl + w, owner->node);
          if (upward) {
            holes_[p->node].push_back({at, z_lo(*p) - 1.0, z1 - head_, r + cl, r + cl});
            holes_[p->node].push_back({at, z1 - head_, z1, r + cl, r + head_ + cl});
          } else {
            holes_[p->node].push_back({at, z0, z0 + head_, r + head_ + cl, r + cl});
            holes_[p->node].push_back({at, z0 + head_, z_hi(*p) + 1.0, r + cl, r + cl});
          }
        } else {
          add_bulge(*p, at, r + cl + w, owner->node);
          holes_[p->node].push_back({at, z_lo(*p) - 1.0, z_hi(*p) + 1.0, r + cl, r + cl});
        }
      }
      for (const LayeredHinge* h : pin)
        geo_.joints.push_back({JointKind::LayeredHinge, owner->node, h->lower == owner ? h->upper->node : h->lower->node,
                               world, z0, z1, false});
    }
  }

  Drive unbuilt(NodeId part, Vec2 world, std::string why) const {
    Drive d;
    d.part = part;
    d.kind = o_.drive;
    d.world_mm = world;
    d.reason = std::move(why);
    return d;
  }
  // The same for any geom of the trajectory (an excluded one too).
  Vec2 world_rest_geom(GeomId g, Vec2 local) const {
    for (std::size_t k = 0; k < traj_.geoms.size(); ++k)
      if (traj_.geoms[k] == g) {
        Pose2 q = traj_.frames[0].poses[k];
        q.x_m *= o_.scale_mm_per_m;
        q.y_m *= o_.scale_mm_per_m;
        return apply(q, local);
      }
    return local;
  }

  // The drive (`--drive`, see `Drive` in geometry.hpp). Sizes in mm at print.
  static constexpr double kBearingSleeve = 4.0;  // the chassis' sleeve round the shaft, on its top wall
  static constexpr double kKnobRadius = 8.0;   // a 16 mm knob: turned between two fingers
  static constexpr double kKnobDisc = 2.5;     // its rim, above the 45° cone
  static constexpr double kPinRadius = 2.0;    // the crank pin standing on the knob's rim
  static constexpr double kPinHeight = 7.0;
  // Socket: the output shaft of an N20 gear motor (Ø3 mm with a flat at 2.5 mm, 10 mm long),
  // into a D-hole with a slip fit, in a hub of Ø8 mm.
  static constexpr double kShaftDiameter = 3.0, kShaftFlat = 2.5, kSocketFit = 0.1, kSocketDepth = 8.0;
  static constexpr double kHubRadius = 4.0, kHubFloor = 1.5;

  struct Crossing {
    double z0 = 0.0, z1 = 0.0;
    NodeId by = 0;
  };
  // The z-ranges over which another part's solid (its outline and fin over its levels, its
  // axles over theirs, each with the spacing) comes within `reach` of the world point `w` in
  // some recorded frame: a shaft standing there would be cut.
  std::vector<Crossing> crossings(const Part& p, Vec2 w, double reach) const {
    const double s = o_.spacing_mm;
    std::vector<Crossing> out;
    for (const Part& q : parts_) {
      if (&q == &p) continue;
      std::vector<std::pair<Region, std::pair<double, double>>> shapes;
      Region own = q.outline;
      if (auto f = fins_.find(q.node); f != fins_.end()) own = union_of({own, f->second.region});
      shapes.push_back({own, {z_lo(q) - s, z_hi(q) + s}});
      if (auto it = discs_.find(q.node); it != discs_.end())
        for (const Disc& d : it->second) shapes.push_back({{circle(d.c, std::max(d.r0, d.r1))}, {d.z0 - s, d.z1 + s}});
      for (const auto& [shape, z] : shapes) {
        const Box2 b = bounds(shape);
        for (std::size_t f = 0; f < traj_.frames.size(); ++f) {
          const Vec2 l = apply(inverse(pose_mm(f, q)), w);
          if (l.x < b.min.x - reach || l.x > b.max.x + reach || l.y < b.min.y - reach || l.y > b.max.y + reach) continue;
          if (distance_to_region(l, shape) < reach) {
            out.push_back({z.first, z.second, q.node});
            break;
          }
        }
      }
    }
    return out;
  }

  struct Motor {
    Part* part = nullptr;
    Vec2 at;     // the pivot in the part's frame, mm
    Vec2 world;  // at rest, mm
  };

  // Each motor between a part and the background becomes a drive: the part's own shaft
  // from the bed up through the chassis' top wall (instead of the chassis' axle through a
  // hole in it), ending in a knob with a crank pin or in a socket hub. Refused (the part then
  // turns on the chassis' axle as before, and the reason is said) where another part turns
  // on the same axle, where another part's path crosses the shaft's line, or where two
  // handles would not clear each other.
  void drives() {
    if (o_.drive == DriveKind::None) return;
    const auto civ = layout_.intervals.find(kChassisNode);
    const double r = o_.axle_mm / 2.0, c = o_.clearance_mm, s = o_.spacing_mm, w = o_.min_wall_mm;
    const double reach = r + c + sweep_allowance_mm(o_);
    // The bearing hole the chassis cuts round the shaft (its disc with the clearance), and the
    // smallest knob rim that still covers it.
    const double hole = r + c, rim = hole + w + 0.5;
    std::vector<std::pair<Drive, const Motor*>> planned;
    for (const Motor& m : motors_) {
      Part& p = *m.part;
      Drive d;
      d.part = p.node;
      d.kind = o_.drive;
      d.world_mm = m.world;
      if (std::any_of(planned.begin(), planned.end(), [&](const auto& x) { return x.first.part == p.node; }))
        continue;  // two motors on one part: one drive
      auto refuse = [&](std::string why) {
        d.reason = std::move(why);
        planned.push_back({d, &m});
      };
      if (civ == layout_.intervals.end()) {
        refuse("there is no chassis for its shaft to come out of");
        continue;
      }
      if (auto it = o_.refused_drives.find(p.node); it != o_.refused_drives.end()) {
        refuse(it->second);
        continue;
      }
      // Parts turning on the same axle (a planetary carrier on the sun's) ride on the shaft:
      // their paths go round it.
      std::set<NodeId> riders;
      for (const BuiltJoint& j : geo_.joints)
        if (j.kind == JointKind::Background && j.other != p.node &&
            std::hypot(j.world_mm.x - m.world.x, j.world_mm.y - m.world.y) <= 0.5 * o_.axle_mm)
          riders.insert(j.other);
      const double bed = level_bottom_mm(civ->second.l, o_), wall_top = level_top_mm(civ->second.h, o_);
      const double sleeve = std::max(wall_top + kBearingSleeve, z_hi(p));
      const double head = sleeve + s;
      std::string above, below;  // the parts whose paths cross the shaft's line there
      for (const Crossing& x : crossings(p, m.world, reach)) {
        if (riders.count(x.by)) continue;
        const std::string q = node_name(x.by);
        if (x.z0 < head - 1e-9 && x.z1 > z_hi(p) + 1e-9 && above.find(q) == std::string::npos)
          above += (above.empty() ? "" : ", ") + q;
        if (x.z0 < z_lo(p) - 1e-9 && x.z1 > bed + 1e-9 && below.find(q) == std::string::npos)
          below += (below.empty() ? "" : ", ") + q;
      }
      if (!above.empty()) {
        refuse(fmt::format("the path of {} crosses its axle between it and the top wall, where the shaft would come "
                           "out (put {} on levels below {}, or move the pivot out of that path)",
                           above, above, node_name(p.node)));
        continue;
      }
      // Where another part's path crosses below it, the shaft starts at the part: the top
      // wall and the sleeve on it are its bearing.
      d.built = true;
      d.shaft_z0_mm = below.empty() ? bed : z_lo(p);
      d.top_wall_z1_mm = wall_top;
      d.bearing_z1_mm = sleeve;
      d.head_z0_mm = head;
      d.head_radius_mm = o_.drive == DriveKind::Socket ? kHubRadius : kKnobRadius;
      planned.push_back({d, &m});
    }
    // Two heads turning side by side must keep the clearance: knobs shrink to half the
    // distance, down to the rim that still covers the bearing hole; a socket's mount is as
    // wide as the motor, so two sockets must be a motor's width apart.
    for (std::size_t i = 0; i < planned.size(); ++i) {
      Drive& a = planned[i].first;
      if (!a.built) continue;
      for (std::size_t j = 0; j < i; ++j) {
        const Drive& b = planned[j].first;
        if (!b.built) continue;
        const double dist = std::hypot(a.world_mm.x - b.world_mm.x, a.world_mm.y - b.world_mm.y);
        const double need = o_.drive == DriveKind::Socket ? 2.0 * MotorMountSize::half_x_mm + c : 2.0 * rim + c + 0.1;
        if (dist < need) {
          a.built = false;
          a.reason = fmt::format("its {} would not clear that of {} ({:.1f} mm apart on the axes; {:.1f} mm are needed)",
                                 o_.drive == DriveKind::Socket ? "motor mount" : "knob", node_name(b.part), dist, need);
          break;
        }
        if (o_.drive == DriveKind::Handle) {
          const double half = 0.5 * (dist - c - 0.1);
          a.head_radius_mm = std::min(a.head_radius_mm, half);
          planned[j].first.head_radius_mm = std::min(planned[j].first.head_radius_mm, half);
        }
      }
    }
    for (auto& [d, m] : planned) {
      if (d.built) build_drive(d, *m, r);
      geo_.drives.push_back(d);
    }
    geo_.drives.insert(geo_.drives.end(), unbuilt_drives_.begin(), unbuilt_drives_.end());
    for (const Drive& d : geo_.drives)
      if (!d.built)
        geo_.warnings.push_back(fmt::format("no {} for the motor of {}: {}",
                                            o_.drive == DriveKind::Socket ? "motor socket" : "handle", node_name(d.part),
                                            d.reason));
  }

  void build_drive(Drive& d, const Motor& m, double r) {
    Part& p = *m.part;
    const Vec2 at = m.at;
    // The part's own shaft replaces its hole on the chassis' axle; its rigid partners that
    // joints() put on this axle are fused to the shaft instead. Their holes and joints here go.
    for (const Part& q : parts_) {
      if (&q != &p && !rigid(q, p)) continue;
      const Vec2 atq = &q == &p ? at : apply(inverse(pose_mm(0, q)), m.world);
      std::erase_if(holes_[q.node], [&](const Hole& h) {
        return std::hypot(h.c.x - atq.x, h.c.y - atq.y) < 1e-6 && h.r0 == h.r1 && h.z0 < z_lo(q) && h.z1 > z_hi(q);
      });
      std::erase_if(geo_.joints, [&](const BuiltJoint& j) {
        return j.kind == JointKind::Background && j.other == q.node &&
               std::hypot(j.world_mm.x - m.world.x, j.world_mm.y - m.world.y) < 1e-6;
      });
    }
    // The parts that turned on the chassis' axle here turn on the shaft (through their holes):
    // the shaft is their pin, as an including part's pin is.
    for (BuiltJoint& j : geo_.joints)
      if (j.kind == JointKind::Background && j.other != p.node &&
          std::hypot(j.world_mm.x - m.world.x, j.world_mm.y - m.world.y) <= 0.5 * o_.axle_mm) {
        const Part& q = parts_[index_.at(j.other)];
        j = {JointKind::IncludedHinge, p.node, q.node, j.world_mm, z_lo(q) - o_.spacing_mm, z_hi(q) + o_.spacing_mm, j.bulged};
      }
    const double R = d.head_radius_mm, cone_top = d.head_z0_mm + (R - r);
    // Through its own levels the part's material is the shaft (its hole is gone): carved
    // like the rest of it where another part's path crosses the pivot at those levels.
    if (d.shaft_z0_mm < z_lo(p)) discs_[p.node].push_back({at, d.shaft_z0_mm, z_lo(p), r, r});
    discs_[p.node].push_back({at, z_hi(p), d.head_z0_mm, r, r});
    discs_[p.node].push_back({at, d.head_z0_mm, cone_top, r, R});  // 45°: prints without support
    if (d.kind == DriveKind::Handle) {
      const double rim_top = cone_top + kKnobDisc;
      discs_[p.node].push_back({at, cone_top, rim_top, R, R});
      d.pin_radius_mm = std::min(kPinRadius, 0.25 * R);
      d.pin_mm = {at.x + R - d.pin_radius_mm - 0.5, at.y};
      discs_[p.node].push_back({d.pin_mm, rim_top, rim_top + kPinHeight, d.pin_radius_mm, d.pin_radius_mm});
      d.head_z1_mm = rim_top + kPinHeight;
    } else {
      const double hub_top = cone_top + kHubFloor + kSocketDepth;
      discs_[p.node].push_back({at, cone_top, hub_top, R, R});
      // The D-hole: a circle of the shaft's diameter with the flat's segment left in, plus
      // the fit all round; open at the top, so it prints without support.
      const double rr = 0.5 * kShaftDiameter + kSocketFit;
      const double flat = kShaftFlat - 0.5 * kShaftDiameter + kSocketFit;  // from the axis to the flat
      Region dhole = intersection({circle(at, rr)}, {Loop{{at.x - rr - 1, at.y - rr - 1}, {at.x + flat, at.y - rr - 1},
                                                          {at.x + flat, at.y + rr + 1}, {at.x - rr - 1, at.y + rr + 1}}});
      pockets_[p.node].push_back({hub_top - kSocketDepth, hub_top + 1.0, std::move(dhole)});
      d.socket_depth_mm = kSocketDepth;
      d.head_z1_mm = hub_top;
    }
    geo_.joints.push_back({JointKind::Drive, p.node, kChassisNode, m.world, d.shaft_z0_mm, d.head_z1_mm, false});
  }

  // Free assemblies (parts held by no joint, that only slide): a fin along the sliding part
  // where it bears on the background, at mid-depth of the part, so that the grooves cut
  // for it in what it slides in keep it at its depth (paper Fig. 7). The fin is the band
  // of width kFin outside the part that stays inside the background's material in every
  // frame; the chassis cuts the groove (see `PartSolid::fin`).
  void fins() {
    constexpr double kFin = 1.0;  // mm the fin stands out of the part
    Region background;
    for (const Geom& g : scene_.geoms)
      if (g.body == 0) {
        Region r = scaled(local_outline(g, 96), o_.scale_mm_per_m);
        background = union_of({background, transformed(r, Pose2{g.pos_m.x * o_.scale_mm_per_m,
                                                                 g.pos_m.y * o_.scale_mm_per_m, g.angle_rad})});
      }
    if (background.empty()) return;
    for (const auto& members : obs_.free_assemblies)
      for (const NodeId n : members) {
        Part* p = const_cast<Part*>(part(n));
        if (!p || !contacts_.count(key(kChassisNode, n))) continue;
        // Where the background ever lies under the band around the part (in the part's
        // frame, subsampled like a sweep): the fin rides in the groove cut there, and stays
        // clear of everything else the part meets (its other contacts' sweeps).
        std::vector<Region> under;
        Pose2 last;
        bool have = false;
        const double rp = std::max(1.0, radius_of(p->outline));
        for (std::size_t f = 0; f < traj_.frames.size(); ++f) {
          const Pose2 pose = pose_mm(f, *p);
          if (have && f + 1 < traj_.frames.size() &&
              std::hypot(pose.x_m - last.x_m, pose.y_m - last.y_m) + std::fabs(pose.angle_rad - last.angle_rad) * rp <
                  o_.sweep_step_mm)
            continue;
          under.push_back(transformed(background, inverse(pose)));
          last = pose;
          have = true;
        }
        const Region band = difference(offset(p->outline, kFin, kArcTol), p->outline);
        // The whole band wherever the background comes within the fin's reach of it: a
        // guide need not touch the part (the simulation keeps a gap, designs leave play).
        Region fin = intersection(band, offset(union_of(under), kFin, kArcTol));
        for (const Part& q : parts_) {
          if (q.node == n || !(contacts_.count(key(q.node, n)) || overlaps_.count(key(q.node, n)))) continue;
          fin = difference(fin, offset(sweep(*p, q), o_.clearance_mm, kArcTol));
        }
        // Pieces too small to print are left out, and so are pieces that do not touch the part:
        // a piece of the band that the paths cut off from it would print loose (rack-pinion at
        // --size-mm 130 --axle-mm 4: 1.5 mm² beyond a contact's path, "carving splits it").
        fin = intersection(fin, offset(offset(fin, -0.25, kArcTol), 0.25, kArcTol));
        std::vector<Region> held;
        for (Region& piece : region_pieces(fin))
          if (region_area(intersection(offset(piece, 1e-3, kArcTol), p->outline)) > 1e-9) held.push_back(std::move(piece));
        fin = union_of(held);
        if (region_area(fin) < 1.0) continue;
        // Reach 0.5 mm into the part too: fin and part then overlap and make one solid.
        fin = union_of({fin, intersection(offset(fin, 0.5, kArcTol), p->outline)});
        const double zc = 0.5 * (z_lo(*p) + z_hi(*p));
        const double half = 0.5 * std::max(o_.min_wall_mm, (z_hi(*p) - z_lo(*p)) / 3.0);
        fins_[n] = {zc - half, zc + half, fin};
      }
  }

  // Two parts on one pin (exactly one hinge between them, Algodoo's or the one pin of three
  // parts on a spot) turn about that pin in print. The simulation lets the two anchors drift
  // apart under load (a joint stretched 1.5 mm in Scissor_Mechanism.phz): the relative
  // sweeps take that drift out, pinning the mover at its anchor on the host's, as the
  // verification replays the pair (verify.cpp, relative_at).
  void pin_pairs() {
    std::map<std::pair<NodeId, NodeId>, int> count;
    for (const BuiltJoint& j : geo_.joints)
      if (j.kind == JointKind::IncludedHinge || j.kind == JointKind::LayeredHinge) ++count[key(j.owner, j.other)];
    for (const BuiltJoint& j : geo_.joints) {
      if ((j.kind != JointKind::IncludedHinge && j.kind != JointKind::LayeredHinge) || count[key(j.owner, j.other)] != 1)
        continue;
      const Part *a = part(j.owner), *b = part(j.other);
      if (!a || !b) continue;
      const Vec2 at_a = apply(inverse(pose_mm(0, *a)), j.world_mm), at_b = apply(inverse(pose_mm(0, *b)), j.world_mm);
      pins_[{a->node, b->node}] = {at_a, at_b};
      pins_[{b->node, a->node}] = {at_b, at_a};
    }
  }

  // Which parts cut which, over which z-range (the sweeps are the solids' to make).
  Result<void> plan_cuts() {
    const double s = o_.spacing_mm;
    for (const Part& host : parts_) {
      for (const Part& mover : parts_) {
        if (&host == &mover) continue;
        const auto k = key(host.node, mover.node);
        if (rigid(host, mover)) {
          if (includes(host.node, mover.node)) {
            // The included part gives way: the includer stays whole through it, and the two
          // touch face to face (fused).
          exact_cuts_[mover.node].push_back({host.node, z_lo(mover), z_hi(mover)});
          } else if ((layered_hinge_.count(k) || fused_.count(k)) && host.iv.l == mover.iv.h + 1) {
            // Host just above its rigid partner: bridge the gap over their common area.
            fuses_[host.node].push_back({z_hi(mover), z_lo(host), intersection(host.outline, relative_outline(host, mover))});
          } else if (fused_.count(k) && !includes(mover.node, host.node) && host.iv.l <= mover.iv.h &&
                     mover.iv.l <= host.iv.h) {
            // On common levels: one gives way there, and the two touch face to face.
            if (gives_way(mover, host)) {
              exact_cuts_[mover.node].push_back({host.node, level_bottom_mm(std::max(host.iv.l, mover.iv.l), o_),
                                                 level_top_mm(std::min(host.iv.h, mover.iv.h), o_)});
              gives_way_.emplace(mover.node, host.node);
            }
          } else if (overlaps_.count(k) && !includes(mover.node, host.node) && !layered_hinge_.count(k) &&
                     !fused_.count(k)) {
            problems_[host.node].push_back(
                fmt::format("it is rigidly joined to {} but layered apart from it: nothing would hold them together",
                            node_name(mover.node)));
          }
          continue;
        }
        const bool carve = (includes(host.node, mover.node) && overlaps_.count(k)) || contacts_.count(k);
        if (!carve) continue;
        cuts_[host.node].push_back({mover.node, z_lo(mover) - s, z_hi(mover) + s});
        if (auto r = in_time("sweeps", index_.at(host.node)); !r) return r;
      }
    }
    return {};
  }

  // The maps as a value.
  GeometryPlan plan() {
    GeometryPlan out;
    for (const Part& p : parts_) {
      PartPlan pp;
      pp.node = p.node;
      pp.body = p.body;
      pp.levels = p.iv;
      pp.outline = p.outline;
      for (const Hole& h : holes_[p.node]) pp.holes.push_back({h.c, h.z0, h.z1, h.r0, h.r1});
      for (const Disc& d : discs_[p.node]) pp.discs.push_back({d.c, d.z0, d.z1, d.r0, d.r1});
      for (const Fuse& f : fuses_[p.node]) pp.fuses.push_back({f.z0, f.z1, f.region});
      for (const Pocket& f : pockets_[p.node]) pp.pockets.push_back({f.z0, f.z1, f.region});
      if (auto it = fins_.find(p.node); it != fins_.end()) pp.fin.push_back({it->second.z0, it->second.z1, it->second.region});
      for (const Cut& c : cuts_[p.node]) pp.cuts.push_back({c.by, c.z0, c.z1, false});
      for (const Cut& c : exact_cuts_[p.node]) pp.cuts.push_back({c.by, c.z0, c.z1, true});
      if (auto it = bulges_.find(p.node); it != bulges_.end()) pp.bulges = it->second;
      pp.problems = problems_[p.node];
      out.parts.push_back(std::move(pp));
    }
    out.joints = geo_.joints;
    out.drives = geo_.drives;
    out.warnings = geo_.warnings;
    for (const auto& [k, at] : pins_)
      if (k.first < k.second) out.pins.push_back({k.first, k.second, at.first, at.second});
    for (const auto& [a, all] : desc_)
      for (const NodeId b : all) out.includes.push_back({a, b});
    for (const auto& [a, b] : gives_way_) out.gives_way.push_back({a, b});
    out.contacts.assign(contacts_.begin(), contacts_.end());
    out.layered_pins_mm = layered_pins_;
    return out;
  }

  const Observations& obs_;
  const Layout& layout_;
  std::map<NodeId, std::set<NodeId>> kids_;
  std::set<std::pair<NodeId, NodeId>> layered_hinge_, overlaps_, fused_;
  std::vector<Motor> motors_;  // motors between a part and the background
  std::vector<Drive> unbuilt_drives_;  // motors on an excluded geom or between two moving parts
  double head_ = 1.0;
  std::vector<Vec2> upward_pins_;
};

// The solids from a plan (build_solids): the sweeps, the carving, the walls, the meshes.
class SolidBuilder : Context {
 public:
  SolidBuilder(const GeometryPlan& plan, const Scene& scene, const Trajectory& traj, const GeometryOptions& opt,
               SweepCache& sweeps)
      : Context(scene, traj, opt, sweeps), plan_(plan) {}

  // The layered pins (world, at rest) whose cone, or the hole for it, found no room in run().
  const std::vector<Vec2>& failed_pins() const { return failed_pins_; }

  Result<Geometry> run() {
    using Clock = std::chrono::steady_clock;
    if (traj_.frames.empty()) return make_error(ErrorCode::Internal, "the trajectory has no frame");
    if (auto r = unpack(); !r) return std::unexpected(r.error());
    auto t1 = Clock::now();
    if (auto r = sweep_all(); !r) return std::unexpected(r.error());
    check_bulges();
    auto t2 = Clock::now();
    geo_.sweeps_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
    for (std::size_t i = 0; i < parts_.size(); ++i) {
      if (auto r = in_time("solid", i); !r) return std::unexpected(r.error());
      geo_.parts.push_back(solid(i));
    }
    auto t3 = Clock::now();
    geo_.solids_ms = std::chrono::duration<double, std::milli>(t3 - t2).count();
    for (PartSolid& p : geo_.parts) {
      if (auto r = in_time("mesh", index_.at(p.node)); !r) return std::unexpected(r.error());
      auto m = mesh_and_measure(p.slabs);
      if (!m) return std::unexpected(m.error());
      p.mesh = std::move(m->mesh);
      p.volume_mm3 = m->volume_mm3;
      p.closed_manifold = m->closed_manifold;
      p.components = m->components;
      if (!p.closed_manifold && !p.mesh.triangles.empty()) p.problems.push_back("its mesh is not a closed 2-manifold");
      if (p.components > 1 && !fused_inside(parts_[index_.at(p.node)])) {
        p.split_by = split_causes(parts_[index_.at(p.node)]);
        std::string by;
        for (const SplitCause& c : p.split_by)
          by += fmt::format("{} the path of {} cuts it at z = {:.2f}–{:.2f} mm", by.empty() ? ":" : ";",
                            node_name(c.by), c.z0_mm, c.z1_mm) +
                (c.first_frame >= 0
                     ? fmt::format(", frames {}–{} (t = {:.2f}–{:.2f} s)", c.first_frame, c.last_frame,
                                   traj_.frames[static_cast<std::size_t>(c.first_frame)].time_s,
                                   traj_.frames[static_cast<std::size_t>(c.last_frame)].time_s)
                     : std::string());
        // No one path alone splits it (two cut it between them, or its levels' pieces do
        // not overlap): the paths that carve it, all of them.
        const std::vector<std::string> names = by.empty() ? cutter_names(p.node) : std::vector<std::string>{};
        if (!names.empty())
          by = fmt::format("; no one path alone does it, the path{} of {} carve{} it between them", names.size() == 1 ? "" : "s",
                           fmt::join(names, " and "), names.size() == 1 ? "s" : "");
        p.problems.push_back(fmt::format("carving splits it into {} pieces{}", p.components, by));
      }
      if (p.mesh.triangles.empty()) {
        // Inside a rigid partner at all its levels: included by it, or giving way to it on
        // their common levels (RuleKind::Fuse).
        const auto gave_way_to = [&](NodeId q) {
          const auto [from, to] = gives_way_.equal_range(p.node);
          return std::any_of(from, to, [&](const auto& e) { return e.second == q; });
        };
        const auto host = std::find_if(parts_.begin(), parts_.end(), [&](const Part& q) {
          return rigid(q, parts_[index_.at(p.node)]) && (includes(q.node, p.node) || gave_way_to(q.node));
        });
        if (host != parts_.end()) {
          p.absorbed_into = host->node;
          geo_.warnings.push_back(fmt::format("{} lies inside {}, rigidly joined to it, at all its levels: it is printed "
                                              "as part of {}",
                                              p.name, node_name(host->node), node_name(host->node)));
          p.closed_manifold = true;  // nothing to print
        } else {
          const std::vector<std::string> names = cutter_names(p.node);  // whose paths took it all
          p.problems.push_back(names.empty() ? std::string("nothing of it is left after carving")
                                             : fmt::format("nothing of it is left after carving: the path{} of {} sweep{} over all of it",
                                                           names.size() == 1 ? "" : "s", fmt::join(names, " and "),
                                                           names.size() == 1 ? "s" : ""));
        }
      }
    }
    bodies_whole();
    pins_held();
    geo_.meshes_ms = std::chrono::duration<double, std::milli>(Clock::now() - t3).count();
    return std::move(geo_);
  }

 private:
  // Every rigid body of several parts prints as one solid. A part inside a rigid partner is
  // cut by the partner's outline, so each of its pieces touches the partner, and it is not
  // checked on its own; but where a third part's path carves the partner beside such a piece,
  // the piece prints loose (jansen-leg at --axle-mm 3: a piece of P10 at z 16.8-18.8 mm). The
  // body's pieces are found as the verification finds them: the pieces of every slab of its
  // parts, placed as assembled, joined where one slab sits on the next with common area and
  // where two parts' pieces at a common height overlap or touch. Each piece apart from the
  // largest is a problem of its part, with the paths that border it there.
  void bodies_whole() {
    constexpr double kArea = kBodyJoinAreaMm2, kTouch = kBodyTouchMm;
    std::map<std::int64_t, std::vector<std::size_t>> bodies;  // the parts of each body, printed or not
    for (std::size_t i = 0; i < geo_.parts.size(); ++i)
      if (const Part& q = parts_[index_.at(geo_.parts[i].node)]; q.body > 0) bodies[q.body].push_back(i);
    for (const auto& [body, all] : bodies) {
      std::vector<std::size_t> members;  // those with a solid
      std::copy_if(all.begin(), all.end(), std::back_inserter(members), [&](std::size_t i) { return !geo_.parts[i].slabs.empty(); });
      if (members.size() < 2) continue;
      std::vector<const PartSolid*> solids;
      for (const std::size_t i : members) solids.push_back(&geo_.parts[i]);
      std::vector<BodyPiece> pieces = body_pieces(solids);
      for (BodyPiece& piece : pieces) piece.part = members[piece.part];  // index into geo_.parts
      std::map<std::size_t, double> volume;  // by component
      for (const BodyPiece& piece : pieces)
        volume[piece.component] += region_area(piece.bottom) * (piece.z1_mm - piece.z0_mm);
      if (volume.size() < 2) continue;
      const std::size_t main = std::max_element(volume.begin(), volume.end(), [](const auto& x, const auto& y) {
                                 return x.second < y.second;
                               })->first;
      std::string body_names;
      for (const std::size_t i : members) body_names += (body_names.empty() ? "" : ", ") + geo_.parts[i].name;
      // Per part, the z-range of its loose pieces and the paths that border them.
      struct Loose {
        double z0 = 1e300, z1 = -1e300;
        std::map<NodeId, SplitCause> by;
      };
      std::map<std::size_t, Loose> loose;
      struct Bridge {  // a part's strip, too thin to keep, that alone joined loose pieces to the rest
        double z0 = 1e300, z1 = -1e300, width_mm = 1e300;
        std::set<NodeId> joins;
      };
      std::map<std::size_t, Bridge> bridges;
      for (std::size_t k = 0; k < pieces.size(); ++k) {
        if (pieces[k].component == main) continue;
        const BodyPiece& piece = pieces[k];
        const Part& p = parts_[index_.at(geo_.parts[piece.part].node)];
        Loose& l = loose[piece.part];
        l.z0 = std::min(l.z0, piece.z0_mm), l.z1 = std::max(l.z1, piece.z1_mm);
        // The paths that carve the piece's part or a partner beside the piece: their sweeps
        // (in that part's frame, placed as assembled) reach the piece.
        const double zm = 0.5 * (piece.z0_mm + piece.z1_mm);
        const Region grown = offset(piece.bottom, kTouch + 0.05, 1e-3);
        for (const std::size_t m : members) {
          const Part& q = parts_[index_.at(geo_.parts[m].node)];
          for (const Cut& c : cuts_[q.node]) {
            if (zm <= c.z0 || zm >= c.z1) continue;
            auto sw = sweeps_.find({q.node, c.by});
            if (sw == sweeps_.end() ||
                region_area(intersection(grown, transformed(sw->second, geo_.parts[m].rest_mm))) <= kArea)
              continue;
            auto [it, fresh] = l.by.try_emplace(c.by, SplitCause{c.by, piece.z0_mm, piece.z1_mm});
            it->second.z0_mm = std::min(it->second.z0_mm, piece.z0_mm);
            it->second.z1_mm = std::max(it->second.z1_mm, piece.z1_mm);
            if (!fresh) continue;
            it->second.included = includes(q.node, c.by);
            if (&q != &p) it->second.carved = q.node;
            crossing_frames(q, *part(c.by), it->second);
          }
        }
      }
      // No path borders a loose piece where the only bridge to the rest was a partner's
      // strip thinner than a wall, which carved() leaves to the partner's wall (Sliding_Joint
      // at --size-mm 100: a 0.6 mm bar, P429, is all that joins two blocks). That strip is
      // the thin wall to refuse, with the size that makes it thick enough.
      for (std::size_t k = 0; k < pieces.size(); ++k) {
        if (pieces[k].component == main || !loose.at(pieces[k].part).by.empty()) continue;
        const BodyPiece& piece = pieces[k];
        const Region grown = offset(piece.bottom, kTouch + 0.05, 1e-3);
        for (const std::size_t m : all) {
          const Part& q = parts_[index_.at(geo_.parts[m].node)];
          for (int level = q.iv.l; level <= q.iv.h; ++level) {
            const double z0 = level_bottom_mm(level, o_), z1 = level_top_mm(level, o_), zm = 0.5 * (z0 + z1);
            if (z1 <= piece.z0_mm + 1e-6 || z0 >= piece.z1_mm - 1e-6) continue;
            for (const Region& strip : region_pieces(fused_slivers(q, zm))) {
              if (region_area(intersection(grown, transformed(strip, geo_.parts[m].rest_mm))) <= kArea) continue;
              Bridge& b = bridges[m];
              b.z0 = std::min(b.z0, z0), b.z1 = std::max(b.z1, z1);
              b.width_mm = std::min(b.width_mm, width_of(strip));
              b.joins.insert(geo_.parts[piece.part].node);
            }
          }
        }
      }
      for (auto& [i, l] : loose) {
        PartSolid& solid = geo_.parts[i];
        std::string by;
        for (auto& [n, c] : l.by) {
          by += fmt::format("{} the path of {} cuts it off at z = {:.2f}–{:.2f} mm", by.empty() ? ":" : ";", node_name(c.by),
                            c.z0_mm, c.z1_mm) +
                (c.first_frame >= 0
                     ? fmt::format(", frames {}–{} (t = {:.2f}–{:.2f} s)", c.first_frame, c.last_frame,
                                   traj_.frames[static_cast<std::size_t>(c.first_frame)].time_s,
                                   traj_.frames[static_cast<std::size_t>(c.last_frame)].time_s)
                     : std::string());
          solid.split_by.push_back(c);
        }
        std::vector<std::string> strips;
        for (const auto& [m, b] : bridges)
          if (b.joins.contains(solid.node)) strips.push_back(fmt::format("{} ({})", geo_.parts[m].name, width_words(b.width_mm)));
        const std::string thin =
            strips.empty() ? std::string()
                           : fmt::format(": the strips of {} that reach it are thinner than a wall", fmt::join(strips, " and "));
        // Neither a path nor a thin strip: the geoms of one Algodoo body may not touch at all
        // (glue.phz: three boxes of one body, a metre apart), which no print can hold together.
        std::string apart;
        if (by.empty() && thin.empty()) {
          const Part& p = parts_[index_.at(solid.node)];
          const Region at_rest = transformed(p.outline, pose_mm(0, p));
          const bool meets_one = std::any_of(all.begin(), all.end(), [&](std::size_t m) {
            const Part& q = parts_[index_.at(geo_.parts[m].node)];
            return &q != &p && regions_meet(at_rest, transformed(q.outline, pose_mm(0, q)), kTouch, kArea);
          });
          apart = meets_one ? std::string()
                            : ": in the scene it does not meet the other geoms of its body either; in Algodoo, make "
                              "them overlap where they are glued, or give them bodies of their own";
        }
        solid.problems.push_back(fmt::format(
            "a piece of it at z = {:.2f}–{:.2f} mm does not touch the rest of its rigid body ({}) and would print loose{}",
            l.z0, l.z1, body_names, !by.empty() ? by : !thin.empty() ? thin : apart));
      }
      for (const auto& [m, b] : bridges) {
        PartSolid& solid = geo_.parts[m];
        std::vector<std::string> joins;
        for (const NodeId n : b.joins)
          if (n != solid.node) joins.push_back(node_name(n));  // its own loose pieces are said below
        const std::string loose_parts = joins.empty() ? std::string("a piece of it")
                                                      : fmt::format("{}{}", fmt::join(joins, " and "),
                                                                    b.joins.contains(solid.node) ? " and a piece of it" : "");
        solid.problems.push_back(fmt::format(
            "a wall thinner than {:.1f} mm at z = {:.2f}..{:.2f} mm: its strip beside {} is {} wide and is left "
            "out, so {} would print loose",
            o_.min_wall_mm, b.z0, b.z1, joins.empty() ? std::string("its rigid partners") : fmt::format("{}", fmt::join(joins, " and ")),
            width_words(b.width_mm), loose_parts));
        solid.min_wall_mm = solid.min_wall_mm > 0.0 ? std::min(solid.min_wall_mm, b.width_mm) : b.width_mm;
        if (solid.absorbed_into != 0) {  // it is not inside its partner: its strip was left out as too thin
          const std::string said = fmt::format("{} lies inside {}", solid.name, node_name(solid.absorbed_into));
          std::erase_if(geo_.warnings, [&](const std::string& w) { return w.starts_with(said); });
          solid.absorbed_into = 0;
        }
      }
    }
  }

  // An included part turns on its includer's pin, which the includer's walls hold on the
  // levels just below and above it. A third part's path may carve those walls away round the
  // pin (the bulge warnings say where a path cuts a bulge back): the pin then stands loose
  // (springman at --axle-mm 3: P48's pin for P44, cut by the path of P45). Checked as the
  // verification checks it, with the paths whose sweeps reach the pin there; when the
  // includer includes such a path's part, that cause lets the layout be solved again.
  void pins_held() {
    const double r = o_.axle_mm / 2.0;
    std::set<std::pair<NodeId, NodeId>> said;
    for (const BuiltJoint& j : geo_.joints) {
      if (j.kind != JointKind::IncludedHinge) continue;
      const Part* owner = part(j.owner);
      const Part* other = part(j.other);
      if (!owner || !other || !said.insert({j.owner, j.other}).second) continue;
      PartSolid& solid = geo_.parts[index_.at(j.owner)];
      if (solid.slabs.empty()) continue;
      const Vec2 at = apply(inverse(pose_mm(0, *owner)), j.world_mm);
      const Region pin{circle(at, 0.95 * r, 32)};
      for (const bool below : {true, false}) {
        const double z = below ? z_lo(*other) - o_.spacing_mm - 1e-3 : z_hi(*other) + o_.spacing_mm + 1e-3;
        const Slab* s = slab_at(solid.slabs, z);
        if (s && region_area(difference(pin, slab_section(*s, z))) < 1e-6 * r * r) continue;
        std::vector<std::string> by;
        for (const Cut& c : cuts_[owner->node]) {
          if (z <= c.z0 || z >= c.z1 || c.by == other->node) continue;
          auto sw = sweeps_.find({owner->node, c.by});
          if (sw == sweeps_.end() || region_area(intersection(pin, sw->second)) <= 1e-6) continue;
          by.push_back(node_name(c.by));
          SplitCause cause{c.by, z, z};
          cause.included = includes(owner->node, c.by);
          crossing_frames(*owner, *part(c.by), cause);
          solid.split_by.push_back(cause);
        }
        solid.problems.push_back(fmt::format(
            "the pin that {} turns on is not held {} it (z = {:.2f} mm): {}; in Algodoo, keep the paths of other parts "
            "off that hinge, or move it",
            node_name(other->node), below ? "below" : "above", z,
            by.empty() ? fmt::format("{} has no material round it there", solid.name)
                       : fmt::format("the path{} of {} cut{} {} away round it there", by.size() == 1 ? "" : "s",
                                     fmt::join(by, " and "), by.size() == 1 ? "s" : "", solid.name)));
      }
    }
  }

  // A strip of a part left beside its rigid partners, thinner than a wall: what carved()
  // leaves to the partners' walls at height z (empty where no partner cuts the part).
  Region fused_slivers(const Part& p, double z) {
    const CuttersAt at = cutters_at(p, z);
    if (at.exact.empty() || o_.min_wall_mm <= 0.0) return {};
    return difference(cut_outline(p, at), carved(p, z));
  }

  // The parts whose paths (or outlines, for rigid partners) carve `node`, by name.
  std::vector<std::string> cutter_names(NodeId node) {
    std::set<NodeId> by;
    for (const Cut& c : cuts_[node]) by.insert(c.by);
    for (const Cut& c : exact_cuts_[node]) by.insert(c.by);
    std::vector<std::string> names;
    for (const NodeId n : by) names.push_back(node_name(n));
    return names;
  }

  // A width, said as not more than it is: "0.79 mm", or "under 0.01 mm" for a strip that
  // only touches (See-Saw_vs._Gears: P44's strips beside P52).
  static std::string width_words(double mm) {
    const double w = std::floor(mm * 100.0) / 100.0;
    return w < 0.01 ? std::string("under 0.01 mm") : fmt::format("{:.2f} mm", w);
  }

  // The width of a strip: twice the deepest erosion that leaves something of it (to 1 µm).
  static double width_of(const Region& strip) {
    double lo = 0.0, hi = 0.5 * std::max({bounds(strip).max.x - bounds(strip).min.x, bounds(strip).max.y - bounds(strip).min.y});
    while (hi - lo > 5e-4) {
      const double d = 0.5 * (lo + hi);
      (region_area(offset(strip, -d, kArcTol)) > 1e-9 ? lo : hi) = d;
    }
    return 2.0 * lo;
  }

  // The first and last frame where `mover`'s outline crosses `p`'s, into `cause`.
  void crossing_frames(const Part& p, const Part& mover, SplitCause& cause) const {
    const Box2 host = bounds(p.outline);
    for (std::size_t f = 0; f < traj_.frames.size(); ++f) {
      const Region at = transformed(mover.outline, compose(inverse(pose_mm(f, p)), pose_mm(f, mover)));
      const Box2 b = bounds(at);
      if (b.max.x < host.min.x || host.max.x < b.min.x || b.max.y < host.min.y || host.max.y < b.min.y) continue;
      if (region_area(intersection(at, p.outline)) <= 1e-6) continue;
      if (cause.first_frame < 0) cause.first_frame = static_cast<int>(f);
      cause.last_frame = static_cast<int>(f);
    }
  }

  // The plan back into the maps by part; each part found in the scene and the motion.
  Result<void> unpack() {
    std::map<GeomId, std::size_t> traj_index;
    for (std::size_t k = 0; k < traj_.geoms.size(); ++k) traj_index[traj_.geoms[k]] = k;
    for (const PartPlan& pp : plan_.parts) {
      auto g = std::find_if(scene_.geoms.begin(), scene_.geoms.end(), [&](const Geom& x) { return x.id == pp.node; });
      auto t = traj_index.find(pp.node);
      if (g == scene_.geoms.end() || t == traj_index.end() || index_.contains(pp.node))
        return make_error(ErrorCode::Internal, fmt::format("the plan's part {} is not one geom of the scene and its "
                                                           "trajectory",
                                                           node_name(pp.node)));
      Part p;
      p.node = pp.node;
      p.geom = static_cast<std::size_t>(g - scene_.geoms.begin());
      p.traj = t->second;
      p.body = pp.body;
      p.outline = pp.outline;
      p.iv = pp.levels;
      index_[p.node] = parts_.size();
      parts_.push_back(std::move(p));
      for (const PlannedRound& h : pp.holes) holes_[pp.node].push_back({h.centre_mm, h.z0_mm, h.z1_mm, h.r0_mm, h.r1_mm});
      for (const PlannedRound& d : pp.discs) discs_[pp.node].push_back({d.centre_mm, d.z0_mm, d.z1_mm, d.r0_mm, d.r1_mm});
      for (const PlannedRegion& f : pp.fuses) fuses_[pp.node].push_back({f.z0_mm, f.z1_mm, f.region});
      for (const PlannedRegion& f : pp.pockets) pockets_[pp.node].push_back({f.z0_mm, f.z1_mm, f.region});
      if (!pp.fin.empty()) fins_[pp.node] = {pp.fin.front().z0_mm, pp.fin.front().z1_mm, pp.fin.front().region};
      for (const PlannedCut& c : pp.cuts) (c.exact ? exact_cuts_ : cuts_)[pp.node].push_back({c.by, c.z0_mm, c.z1_mm});
      if (!pp.bulges.empty()) bulges_[pp.node] = pp.bulges;
      if (!pp.problems.empty()) problems_[pp.node] = pp.problems;
    }
    for (const PartPlan& pp : plan_.parts)
      for (const PlannedCut& c : pp.cuts)
        if (!index_.contains(c.by))
          return make_error(ErrorCode::Internal, fmt::format("{} is cut by {}, which the plan does not have",
                                                             node_name(pp.node), node_name(c.by)));
    for (const PlannedPin& pin : plan_.pins) {
      pins_[{pin.a, pin.b}] = {pin.at_a_mm, pin.at_b_mm};
      pins_[{pin.b, pin.a}] = {pin.at_b_mm, pin.at_a_mm};
    }
    for (const auto& [a, b] : plan_.includes) desc_[a].insert(b);
    for (const auto& [a, b] : plan_.gives_way) gives_way_.emplace(a, b);
    contacts_.insert(plan_.contacts.begin(), plan_.contacts.end());
    layered_pins_ = plan_.layered_pins_mm;
    geo_.joints = plan_.joints;
    geo_.drives = plan_.drives;
    geo_.warnings = plan_.warnings;
    return {};
  }

  // The sweeps the cuts carve with, each on its own (in parallel), then cached in the plan's
  // order; those the plan's fins took already are reused.
  Result<void> sweep_all() {
    std::vector<std::pair<const Part*, const Part*>> wanted;  // (host, mover) sweeps not cached yet
    for (const Part& host : parts_)
      for (const Cut& c : cuts_[host.node])
        if (!sweeps_.contains({host.node, c.by})) wanted.push_back({&host, &parts_[index_.at(c.by)]});
    std::vector<Region> swept(wanted.size());
    std::atomic<std::size_t> done{0};
    auto one = [&](std::size_t i) -> Result<void> {
      if (o_.deadline.expired())
        return make_error(ErrorCode::TimeLimit, fmt::format("stopped at the sweeps of {} ({} of {} sweeps done)",
                                                            node_name(wanted[i].first->node), done.load(), wanted.size()));
      swept[i] = sweep_uncached(*wanted[i].first, *wanted[i].second);
      o_.progress.raise(0.6 * static_cast<double>(++done) / static_cast<double>(wanted.size()));
      return {};
    };
    if (auto r = parallel_for(wanted.size(), o_.threads, one); !r) return r;
    for (std::size_t i = 0; i < wanted.size(); ++i)
      sweeps_[{wanted[i].first->node, wanted[i].second->node}] = std::move(swept[i]);
    return {};
  }

  // A bulge that another part's path crosses (not the part turning on that hinge, whose
  // sweep surrounds its own axle) is cut back by that part's sweep: say so.
  void check_bulges() {
    for (const auto& [n, bulges] : bulges_)
      for (const Cut& c : cuts_[n]) {
        const Region& sw = sweeps_.at({n, c.by});
        for (const PlannedBulge& b : bulges)
          if (b.partner != c.by && region_area(intersection(b.added, sw)) > 0.01) {
            geo_.warnings.push_back(fmt::format("the bulge added around a hinge of {} (it is narrower than the axle "
                                                "needs there) meets the path of {}, which cuts it back",
                                                node_name(n), node_name(c.by)));
            break;
          }
      }
  }

  // A layered pin's cone (or the hole for it) found no room: noted by the pin (see failed_pins).
  void cone_failed(const Part& p, Vec2 c) {
    const Vec2 w = world_rest(p, c);
    for (const Vec2 pin : layered_pins_)
      if (std::hypot(pin.x - w.x, pin.y - w.y) < 0.05 &&
          std::none_of(failed_pins_.begin(), failed_pins_.end(), [&](Vec2 f) { return f.x == pin.x && f.y == pin.y; }))
        failed_pins_.push_back(pin);
  }

  // What carving leaves of rigid partner q at height zm, where it sits at rest, in host's frame.
  Region partner_section(const Part& host, const Part& q, double zm) {
    return transformed(carved(q, zm), compose(inverse(pose_mm(0, host)), pose_mm(0, q)));
  }

  // The parts that cut p at height z (mid-slab): by their sweeps, and rigid partners by their
  // outlines as they sit (exact).
  struct CuttersAt {
    std::vector<NodeId> swept, exact;
  };
  CuttersAt cutters_at(const Part& p, double z) {
    CuttersAt at;
    for (const Cut& c : cuts_[p.node])
      if (z > c.z0 && z < c.z1) at.swept.push_back(c.by);
    for (const Cut& c : exact_cuts_[p.node])
      if (z > c.z0 && z < c.z1) at.exact.push_back(c.by);
    return at;
  }

  // p's outline less what those parts cut.
  Region cut_outline(const Part& p, const CuttersAt& at) {
    std::vector<Region> cutters;
    for (const NodeId n : at.swept) cutters.push_back(sweeps_.at({p.node, n}));
    for (const NodeId n : at.exact) cutters.push_back(relative_outline(p, *part(n)));
    return cutters.empty() ? p.outline : difference(p.outline, union_of(cutters));
  }

  // The carved region at height z (mid-slab), before axles and holes.
  const Region& carved(const Part& p, double z) {
    const CuttersAt at = cutters_at(p, z);
    std::vector<NodeId> cache_key = at.swept;
    cache_key.push_back(0);
    cache_key.insert(cache_key.end(), at.exact.begin(), at.exact.end());
    auto& cache = carved_[p.node];
    if (auto it = cache.find(cache_key); it != cache.end()) return it->second;
    Region r = cut_outline(p, at);
    if (!at.exact.empty() && o_.min_wall_mm > 0.0) {
      // What is left beside a rigid partner is fused to it along the cut; slivers thinner
      // than a wall would not print on their own: the partner's wall stands for them.
      const double h = 0.5 * o_.min_wall_mm;
      r = intersection(r, offset(offset(r, -h, kArcTol), h, kArcTol));
    }
    return cache[cache_key] = std::move(r);
  }

  // Whether what the carving leaves at height zm lies wholly on the part's material at one
  // of its other levels (a bar carved at its middle level by a part inside it, whole at the
  // levels above and below): then the pieces a cut leaves at zm stay one solid through that
  // level, and a thin neck between them may be cut off like any sliver.
  bool rests_on_a_level(const Part& p, double zm) {
    const Region here = carved(p, zm);
    for (int level = p.iv.l; level <= p.iv.h; ++level) {
      const double zl = 0.5 * (level_bottom_mm(level, o_) + level_top_mm(level, o_));
      if (std::fabs(zl - zm) < 1e-6) continue;
      if (region_area(difference(here, carved(p, zl))) < 1e-6) return true;
    }
    return false;
  }

  // Slivers that the carving and the holes leave, thinner than a wall (has_feature_thinner_than: a
  // piece of more than 3 (w/2)² that an opening by a disc of diameter w does not cover), would
  // not print: each is cut off, unless that splits the part (a thin neck, which the wall
  // check reports) and `may_split` is false (see rests_on_a_level). Cutting only widens the gaps the sweeps made.
  Region without_slivers(Region r, const Part& p, bool may_split) {
    const double w = o_.min_wall_mm - 0.02, h = 0.5 * w, min_area = 3.0 * 0.25 * o_.min_wall_mm * o_.min_wall_mm;
    auto thin_of = [&](const Region& x) { return difference(x, offset(offset(x, -h, 0.01 * h), h, 0.01 * h)); };
    const std::vector<Region> thin = region_pieces(thin_of(r));
    if (thin.empty()) return r;
    // What the maker drew thin stays (the checks refuse it and say the fix): only slivers
    // that are not thin in the part's own outline are the carving's and the holes' doing.
    auto drawn = drawn_thin_.find(p.node);
    if (drawn == drawn_thin_.end()) {
      DrawnThin d;
      for (Region& piece : region_pieces(thin_of(p.outline))) {
        d.boxes.push_back(bounds(piece));
        d.pieces.push_back(std::move(piece));
      }
      drawn = drawn_thin_.emplace(p.node, std::move(d)).first;
    }
    // The drawn thin pieces that can meet `t`: the pieces are disjoint, so intersecting with
    // these alone gives what intersecting with all of them gives.
    auto drawn_near = [&](const Box2& tb) {
      Region near;
      for (std::size_t i = 0; i < drawn->second.pieces.size(); ++i) {
        const Box2& b = drawn->second.boxes[i];
        if (b.max.x < tb.min.x || b.min.x > tb.max.x || b.max.y < tb.min.y || b.min.y > tb.max.y) continue;
        near.insert(near.end(), drawn->second.pieces[i].begin(), drawn->second.pieces[i].end());
      }
      return near;
    };
    // The pieces of `r` as they are cut: a cut changes only the pieces that can meet the
    // sliver, so each one is made on those alone (the pieces are disjoint).
    std::vector<Region> cur = region_pieces(r);
    std::vector<Box2> cur_boxes;
    for (const Region& piece : cur) cur_boxes.push_back(bounds(piece));
    const std::vector<Box2> piece_boxes = cur_boxes;  // before any cut
    auto meets = [](const Box2& a, const Box2& b) {
      return !(a.max.x < b.min.x || a.min.x > b.max.x || a.max.y < b.min.y || a.min.y > b.max.y);
    };
    auto pieces_near = [&](const Box2& box, std::vector<std::size_t>* which) {
      Region near;
      for (std::size_t i = 0; i < cur.size(); ++i) {
        if (!meets(cur_boxes[i], box)) continue;
        near.insert(near.end(), cur[i].begin(), cur[i].end());
        if (which) which->push_back(i);
      }
      return near;
    };
    auto box_within = [](const Box2& b, const Box2& tb) {
      return b.min.x >= tb.min.x - 1e-6 && b.min.y >= tb.min.y - 1e-6 && b.max.x <= tb.max.x + 1e-6 &&
             b.max.y <= tb.max.y + 1e-6;
    };
    std::vector<bool> small(thin.size()), alone(thin.size());
    std::vector<Box2> tbs(thin.size());
    for (std::size_t i = 0; i < thin.size(); ++i) {
      small[i] = region_area(thin[i]) <= min_area;
      tbs[i] = bounds(thin[i]);
      alone[i] = std::any_of(piece_boxes.begin(), piece_boxes.end(), [&](const Box2& b) { return box_within(b, tbs[i]); });
    }
    std::vector<std::optional<bool>> drawn_cache(thin.size());
    auto drawn_here = [&](std::size_t i) {
      if (!drawn_cache[i]) {
        const Region near = drawn_near(tbs[i]);
        drawn_cache[i] = !near.empty() && region_area(intersection(thin[i], near)) > 0.5 * region_area(thin[i]);
      }
      return *drawn_cache[i];
    };
    // Where a split is allowed, every small sliver that is neither alone nor drawn needs the
    // test below, and nearly all of them are corners. Cutting them all at once from the region
    // as it is and finding its pieces unchanged settles them all as corners: each one cut
    // alone leaves at least as many pieces as the region had (none is a piece of its own) and
    // at most as many as all of them cut together. Valid until a cut changes the region.
    int corners_only = -1;  // -1: not known for the region as it is
    auto all_corners = [&](std::size_t from) {
      std::vector<Region> knives;
      for (std::size_t j = from; j < thin.size(); ++j) {
        if (!small[j] || alone[j] || drawn_here(j)) continue;
        if (std::any_of(cur_boxes.begin(), cur_boxes.end(), [&](const Box2& b) { return box_within(b, tbs[j]); }))
          return false;  // it may be a piece of its own now
        knives.push_back(offset(thin[j], 1e-4, kArcTol));
      }
      Region now;
      for (const Region& piece : cur) now.insert(now.end(), piece.begin(), piece.end());
      return region_pieces(difference(now, union_of(knives))).size() == cur.size();
    };
    bool changed = false;
    for (std::size_t i = 0; i < thin.size(); ++i) {
      const Region& t = thin[i];
      // Small thin pieces are mostly the corners an opening rounds off: left alone, except a
      // sliver on its own (a piece of the region inside it: the maker drew no such thing,
      // whatever the outline is like there) and a short neck between two pieces where the
      // split is allowed (what the wall check would refuse).
      if (small[i] && !alone[i] && !may_split) continue;
      if (!alone[i] && drawn_here(i)) continue;
      // A piece on its own that is all as drawn (a part drawn as one thin bar: nothing near
      // it carved off) stays too: it is the maker's, not a sliver.
      if (alone[i] && drawn_here(i)) {
        const Region around = intersection(p.outline, offset(t, 0.1, kArcTol));
        if (region_area(difference(around, pieces_near(bounds(around), nullptr))) < 1e-6) continue;
      }
      if (small[i] && !alone[i]) {
        if (corners_only < 0) corners_only = all_corners(i) ? 1 : 0;
        if (corners_only == 1) continue;  // a corner the opening rounds off
      }
      const Region knife = offset(t, 1e-4, kArcTol);
      std::vector<std::size_t> hit;
      const Region local = pieces_near(bounds(knife), &hit);
      std::vector<Region> after = region_pieces(difference(local, knife));
      const std::size_t left = cur.size() - hit.size() + after.size();
      if (small[i] && left == cur.size()) continue;  // a corner the opening rounds off
      if (left > cur.size() && !may_split) continue;
      std::vector<Region> next;
      std::vector<Box2> next_boxes;
      for (std::size_t q = 0, k = 0; q < cur.size(); ++q) {
        if (k < hit.size() && hit[k] == q) {
          ++k;
          continue;
        }
        next.push_back(std::move(cur[q]));
        next_boxes.push_back(cur_boxes[q]);
      }
      for (Region& a : after) {
        next_boxes.push_back(bounds(a));
        next.push_back(std::move(a));
      }
      cur = std::move(next);
      cur_boxes = std::move(next_boxes);
      changed = true;
      corners_only = -1;
    }
    if (!changed) return r;
    Region out;
    for (const Region& piece : cur) out.insert(out.end(), piece.begin(), piece.end());
    return out;
  }

  // Which parts' paths split `p`: at each of its levels where what carving leaves is empty
  // or in pieces, the active cutters without which it would not be (not empty, fewer
  // pieces). With the frames where the cutter's outline crosses the part's.
  std::vector<SplitCause> split_causes(const Part& p) {
    std::map<NodeId, SplitCause> found;
    for (int level = p.iv.l; level <= p.iv.h; ++level) {
      const double z0 = level_bottom_mm(level, o_), z1 = level_top_mm(level, o_), zm = 0.5 * (z0 + z1);
      const std::size_t n = region_pieces(carved(p, zm)).size();
      if (n == 1) continue;
      std::vector<NodeId> active;
      for (const Cut& c : cuts_[p.node])
        if (zm > c.z0 && zm < c.z1) active.push_back(c.by);
      for (const NodeId by : active) {
        std::vector<Region> others;
        for (const NodeId o : active)
          if (o != by) others.push_back(sweeps_.at({p.node, o}));
        for (const Cut& c : exact_cuts_[p.node])
          if (zm > c.z0 && zm < c.z1) others.push_back(relative_outline(p, *part(c.by)));
        const std::size_t without = region_pieces(others.empty() ? p.outline : difference(p.outline, union_of(others))).size();
        if (!(n == 0 ? without > 0 : without < n)) continue;
        auto [it, fresh] = found.try_emplace(by, SplitCause{by, z0, z1});
        it->second.z0_mm = std::min(it->second.z0_mm, z0);
        it->second.z1_mm = std::max(it->second.z1_mm, z1);
        if (!fresh) continue;
        it->second.included = includes(p.node, by);
        crossing_frames(p, *part(by), it->second);
      }
    }
    std::vector<SplitCause> out;
    for (auto& [by, c] : found) out.push_back(c);
    return out;
  }

  // Crumbs: pieces smaller than a disc whose radius is the wall's width that carving leaves in
  // the slab z0..z1 apart from the rest (a bar's end between two sweeps), which nothing
  // holds: no other level of the part lies on them, no axle, fuse or fin of it reaching the
  // slab passes through them, and no rigid partner touches them at that height. They would
  // print as loose grains (jansen-leg's P10 kept two, of 0.5 and 0.8 mm², beside a pin);
  // each is cut off. A bigger piece on its own is a true split, which the checks refuse.
  Region without_crumbs(Region r, const Part& p, double z0, double z1) {
    std::vector<Region> pieces = region_pieces(r);
    if (pieces.size() < 2) return r;
    const double crumb = std::numbers::pi * o_.min_wall_mm * o_.min_wall_mm, zm = 0.5 * (z0 + z1);
    auto touches = [](const Region& a, const Region& b) {
      return region_area(intersection(offset(a, 1e-3, kArcTol), b)) > 1e-9;
    };
    auto reaches = [&](double lo, double hi) { return lo <= z1 + 1e-6 && hi >= z0 - 1e-6; };
    auto held = [&](const Region& piece) {
      for (int level = p.iv.l; level <= p.iv.h; ++level) {
        const double zl = 0.5 * (level_bottom_mm(level, o_) + level_top_mm(level, o_));
        if (std::fabs(zl - zm) > 1e-6 && touches(piece, carved(p, zl))) return true;
      }
      for (const Disc& d : discs_[p.node])
        if (reaches(d.z0, d.z1) && touches(piece, {circle(d.c, std::max(d.r0, d.r1))})) return true;
      for (const Fuse& f : fuses_[p.node])
        if (reaches(f.z0, f.z1) && touches(piece, f.region)) return true;
      if (auto it = fins_.find(p.node); it != fins_.end() && reaches(it->second.z0, it->second.z1) &&
                                        touches(piece, it->second.region))
        return true;
      for (const Part& q : parts_) {
        if (&q == &p || !rigid(q, p) || !(zm > z_lo(q) && zm < z_hi(q))) continue;
        const Region there = partner_section(p, q, zm);
        if (touches(piece, there)) return true;
      }
      return false;
    };
    bool dropped = false;
    std::vector<Region> kept;
    for (Region& piece : pieces) {
      if (region_area(piece) < crumb && !held(piece)) {
        dropped = true;
        continue;
      }
      kept.push_back(std::move(piece));
    }
    return dropped ? union_of(kept) : r;
  }

  // Where a part can be over the whole motion, in world mm: a box round every position of
  // its frame's origin, grown by its outline's reach. Cached.
  const Box2& motion_box(const Part& p) {
    if (auto it = motion_boxes_.find(p.node); it != motion_boxes_.end()) return it->second;
    Box2 b{{1e300, 1e300}, {-1e300, -1e300}};
    for (std::size_t f = 0; f < traj_.frames.size(); ++f) {
      const Pose2 q = pose_mm(f, p);
      b.min = {std::min(b.min.x, q.x_m), std::min(b.min.y, q.y_m)};
      b.max = {std::max(b.max.x, q.x_m), std::max(b.max.y, q.y_m)};
    }
    const double r = radius_of(p.outline) + o_.min_wall_mm;  // with what a thickening may add
    return motion_boxes_[p.node] = Box2{{b.min.x - r, b.min.y - r}, {b.max.x + r, b.max.y + r}};
  }

  // What every other part's material within the spacing of height zm (in depth) sweeps in
  // p's frame, dilated by the whole clearance (and the sampling allowance): its outline at
  // its own levels, its axles, fuses and fins there, and what an earlier thickening added
  // to it. Material nearer in depth than the spacing must keep the clearance in the plane,
  // as the carving does (a growth in the gap between two levels, over a part whose level
  // ends there, would fuse to its top). Rigid partners are not in the way: material that
  // meets them is fused to them.
  Region others_paths(const Part& p, double zm) {
    const double reach = o_.clearance_mm + sweep_allowance_mm(o_) + o_.min_wall_mm;
    const double s = o_.spacing_mm - 1e-6;
    auto near = [&](double z0, double z1) { return zm > z0 - s && zm < z1 + s; };
    const Box2& pb = motion_box(p);
    std::vector<Region> paths;
    for (const Part& q : parts_) {
      if (&q == &p || rigid(q, p)) continue;
      const Box2& qb = motion_box(q);
      if (qb.min.x > pb.max.x + reach || pb.min.x > qb.max.x + reach || qb.min.y > pb.max.y + reach ||
          pb.min.y > qb.max.y + reach)
        continue;
      if (near(z_lo(q), z_hi(q))) {
        const Region& sw = sweep(p, q);  // with half the clearance for a pair in contact
        paths.push_back(contacts_.count(key(p.node, q.node)) ? offset(sw, 0.5 * o_.clearance_mm, kArcTol) : sw);
      }
      std::vector<Region> more;
      for (const Disc& d : discs_[q.node])
        if (near(d.z0, d.z1)) more.push_back({circle(d.c, std::max(d.r0, d.r1))});
      for (const Fuse& f : fuses_[q.node])
        if (near(f.z0, f.z1)) more.push_back(f.region);
      if (auto it = fins_.find(q.node); it != fins_.end() && near(it->second.z0, it->second.z1))
        more.push_back(it->second.region);
      for (const Fuse& g : grown_[q.node])
        if (near(g.z0, g.z1)) more.push_back(g.region);
      if (!more.empty()) paths.push_back(sweep_of(p, q, union_of(more), o_.clearance_mm));
    }
    return union_of(paths);
  }

  // Features thinner than a wall (has_feature_thinner_than's test at --min-wall-mm, as the
  // verification applies it: what an opening by a disc of that diameter leaves, pieces of
  // more than 3 (w/2)², rigid partners' material at that height counted in) are grown into
  // the free space that the motion leaves around them: outside every other part's path at
  // this height with the clearance, and outside the part's own holes and heads
  // (`keep_out`). Each thin piece grows by what its width lacks, or by half a wall (a spike's
  // tip, which has no width), and is kept only when nothing near it is thin any more;
  // otherwise it stays as drawn and the checks refuse it with their advice. What grows is
  // in `out.thickened` and, for the parts that follow, in their way (grown_).
  Region thickened(Region prism, const Part& p, double z0, double z1, const Region& keep_out, PartSolid& out) {
    const double w = o_.min_wall_mm, r = 0.5 * w, min_area = 0.75 * w * w, zm = 0.5 * (z0 + z1);
    std::vector<Region> at;
    for (const Part& q : parts_)
      if (&q != &p && rigid(q, p) && zm > z_lo(q) && zm < z_hi(q))
        at.push_back(partner_section(p, q, zm));
    const Region partners = union_of(at);
    auto whole_of = [&](const Region& x) { return partners.empty() ? x : union_of({x, partners}); };
    auto opened = [&](const Region& x) { return offset(offset(x, -r, 0.01 * r), r, 0.01 * r); };
    auto thin_in = [&](const Region& x) {
      const Region whole = whole_of(x);
      std::vector<Region> found;
      for (Region& t : region_pieces(difference(whole, opened(whole))))
        if (region_area(t) > min_area && region_area(intersection(t, x)) > 0.5 * region_area(t)) found.push_back(std::move(t));
      return found;
    };
    const std::vector<Region> thin = thin_in(prism);
    if (thin.empty()) return prism;
    const Region original = prism;
    const double before = thinnest_feature(whole_of(prism), w, min_area);
    const Region blocked = union_of({others_paths(p, zm), keep_out});
    Thickening rec{z0, z1, before, 0.0, 0.0};
    std::vector<Region> added;
    for (const Region& t : thin) {
      // Its width: twice the radius of the largest disc inside it (a bar's width).
      double lo = 0.0, hi = r;
      for (int k = 0; k < 6; ++k) (offset(t, -0.5 * (lo + hi), 0.01 * r).empty() ? hi : lo) = 0.5 * (lo + hi);
      // By what its width lacks (each side), or by half a wall (a tip's width is none), or
      // by a little more (where it meets the rest at a narrow root).
      std::vector<double> by{r - lo + 0.02};
      for (const double d : {r + 0.02, r + 0.15})
        if (d > by.back() + 1e-3) by.push_back(d);
      for (const double d : by) {
        const Region add = difference(offset(t, d, kArcTol), union_of({blocked, prism}));
        if (region_area(add) < 1e-9) break;  // no free space beside it at all
        // What the growth itself leaves thinner than a wall (cut by a path) is not added.
        const Region grown = union_of({prism, add});
        const Region kept = union_of({prism, intersection(opened(whole_of(grown)), add)});
        const Region near = offset(t, d + w, kArcTol);
        const std::vector<Region> left = thin_in(kept);
        if (std::any_of(left.begin(), left.end(), [&](const Region& l) { return region_area(intersection(l, near)) > 1e-9; }))
          continue;
        std::vector<Region> held;  // only what joins the part (a path may cut the growth off it)
        for (Region& piece : region_pieces(difference(kept, prism)))
          if (region_area(intersection(offset(piece, 1e-3, kArcTol), prism)) > 1e-9) held.push_back(std::move(piece));
        if (held.empty()) continue;
        const Region gain = union_of(held);
        // The result as the mesher needs it: no loop touching itself or another, no zero-area
        // loop (a union can leave both; shapes.phz's P156627 then meshed open). Not kept when
        // it splits where the part did not when eroded by half a wall (a neck the growth made).
        Region result = cleaned(union_of({prism, gain}), 1e-4, true);
        if (erosion_splits(result, w) > erosion_splits(prism, w)) continue;
        rec.grown_mm = std::max(rec.grown_mm, d);
        rec.added_mm2 += region_area(gain);
        added.push_back(gain);
        prism = std::move(result);
        break;
      }
    }
    if (added.empty()) return prism;
    // A wall the erosion test still splits (a neck no growth could widen): the part is
    // refused as drawn, and the refusal's advice measures the drawing, not a half-fixed one.
    if (erosion_splits(prism, w) > 0) return original;
    grown_[p.node].push_back({z0, z1, union_of(added)});
    if (!out.thickened.empty() && std::fabs(out.thickened.back().z1_mm - z0) < 1e-9 &&
        std::fabs(out.thickened.back().added_mm2 - rec.added_mm2) < 1e-6) {
      out.thickened.back().z1_mm = z1;  // the same growth through the next slab
    } else {
      out.thickened.push_back(rec);
    }
    return prism;
  }

  PartSolid solid(std::size_t index) {
    Part& p = parts_[index];
    const Geom& g = scene_.geoms[p.geom];
    PartSolid out;
    out.node = p.node;
    out.name = node_name(p.node);
    out.color = g.color;
    out.rest_mm = pose_mm(0, p);
    out.lo = p.iv.l;
    out.hi = p.iv.h;
    if (auto it = problems_.find(p.node); it != problems_.end()) out.problems = it->second;
    // z breakpoints: own levels, axles, holes, fuses.
    std::set<double> zs;
    for (int k = p.iv.l; k <= p.iv.h; ++k) zs.insert({level_bottom_mm(k, o_), level_top_mm(k, o_)});
    for (const Disc& d : discs_[p.node]) zs.insert({d.z0, d.z1});
    for (const Fuse& f : fuses_[p.node]) zs.insert({f.z0, f.z1});
    for (const Pocket& f : pockets_[p.node]) zs.insert({f.z0, f.z1});
    if (auto it = fins_.find(p.node); it != fins_.end()) {
      zs.insert({it->second.z0, it->second.z1});
      out.has_fins = true;
      out.fin = it->second.region;
      out.fin_z0_mm = it->second.z0;
      out.fin_z1_mm = it->second.z1;
    }
    for (const Hole& h : holes_[p.node])
      for (const double z : {h.z0, h.z1})
        if (z > z_lo(p) && z < z_hi(p)) zs.insert(z);
    for (const Cut& c : cuts_[p.node])
      for (const double z : {c.z0, c.z1})
        if (z > z_lo(p) && z < z_hi(p)) zs.insert(z);
    // Heights computed along different paths (level + spacing, level - spacing) must meet
    // exactly, or two slabs that touch would not share their interface: snap to 1 nm.
    std::set<double> snapped;
    for (const double v : zs) snapped.insert(std::round(v * 1e6) / 1e6);
    const std::vector<double> z(snapped.begin(), snapped.end());
    for (std::size_t k = 0; k + 1 < z.size(); ++k) {
      const double z0 = z[k], z1 = z[k + 1], zm = 0.5 * (z0 + z1);
      const bool own = zm > z_lo(p) && zm < z_hi(p);
      Region prism = own ? carved(p, zm) : Region{};
      std::vector<Region> extra;
      struct Taper {
        Loop b, t;  // bottom, top
        Vec2 c;     // centre, in the part's frame
      };
      std::vector<Taper> tapered_solids;
      for (const Disc& d : discs_[p.node]) {
        if (!(zm > d.z0 && zm < d.z1)) continue;
        if (d.r0 == d.r1) {
          extra.push_back({circle(d.c, d.r0)});
        } else {
          const double t0 = (z0 - d.z0) / (d.z1 - d.z0), t1 = (z1 - d.z0) / (d.z1 - d.z0);
          tapered_solids.push_back({circle(d.c, d.r0 + (d.r1 - d.r0) * t0), circle(d.c, d.r0 + (d.r1 - d.r0) * t1), d.c});
        }
      }
      for (const Fuse& f : fuses_[p.node])
        if (zm > f.z0 && zm < f.z1) extra.push_back(f.region);
      if (auto it = fins_.find(p.node); it != fins_.end() && zm > it->second.z0 && zm < it->second.z1)
        extra.push_back(it->second.region);
      if (!extra.empty()) {
        extra.push_back(prism);
        prism = union_of(extra);
      }
      std::vector<Taper> tapered_holes;
      std::vector<Region> cut_holes;
      for (const Hole& h : holes_[p.node]) {
        if (!(zm > h.z0 && zm < h.z1)) continue;
        if (h.r0 == h.r1) {
          cut_holes.push_back({circle(h.c, h.r0)});
        } else {
          const double t0 = (z0 - h.z0) / (h.z1 - h.z0), t1 = (z1 - h.z0) / (h.z1 - h.z0);
          tapered_holes.push_back(
              {circle(h.c, h.r0 + (h.r1 - h.r0) * t0, 48, Turn::Cw), circle(h.c, h.r0 + (h.r1 - h.r0) * t1, 48, Turn::Cw), h.c});
        }
      }
      for (const Pocket& f : pockets_[p.node])
        if (zm > f.z0 && zm < f.z1) cut_holes.push_back(f.region);
      if (!cut_holes.empty()) prism = difference(prism, union_of(cut_holes));
      // A hole near a cut (a path carves beside a joint at some levels) can leave a crescent
      // thinner than a wall around it: cut off, as is every sliver.
      if (own && o_.min_wall_mm > 0.0 && !fused_inside(p)) prism = without_slivers(std::move(prism), p, rests_on_a_level(p, zm));
      if (own && o_.min_wall_mm > 0.0) prism = without_crumbs(std::move(prism), p, z0, z1);
      if (own && o_.min_wall_mm > 0.0 && !prism.empty() && !fused_inside(p)) {
        std::vector<Region> keep_out = cut_holes;
        for (const auto& [b, t, c] : tapered_holes)
          for (const Loop& l : {b, t}) keep_out.push_back({Loop(l.rbegin(), l.rend())});
        for (const auto& [b, t, c] : tapered_solids)
          for (const Loop& l : {b, t}) keep_out.push_back(offset({l}, o_.clearance_mm, kArcTol));
        prism = thickened(std::move(prism), p, z0, z1, union_of(keep_out), out);
      }
      Slab slab{z0, z1, prism, prism};
      // Tapered loops go in as loops of their own: they must lie inside the material
      // (holes) or apart from it (solids), which the bulges provide, and apart from each
      // other (two joints closer than their cones are wide: the loops would cross, and the
      // mesh would not close).
      std::vector<Region> tapered_taken;  // the wide end of each tapered loop put in, CCW
      auto crosses_another = [&](const Loop& wide_ccw) {
        const Region grown = offset({wide_ccw}, 1e-3, kArcTol);
        for (const Region& other : tapered_taken)
          if (region_area(intersection(grown, other)) > 1e-9) {
            const Box2 a = bounds({wide_ccw}), b = bounds(other);
            const double apart = std::hypot(0.5 * (a.min.x + a.max.x - b.min.x - b.max.x),
                                            0.5 * (a.min.y + a.max.y - b.min.y - b.max.y));
            const std::string msg = fmt::format(
                "two joints {:.1f} mm apart have conical ends at z = {:.2f} mm that overlap ({:.1f} mm across each): "
                "move the joints apart in Algodoo",
                apart, zm, a.max.x - a.min.x);
            if (std::find(out.problems.begin(), out.problems.end(), msg) == out.problems.end()) out.problems.push_back(msg);
            return true;
          }
        tapered_taken.push_back(grown);
        return false;
      };
      for (const auto& [b, t, c] : tapered_holes) {
        const Loop& wide = region_area({b}) < region_area({t}) ? b : t;  // CW: more negative is wider
        Loop ccw(wide.rbegin(), wide.rend());
        if (crosses_another(ccw)) continue;
        const Region grown = offset({ccw}, 1e-3, kArcTol);
        if (region_area(difference(grown, prism)) > 1e-9) {
          cone_failed(p, c);
          out.problems.push_back(fmt::format("the conical hole of a joint at z = {:.2f} mm is not inside its material "
                                             "(the part is too narrow there)",
                                             zm));
          continue;
        }
        slab.bottom.push_back(b);
        slab.top.push_back(t);
      }
      for (const auto& [b, t, c] : tapered_solids) {
        const Loop& wide = region_area({b}) > region_area({t}) ? b : t;
        if (crosses_another(wide)) continue;
        const Region grown = offset({wide}, 1e-3, kArcTol);
        if (!prism.empty() && region_area(intersection(grown, prism)) > 1e-9) {
          cone_failed(p, c);
          out.problems.push_back(fmt::format("the conical head of a joint at z = {:.2f} mm meets other material", zm));
          continue;
        }
        slab.bottom.push_back(b);
        slab.top.push_back(t);
      }
      if (slab.bottom.empty()) continue;
      if (own && o_.min_wall_mm > 0.0 && !prism.empty() && !fused_inside(p)) {
        if (erosion_splits(prism, o_.min_wall_mm) > 0) {
          const int before = outer_count(prism);
          // How thin (for the refusal's advice): the thinnest feature, when it is the wall.
          double t = thinnest_feature(prism, o_.min_wall_mm, 0.75 * o_.min_wall_mm * o_.min_wall_mm);
          if (!(t < o_.min_wall_mm - 0.01)) {
            // Too small a piece for the feature test (a bar a few hundredths of a millimetre
            // across, a short neck, a pointed tip): the widest erosion that still keeps the
            // pieces as they are. The count is not monotonic in the width (a tip comes apart,
            // then vanishes), so the first change is found in steps, then narrowed down.
            const double step = 0.05, tested = o_.min_wall_mm - 2e-3;  // erosion_splits' width
            double hi = tested;
            for (double w = step; w < tested; w += step)
              if (outer_count(offset(prism, -0.5 * w, kArcTol)) != before) {
                hi = w;
                break;
              }
            double lo = std::max(0.0, hi - step);
            for (int it = 0; it < 7; ++it) {
              const double mid = 0.5 * (lo + hi);
              (outer_count(offset(prism, -0.5 * mid, kArcTol)) == before ? lo : hi) = mid;
            }
            t = lo;
          }
          // Below the wall it is, since the erosion by the wall splits it.
          t = std::min(t, o_.min_wall_mm - 2e-3);
          out.min_wall_mm = out.min_wall_mm > 0.0 ? std::min(out.min_wall_mm, t) : t;
          const std::string msg = fmt::format("a wall thinner than {:.1f} mm at z = {:.2f}..{:.2f} mm", o_.min_wall_mm,
                                              z0, z1);
          if (std::find(out.problems.begin(), out.problems.end(), msg) == out.problems.end())
            out.problems.push_back(msg);
        }
      }
      // Merge with the slab below when both are the same prism.
      if (!out.slabs.empty()) {
        Slab& below = out.slabs.back();
        if (below.z1_mm == z0 && below.bottom == below.top && slab.bottom == slab.top && below.top == slab.bottom) {
          below.z1_mm = z1;
          continue;
        }
      }
      out.slabs.push_back(std::move(slab));
    }
    if (!out.thickened.empty()) {
      double from = o_.min_wall_mm, by = 0.0;
      for (const Thickening& t : out.thickened) from = std::min(from, t.thinnest_mm), by = std::max(by, t.grown_mm);
      geo_.warnings.push_back(fmt::format("{} had features thinner than --min-wall-mm {:.2f} (the thinnest {:.2f} mm) at "
                                          "z = {:.2f}..{:.2f} mm: they were thickened by up to {:.2f} mm into the free "
                                          "space its neighbours' paths leave",
                                          out.name, o_.min_wall_mm, from, out.thickened.front().z0_mm,
                                          out.thickened.back().z1_mm, by));
    }
    return out;
  }

  const GeometryPlan& plan_;
  struct DrawnThin {
    std::vector<Region> pieces;  // what the part's own outline has thinner than a wall
    std::vector<Box2> boxes;     // their bounds
  };
  std::map<NodeId, DrawnThin> drawn_thin_;
  std::map<NodeId, std::vector<Fuse>> grown_;  // per part: what thickening added, by z-range
  std::map<NodeId, Box2> motion_boxes_;
  std::map<NodeId, std::map<std::vector<NodeId>, Region>> carved_;
  std::vector<Vec2> failed_pins_;
};

}  // namespace

std::size_t problem_count(const Geometry& geometry) {
  std::size_t n = 0;
  for (const PartSolid& p : geometry.parts) n += p.problems.size();
  return n;
}

Result<GeometryPlan> plan_parts(const Scene& scene, const Trajectory& trajectory, const Observations& observations,
                                const Orientation& orientation, const Layout& layout, const GeometryOptions& options,
                                const std::vector<Vec2>& upward_pins_mm) {
  SweepCache sweeps;
  return Planner(scene, trajectory, observations, orientation, layout, options, sweeps, upward_pins_mm).run();
}

Result<Geometry> build_solids(const GeometryPlan& plan, const Scene& scene, const Trajectory& trajectory,
                              const GeometryOptions& options) {
  SweepCache sweeps;
  auto g = SolidBuilder(plan, scene, trajectory, options, sweeps).run();
  if (g) g->plan = plan;
  return g;
}

namespace {

// One build: the plan, then the solids, with one sweep cache; the planning time is the
// solids' (as it was before the two were apart). `failed`: the layered pins whose cones found no room.
Result<Geometry> plan_and_build(const Scene& scene, const Trajectory& trajectory, const Observations& observations,
                                const Orientation& orientation, const Layout& layout, const GeometryOptions& options,
                                const std::vector<Vec2>& upward_pins, std::vector<Vec2>& failed) {
  const auto t0 = std::chrono::steady_clock::now();
  SweepCache sweeps;
  auto plan = Planner(scene, trajectory, observations, orientation, layout, options, sweeps, upward_pins).run();
  if (!plan) return std::unexpected(plan.error());
  const double plan_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  SolidBuilder b(*plan, scene, trajectory, options, sweeps);
  auto g = b.run();
  if (!g) return g;
  g->solids_ms += plan_ms;
  failed = b.failed_pins();
  g->plan = std::move(*plan);  // after b, which reads it
  return g;
}

}  // namespace

Result<Geometry> build_geometry(const Scene& scene, const Trajectory& trajectory, const Observations& observations,
                                const Orientation& orientation, const Layout& layout, const GeometryOptions& options,
                                Diagnostics& diagnostics) {
  std::vector<Vec2> failed;
  auto g = plan_and_build(scene, trajectory, observations, orientation, layout, options, {}, failed);
  if (!g) return g;
  // A layered pin's cone needs room in the part at the end of the stack it points to. Where
  // that part is too narrow there, the pin may fit the other way up: built again with those
  // pins turned, and kept when that leaves fewer problems.
  if (!failed.empty()) {
    std::vector<Vec2> again;
    auto f = plan_and_build(scene, trajectory, observations, orientation, layout, options, failed, again);
    if (f && problem_count(*f) < problem_count(*g)) g = std::move(f);
  }
  for (const std::string& w : g->warnings) diagnostics.warn("geometry", w);
  return g;
}

}  // namespace mechfab
