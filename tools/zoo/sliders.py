"""Crank-sliders and their relatives: a crank, a rod or a slot, and a block
that slides in guides glued to the background."""

import math

from .common import *  # noqa: F401,F403


def crank_slider():
    sc = Scene("crank-slider", "Crank-slider",
               "a motor crank drives a rod and a block sliding between two rails glued to "
               "the background")
    O = (0.0, 3.0)
    r_pin, L = 0.5, 2.4
    crank = crank_disc(sc, "crank", O, 0.75, collide=A)
    P = add(O, (0.0, r_pin))
    Q = (O[0] + (L ** 2 - r_pin ** 2) ** 0.5, O[1])
    rod = sc.bar("rod", P, Q, width=0.22, color=BLUE, collide=B)
    blk_w, blk_h = 0.9, 0.6
    block = sc.box("block", Q, blk_w, blk_h, color=GREEN, collide=A)
    sc.hinge(rod, crank, P)
    sc.hinge(rod, block, Q)
    x0 = O[0] + L - r_pin - blk_w / 2 - 0.3
    x1 = O[0] + L + r_pin + blk_w / 2 + 0.3
    rails_around(sc, "rail", x0, x1, O[1] - blk_h / 2, O[1] + blk_h / 2, collide=A)
    base(sc, (0.0, 1.2))
    return sc


def offset_crank_slider():
    sc = Scene("offset-crank-slider", "Offset crank-slider",
               "a motor crank drives a rod and a block sliding in glued rails whose line "
               "passes half a crank radius above the crank centre")
    O = (0.0, 3.0)
    r_pin, L = 0.5, 2.4
    e = 0.5 * r_pin                       # offset of the slider line
    crank = crank_disc(sc, "crank", O, 0.75, collide=A)
    P = add(O, (0.0, r_pin))
    Q = (O[0] + (L ** 2 - (r_pin - e) ** 2) ** 0.5, O[1] + e)
    rod = sc.bar("rod", P, Q, width=0.22, color=BLUE, collide=B)
    blk_w, blk_h = 0.9, 0.6
    block = sc.box("block", Q, blk_w, blk_h, color=GREEN, collide=A)
    sc.hinge(rod, crank, P)
    sc.hinge(rod, block, Q)
    x_near = ((L - r_pin) ** 2 - e ** 2) ** 0.5     # block centre at the inner dead centre
    x_far = ((L + r_pin) ** 2 - e ** 2) ** 0.5      # ... and at the outer one
    x0 = O[0] + x_near - blk_w / 2 - 0.3
    x1 = O[0] + x_far + blk_w / 2 + 0.3
    rails_around(sc, "rail", x0, x1, Q[1] - blk_h / 2, Q[1] + blk_h / 2, collide=A)
    base(sc, (0.0, 1.2))
    return sc


def piston_engine():
    sc = Scene("piston-engine", "Piston engine",
               "a motor crank arm, a connecting rod and a piston sliding up and down in a "
               "cylinder glued to the background, open at the crank end")
    O = (0.0, 2.0)
    r_pin, L = 0.55, 2.2
    P = add(O, (r_pin, 0.0))               # crank at 3 o'clock
    crank = sc.bar("crank", O, P, width=0.32, ext=0.2, color=ORANGE, collide=A)
    sc.hinge(crank, None, O, motor=motor(1.5, True, 600.0))
    Q = (O[0], O[1] + (L ** 2 - r_pin ** 2) ** 0.5)
    rod = sc.bar("rod", P, Q, width=0.24, color=BLUE, collide=B)
    pis_w, pis_h = 1.0, 0.8
    piston = sc.box("piston", Q, pis_w, pis_h, color=GREEN, collide=A)
    sc.hinge(rod, crank, P)
    sc.hinge(rod, piston, Q)
    # cylinder: an upside-down U glued to the background (walls and head)
    b = pis_w / 2 + GUIDE_GAP             # bore half-width
    t_wall, t_head = 0.25, 0.3
    y_open = O[1] + 1.0                    # open end, clear of the crank
    y_head = O[1] + L + r_pin + pis_h / 2 + 0.15   # head, 0.15 above the piston at TDC
    cyl = [(-b - t_wall, y_open), (-b, y_open), (-b, y_head), (b, y_head), (b, y_open),
           (b + t_wall, y_open), (b + t_wall, y_head + t_head), (-b - t_wall, y_head + t_head)]
    glued(sc.polygon("cylinder", [[(O[0] + x, y) for x, y in cyl]], DARKBROWN, body=0,
                     collide=A))
    base(sc, (0.0, 0.6))
    return sc


