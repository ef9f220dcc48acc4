#!/usr/bin/env python3
"""Prints the README's simulator tables (markdown) from docs/bench/garment_motions.csv (scripts/garment_motions)
and docs/bench/sim.csv with its sim_statistics.csv (gp bench sim).
Usage: scripts/bench_tables.py [garment_motions.csv] [sim.csv]"""
import csv
import os
import sys

motions_csv = sys.argv[1] if len(sys.argv) > 1 else "docs/bench/garment_motions.csv"
sim_csv = sys.argv[2] if len(sys.argv) > 2 else "docs/bench/sim.csv"

print("| garment | motion | vertices | ms/frame | edge strain: max / p99 / mean | deepest inside [mm] "
      "| most inside / pinched | most > 2 mm inside | worst strain outside pinched regions | centroid drift [mm] |")
print("|---|---|---|---|---|---|---|---|---|---|")
for r in csv.DictReader(open(motions_csv)):
    deep = r.get("max_deeper_2mm", "-")
    unheld = f"{100 * float(r['max_strain_unheld']):.0f} %" if "max_strain_unheld" in r else "-"
    print(f"| {r['scene']} | {r['motion'].split('/')[-1]} | {int(r['vertices']):,} | {float(r['ms_per_frame']):.0f} "
          f"| {float(r['max_strain']):.2f} / {100 * float(r['p99_strain']):.0f} % / {100 * float(r['mean_strain']):.1f} % "
          f"| {float(r['max_penetration_mm']):.0f} | {r['max_inside']} / {r['max_pinched']} | {deep} | {unheld} "
          f"| {float(r['max_centre_offset_mm']):.0f} |")
print()

rows = list(csv.DictReader(open(sim_csv)))
print("| scene | vertices | truth [ms/frame] | truth's change on halving the step [mm, mean] | fast [ms/frame] "
      "| fast, a core busy [ms/frame] | fast vs truth [mm, mean] | Bullet, fast substeps [ms/frame] "
      "| Bullet vs its truth [mm, mean] |")
print("|---|---|---|---|---|---|---|---|---|")
for truth in (r for r in rows if r["method"] == "physics_truth"):
    same = [r for r in rows if r["scene"] == truth["scene"] and r["vertices"] == truth["vertices"]]
    fast = next(r for r in same if r["method"] == "physics_fast")
    busy = next((r for r in same if r["method"] == "physics_fast_busy"), None)
    busy_ms = f"{float(busy['ms_per_frame']):.1f}" if busy else "-"
    bullet = next((r for r in same if r["method"] == "bullet"), None)
    b = f"{float(bullet['ms_per_frame']):.1f} | {float(bullet['mean_error_mm']):.0f}" if bullet else "- | -"
    print(f"| {truth['scene']} | {int(truth['vertices']):,} | {float(truth['ms_per_frame']):.1f} "
          f"| {float(truth['mean_error_mm']):.0f} | {float(fast['ms_per_frame']):.1f} | {busy_ms} "
          f"| {float(fast['mean_error_mm']):.0f} | {b} |")

stats_csv = os.path.splitext(sim_csv)[0] + "_statistics.csv"
if os.path.exists(stats_csv):
    print()
    stats = list(csv.DictReader(open(stats_csv)))
    print("| scene | vertices | mean strain, truth / half step / fast [%] | p99 strain, truth / half step / fast [%] "
          "| kinetic energy, truth / half step / fast [mJ] | KE change on halving the step |")
    print("|---|---|---|---|---|---|")
    for t in (r for r in stats if r["method"] == "physics_truth"):
        same = {r["method"]: r for r in stats if r["scene"] == t["scene"] and r["vertices"] == t["vertices"]}
        h, f = same["physics_half_step"], same["physics_fast"]
        pct = lambda r, k: f"{100 * float(r[k]):.2f}"
        mj = lambda r: f"{1000 * float(r['kinetic_energy_j']):.0f}"
        ke_change = 100 * abs(float(t["kinetic_energy_j"]) - float(h["kinetic_energy_j"])) / max(1e-12, float(h["kinetic_energy_j"]))
        print(f"| {t['scene']} | {int(t['vertices']):,} | {pct(t, 'mean_strain')} / {pct(h, 'mean_strain')} / {pct(f, 'mean_strain')} "
              f"| {pct(t, 'p99_strain')} / {pct(h, 'p99_strain')} / {pct(f, 'p99_strain')} | {mj(t)} / {mj(h)} / {mj(f)} "
              f"| {ke_change:.1f} % |")
