// Box2D 2.4.1 adapter: the only file that includes <box2d/box2d.h>.
//
// Length unit. Box2D is tuned for objects of 0.1–10 of its units (its slop is 0.005 and
// Debian's build keeps its asserts), while Algodoo scenes range from centimetre parts to
// 100 m worlds. The world is therefore built at a fixed print-relative scale: one Box2D
// unit = 1 mm of the printed model, so slop = 0.005 mm of plastic whatever the scene size.
// (10 mm per unit was tried first: Box2D's fat-AABB margin of 0.1 unit was then 1 mm, as
// large as a gear tooth, and meshing gears made thousands of candidate pairs per step,
// each scanned linearly in b2ContactManager::AddPair; 1 mm made gear-train 20x faster.)
// With lengths scaled by L and time unchanged, dynamics stay similar when gravity and
// linear velocities scale by L, masses (density per area kept) by L², torques by L⁴ and
// forces by L³; recorded poses and forces are converted back to scene SI units.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include <box2d/box2d.h>
#include <fmt/format.h>

#include "mechfab/trajectory.hpp"

namespace mechfab {
namespace {

constexpr double kUnitMm = 1.0;  // one Box2D length unit, in millimetres of print
constexpr double kJointGapMm = 0.05;  // a joint's two anchors closer than this (print) are one point
constexpr double kTwoPi = 2.0 * 3.14159265358979323846;

double dbl(float v) { return static_cast<double>(v); }
double len(double dx, double dy) { return std::sqrt(dx * dx + dy * dy); }  // hot: not std::hypot

struct GeomInfo {
  std::size_t index = 0;  // into scene.geoms
  b2Body* body = nullptr;
  Pose2 rel;              // geom pose in its body's frame (scene metres)
  double radius_m = 0.0;  // farthest outline point from the geom's origin
  bool moving = false;    // on a dynamic body
  bool tracked = false;   // moving and fabricated: counts for sampling and periods
};

// Pairs of geoms that must not collide: directly hinged (Algodoo rule) or welded.
class Filter : public b2ContactFilter {
 public:
  Filter(const Scene& scene, std::set<std::pair<std::size_t, std::size_t>> hinged)
      : scene_(scene), hinged_(std::move(hinged)) {}
  bool ShouldCollide(b2Fixture* a, b2Fixture* b) override {
    const auto ia = a->GetUserData().pointer, ib = b->GetUserData().pointer;
    const std::uint32_t sa = static_cast<std::uint32_t>(a->GetFilterData().categoryBits) |
                             (static_cast<std::uint32_t>(a->GetFilterData().maskBits) << 16);
    const std::uint32_t sb = static_cast<std::uint32_t>(b->GetFilterData().categoryBits) |
                             (static_cast<std::uint32_t>(b->GetFilterData().maskBits) << 16);
    if ((sa & sb) == 0) return false;
    if (ia == 0 || ib == 0) return true;  // a plane: collide set only
    const std::size_t ga = ia - 1, gb = ib - 1;
    if (scene_.geoms[ga].hetero_collide && scene_.geoms[gb].hetero_collide) return false;
    return !hinged_.contains({std::min(ga, gb), std::max(ga, gb)});
  }

 private:
  const Scene& scene_;
  std::set<std::pair<std::size_t, std::size_t>> hinged_;
};

// A 32-bit collide set split over Box2D's two 16-bit filter words (read back by Filter).
b2Filter filter_of(std::uint32_t collide_set) {
  b2Filter f;
  f.categoryBits = static_cast<std::uint16_t>(collide_set & 0xFFFFu);
  f.maskBits = static_cast<std::uint16_t>(collide_set >> 16);
  f.groupIndex = 0;
  return f;
}

double outline_radius(const Geom& g) {
  double r = 0;
  if (g.kind == ShapeKind::Circle) return g.radius_m;
  for (const Loop& l : local_outline(g))
    for (const Vec2& p : l) r = std::max(r, std::hypot(p.x, p.y));
  return r;
}

class Simulation {
 public:
  Simulation(const Scene& scene, const SimulateOptions& o, Diagnostics& d)
      : scene_(scene), opt_(o), diag_(d), L_(o.scale_mm_per_m / kUnitMm) {}

  Result<Trajectory> run() {
    if (!(L_ > 0) || !std::isfinite(L_)) return make_error(ErrorCode::Internal, "simulation scale is not set");
    build_world();
    if (auto r = add_joints(); !r) return std::unexpected(r.error());
    return step_all();
  }

 private:
  b2Vec2 to_b2(Vec2 p) const { return {static_cast<float>(p.x * L_), static_cast<float>(p.y * L_)}; }

