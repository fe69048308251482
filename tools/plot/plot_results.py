#!/usr/bin/python3
"""Figures of avhmm sweep results and inversion trajectories (matplotlib).

  plot_results.py RESULTS.csv -o DIR [--trajectory TRACK.csv ...]

RESULTS.csv is what `avhmm sweep` appends to. For every covariance type and context tc
it draws the AMSE and ACC heat maps over N x M (the paper's Fig. 3) as
DIR/heatmap_<cov>_tc<tc>.{png,svg}. Each TRACK.csv (written by `avhmm eval --dump DIR`:
t_s,true_v1..K,est_v1..K) becomes DIR/trajectory_<name>.{png,svg} (the paper's Fig. 4).
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_results(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot: {path} has no results")
    return rows


def heatmaps(rows, out_dir):
    written = []
    keys = sorted({(r["covariance"], int(r["context"])) for r in rows})
    for cov, tc in keys:
        sel = [r for r in rows if r["covariance"] == cov and int(r["context"]) == tc]
        states = sorted({int(r["states"]) for r in sel})
        mixtures = sorted({int(r["mixtures"]) for r in sel})
        fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
        for ax, metric, label, cmap in ((axes[0], "amse", "AMSE ε", "viridis_r"), (axes[1], "acc", "ACC ρ", "viridis")):
            grid = np.full((len(states), len(mixtures)), np.nan)
            for r in sel:
                grid[states.index(int(r["states"])), mixtures.index(int(r["mixtures"]))] = float(r[metric])
            image = ax.imshow(grid, origin="lower", cmap=cmap, aspect="auto")
            ax.set_xticks(range(len(mixtures)), [str(m) for m in mixtures])
            ax.set_yticks(range(len(states)), [str(n) for n in states])
            ax.set_xlabel("mixtures per state M")
            ax.set_ylabel("states N")
            ax.set_title(f"{label}, {cov} covariance, tc = {tc}")
            if grid.size <= 400:
                for i in range(len(states)):
                    for j in range(len(mixtures)):
                        if np.isfinite(grid[i, j]):
                            ax.text(j, i, f"{grid[i, j]:.2f}", ha="center", va="center", fontsize=7, color="white")
            fig.colorbar(image, ax=ax, shrink=0.85)
        base = os.path.join(out_dir, f"heatmap_{cov}_tc{tc}")
        for ext in ("png", "svg"):
            fig.savefig(f"{base}.{ext}", dpi=110)
        plt.close(fig)
        written.append(base)
    return written


def trajectory(path, out_dir):
    data = np.genfromtxt(path, delimiter=",", names=True)
    names = data.dtype.names
    true_cols = [n for n in names if n.startswith("true_")]
    est_cols = [n for n in names if n.startswith("est_")]
    fig, axes = plt.subplots(len(true_cols), 1, figsize=(10, 2.4 * len(true_cols)), sharex=True, constrained_layout=True)
    axes = np.atleast_1d(axes)
    for ax, tc, ec in zip(axes, true_cols, est_cols):
        ax.plot(data["t_s"], data[tc], label="true", color="black", linewidth=1.2)
        ax.plot(data["t_s"], data[ec], label="estimated", color="tab:red", linewidth=1.2)
        ax.set_ylabel(tc.replace("true_", ""))
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time (s)")
    stem = os.path.splitext(os.path.basename(path))[0]
    axes[0].set_title(f"visual parameters, true vs estimated: {stem}")
    base = os.path.join(out_dir, f"trajectory_{stem}")
    for ext in ("png", "svg"):
        fig.savefig(f"{base}.{ext}", dpi=110)
    plt.close(fig)
    return base


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results", nargs="?", help="sweep results CSV")
    parser.add_argument("-o", "--output", required=True, help="output folder")
    parser.add_argument("--trajectory", action="append", default=[], help="a TRACK.csv from avhmm eval --dump")
    args = parser.parse_args()
    os.makedirs(args.output, exist_ok=True)
    written = []
    if args.results:
        written += heatmaps(read_results(args.results), args.output)
    for path in args.trajectory:
        written.append(trajectory(path, args.output))
    for base in written:
        print(f"wrote {base}.png and .svg")


if __name__ == "__main__":
    main()
