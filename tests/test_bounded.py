"""A bounded-time guarantee: every accepted input makes progress to its final time or stops with
one clear line.

The bounds (src/tspic.c, comment at the top): a run may not need more than -pic_max_steps_needed
steps (default 1e8) at its current dt; no step and no halved retry goes below -pic_dt_min_fraction
(default 1e-12) of the final time; dt = 0, NaN or Inf always stops; -pic_ts_max_reject is at most
60. dt is never clamped silently.

PATHOLOGICAL is a table of inputs that the option checks accept but that used to run forever (500k
steps in 15 s and counting, or endless dt = 0 retries that ignored SIGTERM), or that come close:
each runs with a hang limit of 30 s (60 s under the sanitizers) on a small grid and must end
cleanly: exit 0 with a summary line, or exit 1 with exactly one "picgas: error:" line that names an
option, no PETSc traceback, and nothing half-written in its directory (no temporary; every HDF5
file there opens). A new case of the class is one row. MESSAGES checks that the line names the
right option (the bound's and the physical one to change), also on 2 ranks. A normal run is not
affected: the same steps and bit-for-bit the same output with the bounds loosened to their limits.
"""
import re
from pathlib import Path

import h5py
import pytest

from conftest import SANITIZER, VALGRIND, load, run, slow_except_ids

LIMIT = 60 if (SANITIZER or VALGRIND) else 30
SMALL = ["-pic_da_grid_x", 20, "-pic_ppc", 5]  # later occurrences of an option override these
NAN_FAULT = ["-pic_test_fault_kind", "nan", "-pic_test_fault_step", 3]  # every retry of step 3 fails

PATHOLOGICAL = [
    # (id, options, ranks)
    ("cfl-1e-308", ["-pic_cfl", "1e-308"], 1),
    ("cfl-1e-12", ["-pic_cfl", "1e-12"], 1),
    ("cfl-denormal", ["-pic_cfl", "1e-320"], 1),
    ("domain-1e-300", ["-pic_domain", "0,1e-300"], 1),
    ("domain-1e300", ["-pic_domain", "0,1e300"], 1),
    ("gamma-1e308", ["-pic_gamma", "1e308", "-pic_ts_max_reject", 60], 1),
    ("gamma-1e308-reject-2147483647", ["-pic_gamma", "1e308", "-pic_ts_max_reject", 2147483647], 1),
    ("gamma-near-1", ["-pic_gamma", "1.0000000001"], 1),
    ("visc-linear-1e300", ["-pic_visc_linear", "1e300"], 1),
    ("visc-quadratic-1e300", ["-pic_visc_quadratic", "1e300"], 1),
    ("max-time-1e300", ["-pic_ts_max_time", "1e300"], 1),
    ("max-time-1e300-max-steps", ["-pic_ts_max_time", "1e300", "-pic_ts_max_steps", 2147483647], 1),
    ("max-time-1e-300", ["-pic_ts_max_time", "1e-300"], 1),
    ("sedov-width-1e-300", ["-pic_scene", "sedov", "-pic_sedov_width", "1e-300"], 1),
    ("sedov-width-one-particle", ["-pic_scene", "sedov", "-pic_sedov_width", "0.0051"], 1),
    ("sedov-energy-1e300", ["-pic_scene", "sedov", "-pic_sedov_energy", "1e300"], 1),
    ("inflow-rho-1e300", ["-pic_bc_left", "inflow", "-pic_inflow_left", "1e300,0,1"], 1),
    ("inflow-u-1e300", ["-pic_bc_left", "inflow", "-pic_inflow_left", "1,1e300,1"], 1),
    ("inflow-p-1e300", ["-pic_bc_left", "inflow", "-pic_inflow_left", "1,0,1e300"], 1),
    ("pinf-1e300", ["-pic_eos", "stiffened", "-pic_eos_pinf", "1e300"], 1),
    ("two-cells-one-particle", ["-pic_da_grid_x", 2, "-pic_ppc", 1], 1),
    ("noh", ["-pic_scene", "noh"], 1),
    ("noh-no-viscosity-reject-60", ["-pic_scene", "noh", "-pic_visc_linear", 0, "-pic_visc_quadratic", 0,
                                    "-pic_ts_max_reject", 60], 1),
    ("leblanc", ["-pic_scene", "leblanc"], 1),
    ("leblanc-reject-0", ["-pic_scene", "leblanc", "-pic_ts_max_reject", 0], 1),
    ("mach1000", ["-options_file", "MACH1000"], 1),
    ("lagrange-cfl-1e-12", ["-pic_scheme", "lagrange", "-pic_cfl", "1e-12"], 1),
    ("adaptive-min-width-1e-12", ["-pic_grid", "adaptive", "-pic_grid_min_width", "1e-12"], 1),
    ("vacuum-outflow-max-time-1e6", ["-pic_scene", "vacuum", "-pic_bc_right", "outflow", "-pic_ts_max_time", "1e6"], 1),
    ("nan-every-retry-reject-60", NAN_FAULT + ["-pic_ts_max_reject", 60], 1),
    ("nan-every-retry-reject-60-checkpoint", NAN_FAULT + ["-pic_ts_max_reject", 60, "-pic_checkpoint_interval", 2], 1),
    ("adapt-dt-min-above-cfl", ["-pic_ts_adapt_dt_min", "0.01"], 1),
    ("cfl-1e-12-2-ranks", ["-pic_cfl", "1e-12"], 2),
    ("visc-linear-1e300-2-ranks", ["-pic_visc_linear", "1e300"], 2),
    ("gamma-1e308-2-ranks", ["-pic_gamma", "1e308", "-pic_ts_max_reject", 60], 2),
]


