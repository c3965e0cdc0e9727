"""Zoo mechanisms: gears.  Each function returns a gen_examples.Scene; SCENES
lists them in README order.

The external involute gears are gen_examples' GearSpec (module 0.12 m, 20 deg,
THIN = half of the 0.025 m flank gap).  The racks, ring gears and the
elliptical gears below have their own tooth generators (textbook geometry,
written here): every flank is moved back by THIN along its normal, so a pair
made of any of them and a GearSpec gear has 0.025 m of play per flank at rest,
more than Box2D's 2 x 0.01 m polygon skin.
"""

from .common import *  # noqa: F401,F403

ALPHA = math.radians(20.0)          # pressure angle, as GearSpec


def _inv(a):
    return math.tan(a) - a


# ---------------------------------------------------------------------------
# Tooth generators
# ---------------------------------------------------------------------------

def rack_edge(m, u0, u1, first_tooth, thin=THIN, add=1.0, ded=1.25):
    """Toothed edge of a straight rack in its own frame: u along the pitch
    line, v across it, teeth pointing to +v (the tips at v = add*m, the roots
    at v = -ded*m).  Teeth are centred at u = first_tooth + k*pi*m; the edge
    runs at the tip level from u0 to u1 with a tooth space wherever a whole
    space fits.  Straight flanks at the pressure angle, each moved back by
    'thin' along its normal.  Returns the edge points in order of increasing u."""
    p = math.pi * m
    ta = math.tan(ALPHA)
    w = p / 4.0 - thin / math.cos(ALPHA)          # half tooth thickness on the pitch line

    def hw(v):                                    # half tooth width at height v
        return w - v * ta
    pts = [(u0, add * m)]
    k = math.ceil((u0 - first_tooth) / p - 1.0)
    while True:
        c0, c1 = first_tooth + k * p, first_tooth + (k + 1) * p   # teeth around space k
        if c0 + hw(add * m) < u0:
            k += 1
            continue
        if c1 - hw(add * m) > u1:
            break
        pts += [(c0 + hw(add * m), add * m), (c0 + hw(-ded * m), -ded * m),
                (c1 - hw(-ded * m), -ded * m), (c1 - hw(add * m), add * m)]
        k += 1
    pts.append((u1, add * m))
    return pts


def ring_hole(m, z, phase, centre, thin=THIN, add=1.0, ded=1.25, n_flank=8):
    """Toothed hole of an internal (ring) gear with z teeth: its teeth point
    inwards, tips at R - add*m, space bottoms at R + ded*m (R = m z / 2).  The
    flanks are involutes of the base circle R cos(20 deg): a ring tooth has the
    shape of the tooth space of an external gear, so its half angle at radius
    rho is pi/2z - inv(20) + inv(alpha_rho) - thin/rb.  'phase' is the world
    angle of the axis of ring tooth 0.  Returns the loop (CCW; Scene.polygon
    turns holes CW)."""
    R = m * z / 2.0
    rb = R * math.cos(ALPHA)
    r_tip, r_root = R - add * m, R + ded * m
    if r_tip < rb:
        raise ValueError("ring tooth tips inside the base circle")

    def tau(rho):
        return (math.pi / (2 * z) - _inv(ALPHA) + _inv(math.acos(rb / rho)) - thin / rb)
    if math.pi / z - tau(r_root) < 0.02 / r_root:
        raise ValueError("tooth space pointed at the root")
    radii = [r_root + (r_tip - r_root) * i / (n_flank - 1.0) for i in range(n_flank)]
    pts = []
    for k in range(z):
        c = phase + 2 * math.pi * k / z
        for rho in radii:                              # flank in, root -> tip
            pts.append(polar(rho, c - tau(rho), centre))
        pts.append(polar(r_tip, c, centre))            # tip
        for rho in reversed(radii):                    # flank out, tip -> root
            pts.append(polar(rho, c + tau(rho), centre))
        a0, a1 = c + tau(r_root), c + 2 * math.pi / z - tau(r_root)
        for t in (1.0 / 3, 2.0 / 3):                   # space bottom
            pts.append(polar(r_root, a0 + (a1 - a0) * t, centre))
    return pts


