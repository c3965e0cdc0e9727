"""Zoo mechanisms: cams.  Each function returns a gen_examples.Scene; SCENES
lists them in README order."""

from .common import *  # noqa: F401,F403
from gen_examples import shapes_overlap, shapes_min_distance


# ---------------------------------------------------------------------------
# Shapes a user draws for these (as polygons, world coordinates)
# ---------------------------------------------------------------------------


def arc(centre, r, a0, a1, n):
    """n+1 points on the circle (centre, r) from angle a0 to a1 (radians)."""
    return [polar(r, a0 + (a1 - a0) * i / float(n), centre) for i in range(n + 1)]


def pear_cam(centre, r_base, nose_dist, r_nose, nose_angle, n_base=36, n_nose=14):
    """The pear-shaped cam: the convex hull of a base circle about the axle
    and a smaller nose circle 'nose_dist' away in direction 'nose_angle'
    (two circles joined by their outer tangents).  CCW outline."""
    alpha = math.asin((r_base - r_nose) / nose_dist)   # tangent lines' tilt
    half = math.pi / 2 - alpha                          # tangent points, from the nose axis
    nose_c = polar(nose_dist, nose_angle, centre)
    pts = arc(nose_c, r_nose, nose_angle - half, nose_angle + half, n_nose)
    pts += arc(centre, r_base, nose_angle + half, nose_angle + 2 * math.pi - half, n_base)[1:-1]
    return pts


def ratchet_loop(centre, z, r_tip, r_root, phase):
    """Saw-tooth ratchet wheel that is driven clockwise: each tooth's back
    rises in a straight line from the root to the tip going CCW, then the
    radial face drops back to the root.  'phase' is the world angle of one
    radial face."""
    pts = []
    pitch = 2 * math.pi / z
    for i in range(z):
        f = phase + i * pitch                      # radial face of tooth i
        pts.append(polar(r_root, f, centre))       # root at the foot of the face
        for t in (0.25, 0.5, 0.75):                # the back, root -> next tip
            pts.append(lerp(polar(r_root, f, centre), polar(r_tip, f + pitch, centre), t))
        pts.append(polar(r_tip, f + pitch, centre))  # tip, top of the next face
    return pts


def pawl_loop(pivot, nose, width, back=0.15):
    """A straight pawl from its pivot to a square nose ('back' past the
    pivot); the nose edge is perpendicular to the pawl's axis."""
    u = mul(sub(nose, pivot), 1.0 / dist(nose, pivot))
    n = (-u[1] * width / 2, u[0] * width / 2)
    b = sub(pivot, mul(u, back))
    return [add(b, n), sub(b, n), sub(nose, n), add(nose, n)]


def lift_off(loop, pivot, obstacle, gap, ccw=True):
    """Turn the pawl outline about its pivot away from the obstacle (a world
    shape) until it is 'gap' clear of it."""
    step = math.radians(0.05) * (1 if ccw else -1)
    cur = loop
    for _ in range(4000):
        if not shapes_overlap([cur], obstacle) and \
                shapes_min_distance([cur], obstacle, 0.2) >= gap:
            return cur
        cur = [add(pivot, rot(sub(p, pivot), step)) for p in cur]
    raise ValueError("pawl cannot be lifted clear")


# ---------------------------------------------------------------------------
# Scenes
# ---------------------------------------------------------------------------


