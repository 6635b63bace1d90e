#!/usr/bin/env python3
"""Plots of a biaxial test: biaxial.png, with the deviatoric stress, the volumetric strain
and the mobilized friction angle against the axial strain of each biaxial_shear stage
(the paper's Fig. 19 and 22), and force_network.png, the contact-force network in the
paper's three classes at the requested axial strains (Fig. 21).

Usage: plot_biaxial.py RESULTS_DIR   (reads curves.csv, force_network.csv, summary.json)
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import run_folder_and_summary


def main():
    args = run_folder_and_summary(__doc__)
    if args is None:
        return 2
    folder, summary = args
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
    plot_networks(folder, summary)
    return 0


# The paper's force classes (Fig. 21), kN: (upper bound, colour, line width, label).
CLASSES = [(7.0, "0.75", 0.4, "weak ≤ 7 kN"),
           (50.0, "tab:blue", 0.9, "moderate 7–50 kN"),
           (float("inf"), "tab:red", 1.8, "strong > 50 kN")]


def plot_networks(folder, summary):
    """force_network.png: the contact-force network at each requested axial strain."""
    path = os.path.join(folder, "force_network.csv")
    if not os.path.exists(path):
        return
    from matplotlib.collections import LineCollection

    frames = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            key = (row["stage"], float(row["axial_strain_percent"]))
            frames.setdefault(key, []).append(row)
    keys = sorted(frames, key=lambda k: k[1])
    fig, axes = plt.subplots(1, len(keys), figsize=(4.2 * len(keys), 4.6), squeeze=False)
    for ax, key in zip(axes[0], keys):
        rows = frames[key]
        lo = 0.0
        for hi, colour, width, label in CLASSES:
            segs = [((float(r["x_a_m"]), float(r["y_a_m"])), (float(r["x_b_m"]), float(r["y_b_m"])))
                    for r in rows if lo < float(r["normal_force_kn"]) <= hi or
                    (lo == 0.0 and float(r["normal_force_kn"]) == 0.0)]
            ax.add_collection(LineCollection(segs, colors=colour, linewidths=width,
                                             label=f"{label} ({len(segs)})"))
            lo = hi
        ax.autoscale_view()
        ax.set_aspect("equal")
        ax.set_title(f"axial strain {key[1]:.1f} %", fontsize=10)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.legend(loc="lower left", fontsize=7)
    fig.suptitle((summary.get("title") or "") + " — contact-force network", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "force_network.png"), dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
