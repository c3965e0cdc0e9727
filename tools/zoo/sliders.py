"""Crank-sliders and their relatives: a crank, a rod or a slot, and a block
that slides in guides glued to the background."""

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


SCENES = [
    ("crank-slider", crank_slider),
]
