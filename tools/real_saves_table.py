#!/usr/bin/env python3
"""Prints the outcome tables of docs/real-saves.md from tests/golden/real_saves.json.

Usage: tools/real_saves_table.py [golden.json]   (markdown on stdout: a count per outcome,
then one row per save). The golden file is what the `real` tests pin; regenerate it with
MECHFAB_UPDATE_GOLDEN=1 ctest --test-dir build -L real -j1.
"""
import collections
import json
import pathlib
import sys

root = pathlib.Path(__file__).resolve().parent.parent
path = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else root / "tests/golden/real_saves.json"
saves = json.loads(path.read_text())["saves"]

counts = collections.Counter((s["exit"], s["outcome"]) for s in saves.values())
print("| outcome | exit | saves |\n|---|---|---|")
for (code, outcome), n in sorted(counts.items(), key=lambda kv: (kv[0][0], -kv[1])):
    print(f"| {outcome} | {code} | {n} |")
print()
print("| save | exit | outcome |\n|---|---|---|")
for name, s in sorted(saves.items()):
    short = name.removeprefix("scenes/algodoo/")
    alt = s.get("speed_dependent")
    note = f" (or {alt['or']['outcome']}, exit {alt['or']['exit']}, on a slower machine)" if alt else ""
    print(f"| `{short}` | {s['exit']} | {s['outcome']}{note} |")
