#!/usr/bin/env python3
"""Prints the README's garment-model table (markdown) from gp eval CSVs: per garment and method, averaged over the
validation sequences (the long drift rollout apart): time per frame (median of the per-sequence medians; idle and
with another thread spinning on one core), mean error on the plan's two body shapes, mean error on its varied
bodies (sequences named *_varied*: bodies never trained on; '-' where a dataset has none), mean error on the
vertices the division labels high, p99 and worst per-frame error, vertices inside the body, edge-strain error (the
columns after the varied one over every sequence); then the drift row of each method.

    scripts/gcn_table.py docs/bench/gcn_long_sleeves.csv [more.csv ...]
"""
import csv
import statistics
import sys


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    print("| garment | method | vertices | ms/frame (median, min-max) | ms/frame, one core busy | mean error [mm] "
          "| varied bodies [mm] | high region [mm] | p99 [mm] | worst frame [mm] | inside body [% / mm] "
          "| strain error [%] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    drift = []
    for path in sys.argv[1:]:
        rows = list(csv.DictReader(open(path)))
        methods = []
        for r in rows:
            if r["method"] not in methods:
                methods.append(r["method"])
        for m in methods:
            mine = [r for r in rows if r["method"] == m and "/long_random" not in r["scene"]]
            drift += [r for r in rows if r["method"] == m and "/long_random" in r["scene"]]
            if not mine:
                continue
            f = lambda k: [float(r[k]) for r in mine]  # noqa: E731
            garment = mine[0]["scene"].split("/")[0]
            busy = statistics.median(f("ms_one_core_busy"))
            fixed = [float(r["mean_error_mm"]) for r in mine if "_varied" not in r["scene"]]
            varied = [float(r["mean_error_mm"]) for r in mine if "_varied" in r["scene"]]
            varied_text = f"{statistics.mean(varied):.1f}" if varied else "-"
            print(f"| {garment} | {m} | {int(mine[0]['vertices']):,} | {statistics.median(f('ms_per_frame')):.3g} "
                  f"({min(f('ms_min')):.3g}-{max(f('ms_max')):.3g}) | {f'{busy:.3g}' if busy > 0 else '-'} "
                  f"| {statistics.mean(fixed):.1f} | {varied_text} | {statistics.mean(f('high_region_error_mm')):.1f} "
                  f"| {statistics.mean(f('p99_error_mm')):.1f} | {max(f('worst_frame_mean_mm')):.1f} "
                  f"| {statistics.mean(f('inside_pct')):.2f} / {statistics.mean(f('inside_depth_mm')):.1f} "
                  f"| {statistics.mean(f('strain_error_pct')):.2f} |")
    if drift:
        print()
        print("| garment | method | rollout frames | error at frame 100 [mm] | error at the end [mm] | ratio "
              "| first tenth [mm] | last tenth [mm] | ratio |")
        print("|---|---|---|---|---|---|---|---|---|")
        for r in drift:
            a, b = float(r["error_at_100_mm"]), float(r["error_at_end_mm"])
            # Files written before the tenths were measured have no such columns.
            c, d = float(r.get("error_first_tenth_mm") or "nan"), float(r.get("error_last_tenth_mm") or "nan")
            print(f"| {r['scene'].split('/')[0]} | {r['method']} | {r['frames']} | {a:.1f} | {b:.1f} "
                  f"| {b / a if a > 0 else float('nan'):.2f} | {c:.1f} | {d:.1f} | {d / c if c > 0 else float('nan'):.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