def _args(opts):
    mach = Path(__file__).resolve().parent.parent / "examples" / "mach1000.opts"
    return [str(mach) if o == "MACH1000" else o for o in opts]


def assert_nothing_half_written(d):
    """No temporary file is left, and every HDF5 file in d is complete (h5py opens it)."""
    for p in Path(d).rglob("*"):
        assert ".tmp" not in p.name, "temporary file left behind: %s" % p
        if p.suffix == ".h5":
            with h5py.File(str(p), "r") as f:
                assert len(f.attrs) > 0, "%s has no attributes" % p


def run_bounded(opts, ranks, d):
    """Runs the case (SMALL first, -pic_output out.h5) within the hang limit; returns the result
    after checking that it ended cleanly (finish or one-line stop)."""
    res = run(SMALL + _args(opts) + ["-pic_output", "out.h5"], ranks=ranks, cwd=d, check=False, timeout=LIMIT)
    assert "PETSC ERROR" not in res.stderr, res.stderr
    if res.returncode == 0:
        assert res.summary is not None, res.stdout
        assert (Path(d) / "out.h5").exists()
    else:
        assert res.returncode == 1, (res.returncode, res.stderr)
        lines = [ln for ln in res.stderr.splitlines() if ln.startswith("picgas: error:")]
        assert len(lines) == 1, res.stderr
        assert re.search(r"-pic_\w+", lines[0]), lines[0]
        assert "steps=" not in res.stdout
    assert_nothing_half_written(d)
    return res


@pytest.mark.parametrize("name,opts,ranks", slow_except_ids(PATHOLOGICAL, "cfl-denormal", "sedov-energy-1e300", keep_id=True))
def test_pathological_input_ends_cleanly(tmp_path, name, opts, ranks):
    run_bounded(opts, ranks, tmp_path)


