// Observations H, O, C, erasing, detachment, axles and free assemblies (paper §4.1).
//
// Cost control: every test first rejects by bounding circles (pose origin + outline
// radius), then by cheap point tests, and only then calls the polygon kernel. Erasure
// unions use poses spaced by `sweep_sample_m` (a sliver narrower than that between poses
// is within the area tolerance); overlaps and detachments use every recorded frame.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <numbers>
#include <numeric>
#include <ranges>
#include <set>
#include <string_view>
#include <thread>

#include <fmt/format.h>

#include "mechfab/observations.hpp"
#include "mechfab/parallel.hpp"
#include "mechfab/polygon.hpp"

namespace mechfab {
namespace {

// The first frame after f by which `motion(k)` (how far things may have moved from frame f
// to frame k, non-decreasing in k) reaches `budget`; n when none does before the end.
template <class Motion>
std::size_t first_reaching(std::size_t f, std::size_t n, double budget, Motion&& motion) {
  const auto frames = std::views::iota(f + 1, std::max(f + 1, n));
  const auto it = std::ranges::partition_point(frames, [&](std::size_t k) { return motion(k) < budget; });
  return it == frames.end() ? n : *it;
}

// Every pair, axle or group of geoms on the machine's cores (parallel.hpp).
template <class Work>
Result<void> parallel_for(std::size_t n, Work&& work) {
  return mechfab::parallel_for(n, 0, std::forward<Work>(work));
}

struct Item {
  std::size_t geom = 0;    // index into scene.geoms / trajectory poses
  NodeId node = 0;         // part id, or kChassisNode for background geoms
  Region local;            // outline in the geom's frame
  double radius_m = 0.0;   // farthest outline point from the origin
  double area_m2 = 0.0;
  double bulge_m = 0.0;    // how far the printed part may reach past the outline: the hinge bulges' radius, if any
  double footprint_radius_m = 0.0;  // farthest point of the outline and the hinge bulges from the origin
  bool convex = false;     // one convex loop: overlaps measured without Clipper
  std::vector<Loop> pieces;  // else, for one loop: convex pieces whose areas add up to it (the same, piece by piece)
};

// sqrt of squares: std::hypot's overflow care costs several times more and is not needed
// for lengths of a scene within ±100 km.
double len(double dx, double dy) { return std::sqrt(dx * dx + dy * dy); }

// Whether p lies within `r_m` of the boundary of the region.
bool near_boundary(Vec2 p, const Region& r, double r_m) {
  const double r2 = r_m * r_m;
  for (const Loop& l : r)
    for (std::size_t i = 0, n = l.size(); i < n; ++i) {
      const Vec2 a = l[i], b = l[(i + 1) % n];
      const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
      const double t = len2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
      const double ex = a.x + t * dx - p.x, ey = a.y + t * dy - p.y;
      if (ex * ex + ey * ey < r2) return true;
    }
  return false;
}

NodePair pair_of(NodeId a, NodeId b, int frame) { return {std::min(a, b), std::max(a, b), frame}; }

class Analysis {
 public:
  Analysis(const Scene& s, const Trajectory& t, const AnalyzeOptions& o, Diagnostics& d)
      : scene_(s), traj_(t), opt_(o), diag_(d) {}

  // Colliding outlines that interpenetrate at rest (gears drawn into each other).
  Result<std::vector<RestOverlap>> rest_only() {
    collect_items();
    if (auto r = joints_and_axles(); !r) return std::unexpected(r.error());
    if (auto r = overlaps_and_rest_check(/*rest_only=*/true); !r) return std::unexpected(r.error());
    return std::move(rest_overlaps_);
  }

  Result<Observations> run() {
    collect_items();
    if (auto r = joints_and_axles(); !r) return std::unexpected(r.error());
    if (auto r = overlaps_and_rest_check(); !r) return std::unexpected(r.error());
    // The pipeline settles such overlaps before simulating (simulate's settle_pairs) and
    // refuses those that stay; a trajectory from elsewhere that still has one is refused here.
    if (!rest_overlaps_.empty()) return std::unexpected(rest_overlap_error(scene_, rest_overlaps_, true));
    contacts();
    if (auto r = erasures(); !r) return std::unexpected(r.error());
    if (auto r = detachments(); !r) return std::unexpected(r.error());
    free_assemblies();
    invariants();
    return std::move(out_);
  }

 private:
  Pose2 pose(std::size_t frame, std::size_t geom) const { return traj_.frames[frame].poses[geom]; }

  // --time-limit-s, checked per pair of geoms (one pair's work is short next to the stage's).
  Result<void> in_time(std::string_view work, std::size_t item) const {
    if (!opt_.deadline.expired()) return {};
    return make_error(ErrorCode::TimeLimit, fmt::format("stopped while looking for {} (geom {} of {})", work, item + 1,
                                                        items_.size()));
  }

