"""The hard scenes of issue 3 (toro1-5, leblanc, noh, sedov, examples/mach1000.opts) on 1 and 2
MPI ranks, and the failed-run path.

Each case runs with its scene's cells (leblanc 400 instead of 900, sedov 200 instead of 400) and
20 particles per cell. On both rank counts:

- the run lands exactly on the final time with status "complete";
- no NaN, no negative density, energy or pressure (grid and particles, conftest.assert_physical);
- balance: mass_rel_change exactly 0 between walls (sedov), else |residual| < 1e-12 for mass
  and energy (summary and HDF5 attributes; measured at most 1e-16 and 1e-13);
- 1 and 2 ranks take the same steps and retries and give the same grid fields to 1e-9 of each
  field's largest magnitude, and the same particle multisets (sorted fields). Measured
  differences: 5e-13 at most (leblanc's u, a stiff case with 3 retried steps), 7e-14 for the
  others -- except toro5, where they are 2 to 5 % and the step counts differ (347 against 369 on
  2 ranks, 400 on 3; with examples/toro5.opts 343 against 375). That is a bug, not round-off:
  the time step bound of src/schemes/pic/euler.c adds the signal speed 2 (nu c + mu |D|) of the viscosity
  whenever D < 0, however small. After two steps the uniform inflow state (u = -19.6, c = 37.4)
  has a velocity jump D = -3.55e-15 at cell 100, the first cell of rank 1 (round-off of the
  deposit summed across the rank boundary; D = 0 there on 1 rank, and the cell's w is 6.6e-14
  on 2 ranks, 0 on 1): that switches on 2 nu c = c and the step drops from
  0.5 h/(|u| + c) = 4.385e-5 to 0.5 h/(|u| + 2c) = 2.647e-5. Reproduce with
    build/bin/picgas -pic_scene toro5 -pic_ppc 20 -pic_ts_max_steps 4 -pic_ts_adapt_monitor
  and the same under mpirun -n 2 (line "step 1 accepted": dt=4.385e-05 against 2.647e-05), or
  examples/toro5.opts on 1 and 2 ranks (steps=343 against 375).
  Since then the bound counts a cell as compressed only where D < -PIC_COMPRESSION_EPS (|u| + c)
  (first 1e-10, 1e-14 since test_low_mach_uniform_flow_stays_uniform; here D/(|u| + c) is -6e-17), and
  test_ranks_agree[toro5] checks it.

Failed runs: Noh's problem without artificial viscosity (-pic_visc_linear 0
-pic_visc_quadratic 0, 100 cells x 20) makes the wall cell's energy negative from step 16 on,
and each such step needs two halvings (-pic_ts_adapt_monitor: "step 16 rejected: negative
internal energy in cell 0" twice); with -pic_ts_max_reject 1 the run stops there. LeBlanc's
tube needs two halvings in its very first step (100 cells: cell 33), so -pic_ts_max_reject 0
stops it at step 0.
"""
import re

import numpy as np
import pytest

from picgas.io import read_output

from conftest import (EXAMPLES_DIR, assert_physical, assert_runs_agree, balance_residuals, load, relmax, run,
                      run_and_load, runs_on_ranks, slow_except)

TOL = 1e-9

CASES = {
    # name: (options, final time, closed domain)
    "toro1": (["-pic_scene", "toro1"], 0.2, False),
    "toro2": (["-pic_scene", "toro2"], 0.15, False),
    "toro3": (["-pic_scene", "toro3"], 0.012, False),
    "toro4": (["-pic_scene", "toro4"], 0.035, False),
    "toro5": (["-pic_scene", "toro5"], 0.012, False),
    "leblanc": (["-pic_scene", "leblanc", "-pic_da_grid_x", 400], 6.0, False),
    "noh": (["-pic_scene", "noh"], 0.6, False),
    "sedov": (["-pic_scene", "sedov", "-pic_da_grid_x", 200], 0.5, True),
    "mach1000": (["-options_file", EXAMPLES_DIR / "mach1000.opts"], 4.2e-4, False),
}
PPC = 20


_RUNS = {}


def case_runs(name, tmp_path_factory):
    """{ranks: (summary, Output)} of a case on 1 and 2 ranks, run once per session."""
    if name not in _RUNS:
        args = list(CASES[name][0]) + ["-pic_ppc", PPC]
        _RUNS[name] = runs_on_ranks(args, tmp_path_factory.mktemp(name), (1, 2))
    return _RUNS[name]


@pytest.fixture(scope="module", params=slow_except(list(CASES), "mach1000"))
def case(request, tmp_path_factory):
    return request.param, case_runs(request.param, tmp_path_factory)


