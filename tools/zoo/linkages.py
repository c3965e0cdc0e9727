"""Zoo mechanisms: linkages.  Each function returns a gen_examples.Scene; SCENES
lists them in README order.

Everything here is bars and hinges with one motor crank; no part is meant to
touch another, so every link stays on the default layer A and only links that
cross a link they are not hinged to were moved to another layer, as a user
does after seeing them catch.  Each hinge joins two geoms (or a geom and the
background), as Algodoo's hinge tool makes them: where three links share a
pin there are two hinges at that point."""

from .common import *  # noqa: F401,F403

BAR_W = 0.25       # bar width: hinge anchors 0.125 m from the long edges


# -- small drawing and geometry helpers --------------------------------------

def meet(c0, r0, c1, r1, near):
    """The intersection of two circles closest to the point 'near' (the
    assembly branch the drawing is in)."""
    a = circle_intersection(c0, r0, c1, r1, left=True)
    b = circle_intersection(c0, r0, c1, r1, left=False)
    return a if dist(a, near) <= dist(b, near) else b


def crank_bar(sc, name, O, P, speed=1.5, ccw=True, torque=400.0, collide=A, color=ORANGE,
              width=0.3, ext=0.2):
    """A motor crank drawn as a bar from its background axle O to its pin P."""
    g = sc.bar(name, O, P, width=width, ext=ext, color=color, collide=collide)
    sc.hinge(g, None, O, motor=motor(speed, ccw, torque))
    return g


def drive_for(G, e, psi1, psi2, D):
    """A centred crank-rocker that swings the arm of length e about G between
    the angles psi1 and psi2 (radians): the crank axle M lies on the line
    through the two extreme arm tips, D beyond the psi2 tip; crank radius a =
    half the chord, rod b = D + a.  Returns (M, a, b)."""
    T1, T2 = polar(e, psi1, G), polar(e, psi2, G)
    u = mul(sub(T2, T1), 1.0 / dist(T1, T2))
    a = dist(T1, T2) / 2
    return add(T2, mul(u, D)), a, D + a


def bent_bar_loop(pts, width=BAR_W, ext=0.15):
    """Outline (world CCW loop) of a bar along the polyline pts, 'ext' past
    the end points, mitred at the bends."""
    n = len(pts)
    dirs = [mul(sub(pts[i + 1], pts[i]), 1.0 / dist(pts[i], pts[i + 1])) for i in range(n - 1)]
    ends = [sub(pts[0], mul(dirs[0], ext))] + list(pts[1:-1]) + [add(pts[-1], mul(dirs[-1], ext))]
    h = width / 2
    left, right = [], []
    for i, p in enumerate(ends):
        if i == 0 or i == n - 1:
            d = dirs[0] if i == 0 else dirs[-1]
            nrm = (-d[1], d[0])
            left.append(add(p, mul(nrm, h)))
            right.append(sub(p, mul(nrm, h)))
            continue
        d0, d1 = dirs[i - 1], dirs[i]
        n0, n1 = (-d0[1], d0[0]), (-d1[1], d1[0])
        m = add(n0, n1)
        m = mul(m, 1.0 / math.hypot(*m))
        k = h / (m[0] * n0[0] + m[1] * n0[1])      # mitre length
        left.append(add(p, mul(m, k)))
        right.append(sub(p, mul(m, k)))
    return right + left[::-1]


def bent_bar(sc, name, pts, color, collide=A, width=BAR_W, ext=0.15):
    return sc.polygon(name, [bent_bar_loop(pts, width, ext)], color, collide=collide)


# -- 1. crank-rocker -----------------------------------------------------------

def crank_rocker():
    sc = Scene("crank-rocker", "Crank-rocker",
               "Grashof four-bar (crank 1, coupler 3, rocker 2.5, ground 3 m): the motor turns "
               "the short crank fully round and the rocker swings on its background hinge")
    O, G = (0.0, 3.4), (3.0, 3.4)
    a, b, c = 1.0, 3.0, 2.5
    P = add(O, (0.0, a))
    Q = meet(P, b, G, c, near=(3.2, 5.8))
    crank = crank_bar(sc, "crank", O, P, collide=A)
    coupler = sc.bar("coupler", P, Q, width=BAR_W, color=BLUE, collide=A)
    rocker = sc.bar("rocker", G, Q, width=BAR_W, color=GREEN, collide=A)
    sc.hinge(coupler, crank, P)
    sc.hinge(coupler, rocker, Q)
    sc.hinge(rocker, None, G)
    sc.add_fourbar("crank-rocker", O, P, Q, G, crank)
    base(sc, (1.5, 0.9))
    return sc


