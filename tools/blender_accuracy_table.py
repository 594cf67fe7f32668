#!/usr/bin/env python3
"""Tables of tools/blender-accuracy.sh for one case: reads the run files of
WORK, writes every number to OUT.json and the Markdown tables to OUT.md.

    blender_accuracy_table.py WORK CASE OUT.json OUT.md

Speed-up at equal RMSE: for a Blender run, the aobox Monte Carlo bake time at
the Blender run's RMSE, interpolated linearly in (log RMSE, log time)
between the Monte Carlo runs, against Blender's time (> 1: aobox is faster);
for an aobox run, Blender's time at that run's RMSE, interpolated the same
way between the Blender runs, against the run's time. Outside the range of
the runs it interpolates between, the speed-up is left out ("outside"),
not extrapolated.
"""
import json
import math
import os
import sys

work, case, out_json, out_md = sys.argv[1:5]


def load(name):
    path = os.path.join(work, name)
    return json.load(open(path)) if os.path.exists(path) else None


def interpolate(points, rmse):
    """Time at `rmse` on the curve `points` = [(rmse, seconds)], log-log; None outside."""
    pts = sorted(points)
    for (r0, t0), (r1, t1) in zip(pts, pts[1:]):
        if r0 <= rmse <= r1:
            if r1 == r0:
                return min(t0, t1)
            f = (math.log(rmse) - math.log(r0)) / (math.log(r1) - math.log(r0))
            return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0)))
    return None


runs = []
blender_counts = sorted(int(f[len("blender-"):-len(".json")]) for f in os.listdir(work)
                        if f.startswith("blender-") and f.endswith(".json") and f.count(".") == 1)
for s in blender_counts:
    report = load(f"blender-{s}.json")
    if not report:
        continue
    wall = open(os.path.join(work, f"blender-{s}.wall")).read().strip()
    m, u = load(f"blender-{s}.matched.json"), load(f"blender-{s}.unmatched.json")
    runs.append({"baker": "Blender Cycles", "config": f"{s} sample" + ("s" if s > 1 else ""), "bake_s": report["seconds"]["bake"],
                 "whole_s": float(wall), "matched": m, "unmatched": u})
for k in (8, 16, 32, 64, 128, 256, 512):
    report = load(f"mc-{k}.report.json")
    if report:
        runs.append({"baker": "aobox mc", "config": f"K={k}", "bake_s": report["seconds"]["bake"],
                     "whole_s": report["seconds"]["total"], "matched": load(f"mc-{k}.matched.json"),
                     "unmatched": load(f"mc-{k}.unmatched.json")})
for q in ("fast", "default", "accurate"):
    report = load(f"cache-{q}.report.json")
    if report:
        runs.append({"baker": "aobox cache", "config": q, "bake_s": report["seconds"]["bake"],
                     "whole_s": report["seconds"]["total"], "matched": load(f"cache-{q}.matched.json"),
                     "unmatched": load(f"cache-{q}.unmatched.json")})
ref = load("ref.report.json")

blender = [r for r in runs if r["baker"].startswith("Blender")]
mc = [r for r in runs if r["baker"] == "aobox mc"]
for r in runs:
    rmse = r["matched"]["rmse"]
    if r in blender:
        for key in ("bake", "whole"):
            t = interpolate([(x["matched"]["rmse"], x[key + "_s"]) for x in mc], rmse)
            r[f"speedup_{key}"] = None if t is None else r[key + "_s"] / t
    else:
        for key in ("bake", "whole"):
            t = interpolate([(x["matched"]["rmse"], x[key + "_s"]) for x in blender], rmse)
            r[f"speedup_{key}"] = None if t is None else t / r[key + "_s"]

lightmap = case.startswith("cellar")
with open(out_json, "w") as f:
    json.dump({"case": case, "reference": ref, "runs": runs}, f, indent=1)


def fmt(x, spec):
    return "outside" if x is None else format(x, spec)


points = "texels" if lightmap else "vertices"
m0 = runs[0]["matched"]
lines = []
lines.append(f"Reference: aobox Monte Carlo, 2048 rays, seed 24301, {m0['count']} {points} compared"
             + (" (texels the inside test marked left out)" if lightmap else " (Blender's normals)")
             + f"; baked in {ref['seconds']['bake']:.2f} s.")
lines.append("")
matched_label = "RMSE, inside texels left out" if lightmap else "RMSE, Blender's normals"
unmatched_label = "RMSE, all covered texels" if lightmap else "RMSE of Blender, aobox's normals"
lines.append(f"| baker | config | bake s | whole s | {matched_label} | mean signed | p99 \\|e\\| | "
             f"{unmatched_label} | speed-up at equal RMSE, bake | whole |")
lines.append("|---|---|--:|--:|--:|--:|--:|--:|--:|--:|")
for r in runs:
    m, u = r["matched"], r["unmatched"]
    lines.append(f"| {r['baker']} | {r['config']} | {r['bake_s']:.3f} | {r['whole_s']:.2f} | {m['rmse']:.5f} | "
                 f"{m['mean_signed']:+.5f} | {m['p99_abs']:.4f} | {fmt(u and u['rmse'], '.5f') if u else '-'} | "
                 f"{fmt(r['speedup_bake'], '.2f')}{'x' if r['speedup_bake'] else ''} | "
                 f"{fmt(r['speedup_whole'], '.2f')}{'x' if r['speedup_whole'] else ''} |")
open(out_md, "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