def internal_mating_phase(spec, phi_p, c_p, z_ring, c_ring):
    """Tooth-axis angle of a ring gear (z_ring teeth, centre c_ring) that
    meshes centred with the GearSpec pinion inside it (tooth axis phi_p,
    centre c_p).  The pitch circles touch on the ray from the ring centre
    through the pinion centre; there a pinion tooth sits mid-way in a ring
    tooth space, both measured along the common pitch point direction."""
    beta = angle_of(sub(c_p, c_ring))
    t_p = (spec.z * (phi_p - beta) / (2 * math.pi)) % 1.0
    return beta + 2 * math.pi * ((t_p + 0.5) % 1.0) / z_ring


def internal_phase_error(spec, phi_p, c_p, z_ring, phi_r, c_ring):
    beta = angle_of(sub(c_p, c_ring))
    t_p = spec.z * (phi_p - beta) / (2 * math.pi)
    t_r = z_ring * (phi_r - beta) / (2 * math.pi)
    e = (t_r - t_p - 0.5) % 1.0
    return min(e, 1.0 - e)


def mutilated_outline(spec, phase, centre, keep, r_blank, lead_tip=None):
    """GearSpec outline with only teeth 0..keep-1 (tooth k's axis at
    phase + k*2pi/z, CCW); the rest of the rim is cut down to r_blank, below
    the root circle, so that the mating rack runs free there.  With lead_tip
    the tip of the last tooth (the leading one when turning CCW) is cut down
    to that radius."""
    full = spec.outline(phase, (0.0, 0.0))
    per = len(full) // spec.z
    pts = []
    for k in range(keep):
        blk = full[k * per:(k + 1) * per]
        if lead_tip is not None and k == keep - 1:
            blk = [q if math.hypot(*q) <= lead_tip else mul(q, lead_tip / math.hypot(*q))
                   for q in blk]
        pts += blk if k < keep - 1 else blk[:-2]      # drop the last root arc
    a_last = angle_of(pts[-1])
    a_first = angle_of(pts[0])
    while a_first < a_last:
        a_first += 2 * math.pi
    d = 0.35 * (spec.pitch_angle / 2)
    pts.append(polar(spec.rf, a_last + d))
    n = max(8, int((a_first - a_last) / 0.12))
    for i in range(n + 1):
        pts.append(polar(r_blank, a_last + d + (a_first - a_last - 2 * d) * i / n))
    pts.append(polar(spec.rf, a_first - d))
    return [add(centre, p) for p in pts]


def dot2(a, b):
    return a[0] * b[0] + a[1] * b[1]