  void build_world() {
    const Vec2 g = opt_.gravity ? scene_.gravity_m_s2 : Vec2{};
    world_ = std::make_unique<b2World>(b2Vec2(static_cast<float>(g.x * L_), static_cast<float>(g.y * L_)));
    world_->SetAllowSleeping(false);  // a slow mechanism must not fall asleep mid-period
    b2BodyDef ground_def;
    ground_ = world_->CreateBody(&ground_def);
    // Rigid bodies: equal body ids; the background (body 0) is the static ground body.
    std::map<std::int64_t, b2Body*> bodies;
    infos_.resize(scene_.geoms.size());
    for (std::size_t i = 0; i < scene_.geoms.size(); ++i) {
      const Geom& geom = scene_.geoms[i];
      GeomInfo& info = infos_[i];
      info.index = i;
      info.radius_m = outline_radius(geom);
      const Pose2 pose{geom.pos_m.x, geom.pos_m.y, geom.angle_rad};
      if (geom.body == 0) {
        info.body = ground_;
        info.rel = pose;
      } else {
        auto [it, fresh] = bodies.try_emplace(geom.body, nullptr);
        if (fresh) {
          b2BodyDef def;
          def.type = b2_dynamicBody;
          def.position = to_b2(geom.pos_m);
          def.angle = static_cast<float>(geom.angle_rad);
          it->second = world_->CreateBody(&def);
          body_pose_[it->second] = pose;
        }
        info.body = it->second;
        info.rel = compose(inverse(body_pose_[info.body]), pose);
        info.moving = true;
        info.tracked = !is_excluded(scene_, geom.id);
      }
      add_fixtures(geom, info);
    }
    for (const Plane& p : scene_.planes) {
      if (p.killer) continue;  // world bounds at ±1000 m: nothing of a mechanism reaches them
      add_plane(p);
    }
  }

  void add_fixtures(const Geom& geom, const GeomInfo& info) {
    b2FixtureDef def;
    def.density = static_cast<float>(std::clamp(geom.density_kg_m2, 0.0, 1e6));
    def.friction = static_cast<float>(std::clamp(geom.friction, 0.0, 100.0));
    def.restitution = static_cast<float>(std::clamp(geom.restitution, 0.0, 1.0));
    def.filter = filter_of(geom.collide_set);
    def.userData.pointer = info.index + 1;
    int added = 0;
    if (geom.kind == ShapeKind::Circle) {
      b2CircleShape c;
      const Vec2 centre = apply(info.rel, {0, 0});
      c.m_p = to_b2(centre);
      c.m_radius = static_cast<float>(geom.radius_m * L_);
      def.shape = &c;
      info.body->CreateFixture(&def);
      return;
    }
    // Collision shapes only: outlines are simplified to 0.03 mm of print first, far below
    // any gap a mechanism relies on, which divides the fixture count of a gear by ~3 and the
    // broad-phase pair count by ~9.
    std::vector<Loop> loops = local_outline(geom);
    if (geom.kind == ShapeKind::Polygon)
      for (Loop& l : loops) l = simplified(l, 0.03 / opt_.scale_mm_per_m);
    const std::vector<Loop> pieces =
        geom.kind == ShapeKind::Box ? loops : convex_decomposition(loops, b2_maxPolygonVertices);
    for (const Loop& piece : pieces) {
      // Box2D welds vertices closer than half its slop and asserts on what is left if it is
      // not a proper polygon: weld here first and drop slivers below the slop.
      std::vector<b2Vec2> v;
      for (const Vec2& p : piece) {
        const b2Vec2 q = to_b2(apply(info.rel, p));
        if (!v.empty() && b2DistanceSquared(v.back(), q) < 4 * b2_linearSlop * b2_linearSlop) continue;
        v.push_back(q);
      }
      while (v.size() > 1 && b2DistanceSquared(v.front(), v.back()) < 4 * b2_linearSlop * b2_linearSlop) v.pop_back();
      if (v.size() < 3 || v.size() > b2_maxPolygonVertices) continue;
      double area = 0;
      for (std::size_t k = 0; k < v.size(); ++k) {
        const b2Vec2 a = v[k], b = v[(k + 1) % v.size()];
        area += 0.5 * (dbl(a.x) * dbl(b.y) - dbl(b.x) * dbl(a.y));
      }
      if (area < 4.0 * dbl(b2_linearSlop) * dbl(b2_linearSlop)) continue;
      b2PolygonShape shape;
      shape.Set(v.data(), static_cast<int32>(v.size()));
      def.shape = &shape;
      info.body->CreateFixture(&def);
      ++added;
    }
    if (added == 0) {
      diag_.warn("simulate", fmt::format("geom {} is too small or thin to collide in the simulation", geom.id),
                 geom.location);
    }
  }

