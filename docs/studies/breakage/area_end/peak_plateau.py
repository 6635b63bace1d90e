#!/usr/bin/python3
"""How well defined the strain at the peak of q is. For each biaxial run folder, from the
shear's deviatoric stress q: the peak and its strain on the 0.5 % averaged curve (as
summary.json's), the strain at the peak on a 2 % averaged curve, q at 10 % strain on the 2 %
curve over the peak, the mean of q from 10 % to the end over the peak, and the fluctuation of
the 0.5 % curve from 10 % to the end (standard deviation over mean). If q stops rising near
10 % and then fluctuates by several per cent, the strain at the peak is where the largest
fluctuation happens to be, anywhere on the plateau.

  peak_plateau.py OUT_PREFIX LABEL:RUN_DIR [LABEL:RUN_DIR ...]

Writes OUT_PREFIX.csv and OUT_PREFIX.md. Reads scripts/peak-window for the curves and the
averaging.
"""
import csv
import importlib.machinery
import importlib.util
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", "..", ".."))
WINDOW_PERCENT = 0.5  # summary.json's peak window (coupling/src/stage_runner.cc, kPeakWindow)
WIDE_PERCENT = 2.0    # a window wider than the fluctuations seen (0.5-2 % of strain)
PLATEAU_FROM = 10.0   # % axial strain: the paper's peak (Fig. 19; digest finding 6)


def _peak_window():
    path = os.path.join(ROOT, "scripts", "peak-window")
    loader = importlib.machinery.SourceFileLoader("peak_window", path)
    module = importlib.util.module_from_spec(importlib.util.spec_from_loader(loader.name, loader))
    loader.exec_module(module)
    return module


def plateau(folder, pw):
    e, s1, s2, _ = pw.shear_curves(folder)
    q = [a - b for a, b in zip(s1, s2)]
    q5 = pw.averaged(e, q, WINDOW_PERCENT)
    q20 = pw.averaged(e, q, WIDE_PERCENT)
    k5 = max(range(len(q5)), key=lambda i: q5[i])
    k20 = max(range(len(q20)), key=lambda i: q20[i])
    at10 = next(i for i in range(len(e)) if e[i] >= PLATEAU_FROM)
    tail = q5[at10:]
    mean = sum(tail) / len(tail)
    sd = (sum((v - mean) ** 2 for v in tail) / (len(tail) - 1)) ** 0.5
    return {"q_peak_mpa": q5[k5], "strain_at_peak_percent": e[k5],
            "strain_at_peak_2pc_percent": e[k20], "q10_over_peak": q20[at10] / q20[k20],
            "plateau_mean_over_peak": mean / q5[k5], "plateau_cv": sd / mean}


def main(argv):
    prefix, runs = argv[0], argv[1:]
    pw = _peak_window()
    rows = []
    for r in runs:
        label, folder = r.split(":", 1)
        rows.append({"run": label, **plateau(folder, pw)})
    with open(prefix + ".csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    head = ["run", "q peak (MPa)", "ε1 at peak (%)", "ε1 at peak, 2 % window (%)",
            "q(10 %) / peak, 2 % window", "mean q after 10 % / peak", "fluctuation after 10 %"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        lines.append(f"| {r['run']} | {r['q_peak_mpa']:.2f} | {r['strain_at_peak_percent']:.1f} | "
                     f"{r['strain_at_peak_2pc_percent']:.1f} | {r['q10_over_peak']:.2f} | "
                     f"{r['plateau_mean_over_peak']:.2f} | {100 * r['plateau_cv']:.0f} % |")
    with open(prefix + ".md", "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1:])