# -- 2. double-rocker ----------------------------------------------------------

def double_rocker():
    sc = Scene("double-rocker", "Double-rocker",
               "Grashof double-rocker (coupler shortest: ground 3.6, rockers 3 and 2.6, coupler "
               "1.4 m) whose left rocker is swung by a short motor crank through a rod, so both "
               "rockers swing")
    G1, G2 = (-1.8, 2.4), (1.8, 2.4)
    c1, c2, b = 3.0, 2.6, 1.4
    e = 2.0                                  # where the drive rod grips rocker 1
    psi1, psi2 = math.radians(35), math.radians(65)
    M, a, rod_len = drive_for(G1, e, psi1, psi2, 2.0)
    K = polar(a, math.radians(-60), M)      # crank pin at rest
    T = meet(K, rod_len, G1, e, near=polar(e, (psi1 + psi2) / 2, G1))
    th1 = angle_of(sub(T, G1))
    Q1 = polar(c1, th1, G1)
    Q2 = meet(Q1, b, G2, c2, near=add(G2, (-0.9, 2.4)))
    crank = crank_bar(sc, "crank", M, K, collide=A)
    rod = sc.bar("rod", K, T, width=BAR_W, color=BLUE, collide=A)
    r1 = sc.bar("rocker1", G1, Q1, width=BAR_W, color=GREEN, collide=A)
    cp = sc.bar("coupler", Q1, Q2, width=BAR_W, color=PURPLE, collide=A)
    r2 = sc.bar("rocker2", G2, Q2, width=BAR_W, color=TEAL, collide=A)
    sc.hinge(rod, crank, K)
    sc.hinge(rod, r1, T)
    sc.hinge(r1, None, G1)
    sc.hinge(cp, r1, Q1)
    sc.hinge(cp, r2, Q2)
    sc.hinge(r2, None, G2)
    sc.add_fourbar("drive", M, K, T, G1, crank)   # the drive is a crank-rocker
    base(sc, (0.0, 0.9))
    return sc


# -- 3. Chebyshev's lambda -----------------------------------------------------

def chebyshev_lambda():
    sc = Scene("chebyshev-lambda", "Chebyshev lambda",
               "Chebyshev's lambda linkage (crank 1, coupler 2.5 extended to 5, rocker 2.5, "
               "ground 2; x1.1 m) hanging from the background: the foot at the coupler's end "
               "traces a D whose straight side (the one nearest the pivots) takes half a turn")
    s = 1.1
    O1, O2 = (0.0, 6.6), (2 * s, 6.6)       # crank axle, rocker pivot
    A_ = polar(s, math.radians(200), O1)     # crank pin at rest
    B_ = meet(A_, 2.5 * s, O2, 2.5 * s, near=add(O2, (0.0, -2.5 * s)))
    P = add(B_, sub(B_, A_))                 # the foot, 5 s from the crank pin
    crank = crank_bar(sc, "crank", O1, A_, collide=A)
    coupler = sc.bar("coupler", A_, P, width=BAR_W, color=BLUE, collide=A)
    rocker = sc.bar("rocker", O2, B_, width=BAR_W, color=GREEN, collide=A)
    sc.hinge(coupler, crank, A_)
    sc.hinge(coupler, rocker, B_)
    sc.hinge(rocker, None, O2)
    # a Grashof crank-rocker with the crank shortest, but its transmission
    # angle drops to 23 deg: not declared with add_fourbar (its checker would
    # refuse the textbook proportions)
    base(sc, (-2.6, 0.9))
    return sc


# -- 4. Theo Jansen's leg --------------------------------------------------------

def welded_triangle(sc, names, P0, P1, P2, color, collide=A):
    """A rigid triangle of three bars welded at its corners (fixjoints), the
    way a user glues rods into a truss.  Bars P0-P1, P0-P2, P1-P2; the first
    one carries the body.  Returns the three bars."""
    b01 = sc.bar(names[0], P0, P1, width=BAR_W, color=color, collide=collide)
    b02 = sc.bar(names[1], P0, P2, width=BAR_W, color=color, collide=collide, body=b01)
    b12 = sc.bar(names[2], P1, P2, width=BAR_W, color=color, collide=collide, body=b01)
    sc.fix(b02, b01, P0)
    sc.fix(b12, b01, P1)
    sc.fix(b12, b02, P2)
    return b01, b02, b12