def test_final_time(case):
    name, runs = case
    for r, (s, out) in runs.items():
        assert s["ranks"] == r and out.attrs["ranks"] == r
        assert s["time"] == CASES[name][1] and out.attrs["time"] == CASES[name][1], (r, s["time"])
        assert out.attrs["status"] == "complete"


def test_physical(case):
    _, runs = case
    for s, out in runs.values():
        assert_physical(out)


def test_balance(case):
    name, runs = case
    for r, (s, out) in runs.items():
        mres, eres = balance_residuals(out.attrs)
        assert abs(mres) < 1e-12 and abs(eres) < 1e-12, (r, mres, eres)
        assert abs(s["energy_rel_change"]) < 1e-12, (r, s)
        if CASES[name][2]:
            assert s["mass_rel_change"] == 0.0
            assert out.attrs["mass_in"] == 0.0 and out.attrs["energy_in"] == 0.0
        else:
            assert abs(s["mass_rel_change"]) < 1e-12
            assert "mass_in" in s and "energy_in" in s


@pytest.mark.slow
def test_ranks_agree(case):
    """The same steps and retries, the grid fields to TOL of their largest magnitude, the same
    particle multisets (sorted fields)."""
    _, runs = case
    assert_runs_agree(runs, TOL, particles=("sorted",))


@pytest.mark.slow
def test_leblanc_retries_in_parallel(tmp_path_factory):
    """The stiff case does retry steps (3 at 400 x 20, the same on 2 ranks), so the agreement
    above covers the retry path."""
    runs = case_runs("leblanc", tmp_path_factory)
    assert runs[1][0]["retries"] > 0 and runs[2][0]["retries"] == runs[1][0]["retries"]


# --- failed runs -----------------------------------------------------------------------------

# Noh without viscosity fails with the paper's rules of the individual scheme (a cell's energy goes
# negative); the default rules (issue 15) get through it, so the failing run names the paper's
NOH_NO_VISC = ["-pic_scene", "noh", "-pic_da_grid_x", 100, "-pic_ppc", 20, "-pic_visc_linear", 0, "-pic_visc_quadratic", 0,
               "-pic_density_update", "exp", "-pic_pressure_average", "mass", "-pic_energy_exchange", "mass"]


def error_lines(res):
    return [ln for ln in res.stderr.splitlines() if ln.startswith("picgas: error:")]


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_failed_run_writes_last_good_state(tmp_path, ranks):
    """Noh without viscosity, -pic_ts_max_reject 1: step 16 fails in cell 0. Non-zero exit, one
    error line naming the step, the cell and the file; the file holds the state after 16 steps
    (the same as a -pic_ts_max_steps 16 run, to round-off) with status "failed: ...", and its
    balance holds there."""
    out = tmp_path / "fail.h5"
    res = run(NOH_NO_VISC + ["-pic_ts_max_reject", 1, "-pic_output", out], ranks=ranks, cwd=tmp_path, check=False)
    assert res.returncode != 0
    lines = error_lines(res)
    assert len(lines) == 1, res.stderr
    assert re.search(r"\bstep 16\b", lines[0]) and re.search(r"\bcell 0\b", lines[0]), lines[0]
    assert str(out) in lines[0] and "PETSC ERROR" not in res.stderr
    assert not [ln for ln in res.stdout.splitlines() if ln.startswith("picgas:") and "steps=" in ln]
    assert out.exists() and not (tmp_path / "fail.h5.tmp").exists()
    failed = load(out)
    st = failed.attrs["status"]
    assert st.startswith("failed: ") and re.search(r"\bstep 16\b", st) and re.search(r"\bcell 0\b", st), st
    assert failed.attrs["steps"] == 16 and 0 < failed.attrs["time"] < 0.6
    assert_physical(failed)
    mres, eres = balance_residuals(failed.attrs)
    assert abs(mres) < 1e-12 and abs(eres) < 1e-12

    s, good = run_and_load(NOH_NO_VISC + ["-pic_ts_max_steps", 16], tmp_path, name="good.h5")
    assert good.attrs["status"] == "complete" and good.attrs["steps"] == 16
    assert failed.attrs["time"] == good.attrs["time"]
    for k in ("rho", "u", "e", "p"):
        assert relmax(failed.grid[k], good.grid[k]) < 1e-12, k