def scotch_yoke():
    sc = Scene("scotch-yoke", "Scotch yoke",
               "a pin on a motor crank runs in the slot of a free yoke that slides back "
               "and forth in guides glued to the background")
    O = (0.0, 3.0)
    r_pin, pin_r = 0.6, 0.15
    crank = crank_disc(sc, "crank", O, r_pin + pin_r + 0.1, collide=A)
    pc = add(O, (0.0, r_pin))              # pin at 12 o'clock: the yoke is centred
    pin = sc.circle("pin", pc, pin_r, YELLOW, body=crank, collide=B)
    sc.fix(pin, crank, pc)
    # yoke: a frame with a vertical slot and a rod to each side on the centre line
    half_frame_w, half_frame_h = 0.4, 1.05
    half_rod_len, half_rod_h = 2.6, 0.17
    half_slot_w = pin_r + GUIDE_GAP
    half_slot_h = r_pin + pin_r + 0.08
    x, y = O
    outer = [(-half_rod_len, -half_rod_h), (-half_frame_w, -half_rod_h),
             (-half_frame_w, -half_frame_h), (half_frame_w, -half_frame_h),
             (half_frame_w, -half_rod_h), (half_rod_len, -half_rod_h),
             (half_rod_len, half_rod_h), (half_frame_w, half_rod_h),
             (half_frame_w, half_frame_h), (-half_frame_w, half_frame_h),
             (-half_frame_w, half_rod_h), (-half_rod_len, half_rod_h)]
    slot = [(-half_slot_w, -half_slot_h), (-half_slot_w, half_slot_h),
            (half_slot_w, half_slot_h), (half_slot_w, -half_slot_h)]
    sc.polygon("yoke", [[(x + a, y + b) for a, b in outer], [(x + a, y + b) for a, b in slot]],
               PINK, collide=B)
    # guides: a pair of rails around each rod, clear of the frame's travel
    g_in, g_out = 1.2, 2.9
    rails_around(sc, "guide-left", x - g_out, x - g_in, y - half_rod_h, y + half_rod_h,
                 collide=B)
    rails_around(sc, "guide-right", x + g_in, x + g_out, y - half_rod_h, y + half_rod_h,
                 collide=B)
    base(sc, (0.0, 1.2))
    return sc