def jansen_leg():
    sc = Scene("jansen-leg", "Jansen leg",
               "one Theo Jansen leg (the Holy Numbers, 1 unit = 5 cm) on a motor crank: two "
               "welded-rod triangles and four rods; the foot traces the flat-bottomed "
               "Strandbeest stride")
    k_ = 0.05
    (a, b, c, d, e, f, g, h, i, j, k, l, m) = [k_ * v for v in (
        38.0, 41.5, 39.3, 40.1, 55.8, 39.4, 36.7, 65.7, 49.0, 50.0, 61.9, 7.8, 15.0)]
    O = (5.8, 6.0)
    Y = add(O, (-a, -l))                       # the frame pivot
    X = polar(m, math.radians(30), O)          # crank pin at rest
    U = meet(X, j, Y, b, near=add(O, (-1.5, 1.6)))
    W = meet(Y, d, U, e, near=add(O, (-3.8, 0.1)))
    L2 = meet(X, k, Y, c, near=add(O, (-1.1, -2.2)))
    L1 = meet(W, f, L2, g, near=add(O, (-2.8, -1.6)))
    F = meet(L1, h, L2, i, near=add(O, (-1.5, -4.6)))
    crank = crank_bar(sc, "crank", O, X, collide=A)
    # layers: the two triangles and the crank on A; the rods that cross them
    # or share a pin with a rod they are not hinged to on B and C
    rj = sc.bar("rod-j", X, U, width=BAR_W, color=BLUE, collide=C)
    rk = sc.bar("rod-k", X, L2, width=BAR_W, color=SKY, collide=B)
    tb, td, _ = welded_triangle(sc, ("hip-b", "hip-d", "hip-e"), Y, U, W, GREEN)
    rc = sc.bar("rod-c", Y, L2, width=BAR_W, color=TEAL, collide=C)
    rf = sc.bar("rod-f", W, L1, width=BAR_W, color=LIME, collide=B)
    lg = welded_triangle(sc, ("shin-g", "shin-h", "shin-i"), L1, L2, F, RED)[0]
    sc.hinge(rj, crank, X)
    sc.hinge(rk, crank, X)
    sc.hinge(tb, None, Y)
    sc.hinge(rc, tb, Y)
    sc.hinge(rj, tb, U)
    sc.hinge(rf, td, W)
    sc.hinge(rf, lg, L1)
    sc.hinge(rk, lg, L2)
    sc.hinge(rc, lg, L2)
    # both crank loops (X-U-Y and X-L2-Y) are Grashof crank-rockers with the
    # crank shortest, but with transmission angles down to 28 and 9 deg: not
    # declared with add_fourbar (its checker would refuse the Holy Numbers)
    base(sc, (add(O, (1.6, -4.2))))
    return sc


# -- 5. Klann's leg ------------------------------------------------------------

# Joint positions of a Klann leg (leg retracted), from the usual
# mechanicalspider drawing: crank axle 12, rocker pivots 14 and 15 on the
# frame, crank pin 23, coupler-rocker 34, coupler-leg 36, leg-rocker 56, foot.
KLANN = dict(J12=(41.395, 26.641), J14=(27.690, 19.705), J15=(27.690, 31.092),
             J23=(46.756, 27.872), J34=(32.223, 24.547), J36=(21.602, 24.375),
             J56=(23.149, 38.227), FOOT=(23.771, 0.003))


def klann_leg():
    sc = Scene("klann-leg", "Klann leg",
               "one Klann leg on a motor crank: crank-rocker whose bent coupler drives the bent "
               "leg, the leg's top held by a second rocker; the foot steps along a long flat "
               "stroke and lifts on the return")
    k_, off = 0.15, (0.6, 1.35)
    P = dict((n, add(off, mul(v, k_))) for n, v in KLANN.items())
    crank = crank_bar(sc, "crank", P["J12"], P["J23"], ccw=False, collide=A)
    coupler = bent_bar(sc, "coupler", [P["J23"], P["J34"], P["J36"]], BLUE, collide=A)
    r4 = sc.bar("rocker-low", P["J14"], P["J34"], width=BAR_W, color=GREEN, collide=A)
    r5 = sc.bar("rocker-high", P["J15"], P["J56"], width=BAR_W, color=TEAL, collide=A)
    leg = bent_bar(sc, "leg", [P["J56"], P["J36"], P["FOOT"]], RED, collide=A)
    sc.hinge(coupler, crank, P["J23"])
    sc.hinge(r4, None, P["J14"])
    sc.hinge(coupler, r4, P["J34"])
    sc.hinge(r5, None, P["J15"])
    sc.hinge(leg, r5, P["J56"])
    sc.hinge(leg, coupler, P["J36"])
    sc.add_fourbar("crank-rocker", P["J12"], P["J23"], P["J34"], P["J14"], crank)
    base(sc, (7.0, 1.0))
    return sc