def geneva_drive():
    """Four-slot Geneva drive (external).  With the centre distance C the
    pin circle has radius a = C sin(45 deg) so the pin enters and leaves each
    slot along the slot's axis (no shock): the wheel turns 90 deg during a quarter turn of the
    driver and is held by the locking disc for the other three quarters (the
    disc runs in the concave arc between two slots; the crescent cut in the
    disc lets the wheel's horns pass while it indexes)."""
    sc = Scene("geneva-drive", "Geneva drive",
               "four-slot Geneva drive: a motor wheel with a pin and a crescent locking disc "
               "indexes a slotted wheel 90 deg per turn and locks it in between")
    D, W = (-1.2, 4.0), (1.2, 4.0)
    C = dist(D, W)
    a = C * math.sin(math.pi / 4)         # pin circle radius (1.697)
    R = C * math.cos(math.pi / 4)         # wheel radius at the slot mouths (1.697)
    rp = 0.15                             # pin radius
    hw = rp + GUIDE_GAP                   # half width of a slot
    r_bot = (C - a) - rp - 0.05           # slot bottom (pin's deepest inner edge + 0.05)
    # outer radius of the wheel: the horns stop 0.05 short of where the slot edges leave the
    # pin circle, as real wheels truncate them; drawn to that point, their tips carved by the
    # locking disc (which rattles in its arc) were a wall's width at 150 mm and the print
    # was refused or not as the simulation's rattle happened to fall (145 mm: refused)
    R_out = math.hypot(R, rp) - 0.05
    R_lock = 1.40                         # locking disc radius
    rho = R_lock + 0.05                   # concave locking arcs of the wheel
    # wheel at rest: the lobe between the slots at 135 and 225 deg faces the driver
    slots = [math.radians(45 + 90 * k) for k in range(4)]

    def lobe_radius(beta, bis):
        """Outline radius of the lobe whose bisector is 'bis' along the ray beta
        from W: the outer circle cut by the concave arc centred C away."""
        dlt = beta - bis
        s = C * math.sin(dlt)
        if abs(s) >= rho or math.cos(dlt) <= 0:
            return R_out
        r1 = C * math.cos(dlt) - math.sqrt(rho * rho - s * s)
        return min(R_out, r1)

    def edge_exit(sig, side, bis):
        """Point where the slot edge (offset side*hw from the slot axis sig)
        leaves the lobe 'bis' (bisection on t along the edge)."""
        u, nrm = polar(1.0, sig), polar(1.0, sig + math.pi / 2)
        lo, hi = r_bot, R_out + 0.5
        for _ in range(60):
            t = (lo + hi) / 2
            p = add(mul(u, t), mul(nrm, side * hw))
            r, beta = math.hypot(*p), math.atan2(p[1], p[0])
            if r < lobe_radius(beta, bis):
                lo = t
            else:
                hi = t
        return add(mul(u, lo), mul(nrm, side * hw))

    loop = []
    for k, sig in enumerate(slots):
        u, nrm = polar(1.0, sig), polar(1.0, sig + math.pi / 2)
        bis_prev, bis_next = sig - math.pi / 4, sig + math.pi / 4
        e_in = edge_exit(sig, -1, bis_prev)
        e_out = edge_exit(sig, +1, bis_next)
        loop.append(e_in)
        loop.append(add(mul(u, r_bot), mul(nrm, -hw)))
        loop.append(add(mul(u, r_bot), mul(nrm, hw)))
        loop.append(e_out)
        # lobe from this slot's +hw edge to the next slot's -hw edge
        nxt = edge_exit(sig + math.pi / 2, -1, bis_next)
        b0 = math.atan2(e_out[1], e_out[0])
        b1 = math.atan2(nxt[1], nxt[0])
        while b1 < b0:
            b1 += 2 * math.pi
        n = 40
        for i in range(1, n):
            beta = b0 + (b1 - b0) * i / n
            loop.append(polar(lobe_radius(beta, bis_next), beta))
    wheel_loop = [add(W, p) for p in loop]
    wheel = sc.polygon("geneva-wheel", [wheel_loop], BLUE, collide=A)
    sc.hinge(wheel, None, W)

    # driver: a disc on the motor, the pin and the locking disc welded on it
    pin_dir = math.pi                     # pin opposite the wheel at rest
    drive = sc.circle("drive-wheel", D, a + rp + 0.15, ORANGE, collide=B)
    sc.hinge(drive, None, D, motor=motor(1.5, True, 500.0))
    pc = polar(a, pin_dir, D)
    pin = sc.circle("pin", pc, rp, YELLOW, body=drive, collide=A)
    sc.fix(pin, drive, pc)
    # crescent: the locking disc with a circular cut on the pin side, centred
    # where the wheel axle is when the pin is half way through a slot
    cut_c = polar(C, pin_dir, D)
    cut_r = R_out + 0.12
    # the cut circle meets the disc circle at +-gam from the pin direction
    cg = (R_lock ** 2 + C ** 2 - cut_r ** 2) / (2 * R_lock * C)
    gam = math.acos(cg)
    disc_pts = arc(D, R_lock, pin_dir + gam, pin_dir + 2 * math.pi - gam, 60)
    # the cut's arc, from the lower meeting point back to the upper one
    p_lo, p_hi = disc_pts[-1], disc_pts[0]
    c0 = angle_of(sub(p_lo, cut_c))
    c1 = angle_of(sub(p_hi, cut_c))
    while c1 > c0:
        c1 -= 2 * math.pi
    cut_pts = arc(cut_c, cut_r, c0, c1, 24)[1:-1]
    lock = sc.polygon("locking-disc", [disc_pts + cut_pts], RED, body=drive, collide=A)
    sc.fix(lock, drive, D)
    base(sc, (0.0, 1.0))
    return sc


