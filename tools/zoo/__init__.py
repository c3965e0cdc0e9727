"""The zoo's mechanisms: each module lists its scenes in SCENES; ZOO is their
concatenation in README order (sliders, linkages, gears, cams)."""

from . import sliders, linkages, gears, cams

ZOO = sliders.SCENES + linkages.SCENES + gears.SCENES + cams.SCENES

_names = [n for n, _ in ZOO]
assert len(set(_names)) == len(_names), "zoo scene names must be unique"

# Why a mechanism is refused, in a maker's words (examples/zoo/README.md): one entry per
# mechanism that tests/golden/zoo.json pins as refused.
NOTES = {
    "jansen-leg": "The layout nests the leg's eleven links 18 levels deep (each triangle is "
                  "three welded bars), and the paths of the links nested in one triangle bar "
                  "cut it in two at every level it has (true in 3D for that layout: the two "
                  "pieces would print loose). Drawing each triangle as one solid plate instead "
                  "of three bars gives the carving room.",
    "cam-shaft": "The followers' rods pass over the gears' axles, and with the layout found "
                 "there are parts both below and above each gear there, so no chassis wall can "
                 "hold its axle (true in 3D for that layout; mechfab does not yet look for a "
                 "layout that keeps one side of each axle free). Shorten the rods so their "
                 "paths stay clear of the axles.",
}
