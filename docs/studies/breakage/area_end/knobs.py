#!/usr/bin/python3
"""The numerical knobs of a BE run halved and doubled at the area-constant hydrostatic end:
one table from the study.csv files that scripts/study-interval wrote for each setting.

  knobs.py OUT_DIR SERIES...   SERIES = label:knob:value:path/to/study.csv

Writes OUT_DIR/knobs.csv (one row per setting, with the change against the row whose label is
"base") and OUT_DIR/knobs.md (the same as a markdown table). Made for BE 2 MPa, seed 1194.
"""
import csv
import os
import sys

MEASURES = [("grains_broken", "grains broken", "{:.0f}"), ("events", "breakage events", "{:.0f}"),
            ("marsal_bg_percent", "Bg (%)", "{:.2f}"), ("q_peak_mpa", "q peak (MPa)", "{:.2f}"),
            ("phi_max_deg", "φmax (°)", "{:.1f}")]
TIMES = [("rounds_s", "in rounds (s)"), ("wall_time_s", "wall (s)")]


def main(argv):
    out, series = argv[0], argv[1:]
    rows = []
    for s in series:
        label, knob, value, path = s.split(":", 3)
        with open(path, newline="") as f:
            (row,) = list(csv.DictReader(f))  # one run per setting
        rows.append({"label": label, "knob": knob, "value": value,
                     **{k: float(row[k]) for k, _, _ in MEASURES},
                     **{k: float(row[k]) for k, _ in TIMES}})
    base = next(r for r in rows if r["label"] == "base")
    for r in rows:
        for k, _, _ in MEASURES:
            r[k + "_change"] = r[k] / base[k] - 1.0 if k != "phi_max_deg" else r[k] - base[k]
    fields = list(rows[0].keys())
    with open(os.path.join(out, "knobs.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    head = ["knob", "value"] + [t for _, t, _ in MEASURES] + [t for _, t in TIMES]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["knob"], r["value"]]
        for k, _, fmt in MEASURES:
            v = fmt.format(r[k])
            if r is not base:
                c = r[k + "_change"]
                v += f" ({c:+.1f}°)" if k == "phi_max_deg" else f" ({100 * c:+.0f} %)"
            cells.append(v)
        cells += [f"{r[k]:.0f}" for k, _ in TIMES]
        lines.append("| " + " | ".join(cells) + " |")
    with open(os.path.join(out, "knobs.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1:])
