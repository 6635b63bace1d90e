#!/usr/bin/env python3
"""A small study from Python: the load that breaks a rock disk, against the mesh size.

Bisects the diametral load P at which rubble's XFEM crack solver breaks a 50 mm disk, for
several crack.target_elements, and compares it with the Brazilian estimate
P = sigma_t pi D t / 2 (sigma_t = ucs / m_i, the Hoek-Brown tensile strength).
The outcome need not be monotonic in P (a crack may start and stop, or the contacts may fail
in shear first), so the bisection finds a breaking load inside the bracket, not necessarily
the smallest one.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/disk_failure_load.py
"""

import math

import numpy as np

import rubble

DIAMETER, THICKNESS, SIDES = 0.05, 1.0, 20  # m, m, polygon sides
ROCK = rubble.Material(name="granite", ucs=150e6, hoek_brown_mi=25)
P_BRAZILIAN = ROCK.ucs / ROCK.hoek_brown_mi * math.pi * DIAMETER * THICKNESS / 2  # N

angles = 2 * math.pi * (np.arange(SIDES) + 0.5) / SIDES
disk = 0.5 * DIAMETER * np.column_stack([np.cos(angles), np.sin(angles)])
top, bottom = disk[:, 1].max(), disk[:, 1].min()


def breaks(solver, p):
    loads = [((0.0, top), (0.0, -p), DIAMETER / 10), ((0.0, bottom), (0.0, p), DIAMETER / 10)]
    return solver.analyse(disk, loads, ROCK, THICKNESS)["outcome"] == "broken"


print(f"Brazilian estimate: P = {P_BRAZILIAN / 1e3:.1f} kN")
print("target_elements  failure load (kN)  / estimate")
for n in (60, 120, 240, 480):
    solver = rubble.CrackSolver(target_elements=n)
    lo, hi = 0.1 * P_BRAZILIAN, 2 * P_BRAZILIAN  # brackets: no crack below, broken above
    if breaks(solver, lo) or not breaks(solver, hi):
        print(f"{n:15d}  not bracketed by [{lo / 1e3:.0f}, {hi / 1e3:.0f}] kN")
        continue
    while hi - lo > 1e-3 * P_BRAZILIAN:  # bisect to 0.1 % of the estimate
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if breaks(solver, mid) else (mid, hi)
    print(f"{n:15d}  {hi / 1e3:17.1f}  {hi / P_BRAZILIAN:10.3f}")