  void add_plane(const Plane& p) {
    // The solid half-space behind the plane, as a box much larger than the scene.
    Box2 box;
    for (const Geom& g : scene_.geoms) {
      const Box2 b = world_bounds(g);
      box.min = {std::min(box.min.x, b.min.x), std::min(box.min.y, b.min.y)};
      box.max = {std::max(box.max.x, b.max.x), std::max(box.max.y, b.max.y)};
    }
    const double size_m = 10.0 * std::max({box.width(), box.height(), 1.0});
    const Vec2 n{std::cos(p.angle_rad), std::sin(p.angle_rad)};
    b2PolygonShape shape;
    shape.SetAsBox(static_cast<float>(size_m * L_), static_cast<float>(size_m * L_),
                   to_b2({p.pos_m.x - n.x * size_m, p.pos_m.y - n.y * size_m}), static_cast<float>(p.angle_rad));
    b2FixtureDef def;
    def.shape = &shape;
    def.friction = 0.5f;
    def.filter = filter_of(p.collide_set);
    def.userData.pointer = 0;
    ground_->CreateFixture(&def);
  }

  std::size_t geom_index(GeomId id) const {
    for (std::size_t i = 0; i < scene_.geoms.size(); ++i)
      if (scene_.geoms[i].id == id) return i;
    return std::numeric_limits<std::size_t>::max();
  }

  Result<void> add_joints() {
    std::set<std::pair<std::size_t, std::size_t>> hinged;
    auto body_of = [&](GeomId id) { return id == kBackgroundGeom ? ground_ : infos_[geom_index(id)].body; };
    auto world_anchor = [&](GeomId id, Vec2 local) {
      if (id == kBackgroundGeom) return local;
      const Geom& g = scene_.geoms[geom_index(id)];
      return apply(Pose2{g.pos_m.x, g.pos_m.y, g.angle_rad}, local);
    };
    std::vector<std::pair<int, b2Joint*>> joints;
    for (std::size_t k = 0; k < scene_.hinges.size(); ++k) {
      const Hinge& h = scene_.hinges[k];
      if (h.geom0 != kBackgroundGeom && h.geom1 != kBackgroundGeom)
        hinged.insert({std::min(geom_index(h.geom0), geom_index(h.geom1)), std::max(geom_index(h.geom0), geom_index(h.geom1))});
      b2Body* b0 = body_of(h.geom0);
      b2Body* b1 = body_of(h.geom1);
      if (b0 == b1) {  // both on one rigid body: the hinge cannot turn, but it is an axle
        add_record(TrajectoryJoint::Kind::Hinge, static_cast<int>(k), h.geom0, h.geom1, b0, b1, nullptr);
        continue;
      }
      // bodyB = geom0's body, so Box2D's motor target (wB - wA) is Algodoo's w0 - w1.
      b2RevoluteJointDef def;
      def.Initialize(b1, b0, to_b2(world_anchor(h.geom0, h.anchor0_m)));
      const double gap = own_anchors(def, b1, world_anchor(h.geom0, h.anchor0_m), world_anchor(h.geom1, h.anchor1_m));
      def.enableMotor = h.motor;
      def.motorSpeed = static_cast<float>(h.motor_speed_rad_s);
      def.maxMotorTorque = static_cast<float>(std::min(h.motor_torque_nm, 1e12) * L_ * L_ * L_ * L_);
      def.collideConnected = true;  // collisions are filtered per geom, not per body
      b2Joint* j = world_->CreateJoint(&def);
      add_record(TrajectoryJoint::Kind::Hinge, static_cast<int>(k), h.geom0, h.geom1, b0, b1, j);
      out_.joints.back().saved_gap_m = gap;
      if (h.motor && !driver_) driver_ = static_cast<b2RevoluteJoint*>(j);
      if (std::isfinite(h.impulse_limit) && !warned_breakable_) {
        warned_breakable_ = true;
        diag_.warn("simulate", "breakable hinges (finite impulse limit) are simulated as unbreakable", h.location);
      }
    }
    for (std::size_t k = 0; k < scene_.fixjoints.size(); ++k) {
      const FixJoint& f = scene_.fixjoints[k];
      if (f.geom0 != kBackgroundGeom && f.geom1 != kBackgroundGeom)  // welded geoms do not push each other
        hinged.insert({std::min(geom_index(f.geom0), geom_index(f.geom1)), std::max(geom_index(f.geom0), geom_index(f.geom1))});
      b2Body* b0 = body_of(f.geom0);
      b2Body* b1 = body_of(f.geom1);
      if (b0 == b1) {  // already one rigid body: recorded, not simulated
        add_record(TrajectoryJoint::Kind::Fixed, static_cast<int>(k), f.geom0, f.geom1, b0, b1, nullptr);
        continue;
      }
      b2WeldJointDef def;
      def.Initialize(b1, b0, to_b2(world_anchor(f.geom0, f.anchor0_m)));
      const double gap = own_anchors(def, b1, world_anchor(f.geom0, f.anchor0_m), world_anchor(f.geom1, f.anchor1_m));
      def.collideConnected = true;
      b2Joint* j = world_->CreateJoint(&def);
      add_record(TrajectoryJoint::Kind::Fixed, static_cast<int>(k), f.geom0, f.geom1, b0, b1, j);
      out_.joints.back().saved_gap_m = gap;
    }
    filter_ = std::make_unique<Filter>(scene_, std::move(hinged));
    world_->SetContactFilter(filter_.get());
    return {};
  }

