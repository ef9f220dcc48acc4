#!/usr/bin/env python3
"""Prints the README's simulator tables (markdown) from docs/bench/garment_motions.csv (scripts/garment_motions,
XPBD) and, where it exists, docs/bench/garment_motions_vbd.csv (scripts/garment_motions 300 4 vbd 20), and
docs/bench/sim.csv with its sim_statistics.csv (gp bench sim).
Usage: scripts/bench_tables.py [garment_motions.csv] [sim.csv]"""
import csv
import os
import sys

motions_csv = sys.argv[1] if len(sys.argv) > 1 else "docs/bench/garment_motions.csv"
sim_csv = sys.argv[2] if len(sys.argv) > 2 else "docs/bench/sim.csv"


def motions_table(path):
    rows = list(csv.DictReader(open(path)))
    free = " (neither held nor pinned)" if rows and "max_deeper_2mm_unheld" in rows[0] else ""
    print("| garment | motion | vertices | ms/frame | edge strain: max / p99 / mean | deepest inside [mm] "
          f"| most inside / pinched / held | most > 2 mm inside{free} "
          "| worst strain outside held regions | centroid drift [mm] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        deep = r.get("max_deeper_2mm", "-")
        if "max_deeper_2mm_unheld" in r:
            deep += f" ({r['max_deeper_2mm_unheld']})"
        held = r.get("max_held", "-")
        unheld = f"{100 * float(r['max_strain_unheld']):.0f} %" if "max_strain_unheld" in r else "-"
        print(f"| {r['scene']} | {r['motion'].split('/')[-1]} | {int(r['vertices']):,} | {float(r['ms_per_frame']):.0f} "
              f"| {float(r['max_strain']):.2f} / {100 * float(r['p99_strain']):.0f} % / {100 * float(r['mean_strain']):.1f} % "
              f"| {float(r['max_penetration_mm']):.0f} | {r['max_inside']} / {r['max_pinched']} / {held} | {deep} | {unheld} "
              f"| {float(r['max_centre_offset_mm']):.0f} |")
    print()


motions_table(motions_csv)
vbd_motions_csv = os.path.splitext(motions_csv)[0] + "_vbd.csv"
if os.path.exists(vbd_motions_csv):
    motions_table(vbd_motions_csv)

rows = list(csv.DictReader(open(sim_csv)))
print("| scene | vertices | truth [ms/frame] | truth's change on halving the step [mm, mean] | fast [ms/frame] "
      "| fast, a core busy [ms/frame] | fast vs truth [mm, mean] | Bullet, fast substeps [ms/frame] "
      "| Bullet vs its truth [mm, mean] | VBD [ms/frame] | VBD, a core busy [ms/frame] "
      "| VBD's change on halving its step [mm, mean] | VBD's change with 3x its sweeps [mm, mean] "
      "| VBD vs truth [mm, mean] |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for truth in (r for r in rows if r["method"] == "physics_truth"):
    same = {r["method"]: r for r in rows if r["scene"] == truth["scene"] and r["vertices"] == truth["vertices"]}
    fast = same["physics_fast"]
    busy = same.get("physics_fast_busy")
    busy_ms = f"{float(busy['ms_per_frame']):.1f}" if busy else "-"
    bullet = same.get("bullet")
    b = f"{float(bullet['ms_per_frame']):.1f} | {float(bullet['mean_error_mm']):.0f}" if bullet else "- | -"
    vbd, vbd_busy, vbd_truth = same.get("vbd"), same.get("vbd_busy"), same.get("vbd_vs_truth")
    swept = same.get("vbd_3x_sweeps")
    swept_mm = f"{float(swept['mean_error_mm']):.1f}" if swept else "-"
    v = (f"{float(vbd['ms_per_frame']):.1f} | {float(vbd_busy['ms_per_frame']):.1f} | {float(vbd['mean_error_mm']):.1f} "
         f"| {swept_mm} | {float(vbd_truth['mean_error_mm']):.0f}") if vbd else "- | - | - | - | -"
    print(f"| {truth['scene']} | {int(truth['vertices']):,} | {float(truth['ms_per_frame']):.1f} "
          f"| {float(truth['mean_error_mm']):.0f} | {float(fast['ms_per_frame']):.1f} | {busy_ms} "
          f"| {float(fast['mean_error_mm']):.0f} | {b} | {v} |")

stats_csv = os.path.splitext(sim_csv)[0] + "_statistics.csv"
if os.path.exists(stats_csv):
    print()
    stats = list(csv.DictReader(open(stats_csv)))
    print("| scene | vertices | mean strain, truth / half step / fast / VBD / VBD half step [%] "
          "| p99 strain, truth / half step / fast / VBD [%] | kinetic energy, truth / half step / fast / VBD [mJ] "
          "| KE change on halving the step, truth / VBD | most > 2 mm inside, truth / fast / VBD "
          "| worst strain outside held regions, truth / VBD [%] | VBD's residual [mm] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for t in (r for r in stats if r["method"] == "physics_truth"):
        same = {r["method"]: r for r in stats if r["scene"] == t["scene"] and r["vertices"] == t["vertices"]}
        h, f = same["physics_half_step"], same["physics_fast"]
        v, vh = same.get("vbd"), same.get("vbd_half_step")
        pct = lambda r, k: f"{100 * float(r[k]):.2f}" if r else "-"
        mj = lambda r: f"{1000 * float(r['kinetic_energy_j']):.0f}" if r else "-"
        deep = lambda r: r.get("max_deeper_2mm", "-") if r else "-"
        ke_rel = lambda a, b: 100 * abs(float(a["kinetic_energy_j"]) - float(b["kinetic_energy_j"])) / max(1e-12, float(b["kinetic_energy_j"]))
        ke_change = f"{ke_rel(t, h):.1f} % / " + (f"{ke_rel(v, vh):.1f} %" if v and vh else "-")
        residual = f"{float(v['max_residual_mm']):.2f}" if v and "max_residual_mm" in v else "-"
        unheld = lambda r: f"{100 * float(r['max_strain_unheld']):.0f}" if r and "max_strain_unheld" in r else "-"
        print(f"| {t['scene']} | {int(t['vertices']):,} "
              f"| {pct(t, 'mean_strain')} / {pct(h, 'mean_strain')} / {pct(f, 'mean_strain')} / {pct(v, 'mean_strain')} / {pct(vh, 'mean_strain')} "
              f"| {pct(t, 'p99_strain')} / {pct(h, 'p99_strain')} / {pct(f, 'p99_strain')} / {pct(v, 'p99_strain')} "
              f"| {mj(t)} / {mj(h)} / {mj(f)} / {mj(v)} | {ke_change} | {deep(t)} / {deep(f)} / {deep(v)} "
              f"| {unheld(t)} / {unheld(v)} | {residual} |")