  void collect_items() {
    for (std::size_t i = 0; i < scene_.geoms.size(); ++i) geom_index_[scene_.geoms[i].id] = i;
    for (std::size_t i = 0; i < scene_.geoms.size(); ++i) {
      const Geom& g = scene_.geoms[i];
      if (is_excluded(scene_, g.id)) continue;
      Item it;
      it.geom = i;
      it.node = is_background(g) ? kChassisNode : g.id;
      it.local = local_outline(g, 96);
      for (const Loop& l : it.local)
        for (const Vec2& p : l) it.radius_m = std::max(it.radius_m, len(p.x, p.y));
      it.area_m2 = region_area(it.local);
      it.convex = it.local.size() == 1 && is_convex(it.local.front());
      if (!it.convex && it.local.size() == 1) {
        // A hand-drawn box has near-collinear wiggles: not convex, but its pieces are. Kept
        // only if they are convex and tile it (their areas add up to its own).
        it.pieces = convex_decomposition(it.local, 8);
        double sum = 0.0;
        bool ok = !it.pieces.empty();
        for (const Loop& l : it.pieces) {
          ok = ok && is_convex(l);
          sum += region_area({l});
        }
        if (!ok || std::fabs(sum - it.area_m2) > 1e-9 * std::max(it.area_m2, 1e-12)) it.pieces.clear();
      }
      it.footprint_radius_m = it.radius_m;
      if (it.node != kChassisNode)
        for (const Hinge& h : scene_.hinges)
          for (const auto& [id, at] : {std::pair(h.geom0, h.anchor0_m), std::pair(h.geom1, h.anchor1_m)})
            if (id == g.id) {
              it.bulge_m = opt_.bulge_radius_m;
              it.footprint_radius_m = std::max(it.footprint_radius_m, len(at.x, at.y) + opt_.bulge_radius_m);
            }
      index_of_geom_[g.id] = items_.size();
      items_.push_back(std::move(it));
      if (!is_background(g)) out_.parts.push_back(g.id);
    }
    // Where each item's outline can be over the whole motion: pairs (and axles) whose boxes
    // never meet are not looked at frame by frame (cost near linear in the parts when most
    // of them are far apart, instead of parts² × frames).
    for (const Item& it : items_) {
      Box2 b;
      for (std::size_t f = 0; f < traj_.frames.size(); ++f) {
        const Pose2 q = pose(f, it.geom);
        b.min = {std::min(b.min.x, q.x_m - it.radius_m), std::min(b.min.y, q.y_m - it.radius_m)};
        b.max = {std::max(b.max.x, q.x_m + it.radius_m), std::max(b.max.y, q.y_m + it.radius_m)};
      }
      swept_.push_back(b);
      // Its travel: how far the points of its footprint (outline and bulges) can have moved
      // since frame 0, summed frame by frame (none kept for a geom that never moves).
      std::vector<double> c(traj_.frames.size(), 0.0);
      for (std::size_t f = 1; f < traj_.frames.size(); ++f) c[f] = c[f - 1] + step_motion(f, it);
      if (!c.empty() && c.back() == 0.0) c.clear();
      travel_.push_back(std::move(c));
    }
  }

  static bool meet(const Box2& a, const Box2& b, double margin = 0.0) {
    return !a.empty() && !b.empty() && a.min.x <= b.max.x + margin && b.min.x <= a.max.x + margin &&
           a.min.y <= b.max.y + margin && b.min.y <= a.max.y + margin;
  }

  // The node a geom id stands for: a part, the chassis, or nullopt for excluded geoms.
  std::optional<NodeId> node_of(GeomId id) const {
    if (id == kBackgroundGeom) return kChassisNode;
    const auto it = index_of_geom_.find(id);
    if (it == index_of_geom_.end()) return std::nullopt;
    return items_[it->second].node;
  }

  Vec2 joint_world(std::size_t frame, const TrajectoryJoint& j) const {
    auto anchor = [&](GeomId id, Vec2 local) -> Vec2 {
      if (id == kBackgroundGeom) return local;
      return apply(pose(frame, geom_index_.at(id)), local);
    };
    if (j.kind == TrajectoryJoint::Kind::Hinge) {
      const Hinge& h = scene_.hinges[static_cast<std::size_t>(j.index)];
      return h.geom0 != kBackgroundGeom ? anchor(h.geom0, h.anchor0_m) : anchor(h.geom1, h.anchor1_m);
    }
    const FixJoint& f = scene_.fixjoints[static_cast<std::size_t>(j.index)];
    return f.geom0 != kBackgroundGeom ? anchor(f.geom0, f.anchor0_m) : anchor(f.geom1, f.anchor1_m);
  }

