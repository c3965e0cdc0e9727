"""The zoo's mechanisms: each module lists its scenes in SCENES; ZOO is their
concatenation in README order (sliders, linkages, gears, cams)."""

from . import sliders, linkages, gears, cams

ZOO = sliders.SCENES + linkages.SCENES + gears.SCENES + cams.SCENES

_names = [n for n, _ in ZOO]
assert len(set(_names)) == len(_names), "zoo scene names must be unique"

# Why a mechanism that prints has no handle (--drive; the build's warning says it too).
HANDLE_NOTES = {
    "planetary": "The sun's shaft would take the place of the axle that joins the island of "
                 "wall inside the carrier's path to the rest of the chassis: the sun keeps the "
                 "chassis' axle, and the mechanism is turned by hand at the carrier.",
}

# Why a mechanism is refused, in a maker's words (examples/zoo/README.md): one entry per
# mechanism that tests/golden/zoo.json pins as refused (none is, today).
NOTES = {}