MESSAGES = [
    # (id, options, ranks, fragments of the error line; "!..." must not be in it)
    ("cfl-1e-308", ["-pic_cfl", "1e-308"], 1, ["step 0 at t = 0", "-pic_max_steps_needed 200000", "raise -pic_cfl (now 1e-308)"]),
    ("cfl-1e-12", ["-pic_cfl", "1e-12"], 1, ["-pic_max_steps_needed", "raise -pic_cfl (now 1e-12)"]),
    ("domain-1e-300", ["-pic_domain", "0,1e-300"], 1, ["-pic_max_steps_needed", "widen -pic_domain"]),
    ("max-time-1e300", ["-pic_ts_max_time", "1e300"], 1, ["final time 1e+300", "-pic_max_steps_needed", "shorten -pic_ts_max_time"]),
    ("gamma-1e308", ["-pic_gamma", "1e308", "-pic_ts_max_reject", 60], 1, ["dt = 0", "not a positive number", "-pic_gamma (now 1e+308)"]),
    ("visc-linear-1e300", ["-pic_visc_linear", "1e300"], 1, ["step 1 ", "-pic_max_steps_needed", "-pic_visc_linear (now 1e+300)"]),
    ("visc-quadratic-1e300", ["-pic_visc_quadratic", "1e300"], 1, ["-pic_max_steps_needed", "-pic_visc_quadratic (now 1e+300)"]),
    ("inflow-u-1e300", ["-pic_bc_left", "inflow", "-pic_inflow_left", "1,1e300,1"], 1, ["-pic_max_steps_needed", "-pic_inflow_left"]),
    ("sedov-energy-1e300", ["-pic_scene", "sedov", "-pic_sedov_energy", "1e300"], 1, ["-pic_max_steps_needed", "-pic_sedov_energy"]),
    ("pinf-1e300", ["-pic_eos", "stiffened", "-pic_eos_pinf", "1e300"], 1, ["-pic_max_steps_needed", "-pic_eos_pinf (now 1e+300)"]),
    ("max-steps-needed-50", ["-pic_max_steps_needed", 50], 1, ["more than -pic_max_steps_needed 50", "raise -pic_max_steps_needed"]),
    ("dt-min-fraction-0.01", ["-pic_dt_min_fraction", 0.01], 1, ["below -pic_dt_min_fraction 0.01 of the final time 0.038"]),
    ("retries-reach-the-floor", NAN_FAULT + ["-pic_ts_max_reject", 60], 1,
     ["step 3 ", "non-finite internal energy", "-pic_dt_min_fraction 1e-12"]),
    ("reject-61", ["-pic_ts_max_reject", 61], 1, ["-pic_ts_max_reject 61 is out of range", "0 <= N <= 60"]),
    ("reject-2147483647", ["-pic_gamma", "1e308", "-pic_ts_max_reject", 2147483647], 1,
     ["-pic_ts_max_reject 2147483647 is out of range", "0 <= N <= 60"]),
    ("reject-60-no-raise-hint", NAN_FAULT + ["-pic_ts_max_reject", 60, "-pic_dt_min_fraction", 0], 1,
     ["after 60 halvings", "!raise -pic_ts_max_reject"]),
    ("adapt-dt-min", ["-pic_ts_adapt_dt_min", "0.01"], 1, ["above the CFL bound", "-pic_ts_adapt_dt_min (now 0.01)"]),
    ("max-steps-needed-0", ["-pic_max_steps_needed", 0], 1, ["-pic_max_steps_needed 0", "out of range", ">= 1"]),
    ("max-steps-needed-nan", ["-pic_max_steps_needed", "nan"], 1, ["-pic_max_steps_needed", ">= 1"]),
    ("max-steps-needed-not-a-number", ["-pic_max_steps_needed", "many"], 1, ["-pic_max_steps_needed 'many'", "not a number"]),
    ("dt-min-fraction-1", ["-pic_dt_min_fraction", 1], 1, ["-pic_dt_min_fraction 1", "0 <= f < 1"]),
    ("dt-min-fraction-negative", ["-pic_dt_min_fraction", -1e-12], 1, ["-pic_dt_min_fraction -1e-12", "0 <= f < 1"]),
    ("cfl-1e-12-2-ranks", ["-pic_cfl", "1e-12"], 2, ["-pic_max_steps_needed", "raise -pic_cfl (now 1e-12)"]),
    ("visc-linear-1e300-2-ranks", ["-pic_visc_linear", "1e300"], 2, ["-pic_visc_linear (now 1e+300)"]),
]


