"""One PyClaw run of the study's scenes, the finite-volume code on the study's error-against-time
axes (study.py, error-vs-time-*). Run by the Python of the study's own virtual environment, into
which study.py installs clawpack with pip; picgas never depends on it.

    python pyclaw_run.py SCENE CELLS OUT.npy [REPEATS]

SCENE is blastwave (Woodward-Colella, walls, t = 0.038) or sod (walls, x0 = 0.5, t = 0.2), ideal
gas gamma 1.4 on [0, 1], as picgas's scenes. The classic Clawpack solver: Roe's solver with the
entropy fix (riemann.euler_with_efix_1D, Fortran), the MC limiter, CFL 0.9 (at most 1). The time is
that of controller.run() alone (no start-up, no output), the best of REPEATS runs (default 3). The
cell densities go to OUT.npy and one line to stdout:

    pyclaw: scene=SCENE cells=N wall=SECONDS steps=STEPS
"""
import sys
import time

import numpy as np
from clawpack import pyclaw, riemann

SCENES = {
    # initial pressure p(x) with rho = 1 (blast wave) or the Sod states, and the final time
    "blastwave": (lambda x: (np.ones_like(x), np.where(x < 0.1, 1000.0, np.where(x < 0.9, 0.01, 100.0))), 0.038),
    "sod": (lambda x: (np.where(x < 0.5, 1.0, 0.125), np.where(x < 0.5, 1.0, 0.1)), 0.2),
}


def run(scene, n, gamma=1.4):
    init, tf = SCENES[scene]
    solver = pyclaw.ClawSolver1D(riemann.euler_with_efix_1D)
    solver.kernel_language = "Fortran"
    solver.limiters = pyclaw.limiters.tvd.MC
    solver.bc_lower[0] = solver.bc_upper[0] = pyclaw.BC.wall
    solver.cfl_desired, solver.cfl_max = 0.9, 1.0
    solver.max_steps = 10**9  # Clawpack's default of 10000 stops the blast wave at 6400 cells short of tf
    domain = pyclaw.Domain([pyclaw.Dimension(0.0, 1.0, n, name="x")])
    state = pyclaw.State(domain, 3)
    state.problem_data.update(gamma=gamma, gamma1=gamma - 1.0, efix=True)
    rho, p = init(state.grid.x.centers)
    state.q[0, :], state.q[1, :], state.q[2, :] = rho, 0.0, p / (gamma - 1.0)
    claw = pyclaw.Controller()
    claw.tfinal, claw.solution, claw.solver = tf, pyclaw.Solution(state, domain), solver
    claw.output_format, claw.keep_copy, claw.num_output_times, claw.verbosity = None, False, 1, 0
    t0 = time.perf_counter()
    claw.run()
    wall = time.perf_counter() - t0
    if abs(claw.solution.t - tf) > 1e-12 * tf:
        sys.exit("pyclaw_run.py: %s at %d cells stopped at t = %g, not %g" % (scene, n, claw.solution.t, tf))
    return claw.solution.state.q[0, :].copy(), wall, solver.status.get("numsteps", -1)


def main(argv):
    if len(argv) not in (3, 4) or argv[0] not in SCENES:
        sys.exit("usage: pyclaw_run.py blastwave|sod CELLS OUT.npy [REPEATS]")
    scene, n, out = argv[0], int(argv[1]), argv[2]
    best = min((run(scene, n) for _ in range(int(argv[3]) if len(argv) == 4 else 3)), key=lambda r: r[1])
    np.save(out, best[0])
    print("pyclaw: scene=%s cells=%d wall=%.6g steps=%d" % (scene, n, best[1], best[2]), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
