#!/usr/bin/env python3
"""Generate the mechfab example scenes (Algodoo 2.1 ".phn" text files).

Usage:  python3 tools/gen_examples.py [--out DIR] [--only NAME[,NAME...]] [--quiet]

Every scene is designed in WORLD coordinates (metres, y up, angles CCW in
radians) and converted to Algodoo's local frames by the Scene class.  Before a
file is written the generator runs self-checks:

  * ids unique, joints reference existing geoms, anchors inside both outlines;
  * polygons simple, outer loop CCW, holes CW, area centroid at local (0,0);
  * no two geoms that can collide overlap at rest (polygon intersection test);
  * four-bar linkages: Grashof crank-rocker with the crank shortest, loop
    closure at rest (hinge anchors coincide in world coordinates);
  * gears: centre distance m(z1+z2)/2, teeth centred, clearance at rest and
    while rolling, and a single-flank rolling test (backlash taken up) that
    detects tip interference;
  * a kinematic sweep over one period of the drivers (Gauss-Newton solve of
    the hinge / motor / gear-ratio / slider constraints): no singular pose,
    no overlap between colliding geoms, everything stays above y = 0.5, the
    base box and the balanced 'still' plates stay clear of moving parts and
    hinges, and each scene's intent holds (e.g. A erases B, the arms cross
    the wheel axle, the slider stays captured, the wings flap symmetrically);
  * the written text is parsed back and compared with the model.

Parts created with collide=None get their collideSet from the sweep: one
layer bit (B..J) not used by any part they ever come within 0.25 m of.
A scene that fails a check is not written (an old copy is removed) and the
script exits with status 1.

Only the Python 3 standard library is used.  Nothing here is copied from
elsewhere; the involute formulas are the textbook ones.
"""

import argparse
import json
import math
import os
import re
import sys

# ---------------------------------------------------------------------------
# Small 2D vector helpers (points are tuples (x, y))
# ---------------------------------------------------------------------------


def add(a, b):
    return (a[0] + b[0], a[1] + b[1])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1])


def mul(a, s):
    return (a[0] * s, a[1] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1]


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]



def dist(a, b):
    return math.hypot(a[0] - b[0], a[1] - b[1])


def rot(p, ang):
    c, s = math.cos(ang), math.sin(ang)
    return (c * p[0] - s * p[1], s * p[0] + c * p[1])


def polar(r, ang, center=(0.0, 0.0)):
    return (center[0] + r * math.cos(ang), center[1] + r * math.sin(ang))


def lerp(a, b, t):
    return (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)


def angle_of(v):
    return math.atan2(v[1], v[0])


def mirror_x(p, x0=0.0):
    """Mirror a point about the vertical line x = x0."""
    return (2 * x0 - p[0], p[1])


def circle_intersection(c0, r0, c1, r1, left=True):
    """Intersection of two circles.  'left' picks the solution on the left of
    the directed line c0 -> c1.  Raises ValueError when they do not meet."""
    d = dist(c0, c1)
    if d > r0 + r1 or d < abs(r0 - r1) or d == 0:
        raise ValueError("circles do not intersect")
    a = (r0 * r0 - r1 * r1 + d * d) / (2 * d)
    h = math.sqrt(max(r0 * r0 - a * a, 0.0))
    u = mul(sub(c1, c0), 1.0 / d)
    base = add(c0, mul(u, a))
    n = (-u[1], u[0])
    return add(base, mul(n, h if left else -h))


# ---------------------------------------------------------------------------
# Polygon geometry.  A "shape" is a list of loops; loop 0 is the outer
# boundary (CCW), further loops are holes (CW).  Even-odd rule everywhere.
# ---------------------------------------------------------------------------


def loop_area(loop):
    s = 0.0
    n = len(loop)
    for i in range(n):
        x0, y0 = loop[i]
        x1, y1 = loop[(i + 1) % n]
        s += x0 * y1 - x1 * y0
    return 0.5 * s


def shape_area_centroid(loops):
    """Signed-area centroid of all loops together (holes have negative area)."""
    a_tot = cx = cy = 0.0
    for loop in loops:
        n = len(loop)
        for i in range(n):
            x0, y0 = loop[i]
            x1, y1 = loop[(i + 1) % n]
            c = x0 * y1 - x1 * y0
            a_tot += c
            cx += (x0 + x1) * c
            cy += (y0 + y1) * c
    a_tot *= 0.5
    return a_tot, (cx / (6 * a_tot), cy / (6 * a_tot))


def point_in_shape(p, loops):
    """Even-odd point in polygon test over all loops."""
    x, y = p
    inside = False
    for loop in loops:
        n = len(loop)
        j = n - 1
        for i in range(n):
            xi, yi = loop[i]
            xj, yj = loop[j]
            if (yi > y) != (yj > y):
                xc = xi + (y - yi) * (xj - xi) / (yj - yi)
                if xc > x:
                    inside = not inside
            j = i
    return inside


def point_seg_dist(p, a, b):
    ab = sub(b, a)
    l2 = dot(ab, ab)
    t = 0.0 if l2 == 0 else max(0.0, min(1.0, dot(sub(p, a), ab) / l2))
    return dist(p, add(a, mul(ab, t)))


def dist_to_boundary(p, loops):
    best = float("inf")
    for loop in loops:
        n = len(loop)
        for i in range(n):
            best = min(best, point_seg_dist(p, loop[i], loop[(i + 1) % n]))
    return best


def orient(a, b, c):
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def segments_cross(a, b, c, d):
    """Proper crossing of segments ab and cd (touching/collinear -> False)."""
    o1 = orient(a, b, c)
    o2 = orient(a, b, d)
    o3 = orient(c, d, a)
    o4 = orient(c, d, b)
    return ((o1 > 0) != (o2 > 0)) and ((o3 > 0) != (o4 > 0)) and \
        o1 != 0 and o2 != 0 and o3 != 0 and o4 != 0


def segments_touch(a, b, c, d, eps=1e-12):
    """Any contact between closed segments ab and cd (used for simplicity)."""
    o1 = orient(a, b, c)
    o2 = orient(a, b, d)
    o3 = orient(c, d, a)
    o4 = orient(c, d, b)
    if ((o1 > eps and o2 < -eps) or (o1 < -eps and o2 > eps)) and \
       ((o3 > eps and o4 < -eps) or (o3 < -eps and o4 > eps)):
        return True

    def on_seg(p, q, r):  # r collinear with pq, within its box?
        return min(p[0], q[0]) - eps <= r[0] <= max(p[0], q[0]) + eps and \
            min(p[1], q[1]) - eps <= r[1] <= max(p[1], q[1]) + eps
    if abs(o1) <= eps and on_seg(a, b, c):
        return True
    if abs(o2) <= eps and on_seg(a, b, d):
        return True
    if abs(o3) <= eps and on_seg(c, d, a):
        return True
    if abs(o4) <= eps and on_seg(c, d, b):
        return True
    return False


def shape_bbox(loops):
    xs = [p[0] for lp in loops for p in lp]
    ys = [p[1] for lp in loops for p in lp]
    return (min(xs), min(ys), max(xs), max(ys))


def bbox_gap(b0, b1):
    """Distance between two axis-aligned boxes (0 when they intersect)."""
    dx = max(b0[0] - b1[2], b1[0] - b0[2], 0.0)
    dy = max(b0[1] - b1[3], b1[1] - b0[3], 0.0)
    return math.hypot(dx, dy)


def edges_near(loops, box, margin):
    """Edges (a, b) of the shape whose bounding box comes within 'margin' of
    the axis-aligned box."""
    x0, y0, x1, y1 = box[0] - margin, box[1] - margin, box[2] + margin, box[3] + margin
    out = []
    for lp in loops:
        n = len(lp)
        for i in range(n):
            a = lp[i]
            b = lp[(i + 1) % n]
            if max(a[0], b[0]) < x0 or min(a[0], b[0]) > x1 or \
               max(a[1], b[1]) < y0 or min(a[1], b[1]) > y1:
                continue
            out.append((a, b))
    return out


def shapes_overlap(s0, s1, bb0=None, bb1=None):
    """True when the two shapes overlap with positive area: an edge of one
    properly crosses an edge of the other, or one lies inside the other."""
    bb0 = bb0 or shape_bbox(s0)
    bb1 = bb1 or shape_bbox(s1)
    if bbox_gap(bb0, bb1) > 0:
        return False
    inter = (max(bb0[0], bb1[0]), max(bb0[1], bb1[1]),
             min(bb0[2], bb1[2]), min(bb0[3], bb1[3]))
    e0 = edges_near(s0, inter, 1e-9)
    e1 = edges_near(s1, inter, 1e-9)
    for a, b in e0:
        ax0, ax1 = min(a[0], b[0]), max(a[0], b[0])
        ay0, ay1 = min(a[1], b[1]), max(a[1], b[1])
        for c, d in e1:
            if max(c[0], d[0]) < ax0 or min(c[0], d[0]) > ax1 or \
               max(c[1], d[1]) < ay0 or min(c[1], d[1]) > ay1:
                continue
            if segments_cross(a, b, c, d):
                return True
    # no crossing: containment?  test a few vertices of each loop
    for sa, sb in ((s0, s1), (s1, s0)):
        for lp in sa:
            for p in lp[:3]:
                if dist_to_boundary(p, sb) > 1e-9:
                    if point_in_shape(p, sb):
                        return True
                    break
    return False


def shapes_min_distance(s0, s1, limit=0.5):
    """Minimum distance between the boundaries of two shapes (vertex-segment
    both ways), only looking at parts within 'limit' of each other.  Returns
    'limit' when they are farther apart than that."""
    bb0, bb1 = shape_bbox(s0), shape_bbox(s1)
    if bbox_gap(bb0, bb1) >= limit:
        return limit
    best = limit
    for sa, sb, bba, bbb in ((s0, s1, bb0, bb1), (s1, s0, bb1, bb0)):
        ea = edges_near(sa, bbb, limit)
        eb = edges_near(sb, bba, limit)
        pts = [a for a, _ in ea]
        for p in pts:
            for c, d in eb:
                if min(c[0], d[0]) - best > p[0] or max(c[0], d[0]) + best < p[0] or \
                   min(c[1], d[1]) - best > p[1] or max(c[1], d[1]) + best < p[1]:
                    continue
                dd = point_seg_dist(p, c, d)
                if dd < best:
                    best = dd
    return best


def loop_is_simple(loops):
    """No two non-adjacent edges of the shape touch (within and across loops).
    Sweep over edges sorted by min x so large gear outlines stay fast."""
    edges = []
    for li, lp in enumerate(loops):
        n = len(lp)
        for i in range(n):
            a, b = lp[i], lp[(i + 1) % n]
            if a == b:
                return False
            edges.append((min(a[0], b[0]), max(a[0], b[0]), li, i, n, a, b))
    edges.sort()
    for k in range(len(edges)):
        x0, x1, li, i, n, a, b = edges[k]
        for m in range(k + 1, len(edges)):
            y0, y1, lj, j, nj, c, d = edges[m]
            if y0 > x1:
                break
            if li == lj and (j == (i + 1) % n or i == (j + 1) % n):
                # adjacent edges: only reject folding back onto each other
                shared = b if j == (i + 1) % n else a
                p = a if shared is b else b
                q = d if shared is c else c
                if abs(orient(shared, p, q)) < 1e-14 and \
                   dot(sub(p, shared), sub(q, shared)) > 0:
                    return False
                continue
            if segments_touch(a, b, c, d):
                return False
    return True


def rect_loop(cx, cy, w, h):
    """Axis-aligned rectangle, CCW."""
    return [(cx - w / 2, cy - h / 2), (cx + w / 2, cy - h / 2),
            (cx + w / 2, cy + h / 2), (cx - w / 2, cy + h / 2)]


def circle_loop(center, r, n=64, circumscribed=True):
    """Regular n-gon approximating a circle (circumscribed by default so that
    overlap tests are conservative)."""
    rr = r / math.cos(math.pi / n) if circumscribed else r
    return [polar(rr, 2 * math.pi * i / n, center) for i in range(n)]



# ---------------------------------------------------------------------------
# Involute spur gear outline
# ---------------------------------------------------------------------------

PRESSURE_ANGLE = math.radians(20.0)


def involute_fn(a):
    return math.tan(a) - a