  // A joint whose two anchors (at0 on geom0, at1 on geom1, world metres as saved) disagree by
  // more than 0.05 mm of print: the scene was saved in mid-motion, the joint stretched. Each
  // body keeps its own anchor (bodyA = geom1's), and the settling phase closes the joint, as
  // Algodoo does when the scene starts. Returns the gap, 0 when they agree.
  template <class Def>
  double own_anchors(Def& def, b2Body* body1, Vec2 at0, Vec2 at1) const {
    const double gap = len(at0.x - at1.x, at0.y - at1.y);
    if (gap * opt_.scale_mm_per_m <= kJointGapMm) return 0.0;
    def.localAnchorA = body1->GetLocalPoint(to_b2(at1));
    return gap;
  }

  // The largest gap left in the joints that were stretched as saved, scene metres.
  double widest_gap() const {
    double worst = 0.0;
    for (std::size_t k = 0; k < out_.joints.size(); ++k)
      if (out_.joints[k].saved_gap_m > 0 && b2joints_[k]) {
        const b2Vec2 d = b2joints_[k]->GetAnchorA() - b2joints_[k]->GetAnchorB();
        worst = std::max(worst, dbl(d.Length()) / L_);
      }
    return worst;
  }

  void add_record(TrajectoryJoint::Kind kind, int index, GeomId g0, GeomId g1, b2Body* b0, b2Body* b1, b2Joint* j) {
    TrajectoryJoint t;
    t.kind = kind;
    t.index = index;
    t.geom0 = g0;
    t.geom1 = g1;
    t.background = (b0 == ground_) != (b1 == ground_);
    out_.joints.push_back(t);
    b2joints_.push_back(j);
  }

  std::vector<Pose2> current_poses() const {
    std::vector<Pose2> out(infos_.size());
    for (const GeomInfo& info : infos_) {
      if (!info.moving) {
        out[info.index] = info.rel;
        continue;
      }
      const b2Vec2 p = info.body->GetPosition();
      const Pose2 body{dbl(p.x) / L_, dbl(p.y) / L_, dbl(info.body->GetAngle())};
      out[info.index] = compose(body, info.rel);
    }
    return out;
  }

  // Upper bound on how far any point of a tracked geom moves relative to any other tracked
  // geom or the background between configurations a and b (see the file comment).
  double relative_motion(const std::vector<Pose2>& a, const std::vector<Pose2>& b) const {
    std::vector<double> own(tracked_.size()), dc(tracked_.size()), dth(tracked_.size());
    double max_own = 0;
    for (std::size_t k = 0; k < tracked_.size(); ++k) {
      const std::size_t i = tracked_[k];
      dc[k] = len(b[i].x_m - a[i].x_m, b[i].y_m - a[i].y_m);
      dth[k] = std::fabs(b[i].angle_rad - a[i].angle_rad);
      own[k] = dc[k] + dth[k] * infos_[i].radius_m;
      max_own = std::max(max_own, own[k]);
    }
    if (tracked_.size() > 200) {  // quadratic pairs too costly: a coarser global bound
      double worst = 0;
      for (std::size_t k = 0; k < tracked_.size(); ++k) worst = std::max(worst, dc[k] + dth[k] * (extent_m_ + infos_[tracked_[k]].radius_m));
      return max_own + worst;
    }
    double m = max_own;  // relative to the background
    for (std::size_t p = 0; p < tracked_.size(); ++p) {
      const std::size_t i = tracked_[p];
      for (std::size_t q = 0; q < tracked_.size(); ++q) {
        if (p == q) continue;
        const std::size_t j = tracked_[q];
        const double d = len(a[i].x_m - a[j].x_m, a[i].y_m - a[j].y_m);
        m = std::max(m, own[p] + dc[q] + dth[q] * (d + infos_[i].radius_m));
      }
    }
    return m;
  }

