#!/usr/bin/env python3
"""scripts/bench's driver: runs mechfab_stagebench on the examples, on the chassis
optimisation sweep and on synthetic mechanisms, within a time budget, and writes the medians
as bench/results.json and as Markdown tables on stdout.

Order (what matters most first; each phase may use its share plus what earlier phases left):
  A  every example, every stage, RUNS runs (smallest files first)              (42 %)
  B  chassis optimisation: grid size and frame count                           ( 5 %)
  C  synthetic mechanisms, read -> layout (+ the solver comparison), RUNS runs  (28 %)
  D  synthetic mechanisms, geometry -> verify, smallest sizes first            (rest)
A case whose predicted time does not fit what is left is skipped, and says so. Standard
library only.
"""
import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time

STAGES = ["read", "simulate", "analyze", "layout", "geometry", "chassis", "verify"]
CHEAP = STAGES[:4]
HEAVY = STAGES[4:]


def log(msg):
    print(msg, file=sys.stderr, flush=True)


class Budget:
    def __init__(self, seconds):
        self.start = time.monotonic()
        self.end = self.start + seconds
        self.phase_end = self.start

    def left(self):
        return self.end - time.monotonic()

    def open_phase(self, fraction, total):
        # this phase may use its share plus whatever the earlier phases did not use
        self.phase_end = min(self.end, max(time.monotonic(), self.phase_end) + fraction * total)

    def phase_left(self):
        return self.phase_end - time.monotonic()


def run_tool(args, timeout):
    t0 = time.monotonic()
    try:
        p = subprocess.run(args, capture_output=True, text=True, timeout=max(1.0, timeout))
    except subprocess.TimeoutExpired:
        return None, time.monotonic() - t0, "timeout after %.0f s" % timeout
    wall = time.monotonic() - t0
    line = p.stdout.strip().splitlines()[-1] if p.stdout.strip() else ""
    try:
        return json.loads(line), wall, None
    except json.JSONDecodeError:
        return None, wall, "exit %d: %s" % (p.returncode, (p.stderr or p.stdout)[-300:].strip())


def median(xs):
    return statistics.median(xs) if xs else None


def aggregate(runs, stages):
    """Per stage: median ms, every run's ms, median peak RSS after it, statuses, extras."""
    out = {}
    for s in stages:
        rows = [st for r in runs for st in r.get("stages", []) if st["stage"] == s]
        if not rows:
            continue
        extras = {k: v for k, v in rows[0].items() if k not in ("stage", "ms", "peak_rss_kb", "status")}
        out[s] = {
            "median_ms": median([x["ms"] for x in rows]),
            "runs_ms": [round(x["ms"], 3) for x in rows],
            "peak_rss_mb": round(median([x["peak_rss_kb"] for x in rows]) / 1024.0, 1),
            "status": rows[0]["status"],
            **extras,
        }
    return out


def aggregate_compare(runs):
    rows = [r["compare"] for r in runs if "compare" in r]
    if not rows:
        return None
    c = json.loads(json.dumps(rows[0]))
    c["runs"] = len(rows)
    c["z3"]["median_ms"] = median([r["z3"]["ms"] for r in rows])
    mz = [r["minizinc"] for r in rows]
    c["minizinc"]["median_wall_ms"] = median([m["wall_ms"] for m in mz])
    c["minizinc"]["median_best_ms"] = median([m["best_ms"] for m in mz])
    if "ms" in c.get("layering", {}):
        c["layering"]["median_ms"] = median([r["layering"]["ms"] for r in rows])
    return c


