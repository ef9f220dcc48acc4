#!/usr/bin/env python3
"""Prints the README's simulator tables (markdown) from docs/bench/garment_motions.csv (scripts/garment_motions)
and docs/bench/sim.csv (gp bench sim). Usage: scripts/bench_tables.py [garment_motions.csv] [sim.csv]"""
import csv
import sys

motions_csv = sys.argv[1] if len(sys.argv) > 1 else "docs/bench/garment_motions.csv"
sim_csv = sys.argv[2] if len(sys.argv) > 2 else "docs/bench/sim.csv"

print("| garment | motion | vertices | ms/frame | edge strain: max / p99 / mean | deepest inside [mm] "
      "| most inside / pinched | centroid drift [mm] |")
print("|---|---|---|---|---|---|---|---|")
for r in csv.DictReader(open(motions_csv)):
    print(f"| {r['scene']} | {r['motion'].split('/')[-1]} | {int(r['vertices']):,} | {float(r['ms_per_frame']):.0f} "
          f"| {float(r['max_strain']):.2f} / {100 * float(r['p99_strain']):.0f} % / {100 * float(r['mean_strain']):.1f} % "
          f"| {float(r['max_penetration_mm']):.0f} | {r['max_inside']} / {r['max_pinched']} "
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