  // Distance between configurations for period detection: positions and angles modulo 2π.
  double config_distance(const std::vector<Pose2>& a, const std::vector<Pose2>& b) const {
    double m = 0;
    for (const std::size_t i : tracked_) {
      const double d = wrapped_angle_rad(b[i].angle_rad - a[i].angle_rad);
      m = std::max(m, len(b[i].x_m - a[i].x_m, b[i].y_m - a[i].y_m) + std::fabs(d) * infos_[i].radius_m);
    }
    return m;
  }

  Result<void> check_finite(const std::vector<Pose2>& poses, double t) const {
    for (const std::size_t i : moving_) {
      const Pose2& p = poses[i];
      const bool bad = !std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.angle_rad) ||
                       len(p.x_m - centre_.x, p.y_m - centre_.y) > 10.0 * extent_m_;
      if (bad)
        return make_error(ErrorCode::NotFabricable,
                          fmt::format("the simulation exploded at t = {:.3f} s: geom {} left the scene (a non-finite "
                                      "pose, or more than 10 times the scene's size away); check for a part that "
                                      "nothing holds (it falls or is flung away), overlapping colliding parts or huge "
                                      "motor torques",
                                      t, scene_.geoms[i].id),
                          scene_.geoms[i].location);
    }
    return {};
  }

  // The push of the background fixture of `c` on the moving one: Box2D stores the last
  // step's impulses in the manifold (normal along the world normal, from A to B, friction
  // along its perpendicular); over the step they are a force.
  ContactLoad contact_load(b2Contact* c, bool ground_is_a, GeomId background, GeomId part, float inv_dt) const {
    b2WorldManifold wm;
    c->GetWorldManifold(&wm);
    const b2Manifold* m = c->GetManifold();
    const b2Vec2 normal = wm.normal, tangent{normal.y, -normal.x};
    double fx = 0, fy = 0, px = 0, py = 0, weight = 0;
    for (int i = 0; i < m->pointCount; ++i) {
      const double n = dbl(m->points[i].normalImpulse), tg = dbl(m->points[i].tangentImpulse);
      fx += n * dbl(normal.x) + tg * dbl(tangent.x);  // on B
      fy += n * dbl(normal.y) + tg * dbl(tangent.y);
      const double w = std::fabs(n) + 1e-12;
      px += w * dbl(wm.points[i].x);
      py += w * dbl(wm.points[i].y);
      weight += w;
    }
    const double sign = ground_is_a ? 1.0 : -1.0;  // the part is B when the ground is A
    const double unit = dbl(inv_dt) / (L_ * L_ * L_);
    ContactLoad l{background, part, {sign * fx * unit, sign * fy * unit}, {}};
    if (weight > 0) l.point_m = {px / weight / L_, py / weight / L_};
    return l;
  }

  Frame make_frame(double t, std::vector<Pose2> poses, float inv_dt) const {
    Frame f;
    f.time_s = t;
    f.poses = std::move(poses);
    for (b2Contact* c = world_->GetContactList(); c; c = c->GetNext()) {
      if (!c->IsTouching() || !c->IsEnabled()) continue;
      const auto ia = c->GetFixtureA()->GetUserData().pointer, ib = c->GetFixtureB()->GetUserData().pointer;
      if (ia == 0 || ib == 0) continue;  // planes are not parts
      const GeomId a = scene_.geoms[ia - 1].id, b = scene_.geoms[ib - 1].id;
      if (a == b) continue;
      f.contacts.push_back({std::min(a, b), std::max(a, b)});
      const bool ground_a = c->GetFixtureA()->GetBody() == ground_, ground_b = c->GetFixtureB()->GetBody() == ground_;
      if (ground_a != ground_b) f.contact_loads.push_back(contact_load(c, ground_a, ground_a ? a : b, ground_a ? b : a, inv_dt));
    }
    std::sort(f.contact_loads.begin(), f.contact_loads.end(), [](const ContactLoad& x, const ContactLoad& y) {
      return std::pair(x.background, x.part) < std::pair(y.background, y.part);
    });
    std::sort(f.contacts.begin(), f.contacts.end(),
              [](const FrameContact& x, const FrameContact& y) { return std::pair(x.a, x.b) < std::pair(y.a, y.b); });
    f.contacts.erase(std::unique(f.contacts.begin(), f.contacts.end()), f.contacts.end());
    const double force_unit = L_ * L_ * L_;
    for (std::size_t k = 0; k < b2joints_.size(); ++k) {
      b2Joint* j = b2joints_[k];
      if (!out_.joints[k].background || !j) continue;
      b2Vec2 force = j->GetReactionForce(inv_dt);  // on bodyB
      if (j->GetBodyB() == ground_) force = -force;
      const b2Vec2 at = j->GetAnchorB();
      f.loads.push_back({static_cast<int>(k), {dbl(force.x) / force_unit, dbl(force.y) / force_unit},
                         {dbl(at.x) / L_, dbl(at.y) / L_}});
    }
    return f;
  }