@pytest.mark.parametrize("name,opts,ranks,fragments", slow_except_ids(MESSAGES, "cfl-1e-12", keep_id=True))
def test_stop_names_the_option(tmp_path, name, opts, ranks, fragments):
    res = run_bounded(opts, ranks, tmp_path)
    assert res.returncode == 1, res.stdout
    line = [ln for ln in res.stderr.splitlines() if ln.startswith("picgas: error:")][0]
    for frag in fragments:
        if frag.startswith("!"):
            assert frag[1:] not in line, "%r in %r" % (frag[1:], line)
        else:
            assert frag in line, "%r not in %r" % (frag, line)


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_stop_after_the_first_step_writes_the_last_good_state(tmp_path, ranks):
    """-pic_visc_linear 1e300 stops before step 1 (the viscosity of the first compression makes its
    dt 1e-301): the output and the checkpoint hold the state after the first step (the output's
    status "failed: ..."), and the message says so."""
    ck = tmp_path / "ck.h5"
    res = run(SMALL + ["-pic_visc_linear", "1e300", "-pic_output", "out.h5", "-pic_checkpoint_file", ck],
              ranks=ranks, cwd=tmp_path, check=False, timeout=LIMIT)
    assert res.returncode == 1
    line = [ln for ln in res.stderr.splitlines() if ln.startswith("picgas: error:")]
    assert len(line) == 1 and "PETSC ERROR" not in res.stderr, res.stderr
    assert "the last good state (step 1, t = " in line[0] and "out.h5" in line[0] and str(ck) in line[0], line[0]
    out = load(tmp_path / "out.h5")
    assert out.attrs["steps"] == 1 and out.attrs["status"].startswith("failed: step 1 ")
    with h5py.File(str(ck), "r") as f:
        assert int(f.attrs["step"]) == 1
    assert_nothing_half_written(tmp_path)


NORMAL = [
    # (id, options): runs the bounds must not touch
    ("blastwave-100x20", ["-pic_da_grid_x", 100, "-pic_ppc", 20]),
    ("sedov-400x5", ["-pic_scene", "sedov", "-pic_da_grid_x", 400, "-pic_ppc", 5]),
    ("leblanc-retries", ["-pic_scene", "leblanc", "-pic_da_grid_x", 100, "-pic_ppc", 20]),
    ("lagrange-sod", ["-pic_scene", "sod", "-pic_scheme", "lagrange", "-pic_da_grid_x", 100]),
]
LOOSE = ["-pic_max_steps_needed", "1e300", "-pic_dt_min_fraction", 0]


@pytest.mark.slow
@pytest.mark.parametrize("name,opts", NORMAL, ids=[c[0] for c in NORMAL])
def test_normal_run_is_not_affected(tmp_path, name, opts):
    """The default bounds give the same steps and the same output, bit for bit, as bounds
    loosened to their limits."""
    a = run(opts + ["-pic_output", "a.h5"], cwd=tmp_path, timeout=LIMIT)
    b = run(opts + LOOSE + ["-pic_output", "b.h5"], cwd=tmp_path, timeout=LIMIT)
    assert a.summary["steps"] == b.summary["steps"] and a.summary["time"] == b.summary["time"]
    assert a.summary["retries"] == b.summary["retries"]
    fa, fb = load(tmp_path / "a.h5"), load(tmp_path / "b.h5")
    for group in ("grid", "particles"):
        da, db = getattr(fa, group), getattr(fb, group)
        assert sorted(da) == sorted(db)
        for k in da:
            assert da[k].tobytes() == db[k].tobytes(), "/%s/%s differs" % (group, k)
