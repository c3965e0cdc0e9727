// The verify stage: the final solids replayed through every recorded frame.
//
// Clearance of a pair (A, B) at a height both occupy: in A's frame, B's cross-section is
// placed by the relative pose of each frame and its distance to A's cross-section measured
// exactly (edge grid, segment distances, containment). Frames are not skipped blindly:
// after measuring d at frame f, frame g is skipped only while d minus the largest motion of
// any point of B relative to A between f and g stays above the smallest clearance found
// so far — a skipped frame is proven not to be closer, so the minimum over every recorded
// frame is exact, and a collision (distance 0) can never be skipped.
#include <algorithm>
#include <cstdlib>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
#include <set>
#include <tuple>

#include <fmt/format.h>

#include "mechfab/parallel.hpp"
#include "mechfab/verify.hpp"

namespace mechfab {
namespace {

double cross(Vec2 o, Vec2 a, Vec2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

// Squared distances: one square root per segment pair, taken by the caller.
double point_segment_sq(Vec2 p, Vec2 a, Vec2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
  double t = l2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / l2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double ex = p.x - (a.x + t * dx), ey = p.y - (a.y + t * dy);
  return ex * ex + ey * ey;
}

bool segments_cross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double d1 = cross(a, b, c), d2 = cross(a, b, d), d3 = cross(c, d, a), d4 = cross(c, d, b);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 && d4 != 0;
}

double segment_segment_sq(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  if (segments_cross(a, b, c, d)) return 0.0;
  return std::min({point_segment_sq(a, c, d), point_segment_sq(b, c, d), point_segment_sq(c, a, b),
                   point_segment_sq(d, a, b)});
}

// A rigid motion with its rotation evaluated once (poses are applied to many points).
struct Rigid {
  double x = 0.0, y = 0.0, c = 1.0, s = 0.0, angle = 0.0;
  Vec2 operator()(Vec2 p) const { return {x + c * p.x - s * p.y, y + s * p.x + c * p.y}; }
};

Rigid rigid(const Pose2& p) { return {p.x_m, p.y_m, std::cos(p.angle_rad), std::sin(p.angle_rad), p.angle_rad}; }

// a⁻¹ ∘ b: where b's frame lies in a's frame.
Rigid relative(const Rigid& a, const Rigid& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  return {a.c * dx + a.s * dy, -a.s * dx + a.c * dy, a.c * b.c + a.s * b.s, a.c * b.s - a.s * b.c, b.angle - a.angle};
}

// The edges of a static region in a uniform grid, for distance queries of moving ones.
class EdgeGrid {
 public:
  explicit EdgeGrid(const Region& r) : region_(r) {
    box_ = bounds(r);
    for (const Loop& l : r)
      for (std::size_t k = 0; k < l.size(); ++k) edges_.push_back({l[k], l[(k + 1) % l.size()]});
    const double w = std::max(box_.width(), 1e-6), h = std::max(box_.height(), 1e-6);
    const double cells = std::clamp(static_cast<double>(edges_.size()), 1.0, 4096.0);
    cell_ = std::max(std::sqrt(w * h / cells), 1e-3);
    nx_ = static_cast<int>(w / cell_) + 1;
    ny_ = static_cast<int>(h / cell_) + 1;
    grid_.resize(static_cast<std::size_t>(nx_ * ny_));
    for (std::size_t e = 0; e < edges_.size(); ++e) {
      const auto& [a, b] = edges_[e];
      const auto [i0, j0] = cell(std::min(a.x, b.x), std::min(a.y, b.y));
      const auto [i1, j1] = cell(std::max(a.x, b.x), std::max(a.y, b.y));
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) grid_[static_cast<std::size_t>(j * nx_ + i)].push_back(static_cast<int>(e));
    }
    stamp_.assign(edges_.size(), 0);
  }

  const Box2& box() const { return box_; }
  bool empty() const { return edges_.empty(); }

  // Distance from `other` to the region, looking no farther than `cap` (returns cap then).
  // With `near`, also the vertices (loop, index) of the edges of `other` that come within
  // `near_radius` of the region.
  struct NearEdge {
    std::size_t loop = 0, v0 = 0, v1 = 0;  // the edge of `other` (its end vertices)
    double d = 0.0;                         // its distance to the region
  };
  double distance(const Region& other, double cap, std::vector<NearEdge>* near = nullptr, double near_radius = 0.0) {
    double found = near ? std::max(cap, near_radius) : cap;
    double found_sq = found * found;
    const double near_sq = near_radius * near_radius;
    Box2 other_box;  // of the vertices visited: all of them unless an edge crossed (best = 0)
    std::size_t loop_index = 0;
    for (const Loop& l : other) {
      for (std::size_t k = 0; k < l.size() && (found > 0.0 || near); ++k) {
        const Vec2 a = l[k], b = l[(k + 1) % l.size()];
        other_box.min = {std::min(other_box.min.x, a.x), std::min(other_box.min.y, a.y)};
        other_box.max = {std::max(other_box.max.x, a.x), std::max(other_box.max.y, a.y)};
        const double reach = near ? std::max(found, near_radius) : found;
        if (std::max(a.x, b.x) < box_.min.x - reach || std::min(a.x, b.x) > box_.max.x + reach ||
            std::max(a.y, b.y) < box_.min.y - reach || std::min(a.y, b.y) > box_.max.y + reach)
          continue;
        const auto [i0, j0] = cell(std::min(a.x, b.x) - reach, std::min(a.y, b.y) - reach);
        const auto [i1, j1] = cell(std::max(a.x, b.x) + reach, std::max(a.y, b.y) + reach);
        ++tick_;
        double edge_sq = reach * reach;
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i)
            for (const int e : grid_[static_cast<std::size_t>(j * nx_ + i)]) {
              if (stamp_[static_cast<std::size_t>(e)] == tick_) continue;
              stamp_[static_cast<std::size_t>(e)] = tick_;
              const auto& [c, d] = edges_[static_cast<std::size_t>(e)];
              edge_sq = std::min(edge_sq, segment_segment_sq(a, b, c, d));
            }
        if (edge_sq < found_sq) {
          found_sq = edge_sq;
          found = std::sqrt(edge_sq);
        }
        if (near && edge_sq < near_sq) near->push_back({loop_index, k, (k + 1) % l.size(), std::sqrt(edge_sq)});
      }
      ++loop_index;
    }
    const double best = std::min(found, cap);
    if (best > 0.0) {  // no edge crossing: one may still lie wholly inside the other
      for (const Loop& l : other)
        if (!l.empty() && inside(l.front())) return 0.0;
      for (const Loop& l : region_)
        {
        if (l.empty()) continue;
        const Vec2 q = l.front();
        const bool in_box = q.x >= other_box.min.x && q.x <= other_box.max.x && q.y >= other_box.min.y && q.y <= other_box.max.y;
        if (in_box && inside_region(q, other)) return 0.0;
      }
    }
    return best;
  }

