#!/usr/bin/env python3
"""Plot of a specimen run: specimen.png, the crack path on the mesh at the last load step,
coloured by the Hoek-Brown safety factor (left) and by sigma_3 (right, compression
positive), with the enriched nodes and the pre-existing flaw.

Usage: plot_specimen.py RESULTS_DIR   (reads summary.json and results.h5; needs Debian's
python3-matplotlib and python3-h5py)
"""
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from plot_common import run_folder_and_summary


# Safety factors below this are drawn at it (the log colour scale needs a positive floor;
# Hoek-Brown's shear SF is 0 where sigma_3 reaches the tensile cut-off).
SF_FLOOR = 0.05


def cells_of(topology, nodes):
    """Polygons (lists of (x, y) in mm) from the XDMF mixed topology 3, n, ids..."""
    polys, i = [], 0
    while i < len(topology):
        n = int(topology[i + 1])
        ids = topology[i + 2:i + 2 + n]
        polys.append([(nodes[k][0] * 1e3, nodes[k][1] * 1e3) for k in ids])
        i += 2 + n
    return polys


def main():
    args = run_folder_and_summary(__doc__)
    if args is None:
        return 2
    folder, summary = args
    with h5py.File(os.path.join(folder, "results.h5"), "r") as h5:
        if "mesh" not in h5:
            return 0
        nodes = h5["mesh/nodes"][()]
        polys = cells_of(h5["mesh/topology"][()], nodes)
        steps = sorted((k for k in h5.keys() if k.startswith("step_")),
                       key=lambda k: int(k.split("_")[1]))
        # The last cracked state (a broken specimen's last step has no stiffness across the
        # crack, so its fields are of the uncracked one); the last step if it never cracked.
        cracked_steps = [k for k in steps if float(h5[k].attrs["cracked"]) > 0]
        last = h5[cracked_steps[-1] if cracked_steps else steps[-1]]
        sf = [max(v, SF_FLOOR) for v in last["safety_factor"][()]]
        s3 = last["sigma_3_mpa"][()]
        enriched = last["enriched"][()]
        load = float(last.attrs["load_kn"])
        cracked = float(last.attrs["cracked"]) > 0
    crack = summary.get("crack_path_mm") or []
    flaw = summary["specimen"].get("flaw_mm") or []
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.6))
    panels = [(sf, "safety factor (Hoek–Brown)", "RdYlGn", LogNorm(vmin=SF_FLOOR,
                                                                  vmax=max(max(sf), 1.1))),
              (s3, "σ3 (MPa, compression +)", "coolwarm", None)]
    for ax, (values, label, cmap, norm) in zip(axes, panels):
        pc = PolyCollection(polys, array=values, cmap=cmap, norm=norm, edgecolors="0.4",
                            linewidths=0.2)
        ax.add_collection(pc)
        fig.colorbar(pc, ax=ax, shrink=0.8, label=label)
        ex = [(nodes[i][0] * 1e3, nodes[i][1] * 1e3) for i in range(len(enriched))
              if enriched[i] > 0]
        if ex:
            ax.plot([p[0] for p in ex], [p[1] for p in ex], "o", ms=2.5, color="k",
                    label="enriched nodes")
        if flaw:
            ax.plot([p[0] for p in flaw], [p[1] for p in flaw], "-", color="tab:blue", lw=3,
                    label="flaw")
        if crack:
            ax.plot([p[0] for p in crack], [p[1] for p in crack], "-", color="k", lw=2,
                    label="crack")
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.legend(loc="lower right", fontsize=7)
    sp = summary["specimen"]
    state = "broken" if summary.get("broken") else "not broken"
    fields = "cracked" if cracked else "uncracked"
    title = (f"{summary.get('title') or sp['test']}: {state}; fields at {load:g} kN "
             f"({fields}), final crack; {summary['crack_solver']['solver']}, "
             f"{summary['crack_solver']['n_cells']} cells")
    if summary.get("bts_mpa") is not None:
        title += f", BTS {summary['bts_mpa']:.2f} MPa"
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "specimen.png"), dpi=130)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
