#!/usr/bin/python3
"""The BD/BE matrix at the shipped settings over several seeds: mean and spread per pressure.

Reads the matrix's study.csv of each seed with a grains_broken column (scripts/study-breakage
--set seed=N, then add_grains_broken.py; seed 1194 is the shipped scenes' own, ../study.csv),
writes seeds.csv (one row per test, pressure and
measure: mean, sample standard deviation, min, max, n) and seeds.png (phi_max, q_peak,
dilation and grains broken against the confining pressure, each seed a dot, the mean a line).

    docs/studies/breakage/k10000/seeds/seed_scatter.py [--out DIR] seed1194.csv seed2.csv ...

DIR (default: this folder) receives seeds.csv and seeds.png; relative inputs are read from it.
"""
import csv
import math
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

HERE = os.path.dirname(os.path.abspath(__file__))

# (column or derived name, label)
MEASURES = [
    ("e_start_shear", "e at the start of shear"),
    ("q_peak_mpa", "q peak (MPa)"),
    ("strain_at_peak_percent", "axial strain at peak (%)"),
    ("residual_over_peak", "residual / peak q"),
    ("phi_max_deg", "phi max (deg)"),
    ("max_contraction_percent", "largest contraction (%)"),
    ("dilation_after_percent", "dilation after it (%)"),
    ("final_volumetric_percent", "volumetric strain at the end (%, + contraction)"),
    ("marsal_bg", "Marsal's Bg (%)"),
    ("n_broken", "breakage events"),
    ("grains_broken", "grains broken"),
]


def rows_of(path, seed):
    out = []
    with open(path) as f:
        for r in csv.DictReader(f):
            x = {k: float(v) for k, v in r.items() if k not in ("group",) and v not in ("",)}
            x["group"] = r["group"]
            x["seed"] = seed
            x["residual_over_peak"] = x["q_residual_mpa"] / x["q_peak_mpa"]
            x["dilation_after_percent"] = x["max_contraction_percent"] - x["final_volumetric_percent"]
            out.append(x)
    return out


def main(paths, out=HERE):
    rows = []
    for p in paths:
        name = os.path.basename(p)
        seed = name[4:-4]
        rows += rows_of(os.path.join(out, p) if not os.path.isabs(p) else p, seed)
    groups = sorted({(r["group"], r["pressure_mpa"]) for r in rows})
    with open(os.path.join(out, "seeds.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["group", "pressure_mpa", "measure", "mean", "sd", "min", "max", "n", "seeds"])
        for g, p in groups:
            sel = [r for r in rows if r["group"] == g and r["pressure_mpa"] == p]
            for m, _ in MEASURES:
                v = [r[m] for r in sel]
                sd = statistics.stdev(v) if len(v) > 1 else float("nan")
                w.writerow([g, p, m, statistics.mean(v), sd, min(v), max(v), len(v),
                            " ".join(r["seed"] for r in sel)])
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    panels = [("phi_max_deg", "phi max (deg)"), ("q_peak_mpa", "q peak (MPa)"),
              ("dilation_after_percent", "dilation after the largest contraction (%)"),
              ("grains_broken", "grains broken of 1194 (BE)")]
    for ax, (m, label) in zip(axes.flat, panels):
        for g, colour in (("BD", "tab:blue"), ("BE", "tab:red")):
            if m == "grains_broken" and g == "BD":
                continue
            ps = sorted({r["pressure_mpa"] for r in rows if r["group"] == g})
            means = []
            for p in ps:
                v = [r[m] for r in rows if r["group"] == g and r["pressure_mpa"] == p]
                ax.plot([p] * len(v), v, "o", color=colour, alpha=0.45, ms=5)
                means.append(statistics.mean(v))
            ax.plot(ps, means, "-", color=colour, label=f"{g}, mean of the seeds")
        ax.set_xscale("log")
        ax.minorticks_off()
        ax.set_xticks([0.5, 1, 2, 4])
        ax.set_xticklabels(["0.5", "1", "2", "4"])
        ax.set_xlabel("confining pressure (MPa)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    n_seeds = len(paths)
    fig.suptitle(f"BD and BE at the shipped settings, {n_seeds} seeds of 1194 grains (dots: seeds)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "seeds.png"), dpi=110)


if __name__ == "__main__":
    args = sys.argv[1:]
    out = HERE
    if args[:1] == ["--out"]:
        out, args = os.path.abspath(args[1]), args[2:]
    main(args or ["seed1194.csv", "seed2.csv", "seed3.csv"], out)
