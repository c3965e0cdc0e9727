// The chassis stage (paper §6). Steps:
//  1. the world sweep of every part (its footprint over all frames, dilated by the
//     clearance plus the sampling step, as in the geometry stage) with its depth range;
//  2. the design domain: everything the mechanism reaches plus a margin, as a grid;
//  3. supports on the base (background geoms not joined to moving parts) or, without one,
//     the bottom edge; solid rings around the background axles and on the base;
//  4. loads: the reaction of every background joint at every recorded frame, reversed
//     (what the mechanism does to the chassis), spread on the element's nodes;
//  5. topology optimisation with the area search (src/chassis/topopt.cpp);
//  6. the shape: 3x3 box smoothing, marching squares at iso, union with the passive solids;
//  7. the solid: that outline as a wall below the lowest and above the highest level,
//     joined through the levels by the base block and by posts where no part ever passes,
//     and by the background axles, which stop where another part's path crosses them.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mechfab/chassis.hpp"
#include "mechfab/parallel.hpp"
#include "mechfab/polygon.hpp"
#include "mechfab/topopt.hpp"

namespace mechfab {
namespace {

constexpr double kArcTol = 0.01;

struct PartSweep {
  NodeId node = 0;
  double z0 = 0.0, z1 = 0.0;  // depth range grown by the spacing
  Region sweep;               // world, dilated
};

// The union of `shape` (in the part frame) over the motion, world frame, dilated so that it
// covers the continuous motion with the clearance (see part_solids.cpp).
// Unioned in batches, with the deadline checked between them: one part's sweep over many
// frames is seconds of Clipper work. nullopt once the deadline has passed.
// A part that turns about a point fixed in the world (its background pivot, `local` in its
// frame) through at least a full turn (or on round, period after period) sweeps, exactly, the annulus between the nearest and
// the farthest point of `shape` from that point: no placements to union (a gear on its axle
// took seconds of Clipper work for what is a disc). Dilated like the sampled sweep, and by
// the pivot's drift in the simulation (at most kDrift, else nullopt), polygons drawn so that
// the annulus lies inside them. nullopt when the motion is not such a turn.
}  // namespace

std::optional<Region> turning_sweep(const Region& shape, const Trajectory& traj, std::size_t index,
                                    const GeometryOptions& o, Vec2 local) {
  constexpr double kDrift = 0.05;  // mm
  constexpr int kSegments = 128;
  if (traj.frames.empty() || shape.empty()) return std::nullopt;
  const Pose2 first = scaled(traj.frames.front().poses[index], o.scale_mm_per_m);
  const Vec2 w0 = apply(first, local);
  double turned = 0.0, lo = 0.0, hi = 0.0, previous = first.angle_rad, at_period = 0.0;
  bool period_seen = false;
  for (const Frame& f : traj.frames) {
    const Pose2 p = scaled(f.poses[index], o.scale_mm_per_m);
    const Vec2 w = apply(p, local);
    if (std::hypot(w.x - w0.x, w.y - w0.y) > kDrift) return std::nullopt;
    turned += wrapped_angle_rad(p.angle_rad - previous);
    previous = p.angle_rad;
    lo = std::min(lo, turned);
    hi = std::max(hi, turned);
    if (!period_seen && f.time_s >= traj.period_start_s - 1e-9) {
      period_seen = true;
      at_period = turned;
    }
  }
  // A periodic motion repeats for as long as the mechanism runs: a part whose period brings
  // it back turned by a whole number of turns (not zero) goes on round, whatever the few
  // hundredths of a radian that the period match leaves short of the turn.
  const bool goes_round = traj.period_found && period_seen && std::fabs(turned - at_period) >= std::numbers::pi;
  if (hi - lo < 2.0 * std::numbers::pi && !goes_round) return std::nullopt;
  const double near = distance_to_region(local, shape);
  double far = 0.0;
  for (const Loop& l : shape)
    for (const Vec2& a : l) far = std::max(far, std::hypot(a.x - local.x, a.y - local.y));
  const double grow = o.clearance_mm + sweep_allowance_mm(o) + kDrift;
  Region out{circle(w0, (far + grow) / std::cos(std::numbers::pi / kSegments), kSegments)};  // circumscribed
  if (near - grow > 1e-3) out.push_back(circle(w0, near - grow, kSegments, Turn::Cw));       // inscribed
  return out;
}

namespace {

std::optional<Region> world_sweep(const Region& shape, const Trajectory& traj, std::size_t index, const GeometryOptions& o,
                                  const Deadline& deadline, std::optional<Vec2> pivot = std::nullopt) {
  if (pivot)
    if (auto turned = turning_sweep(shape, traj, index, o, *pivot)) return turned;
  const double step = o.sweep_step_mm, near = 0.5 * step;
  const double rm = std::max(1.0, radius_of(shape));
  std::vector<Region> placed;
  std::vector<Pose2> kept;
  Pose2 last;
  bool have = false;
  for (std::size_t f = 0; f < traj.frames.size(); ++f) {
    const Pose2 p = scaled(traj.frames[f].poses[index], o.scale_mm_per_m);
    auto metric = [&](const Pose2& a, const Pose2& b) {
      return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m) +
             std::fabs(wrapped_angle_rad(a.angle_rad - b.angle_rad)) * rm;
    };
    if (have && f + 1 < traj.frames.size() && metric(p, last) < step) continue;
    last = p;
    have = true;
    // A repeat: the frames after it are measured from the kept placement it repeats.
    if (auto q = std::find_if(kept.begin(), kept.end(), [&](const Pose2& k) { return metric(p, k) < near; });
        q != kept.end()) {
      last = *q;
      continue;
    }
    kept.push_back(p);
    placed.push_back(transformed(shape, p));
  }
  constexpr std::size_t kBatch = 64;
  std::vector<Region> batches;
  for (std::size_t b = 0; b < placed.size(); b += kBatch) {
    if (deadline.expired()) return std::nullopt;
    const auto end = placed.begin() + static_cast<std::ptrdiff_t>(std::min(placed.size(), b + kBatch));
    batches.push_back(union_of(std::vector<Region>(placed.begin() + static_cast<std::ptrdiff_t>(b), end)));
  }
  if (deadline.expired()) return std::nullopt;
  return cleaned(offset(cleaned(union_of(batches), 1e-3), o.clearance_mm + sweep_allowance_mm(o), kArcTol), 1e-3);
}

// Marching squares on node values (the inside is value >= iso), as the union of each
// cell's inside polygon: corners inside and the crossings on its edges, in order.
Region iso_region(const std::vector<double>& node_value, int nx, int ny, double h, Vec2 origin, double iso) {
  std::vector<Region> cells;
  auto at = [&](int i, int j) { return node_value[static_cast<std::size_t>(j * (nx + 1) + i)]; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int ci[4] = {i, i + 1, i + 1, i}, cj[4] = {j, j, j + 1, j + 1};
      double v[4];
      int inside = 0;
      for (int k = 0; k < 4; ++k) inside += (v[k] = at(ci[k], cj[k])) >= iso;
      if (inside == 0) continue;
      Loop l;
      for (int k = 0; k < 4; ++k) {
        const int n = (k + 1) % 4;
        const Vec2 a{origin.x + ci[k] * h, origin.y + cj[k] * h}, b{origin.x + ci[n] * h, origin.y + cj[n] * h};
        if (v[k] >= iso) l.push_back(a);
        if ((v[k] >= iso) != (v[n] >= iso)) {
          const double t = (iso - v[k]) / (v[n] - v[k]);
          l.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
        }
      }
      if (l.size() >= 3) cells.push_back({l});
    }
  return cleaned(union_of(cells), 0.02);
}

class Builder {
 public:
  Builder(const Scene& scene, const Trajectory& traj, const Observations& obs, const Layout& layout,
          const Geometry& geo, const ChassisOptions& opt)
      : scene_(scene), traj_(traj), obs_(obs), layout_(layout), geo_(geo), o_(opt), g_(opt.geometry) {}

