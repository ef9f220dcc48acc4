#!/usr/bin/env python3
"""Plots a training loss curve CSV (epoch,stage,train_loss,validation_error_mm,learning_rate,seconds): the training
loss and the validation error against the epoch, on two axes. Called by `gp train-gcn` (and train-sr).

    plot_loss.py loss.csv loss.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        print("usage: plot_loss.py loss.csv loss.png", file=sys.stderr)
        return 2
    src, dst = sys.argv[1], sys.argv[2]
    with open(src) as f:
        rows = list(csv.DictReader(f))
    need = ["epoch", "stage", "train_loss", "validation_error_mm"]
    if not rows or any(k not in rows[0] for k in need):
        print("plot_loss: %s: expected columns %s" % (src, ",".join(need)), file=sys.stderr)
        return 1
    epochs = [int(r["epoch"]) for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(epochs, [float(r["train_loss"]) for r in rows], "o-", color="tab:blue", label="training loss (eq. 14)")
    ax.set_xlabel("epoch")
    ax.set_ylabel("training loss [normalized]", color="tab:blue")
    ax.set_yscale("log")
    ax2 = ax.twinx()
    ax2.plot(epochs, [float(r["validation_error_mm"]) for r in rows], "s-", color="tab:red",
             label="validation rollout error")
    ax2.set_ylabel("validation rollout error [mm]", color="tab:red")
    stages = [r["stage"] for r in rows]
    for i in range(1, len(stages)):
        if stages[i] != stages[i - 1]:
            ax.axvline(epochs[i] - 0.5, color="grey", linestyle=":")
            ax.text(epochs[i] - 0.4, ax.get_ylim()[1], stages[i], va="top", fontsize=8, color="grey")
    ax.set_title(src.split("/")[-1])
    fig.tight_layout()
    fig.savefig(dst, dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
