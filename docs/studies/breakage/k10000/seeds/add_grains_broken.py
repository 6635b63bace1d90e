#!/usr/bin/python3
"""Adds a grains_broken column (original grains that broke) to a matrix's study.csv, from its
run folders: the grains generated less the final particles that are not fragments (the
`fragment` column of particles_final.csv), for runs made before summary.json had
`grains_broken`; BD rows get 0.

    add_grains_broken.py STUDY.csv RUNS_DIR OUT.csv
"""
import csv
import json
import os
import sys


def grains_broken(run):
    summary = json.load(open(os.path.join(run, "summary.json")))
    if "grains_broken" in summary:
        return summary["grains_broken"]
    whole = set()
    with open(os.path.join(run, "particles_final.csv")) as f:
        for r in csv.DictReader(f):
            if r["fragment"] == "0":
                whole.add(r["particle"])
    return summary["particles"]["count"] - len(whole)


def main(study, runs, out):
    rows = list(csv.DictReader(open(study)))
    for r in rows:
        p = float(r["pressure_mpa"])
        name = f"{r['group'].lower()}_{p:g}mpa"
        r["grains_broken"] = grains_broken(os.path.join(runs, name)) if r["group"] == "BE" else 0
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    main(*sys.argv[1:4])