def ratchet_pawl():
    """Ratchet and pawl.  A crank-rocker four-bar rocks a lever about the
    ratchet wheel's axle; the driving pawl hinged on the lever lies on the
    teeth by gravity and pushes a radial face on the clockwise stroke, rides
    back over the teeth on the return stroke.  A holding pawl hinged to the
    background on the left drops into the teeth and stops the wheel turning
    back.  Both pawls point along the teeth (nose to pivot against the
    wheel's forward motion, tilted outwards) so that a loaded pawl is pulled
    into its notch."""
    sc = Scene("ratchet-pawl", "Ratchet and pawl",
               "a crank rocks a lever carrying a driving pawl; a holding pawl on the background "
               "falls into the teeth by gravity: the ratchet wheel advances one way only")
    O = (-0.8, 3.2)
    z, r_tip, r_root = 10, 1.2, 0.9
    pitch = 2 * math.pi / z
    lam0 = math.radians(90)               # lever direction at rest (mid swing)
    L_lever, r_crank, L_rod = 2.3, 0.95, 2.0
    tilt = math.radians(24)               # pawls tilted outwards from the tangent
    r_nose = r_root + 0.13
    drive_nose_ang = lam0 - math.radians(30)
    phase = drive_nose_ang - math.radians(4)   # a radial face just behind the nose
    wheel_loop = ratchet_loop(O, z, r_tip, r_root, phase)
    wheel = sc.polygon("ratchet-wheel", [wheel_loop], BLUE, collide=A)
    sc.hinge(wheel, None, O)
    wshape = [wheel_loop]
    # the lever on the wheel's axle, and the crank-rocker driving it
    Lp = polar(L_lever, lam0, O)
    Cc = add(Lp, polar(L_rod, lam0 - math.pi / 2))
    P = circle_intersection(Cc, r_crank, Lp, L_rod, left=False)
    crank = crank_disc(sc, "crank", Cc, r_crank + 0.25, speed=1.5, collide=C, torque=600.0)
    rod = sc.bar("rod", P, Lp, width=0.22, color=GREEN, collide=C)
    lever = sc.bar("lever", O, Lp, width=0.3, color=PURPLE, collide=B)
    sc.hinge(rod, crank, P)
    sc.hinge(rod, lever, Lp)
    sc.hinge(lever, None, O)
    # driving pawl on the lever, resting in the notch ahead of a face
    nose = polar(r_nose, drive_nose_ang, O)
    drive_pivot = polar(1.55, lam0, O)
    dl = lift_off(pawl_loop(drive_pivot, nose, 0.24), drive_pivot, wshape, 0.02)
    dpawl = sc.polygon("drive-pawl", [dl], RED, collide=A)
    sc.hinge(dpawl, lever, drive_pivot)
    # holding pawl hinged to the background, nose in the notch near 160 deg
    k = round((math.radians(160) - phase) / pitch)
    hold_nose_ang = phase + k * pitch + math.radians(4)
    hnose = polar(r_nose, hold_nose_ang, O)
    hpivot = add(hnose, polar(1.0, hold_nose_ang + math.pi / 2 - tilt))
    hl = lift_off(pawl_loop(hpivot, hnose, 0.24), hpivot, wshape, 0.02)
    hpawl = sc.polygon("holding-pawl", [hl], ORANGE, collide=A)
    sc.hinge(hpawl, None, hpivot)
    base(sc, (-0.4, 1.0))
    return sc


def follower_in_guides(sc, name, x, y_foot, foot_w, lift, rod_len=2.8, rod_w=0.3,
                       foot_h=0.25, guide_len=1.5, collide=A, color=GREEN):
    """A flat-footed follower: a vertical rod with a foot box welded under it,
    its foot's underside at y_foot, and two rails glued either side of the rod
    from just above the foot's highest position."""
    foot = sc.box(name + "-foot", (x, y_foot + foot_h / 2), foot_w, foot_h, color=color,
                  collide=collide)
    y_rod0 = y_foot + foot_h / 2            # the rod overlaps the foot it is welded to
    rod = sc.box(name + "-rod", (x, y_rod0 + rod_len / 2), rod_w, rod_len, color=color,
                 body=foot, collide=collide)
    sc.fix(rod, foot, (x, y_foot + 0.75 * foot_h))
    g0 = y_foot + foot_h + lift + 0.15
    g1 = g0 + guide_len
    x_in = rod_w / 2 + GUIDE_GAP
    rail(sc, name + "-guide-left", x - x_in - 0.25, x - x_in, g0, g1, collide)
    rail(sc, name + "-guide-right", x + x_in, x + x_in + 0.25, g0, g1, collide)
    return foot, rod


