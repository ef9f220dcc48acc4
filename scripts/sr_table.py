#!/usr/bin/env python3
"""Prints the README's super-resolution tables (paper Tables 4-6, our measure) from gp eval's CSVs on SR datasets.

    sr_table.py docs/bench/sr_flag.csv docs/bench/sr_cloth_ball.csv
"""
import csv
import sys

NAMES = {
    "physics_fine": "fine physics (128 x 128, tracking the coarse run: the reference)",
    "physics_fine_free": "fine physics, free (what one would run instead)",
    "physics_coarse": "coarse physics (32 x 32, 5 substeps), linear between its vertices",
    "loop_subdivision": "coarse physics, Loop subdivision x2",
    "bicubic": "coarse geometry image, bicubic",
    "sr": "**SR network (centre frame)**",
    "sr_smoothed": "SR network + feature-preserving smoothing",
    "sr_flag_sr_causal": "SR network, causal (newest frame, no lag)",
    "sr_flag_sr_1200": "SR network, 1,200 iterations (the ablations' budget)",
    "sr_flag_sr_single_frame": "ablation: one frame (no SFPF), 1,200 iterations",
    "sr_flag_sr_plain_dilated": "ablation: plain dilated convolutions for MSFE, 1,200 iterations",
    "sr_flag_sr_bicubic_base": "ablation: residual over bicubic, 1,200 iterations",
    "sr_flag_sr_c16_b1": "SR network, width 16, one MSFE block (the fastest), 1,800 iterations",
}


def main():
    for path in sys.argv[1:]:
        rows = list(csv.DictReader(open(path)))
        print("%s (`%s`):\n" % (rows[0]["scene"], path))
        free_busy = [float(r["busy_ms_per_frame"]) for r in rows if r["method"] == "physics_fine_free"]
        free_busy = free_busy[0] if free_busy else 0.0
        print("| method | mean / max error [mm] | ms per frame idle / one core busy | coarse sim + sampling + "
              "prediction + reconstruction [ms] (idle) | speed-up idle / busy |")
        print("|---|---|---|---|---|")
        for r in rows:
            f = {k: float(v) for k, v in r.items() if k not in ("method", "scene")}
            err = "(reference)" if r["method"] == "physics_fine" else "%.2f / %.1f" % (f["mean_error_mm"], f["max_error_mm"])
            busy = "%.2f" % f["busy_ms_per_frame"] if f["busy_ms_per_frame"] > 0 else "-"
            split = "%.2f + %.3f + %.2f + %.3f" % (f["coarse_sim_ms"], f["sampling_ms"], f["prediction_ms"],
                                                   f["reconstruction_ms"])
            busy_speedup = "%.1fx" % (free_busy / f["busy_ms_per_frame"]) if f["busy_ms_per_frame"] > 0 and free_busy > 0 else "-"
            print("| %s | %s | %.2f / %s | %s | %.1fx / %s |" % (NAMES.get(r["method"], r["method"]), err,
                                                               f["ms_per_frame"], busy, split, f["speedup"], busy_speedup))
        print()


if __name__ == "__main__":
    main()