class GearSpec(object):
    """Standard full-depth involute spur gear: module m, z teeth, pressure
    angle 20 deg, addendum m, dedendum 1.25 m.  'thin' is how far each flank
    is moved back along its normal (backlash): two meshing gears with thin = c/2
    each have a normal gap of c on both flanks when centred."""

    def __init__(self, m, z, thin):
        self.m = m
        self.z = z
        self.thin = thin
        self.r = m * z / 2.0                      # pitch radius
        self.rb = self.r * math.cos(PRESSURE_ANGLE)  # base radius
        self.ra = self.r + m                      # tip radius
        self.rf = self.r - 1.25 * m               # root radius
        self.pitch_angle = 2 * math.pi / z

    def half_angle(self, rho):
        """Half angular thickness of a tooth at radius rho (>= base radius)."""
        a_rho = math.acos(min(1.0, self.rb / rho))
        return (math.pi / (2 * self.z) + involute_fn(PRESSURE_ANGLE) -
                involute_fn(a_rho) - self.thin / self.rb)

    def outline(self, phase, center=(0.0, 0.0), n_flank=10):
        """CCW outline; 'phase' is the world angle of the axis of tooth 0.
        Per tooth: fillet (root -> flank), involute flank up, tip arc,
        involute flank down, fillet, root arc."""
        m, z = self.m, self.z
        rho0 = max(self.rb, self.rf)                # involute starts here
        fil = 0.15 * m                              # root fillet size
        rho_lo = max(rho0, self.rf + fil)           # lowest flank point used
        th_lo = self.half_angle(max(rho0, self.rb))  # radial flank below rb
        if self.half_angle(self.ra) <= 0.02 / self.ra:
            raise ValueError("pointed teeth (z=%d)" % z)
        # radii of the flank points, denser near the tip where curvature is low
        radii = []
        for k in range(n_flank):
            t = k / (n_flank - 1.0)
            radii.append(rho_lo + (self.ra - rho_lo) * t)

        def flank_angle(rho):
            return self.half_angle(rho) if rho >= self.rb else th_lo

        # one tooth in its own frame (tooth axis along +x), CCW order
        tooth = []
        # fillet from the root circle into the right flank (angle < 0 side):
        corner = (self.rf, -th_lo if self.rf < self.rb else -self.half_angle(self.rf))
        root_pt = polar(self.rf, corner[1] - fil / self.rf)
        flank_pt = polar(rho_lo, -flank_angle(rho_lo))
        cpt = polar(corner[0], corner[1])
        for t in (0.0, 0.35, 0.7):
            # quadratic Bezier root_pt -> cpt -> flank_pt approximates the arc
            p = add(add(mul(root_pt, (1 - t) ** 2), mul(cpt, 2 * t * (1 - t))),
                    mul(flank_pt, t * t))
            tooth.append(p)
        for rho in radii:                           # right flank, going up
            tooth.append(polar(rho, -flank_angle(rho)))
        th_a = self.half_angle(self.ra)
        for k in (1, 2):                            # tip arc
            tooth.append(polar(self.ra, -th_a + 2 * th_a * k / 3.0))
        for rho in reversed(radii):                 # left flank, going down
            tooth.append(polar(rho, flank_angle(rho)))
        for t in (0.7, 0.35, 0.0):                  # mirrored fillet
            p = add(add(mul(root_pt, (1 - t) ** 2), mul(cpt, 2 * t * (1 - t))),
                    mul(flank_pt, t * t))
            tooth.append((p[0], -p[1]))
        # root arc to the next tooth: intermediate points
        a_end = -(corner[1] - fil / self.rf)        # angle of last fillet point
        a_next = self.pitch_angle + (corner[1] - fil / self.rf)
        for k in (1, 2):
            tooth.append(polar(self.rf, a_end + (a_next - a_end) * k / 3.0))
        pts = []
        for i in range(z):
            ang = phase + i * self.pitch_angle
            for p in tooth:
                q = rot(p, ang)
                pts.append((center[0] + q[0], center[1] + q[1]))
        return pts


def tooth_phase_fraction(z, phi, beta):
    """Fraction of a pitch by which the tooth axis phi sits past the line of
    centres beta (pointing to the mating gear)."""
    return (z * (phi - beta) / (2 * math.pi)) % 1.0


def mating_phase(spec1, phi1, c1, spec2, c2):
    """Tooth-axis angle of gear 2 so that it meshes centred (equal backlash on
    both flanks) with gear 1 whose tooth axis is at phi1.  Condition: the
    tooth phase fractions seen along the line of centres add up to 1/2."""
    beta = angle_of(sub(c2, c1))
    t1 = tooth_phase_fraction(spec1.z, phi1, beta)
    t2 = (0.5 - t1) % 1.0
    return beta + math.pi + 2 * math.pi * t2 / spec2.z


def mesh_phase_error(spec1, phi1, c1, spec2, phi2, c2):
    """Deviation (fraction of a pitch) from the centred meshing condition."""
    beta = angle_of(sub(c2, c1))
    t = tooth_phase_fraction(spec1.z, phi1, beta) + \
        tooth_phase_fraction(spec2.z, phi2, beta + math.pi)
    e = (t - 0.5) % 1.0
    return min(e, 1.0 - e)


# ---------------------------------------------------------------------------
# Number formatting for the .phn text
# ---------------------------------------------------------------------------

ROUND = 10  # decimals written; every check runs on the rounded values


def rnd(x):
    v = round(x, ROUND)
    return 0.0 if v == 0 else v


def fmt(x):
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    if x == float("inf"):
        return "+inf"
    s = ("%." + str(ROUND) + "f") % rnd(x)
    s = s.rstrip("0").rstrip(".")
    if s in ("-0", ""):
        s = "0"
    return s


def fmt_vec(v):
    return "[" + ", ".join(fmt(c) for c in v) + "]"


# ---------------------------------------------------------------------------
# Scene model
# ---------------------------------------------------------------------------

NEW = "new-body"      # body=NEW: the geom gets its own rigid body
BROWN = (0.55, 0.36, 0.20)


class Geom(object):
    def __init__(self, kind, name, color):
        self.kind = kind          # 'box' | 'circle' | 'polygon'
        self.name = name
        self.color = color
        self.gid = None
        self.eid = None
        self.body = None          # 0 = background, else rigid-body id
        self.pos = (0.0, 0.0)
        self.angle = 0.0
        self.size = None          # box (w, h)
        self.radius = None        # circle
        self.loops = None         # polygon, LOCAL coordinates
        self.collide = 1
        self.glued = False
        self.density = 2.0
        self.friction = 0.5
        self.restitution = 0.2
        self.zdepth = 0
        self.role = "part"        # 'part' | 'base' | 'guide' | 'still'
        self.gear = None          # GearSpec for gears
        self.gear_phase = None    # world angle of the axis of tooth 0
        self.gear_center = None

    def to_world(self, p):
        return add(self.pos, rot(p, self.angle))

    def to_local(self, w):
        return rot(sub(w, self.pos), -self.angle)

    def world_shape(self, n_circle=64):
        """Outline in world coordinates at rest (list of loops)."""
        if self.kind == "box":
            w, h = self.size
            return [[self.to_world(p) for p in rect_loop(0, 0, w, h)]]
        if self.kind == "circle":
            return [circle_loop(self.pos, self.radius, n_circle)]
        return [[self.to_world(p) for p in lp] for lp in self.loops]

    def contains(self, w, margin):
        """Is world point w inside the outline with at least 'margin' to the
        edge?  Returns (inside, distance to edge)."""
        if self.kind == "circle":
            d = self.radius - dist(w, self.pos)
            return d >= margin, d
        shape = self.world_shape()
        inside = point_in_shape(w, shape)
        d = dist_to_boundary(w, shape)
        return inside and d >= margin, d if inside else -d


class Joint(object):
    def __init__(self, kind, g0, g1, wpos):
        self.kind = kind          # 'hinge' | 'fix'
        self.g0 = g0
        self.g1 = g1              # None = background
        self.wpos = wpos          # world anchor at rest
        self.p0 = None            # local anchors (filled by Scene.finish)
        self.p1 = None
        self.motor = False
        self.speed = 1.0
        self.torque = 100.0
        self.ccw = True
        self.eid = None
        self.color = (0.25, 0.25, 0.25)


class Scene(object):
    def __init__(self, name, title, comment):
        self.name = name
        self.title = title
        self.comment = comment
        self.geoms = []
        self.joints = []
        self.meshes = []          # (gear geom 1, gear geom 2)
        self.mesh_carriers = {}   # (id(geom 1), id(geom 2)) -> geom whose body carries both axles
        self.fourbars = []        # dicts, see add_fourbar
        self.sliders = []         # (geom, direction)
        self.pin_slots = []       # (pin geom, slider geom, point on slot axis, slot dir)
        self.period = 2 * math.pi  # radians of the main motor for the sweep
        self.samples = 72
        self.exclude = []         # geoms listed in the sidecar (drivers)
        self.intents = []         # (description, fn(checker) -> (ok, detail))
        self.notes = []
        self._next_gid = 1
        self._next_eid = 100
        self._z = 0
        self.planes = []
        for pos, ang in (((-1000.0, 0.0), 0.0), ((0.0, -1000.0), math.pi / 2),
                         ((1000.0, 0.0), math.pi), ((0.0, 1000.0), -math.pi / 2)):
            self.planes.append((self._gid(), self._eid(), pos, ang))

    # -- id counters --------------------------------------------------------
    def _gid(self):
        g = self._next_gid
        self._next_gid += 1
        return g

    def _eid(self):
        e = self._next_eid
        self._next_eid += 1
        return e

    # -- geoms --------------------------------------------------------------
    def _add(self, g, body, collide):
        g.gid = self._gid()
        g.eid = self._eid()
        self._z += 1
        g.zdepth = self._z
        if body == NEW:
            g.body = g.eid         # Algodoo uses an entity id as body id
        elif isinstance(body, Geom):
            g.body = body.body     # welded to that geom's rigid body
        else:
            g.body = int(body)
        g.collide = collide
        self.geoms.append(g)
        return g

    def box(self, name, center, w, h, angle=0.0, color=(0.6, 0.6, 0.6),
            body=NEW, collide=None):
        g = Geom("box", name, color)
        g.pos = center
        g.angle = angle
        g.size = (w, h)
        return self._add(g, body, collide)

    def bar(self, name, p, q, width=0.25, ext=0.15, color=(0.6, 0.6, 0.6),
            body=NEW, collide=None):
        """Straight bar (box) whose hinge points p, q lie on its axis, 'ext'
        from the ends; width 0.25 keeps anchors 0.125 m from the long edges."""
        c = lerp(p, q, 0.5)
        return self.box(name, c, dist(p, q) + 2 * ext, width, angle_of(sub(q, p)),
                        color, body, collide)

    def circle(self, name, center, r, color=(0.6, 0.6, 0.6), body=NEW, collide=None):
        g = Geom("circle", name, color)
        g.pos = center
        g.radius = r
        return self._add(g, body, collide)

    def polygon(self, name, world_loops, color=(0.6, 0.6, 0.6), body=NEW,
                collide=None):
        """Polygon given in world coordinates; pos becomes the area centroid
        and the stored loops are relative to it (angle 0)."""
        # normalise orientation: outer loop CCW, holes CW
        world_loops = [lp if (loop_area(lp) > 0) == (i == 0) else lp[::-1]
                       for i, lp in enumerate(world_loops)]
        _, c = shape_area_centroid(world_loops)
        c = (rnd(c[0]), rnd(c[1]))
        loops = [[(rnd(p[0] - c[0]), rnd(p[1] - c[1])) for p in lp] for lp in world_loops]
        # recentre once more on the rounded coordinates (error ~1e-11)
        _, c2 = shape_area_centroid(loops)
        g = Geom("polygon", name, color)
        g.pos = (c[0] + c2[0], c[1] + c2[1])
        g.loops = [[(rnd(p[0] - c2[0]), rnd(p[1] - c2[1])) for p in lp] for lp in loops]
        return self._add(g, body, collide)

    def gear(self, name, spec, center, phase, color, body=NEW, collide=1):
        g = self.polygon(name, [spec.outline(phase, center)], color, body, collide)
        g.gear = spec
        g.gear_phase = phase
        g.gear_center = center
        return g

    def base_box(self, center, w=1.4, h=0.4):
        """The chassis base of the paper: a small brown box glued to the
        background that nothing hinges to; collides with nothing."""
        g = self.box("base", center, w, h, 0.0, BROWN, body=0, collide=0)
        g.glued = True
        g.role = "base"
        return g

    # -- joints -------------------------------------------------------------
    def hinge(self, g0, g1, wpos, motor=None, color=(0.2, 0.2, 0.2)):
        """Hinge at world point wpos; g1=None means the background.
        motor = (speed rad/s, ccw bool, torque N*m) or None."""
        j = Joint("hinge", g0, g1, wpos)
        j.eid = self._eid()
        j.color = color
        if motor:
            j.motor = True
            j.speed, j.ccw, j.torque = motor
            j.color = (0.85, 0.15, 0.15)      # motors drawn red
        self.joints.append(j)
        return j

    def fix(self, g0, g1, wpos):
        j = Joint("fix", g0, g1, wpos)
        j.eid = self._eid()
        self.joints.append(j)
        return j

    # -- kinematic annotations (not written to the file) ---------------------
    def mesh(self, g1, g2, carrier=None):
        """g1 and g2 mesh; with a carrier (the rigid body both gear axles are
        on), their angles relative to the carrier keep the ratio."""
        self.meshes.append((g1, g2))
        if carrier is not None:
            self.mesh_carriers[(id(g1), id(g2))] = carrier

    def still(self, g):
        """This part is expected to stay at rest (balanced, untouched)."""
        g.role = "still"

    def slider(self, g, direction):
        self.sliders.append((g, direction))

    def pin_slot(self, pin, slider, point, direction):
        self.pin_slots.append((pin, slider, point, direction))

    def intent(self, description, fn):
        """A property the scene is built to show, checked on the kinematic
        sweep: fn(checker) -> (ok, detail)."""
        self.intents.append((description, fn))

    def add_fourbar(self, name, O, P, Q, G, crank_geom):
        """Crank-rocker: ground pivots O (crank) and G (rocker), crank pin P,
        coupler-rocker joint Q (all world points at rest)."""
        self.fourbars.append(dict(name=name, O=O, P=P, Q=Q, G=G, crank=crank_geom))

    # -- finishing ------------------------------------------------------------
    def finish(self):
        """Convert joint anchors to local coordinates (rounded)."""
        for j in self.joints:
            l0 = j.g0.to_local(j.wpos)
            j.p0 = (rnd(l0[0]), rnd(l0[1]))
            if j.g1 is None:
                j.p1 = (rnd(j.wpos[0]), rnd(j.wpos[1]))
            else:
                l1 = j.g1.to_local(j.wpos)
                j.p1 = (rnd(l1[0]), rnd(l1[1]))
        for g in self.geoms:
            g.pos = (rnd(g.pos[0]), rnd(g.pos[1]))
            g.angle = rnd(g.angle)

    def body_com(self, body):
        """Centre of mass of a rigid body made of several geoms (uniform
        density; overlapping geoms count twice, as in the simulators)."""
        m = cx = cy = 0.0
        for g in self.geoms:
            if g.body != body:
                continue
            if g.kind == "box":
                a = g.size[0] * g.size[1]
            elif g.kind == "circle":
                a = math.pi * g.radius ** 2
            else:
                a = shape_area_centroid(g.loops)[0]
            a *= g.density
            m += a
            cx += a * g.pos[0]
            cy += a * g.pos[1]
        return (cx / m, cy / m)

    def moving_bodies(self):
        out = []
        for g in self.geoms:
            if g.body != 0 and g.body not in out:
                out.append(g.body)
        return out

    def motors(self):
        return [j for j in self.joints if j.kind == "hinge" and j.motor]

    def hinged_pairs(self):
        s = set()
        for j in self.joints:
            if j.kind == "hinge" and j.g1 is not None:
                s.add((j.g0.gid, j.g1.gid))
                s.add((j.g1.gid, j.g0.gid))
        return s