  Result<void> joints_and_axles() {
    std::set<std::pair<NodeId, NodeId>> seen;
    const double merge_m = opt_.axle_m * 0.5;
    for (std::size_t k = 0; k < traj_.joints.size(); ++k) {
      const TrajectoryJoint& j = traj_.joints[k];
      const auto a = node_of(j.geom0), b = node_of(j.geom1);
      if (!a || !b || *a == *b) continue;  // touches an excluded driver, or within one node
      const NodePair p = pair_of(*a, *b, 0);
      if (seen.insert({p.a, p.b}).second) out_.joints.push_back(p);
      const Vec2 at = joint_world(0, j);
      // Joints at one point that share a node form one axle (a pin through several parts).
      Axle* axle = nullptr;
      for (Axle& x : out_.axles)
        if (len(x.rest_m.x - at.x, x.rest_m.y - at.y) <= merge_m &&
            (std::find(x.nodes.begin(), x.nodes.end(), *a) != x.nodes.end() ||
             std::find(x.nodes.begin(), x.nodes.end(), *b) != x.nodes.end()))
          axle = &x;
      if (!axle) {
        out_.axles.push_back({at, {}, {}, true});
        axle = &out_.axles.back();
      }
      axle->joints.push_back(static_cast<int>(k));
      axle->fixed = axle->fixed && j.kind == TrajectoryJoint::Kind::Fixed;
      for (const NodeId n : {*a, *b})
        if (std::find(axle->nodes.begin(), axle->nodes.end(), n) == axle->nodes.end()) axle->nodes.push_back(n);
      std::sort(axle->nodes.begin(), axle->nodes.end());
      hinged_geoms_.insert({std::min(j.geom0, j.geom1), std::max(j.geom0, j.geom1)});
    }
    // Geoms of one rigid body move as one; when they overlap they are fused like a weld.
    for (std::size_t p = 0; p < items_.size(); ++p)
      for (std::size_t q = p + 1; q < items_.size(); ++q) {
        const Geom& a = scene_.geoms[items_[p].geom];
        const Geom& b = scene_.geoms[items_[q].geom];
        if (a.body != b.body || a.body == 0) continue;
        if (auto r = in_time("rigid partners", p); !r) return r;
        const Region ra = transformed(items_[p].local, pose(0, items_[p].geom));
        const Region rb = transformed(items_[q].local, pose(0, items_[q].geom));
        if (region_area(intersection(ra, rb)) <= area_tol()) continue;
        const NodePair np = pair_of(a.id, b.id, 0);
        if (seen.insert({np.a, np.b}).second) out_.joints.push_back(np);
        out_.rigid.push_back(np);
      }
    auto by_pair = [](const NodePair& x, const NodePair& y) { return std::pair(x.a, x.b) < std::pair(y.a, y.b); };
    std::sort(out_.joints.begin(), out_.joints.end(), by_pair);
    std::sort(out_.rigid.begin(), out_.rigid.end(), by_pair);
    return {};
  }

  double area_tol() const {
    const double mm = 0.1 / opt_.scale_mm_per_m;  // (0.1 mm of print)^2
    return mm * mm;
  }

  // Box2D's own rule, at geom level: these two outlines push each other.
  bool collide(const Geom& a, const Geom& b) const {
    if (a.body == b.body) return false;
    if ((a.collide_set & b.collide_set) == 0) return false;
    if (a.hetero_collide && b.hetero_collide) return false;
    return !hinged_geoms_.contains({std::min(a.id, b.id), std::max(a.id, b.id)});
  }

  bool near(std::size_t frame, const Item& p, const Item& q, double margin = 0.0) const {
    const Pose2 a = pose(frame, p.geom), b = pose(frame, q.geom);
    return len(a.x_m - b.x_m, a.y_m - b.y_m) < p.radius_m + q.radius_m + margin;
  }

  // What the printed part may occupy in the plane: its outline and a bulge disc around each
  // of its hinges (the geometry adds one where the outline is too narrow for the axle).
  // (Computed for every item by footprints() before the pairs are looked at in parallel.)
  const Region& footprint(const Item& it) const { return footprints_.at(it.geom); }
  void footprints() {
    for (const Item& it : items_) {
      const Geom& g = scene_.geoms[it.geom];
      std::vector<Region> parts{it.local};
      if (it.node != kChassisNode)
        for (const Hinge& h : scene_.hinges)
          for (const auto& [id, at] : {std::pair(h.geom0, h.anchor0_m), std::pair(h.geom1, h.anchor1_m)})
            if (id == g.id) parts.push_back({circle(at, opt_.bulge_radius_m, 32)});
      const Region& f = footprints_[it.geom] = parts.size() == 1 ? it.local : union_of(parts);
      grown_[it.geom] = offset(f, opt_.clearance_m, 0.05 * opt_.clearance_m);
    }
  }

  // The area the outlines `ra` and `rb` (items a and b placed at frame f) have in common:
  // clipped against a convex one (or its convex pieces) in doubles where one is a single
  // loop, else by Clipper.
  double overlap_area(const Item& a, const Region& ra, std::size_t f, const Item& b, const Region& rb) const {
    auto by_pieces = [&](const Region& subject, const Item& cut, const Region& placed) {
      if (cut.convex) return clipped_area(subject.front(), placed.front());
      const Pose2 q = pose(f, cut.geom);
      const Box2 bs = bounds(subject);
      double sum = 0.0;
      for (const Loop& l : cut.pieces) {
        const Region piece = transformed({l}, q);
        if (meet(bounds(piece), bs)) sum += clipped_area(subject.front(), piece.front());
      }
      return sum;
    };
    const bool a_cuts = a.convex || !a.pieces.empty(), b_cuts = b.convex || !b.pieces.empty();
    if (b_cuts && ra.size() == 1) return by_pieces(ra, b, rb);
    if (a_cuts && rb.size() == 1) return by_pieces(rb, a, ra);
    return region_area(intersection(ra, rb));
  }

  // Whether the two outlines pass closer than the clearance at frame f (without
  // overlapping): A grown by the clearance meets B.
  bool passes_near(std::size_t f, const Item& A, const Item& B) const {
    if (!near(f, A, B, reach(A, B))) return false;
    const Region ra = transformed(grown_.at(A.geom), pose(f, A.geom));
    const Region rb = transformed(footprint(B), pose(f, B.geom));
    return regions_meet(ra, rb) && region_area(intersection(ra, rb)) > 1e-4 * area_tol();
  }