  // Point in the region (non-zero winding), over the edges of the grid row to q's right.
  bool inside(Vec2 q) {
    if (q.x > box_.max.x || q.y < box_.min.y || q.y > box_.max.y || q.x < box_.min.x) return false;
    const auto [i0, j] = cell(q.x, q.y);
    ++tick_;
    int winding = 0;
    for (int i = i0; i < nx_; ++i)
      for (const int e : grid_[static_cast<std::size_t>(j * nx_ + i)]) {
        if (stamp_[static_cast<std::size_t>(e)] == tick_) continue;
        stamp_[static_cast<std::size_t>(e)] = tick_;
        winding += winding_step(q, edges_[static_cast<std::size_t>(e)].first, edges_[static_cast<std::size_t>(e)].second);
      }
    return winding != 0;
  }

 private:
  std::pair<int, int> cell(double x, double y) const {
    return {std::clamp(static_cast<int>((x - box_.min.x) / cell_), 0, nx_ - 1),
            std::clamp(static_cast<int>((y - box_.min.y) / cell_), 0, ny_ - 1)};
  }
  Region region_;
  Box2 box_;
  std::vector<std::pair<Vec2, Vec2>> edges_;
  double cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<int>> grid_;
  std::vector<unsigned> stamp_;
  unsigned tick_ = 0;
};

// A solid for the replay: its slabs, where it is at each frame (mm), and what it is.
struct Body {
  NodeId node = 0;
  std::int64_t scene_body = -1;  // Algodoo body (rigid partners share it); -1 chassis
  const std::vector<Slab>* slabs = nullptr;
  const Mesh* mesh = nullptr;    // its final mesh, in its own frame
  std::vector<Pose2> poses;      // per frame; one entry for the chassis (identity)
  std::vector<Rigid> rigid;      // the same, rotations evaluated
  double radius = 0.0;           // farthest material point from the frame origin
  double z0 = 0.0, z1 = 0.0;
  const Pose2& pose(std::size_t f) const { return poses.size() == 1 ? poses[0] : poses[f]; }
  const Rigid& motion_at(std::size_t f) const { return rigid.size() == 1 ? rigid[0] : rigid[f]; }
};

Region section(const Slab& s, double z) { return slab_section(s, z); }

double radius_of(const std::vector<Slab>& slabs) {
  double m = 0.0;
  for (const Slab& s : slabs) m = std::max({m, radius_of(s.bottom), radius_of(s.top)});
  return m;
}

// Heights both bodies occupy: the ends (just inside) of each overlap of their slabs.
std::vector<double> shared_heights(const Body& a, const Body& b) {
  std::set<double> zs;
  for (const Slab& s : *a.slabs)
    for (const Slab& t : *b.slabs) {
      const double lo = std::max(s.z0_mm, t.z0_mm), hi = std::min(s.z1_mm, t.z1_mm);
      if (hi - lo <= 1e-6) continue;
      const double e = std::min(1e-3, 0.25 * (hi - lo));
      zs.insert({lo + e, hi - e});
    }
  return {zs.begin(), zs.end()};
}

class Verifier {
 public:
  Verifier(const Scene& scene, const Trajectory& traj, const Observations& obs, const Geometry& geo,
           const Chassis* chassis, const VerifyOptions& opt)
      : scene_(scene), traj_(traj), obs_(obs), geo_(geo), chassis_(chassis), o_(opt) {}

  Verification run() {
    bodies();
    hinge_anchors();
    clearances();
    mesh_check();
    contacts();
    hinges();
    bodies_whole();
    features();
    printability();
    v_.collisions = static_cast<int>(std::count_if(v_.pairs.begin(), v_.pairs.end(), [](const PairClearance& p) { return p.collision; }));
    for (const PairClearance& p : v_.pairs) {
      const double t = traj_.frames[static_cast<std::size_t>(p.frame)].time_s;
      if (p.collision)
        v_.failures.push_back(fmt::format("{} and {} collide at frame {} (t = {:.3f} s), z = {:.2f} mm (level {})",
                                          node_name(p.a), node_name(p.b), p.frame, t, p.z_mm, p.level));
      else if (p.deficit)
        v_.failures.push_back(fmt::format("{} and {} come within {:.3f} mm of each other at frame {} (t = {:.3f} s), "
                                          "z = {:.2f} mm (level {}): they must keep {:.2f} mm or they fuse when printed",
                                          node_name(p.a), node_name(p.b), p.min_mm, p.frame, t, p.z_mm, p.level,
                                          p.required_mm));
    }
    v_.clearance_deficits = static_cast<int>(std::count_if(v_.pairs.begin(), v_.pairs.end(), [](const PairClearance& p) { return p.deficit; }));
    return std::move(v_);
  }

 private:
  void bodies() {
    std::map<GeomId, std::size_t> at;
    for (std::size_t k = 0; k < traj_.geoms.size(); ++k) at[traj_.geoms[k]] = k;
    const double k = o_.geometry.scale_mm_per_m;
    for (const PartSolid& p : geo_.parts) {
      if (p.mesh.triangles.empty()) continue;
      Body b;
      b.node = p.node;
      auto g = std::find_if(scene_.geoms.begin(), scene_.geoms.end(), [&](const Geom& x) { return x.id == p.node; });
      b.scene_body = g == scene_.geoms.end() ? -2 : g->body;
      b.slabs = &p.slabs;
      b.mesh = &p.mesh;
      for (const Frame& f : traj_.frames) {
        Pose2 q = f.poses[at.at(p.node)];
        q.x_m *= k;
        q.y_m *= k;
        b.poses.push_back(q);
        b.rigid.push_back(rigid(q));
      }
      b.radius = radius_of(p.slabs);
      b.z0 = p.slabs.front().z0_mm;
      b.z1 = p.slabs.back().z1_mm;
      bodies_.push_back(std::move(b));
    }
    if (chassis_ && chassis_->present && !chassis_->slabs.empty()) {
      Body b;
      b.node = kChassisNode;
      b.slabs = &chassis_->slabs;
      b.mesh = &chassis_->mesh;
      b.poses = {Pose2{}};
      b.rigid = {rigid(Pose2{})};
      b.radius = radius_of(chassis_->slabs);
      b.z0 = chassis_->slabs.front().z0_mm;
      b.z1 = chassis_->slabs.back().z1_mm;
      bodies_.push_back(std::move(b));
    }
  }