  Result<Trajectory> step_all() {
    for (const GeomInfo& info : infos_) {
      if (info.moving) moving_.push_back(info.index);
      if (info.tracked) tracked_.push_back(info.index);
    }
    Box2 box;
    for (const Geom& g : scene_.geoms) {
      const Box2 b = world_bounds(g);
      box.min = {std::min(box.min.x, b.min.x), std::min(box.min.y, b.min.y)};
      box.max = {std::max(box.max.x, b.max.x), std::max(box.max.y, b.max.y)};
    }
    extent_m_ = std::max(std::hypot(box.width(), box.height()), 1e-6);
    centre_ = {(box.min.x + box.max.x) / 2, (box.min.y + box.max.y) / 2};
    for (const Geom& g : scene_.geoms) out_.geoms.push_back(g.id);

    const double dt = opt_.step_s;
    const float inv_dt = static_cast<float>(1.0 / dt);
    const double bound = opt_.sample_m;
    const double match_tol = 2.5 * bound;
    if (auto r = settle(); !r) return std::unexpected(r.error());
    std::vector<Pose2> prev = current_poses();
    const std::vector<Pose2> rest = prev;
    out_.frames.push_back(make_frame(0.0, prev, inv_dt));
    std::vector<double> driver_angle{driver_ ? dbl(driver_->GetJointAngle()) : 0.0};
    const double driver_start = driver_angle.front();
    double t = 0, last_motion_t = 0;
    const std::size_t max_frames =
        std::min(opt_.max_frames, std::max<std::size_t>(1000, opt_.max_poses / std::max<std::size_t>(1, infos_.size())));
    const long steps = static_cast<long>(std::ceil(opt_.max_time_s / dt));
    out_.stop_reason = "max_time";
    for (long s = 1; s <= steps; ++s) {
      if (s % 64 == 0)
        opt_.progress.set(std::max(static_cast<double>(s) / static_cast<double>(steps),
                                   static_cast<double>(out_.frames.size()) / static_cast<double>(max_frames)));
      if (opt_.deadline.expired())
        return make_error(ErrorCode::TimeLimit,
                          fmt::format("stopped at t = {:.2f} s of simulated motion ({} frames recorded)", t,
                                      out_.frames.size()));
      world_->Step(static_cast<float>(dt), 10, 8);
      t = s * dt;
      std::vector<Pose2> now = current_poses();
      if (auto r = check_finite(now, t); !r) return std::unexpected(r.error());
      const std::vector<Pose2>& last = out_.frames.back().poses;
      double motion = relative_motion(last, now);
      if (motion > bound * 1e-3) last_motion_t = t;
      if (!driver_ && t - last_motion_t > 2.0) {
        out_.stop_reason = "at_rest";
        break;
      }
      if (motion <= bound) {
        prev = std::move(now);
        continue;
      }
      if (out_.frames.size() >= max_frames) {
        out_.stop_reason = "max_frames";
        diag_.warn("simulate", fmt::format("stopped at t = {:.2f} s after {} frames (the motion is too fast or too long "
                                           "for --sample-mm); observations cover this part of the motion only",
                                           t, out_.frames.size()));
        break;
      }
      // Record the previous step if it is not recorded yet, then fill in interpolated
      // frames when even one physics step moved more than the bound.
      if (out_.frames.back().time_s < t - dt * 0.5 && relative_motion(last, prev) > 0) {
        out_.frames.push_back(make_frame(t - dt, prev, inv_dt));
        driver_angle.push_back(driver_angle.back());
      }
      const std::vector<Pose2> from = out_.frames.back().poses;
      const double t0 = out_.frames.back().time_s;
      motion = relative_motion(from, now);
      // Interpolated poses do not move the bound linearly: aim 20 % under it.
      const int pieces = std::max(1, static_cast<int>(std::ceil(motion / (0.8 * bound))));
      for (int k = 1; k <= pieces; ++k) {
        const double u = static_cast<double>(k) / pieces;
        std::vector<Pose2> mid(now.size());
        for (std::size_t i = 0; i < now.size(); ++i)
          mid[i] = {from[i].x_m + u * (now[i].x_m - from[i].x_m), from[i].y_m + u * (now[i].y_m - from[i].y_m),
                    from[i].angle_rad + u * (now[i].angle_rad - from[i].angle_rad)};
        out_.max_relative_step_m = std::max(out_.max_relative_step_m, relative_motion(out_.frames.back().poses, mid));
        out_.frames.push_back(make_frame(t0 + u * (t - t0), std::move(mid), inv_dt));
        driver_angle.push_back(driver_ ? dbl(driver_->GetJointAngle()) : 0.0);
      }
      prev = now;
      if (period_reached(driver_angle, driver_start, match_tol)) {
        out_.stop_reason = "period";
        break;
      }
    }
    out_.duration_s = t;
    for (const Frame& f : out_.frames)
      if (config_distance(rest, f.poses) > bound) out_.moved = true;
    if (!out_.moved)
      diag_.warn("simulate",
                 "the mechanism does not move: no part moved more than the sampling distance (is there a motor?)");
    else if (out_.stop_reason == "max_time")
      diag_.warn("simulate", fmt::format("no period found: the motion did not repeat within --max-time-s = {:g} s; the "
                                         "parts are built and checked for the motion of those {:g} s only (raise "
                                         "--max-time-s if the mechanism does more later)",
                                         opt_.max_time_s, opt_.max_time_s));
    return std::move(out_);
  }

