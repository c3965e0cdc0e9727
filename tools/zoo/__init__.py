"""The zoo's mechanisms: each module lists its scenes in SCENES; ZOO is their
concatenation in README order (sliders, linkages, gears, cams)."""

from . import sliders, linkages, gears, cams

ZOO = sliders.SCENES + linkages.SCENES + gears.SCENES + cams.SCENES

_names = [n for n, _ in ZOO]
assert len(set(_names)) == len(_names), "zoo scene names must be unique"