# ---------------------------------------------------------------------------
# .phn writer
# ---------------------------------------------------------------------------


def block(head, props):
    """One Thyme statement: props is a list of (key, value-text)."""
    lines = [head + " {"]
    for i, (k, v) in enumerate(props):
        lines.append("    %s := %s%s" % (k, v, ";" if i < len(props) - 1 else ""))
    lines.append("};")
    return "\n".join(lines)


def color_text(c):
    return fmt_vec((c[0], c[1], c[2], 1.0))


def geom_props(g):
    p = [("geomID", fmt(g.gid)), ("entityID", fmt(g.eid)), ("body", fmt(g.body))]
    if g.kind == "polygon":
        p.insert(0, ("surfaces", "[" + ", ".join(
            "[" + ", ".join(fmt_vec(q) for q in lp) + "]" for lp in g.loops) + "]"))
    p += [("pos", fmt_vec(g.pos)), ("angle", fmt(g.angle))]
    if g.kind == "box":
        p.append(("size", fmt_vec(g.size)))
    if g.kind == "circle":
        p.append(("radius", fmt(g.radius)))
    p += [("density", fmt(g.density)), ("friction", fmt(g.friction)),
          ("restitution", fmt(g.restitution)), ("collideSet", fmt(g.collide)),
          ("heteroCollide", "false"), ("glued", fmt(g.glued)),
          ("color", color_text(g.color)), ("zDepth", fmt(g.zdepth)),
          ("layer", "0"), ("vel", "[0, 0]"), ("angvel", "0"),
          ("killer", "false"), ("timeToLive", "+inf"),
          ("onCollide", "(e)=>{}")]
    return p


def write_phn(sc, path):
    out = []
    out.append("\ufeff// FileVersion 21")
    out.append("// Algodoo scene created by mechfab tools/gen_examples.py")
    out.append("// mechfab example: " + sc.comment)
    out.append("")
    out.append("FileInfo -> {\n    title = \"%s\";\n    author = \"mechfab\";\n"
               "    version = 21\n};" % sc.title)
    out.append("Sim -> {\n    gravitySwitch = true;\n    gravityStrength = 9.8000002;\n"
               "    gravityAngleOffset = 0;\n    frequency = 60\n};")
    out.append(block("Scene.addLayer", [("visible", "true"), ("color", "[1, 1, 1, 1]"),
                                        ("id", "0"), ("dynamic", "true")]))
    for gid, eid, pos, ang in sc.planes:
        out.append(block("Scene.addPlane", [
            ("geomID", fmt(gid)), ("entityID", fmt(eid)), ("body", "0"),
            ("pos", fmt_vec(pos)), ("angle", fmt(ang)), ("killer", "true"),
            ("collideSet", "1023"), ("heteroCollide", "false"), ("glued", "false"),
            ("friction", "0.5"), ("restitution", "0.5"),
            ("color", "[0.1, 0.1, 0.1, 1]"), ("zDepth", "0"), ("layer", "0"),
            ("timeToLive", "+inf"), ("onCollide", "(e)=>{}")]))
    head = {"box": "Scene.addBox", "circle": "Scene.addCircle", "polygon": "Scene.addPolygon"}
    for g in sc.geoms:
        out.append(block(head[g.kind], geom_props(g)))
    z = len(sc.geoms)
    for j in sc.joints:
        z += 1
        props = [("geom0", fmt(j.g0.gid)), ("geom0pos", fmt_vec(j.p0)),
                 ("geom1", fmt(0 if j.g1 is None else j.g1.gid)),
                 ("geom1pos", fmt_vec(j.p1))]
        if j.kind == "hinge":
            props += [("motor", fmt(j.motor)), ("motorSpeed", fmt(j.speed)),
                      ("motorTorque", fmt(j.torque)), ("ccw", fmt(j.ccw)),
                      ("impulseLimit", "+inf"), ("autoBrake", "false"),
                      ("entityID", fmt(j.eid)), ("size", "0.2"),
                      ("color", color_text(j.color)), ("zDepth", fmt(z)),
                      ("layer", "0")]
            out.append(block("Scene.addHinge", props))
        else:
            props += [("entityID", fmt(j.eid)), ("size", "0.2"),
                      ("color", color_text((0.3, 0.3, 0.3))), ("zDepth", fmt(z)),
                      ("layer", "0")]
            out.append(block("Scene.addFixjoint", props))
    text = "\n".join(out) + "\n"
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)
    return text


# ---------------------------------------------------------------------------
# Read-back check: a tiny parser for the subset written above
# ---------------------------------------------------------------------------


def parse_value(s):
    s = s.strip()
    if s.startswith("["):
        depth = 0
        items, cur = [], ""
        for ch in s[1:-1]:
            if ch == "[":
                depth += 1
            elif ch == "]":
                depth -= 1
            if ch == "," and depth == 0:
                items.append(cur)
                cur = ""
            else:
                cur += ch
        if cur.strip():
            items.append(cur)
        return [parse_value(i) for i in items]
    if s in ("true", "false"):
        return s == "true"
    if s == "+inf":
        return float("inf")
    if re.match(r"^-?\d+$", s):
        return int(s)
    if re.match(r"^-?\d+\.\d+$", s):
        return float(s)
    return s


def read_back(text):
    """Split into statements and parse 'key := value' pairs.  Checks the
    dialect rules (BOM, header, '};' terminators, plain decimal numbers)."""
    errors = []
    if not text.startswith("\ufeff// FileVersion 21\n"):
        errors.append("bad header")
    if re.search(r"\d[eE][-+]?\d", text):
        errors.append("exponent notation found")
    stmts = []
    body = text.lstrip("\ufeff")
    for m in re.finditer(r"^(Scene\.add\w+|FileInfo|Sim) (?:-> )?\{\n(.*?)\n\};$",
                         body, re.S | re.M):
        props = {}
        lines = m.group(2).split("\n")
        for i, ln in enumerate(lines):
            ln = ln.strip()
            if i < len(lines) - 1:
                if not ln.endswith(";"):
                    errors.append("missing ';' in " + m.group(1))
                ln = ln[:-1]
            elif ln.endswith(";"):
                errors.append("trailing ';' on last property in " + m.group(1))
            sep = " := " if " := " in ln else " = "
            k, v = ln.split(sep, 1)
            props[k.strip()] = v if k.strip() == "onCollide" else parse_value(v)
        stmts.append((m.group(1), props))
    n_blocks = len(re.findall(r"^\};$", body, re.M))
    if n_blocks != len(stmts):
        errors.append("unparsed statements: %d blocks vs %d parsed" % (n_blocks, len(stmts)))
    return stmts, errors


# ---------------------------------------------------------------------------
# Kinematics: poses of all rigid bodies as functions of time
# ---------------------------------------------------------------------------
#
# Each moving body b has a pose q_b = (tx, ty, th): a world point p of the
# body at rest moves to R(th) p + (tx, ty).  Constraints:
#   hinge:       X_b0(a) - X_b1(a) = 0                  (2 equations)
#   motor:       th_b0 - th_b1 = +-speed * t            (1)
#   gear mesh:   z1 th_1 + z2 th_2 = 0  (both on fixed axles)  (1)
#   still part:  th = 0                                 (1)
#   slider:      th = 0, n . t = 0                      (2)
#   pin in slot: n(th_s) . (X_pin(p) - X_s(s0)) = 0     (1)
# Solved by Gauss-Newton with an analytic Jacobian, warm-started along t.


def solve_linear(A, b):
    """Gaussian elimination with partial pivoting (A is modified)."""
    n = len(A)
    M = [A[i][:] + [b[i]] for i in range(n)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(M[r][c]))
        if abs(M[p][c]) < 1e-300:
            raise ZeroDivisionError
        M[c], M[p] = M[p], M[c]
        inv = 1.0 / M[c][c]
        for r in range(c + 1, n):
            f = M[r][c] * inv
            if f != 0.0:
                row_r, row_c = M[r], M[c]
                for k in range(c, n + 1):
                    row_r[k] -= f * row_c[k]
    x = [0.0] * n
    for r in range(n - 1, -1, -1):
        s = M[r][n] - sum(M[r][k] * x[k] for k in range(r + 1, n))
        x[r] = s / M[r][r]
    return x


class Kinematics(object):
    def __init__(self, sc):
        self.sc = sc
        self.bodies = sc.moving_bodies()
        self.index = dict((b, i) for i, b in enumerate(self.bodies))
        self.n = 3 * len(self.bodies)
        mot = sc.motors()
        self.main = mot[0] if mot else None

    def col(self, body):
        return None if body == 0 else 3 * self.index[body]

    @staticmethod
    def xform(q, c, p):
        """World position of rest-world point p of the body with pose at q[c]."""
        if c is None:
            return p
        tx, ty, th = q[c], q[c + 1], q[c + 2]
        cs, sn = math.cos(th), math.sin(th)
        return (cs * p[0] - sn * p[1] + tx, sn * p[0] + cs * p[1] + ty)

    @staticmethod
    def dxform(q, c, p):
        """d X / d th for the same point."""
        th = q[c + 2]
        cs, sn = math.cos(th), math.sin(th)
        return (-sn * p[0] - cs * p[1], cs * p[0] - sn * p[1])

    def equations(self, q, t):
        """Residual vector and Jacobian rows (as sparse dicts)."""
        sc = self.sc
        res, rows = [], []

        def angle_eq(coeffs, target):
            r = -target
            row = {}
            for body, k in coeffs:
                c = self.col(body)
                if c is not None:
                    r += k * q[c + 2]
                    row[c + 2] = row.get(c + 2, 0.0) + k
            res.append(r)
            rows.append(row)

        for j in sc.joints:
            if j.kind != "hinge":
                continue
            b0 = j.g0.body
            b1 = 0 if j.g1 is None else j.g1.body
            if b0 == b1:
                continue
            c0, c1 = self.col(b0), self.col(b1)
            x0 = self.xform(q, c0, j.wpos)
            x1 = self.xform(q, c1, j.wpos)
            for k in (0, 1):
                row = {}
                if c0 is not None:
                    row[c0 + k] = 1.0
                    row[c0 + 2] = self.dxform(q, c0, j.wpos)[k]
                if c1 is not None:
                    row[c1 + k] = row.get(c1 + k, 0.0) - 1.0
                    row[c1 + 2] = row.get(c1 + 2, 0.0) - self.dxform(q, c1, j.wpos)[k]
                res.append(x0[k] - x1[k])
                rows.append(row)
            if j.motor:
                sgn = 1.0 if j.ccw else -1.0
                angle_eq([(b0, 1.0), (b1, -1.0)], sgn * j.speed * t)
        for g1, g2 in sc.meshes:
            terms = [(g1.body, float(g1.gear.z)), (g2.body, float(g2.gear.z))]
            carrier = sc.mesh_carriers.get((id(g1), id(g2)))
            if carrier is not None:
                terms.append((carrier.body, -float(g1.gear.z + g2.gear.z)))
            angle_eq(terms, 0.0)
        done = set()
        for g in sc.geoms:
            if g.role == "still" and g.body not in done:
                done.add(g.body)
                angle_eq([(g.body, 1.0)], 0.0)
        for g, d in sc.sliders:
            angle_eq([(g.body, 1.0)], 0.0)
            c = self.col(g.body)
            n = (-d[1], d[0])
            res.append(n[0] * q[c] + n[1] * q[c + 1])
            rows.append({c: n[0], c + 1: n[1]})
        for pin, sl, s0, d in sc.pin_slots:
            cp, cs = self.col(pin.body), self.col(sl.body)
            n0 = (-d[1], d[0])
            th = q[cs + 2]
            n = rot(n0, th)
            dn = rot(n0, th + math.pi / 2)
            xp = self.xform(q, cp, pin.pos)
            xs = self.xform(q, cs, s0)
            diff = sub(xp, xs)
            res.append(dot(n, diff))
            row = {}
            dxp = self.dxform(q, cp, pin.pos)
            row[cp] = n[0]
            row[cp + 1] = n[1]
            row[cp + 2] = dot(n, dxp)
            dxs = self.dxform(q, cs, s0)
            row[cs] = row.get(cs, 0.0) - n[0]
            row[cs + 1] = row.get(cs + 1, 0.0) - n[1]
            row[cs + 2] = row.get(cs + 2, 0.0) - dot(n, dxs) + dot(dn, diff)
            rows.append(row)
        return res, rows

    def normal_matrix(self, rows):
        n = self.n
        A = [[0.0] * n for _ in range(n)]
        for row in rows:
            items = list(row.items())
            for i, a in items:
                Ai = A[i]
                for k, b in items:
                    Ai[k] += a * b
        return A

    def solve(self, q, t, iters=30):
        q = q[:]
        for _ in range(iters):
            res, rows = self.equations(q, t)
            err = max(abs(r) for r in res) if res else 0.0
            if err < 1e-12:
                break
            A = self.normal_matrix(rows)
            g = [0.0] * self.n
            for r, row in zip(res, rows):
                for i, a in row.items():
                    g[i] -= a * r
            for i in range(self.n):
                A[i][i] += 1e-12
            dq = solve_linear(A, g)
            q = [a + b for a, b in zip(q, dq)]
        res, rows = self.equations(q, t)
        err = max(abs(r) for r in res) if res else 0.0
        return q, err, rows

    def min_singular(self, rows):
        """Smallest singular value of the Jacobian (inverse iteration on
        J^T J).  Near zero = singular pose or an unconstrained body."""
        A = self.normal_matrix(rows)
        n = self.n
        if n == 0:
            return 1.0
        x = [1.0 / math.sqrt(n)] * n
        lam = 0.0
        for _ in range(12):
            try:
                y = solve_linear([r[:] for r in A], x)
            except ZeroDivisionError:
                return 0.0
            ny = math.sqrt(sum(v * v for v in y))
            if ny == 0:
                return 0.0
            lam = 1.0 / ny
            x = [v / ny for v in y]
        return math.sqrt(max(lam, 0.0))

    def sweep(self):
        """Poses at sc.samples+1 times over one period.  Returns a list of
        (t, q) plus the worst residual and smallest singular value."""
        sc = self.sc
        speed = self.main.speed if self.main else 1.0
        T = sc.period / speed
        q = [0.0] * self.n
        out = []
        worst_err, worst_sv = 0.0, float("inf")
        prev = None
        for k in range(sc.samples + 1):
            t = T * k / sc.samples
            guess = q
            if prev is not None:  # linear predictor
                guess = [2 * a - b for a, b in zip(q, prev)]
            qn, err, rows = self.solve(guess, t)
            if err > 1e-8:       # retry from the previous pose
                qn, err, rows = self.solve(q, t, iters=60)
            prev, q = q, qn
            worst_err = max(worst_err, err)
            if k % 3 == 0:
                worst_sv = min(worst_sv, self.min_singular(rows))
            out.append((t, q))
        return out, worst_err, worst_sv

    def body_xform(self, q, body):
        c = self.col(body)
        if c is None:
            return (0.0, 0.0, 0.0)
        return (q[c], q[c + 1], q[c + 2])


