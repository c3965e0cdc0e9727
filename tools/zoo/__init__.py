"""The zoo's mechanisms: each module lists its scenes in SCENES; ZOO is their
concatenation in README order (sliders, linkages, gears, cams)."""

from . import sliders, linkages, gears, cams

ZOO = sliders.SCENES + linkages.SCENES + gears.SCENES + cams.SCENES

_names = [n for n, _ in ZOO]
assert len(set(_names)) == len(_names), "zoo scene names must be unique"

# Why a mechanism is refused, in a maker's words (examples/zoo/README.md): one entry per
# mechanism that tests/golden/zoo.json pins as refused.
NOTES = {
    "jansen-leg": "Each triangle of the leg is three welded bars, and the layout nests the "
                  "links inside them: the carving leaves walls under 0.8 mm (true in 3D: the "
                  "links' paths nearly fill the bars). Widen the bars in Algodoo (0.3 m instead "
                  "of 0.2 m) or build larger with --size-mm.",
    "klann-leg": "The coupler sweeps over the crank axle and the rockers inside it carve it to "
                 "walls under 0.8 mm at their level (true in 3D: the rockers' paths nearly fill "
                 "the bar). Widen the coupler in Algodoo or build larger with --size-mm.",
    "peaucellier-lipkin": "The rhombus links are nested in the long arms, whose carving leaves "
                          "walls under 0.8 mm (true in 3D). Widen the arms in Algodoo or build "
                          "larger with --size-mm.",
    "cam-shaft": "The followers' rods pass over the gears' axles, and with the layout found "
                 "there are parts both below and above each gear there, so no chassis wall can "
                 "hold its axle (true in 3D for that layout; mechfab does not yet look for a "
                 "layout that keeps one side of each axle free). Shorten the rods so their "
                 "paths stay clear of the axles.",
}
