"""Drawing helpers shared by the zoo modules: the handful of shapes an Algodoo
user reaches for (a disc hinged to the background with a motor, a bar between
two hinge points, a block, a pair of glued rails) with the layers set by hand.

Collision layers are Algodoo's collideSet bits: A = 1, B = 2, C = 4, D = 8 ...
Geoms hinged to each other do not collide; geoms of one rigid body do not
either.  Units are Algodoo's metres; mechfab rescales the model to 150 mm.
"""

import math

import gen_examples as ge
from gen_examples import (add, sub, mul, dot, dist, polar, lerp, angle_of, rot,  # noqa: F401
                          circle_intersection, GearSpec, mesh_centre, mating_phase,
                          Scene, NEW, THIN, BROWN, DARKBROWN, ORANGE, BLUE, GREEN, RED,
                          PURPLE, YELLOW, TEAL, PINK, SKY, LIME, CORAL, SLATE, CREAM)

A, B, C, D, E, F = 1, 2, 4, 8, 16, 32

GUIDE_GAP = 0.03   # play between a slider and its glued rails, metres (~0.6 mm printed)


def motor(speed=1.5, ccw=True, torque=400.0):
    return (speed, ccw, torque)


def glued(g, role="guide"):
    """Glue a geom to the background (body 0), as Algodoo's 'glue to
    background' does."""
    g.body = 0
    g.glued = True
    g.role = role
    return g


def rail(sc, name, x0, x1, y0, y1, collide=A, color=DARKBROWN):
    """A glued rail: the box from (x0, y0) to (x1, y1)."""
    g = sc.box(name, ((x0 + x1) / 2, (y0 + y1) / 2), abs(x1 - x0), abs(y1 - y0),
               color=color, body=0, collide=collide)
    return glued(g)


def rails_around(sc, name, x0, x1, y_lo, y_hi, thickness=0.25, collide=A, gap=GUIDE_GAP):
    """Two glued rails above and below a channel from y_lo to y_hi (the slider's
    edges), 'gap' of play on each side."""
    lo = rail(sc, name + "-low", x0, x1, y_lo - gap - thickness, y_lo - gap, collide)
    hi = rail(sc, name + "-high", x0, x1, y_hi + gap, y_hi + gap + thickness, collide)
    return lo, hi


def crank_disc(sc, name, centre, radius, speed=1.5, collide=A, color=ORANGE, ccw=True,
               torque=400.0):
    g = sc.circle(name, centre, radius, color, collide=collide)
    sc.hinge(g, None, centre, motor=motor(speed, ccw, torque))
    return g


def base(sc, centre, w=1.2, h=0.4):
    return sc.base_box(centre, w, h)