  // Conservative advancement over the frames of one pair: after a look at frame f finds
  // the outlines a gap g apart, and what is still to be found needs them within `needed`
  // (0 for an overlap, the reach for a near pass), the frames until their motion could have
  // closed g - needed are skipped (`budget`). The motion of
  // a geom from one frame to the next is bounded by its origin's move plus its turn times
  // its outline's radius, so no skipped frame can hold what is looked for. (gun.phz: 221
  // parts, 34211 frames, most pairs near but apart for thousands of frames.)
  struct Advance {
    double budget = 0.0;  // scene metres of relative motion left before the next look
    int cooldown = 0;     // looks before the outlines' own gap is measured again
    // After a look at frame f: the budget from the bounding circles' gap, else the boxes',
    // else (every few looks while they stay near) the outlines' own.
    void look(std::size_t f, const Analysis& o, const Item& A, const Item& B, double needed,
              const Region* ra = nullptr, const Region* rb = nullptr, bool touching = false) {
      double gap = o.circle_gap(f, A, B);
      if (gap <= needed && ra && rb && !touching) {
        const Box2 ba = bounds(*ra), bb = bounds(*rb);  // the boxes' gap bounds the outlines' from below
        gap = std::max(gap, len(std::max({0.0, ba.min.x - bb.max.x, bb.min.x - ba.max.x}),
                                std::max({0.0, ba.min.y - bb.max.y, bb.min.y - ba.max.y})));
        if (gap <= needed && cooldown-- <= 0) {
          gap = std::max(gap, region_gap(*ra, *rb));
          cooldown = gap <= needed ? 8 : 0;  // resting near: measured again a few looks on
        }
      }
      budget = gap - needed;
    }
    // A finer budget for a pair the look left with none, measured at most every few looks
    // while it stays none (`measure` is only called then).
    int refine_cooldown = 0;
    template <class Measure>
    void refine(Measure&& measure) {
      if (budget > 0.0 || refine_cooldown-- > 0) return;
      budget = measure();
      refine_cooldown = budget <= 0.0 ? 8 : 0;
    }
    // The frame to look at after f: the first one by which the two may have moved the budget.
    std::size_t next(std::size_t f, const Analysis& o, const Item& A, const Item& B) const {
      const std::size_t n = o.traj_.frames.size();
      if (budget <= 0.0) return f + 1;
      return first_reaching(f, n, budget, [&](std::size_t k) { return o.moved(A, f, k) + o.moved(B, f, k); });
    }
  };
  // How close two outlines must come for their printed parts to pass nearer than the
  // clearance: the bulges the geometry may add round their hinges count.
  double reach(const Item& a, const Item& b) const { return opt_.clearance_m + a.bulge_m + b.bulge_m; }
  // The gap between the two outlines' bounding circles at frame f (negative when they meet).
  double circle_gap(std::size_t f, const Item& A, const Item& B) const {
    const Pose2 a = pose(f, A.geom), b = pose(f, B.geom);
    return len(a.x_m - b.x_m, a.y_m - b.y_m) - A.radius_m - B.radius_m;
  }
  // How far any point of the item's outline can have moved from frame f to frame g.
  double moved(const Item& it, std::size_t f, std::size_t g) const {
    const std::vector<double>& c = travel_[static_cast<std::size_t>(&it - items_.data())];
    return c.empty() ? 0.0 : c[g] - c[f];
  }
  double step_motion(std::size_t f, const Item& it) const {
    const Pose2 a = pose(f - 1, it.geom), b = pose(f, it.geom);
    double turn = std::fabs(b.angle_rad - a.angle_rad);
    if (turn > std::numbers::pi) turn = std::fabs(wrapped_angle_rad(turn));
    return len(b.x_m - a.x_m, b.y_m - a.y_m) + turn * it.footprint_radius_m;
  }

  // The gap between the two footprints at frame f, for a pair that passes_near() found
  // apart there: what is left before a near pass, once the clearance is taken off. Pairs
  // that rest within the bulges' reach of each other but farther than the clearance (a
  // trigger by a hinged lever) are then skipped over instead of clipped frame by frame.
  double near_pass_budget(std::size_t f, const Item& A, const Item& B) const {
    const Region ra = transformed(footprint(A), pose(f, A.geom));
    const Region rb = transformed(footprint(B), pose(f, B.geom));
    return region_gap(ra, rb) - opt_.clearance_m;
  }