def quick_return():
    sc = Scene("quick-return", "Quick-return (crank shaper)",
               "a pin on a motor crank slides in the slot of a lever pivoted on the "
               "background; a link from the lever top drives a ram in glued rails, slow "
               "one way and quick back")
    G = (0.0, 1.0)                          # lever pivot
    d, r_pin, pin_r = 1.3, 0.65, 0.15        # r/d = 1/2: lever swings +-30 deg, 240:120 deg
    O = add(G, (0.0, d))                    # crank centre
    L_lever, L_link = 2.6, 1.5
    crank = crank_disc(sc, "crank", O, r_pin + pin_r + 0.1, speed=1.5, collide=A,
                       torque=600.0)
    pc = add(O, (r_pin, 0.0))               # pin at 3 o'clock
    pin = sc.circle("pin", pc, pin_r, YELLOW, body=crank, collide=B)
    sc.fix(pin, crank, pc)
    # slotted lever: a plate along G -> pin with a slot covering the pin's reach
    u = mul(sub(pc, G), 1.0 / dist(pc, G))
    ang = angle_of(u)
    half_w = pin_r + GUIDE_GAP + 0.2
    s_lo, s_hi = d - r_pin - pin_r - 0.1, d + r_pin + pin_r + 0.1
    hsw = pin_r + GUIDE_GAP
    outer = [(-0.3, -half_w), (L_lever + 0.2, -half_w), (L_lever + 0.2, half_w),
             (-0.3, half_w)]
    slot = [(s_lo, -hsw), (s_lo, hsw), (s_hi, hsw), (s_hi, -hsw)]
    lever = sc.polygon("lever", [[add(G, rot(p, ang)) for p in outer],
                                 [add(G, rot(p, ang)) for p in slot]], BLUE, collide=B)
    sc.hinge(lever, None, G)
    T = add(G, mul(u, L_lever))
    # ram: rides in rails above the lever's reach; the link crosses the low rail
    h = G[1] + L_lever + 0.85
    R = (T[0] + (L_link ** 2 - (h - T[1]) ** 2) ** 0.5, h)
    link = sc.bar("link", T, R, width=0.24, color=PURPLE, collide=C)
    ram_w, ram_h = 1.8, 0.5
    ram = sc.box("ram", R, ram_w, ram_h, color=GREEN, collide=A)
    sc.hinge(link, lever, T)
    sc.hinge(link, ram, R)
    # ram travel: lever top at +-30 deg from vertical, link to the right
    alpha = math.asin(r_pin / d)
    xs = []
    for s in (-1, 1):
        Tx, Ty = G[0] + s * L_lever * math.sin(alpha), G[1] + L_lever * math.cos(alpha)
        xs.append(Tx + (L_link ** 2 - (h - Ty) ** 2) ** 0.5)
    x0 = min(xs) - ram_w / 2 - 0.3
    x1 = max(xs) + ram_w / 2 + 0.3
    rails_around(sc, "rail", x0, x1, h - ram_h / 2, h + ram_h / 2, collide=A)
    base(sc, (2.6, 1.0))
    return sc


def eccentric_rod():
    """Eccentric and eccentric rod, as on a steam engine's valve gear: a
    motor sheave (a disc turning about a point off its centre) and a rod
    whose round strap lies over the whole sheave, hinged at the sheave's
    centre; the rod's far end slides a block in glued rails through twice
    the eccentricity.  The strap covers the sheave and its axle at every
    instant, so the strap cannot hold the sheave between its faces: the
    sheave holds the strap on its own pin between its two faces."""
    sc = Scene("eccentric-rod", "Eccentric and rod",
               "a motor sheave turning off its centre and a rod whose round strap covers it, "
               "hinged at the sheave's centre, slide a block in glued rails")
    O = (0.0, 3.0)
    e, R, L = 0.4, 0.7, 2.6                # eccentricity, sheave radius, rod length (m)
    C = add(O, (0.0, e))                   # sheave centre, above the shaft at rest
    sheave = sc.circle("sheave", C, R, ORANGE, collide=A)
    sc.hinge(sheave, None, O, motor=motor(1.5, True, 500.0))
    Q = (O[0] + (L ** 2 - e ** 2) ** 0.5, O[1])
    # the rod drawn in one stroke: the round strap and the bar to the block
    Rs, w, ext = R + 0.15, 0.3, 0.15
    d = mul(sub(Q, C), 1.0 / dist(Q, C))
    n = (-d[1], d[0])
    t0 = (Rs ** 2 - (w / 2) ** 2) ** 0.5
    top, bot = add(C, add(mul(n, w / 2), mul(d, t0))), add(C, add(mul(n, -w / 2), mul(d, t0)))
    far = dist(Q, C) + ext
    a_top, a_bot = angle_of(sub(top, C)), angle_of(sub(bot, C))
    strap_arc = [polar(Rs, a_top + (a_bot + 2 * math.pi - a_top) * i / 48, C) for i in range(1, 48)]
    outline = ([bot, add(C, add(mul(n, -w / 2), mul(d, far))), add(C, add(mul(n, w / 2), mul(d, far))), top]
               + strap_arc)
    rod = sc.polygon("eccentric-rod", [outline], BLUE, collide=B)
    blk_w, blk_h = 0.9, 0.6
    block = sc.box("block", Q, blk_w, blk_h, color=GREEN, collide=A)
    sc.hinge(rod, sheave, C)
    sc.hinge(rod, block, Q)
    x0 = O[0] + L - e - blk_w / 2 - 0.3
    x1 = O[0] + L + e + blk_w / 2 + 0.3
    rails_around(sc, "rail", x0, x1, O[1] - blk_h / 2, O[1] + blk_h / 2, collide=A)
    base(sc, (0.0, 1.2))
    return sc