def test_failed_first_step(tmp_path):
    """LeBlanc with -pic_ts_max_reject 0: the first step fails (cell 33 at 100 cells); the file
    holds the initial state (steps 0, time 0)."""
    out = tmp_path / "f.h5"
    res = run(["-pic_scene", "leblanc", "-pic_da_grid_x", 100, "-pic_ppc", 20, "-pic_ts_max_reject", 0, "-pic_output", out],
              cwd=tmp_path, check=False)
    assert res.returncode != 0
    lines = error_lines(res)
    assert len(lines) == 1 and re.search(r"\bstep 0\b", lines[0]) and re.search(r"\bcell 33\b", lines[0]), res.stderr
    f = load(out)
    assert f.attrs["status"].startswith("failed: ") and f.attrs["steps"] == 0 and f.attrs["time"] == 0.0
    assert f.attrs["mass_final"] == f.attrs["mass_initial"]


@pytest.mark.slow
def test_failed_run_without_output(tmp_path):
    """Without -pic_output the failure is reported the same way and no file appears."""
    res = run(NOH_NO_VISC + ["-pic_ts_max_reject", 1], cwd=tmp_path, check=False)
    assert res.returncode != 0
    lines = error_lines(res)
    assert len(lines) == 1 and re.search(r"\bstep 16\b", lines[0]) and re.search(r"\bcell 0\b", lines[0]), res.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_failed_run_with_reference_file(tmp_path):
    """A failed run with -pic_reference FILE (a complete run at the final time 0.6) must still
    write its last good state and report the step failure. FAILS: writing the state computes
    the errors against the reference, which is at t = 0.6, not at the failure's t = 0.0706: the
    output is not written and the message is "-pic_reference 'ref.h5' is at t = 0.6, this run
    ends at t = 0.07060650832: give a reference at the same time" instead of the step failure.
    Reproduce: build/bin/picgas -pic_scene noh -pic_da_grid_x 100 -pic_ppc 20 -pic_output ref.h5;
    build/bin/picgas -pic_scene noh -pic_da_grid_x 100 -pic_ppc 20 -pic_visc_linear 0
    -pic_visc_quadratic 0 -pic_ts_max_reject 1 -pic_output f.h5 -pic_reference ref.h5."""
    run_and_load(["-pic_scene", "noh", "-pic_da_grid_x", 100, "-pic_ppc", 20], tmp_path, name="ref.h5")
    out = tmp_path / "fail.h5"
    res = run(NOH_NO_VISC + ["-pic_ts_max_reject", 1, "-pic_output", out, "-pic_reference", tmp_path / "ref.h5"],
              cwd=tmp_path, check=False)
    assert res.returncode != 0
    lines = error_lines(res)
    assert len(lines) == 1, res.stderr
    assert re.search(r"\bstep 16\b", lines[0]) and re.search(r"\bcell 0\b", lines[0]), lines[0]
    assert out.exists(), "the last good state was not written"
    assert load(out).attrs["status"].startswith("failed: ")


def test_low_mach_uniform_flow_stays_uniform(tmp_path):
    """A uniform gas (rho 1e-3, p = 1: c = 37.4) moving with u = 1 round a periodic domain, 100
    cells x 10 particles, 35000 steps: p and u must stay uniform to 1e-10 in every step. At a
    Mach number of 0.03 the particles' transport damps almost nothing, and the Euler stage at CFL
    0.5 is unstable without the viscous signal speed in the time step (without the linear
    viscosity, -pic_visc_linear 0, the run's |u - 1| reaches 5 by t = 0.1 at 1600 cells; at CFL
    0.25 it stays at round-off). The bound adds that speed where D < -PIC_COMPRESSION_EPS (|u| + c),
    so a round-off disturbance grows only until it is that large: with the threshold at 1e-10 it
    reached 6.7e-9 here (1.6e-9 at t = 3.1; the contact scene at 1600 cells: 4.7e-8), with 1e-14
    it stays at 1e-11 (src/picimpl.h, docs/method.md "Time step")."""
    s, o = run_and_load(["-pic_scene", "riemann", "-pic_riemann_left", "1e-3,1,1", "-pic_riemann_right", "1e-3,1,1",
                         "-pic_bc_left", "periodic", "-pic_bc_right", "periodic", "-pic_scheme", "individual",
                         "-pic_da_grid_x", "100", "-pic_ppc", "10", "-pic_ts_max_time", "4", "-pic_history",
                         "-pic_history_interval", "100", "-pic_history_csv", "none"], tmp_path)
    h = read_output(tmp_path / "out.h5").history
    assert s["steps"] > 30000  # the run is long enough for the growth to show
    for f in ("u_min", "u_max", "p_min", "p_max"):
        assert np.abs(h[f] - 1.0).max() <= 1e-10, (f, np.abs(h[f] - 1.0).max())
    assert s["mass_rel_change"] == 0.0
    assert abs(s["energy_rel_change"]) <= 1e-12