def cam_flat_follower():
    """Eccentric cam and flat-faced follower: a disc hinged off its centre on
    the motor lifts a vertical rod with a flat foot by twice the
    eccentricity; the rod slides in two rails glued to the background and
    falls back on the cam by gravity."""
    sc = Scene("cam-flat-follower", "Cam and flat follower",
               "a motor eccentric disc lifts a flat-footed rod sliding in glued guides; the rod "
               "falls back on the cam by gravity")
    O = (0.0, 3.0)
    R, e = 0.9, 0.4
    cam = sc.circle("eccentric-cam", (O[0], O[1] - e), R, ORANGE, collide=A)
    sc.hinge(cam, None, O, motor=motor(1.5, True, 400.0))
    y_foot = O[1] - e + R + 0.02          # lowest position, 0.02 above the cam
    follower_in_guides(sc, "follower", O[0], y_foot, 1.4, 2 * e)
    base(sc, (2.0, 1.0))
    return sc


def cam_roller_rocker():
    """Pear cam and roller rocker: the roller (a circle hinged to the end of
    a rocker arm) rests on the cam by the weight of the arm; the arm is
    pivoted on the background and swings up as the nose passes."""
    sc = Scene("cam-roller-rocker", "Cam and roller rocker",
               "a motor pear-shaped cam lifts a roller hinged to the end of a rocker arm pivoted "
               "on the background; gravity keeps the roller on the cam")
    O = (0.0, 3.0)
    r_base, nose_d, r_nose = 0.8, 1.15, 0.45      # lift 0.8
    cam = sc.polygon("cam", [pear_cam(O, r_base, nose_d, r_nose, -math.pi / 2)], ORANGE,
                     collide=A)
    sc.hinge(cam, None, O, motor=motor(1.5, True, 400.0))
    r_roll = 0.3
    G = (-2.6, 4.5)
    Rc = circle_intersection(O, r_base + r_roll + 0.02, G, 2.6, left=False)
    arm = sc.bar("rocker", G, Rc, width=0.25, color=BLUE, collide=B)
    sc.hinge(arm, None, G)
    roller = sc.circle("roller", Rc, r_roll, YELLOW, collide=A)
    sc.hinge(roller, arm, Rc)
    base(sc, (-2.0, 1.0))
    return sc


def cam_shaft():
    """The automaton's camshaft drawn in the plane: three equal gears in a
    row on background hinges, the motor on the left one, each with a pear
    cam welded on it; the cams' noses are set so that the three flat-footed
    followers (rods in glued guides, falling back by gravity) rise one after
    the other, left, middle, right, a third of a turn apart.  The middle gear
    turns the other way, which a symmetric cam does not mind."""
    sc = Scene("cam-shaft", "Camshaft",
               "one motor drives three gear-linked cams at different phases; three flat-footed "
               "rods in glued guides rise one after the other and fall back by gravity")
    spec = GearSpec(0.1, 24, THIN)
    y0 = 2.6
    cs = [(-2 * spec.r, y0), (0.0, y0), (2 * spec.r, y0)]
    ph = [0.0]
    ph.append(mating_phase(spec, ph[0], cs[0], spec, cs[1]))
    ph.append(mating_phase(spec, ph[1], cs[1], spec, cs[2]))
    cols = [BLUE, GREEN, PURPLE]
    gears = []
    for i, c in enumerate(cs):
        g = sc.gear("gear%d" % (i + 1), spec, c, ph[i], cols[i], collide=A)
        sc.hinge(g, None, c, motor=motor(1.5, True, 600.0) if i == 0 else None)
        gears.append(g)
    # cams: nose up (full lift) when the motor has turned 180, 300 and 420 deg
    r_base, nose_d, r_nose = 0.5, 0.75, 0.3          # lift 0.55, reach 1.05
    sense = [1, -1, 1]                                # gear 2 turns the other way
    for i, c in enumerate(cs):
        nose = math.pi / 2 - sense[i] * math.radians(180 + 120 * i)
        loop = pear_cam(c, r_base, nose_d, r_nose, nose)
        cam = sc.polygon("cam%d" % (i + 1), [loop], ORANGE, body=gears[i], collide=B)
        sc.fix(cam, gears[i], c)
        # the foot as wide as the contact point travels (the top of the cam)
        reach = 0.0
        for k in range(360):
            pts = [add(c, rot(sub(p, c), math.radians(k))) for p in loop]
            top = max(pts, key=lambda p: p[1])
            reach = max(reach, abs(top[0] - c[0]))
        y_top = max(p[1] for p in loop)
        follower_in_guides(sc, "follower%d" % (i + 1), c[0], y_top + 0.02,
                           2 * reach + 0.3, r_nose + nose_d - r_base, collide=B,
                           color=cols[i])
    base(sc, (0.0, 0.7))
    return sc


SCENES = [
    ("geneva-drive", geneva_drive),
    ("ratchet-pawl", ratchet_pawl),
    ("cam-flat-follower", cam_flat_follower),
    ("cam-roller-rocker", cam_roller_rocker),
    ("cam-shaft", cam_shaft),
]