class Bench:
    def __init__(self, a):
        self.a = a
        self.tool = a.tool
        self.results = {"examples": [], "chassis_sweep": [], "synthetic": [], "skipped": []}
        self.blocked = set()

    def skip(self, what, why):
        log("  skipped %s: %s" % (what, why))
        self.results["skipped"].append({"case": what, "reason": why})

    # One case, RUNS runs; `compare` in the first run (and in all when MiniZinc finished early).
    def measure(self, name, scene, last, predicted_s, budget, extra=()):
        runs, errors = [], []
        compare_all = False
        for k in range(self.a.runs):
            left = budget.phase_left()
            est = predicted_s if k == 0 else runs[0]["_wall"] * (1.0 if compare_all or k else 1.0)
            if est > left:
                if k == 0:
                    self.skip("%s (to %s)" % (name, last), "predicted %.0f s, %.0f s left of the budget" % (est, max(0, left)))
                    return None
                errors.append("only %d of %d runs: the next was predicted at %.0f s, %.0f s left" % (k, self.a.runs, est, left))
                break
            args = [self.tool, "run", scene, "--last", last, "--solver-time-s", str(self.a.solver_time_s),
                    "--mzn-time-s", str(self.a.mzn_time_s), *extra]
            if k == 0 or compare_all:
                args += ["--compare", os.path.join(self.a.work, "mzn", name)]
            d, wall, err = run_tool(args, min(left, self.a.case_timeout_s))
            if err:
                errors.append(err)
                log("  %s run %d: %s" % (name, k + 1, err))
                break
            d["_wall"] = wall
            if k == 0 and "compare" in d:
                mz = d["compare"]["minizinc"]
                compare_all = mz["status"] in ("optimal", "infeasible")
            runs.append(d)
            log("  %s run %d: %.1f s" % (name, k + 1, wall))
        if not runs:
            return {"case": name, "error": "; ".join(errors)}
        first = runs[0]
        rec = {"case": name, "parts": first.get("parts"), "runs": len(runs),
               "wall_s": [round(r["_wall"], 2) for r in runs],
               "stages": aggregate(runs, STAGES + ["kit"])}
        if first.get("stopped"):
            rec["stopped"] = first["stopped"]
        if errors:
            rec["notes"] = errors
        cmp = aggregate_compare(runs)
        if cmp:
            rec["compare"] = cmp
        return rec

    def examples(self, budget):
        # smallest files first: when the budget runs out, the biggest scenes are the ones skipped
        ex = sorted((f for f in os.listdir(self.a.examples) if f.endswith((".phn", ".phz"))),
                    key=lambda f: (os.path.getsize(os.path.join(self.a.examples, f)), f))
        for i, f in enumerate(ex):
            # share what is left evenly over the examples still to do
            share = budget.phase_left() / max(1, len(ex) - i)
            rec = self.measure(f, os.path.join(self.a.examples, f), "verify", 0.0, budget, extra=("--kit",))
            if rec:
                rec["share_s"] = round(share, 1)
                self.results["examples"].append(rec)

    def chassis_sweep(self, budget):
        cases = [(g, 200) for g in (25, 50, 75, 100, 150)] + [(75, f) for f in (20, 2000)]
        prev = None
        for grid, frames in cases:
            runs = []
            for k in range(self.a.runs):
                est = runs[0]["_wall"] if runs else (prev * (grid / 75.0) ** 2 if prev and frames == 200 else 1.0)
                if est > budget.phase_left():
                    if not runs:
                        self.skip("chassis %dx%d, %d frames" % (grid, grid, frames), "predicted %.0f s, %.0f s left" % (est, budget.phase_left()))
                    break
                d, wall, err = run_tool([self.tool, "chassis", str(grid), str(frames)], min(budget.phase_left(), 300))
                if err:
                    self.skip("chassis %dx%d" % (grid, grid), err)
                    break
                d["_wall"] = wall
                runs.append(d)
            if not runs:
                continue
            if grid == 75 and frames == 200:
                prev = runs[0]["_wall"]
            r0 = runs[0]
            self.results["chassis_sweep"].append({
                "grid": grid, "elements": grid * grid, "frames": frames, "runs": len(runs),
                "median_ms": median([r["ms"] for r in runs]), "runs_ms": [round(r["ms"], 1) for r in runs],
                "peak_rss_mb": round(median([r["peak_rss_kb"] for r in runs]) / 1024.0, 1),
                "optimizations": r0.get("optimizations"), "fe_iterations": r0.get("fe_iterations"),
                "area_fraction": r0.get("area_fraction"), "status": r0["status"]})
            log("  chassis %d x %d, %d frames: %.0f ms" % (grid, grid, frames, self.results["chassis_sweep"][-1]["median_ms"]))

    def scene_for(self, family, n):
        path = os.path.join(self.a.work, "%s-%d.phn" % (family, n))
        if not os.path.exists(path):
            subprocess.run([self.tool, "gen", family, str(n), path], check=True)
        return path

    @staticmethod
    def predict(done, family, n, stages):
        """Seconds for one run of `stages` at size n, from this family's largest smaller size
        (time ∝ N², or the growth seen between its two largest sizes when steeper)."""
        rows = sorted((r["n"], r) for r in done if r["family"] == family and all(s in r.get("stages", {}) for s in stages))
        rows = [(m, r) for m, r in rows if m < n]
        if not rows:
            return 0.0
        m, r = rows[-1]
        t = sum(r["stages"][s]["median_ms"] for s in stages) / 1000.0
        e = 2.0
        if len(rows) >= 2:
            m0, r0 = rows[-2]
            t0 = sum(r0["stages"][s]["median_ms"] for s in stages) / 1000.0
            if t0 > 0 and t > 0:
                e = max(e, math.log(t / t0) / math.log(m / m0))
        return t * (n / m) ** e + 1.0

    def synthetic(self, budget, heavy):
        for n in self.a.sizes:
            for family in self.a.families:
                scene = self.scene_for(family, n)
                done = self.results["synthetic"]
                if not heavy:
                    est = self.predict(done, family, n, CHEAP) + (self.a.mzn_time_s + self.a.solver_time_s if n > 25 else 0)
                    rec = self.measure("%s-%d" % (family, n), scene, "layout", est, budget)
                    if rec:
                        rec.update(family=family, n=n)
                        done.append(rec)
                else:
                    base = next((r for r in done if r["family"] == family and r["n"] == n and "stages" in r), None)
                    if base is None or base.get("stopped") or family in self.blocked:
                        continue
                    with_heavy = [dict(r, stages=r["heavy"]) for r in done if "heavy" in r]
                    est = self.predict(with_heavy, family, n, HEAVY)
                    est += sum(base["stages"][s]["median_ms"] for s in CHEAP) / 1000.0
                    rec = self.measure("%s-%d" % (family, n), scene, "verify", est, budget)
                    if not rec or "stages" not in rec or not all(s in rec["stages"] for s in HEAVY):
                        self.blocked.add(family)  # larger sizes of this family cannot fit either
                        if rec and "stages" not in rec:
                            self.skip("%s-%d (geometry -> verify)" % (family, n), rec.get("error", ""))
                        continue
                    base["heavy"] = {s: v for s, v in rec["stages"].items() if s in HEAVY}
                    base["heavy_runs"] = rec["runs"]
                    if rec.get("notes"):
                        base.setdefault("notes", []).extend(rec["notes"])