# -- 6. pantograph ---------------------------------------------------------------

def pantograph():
    sc = Scene("pantograph", "Pantograph",
               "pantograph (two 2.8 m arms, two 1.4 m links: a parallelogram with an extended "
               "arm, fixed pivot on the background) whose input pin rides on the rod of a small "
               "crank-rocker: the pen point traces the input's loop scaled x2")
    Ls = 1.4                                   # short links; long arms 2 Ls
    # the drive: crank-rocker (crank 0.4, rod 1.6, rocker 1.2, ground 1.7), input
    # pin at the middle of the rod
    M = (2.6, 1.8)
    Gd = add(M, (1.7, 0.0))
    a, b, c = 0.4, 1.6, 1.2
    K = polar(a, math.radians(120), M)
    R = meet(K, b, Gd, c, near=add(Gd, (0.0, c)))
    I = lerp(K, R, 0.5)
    F = add(I, (-1.8, 0.6))                    # the fixed pivot
    O_ = add(F, mul(sub(I, F), 2.0))           # the pen point
    Q = meet(F, 2 * Ls, O_, 2 * Ls, near=add(lerp(F, O_, 0.5), (0.0, 2.0)))
    Mq, Nq = lerp(F, Q, 0.5), lerp(Q, O_, 0.5)
    crank = crank_bar(sc, "crank", M, K, collide=A)
    rod = sc.bar("rod", K, R, width=BAR_W, color=BLUE, collide=A)
    rocker = sc.bar("rocker", Gd, R, width=BAR_W, color=GREEN, collide=A)
    # the pantograph sweeps over the drive: its bars go on layer B
    arm1 = sc.bar("arm-fixed", F, Q, width=BAR_W, color=PURPLE, collide=B)
    arm2 = sc.bar("arm-pen", Q, O_, width=BAR_W, color=PINK, collide=B)
    l1 = sc.bar("link-1", Mq, I, width=BAR_W, color=TEAL, collide=B)
    l2 = sc.bar("link-2", Nq, I, width=BAR_W, color=LIME, collide=B)
    sc.hinge(rod, crank, K)
    sc.hinge(rod, rocker, R)
    sc.hinge(rocker, None, Gd)
    sc.add_fourbar("drive", M, K, R, Gd, crank)
    sc.hinge(arm1, None, F)
    sc.hinge(arm2, arm1, Q)
    sc.hinge(l1, arm1, Mq)
    sc.hinge(l2, arm2, Nq)
    sc.hinge(l2, l1, I)
    sc.hinge(rod, l1, I)
    base(sc, (0.0, 0.9))
    return sc


# -- 7. Peaucellier-Lipkin --------------------------------------------------------

