#!/usr/bin/env python3
"""Generate the mechfab zoo (examples/zoo/*.phn): classic mechanisms drawn the
way an Algodoo user draws them.

Usage:  python3 tools/gen_zoo.py [--out DIR] [--only NAME[,NAME...]]

The zoo is a test of mechfab on designs that were not made to suit it: rough
boxes, circles and polygons, guides glued to the background, a motor, gravity
on, and every collision layer set by hand as a user sets it (collideSet 1 for
"collides with everything on layer A").  Unlike tools/gen_examples.py there is
no kinematic model here: cams, ratchets and Geneva wheels move by contact, so
the motion is left to mechfab's own simulation (Box2D), which is what a maker
gets.  Before a file is written the scene is checked statically with the
checks of gen_examples.py that do not need the motion:

  * ids unique, joints reference existing geoms, hinge anchors inside both
    outlines and coincident in world coordinates;
  * polygons simple, outer loop CCW, holes CW, centroid at the local origin;
  * no two geoms that can collide (shared collideSet bit, not hinged to each
    other, not one body) overlap at rest;
  * the written text parses back to the same geoms and joints.

Each mechanism lives in one of the modules tools/zoo/*.py as a function
returning a gen_examples.Scene; tools/zoo/__init__.py lists them.  Only the
Python 3 standard library is used.
"""

import argparse
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import gen_examples as ge  # noqa: E402
from zoo import ZOO, NOTES, HANDLE_NOTES  # noqa: E402


class StaticChecker(ge.Checker):
    """gen_examples' checks that need no kinematic sweep."""

    def run(self):
        sc = self.sc
        sc.finish()
        self.check_ids()
        self.check_polygons()
        self.check_joints()
        self.check_fourbars()
        self.rest = dict((g.gid, g.world_shape()) for g in sc.geoms)
        for g in sc.geoms:
            if g.collide is None:
                self.fail("%s: collideSet not set (the zoo sets every layer by hand)" % g.name)
        if not self.errors:
            self.check_rest_overlaps()
        return not self.errors


def outcome_text(name, pinned, notes):
    """What the build does with one mechanism, from tests/golden/zoo.json (what the zoo
    test pins) and, for a refusal, the maker's explanation in zoo.NOTES."""
    if pinned is None:
        return "not pinned yet (run the zoo test with MECHFAB_UPDATE_GOLDEN=1)"
    if pinned["exit"] == 0:
        v = pinned.get("verification", {})
        levels = pinned.get("layout", {}).get("levels")
        text = ("prints and verifies: %d parts on %s levels, smallest clearance %.2f mm"
                % (pinned.get("parts", 0), levels, v.get("min_clearance_mm", float("nan"))))
        drives = pinned.get("drives", [])
        if drives and all(d["built"] for d in drives):
            text += "; turned by a knob with a crank pin above the top wall (%s)" % ", ".join(d["part"] for d in drives)
        elif drives:
            text += "; no handle" + (": " + HANDLE_NOTES[name] if name in HANDLE_NOTES else "")
        return text
    text = "refused (exit %d): %s" % (pinned["exit"], pinned["outcome"])
    if name in notes:
        text += ". " + notes[name]
    return text


def write_readme(scenes, out_dir):
    golden = os.path.join(HERE, "..", "tests", "golden", "zoo.json")
    pinned = {}
    if os.path.exists(golden):
        with open(golden, encoding="utf-8") as f:
            pinned = json.load(f).get("zoo", {})
    built = sum(1 for sc in scenes if pinned.get(sc.name, {}).get("exit") == 0)
    lines = ["# The mechfab zoo", "",
             "Classic mechanisms drawn as an Algodoo user draws them (rough shapes, glued "
             "guides, one motor, gravity on, collision layers set by hand). They are made by "
             "`python3 tools/gen_zoo.py` (static checks only: the motion is Box2D's, in "
             "mechfab); do not edit them by hand. `tests/golden/zoo.json` pins what "
             "`mechfab build` does with each (tests/e2e/outcomes_test.cpp, label `zoo`); the "
             "last column is written from it.", "",
             "%d of %d build and verify with the defaults." % (built, len(scenes)), "",
             "| file | what it is | what the build does with it |", "| --- | --- | --- |"]
    for sc in scenes:
        lines.append("| `%s.phn` | %s | %s |" % (sc.name, sc.comment,
                                                 outcome_text(sc.name, pinned.get(sc.name), NOTES)))
    lines.append("")
    with open(os.path.join(out_dir, "README.md"), "w", encoding="utf-8", newline="\n") as f:
        f.write("\n".join(lines))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(HERE, "..", "examples", "zoo"))
    ap.add_argument("--only", default="", help="comma separated scene names")
    args = ap.parse_args(argv)
    out_dir = os.path.normpath(args.out)
    only = set(filter(None, args.only.split(",")))
    os.makedirs(out_dir, exist_ok=True)
    built, failed = [], []
    for name, fn in ZOO:
        if only and name not in only:
            continue
        sc = fn()
        assert sc.name == name, (sc.name, name)
        chk = StaticChecker(sc, verbose=False)
        chk.run()
        path = os.path.join(out_dir, name + ".phn")
        if not chk.errors:
            text = ge.write_phn(sc, path)
            chk.check_readback(text)
            ge.write_sidecar(sc, out_dir)
        if chk.errors:
            failed.append(name)
            for e in chk.errors:
                print("%s: ERROR: %s" % (name, e))
            if os.path.exists(path):
                os.remove(path)
        else:
            print("%-28s %3d geoms %3d joints" % (name, len(sc.geoms), len(sc.joints)))
            built.append(sc)
    if not only:
        write_readme(built, out_dir)
    if failed:
        print("FAILED: " + ", ".join(failed))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