def slope(points):
    """Least-squares slope of log(t) against log(N)."""
    if len(points) < 2:
        return None
    xs = [math.log(n) for n, _ in points]
    ys = [math.log(t) for _, t in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else None


def exponents(results):
    out = {}
    for family in sorted({r["family"] for r in results["synthetic"]}):
        rows = [r for r in results["synthetic"] if r["family"] == family and "stages" in r]
        fam = {}
        for s in STAGES:
            pts, limited = [], []
            for r in rows:
                st = r["stages"].get(s) or r.get("heavy", {}).get(s)
                if not st or not st["median_ms"] or st["median_ms"] <= 0:
                    continue
                if st["status"] == "limit hit":
                    limited.append(r["parts"])
                    continue
                pts.append((r["parts"], st["median_ms"]))
            k = slope(pts)
            fam[s] = {"exponent": None if k is None else round(k, 2), "sizes": [p for p, _ in pts],
                      "excluded_limit_hit": limited}
        out[family] = fam
    return out


def fmt_ms(ms):
    if ms is None:
        return "–"
    return "%.0f ms" % ms if ms < 10000 else "%.1f s" % (ms / 1000.0)


def stage_cells(st, suffix=None):
    """One table cell per stage: its median, "(limit hit)" and any suffix; "skipped" when absent."""
    cells = []
    for s in STAGES:
        if s not in st:
            cells.append("skipped")
            continue
        c = fmt_ms(st[s]["median_ms"])
        if st[s]["status"] == "limit hit":
            c += " (limit hit)"
        cells.append(c + (suffix or {}).get(s, ""))
    return cells


def tables(res):
    lines = []
    w = lines.append
    w("### Examples (medians of %s runs; peak RSS of the process after verify)" % res["options"]["runs"])
    w("")
    w("| example | parts | " + " | ".join(STAGES) + " | kit | peak RSS | note |")
    w("|---|---|" + "---|" * len(STAGES) + "---|---|---|")
    for r in res["examples"]:
        st = r.get("stages", {})
        kit = st.get("kit")  # `--print kit` after the verification (when it passed)
        cells = stage_cells(st) + [fmt_ms(kit["median_ms"]) + ("" if kit["status"] == "done" else " (%s)" % kit["status"])
                                   if kit else "–"]
        peak = max((v["peak_rss_mb"] for v in st.values()), default=None)
        note = r.get("stopped", "") or r.get("error", "")
        if r.get("runs", 0) < res["options"]["runs"] and "stages" in r:
            note = (note + "; " if note else "") + "%d run(s)" % r["runs"]
        w("| %s | %s | %s | %s | %s |" % (r["case"], r.get("parts", "?"), " | ".join(cells),
                                          "%.0f MB" % peak if peak else "–", note))
    w("")
    w("### Synthetic mechanisms (medians of %s runs)" % res["options"]["runs"])
    w("")
    w("| mechanism | parts | frames | " + " | ".join(STAGES) + " | peak RSS |")
    w("|---|---|---|" + "---|" * len(STAGES) + "---|")
    for r in res["synthetic"]:
        if "stages" not in r:
            w("| %s | – | – | %s |" % (r["case"], r.get("error", "skipped")))
            continue
        st = dict(r["stages"])
        st.update(r.get("heavy", {}))
        few = r.get("heavy_runs", res["options"]["runs"]) < res["options"]["runs"]
        cells = stage_cells(st, {s: " (%d runs)" % r["heavy_runs"] for s in HEAVY} if few else {})
        peak = max(v["peak_rss_mb"] for v in st.values())
        frames = r["stages"].get("simulate", {}).get("frames", "–")
        w("| %s | %s | %s | %s | %.0f MB |" % (r["case"], r["parts"], frames, " | ".join(cells), peak))
    w("")
    w("### Growth exponents (least-squares slope of log time against log parts)")
    w("")
    w("| mechanism | " + " | ".join(STAGES) + " |")
    w("|---|" + "---|" * len(STAGES))
    for fam, ex in res["exponents"].items():
        cells = []
        for s in STAGES:
            e = ex[s]
            if e["exponent"] is None:
                cells.append("–")
            else:
                c = "%.2f (%d sizes)" % (e["exponent"], len(e["sizes"]))
                cells.append(c)
        w("| %s | %s |" % (fam, " | ".join(cells)))
    w("")
    w("### Depth problem: Z3 (bound tightening) against the same model in MiniZinc / Gecode")
    w("")
    w("| case | nodes | rules | Z3 status | Z3 optimum | Z3 to proof | Gecode status | Gecode best | Gecode to best | Gecode wall | wall ratio Gecode/Z3 |")
    w("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in res["examples"] + res["synthetic"]:
        c = r.get("compare")
        if not c:
            continue
        z, m = c["z3"], c["minizinc"]
        ratio = m["median_wall_ms"] / z["median_ms"] if z["median_ms"] else None
        proven = m["status"] in ("optimal", "infeasible")
        rtxt = "–" if ratio is None else ("%.0f×" % ratio if proven else "> %.0f× (limit hit)" % ratio)
        if z["status"] != "optimal":
            rtxt = "– (Z3 limit hit)" if proven is False else rtxt
        w("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["case"], z["nodes"], z["rules"], z["status"] if z["status"] != "feasible" else "limit hit",
            z["objective"] if z["status"] != "infeasible" else "–", fmt_ms(z["median_ms"]),
            m["status"] if m["status"] != "feasible" else "limit hit", m["objective"] if m["objective"] >= 0 else "–",
            fmt_ms(m["median_best_ms"]), fmt_ms(m["median_wall_ms"]), rtxt))
    w("")
    w("### Inclusion layout against the `--layout layering` baseline")
    w("")
    w("| case | inclusion levels | thickness | hinges held both sides | layering levels | thickness | hinges held both sides |")
    w("|---|---|---|---|---|---|---|")
    for r in res["examples"] + res["synthetic"]:
        c = r.get("compare")
        if not c or "levels" not in c.get("layering", {}):
            continue
        i, b = c["inclusion"], c["layering"]
        lim = lambda x: " (limit hit)" if x["status"] == "feasible" else (" (infeasible)" if x["status"] == "infeasible" else "")
        w("| %s | %s%s | %.1f mm | %d / %d | %s%s | %.1f mm | %d / %d |" % (
            r["case"], i["levels"], lim(i), i["total_thickness_mm"], i["hinges_both_sides"], i["hinges"],
            b["levels"], lim(b), b["total_thickness_mm"], b["hinges_both_sides"], b["hinges"]))
    w("")
    w("### Chassis optimisation (area search) against grid size and frame count (medians)")
    w("")
    w("| grid | elements | load frames | time | optimisations | FE iterations | peak RSS |")
    w("|---|---|---|---|---|---|---|")
    for r in res["chassis_sweep"]:
        w("| %d × %d | %d | %d | %s | %s | %s | %.0f MB |" % (r["grid"], r["grid"], r["elements"], r["frames"],
                                                           fmt_ms(r["median_ms"]), r["optimizations"], r["fe_iterations"], r["peak_rss_mb"]))
    pts = [(r["elements"], r["median_ms"]) for r in res["chassis_sweep"] if r["frames"] == 200]
    k = slope(pts)
    if k is not None:
        w("")
        w("Exponent against the number of elements (200 frames): %.2f." % k)
    if res["skipped"]:
        w("")
        w("### Skipped")
        w("")
        for s in res["skipped"]:
            w("- %s: %s" % (s["case"], s["reason"]))
    return "\n".join(lines)


REGRESSION = 0.20      # a median more than 20 % slower than the baseline's is flagged
REGRESSION_FLOOR_MS = 100.0  # ... when it is also this much slower (smaller moves are noise)


def stage_medians(r):
    """Stage -> median ms of one case (the synthetic heavy stages included)."""
    st = dict(r.get("stages", {}))
    st.update(r.get("heavy", {}))
    return {k: v["median_ms"] for k, v in st.items() if isinstance(v, dict) and v.get("median_ms") is not None}


def comparison(res, base):
    """Every case and stage measured in both runs: old and new medians, the ratio, and whether
    it is a regression (REGRESSION and REGRESSION_FLOOR_MS)."""
    rows = []
    old_cases = {r["case"]: r for r in base.get("examples", []) + base.get("synthetic", [])}
    for r in res.get("examples", []) + res.get("synthetic", []):
        o = old_cases.get(r["case"])
        if not o:
            continue
        pairs = []
        if r.get("wall_s") and o.get("wall_s"):
            # The in-place build: the kit (timed after the verification, with --kit) left out.
            def in_place_ms(rec):
                return 1000.0 * statistics.median(rec["wall_s"]) - rec.get("stages", {}).get("kit", {}).get("median_ms", 0.0)
            pairs.append(("whole build", in_place_ms(o), in_place_ms(r)))
        if "kit" in r.get("stages", {}) and "kit" in o.get("stages", {}):
            pairs.append(("kit", o["stages"]["kit"]["median_ms"], r["stages"]["kit"]["median_ms"]))
        new_st, old_st = stage_medians(r), stage_medians(o)
        for stage in STAGES:
            if stage in new_st and stage in old_st:
                pairs.append((stage, old_st[stage], new_st[stage]))
        for what, a, b in pairs:
            ratio = b / a if a > 0 else None
            slower = ratio is not None and ratio > 1.0 + REGRESSION and b - a > REGRESSION_FLOOR_MS
            rows.append({"case": r["case"], "what": what, "before_ms": round(a, 3), "after_ms": round(b, 3),
                         "ratio": None if ratio is None else round(ratio, 3), "regression": slower})
    return {"commit": base.get("commit", ""), "date": base.get("date", ""), "rows": rows,
            "regressions": [x for x in rows if x["regression"]]}


def comparison_markdown(cmp):
    lines = []
    w = lines.append
    w("### Against the baseline (%s, %s)" % (cmp["commit"] or "unknown commit", cmp["date"] or "undated"))
    w("")
    w("Whole builds of the examples, and every regression (a median more than %.0f %% and %.0f ms slower):"
      % (100 * REGRESSION, REGRESSION_FLOOR_MS))
    w("")
    w("| case | what | before | after | ratio |")
    w("|---|---|---|---|---|")
    for x in cmp["rows"]:
        if x["what"] != "whole build" and not x["regression"]:
            continue
        if x["what"] == "whole build" and not x["case"].endswith(".phn") and not x["regression"]:
            continue
        w("| %s | %s | %s | %s | %s%s |" % (x["case"], x["what"], fmt_ms(x["before_ms"]), fmt_ms(x["after_ms"]),
                                           "–" if x["ratio"] is None else "%.2fx" % x["ratio"],
                                           " **regression**" if x["regression"] else ""))
    w("")
    w("%d regression(s)." % len(cmp["regressions"]))
    return "\n".join(lines)


DOC_HEAD = """# Performance

This file is generated by `scripts/bench` (`bench/run_bench.py --doc`) from
`bench/results.json`: every figure below is that file's. Do not edit it by hand; to write it
again from a results file, `python3 bench/run_bench.py --tables-from bench/results.json
--doc docs/performance.md` (with `--baseline OLD.json` for the comparison).

`scripts/bench` installs what it needs (Debian `minizinc` brings Gecode as its FlatZinc back
end), builds Release in `build-bench/` and runs `build-bench/bench/mechfab_stagebench`
(`bench/stage_bench.cpp`) through `bench/run_bench.py`: one process per run of one case, so
each peak RSS (`getrusage` `ru_maxrss`, after each stage) is that run's own. Stages are called
as `mechfab build` calls them, with its defaults (150 mm, 0.2 mm sampling), except that a stage
after an unprintable geometry still runs (it is timed, not built); the depth solver has a 5 s
limit (`--solver-time-s`), MiniZinc 3 s. The whole build of an example is the wall time of one
process from reading the file to the last stage, less the kit: the examples also time the kit
of `--print kit` (`--kit`: fused bodies, cuts, pegs and plates) after a verification that
passes, in its own column.

- Synthetic mechanisms (`tools/scenes/synthetic.cpp`, `mechfab_stagebench gen FAMILY N` writes
  one as `.phn`): `gears` (chains of five involute gears on background hinges, the first on a
  motor), `fourbars` (crank-rocker four-bars in a grid, each crank on its own motor) and `mixed`
  (a motor gear driving the crank of a four-bar whose coupler crosses both gears). Like every
  scene they are scaled to 150 mm, so more parts are smaller parts.
- The depth model as MiniZinc (`bench/minizinc_export.cpp`): the same variables and rules and
  objective as Z3's; Gecode's default search, all components in one model.
- Budget: the run ends within `MECHFAB_BENCH_BUDGET_S` (870 s by default) on this 2-core
  machine. Phases in order: examples (42 % of the budget), chassis sweep (5 %), synthetic read
  to layout (28 %), synthetic geometry to verify (the rest), each also getting what the earlier
  ones left; a case whose predicted time does not fit is skipped and listed.
- Each run compares itself with the `bench/results.json` it replaces (the baseline) and flags
  every median more than 20 % and 100 ms slower; `scripts/bench` exits 2 when there is one.
"""


def doc(res, cmp):
    lines = [DOC_HEAD]
    w = lines.append
    w("## The run")
    w("")
    w("Measured %s at %s, %s s in all, %s CPUs (%s)." % (res.get("date", "?"), res.get("commit", "?") or "?",
                                                       res.get("elapsed_s", "?"), res.get("machine", {}).get("cpus", "?"),
                                                       res.get("machine", {}).get("platform", "?")))
    w("")
    w("### Whole build of each example (median of %s runs)" % res["options"]["runs"])
    w("")
    w("| example | parts | whole build |")
    w("|---|---|---|")
    for r in res["examples"]:
        if r.get("wall_s"):
            w("| %s | %s | %.2f s |" % (r["case"], r.get("parts", "?"), statistics.median(r["wall_s"])))
    w("")
    w(res.get("tables_markdown") or tables(res))
    if cmp:
        w("")
        w(comparison_markdown(cmp))
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tables-from", help="only print the tables of an earlier results.json")
    ap.add_argument("--tool")
    ap.add_argument("--examples")
    ap.add_argument("--work")
    ap.add_argument("--out")
    ap.add_argument("--budget-s", type=float, default=780)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--solver-time-s", type=float, default=5.0)
    ap.add_argument("--mzn-time-s", type=float, default=3.0)
    ap.add_argument("--case-timeout-s", type=float, default=240.0)
    ap.add_argument("--sizes", default="10,25,50,100,200")
    ap.add_argument("--families", default="mixed,fourbars,gears")
    ap.add_argument("--commit", default="")
    ap.add_argument("--baseline", help="an earlier results.json to compare with (regressions are flagged)")
    ap.add_argument("--doc", help="write the Markdown document (docs/performance.md) here")
    a = ap.parse_args()
    base = None
    if a.baseline and os.path.exists(a.baseline):
        with open(a.baseline) as f:
            base = json.load(f)
    if a.tables_from:
        with open(a.tables_from) as f:
            res = json.load(f)
        cmp = comparison(res, base) if base else res.get("baseline")
        if a.doc:
            with open(a.doc, "w") as f:
                f.write(doc(res, cmp))
        else:
            print(tables(res))
        if cmp:
            print(comparison_markdown(cmp))
        return 2 if cmp and cmp["regressions"] else 0
    a.sizes = [int(x) for x in a.sizes.split(",")]
    a.families = a.families.split(",")
    os.makedirs(a.work, exist_ok=True)
    b = Bench(a)
    budget = Budget(a.budget_s)
    total = a.budget_s
    log("bench: %.0f s budget" % total)
    budget.open_phase(0.42, total)
    log("A: examples")
    b.examples(budget)
    budget.open_phase(0.05, total)
    log("B: chassis sweep")
    b.chassis_sweep(budget)
    budget.open_phase(0.28, total)
    log("C: synthetic, read -> layout")
    b.synthetic(budget, heavy=False)
    budget.open_phase(1.0, total)
    log("D: synthetic, geometry -> verify")
    b.synthetic(budget, heavy=True)
    res = b.results
    res["exponents"] = exponents(res)
    res["options"] = {"runs": a.runs, "solver_time_s": a.solver_time_s, "mzn_time_s": a.mzn_time_s,
                      "sizes": a.sizes, "families": a.families, "budget_s": a.budget_s}
    res["machine"] = {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()}
    res["commit"] = a.commit
    res["date"] = time.strftime("%Y-%m-%d %H:%M:%S")
    res["elapsed_s"] = round(time.monotonic() - budget.start, 1)
    text = tables(res)
    res["tables_markdown"] = text
    cmp = comparison(res, base) if base else None
    if cmp:
        res["baseline"] = cmp
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    print(text)
    if cmp:
        print(comparison_markdown(cmp))
        for x in cmp["regressions"]:
            log("bench: REGRESSION %s %s: %s -> %s" % (x["case"], x["what"], fmt_ms(x["before_ms"]), fmt_ms(x["after_ms"])))
    if a.doc:
        with open(a.doc, "w") as f:
            f.write(doc(res, cmp))
    log("bench: %.0f s; wrote %s" % (res["elapsed_s"], a.out))
    return 2 if cmp and cmp["regressions"] else 0


if __name__ == "__main__":
    sys.exit(main())
