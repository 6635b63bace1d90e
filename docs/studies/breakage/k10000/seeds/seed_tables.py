#!/usr/bin/python3
"""Prints the markdown tables of a seed study (mean ± sample standard deviation per test and
pressure) from the seeds.csv that seed_scatter.py wrote, so that the tables in the notes are
made, not typed:

    docs/studies/breakage/k10000/seeds/seed_tables.py [SEEDS.csv [seedN.csv ...]]

SEEDS.csv defaults to the seeds.csv of this folder. With the seeds' own CSVs after it, it also
prints BE against BD seed by seed: the two share their sample up to the start of shear, so
their difference within a seed is free of the sample-to-sample scatter.
"""
import csv
import os
import sys

from seed_scatter import rows_of  # one reading of a seed's CSV, with its derived measures

HERE = os.path.dirname(os.path.abspath(__file__))

# (measure, header, decimals)
BD = [("e_start_shear", "e at shear start", 3), ("q_peak_mpa", "q peak (MPa)", 2),
      ("strain_at_peak_percent", "ε1 at peak (%)", 1), ("residual_over_peak", "residual / peak", 2),
      ("phi_max_deg", "φmax (°)", 1), ("max_contraction_percent", "largest contraction (%)", 2),
      ("dilation_after_percent", "dilation after it (%)", 2),
      ("final_volumetric_percent", "εv at 18 % (%, + contraction)", 2)]
BE = BD[1:2] + BD[4:] + [("marsal_bg", "Bg (%)", 2), ("grains_broken", "grains broken", 0),
                         ("n_broken", "breakage events", 0)]


def table(stats, group, measures):
    pressures = sorted({p for g, p, _ in stats if g == group})
    if not pressures:
        return ""
    n = {stats[(g, p, m)][2] for (g, p, m) in stats if g == group}
    lines = [f"{group}, {'/'.join(str(k) for k in sorted(n))} seeds:", "",
             "| p (MPa) | " + " | ".join(h for _, h, _ in measures) + " |",
             "|---" * (len(measures) + 1) + "|"]
    for p in pressures:
        cells = []
        for m, _, d in measures:
            mean, sd, _ = stats[(group, p, m)]
            cells.append(f"{mean:.{d}f} ± {sd:.{d}f}".replace("-", "−"))
        lines.append(f"| {p:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def paired(paths):
    lines = ["BE against BD within each seed (BE / BD for q peak, BE - BD otherwise):", "",
             "| seed | p (MPa) | q peak BE / BD | φmax BE − BD (°) | largest contraction BE − BD (%) "
             "| dilation after it BE − BD (%) |", "|---|---|---|---|---|---|"]
    for path in paths:
        seed = os.path.basename(path)[4:-4]
        runs = {(r["group"], r["pressure_mpa"]): r for r in rows_of(path, seed)}
        for p in sorted({p for _, p in runs}):
            be, bd = runs.get(("BE", p)), runs.get(("BD", p))
            if not (be and bd):
                continue
            cells = [f"{be['q_peak_mpa'] / bd['q_peak_mpa']:.3f}",
                     f"{be['phi_max_deg'] - bd['phi_max_deg']:+.1f}",
                     f"{be['max_contraction_percent'] - bd['max_contraction_percent']:+.2f}",
                     f"{be['dilation_after_percent'] - bd['dilation_after_percent']:+.2f}"]
            lines.append(f"| {seed} | {p:g} | " + " | ".join(c.replace("-", "−") for c in cells) + " |")
    return "\n".join(lines) + "\n"


def main(path, seed_paths=()):
    stats = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            stats[(r["group"], float(r["pressure_mpa"]), r["measure"])] = (
                float(r["mean"]), float(r["sd"]) if r["sd"] else 0.0, int(r["n"]))
    print(table(stats, "BD", BD))
    print(table(stats, "BE", BE))
    if seed_paths:
        print(paired(seed_paths))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "seeds.csv"), sys.argv[2:])