  // Every hinge between two solids, by node pair (lower node first), each with its anchor in
  // the two solids' frames (mm); and the largest distance the simulation let the two anchors
  // of one hinge drift apart.
  void hinge_anchors() {
    const double k = o_.geometry.scale_mm_per_m;
    std::map<GeomId, const Geom*> geom;
    for (const Geom& g : scene_.geoms) geom[g.id] = &g;
    std::map<NodeId, const Body*> solid;
    for (const Body& b : bodies_) solid[b.node] = &b;
    // A geom's node and the anchor in that node's frame (mm): the chassis' frame is the world.
    auto side = [&](GeomId id, Vec2 anchor_m) -> std::optional<std::pair<NodeId, Vec2>> {
      const Vec2 mm{anchor_m.x * k, anchor_m.y * k};
      if (id == kBackgroundGeom) return std::pair{kChassisNode, mm};
      const auto g = geom.find(id);
      if (g == geom.end()) return std::nullopt;
      if (g->second->body == 0)
        return std::pair{kChassisNode, apply(Pose2{g->second->pos_m.x * k, g->second->pos_m.y * k, g->second->angle_rad}, mm)};
      return std::pair{NodeId{id}, mm};
    };
    for (const Hinge& h : scene_.hinges) {
      const auto a = side(h.geom0, h.anchor0_m), b = side(h.geom1, h.anchor1_m);
      if (!a || !b || a->first == b->first || !solid.contains(a->first) || !solid.contains(b->first)) continue;
      const bool a_first = a->first < b->first;
      const auto& lo = a_first ? *a : *b;
      const auto& hi = a_first ? *b : *a;
      hinge_anchors_[{lo.first, hi.first}].push_back({lo.second, hi.second});
      const Body &bl = *solid.at(lo.first), &bh = *solid.at(hi.first);
      for (std::size_t f = 0; f < traj_.frames.size(); ++f) {
        const Vec2 p = bl.motion_at(f)(lo.second), q = bh.motion_at(f)(hi.second);
        v_.max_hinge_drift_mm = std::max(v_.max_hinge_drift_mm, std::hypot(p.x - q.x, p.y - q.y));
      }
    }
    // Parts the geometry puts on one pin that Algodoo did not hinge directly (three parts on
    // one spot: the includer's pin goes through the part that owned the second hinge too)
    // turn about that pin in print: pinned there, at its place at rest in each frame.
    for (const BuiltJoint& j : geo_.joints) {
      if (j.kind != JointKind::IncludedHinge && j.kind != JointKind::LayeredHinge) continue;
      const NodeId lo = std::min(j.owner, j.other), hi = std::max(j.owner, j.other);
      if (hinge_anchors_.contains({lo, hi}) || !solid.contains(lo) || !solid.contains(hi)) continue;
      hinge_anchors_[{lo, hi}].push_back(
          {apply(inverse(solid.at(lo)->pose(0)), j.world_mm), apply(inverse(solid.at(hi)->pose(0)), j.world_mm)});
    }
  }

  // Parts joined by one hinge turn about its axle in print: the simulation's joint error
  // (the anchors drifting apart under load) is taken out of their relative pose. The
  // anchors in `fixed`'s and `moving`'s frames, when they are so joined.
  std::optional<std::pair<Vec2, Vec2>> pin(const Body& fixed, const Body& moving) const {
    const auto hinge = hinge_anchors_.find({std::min(fixed.node, moving.node), std::max(fixed.node, moving.node)});
    if (hinge == hinge_anchors_.end() || hinge->second.size() != 1) return std::nullopt;
    const auto& [lo, hi] = hinge->second.front();
    return fixed.node < moving.node ? std::pair{lo, hi} : std::pair{hi, lo};
  }
  // Where `moving`'s frame lies in `fixed`'s at frame f, pinned at their hinge if any.
  static Rigid relative_at(const Body& fixed, const Body& moving, const std::optional<std::pair<Vec2, Vec2>>& pinned,
                           std::size_t f) {
    Rigid r = relative(fixed.motion_at(f), moving.motion_at(f));
    if (pinned) {
      const Vec2 q = r(pinned->second);
      r.x += pinned->first.x - q.x;
      r.y += pinned->first.y - q.y;
    }
    return r;
  }

  // The independent check: the real meshes placed in 3D at the frame where each pair came
  // closest (the closest `kMeshPairs` pairs and every collision), intersected exactly (CGAL).
  // They meet exactly when the slab replay found a collision there; anything else is a
  // disagreement between the two checks.
  void mesh_check() {
    constexpr std::size_t kMeshPairs = 16;
    std::vector<const PairClearance*> closest, sample;
    for (const PairClearance& p : v_.pairs) closest.push_back(&p);
    std::sort(closest.begin(), closest.end(), [](const PairClearance* x, const PairClearance* y) {
      return std::tie(x->min_mm, x->a, x->b) < std::tie(y->min_mm, y->a, y->b);
    });
    for (std::size_t k = 0; k < closest.size(); ++k)
      if (k < kMeshPairs || closest[k]->collision) sample.push_back(closest[k]);
    std::vector<int> meets(sample.size(), -1);
    (void)parallel_for(sample.size(), 2, [&](std::size_t k) -> Result<void> {
      if (o_.deadline.expired()) return make_error(ErrorCode::TimeLimit, "the verification ran out of time");
      const Body *a = body(sample[k]->a), *b = body(sample[k]->b);
      if (!a || !b || !a->mesh || !b->mesh) return {};
      const Rigid r = relative_at(*a, *b, pin(*a, *b), static_cast<std::size_t>(sample[k]->frame));
      meets[k] = meshes_intersect(*a->mesh, posed(*b->mesh, Pose2{r.x, r.y, r.angle})) ? 1 : 0;
      return {};
    });
    for (std::size_t k = 0; k < sample.size(); ++k) {
      if (meets[k] < 0) continue;
      ++v_.mesh_check_frames;
      const PairClearance& p = *sample[k];
      if ((meets[k] == 1) == p.collision) continue;
      ++v_.mesh_check_disagreements;
      v_.failures.push_back(fmt::format(
          "the exact mesh check disagrees with the slab replay on {} and {} at frame {}: the meshes {}, the slabs are {}",
          node_name(p.a), node_name(p.b), p.frame, meets[k] == 1 ? "meet" : "do not meet",
          p.collision ? "in collision" : fmt::format("{:.3f} mm apart", p.min_mm)));
    }
  }

  bool must_not_touch(const Body& a, const Body& b) const {
    return !(a.scene_body > 0 && a.scene_body == b.scene_body);  // rigid partners are fused
  }