class EllipseGear(object):
    """Elliptical pitch curve turning about a focus: r(phi) = a(1-e^2)/(1+e cos phi),
    phi from the near vertex (periapsis).  N teeth (odd, so that two equal
    gears mesh: tooth at periapsis, space at apoapsis) spaced evenly by arc
    length.  Each flank is the envelope of a straight-sided rack cutter rolling
    on the pitch curve: for the rack touching the pitch curve at arc s, the
    generated point is the foot of the perpendicular from the pitch point P(s)
    onto the cutter flank (law of gearing).  Two pitch curves that roll on each
    other and are cut by the same rack are conjugate."""

    def __init__(self, a, e, N, thin=THIN, add=1.0, ded=1.25, n_tab=6000):
        self.a, self.e, self.N = a, e, N
        self.c = a * e
        self.b = a * math.sqrt(1 - e * e)
        # arc length table over phi
        self.phis = [2 * math.pi * i / n_tab for i in range(n_tab + 1)]
        pts = [self.pitch_point(f) for f in self.phis]
        s = [0.0]
        for i in range(1, len(pts)):
            s.append(s[-1] + dist(pts[i - 1], pts[i]))
        self.s_tab = s
        self.P = s[-1]
        self.p = self.P / N
        self.m = self.p / math.pi
        self.thin, self.add, self.ded = thin, add, ded

    def r(self, phi):
        return self.a * (1 - self.e ** 2) / (1 + self.e * math.cos(phi))

    def pitch_point(self, phi):
        return polar(self.r(phi), phi)

    def phi_of_s(self, s):
        s = s % self.P
        lo, hi = 0, len(self.s_tab) - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if self.s_tab[mid] <= s:
                lo = mid
            else:
                hi = mid
        f = (s - self.s_tab[lo]) / (self.s_tab[hi] - self.s_tab[lo])
        return self.phis[lo] + f * (self.phis[hi] - self.phis[lo])

    def frame(self, s):
        """Pitch point, unit tangent (CCW) and outward normal at arc s."""
        phi = self.phi_of_s(s)
        r = self.r(phi)
        dr = self.a * (1 - self.e ** 2) * self.e * math.sin(phi) / (1 + self.e * math.cos(phi)) ** 2
        t = (dr * math.cos(phi) - r * math.sin(phi), dr * math.sin(phi) + r * math.cos(phi))
        L = math.hypot(*t)
        t = (t[0] / L, t[1] / L)
        return polar(r, phi), t, (t[1], -t[0])

    def flank(self, uk, side, v):
        """Point of the flank that crosses the pitch curve at arc uk, at
        cutter height v (v > 0 outside the pitch curve); side -1 = flank on the
        low-arc side of its tooth, +1 = high-arc side."""
        sa, ca = math.sin(ALPHA), math.cos(ALPHA)
        delta = -side * v / (sa * ca)           # rolling position s = uk + delta
        P, t, n = self.frame(uk + delta)
        # foot of the perpendicular from P onto the cutter flank
        return add(P, add(mul(t, -delta * ca * ca), mul(n, -side * delta * sa * ca)))

    def corner(self, uk, side, s):
        """Where the tip corner of the cutter flank crossing the pitch curve at
        arc uk is, with the cutter touching the pitch curve at arc s (its path
        is the trochoid that cuts the root fillet)."""
        uc = uk + side * self.ded * self.m * math.tan(ALPHA)
        P, t, n = self.frame(s)
        return add(P, add(mul(t, uc - s), mul(n, -self.ded * self.m)))

    def project(self, X, s_guess):
        """Arc of the pitch point whose normal passes through X, and the
        height of X above the pitch curve along that normal."""
        s = s_guess
        for _ in range(8):
            P, t, n = self.frame(s)
            s += dot2(sub(X, P), t)
        P, t, n = self.frame(s)
        return s, dot2(sub(X, P), n)

    def offset(self, s, h):
        P, t, n = self.frame(s)
        return add(P, mul(n, h))

    def outline(self, nf=9):
        """Outline in the gear's own frame (focus at the origin, periapsis on
        +x), CCW.  Per tooth: fillet (cutter corner trochoid), flank from the
        cutter tip up to the gear's tip height, tip along the pitch curve offset
        by add*m, the other flank and fillet, root along the offset -ded*m."""
        m = self.m
        w = self.p / 4.0 - self.thin / math.cos(ALPHA)
        sa, ca = math.sin(ALPHA), math.cos(ALPHA)
        top = self.add * m

        def v_top(uk, side):
            lo, hi = 0.0, top
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                if self.project(self.flank(uk, side, mid), uk)[1] < top:
                    lo = mid
                else:
                    hi = mid
            return lo

        def fillet(uk, side):
            # corner path from the root (s = corner's own arc) to the flank's
            # lowest point (s = uk + side * ded m / (sin cos))
            s_root = uk + side * self.ded * m * math.tan(ALPHA)
            s_flank = uk + side * self.ded * m / (sa * ca)
            return [self.corner(uk, side, s_root + (s_flank - s_root) * f)
                    for f in (0.0, 0.35, 0.7)]
        pts = []
        for k in range(self.N):
            uc = k * self.p
            ul, ur = uc - w, uc + w
            vl, vr = v_top(ul, -1), v_top(ur, +1)
            vsl = [-self.ded * m + (vl + self.ded * m) * i / (nf - 1.0) for i in range(nf)]
            vsr = [-self.ded * m + (vr + self.ded * m) * i / (nf - 1.0) for i in range(nf)]
            left = fillet(ul, -1) + [self.flank(ul, -1, v) for v in vsl]
            right = [self.flank(ur, +1, v) for v in reversed(vsr)] + fillet(ur, +1)[::-1]
            sl = self.project(left[-1], ul)[0]
            sr = self.project(right[0], ur)[0]
            tip = [self.offset(sl + (sr - sl) * f, top) for f in (1.0 / 3, 2.0 / 3)]
            s0 = ur + self.ded * m * math.tan(ALPHA)
            s1 = uc + self.p - w - self.ded * m * math.tan(ALPHA)
            root = [self.offset(s0 + (s1 - s0) * f, -self.ded * m) for f in (1.0 / 3, 2.0 / 3)]
            pts += left + tip + right + root
        return pts