  Result<void> overlaps_and_rest_check(bool rest_only = false) {
    if (!rest_only)
      for (const Frame& f : traj_.frames)
        for (const FrameContact& c : f.contacts) {
          const auto a = node_of(c.a), b = node_of(c.b);
          if (a && b && *a != *b) touching_.insert({std::min(*a, *b), std::max(*a, *b)});
        }
    if (!rest_only && footprints_.empty()) footprints();
    // The geom pairs grouped by node pair, each group in the order of the pairs: within a
    // group the first pair to find an overlap (or a near pass) ends the search for the rest;
    // the groups are independent, and looked at in parallel.
    struct Group {
      std::pair<NodeId, NodeId> key;
      std::vector<std::pair<std::size_t, std::size_t>> pairs;
      // Results: the first frames found, whether some geom pair pushes each other, and the
      // rest overlaps (with their pair, for the order they are reported in).
      std::optional<int> found, near_found;
      bool collide = false;
      std::vector<std::pair<std::pair<std::size_t, std::size_t>, RestOverlap>> rest;
    };
    std::vector<Group> groups;
    {
      std::map<std::pair<NodeId, NodeId>, std::size_t> group_of;
      for (std::size_t p = 0; p < items_.size(); ++p)
        for (std::size_t q = p + 1; q < items_.size(); ++q) {
          const Item& A = items_[p];
          const Item& B = items_[q];
          if (A.node == B.node) continue;
          const auto key = std::pair(std::min(A.node, B.node), std::max(A.node, B.node));
          const auto [it, fresh] = group_of.try_emplace(key, groups.size());
          if (fresh) groups.push_back({key, {}, {}, {}, false, {}});
          groups[it->second].pairs.push_back({p, q});
        }
    }
    const double rest_tol = std::pow(1.0 / opt_.scale_mm_per_m, 2);  // (1 mm of print)^2
    auto look = [&](Group& g) -> Result<void> {
      const auto key = g.key;
      for (const auto& [p, q] : g.pairs) {
        const Item& A = items_[p];
        const Item& B = items_[q];
        const Geom& ga = scene_.geoms[A.geom];
        const Geom& gb = scene_.geoms[B.geom];
        if (collide(ga, gb)) {
          g.collide = true;
          // Colliding outlines cannot overlap in the simulation; overlapping at rest is bad input.
          if (near(0, A, B)) {
            Region common = intersection(transformed(A.local, pose(0, A.geom)), transformed(B.local, pose(0, B.geom)));
            const double area = region_area(common);
            if (area > rest_tol) {
              g.rest.push_back({{p, q},
                                {std::min(ga.id, gb.id), std::max(ga.id, gb.id),
                                 area * opt_.scale_mm_per_m * opt_.scale_mm_per_m, std::move(common)}});
              continue;
            }
          }
          // Parts that push each other but pass closer than the clearance where they do not
          // touch: in contact for the layout and the geometry (added to C below). A pair
          // that touches in some frame is in C anyway: not looked for.
          if (rest_only || g.near_found || touching_.contains(key) || !meet(swept_[p], swept_[q], reach(A, B))) continue;
          if (auto r = in_time("near passes", p); !r) return r;
          // Their bounding circles meet in most frames (gun.phz: bullets stacked in a
          // magazine), so the footprints' own gap sets how many frames are skipped.
          Advance adv;
          for (std::size_t f = 0; f < traj_.frames.size(); f = adv.next(f, *this, A, B)) {
            if (passes_near(f, A, B)) {
              g.near_found = static_cast<int>(f);
              break;
            }
            adv.look(f, *this, A, B, reach(A, B));
            adv.refine([&] { return near_pass_budget(f, A, B); });
          }
          continue;
        }
        if (rest_only || g.found || !meet(swept_[p], swept_[q], reach(A, B))) continue;
        if (auto r = in_time("overlaps", p); !r) return r;
        const bool one_body = ga.body != 0 && ga.body == gb.body;  // fused: never apart
        Advance adv;
        for (std::size_t f = 0; f < traj_.frames.size(); f = adv.next(f, *this, A, B)) {
          // What must still be seen: an overlap, and a near pass while none is found.
          if (!near(f, A, B, reach(A, B))) {
            adv.look(f, *this, A, B, g.near_found ? 0.0 : reach(A, B));
            continue;
          }
          const Region ra = transformed(A.local, pose(f, A.geom));
          const Region rb = transformed(B.local, pose(f, B.geom));
          // (Measured only where the outlines may meet: most near frames they are proven apart.)
          const double area = regions_meet(ra, rb) ? overlap_area(A, ra, f, B, rb) : 0.0;
          if (area > area_tol()) {
            g.found = static_cast<int>(f);
            break;
          }
          const bool near_wanted = !one_body && !g.near_found;
          if (near_wanted && passes_near(f, A, B)) g.near_found = static_cast<int>(f);
          const bool still_wanted = near_wanted && !g.near_found;
          adv.look(f, *this, A, B, still_wanted ? reach(A, B) : 0.0, &ra, &rb, area > 0.0);
          if (still_wanted && area == 0.0) adv.refine([&] { return near_pass_budget(f, A, B); });  // the footprints hold the outlines
        }
      }
      return {};
    };
    if (auto r = parallel_for(groups.size(), [&](std::size_t k) { return look(groups[k]); }); !r) return r;
    std::map<std::pair<NodeId, NodeId>, int> found;
    std::map<std::pair<NodeId, NodeId>, int> near_found;  // passes closer than the clearance
    std::vector<std::pair<std::pair<std::size_t, std::size_t>, RestOverlap>> rest;
    for (Group& g : groups) {
      if (g.collide) collide_nodes_.insert(g.key);
      if (g.found) found[g.key] = *g.found;
      if (g.near_found) near_found[g.key] = *g.near_found;
      for (auto& r : g.rest) rest.push_back(std::move(r));
    }
    std::stable_sort(rest.begin(), rest.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    for (auto& [pq, r] : rest) rest_overlaps_.push_back(std::move(r));
    // A pair that overlaps at some frame is in O already; the others that pass near are O
    // (they do not push each other) or C (they do) from their first near frame.
    for (const auto& [k, f] : near_found) {
      if (found.contains(k)) continue;
      if (collide_nodes_.contains(k)) near_contacts_[k] = f;
      else found[k] = f;
      out_.near_passes.push_back({k.first, k.second, f});
    }
    for (const auto& [k, f] : found) out_.overlaps.push_back({k.first, k.second, f});
    return {};
  }

  void contacts() {
    std::map<std::pair<NodeId, NodeId>, int> found;
    for (std::size_t f = 0; f < traj_.frames.size(); ++f)
      for (const FrameContact& c : traj_.frames[f].contacts) {
        const auto a = node_of(c.a), b = node_of(c.b);
        if (!a || !b || *a == *b) continue;
        found.try_emplace({std::min(*a, *b), std::max(*a, *b)}, static_cast<int>(f));
      }
    // Parts that push each other and pass closer than the clearance without touching.
    for (const auto& [k, f] : near_contacts_)
      if (!found.try_emplace(k, f).second)  // they touch too: an ordinary contact
        std::erase_if(out_.near_passes, [&](const NodePair& n) { return n.a == k.first && n.b == k.second; });
    for (const auto& [k, f] : found) out_.contacts.push_back({k.first, k.second, f});
  }

  // Poses of `mover` in `host`'s frame, spaced so consecutive ones differ by at most the
  // sweep sampling distance.
  // Poses where the mover cannot reach the host (bounding circles apart) are left out.
  std::vector<Pose2> relative_poses(const Item& host, const Item& mover) const {
    std::vector<Pose2> out;
    Pose2 last;
    const double reach = host.radius_m + mover.radius_m;
    for (std::size_t f = 0; f < traj_.frames.size(); ++f) {
      const Pose2 a = pose(f, host.geom), b = pose(f, mover.geom);
      if (len(a.x_m - b.x_m, a.y_m - b.y_m) > reach) continue;
      const Pose2 rel = compose(inverse(a), b);
      if (!out.empty()) {
        const double d = len(rel.x_m - last.x_m, rel.y_m - last.y_m) +
                         std::fabs(rel.angle_rad - last.angle_rad) * mover.radius_m;
        if (d < opt_.sweep_sample_m && f + 1 < traj_.frames.size()) continue;
      }
      out.push_back(rel);
      last = rel;
    }
    return out;
  }

  // Sample points of a part: its vertices and a coarse interior grid.
  std::vector<Vec2> samples(const Item& it) const {
    std::vector<Vec2> pts;
    for (const Loop& l : it.local)
      for (std::size_t i = 0; i < l.size(); i += std::max<std::size_t>(1, l.size() / 16)) pts.push_back(l[i]);
    const Box2 b = bounds(it.local);
    for (int i = 1; i < 8; ++i)
      for (int j = 1; j < 8; ++j) {
        const Vec2 p{b.min.x + b.width() * i / 8.0, b.min.y + b.height() * j / 8.0};
        if (inside_region(p, it.local)) pts.push_back(p);
      }
    return pts;
  }

  bool point_swept(Vec2 p, const Item& mover, const std::vector<Pose2>& rel) const {
    for (const Pose2& r : rel) {
      const Vec2 q = apply(inverse(r), p);  // p in the mover's frame
      if (len(q.x, q.y) > mover.radius_m) continue;
      if (inside_region(q, mover.local)) return true;
    }
    return false;
  }

  // Whether the placements of `mover` at `rel` (and of the earlier partners, in `rest`)
  // cover `host` up to the area tolerance. Subtracting batch by batch lets the remaining
  // region shrink early, so most of the work is on small polygons.
  bool covers(const Item& host, Region remaining, const std::vector<std::pair<const Item*, const std::vector<Pose2>*>>& movers) const {
    const double tol = opt_.erase_area_fraction * host.area_m2;
    constexpr std::size_t kBatch = 32;
    for (const auto& [mover, rel] : movers) {
      for (std::size_t i = 0; i < rel->size(); i += kBatch) {
        std::vector<Region> batch;
        for (std::size_t k = i; k < std::min(rel->size(), i + kBatch); ++k)
          batch.push_back(transformed(mover->local, (*rel)[k]));
        remaining = difference(remaining, union_of(batch));
        if (region_area(remaining) <= tol) return true;
      }
    }
    return region_area(remaining) <= tol;
  }

  Result<void> erasures() {
    std::map<std::pair<NodeId, NodeId>, bool> overlapping;
    for (const NodePair& o : out_.overlaps) overlapping[{o.a, o.b}] = true;
    std::set<std::pair<NodeId, NodeId>> joined;
    for (const NodePair& h : out_.joints) joined.insert({h.a, h.b});
    // Per host (in parallel): the movers that erase it alone, and those that do together.
    struct Found {
      std::vector<Erasure> erasures;
      std::optional<CumulativeErasure> cumulative;
    };
    std::vector<Found> found(items_.size());
    auto look = [&](std::size_t h) -> Result<void> {
      const Item& host = items_[h];
      if (host.node == kChassisNode) return {};
      const std::vector<Vec2> pts = samples(host);
      std::vector<const Item*> partners;
      std::vector<std::vector<Pose2>> partner_poses;
      std::vector<bool> point_covered(pts.size(), false);
      for (const Item& mover : items_) {
        if (mover.node == kChassisNode || mover.node == host.node) continue;
        const auto key = std::pair(std::min(host.node, mover.node), std::max(host.node, mover.node));
        if (!overlapping.contains(key) || joined.contains(key)) continue;
        if (auto r = in_time("erasures", h); !r) return r;
        std::vector<Pose2> rel = relative_poses(host, mover);
        bool all = true;
        for (std::size_t k = 0; k < pts.size(); ++k) {
          const bool c = point_swept(pts[k], mover, rel);
          point_covered[k] = point_covered[k] || c;
          all = all && c;
        }
        // The exact area test only when every sample point is swept (a cheap, exact reject).
        if (all && covers(host, host.local, {{&mover, &rel}})) {
          found[h].erasures.push_back({mover.node, host.node});
          continue;
        }
        partners.push_back(&mover);
        partner_poses.push_back(std::move(rel));
      }
      if (partners.size() < 2 || !std::all_of(point_covered.begin(), point_covered.end(), [](bool b) { return b; }))
        return {};
      std::vector<std::pair<const Item*, const std::vector<Pose2>*>> all_movers;
      for (std::size_t k = 0; k < partners.size(); ++k) all_movers.push_back({partners[k], &partner_poses[k]});
      if (covers(host, host.local, all_movers)) {
        CumulativeErasure c;
        c.erased = host.node;
        for (const Item* p : partners) c.erasers.push_back(p->node);
        std::sort(c.erasers.begin(), c.erasers.end());
        c.erasers.erase(std::unique(c.erasers.begin(), c.erasers.end()), c.erasers.end());
        found[h].cumulative = std::move(c);
      }
      return {};
    };
    if (auto r = parallel_for(items_.size(), look); !r) return r;
    for (Found& f : found) {
      out_.erasures.insert(out_.erasures.end(), f.erasures.begin(), f.erasures.end());
      if (f.cumulative) out_.cumulative_erasures.push_back(std::move(*f.cumulative));
    }
    std::sort(out_.erasures.begin(), out_.erasures.end(), [](const Erasure& x, const Erasure& y) {
      return std::pair(x.eraser, x.erased) < std::pair(y.eraser, y.erased);
    });
    out_.erasures.erase(std::unique(out_.erasures.begin(), out_.erasures.end()), out_.erasures.end());
    return {};
  }

  Result<void> detachments() {
    const double r = opt_.axle_m * 0.5 + opt_.path_margin_m;
    // Per axle (in parallel): the movers whose outline reaches it, and the first frame it does.
    std::vector<std::vector<std::pair<const Item*, int>>> hits(out_.axles.size());
    auto look = [&](std::size_t ax) -> Result<void> {
      const Axle& axle = out_.axles[ax];
      const TrajectoryJoint& j0 = traj_.joints[static_cast<std::size_t>(axle.joints.front())];
      std::vector<Vec2> at(traj_.frames.size());
      std::vector<double> travel(at.size(), 0.0);  // the axle's, summed frame by frame
      Box2 path;  // of the axle over the motion
      for (std::size_t f = 0; f < at.size(); ++f) {
        at[f] = joint_world(f, j0);
        if (f > 0) travel[f] = travel[f - 1] + len(at[f].x - at[f - 1].x, at[f].y - at[f - 1].y);
        path.min = {std::min(path.min.x, at[f].x), std::min(path.min.y, at[f].y)};
        path.max = {std::max(path.max.x, at[f].x), std::max(path.max.y, at[f].y)};
      }
      for (const Item& mover : items_) {
        if (mover.node == kChassisNode) continue;
        if (!meet(path, swept_[static_cast<std::size_t>(&mover - items_.data())], r)) continue;
        if (std::find(axle.nodes.begin(), axle.nodes.end(), mover.node) != axle.nodes.end()) continue;
        if (auto late = in_time("detachments", static_cast<std::size_t>(&mover - items_.data())); !late) return late;
        // Conservative advancement: while the axle is a gap g outside the mover's bounding
        // circle, the frames until the two together could have moved g are skipped.
        int hit = -1;
        for (std::size_t f = 0; f < traj_.frames.size() && hit < 0;) {
          const Pose2 m = pose(f, mover.geom);
          const double gap = len(at[f].x - m.x_m, at[f].y - m.y_m) - (mover.radius_m + r);
          if (gap > 0.0) {  // no trigonometry when far
            f = first_reaching(f, traj_.frames.size(), gap,
                               [&](std::size_t k) { return travel[k] - travel[f] + moved(mover, f, k); });
            continue;
          }
          const Vec2 c = apply(inverse(m), at[f]);
          if (inside_region(c, mover.local) || near_boundary(c, mover.local, r)) hit = static_cast<int>(f);
          ++f;
        }
        if (hit >= 0) hits[ax].push_back({&mover, hit});
      }
      return {};
    };
    if (auto late = parallel_for(out_.axles.size(), look); !late) return late;
    std::set<std::tuple<NodeId, NodeId, NodeId>> seen;
    for (std::size_t ax = 0; ax < out_.axles.size(); ++ax)
      for (const auto& [mover, hit] : hits[ax])
        // Every pair of nodes the axle joins is detached by the mover.
        for (const int jk : out_.axles[ax].joints) {
          const TrajectoryJoint& j = traj_.joints[static_cast<std::size_t>(jk)];
          const auto a = node_of(j.geom0), b = node_of(j.geom1);
          if (!a || !b || *a == *b) continue;
          const NodeId lo = std::min(*a, *b), hi = std::max(*a, *b);
          if (seen.insert({mover->node, lo, hi}).second)
            out_.detachments.push_back({mover->node, lo, hi, static_cast<int>(ax), hit});
        }
    return {};
  }

  void free_assemblies() {
    std::map<NodeId, NodeId> parent;
    for (const NodeId p : out_.parts) parent[p] = p;
    parent[kChassisNode] = kChassisNode;
    std::function<NodeId(NodeId)> find = [&](NodeId x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
    for (const NodePair& h : out_.joints) parent[find(h.a)] = find(h.b);
    std::map<NodeId, std::vector<NodeId>> groups;
    for (const NodeId p : out_.parts)
      if (find(p) != find(kChassisNode)) groups[find(p)].push_back(p);
    for (auto& [root, members] : groups) {
      std::sort(members.begin(), members.end());
      out_.free_assemblies.push_back(members);
    }
    std::sort(out_.free_assemblies.begin(), out_.free_assemblies.end());
  }

  void invariants() {
    std::set<std::pair<NodeId, NodeId>> o, c;
    for (const NodePair& p : out_.overlaps) o.insert({p.a, p.b});
    for (const NodePair& p : out_.contacts) c.insert({p.a, p.b});
    // The chassis stands for every background geom: a part may pass over some and touch
    // others (the layout's rails_and_overlap_), so only two parts must not do both.
    for (const auto& k : c)
      if (o.contains(k) && k.first != kChassisNode)
        out_.invariant_violations.push_back(fmt::format("{} and {} both overlap and touch (O and C must be disjoint)",
                                                        node_name(k.first), node_name(k.second)));
    for (const NodePair& h : out_.joints)
      if (!o.contains({h.a, h.b}) && h.a != kChassisNode)
        out_.invariant_violations.push_back(fmt::format(
            "{} and {} are joined but their outlines never overlap (H must be within O)", node_name(h.a), node_name(h.b)));
    for (const std::string& v : out_.invariant_violations) diag_.warn("analyze", v);
  }

  const Scene& scene_;
  const Trajectory& traj_;
  const AnalyzeOptions& opt_;
  Diagnostics& diag_;
  std::vector<Item> items_;
  std::vector<Box2> swept_;  // per item: its outline's reach over all frames
  std::set<std::pair<NodeId, NodeId>> touching_;  // node pairs in contact in some frame
  std::vector<std::vector<double>> travel_;       // per item: its outline's travel up to each frame (see moved)
  std::map<GeomId, std::size_t> index_of_geom_;  // geom id -> item
  std::map<GeomId, std::size_t> geom_index_;     // geom id -> scene / pose index
  std::set<std::pair<GeomId, GeomId>> hinged_geoms_;
  std::map<std::size_t, Region> footprints_;            // per geom: outline and bulge discs
  std::map<std::size_t, Region> grown_;                 // per geom: its footprint grown by the clearance
  std::set<std::pair<NodeId, NodeId>> collide_nodes_;   // node pairs with geoms that push each other
  std::map<std::pair<NodeId, NodeId>, int> near_contacts_;  // of those, pairs that only pass near
  std::vector<RestOverlap> rest_overlaps_;                  // colliding outlines interpenetrating in frame 0
  Observations out_;
};

}  // namespace

std::string node_name(NodeId node) { return node == kChassisNode ? "chassis" : fmt::format("P{}", node); }

Result<std::vector<RestOverlap>> rest_overlaps(const Scene& scene, double scale_mm_per_m,
                                               const std::vector<Pose2>& poses) {
  if (!poses.empty() && poses.size() != scene.geoms.size())
    return make_error(ErrorCode::Internal, "rest_overlaps: one pose per geom is needed");
  Trajectory rest;
  Frame f;
  for (std::size_t i = 0; i < scene.geoms.size(); ++i) {
    const Geom& g = scene.geoms[i];
    rest.geoms.push_back(g.id);
    f.poses.push_back(poses.empty() ? Pose2{g.pos_m.x, g.pos_m.y, g.angle_rad} : poses[i]);
  }
  rest.frames.push_back(std::move(f));
  for (std::size_t k = 0; k < scene.hinges.size(); ++k)
    rest.joints.push_back({TrajectoryJoint::Kind::Hinge, static_cast<int>(k), scene.hinges[k].geom0, scene.hinges[k].geom1, false});
  for (std::size_t k = 0; k < scene.fixjoints.size(); ++k)
    rest.joints.push_back({TrajectoryJoint::Kind::Fixed, static_cast<int>(k), scene.fixjoints[k].geom0, scene.fixjoints[k].geom1, false});
  AnalyzeOptions o;
  o.scale_mm_per_m = scale_mm_per_m;
  Diagnostics ignored;
  return Analysis(scene, rest, o, ignored).rest_only();
}

Error rest_overlap_error(const Scene& scene, const std::vector<RestOverlap>& overlaps, bool settled) {
  std::string pairs;
  for (std::size_t k = 0; k < overlaps.size() && k < 5; ++k)
    pairs += fmt::format("{}geoms {} and {} ({:.3g} mm²)", k ? (k + 1 == overlaps.size() ? " and " : ", ") : "",
                         overlaps[k].a, overlaps[k].b, overlaps[k].area_mm2);
  if (overlaps.size() > 5) pairs += fmt::format(" and {} more pair{}", overlaps.size() - 5, overlaps.size() > 6 ? "s" : "");
  SourceLocation at;
  for (const Geom& g : scene.geoms)
    if (!overlaps.empty() && g.id == overlaps.front().a) at = g.location;
  return Error{ErrorCode::NotFabricable,
               fmt::format("parts that push each other overlap at rest{}: {} at print scale. Printed, they would "
                           "be one piece; move them apart in Algodoo (or put them in different collision layers "
                           "if they are not meant to touch)",
                           settled ? " and do not come apart when the scene settles" : "", pairs),
               at};
}

Result<Observations> observe(const Scene& scene, const Trajectory& trajectory, const AnalyzeOptions& options,
                             Diagnostics& diagnostics) {
  if (trajectory.frames.empty()) return make_error(ErrorCode::Internal, "analyze: the trajectory has no frame");
  return Analysis(scene, trajectory, options, diagnostics).run();
}

}  // namespace mechfab