def oscillating_engine():
    """An oscillating ("wobbler") engine, the first steam engine many makers
    build: the piston rod is hinged to a crank pin on a motor flywheel and
    slides in a cylinder that swings on a trunnion pivot in a lug under its
    wall, so the rod needs no guide of its own.  The flywheel reaches over the
    trunnion and the cylinder's mouth over the flywheel's shaft, so neither
    can hold the other between its faces; the rod slides in the cylinder at
    a level of both, and it passes over the flywheel's shaft at the far dead
    centre, so the rod and the flywheel cannot hold each other either: their
    hinge is layered, the two on adjacent levels with the crank pin between
    them (the zoo's layered hinge, issue 13)."""
    sc = Scene("oscillating-engine", "Oscillating engine",
               "a crank pin on a motor flywheel drives a piston rod that slides in a "
               "cylinder swinging on a pivot under its wall")
    O = (0.0, 3.0)
    r_pin, d = 0.5, 2.0                     # crank pin radius, flywheel shaft to trunnion (m)
    flywheel = crank_disc(sc, "flywheel", O, d + 0.3, collide=A)
    P = add(O, (0.0, r_pin))                # pin at 12 o'clock
    Q = add(O, (d, 0.0))                    # trunnion, in a lug under the cylinder
    rod_w, wall_t, lug = 0.22, 0.2, 0.5
    hw = rod_w / 2 + GUIDE_GAP              # bore half-width
    e = hw + wall_t + lug / 2               # the trunnion, in a lug under the wall: e below the axis
    D = dist(P, Q)
    base_ang = angle_of(sub(Q, P))
    ang = base_ang + math.asin(e / D)       # axis through P with Q on its right, e from it
    u = (math.cos(ang), math.sin(ang))
    n = (-u[1], u[0])
    s_q = dot(sub(Q, P), u)                 # the trunnion's foot on the axis, from P
    rod_len = 2.6
    R_end = add(P, mul(u, rod_len))
    rod = sc.bar("piston-rod", P, R_end, width=rod_w, ext=0.15, color=BLUE, collide=B)
    sc.hinge(rod, flywheel, P)
    # the cylinder: two walls along the axis joined by a head past the rod's reach
    s0 = s_q - (d + 0.35)                   # mouth: past the crank shaft, over the disc
    s1 = (rod_len + 0.15) - (d - r_pin) + s_q + 0.2   # head: 0.2 past the rod at its deepest
    def at(s, t):
        return add(P, add(mul(u, s), mul(n, t)))
    outline = [at(s0, -hw - wall_t), at(s_q - lug / 2, -hw - wall_t), at(s_q - lug / 2, -hw - wall_t - lug),
               at(s_q + lug / 2, -hw - wall_t - lug), at(s_q + lug / 2, -hw - wall_t), at(s1 + wall_t, -hw - wall_t), at(s1 + wall_t, hw + wall_t),
               at(s0, hw + wall_t), at(s0, hw), at(s1, hw), at(s1, -hw), at(s0, -hw)]
    cyl = sc.polygon("cylinder", [outline], GREEN, collide=B)
    sc.hinge(cyl, None, Q)
    base(sc, (1.0, 1.2))
    return sc


SCENES = [
    ("crank-slider", crank_slider),
    ("offset-crank-slider", offset_crank_slider),
    ("piston-engine", piston_engine),
    ("scotch-yoke", scotch_yoke),
    ("quick-return", quick_return),
    ("eccentric-rod", eccentric_rod),
    ("oscillating-engine", oscillating_engine),
]