# ---------------------------------------------------------------------------
# Scenes
# ---------------------------------------------------------------------------

M = 0.12                            # module of every gear here, metres


def rack_pinion():
    """A motor turns one way, so a plain pinion and a finite rack would run
    the rack out of its guides.  The classic remedy that keeps running is the
    stamp mill / drop hammer: the pinion keeps only 3 of its 18 teeth (the
    rest of its rim is cut down below the root circle), lifts the vertical
    rack while they mesh and lets go of it when the toothless part comes
    round; the rack falls back under gravity onto a glued anvil and waits
    there for the first tooth of the next turn.  The rack slides on two pins
    glued to the background that run in a long slot in its body (compact:
    side rails would need a rack twice as long because the teeth face the
    pinion).  A rack waiting at rest is not where a meshing rack would be, so
    the leading tooth's tip is cut down to r + m/4 and the anvil holds the
    rack where that tooth's flank meets the rack tooth tip at the start of the
    line of action (leading tooth 26 deg before the centre line): the first
    push is along the line of action, not a tip-on-corner knock."""
    sc = Scene("rack-pinion", "Rack and sector pinion (drop stamp)",
               "motor pinion with 3 of 18 teeth lifts a vertical rack sliding on two glued "
               "pins in its slot, then lets it fall back onto a glued anvil")
    sp = GearSpec(M, 18, THIN)
    keep = 3
    Cp = (0.0, 5.6)
    p = math.pi * M
    th_wait = math.radians(-26.0)                        # leading tooth when it meets the rack
    lead0 = math.radians(-100.0)                         # leading tooth at rest
    phase = lead0 - (keep - 1) * sp.pitch_angle          # tooth 0 = trailing tooth
    pinion = sc.polygon("pinion", [mutilated_outline(sp, phase, Cp, keep, sp.rf - 0.1,
                                                     lead_tip=sp.r + 0.25 * M)],
                        ORANGE, collide=A)
    sc.hinge(pinion, None, Cp, motor=motor(1.0, True, 800.0))
    # rack: pitch line x = r, teeth pointing -x; at rest the space the leading
    # tooth enters is where a meshing rack would be for that tooth at th_wait
    y_space = Cp[1] + sp.r * th_wait
    x_tip, x_root = sp.r - M, sp.r + 1.25 * M
    wall, slot_w, pin_r = 0.24, 0.36, 0.15
    x_s0 = x_root + wall
    x_s1 = x_s0 + slot_w
    x_back = x_s1 + wall
    y_top = Cp[1] + 1.2
    y_bot = y_space - 2.6 - 2 * p
    first = y_space + p / 2                              # a tooth above the first space
    edge = rack_edge(M, y_space - 2.2, first + p / 2, first - 12 * p)   # plain below
    outer = [(sp.r - v, u) for (u, v) in edge]           # rack frame -> world
    outer = [(x_tip, y_bot)] + [q for q in outer if q[1] > y_bot] + \
        [(x_tip, y_top), (x_back, y_top), (x_back, y_bot)]
    outer = [q for q in outer if q[1] <= y_top]
    slot = [(x_s0, y_bot + 0.3), (x_s1, y_bot + 0.3), (x_s1, y_top - 0.3), (x_s0, y_top - 0.3)]
    rack = sc.polygon("rack", [outer, slot], BLUE, collide=A)
    x_pin = 0.5 * (x_s0 + x_s1)
    for name, y in (("pin-high", y_top - 0.3 - 0.05 - pin_r),
                    ("pin-low", y_top - 0.3 - 0.05 - pin_r - 2.2)):
        glued(sc.circle(name, (x_pin, y), pin_r, DARKBROWN, body=0, collide=A))
    rail(sc, "anvil", x_tip - 0.2, x_back + 0.2, y_bot - 0.5, y_bot, collide=A)
    base(sc, (-1.2, y_bot - 0.3))
    return sc