  Result<Chassis> run() {
    Chassis c;
    auto civ = layout_.intervals.find(kChassisNode);
    std::map<GeomId, std::size_t> at;
    for (std::size_t k = 0; k < traj_.geoms.size(); ++k) at[traj_.geoms[k]] = k;
    // Background axles: hinges between a part and the background.
    std::set<NodeId> parts(obs_.parts.begin(), obs_.parts.end());
    for (std::size_t h = 0; h < scene_.hinges.size(); ++h) {
      const Hinge& hg = scene_.hinges[h];
      const bool b0 = is_background(scene_, hg.geom0), b1 = is_background(scene_, hg.geom1);
      if (b0 == b1) continue;
      const GeomId p = b0 ? hg.geom1 : hg.geom0;
      if (!parts.count(p)) continue;
      const Pose2 rest = scaled(traj_.frames[0].poses[at.at(p)], g_.scale_mm_per_m);
      const Vec2 local = b0 ? hg.anchor1_m : hg.anchor0_m;
      c.axles.push_back({p, apply(rest, {local.x * g_.scale_mm_per_m, local.y * g_.scale_mm_per_m}), {}, {}, {}});
    }
    // Parts the geometry put on a background pivot's axle (a second arm hinged on the first
    // arm's pivot) turn on the chassis there too.
    for (const BuiltJoint& j : geo_.joints) {
      if (j.kind != JointKind::Background) continue;
      const bool known = std::any_of(c.axles.begin(), c.axles.end(), [&](const ChassisAxle& a) {
        return a.part == j.other && std::hypot(a.world_mm.x - j.world_mm.x, a.world_mm.y - j.world_mm.y) < 1e-3;
      });
      if (!known) c.axles.push_back({j.other, j.world_mm, {}, {}, {}});
    }
    // A drive: the part's own shaft turns in the walls there (bearing holes, no axle).
    for (ChassisAxle& a : c.axles)
      for (const Drive& d : geo_.drives)
        if (d.built && std::hypot(a.world_mm.x - d.world_mm.x, a.world_mm.y - d.world_mm.y) <= 0.25 * g_.axle_mm)
          a.driven = true;  // the part's, or one turning on the same axle (it rides on the shaft)
    if (c.axles.empty() || civ == layout_.intervals.end()) {
      c.absent_reason = "nothing is joined to the background: the mechanism has no chassis (it is a free assembly)";
      return c;
    }
    c.present = true;
    c.lo = civ->second.l;
    c.hi = civ->second.h;
    using M = MotorMountSize;
    for (const Drive& d : geo_.drives)
      if (d.built && d.kind == DriveKind::Socket) {
        const Vec2 a = d.world_mm;
        const double shelf = d.head_z1_mm + M::face_gap_mm;
        c.mounts.push_back({d.part, a, level_top_mm(c.hi, g_), shelf, shelf + M::pocket_depth_mm,
                            Region{Loop{{a.x - M::half_x_mm, a.y - M::half_y_mm},
                                        {a.x + M::half_x_mm, a.y - M::half_y_mm},
                                        {a.x + M::half_x_mm, a.y + M::half_y_mm},
                                        {a.x - M::half_x_mm, a.y + M::half_y_mm}}}});
      }
    // 1. Sweeps of every part, world frame; --time-limit-s checked per part (a scene of
    // 1000 parts spends most of a minute here before the optimisation checks it). Planned
    // part by part, swept on the machine's cores, kept in the plan's order.
    struct Job {
      const PartSolid* part = nullptr;
      double z0 = 0.0, z1 = 0.0;
      Region shape;  // in the part's frame (or, when `ready`, the world region itself)
      std::optional<Vec2> pivot;
      bool fin = false, ready = false;
    };
    std::vector<Job> jobs;
    for (const PartSolid& p : geo_.parts) {
      if (o_.deadline.expired())
        return make_error(ErrorCode::TimeLimit, fmt::format("stopped before the sweep of {} (part {} of {})",
                                                            node_name(p.node), &p - geo_.parts.data() + 1,
                                                            geo_.parts.size()));
      if (p.mesh.triangles.empty()) continue;
      // Its own levels and, apart, what reaches below them (an axle going down through the
      // parts under it) and above them (a drive's shaft up through the top wall): a thin
      // axle must not stand for the whole part at those heights. What stands above the
      // chassis (a drive's knob) cuts nothing of it.
      const double own0 = level_bottom_mm(p.lo, g_), own1 = level_top_mm(p.hi, g_), top = level_top_mm(c.hi, g_);
      // Its background pivot, if any (in its frame): a full turn about it sweeps an annulus.
      std::optional<Vec2> pivot;
      for (const ChassisAxle& a : c.axles)
        if (a.part == p.node && !pivot) pivot = apply(inverse(p.rest_mm), a.world_mm);
      for (const int band : {0, -1, 1}) {
        std::vector<Region> footprint;
        double z0 = 1e300, z1 = -1e300;
        for (const Slab& s : p.slabs) {
          const double zm = 0.5 * (s.z0_mm + s.z1_mm);
          const int where = zm < own0 ? -1 : zm > own1 ? 1 : 0;
          if (where != band || s.z0_mm >= top - 1e-9) continue;  // what starts above the chassis cuts none of it
          footprint.push_back(s.bottom);
          footprint.push_back(s.top);
          z0 = std::min(z0, s.z0_mm);
          z1 = std::max(z1, s.z1_mm);
        }
        if (footprint.empty()) continue;
        // A drive's shaft turns on its own axis: the walls' bearing holes are its disc with
        // the clearance, as a hinge's hole is (the sweep's sampling allowance would only add play).
        const auto drive = std::find_if(geo_.drives.begin(), geo_.drives.end(),
                                        [&](const Drive& d) { return d.built && d.part == p.node; });
        if (band != 0 && drive != geo_.drives.end()) {
          const Region shaft{circle(apply(inverse(p.rest_mm), drive->world_mm), 0.5 * g_.axle_mm + 1e-3)};
          const Region rest = difference(union_of(footprint), shaft);
          jobs.push_back({&p, z0 - g_.spacing_mm, z1 + g_.spacing_mm,
                          Region{circle(drive->world_mm, 0.5 * g_.axle_mm + g_.clearance_mm, 64)}, std::nullopt, false,
                          true});
          if (region_area(rest) < 1e-6) continue;
          footprint = {rest};
        }
        jobs.push_back({&p, z0 - g_.spacing_mm, z1 + g_.spacing_mm, union_of(footprint), pivot, false, false});
      }
      if (p.has_fins)
        jobs.push_back({&p, p.fin_z0_mm - g_.spacing_mm, p.fin_z1_mm + g_.spacing_mm, p.fin, pivot, true, false});
    }
    std::vector<std::optional<Region>> swept(jobs.size());
    std::atomic<std::size_t> done{0};
    auto one = [&](std::size_t k) -> Result<void> {
      const Job& j = jobs[k];
      swept[k] = j.ready ? std::optional(j.shape)
                         : world_sweep(j.shape, traj_, at.at(j.part->node), g_, o_.deadline, j.pivot);
      if (!swept[k]) return stopped_in(*j.part);
      o_.progress.raise(0.5 * static_cast<double>(++done) / static_cast<double>(jobs.size()));
      return {};
    };
    if (auto r = parallel_for(jobs.size(), g_.threads, one); !r) return std::unexpected(r.error());
    for (std::size_t k = 0; k < jobs.size(); ++k)
      (jobs[k].fin ? fins_ : sweeps_).push_back({jobs[k].part->node, jobs[k].z0, jobs[k].z1, std::move(*swept[k])});
    // The background geoms (glued to the background, not turning on anything): the base
    // block, and the rails, stops and cylinders that moving parts push on. The loaded ones
    // carry forces; the others hold the chassis (the supports of the optimisation).
    std::set<GeomId> loaded;
    for (const Frame& f : traj_.frames)
      for (const ContactLoad& l : f.contact_loads)
        if (l.force_n.x != 0.0 || l.force_n.y != 0.0) loaded.insert(l.background);
    for (const Hinge& hg : scene_.hinges)
      for (const GeomId id : {hg.geom0, hg.geom1})
        if (id != 0 && is_background(scene_, id)) loaded.insert(id);
    std::vector<Region> base;
    for (const Geom& g : scene_.geoms)
      if (g.body == 0 && !std::count(scene_.excluded.begin(), scene_.excluded.end(), g.id)) {
        base.push_back(transformed(scaled_outline(g, g_.scale_mm_per_m),
                                   Pose2{g.pos_m.x * g_.scale_mm_per_m, g.pos_m.y * g_.scale_mm_per_m, g.angle_rad}));
        background_.push_back({g.id, base.back(), loaded.count(g.id) > 0});
      }
    c.base_mm = union_of(base);
    c.base_from_scene = !c.base_mm.empty();
    // 2. Domain.
    Box2 box = bounds(c.base_mm);
    auto grow = [&](const Box2& b) {
      if (b.empty()) return;
      box.min = {std::min(box.min.x, b.min.x), std::min(box.min.y, b.min.y)};
      box.max = {std::max(box.max.x, b.max.x), std::max(box.max.y, b.max.y)};
    };
    for (const PartSweep& s : sweeps_) grow(bounds(s.sweep));
    for (const ChassisAxle& a : c.axles) grow({a.world_mm, a.world_mm});
    for (const MotorMount& mt : c.mounts) grow(bounds(mt.footprint_mm));
    const double m = o_.margin_mm;
    box.min = {box.min.x - m, box.min.y - m};
    box.max = {box.max.x + m, box.max.y + m};
    c.res_mm = o_.res_mm;
    while ((box.width() / c.res_mm) * (box.height() / c.res_mm) > o_.max_elements) c.res_mm *= 1.25;
    if (c.res_mm != o_.res_mm)
      c.warnings.push_back(fmt::format("the chassis grid was coarsened from {:.2f} to {:.2f} mm per element (at most "
                                       "{} elements)",
                                       o_.res_mm, c.res_mm, o_.max_elements));
    c.nx = std::max(2, static_cast<int>(std::ceil(box.width() / c.res_mm)));
    c.ny = std::max(2, static_cast<int>(std::ceil(box.height() / c.res_mm)));
    c.origin_mm = box.min;
    o_.progress.set(0.5);
    if (auto r = optimize(c); !r) return std::unexpected(r.error());
    o_.progress.set(0.9);
    shape(c);
    solid(c);
    auto mesh = mesh_and_measure(c.slabs);
    if (!mesh) return std::unexpected(mesh.error());
    c.mesh = std::move(mesh->mesh);
    c.volume_mm3 = mesh->volume_mm3;
    c.closed_manifold = mesh->closed_manifold;
    c.components = mesh->components;
    if (!c.closed_manifold) c.problems.push_back("the chassis mesh is not a closed 2-manifold");
    if (c.components != 1) c.problems.push_back(pieces_problem(c));  // and c.cut_off_by
    return c;
  }