def peaucellier_lipkin():
    sc = Scene("peaucellier-lipkin", "Peaucellier-Lipkin",
               "Peaucellier-Lipkin inversor (arms 3, rhombus 1.2, input link 1.2 m) whose "
               "input link is rocked +-40 deg by a motor crank and rod (a crank-rocker): the "
               "far rhombus corner runs up and down an exact straight line")
    O = (0.6, 4.0)                            # the arms' background pivot
    l, s, r = 3.0, 1.2, 1.2                   # arms, rhombus side, input link
    Qp = add(O, (r, 0.0))                     # input link pivot, r from O
    e = 0.8                                   # the rod grips the input link e from Qp
    M, a, rod_len = drive_for(Qp, e, math.radians(40), math.radians(-40), 2.0)
    K = polar(a, math.radians(180), M)        # crank pin at rest
    T = meet(K, rod_len, Qp, e, near=add(Qp, (e, 0.0)))
    phi = angle_of(sub(T, Qp))
    C_ = polar(r, phi, Qp)
    A_ = meet(O, l, C_, s, near=add(O, (2.6, 1.2)))
    B_ = meet(O, l, C_, s, near=add(O, (2.6, -1.2)))
    P = meet(A_, s, B_, s, near=add(O, (3.5, 0.0)))
    # layers: the drive (crank, rod, input link) on B, arms and the near
    # rhombus sides on A, the far rhombus sides on C
    crank = crank_bar(sc, "crank", M, K, collide=B)
    rod = sc.bar("rod", K, T, width=BAR_W, color=BLUE, collide=B)
    inp = sc.bar("input", Qp, C_, width=BAR_W, color=GREEN, collide=B)
    armA = sc.bar("arm-a", O, A_, width=BAR_W, color=PURPLE, collide=A)
    armB = sc.bar("arm-b", O, B_, width=BAR_W, color=PURPLE, collide=A)
    ca = sc.bar("rhomb-ca", C_, A_, width=BAR_W, color=TEAL, collide=A)
    cb = sc.bar("rhomb-cb", C_, B_, width=BAR_W, color=TEAL, collide=A)
    ap = sc.bar("rhomb-ap", A_, P, width=BAR_W, color=SKY, collide=C)
    bp = sc.bar("rhomb-bp", B_, P, width=BAR_W, color=SKY, collide=C)
    sc.hinge(rod, crank, K)
    sc.hinge(rod, inp, T)
    sc.hinge(inp, None, Qp)
    sc.add_fourbar("drive", M, K, T, Qp, crank)
    sc.hinge(armA, None, O)
    sc.hinge(armB, armA, O)
    sc.hinge(ca, inp, C_)
    sc.hinge(cb, ca, C_)
    sc.hinge(ca, armA, A_)
    sc.hinge(ap, armA, A_)
    sc.hinge(cb, armB, B_)
    sc.hinge(bp, armB, B_)
    sc.hinge(bp, ap, P)
    base(sc, (-1.2, 1.0))
    return sc


# -- 8. windshield wiper --------------------------------------------------------

def windshield_wiper():
    sc = Scene("windshield-wiper", "Windshield wiper",
               "car wiper linkage: a motor crank and connecting rod rock the first wiper's "
               "lever (a crank-rocker), a tie rod joins the two equal levers (a parallelogram), "
               "so both 3 m wiper arms swing +-40 deg in step")
    W1, W2 = (-2.0, 3.2), (2.0, 3.2)           # wiper pivots
    lev, arm = 0.8, 3.0                        # lever below the pivot, arm above it
    down = -math.pi / 2
    M, a, rod_len = drive_for(W1, lev, down + math.radians(40), down - math.radians(40), 1.6)
    K = polar(a, math.radians(90), M)          # crank pin at rest
    L1 = meet(K, rod_len, W1, lev, near=add(W1, (0.0, -lev)))
    th = angle_of(sub(L1, W1))                 # lever angle at rest
    L2 = polar(lev, th, W2)
    T1, T2 = polar(arm, th + math.pi, W1), polar(arm, th + math.pi, W2)
    crank = crank_bar(sc, "crank", M, K, collide=A)
    rod = sc.bar("rod", K, L1, width=BAR_W, color=BLUE, collide=A)
    w1 = sc.bar("wiper1", L1, T1, width=BAR_W, color=SLATE, collide=A)
    w2 = sc.bar("wiper2", L2, T2, width=BAR_W, color=SLATE, collide=A)
    tie = sc.bar("tie-rod", L1, L2, width=BAR_W, color=GREEN, collide=B)
    sc.hinge(rod, crank, K)
    sc.hinge(w1, None, W1)
    sc.hinge(rod, w1, L1)
    sc.add_fourbar("drive", M, K, L1, W1, crank)
    sc.hinge(w2, None, W2)
    sc.hinge(tie, w1, L1)
    sc.hinge(tie, w2, L2)
    base(sc, (0.0, 1.0))
    return sc


SCENES = [
    ("crank-rocker", crank_rocker),
    ("double-rocker", double_rocker),
    ("chebyshev-lambda", chebyshev_lambda),
    ("jansen-leg", jansen_leg),
    ("klann-leg", klann_leg),
    ("pantograph", pantograph),
    ("peaucellier-lipkin", peaucellier_lipkin),
    ("windshield-wiper", windshield_wiper),
]