def gear_idler():
    """Driver, idler and driven gear in a row on background hinges: the
    idler changes only the sense of the output (driver and driven turn the
    same way) and leaves the ratio z1/z3 = 15/30."""
    sc = Scene("gear-idler", "Gear train with an idler",
               "driver (z=15, motor), idler (z=20) and driven gear (z=30) on background "
               "hinges; the output turns the same way as the driver at half its speed")
    s1, s2, s3 = GearSpec(M, 15, THIN), GearSpec(M, 20, THIN), GearSpec(M, 30, THIN)
    c1 = (-2.5, 3.0)
    c2 = mesh_centre(s1, c1, s2, math.radians(20.0))
    c3 = mesh_centre(s2, c2, s3, math.radians(-15.0))
    ph1 = 0.0
    ph2 = mating_phase(s1, ph1, c1, s2, c2)
    ph3 = mating_phase(s2, ph2, c2, s3, c3)
    g1 = sc.gear("driver", s1, c1, ph1, ORANGE, collide=A)
    g2 = sc.gear("idler", s2, c2, ph2, GREEN, collide=A)
    g3 = sc.gear("driven", s3, c3, ph3, BLUE, collide=A)
    sc.hinge(g1, None, c1, motor=motor(1.5, True, 400.0))
    sc.hinge(g2, None, c2)
    sc.hinge(g3, None, c3)
    base(sc, (0.0, 1.0))
    return sc


def internal_gear():
    """A z=18 pinion meshing inside a z=36 ring gear.  The ring is one
    polygon, an outer circle with the toothed hole; its teeth are stub teeth
    (addendum 0.8 module) as usual for internal gears, which keeps their tips
    clear of the pinion's flank below its base circle.  A ring has no
    material at its centre, so, as a user does, a spoke bar is welded across
    it and hinged to the background there; the spoke sweeps over the pinion
    and its axle, so it is on its own layer."""
    sc = Scene("internal-gear", "Internal gear",
               "z=18 motor pinion inside a z=36 ring gear (polygon with a toothed hole) "
               "carried by a welded spoke; both on background hinges, same sense, ratio 1/2")
    sp = GearSpec(M, 18, THIN)
    zr = 36
    R = M * zr / 2
    Cr = (0.0, 3.6)
    Cp = (Cr[0] + R - sp.r, Cr[1])
    php = 0.0
    phr = internal_mating_phase(sp, php, Cp, zr, Cr)
    r_out = R + 1.25 * M + 0.35
    ring = sc.polygon("ring", [circle_loop_ccw(Cr, r_out, 96),
                               ring_hole(M, zr, phr, Cr, add=0.8)], BLUE, collide=A)
    pinion = sc.gear("pinion", sp, Cp, php, ORANGE, collide=A)
    ang = math.radians(90.0)
    e0, e1 = polar(r_out - 0.12, ang, Cr), polar(r_out - 0.12, ang + math.pi, Cr)
    spoke = sc.bar("spoke", e0, e1, width=0.3, ext=0.0, color=SLATE, body=ring, collide=B)
    sc.fix(spoke, ring, polar(r_out - 0.15, ang, Cr))
    sc.hinge(pinion, None, Cp, motor=motor(1.5, True, 400.0))
    sc.hinge(spoke, None, Cr)
    base(sc, (0.0, 0.6))
    return sc


