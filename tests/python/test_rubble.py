"""The Python module (issue 15): scenes, errors, runs against the CLI, the crack solver."""

import json
import math
import os
import subprocess
import threading

import numpy as np
import pytest

import rubble

SOURCE = os.environ["RUBBLE_SOURCE_DIR"]
RUBBLE_EXE = os.environ["RUBBLE_EXE"]
QUICKSTART = os.path.join(SOURCE, "examples", "quickstart.toml")
# A small quickstart (as tests/cli does): 40 particles, 1 % of shear, no plots.
SMALL = {
    "particles.count": 40,
    "stage[3].max_axial_strain_percent": 1,
    "output.plots": False,
}
SMALL_SET = ["particles.count=40", "stage[3].max_axial_strain_percent=1", "output.plots=false"]


def test_scene_loads_with_overrides():
    scene = rubble.Scene.load(QUICKSTART)
    assert scene.path == QUICKSTART
    assert scene.title.startswith("Quick start")
    assert len(scene.stages) == 4  # the four [[stage]] tables of the file
    assert scene.has_breakage and scene.crack_solver == "xfem"
    seven = rubble.Scene.load(QUICKSTART, {"seed": 7, "dem.engine": "box2d"})
    assert seven.seed == 7 and seven.dem_engine == "box2d"
    assert seven.overrides == ["seed=7", "dem.engine=box2d"]
    seven.check()


def test_bad_key_raises_with_file_line_column(tmp_path):
    text = open(QUICKSTART).read()
    marker = "[dem]\n"
    text = text.replace(marker, marker + "  not_a_key = 1\n", 1)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    before = text[: text.index("not_a_key")]
    line = before.count("\n") + 1
    column = len(before) - before.rfind("\n")
    with pytest.raises(rubble.Error) as e:
        rubble.Scene.load(str(path))
    assert f"{path}:{line}:{column}" in str(e.value)
    assert "not_a_key" in str(e.value)
    assert e.value.where.startswith(f"{path}:{line}:{column}")
    with pytest.raises(rubble.Error) as e:
        rubble.Scene.load(QUICKSTART, ["dem.no_such_key=3"])
    assert "--set dem.no_such_key=3" in str(e.value)


def strip_wall_times(j):
    """summary.json without the wall-clock times and the peak memory of the process (a
    Python process holds more than the CLI's), which differ between any two runs."""
    if isinstance(j, dict):
        return {
            k: strip_wall_times(v)
            for k, v in j.items()
            if "wall" not in k and "seconds" not in k and k != "peak_rss_mb"
        }
    if isinstance(j, list):
        return [strip_wall_times(v) for v in j]
    return j


def test_small_run_summary_equals_the_cli(tmp_path):
    cli_out = tmp_path / "cli"
    cmd = [RUBBLE_EXE, "run", QUICKSTART, "--out", str(cli_out)]
    for s in SMALL_SET:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, capture_output=True)
    cli = json.load(open(cli_out / "summary.json"))

    scene = rubble.Scene.load(QUICKSTART, SMALL_SET)
    py_out = tmp_path / "py"
    result = rubble.run(scene, out=str(py_out))
    assert result["out"] == str(py_out)
    assert json.load(open(py_out / "summary.json")) == result["summary"]
    assert strip_wall_times(result["summary"]) == strip_wall_times(cli)
    # The curves are the samples of curves.csv: one row per sample, stages in order.
    curves = result["curves"]
    n = len(curves["axial_strain"])
    assert n > 0 and all(len(v) == n for v in curves.values())
    assert np.all(np.diff(curves["stage"]) >= 0)
    assert np.all(np.diff(curves["cycle"]) >= 0)
    assert set(np.unique(curves["stage"])) == set(range(len(scene.stages)))


def test_run_releases_the_gil_and_reports_progress():
    scene = rubble.Scene.load(QUICKSTART, SMALL)
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(1)
            stop.wait(0.01)

    seen = []
    t = threading.Thread(target=count)
    t.start()
    try:
        result = rubble.run(scene, progress=seen.append)
    finally:
        stop.set()
        t.join()
    assert result["out"] is None  # a temporary folder, removed
    assert result["summary"]["title"] == scene.title
    # A Python thread ran while the run held no GIL (ticks every 10 ms of a run of seconds).
    assert len(ticks) > 10
    assert all(0.0 <= p["fraction"] <= 1.0 for p in seen)


