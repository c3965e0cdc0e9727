#!/usr/bin/env python3
"""Fuzz seed corpora from the real scenes: usage: fuzz_seeds.py SCENES_DIR EXAMPLES_DIR OUT_DIR.

thyme/ gets every scene.phn (extracted from the .phz archives) and every example .phn;
phz/ gets the archives themselves; json/ gets small hand-written JSON scenes and sidecars.
"""
import json
import pathlib
import shutil
import sys
import zipfile

scenes, examples, out = (pathlib.Path(a) for a in sys.argv[1:4])
for sub in ("thyme", "phz", "json"):
    shutil.rmtree(out / sub, ignore_errors=True)
    (out / sub).mkdir(parents=True)
for phz in sorted(scenes.rglob("*.phz")):
    name = phz.parent.name + "-" + phz.stem
    shutil.copy(phz, out / "phz" / (name + ".phz"))
    with zipfile.ZipFile(phz) as z:
        (out / "thyme" / (name + ".phn")).write_bytes(z.read("scene.phn"))
for phn in sorted(examples.glob("*.phn")):
    shutil.copy(phn, out / "thyme" / phn.name)
for sidecar in sorted(examples.glob("*.mechfab.json")):
    shutil.copy(sidecar, out / "json" / sidecar.name)
scene = {
    "schema": "mechfab.scene/1", "title": "seed", "gravity_m_s2": [0, -9.8],
    "geoms": [
        {"id": 1, "kind": "box", "pos_m": [0, 0], "angle_rad": 0, "size_m": [1, 0.2], "body": 1, "glued": False,
         "collide_set": 1, "hetero_collide": False, "density_kg_m2": 2, "friction": 0.5, "restitution": 0.5,
         "color": [1, 0, 0, 1]},
        {"id": 2, "kind": "circle", "pos_m": [1, 0], "radius_m": 0.5, "body": 2},
        {"id": 3, "kind": "polygon", "pos_m": [3, 0], "loops_m": [[[-1, -1], [1, -1], [0, 1]]], "body": 0},
    ],
    "hinges": [{"geom0": 1, "geom1": 0, "anchor0_m": [0, 0], "anchor1_m": [0, 0], "motor": True,
                "motor_speed_rad_s": -1.5, "motor_torque_nm": 100, "impulse_limit": "inf", "auto_brake": False}],
    "fixjoints": [{"geom0": 2, "geom1": 1, "anchor0_m": [0, 0], "anchor1_m": [0.5, 0]}],
    "planes": [{"id": 9, "pos_m": [0, -1000], "angle_rad": 1.5707963, "killer": True, "collide_set": 1023}],
    "excluded": [2], "unsupported": {"spring": 1},
}
(out / "json" / "scene.json").write_text(json.dumps(scene, indent=1))
print(f"seeds in {out}")