def circle_loop_ccw(c, r, n):
    return [polar(r, 2 * math.pi * i / n, c) for i in range(n)]


def planetary():
    """Sun z=15 (motor), three planets z=15 on a carrier, fixed ring z=45
    (stub teeth, addendum 0.8 module) glued to the background.  (15 + 45) / 3 = 20,
    so three planets 120 deg apart all mesh; carrier / sun = 15 / 60 = 1/4,
    planets turn -2 times per carrier turn.  The carrier (a three-armed
    plate hinged to the background on the sun's axis) lies over the sun and
    the planets, so it is on its own layer."""
    sc = Scene("planetary", "Planetary gear set",
               "sun (z=15, motor), three planets (z=15) hinged to a carrier, fixed ring "
               "(z=45) glued to the background; carrier turns at 1/4 of the sun")
    zs, zp, zr = 15, 15, 45
    ss, spl = GearSpec(M, zs, THIN), GearSpec(M, zp, THIN)
    R = M * zr / 2
    C = (0.0, 4.0)
    phr = 0.0
    r_out = R + 1.25 * M + 0.35
    ring = sc.polygon("ring", [circle_loop_ccw(C, r_out, 120),
                               ring_hole(M, zr, phr, C, add=0.8)], DARKBROWN, body=0, collide=A)
    glued(ring)
    a = ss.r + spl.r
    cps = [polar(a, math.radians(90 + 120 * k), C) for k in range(3)]
    # planet phases from the ring, the sun's from planet 0
    phps = []
    for cp in cps:
        beta = angle_of(sub(cp, C))
        t_r = (zr * (phr - beta) / (2 * math.pi)) % 1.0
        phps.append(beta + 2 * math.pi * ((t_r - 0.5) % 1.0) / zp)
    for cp, ph in zip(cps, phps):
        assert internal_phase_error(spl, ph, cp, zr, phr, C) < 1e-9
    phs = mating_phase(spl, phps[0], cps[0], ss, C)
    for cp, ph in zip(cps, phps):
        err = ge.mesh_phase_error(ss, phs, C, spl, ph, cp)
        assert err < 1e-9, err
    sun = sc.gear("sun", ss, C, phs, ORANGE, collide=A)
    sc.hinge(sun, None, C, motor=motor(2.0, True, 600.0))
    arm = []
    for k in range(3):
        t0 = math.radians(90 + 120 * k)
        for da, rr in ((-0.16, a + 0.32), (0.16, a + 0.32), (0.5, 0.55)):
            arm.append(polar(rr, t0 + da if rr > 1 else t0 + 1.05, C))
    carrier = sc.polygon("carrier", [arm], PURPLE, collide=B)
    sc.hinge(carrier, None, C)
    cols = (GREEN, TEAL, LIME)
    for k, (cp, ph) in enumerate(zip(cps, phps)):
        pl = sc.gear("planet%d" % (k + 1), spl, cp, ph, cols[k], collide=A)
        sc.hinge(pl, carrier, cp)
    base(sc, (0.0, 0.4))
    return sc


def elliptical_gears():
    """Two equal elliptical gears (a = 1.6 m, e = 0.4), each turning about a
    focus, centre distance 2a: the pitch ellipses roll on each other, the
    ratio swinging between (1-e)/(1+e) and (1+e)/(1-e) each turn (quick
    return).  25 teeth (odd: tooth at the near vertex of one meets the space
    at the far vertex of the other), spaced by arc length and cut by rolling
    a rack cutter on the pitch curve, so the pair is conjugate all round."""
    sc = Scene("elliptical-gears", "Elliptical gears",
               "two equal elliptical gears (25 teeth) turning about their foci, 2a apart; "
               "the driven one turns 0.43..2.33 times as fast as the motor one over each turn")
    a, e, N = 1.6, 0.4, 25
    eg = EllipseGear(a, e, N)
    out = eg.outline()
    O1 = (-a, 3.4)
    O2 = (a, 3.4)
    g1 = sc.polygon("driver", [[add(O1, q) for q in out]], ORANGE, collide=A)
    g2 = sc.polygon("driven", [[add(O2, q) for q in out]], BLUE, collide=A)
    sc.hinge(g1, None, O1, motor=motor(1.0, True, 500.0))
    sc.hinge(g2, None, O2)
    base(sc, (0.0, 0.8))
    return sc