 private:
  Vec2 element_center(const Chassis& c, int i, int j) const {
    return {c.origin_mm.x + (i + 0.5) * c.res_mm, c.origin_mm.y + (j + 0.5) * c.res_mm};
  }

  std::unexpected<Error> stopped_in(const PartSolid& p) const {
    return make_error(ErrorCode::TimeLimit, fmt::format("stopped in the sweep of {} (part {} of {})", node_name(p.node),
                                                        &p - geo_.parts.data() + 1, geo_.parts.size()));
  }

  // "The chassis is in N pieces", with what is on the pieces that do not hold the base (the
  // largest piece when there is no base): the background geoms and axles a maker can move.
  // Fills c.cut_off_by: the parts whose sweeps, at the heights of a loose piece's slabs, meet
  // the piece (its wall regions there, grown a little): the paths that cut it off.
  std::string pieces_problem(Chassis& c) const {
    const std::vector<Mesh> shells = mesh_shells(c.mesh);
    auto touches = [](const Mesh& shell, const Region& r) {
      std::vector<char> used(shell.vertices.size(), 0);
      for (const auto& t : shell.triangles)
        for (const int v : t) used[static_cast<std::size_t>(v)] = 1;
      for (std::size_t v = 0; v < used.size(); ++v)
        if (used[v] && inside_region({shell.vertices[v].x, shell.vertices[v].y}, r)) return true;
      return false;
    };
    std::vector<std::vector<std::string>> held(shells.size());
    std::size_t main = 0;
    double main_volume = -1;
    bool main_has_base = false;
    for (std::size_t k = 0; k < shells.size(); ++k) {
      bool base = false;
      for (const BackgroundGeom& b : background_)
        if (touches(shells[k], offset(b.outline, 0.05, kArcTol))) {
          held[k].push_back(fmt::format("geom {}", b.id));
          base = base || !b.loaded;
        }
      for (const ChassisAxle& a : c.axles)
        if (touches(shells[k], {circle(a.world_mm, g_.axle_mm / 2.0 + o_.ring_mm + 0.05)}))
          held[k].push_back(fmt::format("the axle of {}", node_name(a.part)));
      const double v = mesh_volume(shells[k]);
      if ((base && !main_has_base) || (base == main_has_base && v > main_volume)) main = k, main_volume = v, main_has_base = base;
    }
    std::vector<std::string> loose;
    std::set<NodeId> cutters;
    for (std::size_t k = 0; k < shells.size(); ++k) {
      if (k == main) continue;
      loose.insert(loose.end(), held[k].begin(), held[k].end());
      double z0 = 1e300, z1 = -1e300;
      for (const Vec3& v : shells[k].vertices) z0 = std::min(z0, v.z), z1 = std::max(z1, v.z);
      for (const Slab& slab : c.slabs) {
        if (slab.z1_mm <= z0 + 1e-9 || slab.z0_mm >= z1 - 1e-9) continue;
        for (const Region& piece : region_pieces(slab.bottom)) {
          if (!touches(shells[k], offset(piece, 0.05, kArcTol))) continue;
          const Region near = offset(piece, 0.3, kArcTol);
          for (const std::vector<PartSweep>* set : {&sweeps_, &fins_})
            for (const PartSweep& sw : *set)
              if (sw.z0 < slab.z1_mm && sw.z1 > slab.z0_mm && region_area(intersection(near, sw.sweep)) > 1e-6)
                cutters.insert(sw.node);
        }
      }
    }
    c.cut_off_by.assign(cutters.begin(), cutters.end());
    std::string text = fmt::format("the chassis is in {} pieces", shells.size());
    if (!loose.empty())
      text += fmt::format(": {} {} not joined to the {} (the paths of the moving parts cut the walls between them; "
                          "move {} or let the parts pass on other levels)",
                          fmt::join(loose, ", "), loose.size() == 1 ? "is" : "are",
                          main_has_base ? "piece that holds the base" : "largest piece", loose.size() == 1 ? "it" : "them");
    return text;
  }

