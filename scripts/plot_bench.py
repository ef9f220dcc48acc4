#!/usr/bin/env python3
"""Plots a benchmark CSV (method,scene,vertices,ms_per_frame,mean_error_mm,max_error_mm) as time per frame against
mean error, one marker per method, one colour per scene, labelled with the vertex count (gp eval's scenes
are validation sequences, garment/sequence: one colour per method there). Called by `gp bench` and `gp eval`.

    plot_bench.py bench.csv bench.png
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        print("usage: plot_bench.py bench.csv bench.png", file=sys.stderr)
        return 2
    src, dst = sys.argv[1], sys.argv[2]
    with open(src) as f:
        rows = list(csv.DictReader(f))
    need = ["method", "scene", "vertices", "ms_per_frame", "mean_error_mm", "max_error_mm"]
    if not rows or any(k not in rows[0] for k in need):
        print("plot_bench: %s: expected columns %s" % (src, ",".join(need)), file=sys.stderr)
        return 1
    methods = sorted({r["method"] for r in rows})
    scenes = sorted({r["scene"] for r in rows})
    markers = "osD^v<>P*X"
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, ax = plt.subplots(figsize=(8, 5.5))
    # gp eval's scenes are validation sequences (garment/sequence): one colour and one legend entry per method.
    by_method = any("/" in s for s in scenes)
    for mi, m in enumerate(methods):
        for si, s in enumerate(scenes):
            pts = [r for r in rows if r["method"] == m and r["scene"] == s]
            if not pts:
                continue
            x = [float(r["ms_per_frame"]) for r in pts]
            y = [max(float(r["mean_error_mm"]), 1e-6) for r in pts]
            color = colors[(mi if by_method else si) % len(colors)]
            label = m if by_method else "%s / %s" % (m, s)
            if by_method and si != next(i for i, t in enumerate(scenes) if any(r["method"] == m and r["scene"] == t for r in rows)):
                label = None
            ax.plot(x, y, markers[mi % len(markers)], color=color, label=label, linestyle="-", alpha=0.85)
            if not by_method:
                for r, xi, yi in zip(pts, x, y):
                    ax.annotate(r["vertices"], (xi, yi), textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("time per frame [ms]")
    ax.set_ylabel("mean error [mm]")
    ax.set_title(os.path.basename(src))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    tmp = dst + ".tmp-%d.png" % os.getpid()
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, dst)
    return 0


if __name__ == "__main__":
    sys.exit(main())