def gear_puppet():
    """A waving puppet: the motor pinion (z=15) turns a sun-face gear (z=30)
    with its eyes and smile cut out of it; a crank pin on the face gear
    drives a rod to the puppet's shoulder lever (a crank-rocker four-bar:
    crank 0.6, rod 3.0, lever 1.2, ground 3.22 m), so the arm, bent at the
    shoulder, waves through ~60 deg once per turn of the face.  The puppet's
    body and head are glued to the background on a layer of their own (the
    lever and the rod pass over them); the arm is hinged to the body at the
    shoulder."""
    sc = Scene("gear-puppet", "Waving gear puppet",
               "motor pinion turns a sun-face gear (eyes and smile cut out); its crank pin "
               "and a rod make a puppet glued to the background wave its arm")
    sm, sf = GearSpec(M, 15, THIN), GearSpec(M, 30, THIN)
    O = (0.0, 4.3)
    cM = mesh_centre(sf, O, sm, math.radians(-90.0))
    phF = 0.0
    phM = mating_phase(sf, phF, O, sm, cM)
    eyes = [circle_loop_ccw(add(O, (x, 0.5)), 0.22, 24) for x in (-0.55, 0.55)]
    smile = [polar(1.15, math.radians(a), O) for a in range(215, 330, 10)] + \
        [polar(0.85, math.radians(a), O) for a in range(325, 210, -10)]
    face = sc.polygon("face-gear", [sf.outline(phF, O)] + eyes + [smile], YELLOW, collide=A)
    pinion = sc.gear("pinion", sm, cM, phM, ORANGE, collide=A)
    sc.hinge(pinion, None, cM, motor=motor(1.5, True, 400.0))
    sc.hinge(face, None, O)
    # puppet (glued decoration): body, head; shoulder S on the body's right
    S = (3.2, 4.7)
    body = glued(sc.polygon("body", [[(2.3, 2.6), (3.4, 2.6), (3.3, 4.9), (2.4, 4.9)]],
                            (0.35, 0.55, 0.80), body=0, collide=D))
    glued(sc.circle("head", (2.85, 5.45), 0.45, CREAM, body=0, collide=D))
    a_c, b_c, c_c = 0.6, 3.0, 1.2
    P = polar(a_c, math.radians(-30.0), O)             # crank pin at rest
    Q = circle_intersection(S, c_c, P, b_c, left=True)  # lever end, below S-P
    rod = sc.bar("rod", P, Q, width=0.22, color=RED, collide=B)
    lever = sc.bar("lever", Q, S, width=0.26, color=CORAL, collide=C)
    up = angle_of(sub(S, Q)) - math.radians(30.0)       # arm bent 30 deg at the shoulder
    H = polar(1.5, up, S)
    arm = sc.bar("arm", S, H, width=0.26, color=CORAL, body=lever, collide=C)
    hand = sc.circle("hand", H, 0.24, CREAM, body=lever, collide=C)
    sc.fix(arm, lever, S)
    sc.fix(hand, arm, H)
    sc.hinge(rod, face, P)
    sc.hinge(rod, lever, Q)
    sc.hinge(lever, body, S)
    sc.add_fourbar("wave", O, P, Q, S, face)
    base(sc, (3.6, 1.0))
    return sc


SCENES = [
    ("rack-pinion", rack_pinion),
    ("gear-idler", gear_idler),
    ("internal-gear", internal_gear),
    ("planetary", planetary),
    ("elliptical-gears", elliptical_gears),
    ("gear-puppet", gear_puppet),
]
