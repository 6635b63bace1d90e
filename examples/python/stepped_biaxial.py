#!/usr/bin/env python3
"""A biaxial test stage by stage: look at the assembly between the stages.

Runs examples/quickstart.toml (reduced: 60 grains, 2 % of shear) one loading stage at a
time, prints what each stage reached, and draws the grains at the start of the shear and at
its end, coloured by their speed, into stepped_biaxial.png. The final result is the same,
bit for bit, as rubble.run's.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/stepped_biaxial.py [OUT]
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

import numpy as np  # noqa: E402

import rubble  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
out = sys.argv[1] if len(sys.argv) > 1 else "stepped_biaxial"
scene = rubble.Scene.load(
    os.path.join(HERE, "..", "quickstart.toml"),
    {"particles.count": 60, "stage[3].max_axial_strain_percent": 2, "output.plots": False},
)

sim = rubble.Simulation(scene)
snapshots = {}
while not sim.done:
    report = sim.step()
    last = sim.last_sample
    print(f"{report['name']:24s} {report['cycles']:7d} cycles  e = {last['void_ratio']:.3f}  "
          f"sigma_1 = {last['sigma_1'] / 1e6:6.3f} MPa  sigma_2 = {last['sigma_2'] / 1e6:6.3f} MPa"
          + ("" if report["reached"] else "  (stopped at max_cycles)"))
    if report["type"] in ("hydrostatic", "biaxial_shear"):
        snapshots[report["name"]] = sim.particles()  # before the shear, and after it

result = sim.finish(out=out, force=True)
print(f"phi_max = {result['summary']['stages'][-1]['max_friction_angle_deg']:.1f} deg; "
      f"files in {out}")

fig, axes = plt.subplots(1, len(snapshots), figsize=(5 * len(snapshots), 5))
for ax, (name, p) in zip(np.atleast_1d(axes), snapshots.items()):
    speed = np.linalg.norm(p["velocity"], axis=1)
    grains = PolyCollection(p["shape"], array=speed, cmap="viridis", edgecolor="k", lw=0.3)
    ax.add_collection(grains)
    ax.autoscale_view()
    ax.set_aspect("equal")
    ax.set_title(f"after {name}")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.colorbar(grains, ax=ax, label="speed (m/s)")
fig.tight_layout()
fig.savefig(os.path.join(out, "stepped_biaxial.png"), dpi=110)