def test_stepped_simulation_reaches_the_state_of_a_run(tmp_path):
    scene = rubble.Scene.load(QUICKSTART, SMALL)
    whole = rubble.run(scene, out=str(tmp_path / "whole"))

    sim = rubble.Simulation(scene)
    assert sim.n_stages == len(scene.stages) and sim.next_stage == 0 and not sim.done
    assert sim.last_sample is None
    names = []
    while not sim.done:
        k = sim.next_stage
        report = sim.step()
        names.append(report["name"])
        assert sim.next_stage == k + 1
        assert report["wall_seconds"] > 0.0  # the stage's wall time
        if report["type"] == "hydrostatic" and report["reached"]:
            # It ended on a constant area (the default criterion, 5e-5): the creep it ended on.
            assert 0.0 < report["area_rate_inertial_number_end"] < 5e-5
        else:
            assert report["area_rate_inertial_number_end"] == 0.0
        # Between the stages the assembly is readable, and it is the one the samples measure.
        p = sim.particles()
        last = sim.last_sample
        assert last["stage"] == k
        assert len(p["id"]) == last["n_particles"] == len(p["shape"])
        assert np.all(np.isfinite(p["position"])) and np.all(np.isfinite(p["velocity"]))
        assert p["position"].shape == (len(p["id"]), 2)
        # Each centroid lies inside its own polygon's bounding box.
        for c, shape in zip(p["position"], p["shape"]):
            assert np.all(c >= shape.min(axis=0)) and np.all(c <= shape.max(axis=0))
        assert len(sim.curves()["cycle"]) > 0
    assert names == scene.stages
    stepped = sim.finish(out=str(tmp_path / "stepped"))
    assert strip_wall_times(stepped["summary"]) == strip_wall_times(whole["summary"])
    for key, column in whole["curves"].items():
        assert np.array_equal(stepped["curves"][key], column), key
    with pytest.raises(rubble.Error):
        sim.step()  # finished


def test_stepped_simulation_refuses_calls_out_of_order():
    sim = rubble.Simulation(rubble.Scene.load(QUICKSTART, SMALL))
    with pytest.raises(rubble.Error, match="still to run"):
        sim.finish()
    specimen = os.path.join(SOURCE, "examples", "brazilian", "sandstone.toml")
    with pytest.raises(rubble.Error, match="specimen"):
        rubble.Simulation(rubble.Scene.load(specimen))


INTERRUPTED_RUN = """
import os, sys, rubble
scene = rubble.Scene.load(sys.argv[1])
out = sys.argv[2]
print("started", flush=True)
try:
    rubble.run(scene, out=out)
    print("finished")
except KeyboardInterrupt:
    print("interrupted", flush=True)
"""


