#!/usr/bin/env python3
"""Plots of a biaxial test: biaxial.png, with the deviatoric stress, the volumetric strain
and the mobilized friction angle against the axial strain of each biaxial_shear stage
(the paper's Fig. 19 and 22).

Usage: plot_biaxial.py RESULTS_DIR   (reads curves.csv, summary.json)
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    folder = sys.argv[1]
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    shear = {}
    with open(os.path.join(folder, "curves.csv"), newline="") as f:
        for row in csv.DictReader(f):
            if row["stage"].startswith("biaxial_shear") or "shear" in row["stage"]:
                shear.setdefault(row["stage"], []).append(row)
    if not shear:
        return 0
    fig, axes = plt.subplots(3, 1, figsize=(6.5, 9), sharex=True)
    for name, rows in shear.items():
        ea = [float(r["axial_strain_percent"]) for r in rows]
        axes[0].plot(ea, [float(r["deviatoric_mpa"]) for r in rows], label=name)
        axes[1].plot(ea, [float(r["volumetric_strain_percent"]) for r in rows], label=name)
        axes[2].plot(ea, [float(r["friction_angle_deg"]) for r in rows], label=name)
    axes[0].set_ylabel("deviatoric stress q = σ1 − σ2 (MPa)")
    axes[1].set_ylabel("volumetric strain (%)\n(compression +)")
    axes[1].axhline(0.0, color="0.6", lw=0.8)
    axes[2].set_ylabel("mobilized friction angle (°)")
    axes[2].set_xlabel("axial strain (%)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].set_title(summary.get("title") or "biaxial test", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "biaxial.png"), dpi=130)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