  // The interpenetration of every touching contact, by geom pair, Box2D units.
  std::map<std::pair<GeomId, GeomId>, double> contact_depths() const {
    std::map<std::pair<GeomId, GeomId>, double> out;
    for (b2Contact* c = world_->GetContactList(); c; c = c->GetNext()) {
      if (!c->IsTouching() || !c->IsEnabled()) continue;
      const auto ia = c->GetFixtureA()->GetUserData().pointer, ib = c->GetFixtureB()->GetUserData().pointer;
      if (ia == 0 || ib == 0) continue;
      const GeomId a = scene_.geoms[ia - 1].id, b = scene_.geoms[ib - 1].id;
      b2WorldManifold m;
      c->GetWorldManifold(&m);
      double& d = out[{std::min(a, b), std::max(a, b)}];
      for (int k = 0; k < c->GetManifold()->pointCount; ++k) d = std::max(d, -dbl(m.separations[k]));
    }
    return out;
  }

  // The settling phase (SimulateOptions::settle_pairs, joints stretched as saved), before
  // anything is recorded: with gravity and motors off and every velocity zeroed after each
  // step, only Box2D's position correction acts. It pushes interpenetrating outlines apart
  // and pulls a stretched joint's ends together, as Algodoo does in its first steps. Ends
  // when those contacts penetrate no deeper than Box2D leaves them (it stops correcting at 3
  // slops) and the joints are closed, when nothing moves any more, or at settle_max_s.
  Result<void> settle() {
    const bool stretched = any_stretched(out_.joints);
    if (opt_.settle_pairs.empty() && !stretched) return {};
    std::set<std::pair<GeomId, GeomId>> pairs;
    for (const auto& [a, b] : opt_.settle_pairs) pairs.insert({std::min(a, b), std::max(a, b)});
    const std::vector<Pose2> before = current_poses();
    const b2Vec2 gravity = world_->GetGravity();
    world_->SetGravity(b2Vec2(0.0f, 0.0f));
    std::vector<std::pair<b2RevoluteJoint*, bool>> motors;
    for (b2Joint* j : b2joints_)
      if (j && j->GetType() == e_revoluteJoint) {
        auto* r = static_cast<b2RevoluteJoint*>(j);
        motors.push_back({r, r->IsMotorEnabled()});
        r->EnableMotor(false);
      }
    const double dt = opt_.step_s;
    const long max_steps = std::max(1L, static_cast<long>(std::ceil(opt_.settle_max_s / dt)));
    std::vector<Pose2> last = before;
    // Settled: the settle pairs penetrate no deeper than Box2D leaves them (it stops correcting
    // at 3 slops), and where a joint was stretched, it is closed and closing it left no contact
    // deeper than it was as saved (closing a joint moves its parts, maybe into others).
    const double slop = 4.0 * dbl(b2_linearSlop);
    if (stretched) world_->Step(0.0f, 0, 0);  // the contacts as saved: Box2D collides, nothing moves
    const auto saved = stretched ? contact_depths() : std::map<std::pair<GeomId, GeomId>, double>{};
    auto settled = [&] {
      for (const auto& [pair, depth] : contact_depths()) {
        const auto was = saved.find(pair);
        if (depth > slop && (pairs.contains(pair) || (stretched && depth > (was == saved.end() ? 0.0 : was->second) + slop)))
          return false;
      }
      return widest_gap() * opt_.scale_mm_per_m <= kJointGapMm;
    };
    long s = 0, still = 0;
    while (s < max_steps) {
      if (opt_.deadline.expired())
        return make_error(ErrorCode::TimeLimit, fmt::format("stopped while the scene settled ({} steps)", s));
      world_->Step(static_cast<float>(dt), 10, 8);
      ++s;
      for (b2Body* b = world_->GetBodyList(); b; b = b->GetNext()) {
        b->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
        b->SetAngularVelocity(0.0f);
      }
      std::vector<Pose2> now = current_poses();
      if (auto r = check_finite(now, 0.0); !r) return r;
      // The contacts were last updated at the start of this step: one more step settles them.
      if (settled()) break;
      const double moved = relative_motion(last, now) * L_;  // mm of print
      still = moved < 1e-4 ? still + 1 : 0;
      if (still >= 10) break;
      last = std::move(now);
    }
    world_->SetGravity(gravity);
    for (const auto& [j, on] : motors) j->EnableMotor(on);
    out_.settle_s = s * dt;
    const std::vector<Pose2> after = current_poses();
    for (const std::size_t i : moving_) {
      const double d = len(after[i].x_m - before[i].x_m, after[i].y_m - before[i].y_m) +
                       std::fabs(after[i].angle_rad - before[i].angle_rad) * infos_[i].radius_m;
      if (d > 0.001 / opt_.scale_mm_per_m) out_.settled.push_back({scene_.geoms[i].id, d});
    }
    std::stable_sort(out_.settled.begin(), out_.settled.end(),
                     [](const SettleMove& x, const SettleMove& y) { return x.moved_m > y.moved_m; });
    if (stretched) warn_stretched();
    return {};
  }