  int level_of(double z) const {
    return static_cast<int>(std::floor(z / (o_.geometry.thickness_mm + o_.geometry.spacing_mm)));
  }

  // Smallest clearance between b and a in the plane over every frame, between a's section
  // at za and b's at zb (one height, or the facing sides of two slabs stacked closer than
  // the spacing), measured in the frame of the one with more edges (it goes in the grid; the
  // other is moved into it).
  // After an exact measurement at frame f, frame g is skipped while no edge of the moved one
  // can have come nearer than the best so far: each edge near the grid (within
  // cap + kFar) by its own distance at f minus its own largest displacement (a rigid motion
  // moves a segment's points no more than its ends), the far ones by the moved one's
  // farthest point's displacement.
  // Frames are visited in time order, so a collision is reported at its first frame. A pair
  // pinned at a hinge is placed by its angle alone; if time order has not ended after
  // kTimeOrderBudget measurements (a fast spin: no frame is near the one before it), the
  // frames left are visited by angle instead, where neighbours are near and the rule skips.
  PairClearance replay(const Body& a, const Body& b, double za, double zb, double report_cap) {
    // How far beyond the cap edges are followed one by one. Wider lets a measurement skip
    // more frames but makes each one look at more edges: at 2 mm frogger's 90 k measurements
    // took 2.9 s, at 0.6 mm 4 % more of them take 2.1 s (the same minima: the rule is exact).
    constexpr double kFar = 0.6;
    const double kExact = o_.exact_to_mm;
    PairClearance out{a.node, b.node, report_cap, 0, za, level_of(za), false, 0};
    const Slab* sa = slab_at(*a.slabs, za);
    const Slab* sb = slab_at(*b.slabs, zb);
    if (!sa || !sb) return out;
    Region ra = section(*sa, za), rb = section(*sb, zb);
    auto edges = [](const Region& r) {
      std::size_t n = 0;
      for (const Loop& l : r) n += l.size();
      return n;
    };
    const bool swap = edges(rb) > edges(ra);
    const Body& fixed = swap ? b : a;
    const Body& moving = swap ? a : b;
    if (swap) std::swap(ra, rb);
    EdgeGrid grid(ra);
    if (grid.empty() || rb.empty()) return out;
    double rb_max = 1.0;
    for (const Loop& l : rb)
      for (const Vec2& p : l) rb_max = std::max(rb_max, std::hypot(p.x, p.y));
    const std::size_t n = traj_.frames.size();
    const auto pinned = pin(fixed, moving);
    auto rel_at = [&](std::size_t f) { return relative_at(fixed, moving, pinned, f); };
    double best = report_cap;
    constexpr int kTimeOrderBudget = 512;
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    bool by_angle = false;
    std::vector<EdgeGrid::NearEdge> near;
    Region placed = rb;
    const Box2& box = grid.box();
    for (std::size_t i = 0; i < n;) {
      if (pinned && !by_angle && out.frames_checked >= kTimeOrderBudget) {
        by_angle = true;
        std::vector<std::pair<double, std::size_t>> keyed;
        keyed.reserve(n - i);
        for (std::size_t k = i; k < n; ++k) {
          const double turn = std::fmod(rel_at(order[k]).angle, 2.0 * std::numbers::pi);
          keyed.emplace_back(turn < 0.0 ? turn + 2.0 * std::numbers::pi : turn, order[k]);
        }
        std::sort(keyed.begin(), keyed.end());
        for (std::size_t k = i; k < n; ++k) order[k] = keyed[k - i].second;
      }
      const std::size_t f = order[i];
      const Rigid rel = rel_at(f);
      const double cx = std::clamp(rel.x, box.min.x, box.max.x), cy = std::clamp(rel.y, box.min.y, box.max.y);
      const double off = std::hypot(rel.x - cx, rel.y - cy);
      double d;
      near.clear();
      bool measured = false;
      if (off > rb_max + report_cap) {
        d = off - rb_max;
      } else {
        for (std::size_t l = 0; l < rb.size(); ++l)
          for (std::size_t k = 0; k < rb[l].size(); ++k) placed[l][k] = rel(rb[l][k]);
        d = grid.distance(placed, report_cap, &near, report_cap + kFar);
        measured = true;
        ++out.frames_checked;
      }
      if (d < best) {
        best = d;
        out.frame = static_cast<int>(f);
      }
      if (best <= 0.0) break;
      const double floor_ = best - kExact;  // only frames proven not to come closer are skipped
      std::size_t j = i + 1;
      for (; j < n; ++j) {
        const Rigid rg = rel_at(order[j]);
        const double all = std::hypot(rg.x - rel.x, rg.y - rel.y) +
                           std::fabs(wrapped_angle_rad(rg.angle - rel.angle)) * rb_max;
        if (!measured) {
          if (d - all <= floor_) break;
          continue;
        }
        if (d + kFar - all <= floor_) break;  // a far edge may have come near
        // Each near edge on its own: its distance at f minus how far its ends have moved.
        bool closer = false;
        for (const EdgeGrid::NearEdge& e : near) {
          const double slack = e.d - floor_;
          if (slack <= 0.0) {
            closer = true;
            break;
          }
          for (const std::size_t v : {e.v0, e.v1}) {
            const Vec2 u = placed[e.loop][v], w = rg(rb[e.loop][v]);
            if ((u.x - w.x) * (u.x - w.x) + (u.y - w.y) * (u.y - w.y) >= slack * slack) closer = true;
          }
          if (closer) break;
        }
        if (closer) break;
      }
      i = j;
    }
    out.min_mm = std::max(0.0, best);
    out.collision = best <= 0.0;
    return out;
  }

