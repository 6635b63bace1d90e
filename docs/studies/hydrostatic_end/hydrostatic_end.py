#!/usr/bin/python3
"""The end of the hydrostatic stage against its criterion: for BD runs of the same scene that
differ in the hydrostatic stage's end (area_rate_inertial_number, or 0 for a static state),
writes hydrostatic_end.csv (one row per run: the stage's cycles, e when the pressure was
first within tolerance and at the start of shear, the shear's results, the run's wall time
and DEM cycles) and hydrostatic_end.png (the void ratio through the hydrostatic stage, and
the volumetric strain against the axial strain in shear).

Usage:
  docs/studies/hydrostatic_end/hydrostatic_end.py --out DIR LABEL=RUN_FOLDER...
A run folder is what `rubble run SCENE --out RUN_FOLDER` writes (summary.json, curves.csv).
"""
import argparse
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FIELDS = ["label", "hydrostatic_cycles", "e_at_pressure", "e_shear_start", "q_peak_mpa",
          "phi_max_deg", "strain_at_peak_percent", "residual_over_peak",
          "max_contraction_percent", "final_volumetric_strain_percent", "dilation_percent",
          "dem_cycles", "wall_s"]


def stage_rows(folder, prefix):
    with open(os.path.join(folder, "curves.csv")) as f:
        return [r for r in csv.DictReader(f) if r["stage"].startswith(prefix)]


def one(label, folder, tolerance=0.01):
    with open(os.path.join(folder, "summary.json")) as f:
        s = json.load(f)
    hydro = next(st for st in s["stages"] if st["name"].startswith("hydrostatic"))
    shear = next(st for st in s["stages"] if st["name"].startswith("biaxial_shear"))
    rows = stage_rows(folder, "hydrostatic")
    p = float(rows[-1]["sigma_1_mpa"])  # within tolerance of the target at the end
    e_at_p = next(float(r["void_ratio"]) for r in rows
                  if max(abs(float(r["sigma_1_mpa"]) - p), abs(float(r["sigma_2_mpa"]) - p))
                  < tolerance * p)
    peak = shear["peak_deviatoric_stress_mpa"]
    return {
        "label": label, "hydrostatic_cycles": hydro["cycles"], "e_at_pressure": round(e_at_p, 4),
        "e_shear_start": round(shear["void_ratio_start"], 4), "q_peak_mpa": round(peak, 3),
        "phi_max_deg": round(shear["max_friction_angle_deg"], 2),
        "strain_at_peak_percent": round(shear["axial_strain_at_peak_percent"], 2),
        "residual_over_peak": round(shear["residual_deviatoric_stress_mpa"] / peak, 3),
        "max_contraction_percent": round(shear["max_contraction_percent"], 3),
        "final_volumetric_strain_percent": round(shear["final_volumetric_strain_percent"], 3),
        "dilation_percent": round(shear["max_contraction_percent"]
                                  - shear["final_volumetric_strain_percent"], 3),
        "dem_cycles": s["dem_cycles"], "wall_s": round(s["wall_time_s"], 1)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("runs", nargs="+", help="LABEL=RUN_FOLDER")
    a = ap.parse_args()
    runs = [r.split("=", 1) for r in a.runs]
    os.makedirs(a.out, exist_ok=True)
    rows = [one(label, folder) for label, folder in runs]
    with open(os.path.join(a.out, "hydrostatic_end.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for label, folder in runs:
        h = stage_rows(folder, "hydrostatic")
        c0 = int(h[0]["cycle"])
        line, = ax1.plot([(int(r["cycle"]) - c0) / 1e3 for r in h],
                         [float(r["void_ratio"]) for r in h], lw=0.8, label=label)
        ax1.plot([(int(h[-1]["cycle"]) - c0) / 1e3], [float(h[-1]["void_ratio"])], "o",
                 color=line.get_color())
        sh = stage_rows(folder, "biaxial_shear")
        ax2.plot([float(r["axial_strain_percent"]) for r in sh],
                 [float(r["volumetric_strain_percent"]) for r in sh], lw=0.8,
                 color=line.get_color(), label=label)
    ax1.set_xlabel("DEM cycles of the hydrostatic stage (thousands)")
    ax1.set_ylabel("void ratio e")
    ax1.set_ylim(0.26, 0.36)
    ax1.axhspan(0.28, 0.32, color="0.9", zorder=0, label="e = 0.30 +- 0.02 (paper)")
    ax1.set_title("hydrostatic stage (dot: its end)")
    ax1.legend(fontsize=7)
    ax2.set_xlabel("axial strain (%)")
    ax2.set_ylabel("volumetric strain (%), contraction positive")
    ax2.axhline(0.0, color="0.5", lw=0.5)
    ax2.invert_yaxis()
    ax2.set_title("biaxial shear")
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "hydrostatic_end.png"), dpi=120)


if __name__ == "__main__":
    main()