  // Which joints were stretched as saved, and whether the settling closed them.
  void warn_stretched() {
    std::vector<const TrajectoryJoint*> open;
    for (const TrajectoryJoint& j : out_.joints)
      if (j.saved_gap_m > 0) open.push_back(&j);
    std::stable_sort(open.begin(), open.end(), [](const auto* a, const auto* b) { return a->saved_gap_m > b->saved_gap_m; });
    std::string which;
    for (std::size_t k = 0; k < open.size() && k < 3; ++k)
      which += fmt::format("{}the {} between geoms {} and {} ({:.1f} mm)", k ? ", " : "",
                           open[k]->kind == TrajectoryJoint::Kind::Hinge ? "hinge" : "fixjoint", open[k]->geom0,
                           open[k]->geom1, open[k]->saved_gap_m * opt_.scale_mm_per_m);
    if (open.size() > 3) which += fmt::format(" and {} more", open.size() - 3);
    const double left_mm = widest_gap() * opt_.scale_mm_per_m;
    const SourceLocation at = open.front()->kind == TrajectoryJoint::Kind::Hinge
                                  ? scene_.hinges[static_cast<std::size_t>(open.front()->index)].location
                                  : scene_.fixjoints[static_cast<std::size_t>(open.front()->index)].location;
    diag_.warn("simulate",
               fmt::format("the scene was saved in mid-motion with {} joint{} pulled apart at print scale: {}. It settled "
                           "for {:.2f} s first, as Algodoo does when it starts, {}; the motion starts from there",
                           open.size(), open.size() == 1 ? "" : "s", which, out_.settle_s,
                           left_mm <= kJointGapMm ? std::string("which closed them")
                                                  : fmt::format("and {:.2f} mm is still open", left_mm)),
               at);
  }

  // The configuration of the last frame equals an earlier one after at least one full turn
  // of the driving motor (gear ratios such as 3:5 need several turns before it does).
  bool period_reached(const std::vector<double>& angle, double start, double tol) {
    if (!driver_ || std::fabs(angle.back() - start) < kTwoPi * 0.999) return false;
    const std::vector<Pose2>& now = out_.frames.back().poses;
    for (std::size_t f = 0; f + 1 < out_.frames.size(); ++f) {
      const double turned = std::fabs(angle.back() - angle[f]);
      if (turned < kTwoPi * 0.999) break;  // later frames are closer than one turn
      if (std::fabs(wrapped_angle_rad(angle.back() - angle[f])) > 0.05) continue;
      if (config_distance(out_.frames[f].poses, now) <= tol) {
        out_.period_found = true;
        out_.period_start_s = out_.frames[f].time_s;
        return true;
      }
    }
    return false;
  }

  const Scene& scene_;
  const SimulateOptions& opt_;
  Diagnostics& diag_;
  double L_;
  std::unique_ptr<b2World> world_;
  std::unique_ptr<Filter> filter_;
  b2Body* ground_ = nullptr;
  b2RevoluteJoint* driver_ = nullptr;
  bool warned_breakable_ = false;
  std::map<b2Body*, Pose2> body_pose_;
  std::vector<GeomInfo> infos_;
  std::vector<b2Joint*> b2joints_;
  std::vector<std::size_t> moving_, tracked_;
  double extent_m_ = 1.0;
  Vec2 centre_;
  Trajectory out_;
};

}  // namespace

Result<Trajectory> simulate(const Scene& scene, const SimulateOptions& options, Diagnostics& diagnostics) {
  return Simulation(scene, options, diagnostics).run();
}

}  // namespace mechfab