  void clearances() {
    const double cap = 3.0;  // clearances above this are not interesting
    v_.min_clearance_mm = cap;
    double depth_gap = std::numeric_limits<double>::infinity();
    v_.clearance_mm = o_.geometry.clearance_mm;
    v_.clearance_tolerance_mm = o_.clearance_tolerance_mm;
    // The work: every pair that can come near, each height both occupy — once per distinct
    // pair of cross-sections (prisms give the same section all along a slab).
    struct Job {
      std::size_t i, j;
      double za, zb;  // the heights of a's and b's sections
    };
    std::vector<Job> jobs;
    for (std::size_t i = 0; i < bodies_.size(); ++i)
      for (std::size_t j = i + 1; j < bodies_.size(); ++j) {
        const Body &a = bodies_[i], &b = bodies_[j];
        if (!must_not_touch(a, b)) continue;
        bool near = false;
        for (std::size_t f = 0; f < traj_.frames.size() && !near; f += 1) {
          const Pose2 &pa = a.pose(f), &pb = b.pose(f);
          near = std::hypot(pa.x_m - pb.x_m, pa.y_m - pb.y_m) <= a.radius + b.radius + cap;
        }
        if (!near) continue;
        // Slabs stacked closer than the spacing (a bridge to a rigid partner that ends where
        // another part's level begins) must keep the clearance in the plane, as if they
        // shared the height: their facing sides are replayed. Those the spacing separates
        // give the smallest depth gap.
        for (const Slab& s : *a.slabs)
          for (const Slab& t : *b.slabs)
            for (const auto& [lo, hi, lower_is_a] : {std::tuple{&s, &t, true}, std::tuple{&t, &s, false}}) {
              const double gap = hi->z0_mm - lo->z1_mm;
              if (gap < -1e-6) continue;  // not stacked this way round
              if (gap >= o_.geometry.spacing_mm - 1e-6) {
                depth_gap = std::min(depth_gap, gap);
                continue;
              }
              const double e = std::min(1e-3, 0.25 * std::min(lo->z1_mm - lo->z0_mm, hi->z1_mm - hi->z0_mm));
              const double z_lo = lo->z1_mm - e, z_hi = hi->z0_mm + e;
              jobs.push_back({i, j, lower_is_a ? z_lo : z_hi, lower_is_a ? z_hi : z_lo});
            }
        std::set<std::pair<const Slab*, const Slab*>> seen;
        for (const double z : shared_heights(a, b)) {
          const Slab* sa = slab_at(*a.slabs, z);
          const Slab* sb = slab_at(*b.slabs, z);
          if (!sa || !sb) continue;
          const bool prisms = sa->bottom == sa->top && sb->bottom == sb->top;
          if (prisms && !seen.insert({sa, sb}).second) continue;
          jobs.push_back({i, j, z, z});
        }
      }
    // On the machine's cores (at most four): each job is independent and writes its own result.
    // Once the deadline has passed no job is taken (the stage's caller says so).
    std::vector<PairClearance> results(jobs.size());
    std::atomic<std::size_t> done{0};
    (void)parallel_for(jobs.size(), 0, [&](std::size_t k) -> Result<void> {
      if (o_.deadline.expired()) return make_error(ErrorCode::TimeLimit, "the verification ran out of time");
      results[k] = replay(bodies_[jobs[k].i], bodies_[jobs[k].j], jobs[k].za, jobs[k].zb, cap);
      o_.progress.raise(0.9 * static_cast<double>(done.fetch_add(1) + 1) / static_cast<double>(jobs.size()));
      return {};
    });
    std::map<std::pair<std::size_t, std::size_t>, PairClearance> worst;
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      const PairClearance& c = results[k];
      auto [it, fresh] = worst.try_emplace({jobs[k].i, jobs[k].j}, c);
      if (!fresh) {
        const int fc = it->second.frames_checked + c.frames_checked;
        if (c.min_mm < it->second.min_mm || (c.collision && !it->second.collision)) it->second = c;
        it->second.frames_checked = fc;
      }
    }
    std::set<std::pair<NodeId, NodeId>> in_contact;
    for (const NodePair& c : obs_.contacts) in_contact.insert({std::min(c.a, c.b), std::max(c.a, c.b)});
    for (auto [key, w] : worst)
      if (w.min_mm < cap) {
        v_.min_clearance_mm = std::min(v_.min_clearance_mm, w.min_mm);
        const bool contact = in_contact.contains({std::min(w.a, w.b), std::max(w.a, w.b)});
        w.required_mm = contact ? 0.5 * o_.geometry.clearance_mm : o_.geometry.clearance_mm;
        w.deficit = w.collision || w.min_mm < w.required_mm - o_.clearance_tolerance_mm;
        v_.pairs.push_back(w);
      }
    if (std::isfinite(depth_gap)) v_.min_depth_gap_mm = depth_gap;
  }

  const Body* body(NodeId n) const {
    for (const Body& b : bodies_)
      if (b.node == n) return &b;
    return nullptr;
  }

  // Contacts in C: at a frame where they touched in the simulation, both solids have
  // material at a common height within reach of each other.
  void contacts() {
    const double reach = 2.0 * (o_.geometry.clearance_mm + sweep_allowance_mm(o_.geometry)) + 0.3;
    std::map<GeomId, NodeId> node_of;
    for (const NodeId p : obs_.parts) node_of[p] = p;
    for (const NodePair& c : obs_.contacts) {
      const Body* a = body(c.a);
      const Body* b = body(c.b);
      if (!a || !b) continue;
      ContactCheck out{c.a, c.b, false, std::numeric_limits<double>::infinity(), 0.0};
      // Frames where these two touched (geoms of the chassis count as the chassis).
      std::vector<std::size_t> frames;
      auto node = [&](GeomId g) -> NodeId {
        auto it = node_of.find(g);
        return it == node_of.end() ? kChassisNode : it->second;
      };
      for (std::size_t f = 0; f < traj_.frames.size(); ++f)
        for (const FrameContact& fc : traj_.frames[f].contacts) {
          const NodeId x = node(fc.a), y = node(fc.b);
          if ((x == c.a && y == c.b) || (x == c.b && y == c.a)) {
            frames.push_back(f);
            break;
          }
        }
      if (frames.empty()) frames.push_back(static_cast<std::size_t>(std::max(0, c.first_frame)));
      const std::size_t stride = std::max<std::size_t>(1, frames.size() / 24);
      for (const double z : shared_heights(*a, *b)) {
        const Slab* sa = slab_at(*a->slabs, z);
        const Slab* sb = slab_at(*b->slabs, z);
        if (!sa || !sb) continue;
        EdgeGrid grid(section(*sa, z));
        const Region rb = section(*sb, z);
        for (std::size_t k = 0; k < frames.size(); k += stride) {
          const Pose2 rel = compose(inverse(a->pose(frames[k])), b->pose(frames[k]));
          const double d = grid.distance(transformed(rb, rel), 10.0);
          if (d < out.gap_mm) out.gap_mm = d, out.z_mm = z;
        }
      }
      out.ok = out.gap_mm <= reach;
      if (!out.ok) {
        ++v_.lost_contacts;
        v_.failures.push_back(
            std::isfinite(out.gap_mm)
                ? fmt::format("{} and {} no longer meet: at the frames where they touched in the simulation they stay "
                              "{:.2f} mm apart at every common height",
                              node_name(c.a), node_name(c.b), out.gap_mm)
                : fmt::format("{} and {} no longer meet: they have no height in common", node_name(c.a), node_name(c.b)));
      }
      v_.contacts.push_back(out);
    }
  }

  static bool covers(const Region& r, Vec2 c, double radius) {
    Loop disc;
    for (int k = 0; k < 32; ++k)
      disc.push_back({c.x + radius * std::cos(k * std::numbers::pi / 16), c.y + radius * std::sin(k * std::numbers::pi / 16)});
    return region_area(difference({disc}, r)) < 1e-6 * radius * radius;
  }
  static bool clear_of(const Region& r, Vec2 c, double radius) {
    Loop disc;
    for (int k = 0; k < 32; ++k)
      disc.push_back({c.x + radius * std::cos(k * std::numbers::pi / 16), c.y + radius * std::sin(k * std::numbers::pi / 16)});
    return region_area(intersection({disc}, r)) < 1e-6 * radius * radius;
  }

  void hinges() {
    const double r = o_.geometry.axle_mm / 2.0, c = o_.geometry.clearance_mm;
    for (const BuiltJoint& j : geo_.joints) {
      if (j.kind == JointKind::Drive) {
        drive(j);
        continue;
      }
      HingeCheck h{j.owner, j.other, j.kind, false, false, false};
      const PartSolid* other = nullptr;
      const PartSolid* owner = nullptr;
      for (const PartSolid& p : geo_.parts) {
        if (p.node == j.other) other = &p;
        if (p.node == j.owner) owner = &p;
      }
      if (!other || other->slabs.empty()) continue;
      const Vec2 at_other = apply(inverse(other->rest_mm), j.world_mm);
      // The other part's own levels (its slabs may reach lower: an axle of its own).
      const double zo0 = level_bottom_mm(other->lo, o_.geometry), zo1 = level_top_mm(other->hi, o_.geometry);
      const double zm = 0.5 * (zo0 + zo1) + 1e-3;  // off a slab boundary (slabs are >= 0.4 mm)
      if (const Slab* s = slab_at(other->slabs, zm)) h.hole_clear = clear_of(section(*s, zm), at_other, r + 0.9 * c);
      if (j.kind == JointKind::Background) {
        // The chassis' axle: a piece of it through the part, attached to a wall.
        if (chassis_ && chassis_->present) {
          for (const ChassisAxle& a : chassis_->axles) {
            if (a.part != j.other) continue;
            // (It may stop where other parts cross it, then holds the part on both sides.)
            for (const auto& [z0, z1] : a.z_mm) h.axle = h.axle || (z0 < zo1 && z1 > zo0);
            const double w0 = level_top_mm(chassis_->lo, o_.geometry), w1 = level_bottom_mm(chassis_->hi, o_.geometry);
            h.attached = !a.z_mm.empty() && (a.z_mm.front().first == w0 || a.z_mm.back().second == w1);
          }
        } else {
          h.axle = h.attached = false;
        }
      } else if (owner) {
        const Vec2 at_owner = apply(inverse(owner->rest_mm), j.world_mm);
        if (const Slab* s = slab_at(owner->slabs, zm)) h.axle = covers(section(*s, zm), at_owner, 0.95 * r);
        if (j.kind == JointKind::IncludedHinge) {
          const Slab* below = slab_at(owner->slabs, zo0 - o_.geometry.spacing_mm - 1e-3);
          const Slab* above = slab_at(owner->slabs, zo1 + o_.geometry.spacing_mm + 1e-3);
          h.attached = below && above && covers(section(*below, zo0 - o_.geometry.spacing_mm - 1e-3), at_owner, 0.95 * r) &&
                       covers(section(*above, zo1 + o_.geometry.spacing_mm + 1e-3), at_owner, 0.95 * r);
        } else if (owner->lo > other->hi) {  // the pin points down from the owner, above
          const double zb = owner->slabs.front().z0_mm;
          const double z_own = level_bottom_mm(owner->lo, o_.geometry) + 1e-3;
          const Slab* s = slab_at(owner->slabs, z_own);
          h.attached = s && covers(section(*s, z_own), at_owner, 0.95 * r) && zb <= zo0 + 1e-6;
        } else {  // up from the owner, below
          const double zt = owner->slabs.back().z1_mm;
          const double z_own = level_top_mm(owner->hi, o_.geometry) - 1e-3;
          const Slab* s = slab_at(owner->slabs, z_own);
          h.attached = s && covers(section(*s, z_own), at_owner, 0.95 * r) && zt >= zo1 - 1e-6;
        }
      }
      if (j.kind == JointKind::LayeredHinge)
        for (const PartSolid* p : {owner, other})
          if (p) overhangs(*p, j, h, p == owner);
      // Held along z (judged on the slabs and, for the cone, on the owner's mesh).
      if (j.kind == JointKind::IncludedHinge) {
        h.held = h.axle && h.attached;
      } else if (j.kind == JointKind::LayeredHinge) {
        h.held = h.axle && h.attached && h.cone_faces > 0;
      } else if (j.kind == JointKind::Background) {
        h.held = h.axle && h.attached && chassis_ && chassis_->present && chassis_->lo < other->lo &&
                 chassis_->hi > other->hi;
      }
      if (!h.held) ++v_.unheld_axles;
      std::string crossing;
      if (j.kind == JointKind::Background && !h.axle && chassis_ && chassis_->present)
        for (const ChassisAxle& a : chassis_->axles)
          if (a.part == j.other)
            for (const NodeId n : a.crossed_by) crossing += (crossing.empty() ? "" : ", ") + node_name(n);
      if (!h.ok() && !crossing.empty()) {
        ++v_.bad_hinges;
        v_.failures.push_back(fmt::format("the background axle of {} is cut at {}'s own levels by the paths of {}: "
                                          "nothing holds {} there",
                                          node_name(j.other), node_name(j.other), crossing, node_name(j.other)));
      } else if (!h.ok()) {
        ++v_.bad_hinges;
        v_.failures.push_back(fmt::format(
            "the hinge of {} on {}: {}{}{}{}{}", node_name(j.other), node_name(j.owner), h.axle ? "" : "no axle through it; ",
            h.attached ? "" : "the axle is not attached to its owner; ", h.hole_clear ? "" : "its hole does not leave the clearance; ",
            h.steep_faces == 0 ? "" : fmt::format("{} faces inside the joint overhang more than 45°; ", h.steep_faces),
            h.held ? "" : "nothing keeps it on its axle along z"));
      }
      v_.hinges.push_back(h);
    }
  }

  static bool covers_ring(const Region& r, Vec2 c, double inner, double outer) {
    const Region ring{circle(c, outer, 64), circle(c, inner, 64, Turn::Cw)};
    return region_area(difference(ring, r)) < 1e-6 * outer * outer;
  }

  // A drive (the motor's part turning on its own shaft in the chassis walls): the shaft
  // through the top wall (`axle`), one solid from the part's levels to the head above the
  // wall (`attached`), the wall's bearing hole clear of it (`hole_clear`), and held along z
  // (`held`): the top wall lies between the part's own material and the head's rim all round
  // the hole, so neither can pass through it.
  void drive(const BuiltJoint& j) {
    HingeCheck h{j.owner, j.other, j.kind, false, false, false};
    const PartSolid* p = nullptr;
    for (const PartSolid& q : geo_.parts)
      if (q.node == j.owner) p = &q;
    const Drive* d = nullptr;
    for (const Drive& x : geo_.drives)
      if (x.built && x.part == j.owner) d = &x;
    if (!p || !d || p->slabs.empty()) return;
    const GeometryOptions& g = o_.geometry;
    const double r = g.axle_mm / 2.0, c = g.clearance_mm;
    const Vec2 at = apply(inverse(p->rest_mm), j.world_mm);
    auto part_covers = [&](double z, double radius) {
      const Slab* s = slab_at(p->slabs, z);
      return s && covers(section(*s, z), at, radius);
    };
    const double zw = d->top_wall_z1_mm - 0.5 * g.thickness_mm;  // the top wall's middle
    const double own0 = level_bottom_mm(p->lo, g), own1 = level_top_mm(p->hi, g);
    const double rim = d->head_z0_mm + (d->head_radius_mm - r) + 1e-3;  // just above the head's cone
    h.axle = part_covers(zw, 0.95 * r);
    h.attached = h.axle && part_covers(own1 + 1e-3, 0.95 * r) && part_covers(d->head_z0_mm - 1e-3, 0.95 * r) &&
                 part_covers(rim, 0.95 * d->head_radius_mm) &&
                 (d->shaft_z0_mm >= own0 || (part_covers(d->shaft_z0_mm + 1e-3, 0.95 * r) && part_covers(own0 - 1e-3, 0.95 * r)));
    const Slab* wall = chassis_ && chassis_->present ? slab_at(chassis_->slabs, zw) : nullptr;
    h.hole_clear = wall && clear_of(section(*wall, zw), j.world_mm, r + 0.9 * c);
    const double inner = r + c + 0.05, outer = inner + 0.3;  // just outside the bearing hole
    if (wall) {
      // Below the wall, the body's top at the part's own top: its rigid partners (a cam fused
      // onto a driven gear's hub) hold the shaft as the part does.
      std::vector<Region> body_top;
      for (const auto& [body, parts] : body_groups())
        if (std::find(parts.begin(), parts.end(), p) != parts.end())
          for (const PartSolid* q : parts)
            if (const Slab* s = slab_at(q->slabs, own1 - 1e-3)) body_top.push_back(transformed(section(*s, own1 - 1e-3), q->rest_mm));
      const Slab* head = slab_at(p->slabs, rim);
      h.held = !body_top.empty() && head && covers_ring(section(*wall, zw), j.world_mm, inner, outer) &&
               covers_ring(union_of(body_top), j.world_mm, inner, outer) &&
               covers_ring(transformed(section(*head, rim), p->rest_mm), j.world_mm, inner, outer);
    }
    if (!h.held) ++v_.unheld_axles;
    if (!h.ok()) {
      ++v_.bad_hinges;
      v_.failures.push_back(fmt::format(
          "the drive of {}: {}{}{}{}", node_name(j.owner), h.axle ? "" : "its shaft does not pass through the top wall; ",
          h.attached ? "" : "its shaft is not one solid from the part to the knob; ",
          h.hole_clear ? "" : "the top wall's bearing hole does not leave the clearance; ",
          h.held ? "" : "the top wall does not hold it between the part and the knob"));
    }
    v_.hinges.push_back(h);
  }

  // Faces of p's mesh within reach of the joint's axle and strictly inside its depth range
  // (the axle's end and the matching hole): none may look down more than 45° from vertical.
  void overhangs(const PartSolid& p, const BuiltJoint& j, HingeCheck& h, bool is_owner) const {
    const double reach = o_.geometry.axle_mm / 2.0 + 1.0 + 1.5 * o_.geometry.clearance_mm + 0.05;
    const Vec2 c = apply(inverse(p.rest_mm), j.world_mm);
    for (const auto& t : p.mesh.triangles) {
      const Vec3& a = p.mesh.vertices[static_cast<std::size_t>(t[0])];
      const Vec3& e = p.mesh.vertices[static_cast<std::size_t>(t[1])];
      const Vec3& f = p.mesh.vertices[static_cast<std::size_t>(t[2])];
      const Vec3 m{(a.x + e.x + f.x) / 3, (a.y + e.y + f.y) / 3, (a.z + e.z + f.z) / 3};
      if (std::hypot(m.x - c.x, m.y - c.y) > reach || m.z <= j.z0_mm + 1e-6 || m.z >= j.z1_mm - 1e-6) continue;
      const Vec3 u{e.x - a.x, e.y - a.y, e.z - a.z}, v{f.x - a.x, f.y - a.y, f.z - a.z};
      const Vec3 n{u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
      const double len = std::hypot(n.x, n.y, n.z);
      if (len <= 0.0) continue;
      // The part's own bottom face rests over the gap below, as every part above the bed does
      // (a pin pointing up starts below the part above it): not a feature of the joint.
      if (n.z / len < -0.999 && std::abs(m.z - level_bottom_mm(p.lo, o_.geometry)) < 1e-6) continue;
      ++h.joint_faces;
      if (n.z / len < -std::sqrt(0.5) - 1e-6) ++h.steep_faces;
      // The axle's head, a frustum widest at its far end: faces of the owner below its own
      // levels looking up and out at 45° (within 5°), under the matching conical ceiling of the
      // part below; or above them looking down and out, over the conical floor of the part above.
      const double up = std::abs(n.z / len);
      if (is_owner && up > std::cos(50.0 * std::numbers::pi / 180.0) && up < std::cos(40.0 * std::numbers::pi / 180.0) &&
          ((n.z > 0.0 && m.z < level_bottom_mm(p.lo, o_.geometry)) || (n.z < 0.0 && m.z > level_top_mm(p.hi, o_.geometry))))
        ++h.cone_faces;
    }
  }

  // The parts with a mesh, grouped by rigid body (a part of the background alone).
  std::map<std::int64_t, std::vector<const PartSolid*>> body_groups() const {
    std::map<std::int64_t, std::vector<const PartSolid*>> groups;
    for (const PartSolid& p : geo_.parts) {
      if (p.mesh.triangles.empty()) continue;
      auto g = std::find_if(scene_.geoms.begin(), scene_.geoms.end(), [&](const Geom& x) { return x.id == p.node; });
      const std::int64_t body = g == scene_.geoms.end() || g->body <= 0 ? -static_cast<std::int64_t>(p.node) : g->body;
      groups[body].push_back(&p);
    }
    return groups;
  }

  // No wall, tooth or spike thinner than --min-wall-mm: each part's sections at the bottom
  // and top of every slab, with its rigid partners' sections at that height (a sliver fused
  // to a partner is not a feature), placed as assembled.
  void features() {
    const double w = o_.geometry.min_wall_mm;
    if (!(w > 0.0)) return;
    const double cap = 2.0 * w, min_area = 3.0 * 0.25 * w * w;
    auto section = [](const PartSolid& p, double z) -> const Region* {
      for (const Slab& s : p.slabs)
        if (z >= s.z0_mm - 1e-9 && z <= s.z1_mm + 1e-9) return z - s.z0_mm < s.z1_mm - z ? &s.bottom : &s.top;
      return nullptr;
    };
    for (const auto& [body, parts] : body_groups()) {
      for (const PartSolid* p : parts) {
        PartFeature f{p->node, cap, 0.0};
        std::vector<Region> seen;  // sections already measured (slabs repeat: a prism's top is its bottom)
        for (const Slab& s : p->slabs) {
          const double eps = std::min(1e-3, 0.25 * (s.z1_mm - s.z0_mm));
          for (const double z : {s.z0_mm + eps, s.z1_mm - eps}) {
            std::vector<Region> at;
            for (const PartSolid* q : parts)
              if (const Region* r = section(*q, z)) at.push_back(transformed(*r, q->rest_mm));
            Region whole = at.size() == 1 ? std::move(at.front()) : union_of(at);
            if (std::find(seen.begin(), seen.end(), whole) != seen.end()) continue;
            seen.push_back(whole);
            if (!has_feature_thinner_than(whole, f.thinnest_mm, min_area)) continue;
            f.thinnest_mm = thinnest_feature(whole, f.thinnest_mm, min_area);
            f.z_mm = z;
          }
        }
        v_.features.push_back(f);
        if (f.thinnest_mm < w - o_.feature_tolerance_mm) {
          ++v_.thin_features;
          v_.failures.push_back(fmt::format("{} has a feature {:.2f} mm thin at z = {:.2f} mm, thinner than --min-wall-mm "
                                            "{:.2f}: a wall, tooth or spike that thin may not print",
                                            node_name(p->node), f.thinnest_mm, f.z_mm, w));
        }
      }
    }
    for (const PartFeature& f : v_.features)
      v_.thinnest_feature_mm = std::min(v_.thinnest_feature_mm.value_or(cap), f.thinnest_mm);
  }

  // Every rigid body prints as one connected solid: the pieces of every slab of its parts
  // (placed as assembled), joined where one slab sits on the next with common area, and
  // across parts where two pieces at a common height overlap or touch face to face.
  void bodies_whole() {
    for (const auto& [body, parts] : body_groups()) {
      const std::vector<BodyPiece> pieces = body_pieces(parts);
      BodyCheck check;
      for (const PartSolid* p : parts) check.parts.push_back(p->node);
      std::sort(check.parts.begin(), check.parts.end());
      std::map<std::size_t, std::vector<std::size_t>> comps;
      for (std::size_t k = 0; k < pieces.size(); ++k) comps[pieces[k].component].push_back(k);
      check.pieces = static_cast<int>(comps.size());
      if (check.pieces > 1) {
        ++v_.bodies_in_pieces;
        for (const auto& [r, members] : comps) {
          double z0 = 1e300, z1 = -1e300;
          std::set<NodeId> names;
          for (const std::size_t k : members) {
            z0 = std::min(z0, pieces[k].z0_mm), z1 = std::max(z1, pieces[k].z1_mm);
            names.insert(parts[pieces[k].part]->node);
          }
          std::string n;
          for (const NodeId x : names) {
            if (!n.empty()) n += '+';
            n += node_name(x);
          }
          check.piece_names.push_back(fmt::format("{} (z {:.2f}–{:.2f} mm)", n, z0, z1));
        }
        std::string who, what;
        for (const NodeId x : check.parts) {
          if (!who.empty()) who += ", ";
          who += node_name(x);
        }
        for (const std::string& n : check.piece_names) {
          if (!what.empty()) what += "; ";
          what += n;
        }
        v_.failures.push_back(fmt::format("{} would print in {} pieces that do not touch: {}",
                                          check.parts.size() > 1 ? "the rigid body of " + who : who, check.pieces, what));
      }
      v_.bodies.push_back(std::move(check));
    }
  }

  void printability() {
    Box2 all;
    auto grow = [&](const Box2& b) {
      if (b.empty()) return;
      all.min = {std::min(all.min.x, b.min.x), std::min(all.min.y, b.min.y)};
      all.max = {std::max(all.max.x, b.max.x), std::max(all.max.y, b.max.y)};
    };
    for (const Body& b : bodies_)
      for (const Slab& s : *b.slabs) grow(bounds(transformed(s.bottom, b.pose(0))));
    v_.footprint_mm = {all.width(), all.height()};
    v_.fits_bed = all.width() <= o_.bed_x_mm && all.height() <= o_.bed_y_mm;
    if (!v_.fits_bed)
      v_.failures.push_back(fmt::format("the assembly is {:.0f} x {:.0f} mm: it does not fit the {:.0f} x {:.0f} mm bed",
                                        all.width(), all.height(), o_.bed_x_mm, o_.bed_y_mm));
    for (const PartSolid& p : geo_.parts)
      for (const std::string& why : p.problems) v_.failures.push_back(fmt::format("{}: {}", p.name, why));
  }

  const Scene& scene_;
  const Trajectory& traj_;
  const Observations& obs_;
  const Geometry& geo_;
  const Chassis* chassis_;
  const VerifyOptions& o_;
  std::vector<Body> bodies_;
  std::map<std::pair<NodeId, NodeId>, std::vector<std::pair<Vec2, Vec2>>> hinge_anchors_;
  Verification v_;
};

}  // namespace

double region_distance(const Region& a, const Region& b) {
  EdgeGrid g(a);
  return g.distance(b, std::numeric_limits<double>::infinity() / 4);
}

Result<Verification> verify(const Scene& scene, const Trajectory& trajectory, const Observations& observations,
                            const Geometry& geometry, const Chassis* chassis, const VerifyOptions& options) {
  if (trajectory.frames.empty()) return make_error(ErrorCode::Internal, "the trajectory has no frame");
  Verifier v(scene, trajectory, observations, geometry, chassis, options);
  Verification out = v.run();
  if (options.deadline.expired()) return make_error(ErrorCode::TimeLimit, "the verification was interrupted");
  return out;
}

}  // namespace mechfab
