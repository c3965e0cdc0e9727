"""The zoo's mechanisms: each module lists its scenes in SCENES; ZOO is their
concatenation in README order (sliders, linkages, gears, cams)."""

from . import sliders, linkages, gears, cams

ZOO = sliders.SCENES + linkages.SCENES + gears.SCENES + cams.SCENES

_names = [n for n, _ in ZOO]
assert len(set(_names)) == len(_names), "zoo scene names must be unique"

# Why a mechanism that prints has no handle (--drive; the build's warning says it too).
HANDLE_NOTES = {}  # (none today: planetary's sun got its handle once its planets no longer
                  # cut the top wall round the shaft)

# Why a mechanism is refused, in a maker's words (examples/zoo/README.md): one entry per
# mechanism that tests/golden/zoo.json pins as refused (none is, today).
NOTES = {}