  // A point force on the chassis, bilinearly on the nodes of the element under it.
  static void spread(const Chassis& c, Vec2 w, double fx, double fy, std::vector<std::pair<int, double>>& load) {
    const int nx = c.nx, ny = c.ny;
    const double u = (w.x - c.origin_mm.x) / c.res_mm, v = (w.y - c.origin_mm.y) / c.res_mm;
    const int i = std::clamp(static_cast<int>(std::floor(u)), 0, nx - 1);
    const int j = std::clamp(static_cast<int>(std::floor(v)), 0, ny - 1);
    const double s = std::clamp(u - i, 0.0, 1.0), t = std::clamp(v - j, 0.0, 1.0);
    const int nodes[4] = {j * (nx + 1) + i, j * (nx + 1) + i + 1, (j + 1) * (nx + 1) + i + 1, (j + 1) * (nx + 1) + i};
    const double wts[4] = {(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t};
    for (int k = 0; k < 4; ++k) {
      if (wts[k] == 0.0) continue;
      load.push_back({2 * nodes[k], wts[k] * fx});
      load.push_back({2 * nodes[k] + 1, wts[k] * fy});
    }
  }

  Result<void> optimize(Chassis& c) {
    const auto t0 = std::chrono::steady_clock::now();
    const int nx = c.nx, ny = c.ny;
    TopOptProblem p;
    p.nx = nx;
    p.ny = ny;
    p.h_mm = c.res_mm;
    p.thickness_mm = g_.thickness_mm;
    p.deadline = o_.deadline;  // --time-limit-s: checked every iteration
    p.passive.assign(static_cast<std::size_t>(nx * ny), 0);
    c.passive.assign(static_cast<std::size_t>(nx * ny), 0);
    const double ring = g_.axle_mm / 2.0 + o_.ring_mm;
    std::vector<std::vector<int>> groups(c.axles.size());
    std::vector<std::vector<int>> geom_elements(background_.size());
    std::vector<int> support_elements;
    const bool any_unloaded = std::any_of(background_.begin(), background_.end(), [](const auto& b) { return !b.loaded; });
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Vec2 q = element_center(c, i, j);
        const int e = j * nx + i;
        for (std::size_t a = 0; a < c.axles.size(); ++a) {
          bool solid = std::hypot(q.x - c.axles[a].world_mm.x, q.y - c.axles[a].world_mm.y) <= ring + 0.5 * c.res_mm;
          // A motor mount stands on the top wall over its whole footprint.
          for (const MotorMount& mt : c.mounts)
            if (c.axles[a].part == mt.part &&
                std::fabs(q.x - mt.world_mm.x) <= MotorMountSize::half_x_mm + 0.5 * c.res_mm &&
                std::fabs(q.y - mt.world_mm.y) <= MotorMountSize::half_y_mm + 0.5 * c.res_mm)
              solid = true;
          if (solid) {
            p.passive[static_cast<std::size_t>(e)] = 1;
            groups[a].push_back(e);
          }
        }
        if (!c.base_mm.empty() && inside_region(q, c.base_mm)) {
          p.passive[static_cast<std::size_t>(e)] = 1;
          bool support = false;
          for (std::size_t b = 0; b < background_.size(); ++b)
            if (inside_region(q, background_[b].outline)) {
              geom_elements[b].push_back(e);
              support = support || !background_[b].loaded || !any_unloaded;
            }
          if (support) support_elements.push_back(e);
        }
      }
    // Where parts pass at both walls' levels neither wall keeps material: those elements are
    // void, so that the optimisation routes the chassis around them (a member through them
    // would be cut at both walls, and the chassis would print in pieces).
    {
      auto cut_at = [&](int level) {
        const double zm = 0.5 * (level_bottom_mm(level, g_) + level_top_mm(level, g_));
        std::vector<Region> cut;
        for (const auto* list : {&sweeps_, &fins_})
          for (const PartSweep& sw : *list)
            if (zm > sw.z0 && zm < sw.z1) cut.push_back(sw.sweep);
        return union_of(cut);
      };
      const Region both = intersection(cut_at(c.lo), cut_at(c.hi));
      if (!both.empty()) {
        const Box2 bb = bounds(both);
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) {
            const int e = j * nx + i;
            const Vec2 q = element_center(c, i, j);
            if (p.passive[static_cast<std::size_t>(e)] != kDesignElement || q.x < bb.min.x || q.x > bb.max.x ||
                q.y < bb.min.y || q.y > bb.max.y)
              continue;
            if (inside_region(q, both)) p.passive[static_cast<std::size_t>(e)] = kVoidElement;
          }
      }
    }
    // A background geom thinner than an element still has to be joined: the element under
    // its first vertex stands for it.
    for (std::size_t b = 0; b < background_.size(); ++b)
      if (geom_elements[b].empty() && !background_[b].outline.empty() && !background_[b].outline.front().empty()) {
        const Vec2 q = background_[b].outline.front().front();
        const int i = std::clamp(static_cast<int>(std::floor((q.x - c.origin_mm.x) / c.res_mm)), 0, nx - 1);
        const int j = std::clamp(static_cast<int>(std::floor((q.y - c.origin_mm.y) / c.res_mm)), 0, ny - 1);
        geom_elements[b].push_back(j * nx + i);
        p.passive[static_cast<std::size_t>(j * nx + i)] = kSolidElement;
      }
    // Supports: the nodes of the base (the background geoms nothing pushes on; all of them
    // when every one is pushed), else the bottom edge.
    std::set<int> fixed_nodes;
    for (const int e : support_elements) {
      const int i = e % nx, j = e / nx;
      for (const int n : {j * (nx + 1) + i, j * (nx + 1) + i + 1, (j + 1) * (nx + 1) + i, (j + 1) * (nx + 1) + i + 1})
        fixed_nodes.insert(n);
    }
    if (fixed_nodes.empty()) {
      for (int i = 0; i <= nx; ++i) fixed_nodes.insert(i);
      c.warnings.push_back("the scene has no base (no geom glued to the background): the chassis is supported on "
                           "the bottom edge of its domain");
    }
    for (const int n : fixed_nodes) p.fixed_dofs.insert(p.fixed_dofs.end(), {2 * n, 2 * n + 1});
    // Loads: every frame, every background joint; the chassis receives the opposite force.
    for (const Frame& f : traj_.frames) {
      std::vector<std::pair<int, double>> load;
      for (const JointLoad& l : f.loads) {
        const Vec2 w{l.point_m.x * g_.scale_mm_per_m, l.point_m.y * g_.scale_mm_per_m};
        const double fx = -l.force_n.x, fy = -l.force_n.y;
        if (!std::isfinite(fx) || !std::isfinite(fy) || (fx == 0.0 && fy == 0.0)) continue;
        spread(c, w, fx, fy, load);
        // The largest force at each axle, for the figures.
        std::size_t best = 0;
        double bd = 1e300;
        for (std::size_t a = 0; a < c.axles.size(); ++a) {
          const double d = std::hypot(c.axles[a].world_mm.x - w.x, c.axles[a].world_mm.y - w.y);
          if (d < bd) bd = d, best = a;
        }
        Vec2& mf = c.axles[best].max_force_n;
        if (std::hypot(fx, fy) > std::hypot(mf.x, mf.y)) mf = {fx, fy};
      }
      // The pushes of the moving parts on the rails, stops and cylinders.
      for (const ContactLoad& l : f.contact_loads) {
        const Vec2 w{l.point_m.x * g_.scale_mm_per_m, l.point_m.y * g_.scale_mm_per_m};
        const double fx = -l.force_n.x, fy = -l.force_n.y;
        if (!std::isfinite(fx) || !std::isfinite(fy) || (fx == 0.0 && fy == 0.0)) continue;
        spread(c, w, fx, fy, load);
      }
      if (!load.empty()) p.loads.push_back(std::move(load));
    }
    c.load_frames = static_cast<int>(p.loads.size());
    if (p.loads.empty()) {
      // A mechanism at rest with no weight still needs a chassis: load the axles evenly.
      std::vector<std::pair<int, double>> load;
      for (const auto& g : groups)
        if (!g.empty()) load.push_back({2 * ((g[g.size() / 2] / nx) * (nx + 1) + g[g.size() / 2] % nx) + 1, -1.0});
      p.loads.push_back(load);
      c.warnings.push_back("no force reached the background in the simulation: the chassis is optimised for a unit "
                           "weight on each axle");
    }
    // Every axle and every background geom (the base, each rail, stop and cylinder) must
    // end up in one piece of material.
    std::vector<std::vector<int>> must;
    for (auto& g : groups)
      if (!g.empty()) must.push_back(g);
    for (auto& g : geom_elements)
      if (!g.empty()) must.push_back(g);
    // Connectivity is judged on the field the outline is contoured from (3x3 smoothed): thin
    // members that smoothing erases must not count.
    AreaSearchOptions ao;
    ao.smoothed = true;
    auto r = search_area(p, must, o_.iso, o_.start_fraction, ao);
    if (!r) return std::unexpected(r.error());
    c.density = r->density;
    c.area_fraction = r->volume_fraction;
    c.connected = r->connected;
    c.optimizations = r->optimizations;
    c.compliance = r->compliance;
    c.passive = p.passive;
    c.optimize_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!c.connected)
      c.problems.push_back(fmt::format("even at {:.0f} % of the domain the optimised chassis does not join every "
                                       "axle and the base",
                                       100.0 * o_.start_fraction));
    return {};
  }

  void shape(Chassis& c) {
    const int nx = c.nx, ny = c.ny;
    // 3x3 box smoothing of the element densities, then node values by averaging.
    const std::vector<double> smooth = box_smoothed(nx, ny, c.density);
    std::vector<double> node(static_cast<std::size_t>((nx + 1) * (ny + 1)), 0.0);
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        double s = 0.0;
        int n = 0;
        for (const auto& [a, b] : {std::pair{i - 1, j - 1}, {i, j - 1}, {i - 1, j}, {i, j}}) {
          if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
          s += smooth[static_cast<std::size_t>(b * nx + a)];
          ++n;
        }
        node[static_cast<std::size_t>(j * (nx + 1) + i)] = n ? s / n : 0.0;
      }
    Region outline = iso_region(node, nx, ny, c.res_mm, c.origin_mm, o_.iso);
    // The elements at or above iso themselves, as squares: the search found them joined
    // (4-connected), and node averaging in the contour must not break a thin member.
    std::vector<Region> squares{outline};
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (smooth[static_cast<std::size_t>(j * nx + i)] >= o_.iso) {
          const double x0 = c.origin_mm.x + i * c.res_mm, y0 = c.origin_mm.y + j * c.res_mm;
          squares.push_back({{{x0, y0}, {x0 + c.res_mm, y0}, {x0 + c.res_mm, y0 + c.res_mm}, {x0, y0 + c.res_mm}}});
        }
    // A morphological closing joins squares that only touch at a corner (an extruded pinch
    // would share one edge between four faces) and rounds the steps.
    const double close = 0.25 * c.res_mm;
    outline = offset(offset(union_of(squares), close, kArcTol), -close, kArcTol);
    // The passive solids exactly: rings around the axles and the base.
    std::vector<Region> solid{outline, c.base_mm};
    for (const ChassisAxle& a : c.axles) solid.push_back({circle(a.world_mm, g_.axle_mm / 2.0 + o_.ring_mm)});
    for (const MotorMount& mt : c.mounts) solid.push_back(mt.footprint_mm);
    // Islands of material that hold no axle and no base would print as loose pieces.
    std::vector<Vec2> anchors;
    for (const ChassisAxle& a : c.axles) anchors.push_back(a.world_mm);
    for (const Loop& l : c.base_mm)
      if (region_area({l}) > 0.0) anchors.push_back(l.front());
    std::vector<Region> kept;
    int dropped = 0;
    for (const Region& piece : region_pieces(union_of(solid))) {
      const bool holds = std::any_of(anchors.begin(), anchors.end(), [&](Vec2 q) {
        return inside_region(q, piece) || region_area(intersection(piece, {circle(q, 0.05, 8)})) > 0.0;
      });
      if (holds) kept.push_back(piece);
      else ++dropped;
    }
    if (dropped > 0)
      c.warnings.push_back(fmt::format("{} island(s) of the optimised chassis that hold no axle and no base were left out",
                                       dropped));
    c.outline_mm = union_of(kept);
    // Posts: inside the outline where no part ever passes, thick enough to print.
    std::vector<Region> all;
    for (const PartSweep& s : sweeps_) all.push_back(s.sweep);
    const Region free = difference(c.outline_mm, union_of(all));
    const double w = std::max(g_.min_wall_mm, 1.5);
    c.posts_mm = intersection(free, offset(offset(free, -w, kArcTol), w, kArcTol));
  }

  void solid(Chassis& c) {
    const double wall0_top = level_top_mm(c.lo, g_), wall1_bottom = level_bottom_mm(c.hi, g_);
    // Axles: from wall to wall, except where another part's path crosses them.
    const double r = g_.axle_mm / 2.0;
    for (ChassisAxle& a : c.axles) {
      if (a.driven) continue;  // the part's shaft: its sweep cut the bearing holes
      std::vector<std::pair<double, double>> blocked;
      const Region disc{circle(a.world_mm, r)};  // sweeps are already dilated by the clearance
      // Parts that turn on the same background axle (a lever pivoted on a ratchet wheel's
      // axle) have their own hole there: their paths go round it, they do not cut it.
      std::set<NodeId> coaxial{a.part};
      for (const ChassisAxle& b : c.axles)
        if (std::hypot(b.world_mm.x - a.world_mm.x, b.world_mm.y - a.world_mm.y) <= 0.5 * r) coaxial.insert(b.part);
      for (const PartSweep& sw : sweeps_)
        if (!coaxial.count(sw.node) && region_area(intersection(disc, sw.sweep)) > 1e-6) {
          blocked.push_back({sw.z0, sw.z1});
          a.crossed_by.push_back(sw.node);
        }
      std::sort(blocked.begin(), blocked.end());
      double z = wall0_top;
      for (const auto& [b0, b1] : blocked) {
        if (b0 > z) a.z_mm.push_back({z, b0});
        z = std::max(z, b1);
      }
      if (z < wall1_bottom) a.z_mm.push_back({z, wall1_bottom});
      // Pieces between two crossing parts touch no wall: they would be loose pins.
      std::erase_if(a.z_mm, [&](const auto& piece) { return piece.first != wall0_top && piece.second != wall1_bottom; });
      // A piece touching neither wall holds nothing.
      if (a.z_mm.empty())
        c.problems.push_back(fmt::format("the background axle of {} is cut by other parts on both sides: nothing "
                                         "holds it",
                                         node_name(a.part)));
    }
    std::set<double> zs{level_bottom_mm(c.lo, g_), wall0_top, wall1_bottom, level_top_mm(c.hi, g_)};
    for (const PartSweep& sw : sweeps_) zs.insert({sw.z0, sw.z1});
    for (const PartSweep& sw : fins_) zs.insert({sw.z0, sw.z1});
    for (const ChassisAxle& a : c.axles)
      for (const auto& [z0, z1] : a.z_mm) zs.insert({z0, z1});
    std::set<double> snapped;
    for (const double v : zs)
      if (v >= level_bottom_mm(c.lo, g_) - 1e-9 && v <= level_top_mm(c.hi, g_) + 1e-9)
        snapped.insert(std::round(v * 1e6) / 1e6);
    const std::vector<double> z(snapped.begin(), snapped.end());
    const Region columns = union_of({c.base_mm, c.posts_mm});
    for (std::size_t k = 0; k + 1 < z.size(); ++k) {
      const double z0 = z[k], z1 = z[k + 1], zm = 0.5 * (z0 + z1);
      // Walls on the chassis' own levels, columns between; both give way to every part
      // whose depth range reaches this height (a part interacting with the chassis shares
      // a wall's level).
      const bool wall = zm < wall0_top || zm > wall1_bottom;
      Region region = wall ? c.outline_mm : columns;
      {
        std::vector<Region> cut;
        for (const PartSweep& sw : sweeps_)
          if (zm > sw.z0 && zm < sw.z1) cut.push_back(sw.sweep);
        for (const PartSweep& sw : fins_)
          if (zm > sw.z0 && zm < sw.z1) cut.push_back(sw.sweep);
        if (!cut.empty()) region = difference(region, union_of(cut));
        std::vector<Region> with{region};
        for (const ChassisAxle& a : c.axles)
          for (const auto& [a0, a1] : a.z_mm)
            if (zm > a0 && zm < a1) with.push_back({circle(a.world_mm, r)});
        if (with.size() > 1) region = union_of(with);
      }
      // Differences of many sweeps leave micro-spikes (frogger at --size-mm 100: 2e-5 mm wide,
      // 1e-3 mm long), which the mesher's snapping folds into edges used twice: the mesh would
      // not close. Cleaned off at 0.1 µm, far below what prints.
      region = cleaned(region, 1e-4, true);
      if (region.empty()) continue;
      if (!c.slabs.empty() && c.slabs.back().z1_mm == z0 && c.slabs.back().bottom == region) {
        c.slabs.back().z1_mm = z1;
        continue;
      }
      c.slabs.push_back({z0, z1, region, region});
    }
    mounts(c);  // and the drives' bearing sleeves
    drop_loose_pieces(c);
  }

  // The motor mounts on the top wall: below the shelf a block with a well round the hub
  // (the hub turns on its axis: its disc with the clearance), above it the pocket
  // the gearbox slides into. The top wall must lie under the whole block: a part's path
  // that cuts it there leaves the mount overhanging (a problem).
  void mounts(Chassis& c) {
    using M = MotorMountSize;
    // Heights snapped as the walls' are (1 nm), so the first slab here starts where the wall ends.
    auto snap = [](double v) { return std::round(v * 1e6) / 1e6; };
    const double top = snap(level_top_mm(c.hi, g_));
    const Region* wall = !c.slabs.empty() && std::fabs(c.slabs.back().z1_mm - top) < 1e-6 ? &c.slabs.back().top : nullptr;
    // The bearing sleeves: a tube round each drive's shaft on the top wall (the shaft's disc
    // with the clearance inside, the axle's ring outside), where the wall lies under it.
    struct Sleeve {
      double z1;
      Region ring;
    };
    std::vector<Sleeve> sleeves;
    for (const Drive& d : geo_.drives) {
      if (!d.built || d.bearing_z1_mm <= top + 1e-9) continue;
      const double r = 0.5 * g_.axle_mm;
      Region ring{circle(d.world_mm, r + o_.ring_mm, 64), circle(d.world_mm, r + g_.clearance_mm, 64, Turn::Cw)};
      if (!wall || region_area(difference(ring, *wall)) > 1e-3) {
        c.warnings.push_back(fmt::format("no bearing sleeve round the shaft of {}: the paths of the parts at the top "
                                         "wall's level cut the wall under it (the shaft turns in the wall alone)",
                                         node_name(d.part)));
        continue;
      }
      sleeves.push_back({d.bearing_z1_mm, std::move(ring)});
    }
    if (c.mounts.empty() && sleeves.empty()) return;
    std::set<double> zs;
    for (const Sleeve& sl : sleeves) zs.insert({top, snap(sl.z1)});
    for (const MotorMount& mt : c.mounts) zs.insert({snap(mt.z0_mm), snap(mt.shelf_z_mm), snap(mt.z1_mm)});
    std::vector<double> z(zs.begin(), zs.end());
    std::map<NodeId, double> hub;
    for (const Drive& d : geo_.drives)
      if (d.built) hub[d.part] = d.head_radius_mm + g_.clearance_mm;  // it turns on its axis
    for (const MotorMount& mt : c.mounts) {
      const Region well{circle(mt.world_mm, hub.at(mt.part), 64)};
      if (!wall || region_area(difference(difference(mt.footprint_mm, well), *wall)) > 1e-3)
        c.problems.push_back(fmt::format("the motor mount of {} would overhang: the paths of the parts at the top wall's "
                                         "level cut the wall under it (use --drive handle, or move those parts)",
                                         node_name(mt.part)));
    }
    for (std::size_t k = 0; k + 1 < z.size(); ++k) {
      const double zm = 0.5 * (z[k] + z[k + 1]);
      std::vector<Region> parts;
      for (const MotorMount& mt : c.mounts) {
        if (!(zm > mt.z0_mm && zm < mt.z1_mm)) continue;
        const Vec2 a = mt.world_mm;
        const double px = 0.5 * M::gearbox_x_mm + M::fit_mm, py = 0.5 * M::gearbox_y_mm + M::fit_mm;
        const Region cavity = zm < mt.shelf_z_mm
                                  ? Region{circle(a, hub.at(mt.part), 64)}
                                  : Region{Loop{{a.x - px, a.y - py}, {a.x + px, a.y - py}, {a.x + px, a.y + py}, {a.x - px, a.y + py}}};
        parts.push_back(difference(mt.footprint_mm, cavity));
      }
      for (const Sleeve& sl : sleeves)
        if (zm > top && zm < sl.z1) parts.push_back(sl.ring);
      if (parts.empty()) continue;
      const Region r = union_of(parts);
      c.slabs.push_back({z[k], z[k + 1], r, r});
    }
  }

  // The walls are cut by the paths of the parts on their levels; a piece cut off that way
  // that holds no axle and no background geom (and reaches none through the slabs above and
  // below it) would print as a loose chunk: it is left out, as the islands of the outline are.
  void drop_loose_pieces(Chassis& c) {
    struct Piece {
      std::size_t slab;
      Region region;
      bool holds = false;
    };
    std::vector<Piece> pieces;
    std::vector<std::vector<std::size_t>> of_slab(c.slabs.size());
    for (std::size_t k = 0; k < c.slabs.size(); ++k)
      for (Region& r : region_pieces(c.slabs[k].bottom)) {
        Piece piece{k, std::move(r)};
        for (const ChassisAxle& a : c.axles) {
          for (const auto& [z0, z1] : a.z_mm)
            if (z0 < c.slabs[k].z1_mm && z1 > c.slabs[k].z0_mm && inside_region(a.world_mm, piece.region)) piece.holds = true;
          // A drive's bearing: the ring around its hole.
          if (a.driven && !piece.holds &&
              region_area(intersection(piece.region, {circle(a.world_mm, g_.axle_mm / 2.0 + o_.ring_mm)})) > 1e-6)
            piece.holds = true;
        }
        for (const BackgroundGeom& b : background_)
          if (!piece.holds && region_area(intersection(piece.region, b.outline)) > 1e-6) piece.holds = true;
        of_slab[k].push_back(pieces.size());
        pieces.push_back(std::move(piece));
      }
    std::vector<std::size_t> parent(pieces.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](std::size_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (std::size_t k = 0; k + 1 < c.slabs.size(); ++k) {
      if (c.slabs[k].z1_mm != c.slabs[k + 1].z0_mm) continue;
      for (const std::size_t a : of_slab[k])
        for (const std::size_t b : of_slab[k + 1]) {
          const Box2 ba = bounds(pieces[a].region), bb = bounds(pieces[b].region);
          if (ba.max.x < bb.min.x || bb.max.x < ba.min.x || ba.max.y < bb.min.y || bb.max.y < ba.min.y) continue;
          if (region_area(intersection(pieces[a].region, pieces[b].region)) > 1e-6) parent[find(a)] = find(b);
        }
    }
    std::set<std::size_t> holding;
    for (std::size_t k = 0; k < pieces.size(); ++k)
      if (pieces[k].holds) holding.insert(find(k));
    std::set<std::size_t> dropped;  // by root: one loose chunk may span several slabs
    std::vector<std::vector<Region>> kept(c.slabs.size());
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      if (holding.count(find(k))) kept[pieces[k].slab].push_back(std::move(pieces[k].region));
      else dropped.insert(find(k));
    }
    if (dropped.empty()) return;
    std::vector<Slab> slabs;
    for (std::size_t k = 0; k < c.slabs.size(); ++k) {
      if (kept[k].empty()) continue;
      const Region r = union_of(kept[k]);
      if (!slabs.empty() && slabs.back().z1_mm == c.slabs[k].z0_mm && slabs.back().bottom == r) {
        slabs.back().z1_mm = c.slabs[k].z1_mm;
        continue;
      }
      slabs.push_back({c.slabs[k].z0_mm, c.slabs[k].z1_mm, r, r});
    }
    c.slabs = std::move(slabs);
    c.warnings.push_back(fmt::format("{} piece(s) of the chassis walls that the paths of the parts cut off (holding no "
                                     "axle and no background geom) were left out",
                                     dropped.size()));
  }

  const Scene& scene_;
  const Trajectory& traj_;
  const Observations& obs_;
  const Layout& layout_;
  const Geometry& geo_;
  const ChassisOptions& o_;
  const GeometryOptions& g_;
  std::vector<PartSweep> sweeps_, fins_;
  struct BackgroundGeom {
    GeomId id = 0;
    Region outline;       // world, mm
    bool loaded = false;  // a moving part pushes on it, or turns on it
  };
  std::vector<BackgroundGeom> background_;
};

}  // namespace

Result<Chassis> build_chassis(const Scene& scene, const Trajectory& trajectory, const Observations& observations,
                              const Layout& layout, const Geometry& geometry, const ChassisOptions& options,
                              Diagnostics& diagnostics) {
  if (trajectory.frames.empty()) return make_error(ErrorCode::Internal, "the trajectory has no frame");
  Builder b(scene, trajectory, observations, layout, geometry, options);
  auto c = b.run();
  if (!c) return c;
  for (const std::string& w : c->warnings) diagnostics.warn("chassis", w);
  return c;
}

}  // namespace mechfab