def place_shape(shape, pose):
    tx, ty, th = pose
    if tx == 0 and ty == 0 and th == 0:
        return shape
    cs, sn = math.cos(th), math.sin(th)
    return [[(cs * x - sn * y + tx, sn * x + cs * y + ty) for x, y in lp] for lp in shape]


# ---------------------------------------------------------------------------
# Checks
# ---------------------------------------------------------------------------

ANCHOR_MARGIN = 0.1     # hinge anchors at least this far inside outlines
FIX_MARGIN = 0.02       # fixjoint anchors (small decorative parts)
AXLE_CLEARANCE = 0.15   # still plates keep this far from other parts' hinges
Y_MIN = 0.5             # everything stays above this height
CONFLICT_MARGIN = 0.25  # parts closer than this must not share a collide bit


class Checker(object):
    def __init__(self, sc, verbose=True):
        self.sc = sc
        self.verbose = verbose
        self.errors = []
        self.info = {}

    def fail(self, msg):
        self.errors.append(msg)

    def log(self, msg):
        if self.verbose:
            print("    " + msg)

    # -- static checks --------------------------------------------------------
    def check_ids(self):
        sc = self.sc
        gids = [p[0] for p in sc.planes] + [g.gid for g in sc.geoms]
        eids = [p[1] for p in sc.planes] + [g.eid for g in sc.geoms] + \
            [j.eid for j in sc.joints]
        if len(set(gids)) != len(gids) or min(gids) <= 0:
            self.fail("geomIDs not unique/positive")
        if len(set(eids)) != len(eids):
            self.fail("entityIDs not unique")
        known = set(g.gid for g in sc.geoms)
        for j in sc.joints:
            if j.g0.gid not in known or (j.g1 is not None and j.g1.gid not in known):
                self.fail("joint %d references a missing geom" % j.eid)
            if j.kind == "fix" and j.g1 is not None and j.g0.body != j.g1.body:
                self.fail("fixjoint %d joins different bodies" % j.eid)
            if j.kind == "hinge" and j.g1 is not None and j.g0.body == j.g1.body:
                self.fail("hinge %d inside one rigid body" % j.eid)
        for g in sc.geoms:
            if g.body == 0 and g.role not in ("base", "guide"):
                self.fail("%s: unexpected background geom" % g.name)

    def check_polygons(self):
        for g in self.sc.geoms:
            if g.kind != "polygon":
                continue
            area, c = shape_area_centroid(g.loops)
            if loop_area(g.loops[0]) <= 0:
                self.fail("%s: outer loop not CCW" % g.name)
            for h in g.loops[1:]:
                if loop_area(h) >= 0:
                    self.fail("%s: hole not CW" % g.name)
                if not point_in_shape(h[0], [g.loops[0]]):
                    self.fail("%s: hole outside outer loop" % g.name)
            if abs(c[0]) > 1e-9 or abs(c[1]) > 1e-9:
                self.fail("%s: centroid (%g, %g) not at local origin" % (g.name, c[0], c[1]))
            if not loop_is_simple(g.loops):
                self.fail("%s: polygon not simple" % g.name)

    def world_anchor(self, g, p):
        return p if g is None else g.to_world(p)

    def check_joints(self):
        """Anchors inside both outlines; written anchors coincide in world
        coordinates (loop closure at rest)."""
        worst = 0.0
        for j in self.sc.joints:
            w0 = self.world_anchor(j.g0, j.p0)
            w1 = self.world_anchor(j.g1, j.p1)
            worst = max(worst, dist(w0, w1))
            for g in (j.g0, j.g1):
                if g is None:
                    continue
                ok, d = g.contains(w0, ANCHOR_MARGIN if j.kind == "hinge" else FIX_MARGIN)
                if not ok:
                    self.fail("%s anchor at (%.3f, %.3f) not inside %s (edge distance %.3f)"
                              % (j.kind, w0[0], w0[1], g.name, d))
        if worst > 1e-6:
            self.fail("joint anchors do not coincide (%.2e m)" % worst)
        self.info["closure"] = worst

    def check_fourbars(self):
        rows = []
        for fb in self.sc.fourbars:
            a = dist(fb["O"], fb["P"])   # crank
            b = dist(fb["P"], fb["Q"])   # coupler
            c = dist(fb["G"], fb["Q"])   # rocker
            d = dist(fb["O"], fb["G"])   # ground
            ls = sorted([a, b, c, d])
            grashof = ls[0] + ls[3] <= ls[1] + ls[2] - 1e-9
            crank_shortest = a < min(b, c, d) - 1e-9
            if not (grashof and crank_shortest):
                self.fail("four-bar %s is not a Grashof crank-rocker "
                          "(crank %.3f coupler %.3f rocker %.3f ground %.3f)"
                          % (fb["name"], a, b, c, d))
            # transmission angle extremes (crank along the ground line)
            mus = []
            for x in (d - a, d + a):
                cm = (b * b + c * c - x * x) / (2 * b * c)
                mus.append(math.degrees(math.acos(max(-1.0, min(1.0, cm)))))
            dev = max(abs(90 - m) for m in mus)
            if dev > 60:
                self.fail("four-bar %s: poor transmission angle (%.0f..%.0f deg)"
                          % (fb["name"], mus[0], mus[1]))
            # the four points must be hinge locations at rest
            locs = [j.wpos for j in self.sc.joints if j.kind == "hinge"]
            for key in "OPQG":
                if min(dist(fb[key], w) for w in locs) > 1e-9:
                    self.fail("four-bar %s: point %s is not a hinge" % (fb["name"], key))
            rows.append((fb["name"], a, b, c, d, ls[0] + ls[3], ls[1] + ls[2], mus))
            self.log("four-bar %-10s crank %.3f coupler %.3f rocker %.3f ground %.3f | "
                     "s+l=%.3f <= p+q=%.3f | transmission %.0f..%.0f deg"
                     % (fb["name"], a, b, c, d, ls[0] + ls[3], ls[1] + ls[2], mus[0], mus[1]))
        self.info["fourbars"] = rows

    # -- kinematic sweep -------------------------------------------------------
    def run_sweep(self):
        sc = self.sc
        kin = Kinematics(sc)
        self.kin = kin
        poses, err, sv = kin.sweep()
        self.poses = poses
        self.info["sweep_residual"] = err
        self.info["sweep_min_sv"] = sv
        self.log("kinematic sweep: %d bodies, %d samples, max residual %.1e, "
                 "min singular value %.3f" % (len(kin.bodies), len(poses), err, sv))
        if err > 1e-7:
            self.fail("kinematic sweep does not converge (residual %.1e): locked or "
                      "singular mechanism" % err)
        if sv < 2e-3:
            self.fail("singular/underconstrained pose in sweep (sigma_min %.1e)" % sv)
        rest = dict((g.gid, g.world_shape()) for g in sc.geoms)
        self.rest = rest
        frames = []
        for t, q in poses:
            shapes = {}
            for g in sc.geoms:
                pose = kin.body_xform(q, g.body)
                s = place_shape(rest[g.gid], pose)
                shapes[g.gid] = (s, shape_bbox(s))
            frames.append(shapes)
        self.frames = frames

    def pair_candidates(self):
        sc = self.sc
        hinged = sc.hinged_pairs()
        out = []
        gs = sc.geoms
        for i in range(len(gs)):
            for k in range(i + 1, len(gs)):
                a, b = gs[i], gs[k]
                if a.body == b.body:
                    continue
                if (a.gid, b.gid) in hinged:
                    continue
                out.append((a, b))
        return out

    def assign_collide_sets(self):
        """Geoms created with collide=None get one collision layer bit
        (B..J) that no part they ever overlap or approach shares, so that
        overlapping parts never collide."""
        sc = self.sc
        auto = [g for g in sc.geoms if g.collide is None]
        if not auto:
            return
        nbr = dict((g.gid, set()) for g in sc.geoms)
        byid = dict((g.gid, g) for g in sc.geoms)
        for a, b in self.pair_candidates():
            if a.collide is not None and b.collide is not None:
                continue
            for fr in self.frames:
                sa, ba = fr[a.gid]
                sb, bb = fr[b.gid]
                if bbox_gap(ba, bb) > CONFLICT_MARGIN:
                    continue
                if shapes_overlap(sa, sb, ba, bb) or \
                   shapes_min_distance(sa, sb, CONFLICT_MARGIN) < CONFLICT_MARGIN:
                    nbr[a.gid].add(b.gid)
                    nbr[b.gid].add(a.gid)
                    break
        order = sorted(auto, key=lambda g: (-len(nbr[g.gid]), g.gid))
        for g in order:
            used = 0
            for h in nbr[g.gid]:
                if byid[h].collide:
                    used |= byid[h].collide
            for bit in range(1, 10):
                if not used & (1 << bit):
                    g.collide = 1 << bit
                    break
            else:
                g.collide = 0
                sc.notes.append("%s: no free collision layer, collideSet 0" % g.name)

    def check_sweep_collisions(self):
        """Colliding pairs must never overlap; report their closest approach.
        Everything stays above Y_MIN; the base box stays clear."""
        sc = self.sc
        contacts = {}
        for a, b in self.pair_candidates():
            if not (a.collide & b.collide):
                continue
            closest = 1.0
            for k, fr in enumerate(self.frames):
                sa, ba = fr[a.gid]
                sb, bb = fr[b.gid]
                if bbox_gap(ba, bb) > 0.3:
                    continue
                if shapes_overlap(sa, sb, ba, bb):
                    self.fail("%s and %s (collide %d/%d) overlap at sample %d"
                              % (a.name, b.name, a.collide, b.collide, k))
                    closest = 0.0
                    break
                closest = min(closest, shapes_min_distance(sa, sb, 0.3))
            if closest < 0.3:
                contacts[(a.name, b.name)] = closest
        self.info["contacts"] = contacts
        for (na, nb), d in sorted(contacts.items()):
            self.log("closest approach over the sweep %-14s - %-14s %.4f m" % (na, nb, d))
        low = min(fr[g.gid][1][1] for fr in self.frames for g in sc.geoms)
        self.info["ymin"] = low
        if low < Y_MIN:
            self.fail("a part goes down to y = %.3f (< %.1f)" % (low, Y_MIN))
        ext = [min(fr[g.gid][1][0] for fr in self.frames for g in sc.geoms),
               max(fr[g.gid][1][2] for fr in self.frames for g in sc.geoms),
               max(fr[g.gid][1][3] for fr in self.frames for g in sc.geoms)]
        self.info["extent"] = (ext[0], low, ext[1], ext[2])
        for base in [g for g in sc.geoms if g.role == "base"]:
            sb, bb = self.frames[0][base.gid]
            for g in sc.geoms:
                if g.body == 0:
                    continue
                for fr in self.frames:
                    s, b = fr[g.gid]
                    if bbox_gap(bb, b) < 0.05 and (shapes_overlap(sb, s, bb, b) or
                                                   shapes_min_distance(sb, s, 0.05) < 0.05):
                        self.fail("base box is within 5 cm of %s during the motion" % g.name)
                        break

    def check_still_parts(self):
        """Balanced still plates must stay at least AXLE_CLEARANCE away from
        every hinge of other parts during the whole motion (otherwise they
        would 'detach' those parts in the sense of the paper, Sec. 4.1)."""
        sc = self.sc
        still = [g for g in sc.geoms if g.role == "still"]
        own = {}
        for g in sc.geoms:
            own.setdefault(g.body, []).append(g)
        for g in still:
            for j in sc.joints:
                if j.kind != "hinge" or j.g0.body == g.body or \
                   (j.g1 is not None and j.g1.body == g.body):
                    continue
                worst = float("inf")
                for (t, q), fr in zip(self.poses, self.frames):
                    w = Kinematics.xform(q, self.kin.col(j.g0.body), j.wpos)
                    for h in own[g.body]:
                        s_, _ = fr[h.gid]
                        d = dist_to_boundary(w, s_)
                        if point_in_shape(w, s_):
                            d = -d
                        worst = min(worst, d)
                if worst < AXLE_CLEARANCE:
                    self.fail("still part %s comes within %.2f m of the hinge %s-%s"
                              % (g.name, worst, j.g0.name,
                                 "bg" if j.g1 is None else j.g1.name))

    def check_rest_overlaps(self):
        for a, b in self.pair_candidates():
            if a.collide & b.collide:
                if shapes_overlap(self.rest[a.gid], self.rest[b.gid]):
                    self.fail("%s and %s overlap at rest and can collide" % (a.name, b.name))

    def check_gears(self):
        """Clearance of each meshing pair at rest, then while rolling the two
        gears through two tooth pitches at the exact ratio (independently of
        the rest of the scene)."""
        rows = []
        for g1, g2 in self.sc.meshes:
            s1, s2 = g1.gear, g2.gear
            c1, c2 = g1.gear_center, g2.gear_center
            a = dist(c1, c2)
            if abs(a - (s1.r + s2.r)) > 1e-9 or abs(s1.m - s2.m) > 1e-12:
                self.fail("%s/%s: centre distance %.4f != m(z1+z2)/2" % (g1.name, g2.name, a))
            err = mesh_phase_error(s1, g1.gear_phase, c1, s2, g2.gear_phase, c2)
            if err > 1e-6:
                self.fail("%s/%s: teeth not centred (phase error %.3f pitch)"
                          % (g1.name, g2.name, err))
            r1, r2 = self.rest[g1.gid], self.rest[g2.gid]
            d_rest = shapes_min_distance(r1, r2, 0.3)
            if shapes_overlap(r1, r2):
                d_rest = 0.0
            d_min = rolling_clearance(r1, c1, s1, r2, c2, s2, 0.0)
            # single-flank test: turn gear 2 until one flank nearly touches
            # (3 mm), then roll: conjugate involutes keep the gap, tip
            # interference (e.g. too few teeth) makes it collapse
            flank = []
            for sgn in (1.0, -1.0):
                lo, hi = 0.0, sgn * 0.5 * s2.pitch_angle
                for _ in range(14):
                    mid = 0.5 * (lo + hi)
                    dd = gap_at(r1, c1, 0.0, r2, c2, mid)
                    if dd > 0.003:
                        lo = mid
                    else:
                        hi = mid
                flank.append(rolling_clearance(r1, c1, s1, r2, c2, s2, lo, n=24))
            if not (0.005 <= d_rest <= 0.05) or d_min < 0.005:
                self.fail("%s/%s: bad clearance (rest %.4f, rolling min %.4f)"
                          % (g1.name, g2.name, d_rest, d_min))
            if min(flank) < 0.002:
                self.fail("%s/%s: flanks interfere when the backlash is taken up (%.4f m)"
                          % (g1.name, g2.name, min(flank)))
            rows.append((g1.name, g2.name, s1.z, s2.z, s1.m, d_rest, d_min, min(flank)))
            self.log("gear mesh %-8s z=%-3d - %-8s z=%-3d m=%.3f: clearance at rest %.4f m, "
                     "min while rolling %.4f m, single-flank rolling min %.4f m (from 0.003)"
                     % (g1.name, s1.z, g2.name, s2.z, s1.m, d_rest, d_min, min(flank)))
        self.info["gears"] = rows

    # -- helpers for the scene intents ---------------------------------------
    def point_at(self, k, g, p):
        """World position at sample k of the rest-world point p carried by g."""
        return Kinematics.xform(self.poses[k][1], self.kin.col(g.body), p)

    def shape_at(self, k, g):
        return self.frames[k][g.gid][0]

    def covers(self, g, h, pts=None):
        """Fraction of sample points of h (rest outline vertices + interior
        grid, carried by h) that g covers at some sample."""
        if pts is None:
            pts = sample_points(h)
        hit = 0
        for p in pts:
            for k in range(len(self.frames)):
                if point_in_shape(self.point_at(k, h, p), self.shape_at(k, g)):
                    hit += 1
                    break
        return hit / float(len(pts))

    def ever_inside(self, g, h, p):
        """Does the point p (rest world, carried by h; h=None: fixed) lie
        inside g at some sample?"""
        for k in range(len(self.frames)):
            w = p if h is None else self.point_at(k, h, p)
            if point_in_shape(w, self.shape_at(k, g)):
                return True
        return False

    def check_intents(self):
        for desc, fn in self.sc.intents:
            ok, detail = fn(self)
            self.log("intent %-4s %s (%s)" % ("ok" if ok else "FAIL", desc, detail))
            if not ok:
                self.fail("intent not met: %s (%s)" % (desc, detail))

    def check_readback(self, text):
        stmts, errs = read_back(text)
        for e in errs:
            self.fail("read-back: " + e)
        sc = self.sc
        geo = [p for k, p in stmts if k in ("Scene.addBox", "Scene.addCircle", "Scene.addPolygon")]
        if len(geo) != len(sc.geoms):
            self.fail("read-back: %d geoms parsed, %d expected" % (len(geo), len(sc.geoms)))
        byid = dict((g.gid, g) for g in sc.geoms)
        for p in geo:
            g = byid.get(p.get("geomID"))
            if g is None or dist(tuple(p["pos"]), g.pos) > 1e-9 or p["body"] != g.body:
                self.fail("read-back: geom %s differs" % p.get("geomID"))
        nj = sum(1 for k, _ in stmts if k in ("Scene.addHinge", "Scene.addFixjoint"))
        if nj != len(sc.joints):
            self.fail("read-back: %d joints parsed, %d expected" % (nj, len(sc.joints)))
        planes = sum(1 for k, _ in stmts if k == "Scene.addPlane")
        if planes != 4:
            self.fail("read-back: %d planes" % planes)

    def run(self):
        self.sc.finish()
        self.check_ids()
        self.check_polygons()
        self.check_joints()
        self.check_fourbars()
        self.run_sweep()
        self.assign_collide_sets()
        self.check_rest_overlaps()
        self.check_still_parts()
        self.check_gears()
        self.check_sweep_collisions()
        self.check_intents()
        return not self.errors


