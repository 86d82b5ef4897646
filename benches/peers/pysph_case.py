"""Run one of PySPH's own shipped examples and print one JSON line:
particles, steps, wall seconds of the run, particle-steps per second and,
for Poiseuille, the steady L∞ error of u against the exact parabola as a
fraction of its peak.

  python pysph_case.py poiseuille ACROSS    # to steady state (t = 100 = L²/ν)
  python pysph_case.py taylor-green NX STEPS

The Poiseuille example hard-codes its spacing (dx = 1/60) as module globals;
they are set here before the application is built, nothing else is changed.
Run it under the virtual environment that benches/peers/compare.sh makes.
"""
import json
import os
import sys
import tempfile
import time

import numpy as np

# OpenMP over both cores (PYSPH_OPENMP=0 for the serial build).
OPENMP = os.environ.get("PYSPH_OPENMP", "1") != "0"


def run_app(app, argv):
    """Run the application; return the seconds spent in the solver's stepping
    loop (Solver.solve), so set-up and code generation are not counted."""
    from pysph.solver.solver import Solver

    spent = []
    solve = Solver.solve

    def timed(self, *a, **k):
        t0 = time.perf_counter()
        r = solve(self, *a, **k)
        spent.append(time.perf_counter() - t0)
        return r

    Solver.solve = timed
    try:
        app.run(argv + (["--openmp"] if OPENMP else []))
    finally:
        Solver.solve = solve
    return sum(spent)


def poiseuille(across):
    import pysph.examples.poiseuille as ex
    from pysph.solver.utils import load

    ex.dx = 1.0 / across
    ex.ghost_extent = 5 * ex.dx
    ex.h0 = ex.hdx * ex.dx
    out = tempfile.mkdtemp(prefix="pysph-poiseuille-")
    app = ex.PoiseuilleFlow(fname="poiseuille")
    secs = run_app(app, ["-d", out, "--pfreq", "100000000", "-q"])
    data = load(app.output_files[-1])
    fluid = data["arrays"]["fluid"]
    steps = int(data["solver_data"]["count"])
    n = sum(len(a.x) for a in data["arrays"].values())
    y, u = fluid.y, fluid.u
    ue = 0.5 * app.fx / app.nu * y * (app.Ly - y)
    peak = 0.5 * app.fx / app.nu * (app.Ly / 2) ** 2
    err = float(np.max(np.abs(u - ue)) / peak)
    return dict(case="poiseuille", across=across, particles=n, steps=steps,
                seconds=secs, error=err)


def taylor_green(nx, steps):
    import pysph.examples.taylor_green as ex
    from pysph.solver.utils import load

    out = tempfile.mkdtemp(prefix="pysph-tg-")
    app = ex.TaylorGreen(fname="taylor_green")
    # The example's time step follows from nx (acoustic limit with c0 = 10 U,
    # or viscous); run `steps` of it.
    argv = ["--scheme", "wcsph", "--kernel", "CubicSpline", "--nx", str(nx),
            "-d", out, "--pfreq", "100000000", "-q"]
    h = 1.0 / nx
    c0 = 10.0  # the example's c0 = 10 U with U = 1
    dt = min(0.25 * h / (c0 + 1.0), 0.125 * h * h * 100.0)
    argv += ["--tf", repr(dt * steps)]
    secs = run_app(app, argv)
    data = load(app.output_files[-1])
    done = int(data["solver_data"]["count"])
    n = sum(len(a.x) for a in data["arrays"].values())
    return dict(case="taylor-green", nx=nx, particles=n, steps=done,
                seconds=secs, error=None)


def main():
    os.environ.setdefault("OMP_NUM_THREADS", "2")
    kind = sys.argv[1]
    if kind == "poiseuille":
        r = poiseuille(int(sys.argv[2]))
    elif kind == "taylor-green":
        r = taylor_green(int(sys.argv[2]), int(sys.argv[3]))
    else:
        sys.exit(f"unknown case {kind!r}: poiseuille or taylor-green")
    r["particle_steps_per_second"] = r["particles"] * r["steps"] / r["seconds"]
    print(json.dumps(r))


if __name__ == "__main__":
    main()
