"""What every rubble plot script shares: its command line (one run folder) and the run's
summary.json. The scripts live side by side, so `import plot_common` finds this module."""
import json
import os
import sys


def run_folder_and_summary(doc):
    """(folder, summary) from `script.py RUN_FOLDER`, or None after printing `doc` to stderr
    when the command line is wrong (the caller then returns 2)."""
    if len(sys.argv) != 2:
        print(doc, file=sys.stderr)
        return None
    folder = sys.argv[1]
    with open(os.path.join(folder, "summary.json")) as f:
        return folder, json.load(f)
