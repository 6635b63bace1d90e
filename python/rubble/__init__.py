"""rubble: DEM-XFEM breakage of angular rock particles in 2D, from Python.

    import rubble
    scene = rubble.Scene.load("examples/quickstart.toml", {"seed": 7})
    result = rubble.run(scene, out="runs/quickstart")
    result["summary"]["dem"]             # summary.json as a dict
    result["curves"]["axial_strain"]     # the stage samples as numpy arrays

    solver = rubble.CrackSolver()        # the crack solver on its own
    r = solver.analyse(polygon, [((0, 0.02), (0, -8e5)), ((0, -0.02), (0, 8e5))])
    r["outcome"], r["path"], r["pieces"]

    sim = rubble.Simulation(scene)       # stage by stage
    while not sim.done:
        sim.step()
        sim.particles()["position"], sim.last_sample["void_ratio"]
    result = sim.finish(out="runs/stepped")

Errors in scenes raise rubble.Error, whose message starts with file:line:column (or
"--set key=value" for an override). See help(rubble.run), help(rubble.Scene.load),
help(rubble.CrackSolver.analyse).
"""

from ._rubble import (  # noqa: F401
    CrackSolver,
    Error,
    Material,
    Scene,
    Simulation,
    __version__,
    box2d_version,
    crack_solvers,
    deal_ii_version,
    dem_engines,
    plots_dir,
    run,
)

__all__ = [
    "CrackSolver",
    "Error",
    "Material",
    "Scene",
    "Simulation",
    "box2d_version",
    "crack_solvers",
    "deal_ii_version",
    "dem_engines",
    "plots_dir",
    "run",
]