def test_ctrl_c_interrupts_a_run_and_writes_nothing(tmp_path):
    import signal
    import time

    out = tmp_path / "run"
    env = dict(os.environ)
    child = subprocess.Popen(
        ["/usr/bin/python3", "-c", INTERRUPTED_RUN, QUICKSTART, str(out)],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    assert child.stdout.readline().strip() == "started"
    time.sleep(1.0)  # inside the run: the quickstart takes far longer
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    rest, _ = child.communicate(timeout=60)
    # The run polls for Ctrl-C every 0.2 s: it stops within seconds, not at the run's end.
    assert time.monotonic() - sent < 10.0
    assert rest.strip() == "interrupted"
    assert child.returncode == 0
    assert not out.exists()
    assert os.listdir(tmp_path) == [], "nothing half-written is left beside the output"


def disk(diameter, sides, centre=(0.0, 0.0)):
    a = 2 * math.pi * (np.arange(sides) + 0.5) / sides
    return np.column_stack(
        [centre[0] + 0.5 * diameter * np.cos(a), centre[1] + 0.5 * diameter * np.sin(a)]
    )


def polygon_area(p):
    x, y = p[:, 0], p[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def test_crack_solver_breaks_a_disk_under_a_diametral_load():
    diameter, thickness = 0.05, 1.0  # m
    rock = rubble.Material(ucs=150e6, hoek_brown_mi=25)
    # Brazilian: sigma_t = 2 P / (pi D t); the Hoek-Brown tensile strength is ucs / m_i.
    sigma_t = rock.ucs / rock.hoek_brown_mi
    p_fail = sigma_t * math.pi * diameter * thickness / 2
    centre = (0.3, -0.1)  # any frame: the solver works in the particle's own
    shape = disk(diameter, 20, centre)
    top, bottom = shape[:, 1].max(), shape[:, 1].min()
    contact = diameter / 10  # m, the loaded arc's length
    solver = rubble.CrackSolver()
    assert solver.name == "xfem"

    def load(p):
        return [((centre[0], top), (0.0, -p), contact), ((centre[0], bottom), (0.0, p), contact)]

    assert solver.analyse(shape, load(0.1 * p_fail), rock, thickness)["outcome"] == "no_crack"
    # Above the failure load (x1.5: past the Brazilian estimate, below the load at which
    # the contacts crush in shear): a tensile crack starts at the centre, where the
    # horizontal tension peaks, and splits the disk from one contact to the other.
    r = solver.analyse(shape, load(1.5 * p_fail), rock, thickness)
    assert r["outcome"] == "broken"
    assert r["start"] == "tensile"
    cell = diameter / 8  # m, about a cell of the ~120-cell mesh: the start is a cell centroid
    assert np.linalg.norm(r["start_point"] - centre) < cell
    path = r["path"]
    assert path.shape[1] == 2 and len(path) >= 2
    ends = sorted([path[0], path[-1]], key=lambda q: q[1])
    assert np.linalg.norm(ends[0] - (centre[0], bottom)) < cell
    assert np.linalg.norm(ends[1] - (centre[0], top)) < cell
    assert len(r["pieces"]) == 2
    # Tolerance: the split's round-off, relative to the area.
    area = polygon_area(shape)
    assert abs(sum(polygon_area(p) for p in r["pieces"]) - area) < 1e-9 * area


def test_crack_solver_fields_balance_the_loads():
    shape = disk(0.05, 16)
    p = 1e5
    loads = [((0.0, shape[:, 1].max()), (0.0, -p), 0.005), ((0.0, shape[:, 1].min()), (0.0, p), 0.005)]
    f = rubble.CrackSolver().fields(shape, loads, probes=np.array([[0.0, 0.0]]))
    n_cells = len(f["cells"])
    assert f["cell_stress"].shape == (n_cells, 3) and len(f["cell_safety"]) == n_cells
    # Balanced loads: the supports carry nothing (tolerance: solver round-off relative to P).
    assert np.linalg.norm(f["reaction_force"]) < 1e-6 * p
    # The disk's centre is in horizontal tension and vertical compression (Brazilian test).
    sxx, syy, _ = f["probe_stress"][0]
    assert sxx > 0 > syy


def test_docstrings():
    for f in (rubble.run, rubble.Scene.load, rubble.CrackSolver.analyse, rubble.CrackSolver.fields):
        assert len(f.__doc__) > 200


def test_hoek_brown_safety_is_one_at_the_uniaxial_strengths():
    # Hoek-Brown (a = 0.5, s = 1): uniaxial compression fails at sigma_ci, uniaxial tension
    # at sigma_ci / m_i; SF scales as 1 / stress along a uniaxial path of tension.
    rock = rubble.Material(ucs=100e6, hoek_brown_mi=10)
    sigma_t = rock.ucs / rock.hoek_brown_mi
    stress = np.array([[-rock.ucs, 0, 0], [0, -rock.ucs, 0], [sigma_t, 0, 0], [0.5 * sigma_t, 0, 0]])
    sf = rock.hoek_brown_safety(stress)
    assert sf == pytest.approx([1.0, 1.0, 1.0, 2.0], rel=1e-12)
    # Rotating the stress state does not change it: pure shear tau is (tau, -tau) at 45 deg.
    tau = 20e6
    assert rock.hoek_brown_safety([[0, 0, tau]])[0] == pytest.approx(
        rock.hoek_brown_safety([[tau, -tau, 0]])[0], rel=1e-12)
    with pytest.raises(rubble.Error):
        rock.hoek_brown_safety([[1.0, 2.0]])
    assert rubble.Scene.load(QUICKSTART).stage_types == [
        "isotropic_compaction", "relax", "hydrostatic", "biaxial_shear"]


def test_the_stepped_example_runs(tmp_path):
    example = os.path.join(SOURCE, "examples", "python", "stepped_biaxial.py")
    out = tmp_path / "out"
    r = subprocess.run(["/usr/bin/python3", example, str(out)], capture_output=True, text=True,
                       env=dict(os.environ), timeout=300)
    assert r.returncode == 0, r.stderr
    assert "phi_max" in r.stdout
    assert (out / "summary.json").exists() and (out / "stepped_biaxial.png").stat().st_size > 0


def test_a_chip_crack_is_dropped_and_counted():
    # A crack whose two ends lie on the same face (a chip) cannot be split along the line
    # through its ends (it runs along the face): the particle keeps its history, and the
    # analysis says so. A crack from face to opposite face breaks the particle.
    side = 0.05
    square = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * (side / 2)
    loads = [((0.0, side / 2), (0.0, -1e3)), ((0.0, -side / 2), (0.0, 1e3))]
    solver = rubble.CrackSolver()
    chip = np.array([[-0.01, -side / 2], [0.0, -side / 2 + 0.01], [0.01, -side / 2]])
    r = solver.analyse(square, loads, history=chip)
    assert r["outcome"] == "no_crack" and r["chip_dropped"]
    through = np.array([[0.0, -side / 2], [0.001, 0.0], [0.0, side / 2]])
    r = solver.analyse(square, loads, history=through)
    assert r["outcome"] == "broken" and not r["chip_dropped"]
    assert sum(polygon_area(p) for p in r["pieces"]) == pytest.approx(side * side, rel=1e-12)