def overlaps_sometime(chk, g, h):
    return any(shapes_overlap(fr[g.gid][0], fr[h.gid][0], fr[g.gid][1], fr[h.gid][1])
               for fr in chk.frames)


def travel(chk, g, p):
    """Bounding-box size (w, h) of the path of rest-world point p of g."""
    pts = [chk.point_at(k, g, p) for k in range(len(chk.frames))]
    xs, ys = [q[0] for q in pts], [q[1] for q in pts]
    return max(xs) - min(xs), max(ys) - min(ys)


def body_angle(chk, k, g):
    return chk.kin.body_xform(chk.poses[k][1], g.body)[2]


def sample_points(g, n=6):
    """Rest-world sample points of a geom: outline vertices (thinned) and an
    interior grid."""
    shape = g.world_shape(32)
    pts = list(shape[0][::max(1, len(shape[0]) // 16)])
    x0, y0, x1, y1 = shape_bbox(shape)
    for i in range(1, n):
        for k in range(1, n):
            p = (x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * k / n)
            if point_in_shape(p, shape):
                pts.append(p)
    return pts


def gap_at(r1, c1, th1, r2, c2, th2):
    """Distance between two gear outlines turned by th1, th2 about their
    centres (0 when they overlap)."""
    a1 = place_shape(r1, rot_about(c1, th1))
    a2 = place_shape(r2, rot_about(c2, th2))
    if shapes_overlap(a1, a2):
        return 0.0
    return shapes_min_distance(a1, a2, 0.3)


def rolling_clearance(r1, c1, s1, r2, c2, s2, offset2, n=40, pitches=2.0):
    """Smallest gap while gear 1 turns 'pitches' tooth pitches and gear 2
    follows at the exact ratio, gear 2 being turned by 'offset2' first."""
    best = gap_at(r1, c1, 0.0, r2, c2, offset2)
    for k in range(1, n + 1):
        th1 = pitches * s1.pitch_angle * k / n
        best = min(best, gap_at(r1, c1, th1, r2, c2, offset2 - th1 * s1.z / s2.z))
        if best == 0.0:
            break
    return best


def rot_about(c, th):
    """Pose (tx, ty, th) of a rotation by th about point c."""
    r = rot(c, th)
    return (c[0] - r[0], c[1] - r[1], th)


def counts(sc):
    parts = [g for g in sc.geoms if g.role != "base"]
    hinges = [j for j in sc.joints if j.kind == "hinge"]
    return dict(geoms=len(parts), bodies=len(set(g.body for g in parts if g.body != 0)),
                hinges=len(hinges), fixjoints=len(sc.joints) - len(hinges),
                motors=len(sc.motors()),
                bg_hinges=sum(1 for j in hinges if j.g1 is None),
                base=sum(1 for g in sc.geoms if g.role == "base"))


# ---------------------------------------------------------------------------
# Colours
# ---------------------------------------------------------------------------

ORANGE = (0.93, 0.55, 0.20)
BLUE = (0.26, 0.52, 0.82)
GREEN = (0.38, 0.70, 0.34)
RED = (0.84, 0.30, 0.33)
PURPLE = (0.58, 0.42, 0.78)
YELLOW = (0.96, 0.80, 0.24)
TEAL = (0.22, 0.68, 0.66)
PINK = (0.93, 0.52, 0.70)
SKY = (0.50, 0.76, 0.93)
LIME = (0.67, 0.82, 0.30)
CORAL = (0.96, 0.60, 0.45)
SLATE = (0.45, 0.52, 0.62)
DARKBROWN = (0.42, 0.27, 0.15)
DRIVER = (0.36, 0.36, 0.40)       # scissor drivers (excluded from fabrication)
CREAM = (0.96, 0.91, 0.76)

# Normal gap per flank between meshing teeth at rest.  Box2D keeps polygons
# apart by their skins (b2_polygonRadius = 0.01 m each, i.e. 0.02 m for a
# pair): with gaps below 0.02 m the teeth are in contact on both flanks and
# the train jams (0.015 m measured: motor stalls; 0.02 m: runs).  0.025 m
# leaves real play in Box2D and is ~0.45 mm after mechfab's rescale to 150 mm,
# close to the paper's 0.4 mm tolerance.  Same reason for the 0.03-0.04 m
# clearances of the slider and its pin.
GEAR_GAP = 0.025
THIN = GEAR_GAP / 2.0    # each gear's flanks are moved back by half of it


def mesh_centre(spec1, c1, spec2, direction):
    """Centre of gear 2 meshing with gear 1 at the standard distance."""
    return polar(spec1.r + spec2.r, direction, c1)


# ---------------------------------------------------------------------------
# Scenes
# ---------------------------------------------------------------------------


def scene_gear_pair():
    sc = Scene("gear-pair", "Gear pair",
               "two involute spur gears (z=15 and z=25, module 0.12 m) on background "
               "hinges, motor on the small gear")
    s1, s2 = GearSpec(0.12, 15, THIN), GearSpec(0.12, 25, THIN)
    c1 = (-1.2, 3.0)
    c2 = mesh_centre(s1, c1, s2, 0.0)
    ph1 = 0.0                                  # pinion tooth on the centre line
    ph2 = mating_phase(s1, ph1, c1, s2, c2)    # -> wheel gap on the centre line
    pinion = sc.gear("pinion", s1, c1, ph1, ORANGE)
    wheel = sc.gear("wheel", s2, c2, ph2, BLUE)
    sc.hinge(pinion, None, c1, motor=(2.0, True, 150.0))
    sc.hinge(wheel, None, c2)
    sc.mesh(pinion, wheel)
    sc.base_box((1.2, 0.9))
    sc.period = 2 * math.pi * 5 / 3           # one full turn of the wheel
    sc.samples = 100
    return sc


def scene_gear_train():
    """Paper Fig. 10 'Gear Train'.  A and B (z=30) overlap so much that each
    axle is inside the other gear; C (top) and D (bottom, z=16) both mesh
    with A and B: the cycle A-C-B-D-A.  With A=(-d,0), B=(d,0), C=(0,h),
    D=(0,-h) and R = m(zA+zC)/2 the teeth close around the cycle iff
    (zA+zC) * asin(d/R) is a multiple of pi/2 (sum of z_i times the loop
    angles = 0 mod 2 pi), hence d = R sin(k pi / (2 (zA+zC)))."""
    sc = Scene("gear-train", "Gear train",
               "cyclic gear train A-C-B-D-A; A and B overlap (each axle inside the other "
               "gear) on different collision layers, so they must be layered")
    m, zab, zcd = 0.12, 32, 16  # ratio 2: the whole train repeats after two turns of C
    sa, sc_ = GearSpec(m, zab, THIN), GearSpec(m, zcd, THIN)
    R = sa.r + sc_.r
    k = 7
    d = R * math.sin(k * math.pi / (2 * (zab + zcd)))
    h = math.sqrt(R * R - d * d)
    y0 = 4.9
    cA, cB, cC, cD = (-d, y0), (d, y0), (0.0, y0 + h), (0.0, y0 - h)
    phA = 0.0
    phC = mating_phase(sa, phA, cA, sc_, cC)
    phB = mating_phase(sc_, phC, cC, sa, cB)
    phD = mating_phase(sa, phB, cB, sc_, cD)
    err = mesh_phase_error(sc_, phD, cD, sa, phA, cA)
    sc.notes.append("gear cycle closes with phase error %.1e pitch (d=%.4f, axle distance "
                    "%.4f < root radius %.4f)" % (err, d, 2 * d, sa.rf))
    A = sc.gear("A", sa, cA, phA, BLUE, collide=1)
    B = sc.gear("B", sa, cB, phB, GREEN, collide=2)
    C = sc.gear("C", sc_, cC, phC, ORANGE, collide=3)
    D = sc.gear("D", sc_, cD, phD, RED, collide=3)
    sc.hinge(C, None, cC, motor=(1.0, True, 200.0))
    for g, c in ((A, cA), (B, cB), (D, cD)):
        sc.hinge(g, None, c)
    sc.mesh(C, A)
    sc.mesh(C, B)
    sc.mesh(A, D)
    sc.mesh(B, D)
    sc.intent("each central axle lies inside the other central gear during the whole turn",
              lambda c: (all(point_in_shape(cB, c.shape_at(k, A)) and
                             point_in_shape(cA, c.shape_at(k, B)) for k in range(len(c.frames))),
                         "axle distance %.3f, root radius %.3f" % (2 * d, sa.rf)))
    sc.intent("A and B overlap without sharing a collision layer",
              lambda c: (shapes_overlap(c.rest[A.gid], c.rest[B.gid]) and not A.collide & B.collide,
                         "collideSets %d / %d" % (A.collide, B.collide)))
    sc.base_box((1.9, 0.8))
    sc.period = 4 * math.pi              # two turns of C = one turn of A and B
    sc.samples = 96
    return sc


def scene_wheel():
    """Paper Figs. 1-2: a motor wheel is the common crank of two crank-rocker
    four-bars placed point-symmetrically about the wheel axle.  In the folded
    position of each four-bar the arm (coupler) lies over the crank, i.e. it
    passes across the wheel axle: the arms detach the wheel from the chassis."""
    sc = Scene("wheel", "Wheel",
               "motor wheel driving two arms (crank-rocker four-bars) whose motion carries "
               "them across the wheel axle")
    W = (0.0, 4.8)
    rc, L, r, g = 1.0, 3.2, 2.0, 3.2
    wheel = sc.circle("wheel", W, 1.35, ORANGE)
    sc.hinge(wheel, None, W, motor=(0.8, True, 500.0))
    th0 = math.radians(60)
    P1 = polar(rc, th0, W)
    G1 = (W[0] + g, W[1])
    Q1 = circle_intersection(P1, L, G1, r, left=True)
    # second four-bar = first one rotated by 180 degrees about the axle
    P2, G2, Q2 = [sub(mul(W, 2), p) for p in (P1, G1, Q1)]
    for tag, P, Q, G, ca, cr in (("1", P1, Q1, G1, BLUE, GREEN),
                                 ("2", P2, Q2, G2, RED, PURPLE)):
        arm = sc.bar("arm" + tag, P, Q, color=ca)
        rocker = sc.bar("rocker" + tag, G, Q, color=cr)
        sc.hinge(arm, wheel, P)
        sc.hinge(arm, rocker, Q)
        sc.hinge(rocker, None, G)
        sc.add_fourbar("wheel-" + tag, W, P, Q, G, wheel)
        sc.intent("arm%s passes across the wheel axle" % tag,
                  lambda c, a=arm: (c.ever_inside(a, None, W), "folded position of its four-bar"))
    sc.base_box((0.0, 0.9), 1.6, 0.4)
    return sc


def scene_three_leg():
    """Paper Fig. 3: one motor crank, three legs hinged to it at pins 120 deg
    apart; each leg is the coupler of a crank-rocker whose rocker hangs from
    a background pivot above, and continues past the crank pin down to a
    foot.  The legs cross each other around the crank (-> crankshaft)."""
    sc = Scene("three-leg", "Three leg",
               "one motor crank, three legs on pins 120 deg apart, each guided by its own "
               "rocker (three crank-rocker four-bars); the legs overlap around the crank")
    O = (0.0, 4.6)
    rc, L, r, g, foot = 0.6, 2.6, 1.4, 2.4, 1.5
    crank = sc.circle("crank", O, 0.85, ORANGE)
    sc.hinge(crank, None, O, motor=(0.8, True, 500.0))
    cols = [(BLUE, SKY), (GREEN, LIME), (RED, PINK)]
    legs = []
    for k, (psi, left) in enumerate(((150, True), (90, True), (30, False))):
        P = polar(rc, math.radians(90 + 120 * k), O)
        G = polar(g, math.radians(psi), O)
        Q = circle_intersection(P, L, G, r, left=left)
        F = add(P, mul(sub(P, Q), foot / dist(P, Q)))
        leg = sc.bar("leg%d" % (k + 1), Q, F, color=cols[k][0])
        rocker = sc.bar("rocker%d" % (k + 1), G, Q, color=cols[k][1])
        sc.hinge(leg, crank, P)
        sc.hinge(leg, rocker, Q)
        sc.hinge(rocker, None, G)
        sc.add_fourbar("leg%d" % (k + 1), O, P, Q, G, crank)
        sc.intent("leg%d passes across the crank axle" % (k + 1),
                  lambda c, g_=leg: (c.ever_inside(g_, None, O), "folded position"))
        legs.append(leg)
    sc.intent("the three legs overlap each other during the motion",
              lambda c: (all(overlaps_sometime(c, legs[i], legs[j])
                             for i in range(3) for j in range(i + 1, 3)), "all 3 pairs"))
    sc.base_box((2.6, 0.8))
    return sc


def scene_rack_slider():
    """Paper Fig. 7 / 'EG flag': a free sliding part guided by two C-shaped
    channels glued to the background, driven as a scotch yoke: the motor
    pinion turns a gear carrying a pin that runs in a vertical slot of the
    slider, so the slider moves back and forth horizontally."""
    sc = Scene("rack-slider", "Sliding part",
               "free slider (no joint) in C-shaped guides glued to the background, driven "
               "by a gear pin in its slot (scotch yoke)")
    m = 0.12
    s1, s2 = GearSpec(m, 15, THIN), GearSpec(m, 25, THIN)
    c1 = (0.0, 2.0)
    c2 = mesh_centre(s1, c1, s2, math.pi / 2)     # (0, 4.4)
    ph1 = math.pi / 2
    ph2 = mating_phase(s1, ph1, c1, s2, c2)
    pinion = sc.gear("pinion", s1, c1, ph1, ORANGE, collide=1)
    crank = sc.gear("crankgear", s2, c2, ph2, BLUE, collide=1)
    sc.hinge(pinion, None, c1, motor=(2.0, True, 300.0))
    sc.hinge(crank, None, c2)
    sc.mesh(pinion, crank)
    e, rp = 0.75, 0.12
    pc = (c2[0], c2[1] + e)
    pin = sc.circle("pin", pc, rp, YELLOW, body=crank, collide=2)
    sc.fix(pin, crank, pc)
    # slider: yoke plate with a vertical slot + horizontal runner on top
    cx, cy = c2
    yb, yt, rb, rt = cy - 1.2, cy + 1.5, cy + 1.2, cy + 1.5
    half_run, half_yoke, half_slot = 3.2, 0.4, 0.16
    outer = [(cx - half_yoke, yb), (cx + half_yoke, yb), (cx + half_yoke, rb),
             (cx + half_run, rb), (cx + half_run, rt), (cx - half_run, rt),
             (cx - half_run, rb), (cx - half_yoke, rb)]
    slot = [(cx - half_slot, cy - 1.0), (cx - half_slot, cy + 1.0),
            (cx + half_slot, cy + 1.0), (cx + half_slot, cy - 1.0)]
    slider = sc.polygon("slider", [outer, slot], PINK, collide=2)
    sc.slider(slider, (1.0, 0.0))
    sc.pin_slot(pin, slider, c2, (0.0, 1.0))
    # C-shaped guides: rails 0.03 m above/below the runner, open to the gear
    gap, t_rail, x_in, x_back, t_back = 0.03, 0.25, 2.0, 4.3, 0.2
    lo0, lo1 = rb - gap - t_rail, rb - gap
    hi0, hi1 = rt + gap, rt + gap + t_rail
    right = [(x_in, lo0), (x_back, lo0), (x_back, hi1), (x_in, hi1), (x_in, hi0),
             (x_back - t_back, hi0), (x_back - t_back, lo1), (x_in, lo1)]
    for name, loop in (("guideR", right),
                       ("guideL", [mirror_x(p) for p in reversed(right)])):
        gd = sc.polygon(name, [[(cx + p[0], p[1]) for p in loop]], DARKBROWN, body=0,
                        collide=2)
        gd.glued = True
        gd.role = "guide"
    guides = [g for g in sc.geoms if g.role == "guide"]

    def captured(c):
        worst = float("inf")
        for k in range(len(c.frames)):
            bb = c.frames[k][slider.gid][1]
            gl = min(guides, key=lambda g: g.pos[0])
            gr = max(guides, key=lambda g: g.pos[0])
            bl, br = c.frames[k][gl.gid][1], c.frames[k][gr.gid][1]
            if bb[0] < bl[0] or bb[2] > br[2]:
                return False, "hits the back of a guide"
            worst = min(worst, bl[2] - bb[0], bb[2] - br[0])
        return worst > 0.3, "runner inserted >= %.2f m in both guides" % worst
    sc.intent("the slider stays captured in the guides for the whole turn", captured)
    sc.intent("the slider is free (no joint) and slides back and forth",
              lambda c: (not any(slider in (j.g0, j.g1) for j in c.sc.joints) and
                         abs(travel(c, slider, slider.pos)[0] - 2 * e) < 1e-6,
                         "stroke %.3f m" % travel(c, slider, slider.pos)[0]))
    sc.base_box((2.6, 0.8), 1.2, 0.4)
    sc.period = 2 * math.pi * s2.z / s1.z        # one turn of the crank gear
    sc.samples = 120
    return sc


def scene_scissor():
    """Paper Fig. 10 'Scissor': a lazy-tongs linkage (3 X-cells, 6 bars) with
    no joint to the background.  Its first cell's centre pin is held by a
    bracket (a driver bar held by two background hinges) and its two left
    end pins are pushed by rods from two counter-rotating gears placed
    mirror-symmetrically about the scissor axis: two mirrored crank-rocker
    four-bars whose rockers are the first two scissor bars, so the tongs
    stay symmetric and extend/contract periodically.  All drivers are listed
    in scissor.mechfab.json for exclusion."""
    sc = Scene("scissor", "Scissor",
               "lazy tongs (3 X-cells, no joint to the background) extended and contracted "
               "by excluded driver parts: two counter-rotating crank gears, two rods, a bracket")
    C1 = (2.6, 4.0)
    ell, rc, Lrod, xg = 2.0, 0.3, 2.014, 2.061
    spec = GearSpec(0.12, 15, THIN)
    gU = (C1[0] - xg, C1[1] - spec.r)             # drives the upper-left pin
    gD = (C1[0] - xg, C1[1] + spec.r)
    phU = math.pi / 2
    phD = mating_phase(spec, phU, gU, spec, gD)
    th0 = math.radians(-60)                        # crank pin angle of gear U
    PU = polar(rc, th0, gU)
    PD = (PU[0], 2 * C1[1] - PU[1])                # mirror image
    Ltop = circle_intersection(PU, Lrod, C1, ell / 2, left=True)
    Lbot = (Ltop[0], 2 * C1[1] - Ltop[1])
    phi = math.pi - angle_of(sub(Ltop, C1))        # half opening angle of the cells
    w, h = ell * math.cos(phi), ell * math.sin(phi)
    sc.notes.append("scissor half-angle at rest %.1f deg" % math.degrees(phi))
    cols_a = [BLUE, SKY, TEAL]
    cols_b = [ORANGE, YELLOW, CORAL]
    a, b = [], []
    for i in range(3):
        Ci = (C1[0] + i * w, C1[1])
        a.append(sc.bar("a%d" % (i + 1), (Ci[0] - w / 2, Ci[1] - h / 2),
                        (Ci[0] + w / 2, Ci[1] + h / 2), width=0.24, color=cols_a[i]))
        b.append(sc.bar("b%d" % (i + 1), (Ci[0] - w / 2, Ci[1] + h / 2),
                        (Ci[0] + w / 2, Ci[1] - h / 2), width=0.24, color=cols_b[i]))
        sc.hinge(b[i], a[i], Ci)
    for i in range(2):
        Ci = (C1[0] + i * w, C1[1])
        sc.hinge(b[i + 1], a[i], (Ci[0] + w / 2, Ci[1] + h / 2))
        sc.hinge(a[i + 1], b[i], (Ci[0] + w / 2, Ci[1] - h / 2))
    # drivers
    gearU = sc.gear("driveU", spec, gU, phU, DRIVER, collide=1)
    gearD = sc.gear("driveD", spec, gD, phD, (0.46, 0.46, 0.50), collide=1)
    sc.hinge(gearU, None, gU, motor=(0.6, True, 500.0))
    sc.hinge(gearD, None, gD)
    sc.mesh(gearU, gearD)
    rodU = sc.bar("rodU", PU, Ltop, width=0.24, color=(0.30, 0.30, 0.34))
    rodD = sc.bar("rodD", PD, Lbot, width=0.24, color=(0.30, 0.30, 0.34))
    sc.hinge(rodU, gearU, PU)
    sc.hinge(rodD, gearD, PD)
    sc.hinge(rodU, b[0], Ltop)
    sc.hinge(rodD, a[0], Lbot)
    br0, br1 = (C1[0] - 1.25, C1[1]), (C1[0] - 0.45, C1[1])
    bracket = sc.bar("bracket", br0, C1, width=0.24, color=(0.25, 0.25, 0.28))
    sc.hinge(bracket, None, br0)
    sc.hinge(bracket, None, br1)
    sc.hinge(a[0], bracket, C1)
    sc.add_fourbar("upper", gU, PU, Ltop, C1, gearU)
    sc.add_fourbar("lower", gD, PD, Lbot, C1, gearD)
    sc.exclude = [gearU, gearD, rodU, rodD, bracket]
    bars = a + b

    def span(c, k):
        return max(c.frames[k][g.gid][1][2] for g in bars) - \
            min(c.frames[k][g.gid][1][0] for g in bars)
    sc.intent("no scissor bar is hinged to the background",
              lambda c: (not any(j.g1 is None and j.g0 in bars for j in c.sc.joints), "drivers only"))
    sc.intent("the tongs extend and contract",
              lambda c: (max(span(c, k) for k in range(len(c.frames))) >
                         1.3 * min(span(c, k) for k in range(len(c.frames))),
                         "span %.2f .. %.2f m" % (min(span(c, k) for k in range(len(c.frames))),
                                                   max(span(c, k) for k in range(len(c.frames))))))
    sc.notes.append("no base box: after excluding the drivers nothing is attached to "
                    "the background (the paper's Scissor needs no chassis)")
    sc.samples = 72
    return sc


def scene_erase():
    """Paper Fig. 4 left: A sweeps a full disc and covers the still bar B."""
    sc = Scene("erase", "Erase",
               "bar A turning on a motor sweeps over the still bar B (own balanced hinge) "
               "and covers it entirely: A erases B")
    O = (0.0, 3.6)
    A = sc.box("A", O, 3.2, 0.3, 0.0, ORANGE)
    sc.hinge(A, None, O, motor=(1.0, True, 100.0))
    cB = polar(0.75, math.radians(35), O)
    B = sc.box("B", cB, 1.1, 0.25, math.radians(125), BLUE)
    sc.hinge(B, None, cB)
    sc.still(B)
    sc.intent("A's sweep covers B entirely (A erases B)",
              lambda c: (c.covers(A, B) == 1.0, "%.0f%% of B's sample points" % (100 * c.covers(A, B))))
    sc.intent("B does not cover A's axle", lambda c: (not c.ever_inside(B, None, O), ""))
    sc.base_box((0.0, 1.0))
    return sc


def scene_detach():
    """Paper Fig. 4 right: A sweeps across the hinge between B and C."""
    sc = Scene("detach", "Detach",
               "bar A turning on a motor sweeps across the hinge between the hanging bars "
               "B and C: A detaches B and C")
    O = (0.0, 3.6)
    A = sc.box("A", O, 3.2, 0.3, 0.0, ORANGE)
    sc.hinge(A, None, O, motor=(1.0, True, 100.0))
    PB, H, Cend = (0.55, 6.0), (0.55, 4.25), (0.55, 1.75)
    B = sc.bar("B", PB, H, color=BLUE)
    C = sc.bar("C", H, Cend, color=GREEN)
    sc.hinge(B, None, PB)
    sc.hinge(C, B, H)
    sc.still(B)
    sc.still(C)
    sc.intent("A sweeps across the B-C hinge (A detaches B and C)",
              lambda c: (c.ever_inside(A, None, H), "hinge at (%.2f, %.2f)" % H))
    sc.intent("A erases neither B nor C",
              lambda c: (c.covers(A, B) < 1.0 and c.covers(A, C) < 1.0,
                         "covers %.0f%% / %.0f%%" % (100 * c.covers(A, B), 100 * c.covers(A, C))))
    sc.base_box((-1.2, 0.9), 1.2, 0.4)
    return sc


def scene_four_bars():
    """Paper Fig. 6: bars A and B welded into one carrier that turns on a
    background motor; gear C turns on A (motor) and drives gear D, which
    turns on B.  The weld X between A and B lies at the mesh point, so both
    gears sweep across it, and B also passes over C's hinge on A.  C and D
    must mesh in a common plane, yet C sits next to A and D next to B on
    opposite sides of the weld: no assignment of depth intervals exists.
    Printing it needs a differently shaped fixed joint (paper Fig. 6 right),
    which mechfab does not invent: expected to be infeasible."""
    sc = Scene("four-bars", "Four bars (unsolvable)",
               "carrier bars A+B welded at the mesh point of gears C (on A) and D (on B); "
               "the gears sweep across the weld and must mesh in one plane: expected to be "
               "infeasible (paper Fig. 6)")
    m = 0.12
    s = GearSpec(m, 16, THIN)
    O = (0.0, 6.3)
    EA = add(O, (2.0, 0.0))
    EB = mesh_centre(s, EA, s, 0.0)
    X = lerp(EA, EB, 0.5)               # the mesh point: inside both gears' discs
    phC = 0.0
    phD = mating_phase(s, phC, EA, s, EB)
    A = sc.bar("A", O, add(X, (0.2, 0.0)), width=0.3, color=ORANGE)
    B = sc.bar("B", add(EA, (-0.2, 0.0)), EB, width=0.3, color=YELLOW, body=A)
    sc.fix(B, A, X)
    C = sc.gear("C", s, EA, phC, BLUE, collide=1)
    D = sc.gear("D", s, EB, phD, GREEN, collide=1)
    sc.hinge(A, None, O, motor=(0.5, True, 400.0))
    sc.hinge(C, A, EA, motor=(1.0, True, 150.0))
    sc.hinge(D, B, EB)
    sc.mesh(C, D, carrier=A)
    for g in (C, D):
        sc.intent("%s sweeps across the fixed joint between A and B" % g.name,
                  lambda c, g_=g: (c.ever_inside(g_, A, X), "weld at the mesh point"))
        sc.intent("%s stays clear of A's background axle" % g.name,
                  lambda c, g_=g: (not c.ever_inside(g_, None, O), ""))
    sc.intent("B passes over C's hinge on A",
              lambda c: (c.ever_inside(B, A, EA), ""))
    sc.base_box((4.6, 0.9), 1.2, 0.4)
    sc.samples = 144
    return sc


def ellipse_loop(center, rx, ry, n=20):
    return [(center[0] + rx * math.cos(2 * math.pi * i / n),
             center[1] + ry * math.sin(2 * math.pi * i / n)) for i in range(n)]


def scene_eagle():
    """Paper Fig. 11 (front view, mirror symmetric about x = 0).  The motor
    gear M drives gear L, which meshes with its mirror gear R on the axis, so
    L and R counter-rotate and every left part has an exact mirror image.
    A rod from the crank pin of L (resp. R) to the inner wing W1 makes W1 a
    rocker (crank-rocker four-bar); the outer wing W2 is hinged to W1 and
    held by the link K from a background pivot above the shoulder
    (four-bar S-E-B-T), so it flaps further than W1.  Body, head and tail
    plates sit on background hinges at their centroids (balanced, still)
    and are kept clear of every hinge and of every swept joint path, so no
    part has to cut an axle: solvable by inclusion alone."""
    sc = Scene("eagle", "Eagle",
               "flapping-wing automaton: motor gear -> two counter-rotating crank gears -> "
               "rods -> two-piece wings; body, head and tail plates (paper Fig. 11)")
    m = 0.12
    sM, sLR = GearSpec(m, 16, THIN), GearSpec(m, 16, THIN)  # 1:1, one turn is one period
    yg = 3.6
    cL, cR = (-sLR.r, yg), (sLR.r, yg)
    cM = mesh_centre(sLR, cL, sM, math.radians(225))
    phL = 0.0
    phR = mating_phase(sLR, phL, cL, sLR, cR)
    phM = mating_phase(sLR, phL, cL, sM, cM)
    M = sc.gear("M", sM, cM, phM, ORANGE)
    L = sc.gear("L", sLR, cL, phL, BLUE)
    R = sc.gear("R", sLR, cR, phR, SKY)
    sc.hinge(M, None, cM, motor=(2.0, True, 600.0))
    sc.hinge(L, None, cL)
    sc.hinge(R, None, cR)
    sc.mesh(M, L)
    sc.mesh(L, R)
    # left wing at rest: inner wing W1 horizontal
    rc, rod_len, arm = 0.5, 2.75, 1.3
    S = (-0.65, 6.2)                 # shoulder (background pivot of W1)
    A1 = add(S, (-arm, 0.0))         # rod joint on W1
    E = add(S, (-2.3, 0.0))          # elbow: W1 - W2 hinge
    T = add(S, (0.0, 0.75))          # background pivot of the link K
    B = add(E, (0.1, 0.75))          # K - W2 hinge
    P = circle_intersection(cL, rc, A1, rod_len, left=False)
    wing_pts = [(0.18, -0.18), (0.28, 0.9), (-1.2, 1.05), (-2.5, 0.75), (-2.3, 0.35),
                (-1.0, -0.3)]
    parts = {}
    for side, gear, cg in (("L", L, cL), ("R", R, cR)):
        mir = (lambda p: p) if side == "L" else mirror_x
        s_, a1, e, t, b, pin = [mir(p) for p in (S, A1, E, T, B, P)]
        loop = [mir(add(E, p)) for p in wing_pts]
        if side == "R":
            loop.reverse()
        rod = sc.bar("rod" + side, pin, a1, color=YELLOW)
        w1 = sc.bar("W1" + side, s_, e, width=0.3, color=(0.55, 0.38, 0.24))
        w2 = sc.polygon("W2" + side, [loop], (0.72, 0.55, 0.36))
        k = sc.bar("K" + side, t, b, width=0.22, color=(0.85, 0.75, 0.55))
        sc.hinge(rod, gear, pin)
        sc.hinge(rod, w1, a1)
        sc.hinge(w1, None, s_)
        sc.hinge(w2, w1, e)
        sc.hinge(k, None, t)
        sc.hinge(w2, k, b)
        sc.add_fourbar("wing" + side, cg, pin, a1, s_, gear)
        parts[side] = (rod, w1, w2, k)
    # still plates: body, head (+ beak, eyes), tail (+ talons)
    body = sc.polygon("body", [[(-0.38, 4.95), (0.38, 4.95), (0.38, 6.75), (0.2, 7.05),
                                (-0.2, 7.05), (-0.38, 6.75)]], CREAM)
    head = sc.polygon("head", [ellipse_loop((0.0, 7.6), 0.42, 0.4)], (0.97, 0.97, 0.95))
    beak = sc.polygon("beak", [[(-0.16, 7.42), (0.16, 7.42), (0.0, 6.98)]], YELLOW, body=head)
    eyes = [sc.circle("eye" + s_, (x, 7.7), 0.1, (0.15, 0.12, 0.1), body=head)
            for s_, x in (("L", -0.16), ("R", 0.16))]
    tail = sc.polygon("tail", [[(-0.25, 2.3), (0.25, 2.3), (0.6, 1.25), (-0.6, 1.25)]],
                      (0.60, 0.45, 0.30))
    talons = [sc.polygon("talon" + s_, [[(x - 0.15, 1.45), (x + 0.15, 1.45), (x, 1.0)]],
                         YELLOW, body=tail) for s_, x in (("L", -0.4), ("R", 0.4))]
    sc.fix(beak, head, (0.0, 7.3))
    for e_ in eyes:
        sc.fix(e_, head, e_.pos)
    for t_ in talons:
        sc.fix(t_, tail, (t_.pos[0], 1.35))
    for g in (body, head, tail):     # hinge at the centre of mass: balanced
        sc.hinge(g, None, sc.body_com(g.body))
        sc.still(g)
    w1l, w1r = parts["L"][1], parts["R"][1]
    w2l = parts["L"][2]
    tip = min(w2l.world_shape()[0], key=lambda p: p[0])
    sc.intent("left and right wings move as mirror images",
              lambda c: (max(abs(body_angle(c, k, w1l) + body_angle(c, k, w1r))
                             for k in range(len(c.frames))) < 1e-7, ""))
    sc.intent("the wings flap (wing tip rises and falls > 1 m)",
              lambda c: (travel(c, w2l, tip)[1] > 1.0,
                         "tip travel %.2f m, inner wing swing %.0f deg" % (
                             travel(c, w2l, tip)[1],
                             math.degrees(max(body_angle(c, k, w1l) for k in range(len(c.frames))) -
                                          min(body_angle(c, k, w1l) for k in range(len(c.frames)))))))
    sc.base_box((2.2, 0.8), 1.2, 0.4)
    sc.period = 2 * math.pi * sLR.z / sM.z    # one turn of the crank gears
    sc.samples = 96
    return sc



def scene_frogger():
    """Paper Fig. 12 (side view, facing +x).  One motor gear M drives the
    back crank gear K and the front crank gear F (both 1:1).  Each crank
    gear carries two pins 180 deg apart, for the near and the far limb, so
    the limbs overlap and the cranks have to become crankshafts.
      arm  = crank-rocker four-bar whose coupler (forearm) continues past
             the crank pin down to a hand plate;
      hind leg = crank-rocker four-bar (thigh = coupler, continuing past the
             knee to the ankle) plus a dyad: the shin hangs from the ankle
             and is steered by a link from a background pivot (Watt six-bar);
             a foot plate is welded to the shin.
    Near and far limbs share their background pivots.  Body and head plates
    are balanced on background hinges and kept clear of all hinges."""
    sc = Scene("frogger", "Frogger",
               "frog walker: one motor gear, two crank gears steering two arms (four-bars) "
               "and two hind legs (six-bars), near and far limbs 180 deg apart (paper Fig. 12)")
    m = 0.12
    spec = GearSpec(m, 15, THIN)
    cM = (0.0, 3.4)
    cK = mesh_centre(spec, cM, spec, math.pi)       # back crank gear
    cF = mesh_centre(spec, cM, spec, 0.0)           # front crank gear
    phM = 0.0
    phK = mating_phase(spec, phM, cM, spec, cK)
    phF = mating_phase(spec, phM, cM, spec, cF)
    M = sc.gear("M", spec, cM, phM, ORANGE)
    K = sc.gear("K", spec, cK, phK, (0.85, 0.45, 0.25))
    F = sc.gear("F", spec, cF, phF, (0.95, 0.68, 0.30))
    sc.hinge(M, None, cM, motor=(1.6, True, 800.0))
    sc.hinge(K, None, cK)
    sc.hinge(F, None, cF)
    sc.mesh(M, K)
    sc.mesh(M, F)
    rc = 0.45
    # arm geometry
    Ga, ra, La, hand = add(cF, (0.9, 1.4)), 1.1, 1.8, 1.2
    # hind leg geometry
    G1, r1, Lt, ext = add(cK, (-1.3, 1.3)), 1.2, 1.9, 0.9
    G2, Ls, ab, L2 = add(cK, (-2.7, -1.1)), 2.5, 1.0, 1.4
    leg_cols = {"near": ((0.20, 0.55, 0.25), (0.30, 0.66, 0.33), (0.42, 0.75, 0.38),
                         (0.55, 0.82, 0.45)),
                "far": ((0.20, 0.42, 0.48), (0.28, 0.55, 0.58), (0.40, 0.64, 0.66),
                        (0.52, 0.74, 0.74))}
    limbs = {}
    for side, th in (("near", math.radians(100)), ("far", math.radians(280))):
        c1, c2, c3, c4 = leg_cols[side]
        # --- arm: pin on F, elbow Q on the rocker, hand below the pin
        P = polar(rc, th, cF)
        Q = circle_intersection(P, La, Ga, ra, left=True)
        H = add(P, mul(sub(P, Q), hand / La))
        fore = sc.bar("forearm-" + side, Q, H, color=c1)
        rock = sc.bar("armrocker-" + side, Ga, Q, width=0.22, color=c2)
        palm = sc.polygon("hand-" + side, [[add(H, (-0.25, -0.2)), add(H, (0.35, -0.2)),
                                            add(H, (0.15, 0.12)), add(H, (-0.1, 0.12))]],
                          c3, body=fore)
        sc.fix(palm, fore, add(H, (0.0, -0.03)))
        sc.hinge(fore, F, P)
        sc.hinge(fore, rock, Q)
        sc.hinge(rock, None, Ga)
        sc.add_fourbar("arm-" + side, cF, P, Q, Ga, F)
        # --- hind leg: pin on K, knee on the rocker, ankle beyond the knee
        P = polar(rc, th, cK)
        Qk = circle_intersection(P, Lt, G1, r1, left=True)
        A = add(Qk, mul(sub(Qk, P), ext / Lt))
        thigh = sc.bar("thigh-" + side, P, A, color=c1)
        rock = sc.bar("legrocker-" + side, G1, Qk, width=0.22, color=c2)
        sc.hinge(thigh, K, P)
        sc.hinge(thigh, rock, Qk)
        sc.hinge(rock, None, G1)
        sc.add_fourbar("leg-" + side, cK, P, Qk, G1, K)
        # shin hangs from the ankle forward under the hip, steered by a link
        # from G2 below the ankle path: |A - G2| stays in 1.15..2.00, well
        # inside the dyad's range |ab - L2| .. ab + L2 = 0.4 .. 2.4
        Bp = circle_intersection(A, ab, G2, L2, left=True)
        Ft = add(A, mul(sub(Bp, A), Ls / ab))
        shin = sc.bar("shin-" + side, A, Ft, width=0.22, color=c3)
        link = sc.bar("link-" + side, G2, Bp, width=0.22, color=c4)
        foot = sc.polygon("foot-" + side, [[add(Ft, (-0.15, -0.22)), add(Ft, (0.7, -0.22)),
                                            add(Ft, (0.45, 0.1)), add(Ft, (-0.1, 0.15))]],
                          c4, body=shin)
        sc.fix(foot, shin, add(Ft, (0.0, -0.04)))
        sc.hinge(shin, thigh, A)
        sc.hinge(link, shin, Bp)
        sc.hinge(link, None, G2)
        limbs[side] = (fore, palm, thigh, foot)
    # body, head (+ eyes, pupils), belly spots: still plates on balanced hinges
    body = sc.polygon("body", [[(-3.6, 5.7), (-2.8, 5.05), (1.1, 5.05), (1.4, 6.0),
                                (2.4, 6.3), (2.0, 6.9), (-1.0, 7.1), (-3.2, 6.6)]],
                      (0.45, 0.72, 0.30))
    spots = [sc.circle("spot%d" % i, c, 0.16, (0.30, 0.55, 0.22), body=body)
             for i, c in enumerate(((-2.2, 6.2), (-0.9, 6.5), (0.5, 6.3)))]
    head = sc.polygon("head", [ellipse_loop((2.9, 6.35), 0.75, 0.5, 24)], (0.50, 0.78, 0.34))
    eyes = [sc.circle("eye%d" % i, c, 0.2, (0.98, 0.95, 0.70), body=head)
            for i, c in enumerate(((2.65, 6.75), (3.15, 6.75)))]
    pupils = [sc.circle("pupil%d" % i, add(e.pos, (0.05, 0.02)), 0.08, (0.1, 0.1, 0.1),
                        body=head) for i, e in enumerate(eyes)]
    for sp in spots:
        sc.fix(sp, body, sp.pos)
    for e in eyes:
        sc.fix(e, head, add(e.pos, (0.0, -0.1)))
    for pp, e in zip(pupils, eyes):
        sc.fix(pp, e, pp.pos)
    for g in (body, head):
        sc.hinge(g, None, sc.body_com(g.body))
        sc.still(g)
    sc.intent("hands and feet move (path > 0.5 m)",
              lambda c: (min(max(travel(c, g, g.pos)) for side in limbs
                             for g in (limbs[side][1], limbs[side][3])) > 0.5,
                         "smallest path %.2f m" % min(max(travel(c, g, g.pos)) for side in limbs
                                                      for g in (limbs[side][1], limbs[side][3]))))
    sc.intent("near and far limbs overlap (the cranks must become crankshafts)",
              lambda c: (overlaps_sometime(c, limbs["near"][0], limbs["far"][0]) and
                         overlaps_sometime(c, limbs["near"][2], limbs["far"][2]), "forearms, thighs"))
    sc.base_box((0.0, 0.8), 1.2, 0.4)
    sc.samples = 96
    return sc


# ---------------------------------------------------------------------------
# Driver
# ---------------------------------------------------------------------------

SCENES = [
    ("gear-pair", scene_gear_pair),
    ("gear-train", scene_gear_train),
    ("wheel", scene_wheel),
    ("three-leg", scene_three_leg),
    ("rack-slider", scene_rack_slider),
    ("scissor", scene_scissor),
    ("erase", scene_erase),
    ("detach", scene_detach),
    ("four-bars", scene_four_bars),
    ("eagle", scene_eagle),
    ("frogger", scene_frogger),
]

MIN_GEOMS = {"eagle": 15, "frogger": 25}


def write_sidecar(sc, out_dir):
    if not sc.exclude:
        return None
    path = os.path.join(out_dir, sc.name + ".mechfab.json")
    data = {"schema": "mechfab.settings/1",
            "exclude": {"geoms": [g.gid for g in sc.exclude]}}
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(json.dumps(data, indent=2) + "\n")
    return path


def write_readme(scenes, out_dir):
    lines = ["# mechfab examples", "",
             "Algodoo 2.1 scenes (`.phn`, Thyme text) reproducing the examples of Hergel & "
             "Lefebvre, *3D Fabrication of 2D Mechanisms* (2015).",
             "They are generated by `python3 tools/gen_examples.py` (which also checks them: "
             "ids, outlines, anchors, gear clearances, four-bar conditions and a kinematic "
             "sweep of one period); do not edit them by hand.", "",
             "| file | what it shows |", "| --- | --- |"]
    for sc in scenes:
        lines.append("| `%s.phn` | %s |" % (sc.name, sc.comment))
    lines += ["",
              "`scissor.mechfab.json` is the settings sidecar of `scissor.phn`: it lists "
              "the geomIDs of the driver parts (crank gears, rods, bracket) to exclude "
              "from fabrication after the simulation.", "",
              "Conventions: metres at Algodoo scale (mechfab rescales to 150 mm), gravity "
              "on, mechanisms hang on the background wall (no ground plane), the small brown "
              "box glued to the background (collideSet 0, nothing hinged to it) marks the "
              "base of the chassis; `scissor.phn` has none since nothing of it is attached to "
              "the background once the drivers are excluded. Involute gears: module 0.12 m, "
              "20 deg pressure angle, 0.025 m gap per flank at rest (more than the 2 x 0.01 m "
              "polygon skin of Box2D). Parts that overlap without interacting have disjoint "
              "collideSets; gears, the slider, its pin and guides share a layer.",
              ""]
    with open(os.path.join(out_dir, "README.md"), "w", encoding="utf-8", newline="\n") as f:
        f.write("\n".join(lines))


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(here, "..", "examples"))
    ap.add_argument("--only", default="", help="comma separated scene names")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    out_dir = os.path.normpath(args.out)
    only = set(filter(None, args.only.split(",")))
    os.makedirs(out_dir, exist_ok=True)
    built, failed, table = [], [], []
    for name, fn in SCENES:
        if only and name not in only:
            continue
        sc = fn()
        print("== %s" % name)
        chk = Checker(sc, verbose=not args.quiet)
        ok = chk.run()
        cnt = counts(sc)
        if name in MIN_GEOMS and cnt["geoms"] < MIN_GEOMS[name]:
            chk.fail("only %d geoms (need %d)" % (cnt["geoms"], MIN_GEOMS[name]))
        if not chk.errors:
            path = os.path.join(out_dir, name + ".phn")
            text = write_phn(sc, path)
            chk.check_readback(text)
            side = write_sidecar(sc, out_dir)
            if side:
                print("    wrote %s" % side)
        for n in sc.notes:
            print("    note: " + n)
        for e in chk.errors:
            print("    ERROR: " + e)
        if chk.errors:
            failed.append(name)
            path = os.path.join(out_dir, name + ".phn")
            if os.path.exists(path):
                os.remove(path)     # never leave a file that failed its checks
        else:
            built.append(sc)
        gears = chk.info.get("gears") or []
        table.append((name, cnt, gears, chk.info.get("extent"), not chk.errors))
    if not only:
        write_readme(built, out_dir)
    print("")
    print("%-12s %5s %6s %6s %4s %6s %4s  %-25s %s" % (
        "scene", "geoms", "bodies", "hinges", "fix", "motors", "ok", "extent (m)",
        "gear clearance rest/rolling (m)"))
    for name, cnt, gears, ext, ok in table:
        e = "-" if not ext else "%.1f..%.1f x %.1f..%.1f" % (ext[0], ext[2], ext[1], ext[3])
        gc = " ".join("%.3f/%.3f" % (g[5], g[6]) for g in gears)
        print("%-12s %5d %6d %6d %4d %6d %4s  %-25s %s" % (
            name, cnt["geoms"], cnt["bodies"], cnt["hinges"], cnt["fixjoints"],
            cnt["motors"], "yes" if ok else "NO", e, gc))
    if failed:
        print("FAILED: " + ", ".join(failed))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
