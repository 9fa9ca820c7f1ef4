"""Checkpoint and restart, signals, failed steps, and a rank that fails alone.

A restart on the same number of ranks must give the uninterrupted run's final output bit for bit
(every dataset byte for byte, every attribute but the wall time) and the same summary line (its
conservation numbers refer to the original initial totals); on another number of ranks the same
to round-off. A run killed with SIGKILL (the whole process group: a machine that goes away) is
restarted from its last complete checkpoint; a run killed inside a checkpoint write leaves the
previous checkpoint intact. SIGINT/SIGTERM finish the step, write a checkpoint and exit non-zero;
a step that keeps failing stops with a message naming step, cell and quantity after writing the
last good state; a rank that fails alone under mpirun ends the job instead of leaving the others
waiting (every run has a timeout).

Tests marked no_valgrind look at process trees or signals and are left out of a valgrind run
(PICGAS_VALGRIND=1); under valgrind or the sanitizers (PICGAS_SANITIZER=1, the second pass of
scripts/bootstrap.sh test) the restart tests run one case.
"""
import os
import re
import signal
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from conftest import (SANITIZER, SLOW_STEPS, STOPPABLE_RUN, assert_runs_agree, finished, load, rank_pids, run,
                      run_and_load, slow_except, start)

TIMEOUT = 120
VALGRIND = bool(os.environ.get("PICGAS_VALGRIND"))
# under valgrind or the sanitizers (CI's second pass) one case of each kind is enough
CHECKER = VALGRIND or SANITIZER

# small runs with every kind of state that carries from one step to the next: particles leaving
# ranks, quadratic interpolation (face exchange), open ends with inflow (boundary totals, the
# inflow column), the Lagrangian scheme (zones, the left boundary node), classic and individual
CASES = {
    "blastwave-individual-linear": ["-pic_scene", "blastwave", "-pic_da_grid_x", 60, "-pic_ppc", 10],
    "sod-classic-quadratic": ["-pic_scene", "sod", "-pic_scheme", "classic", "-pic_interp", "quadratic",
                              "-pic_da_grid_x", 40, "-pic_ppc", 10],
    "toro1-inflow-outflow": ["-pic_scene", "toro1", "-pic_da_grid_x", 40, "-pic_ppc", 10],
    "sod-lagrange": ["-pic_scene", "sod", "-pic_scheme", "lagrange", "-pic_da_grid_x", 50],
    # the faces of step 40 come from the checkpoint; regrids (every 7 steps) and splitting and
    # merging continue after the restart
    "blastwave-adaptive-resample": ["-pic_scene", "blastwave", "-pic_grid", "adaptive", "-pic_grid_interval", 7,
                                    "-pic_ppc_min", 6, "-pic_ppc_max", 24, "-pic_da_grid_x", 60, "-pic_ppc", 10],
}
# keys of the summary line that depend on the machine or say where the run came from
VOLATILE = {"wall", "particle_steps_per_s", "restart_step", "peak_rss_mb", "repartitions", "sorts"}


def datasets(path):
    out = {}
    with h5py.File(str(path), "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[...]
        f.visititems(visit)
        attrs = {k: f.attrs[k] for k in f.attrs}
    return out, attrs


def assert_identical_files(a, b, skip_attrs=("wall_time", "run_id", "options")):
    """Every dataset of a and b byte for byte, every root attribute (but skip_attrs) equal."""
    da, aa = datasets(a)
    db, ab = datasets(b)
    assert sorted(da) == sorted(db)
    for k in da:
        assert da[k].dtype == db[k].dtype and da[k].shape == db[k].shape, k
        assert da[k].tobytes() == db[k].tobytes(), "dataset %s differs" % k
    assert set(aa) == set(ab)
    for k in aa:
        if k not in skip_attrs:
            assert np.array_equal(np.asarray(aa[k]), np.asarray(ab[k])), (k, aa[k], ab[k])


def same_summary(s, t):
    s = {k: v for k, v in s.items() if k not in VOLATILE}
    t = {k: v for k, v in t.items() if k not in VOLATILE}
    assert s == t


def ck_attr(path, name):
    with h5py.File(str(path), "r") as f:
        v = f.attrs[name]
    return v.decode() if isinstance(v, bytes) else (v.item() if hasattr(v, "item") else v)


@pytest.fixture(scope="module")
def full_runs(tmp_path_factory):
    """The uninterrupted run of each case on 1 and 2 ranks: {(case, ranks): (summary, path)}."""
    return {}


def full_run(full_runs, tmp_path_factory, case, ranks):
    key = (case, ranks)
    if key not in full_runs:
        d = tmp_path_factory.mktemp("full")
        s, _ = run_and_load(CASES[case], d, name="full.h5", ranks=ranks)
        full_runs[key] = (s, d / "full.h5")
    return full_runs[key]


@pytest.mark.parametrize("case,ranks", slow_except([(c, r) for r in (1, 2) for c in CASES], ("sod-classic-quadratic", 1),
                                                 unpack=True), ids=["%s-%d" % (c, r) for r in (1, 2) for c in CASES])
def test_restart_same_ranks_is_bit_for_bit(tmp_path, tmp_path_factory, full_runs, case, ranks):
    """Stop after 45 steps with a checkpoint every 20 (the last at step 40), restart from it with
    nothing but -pic_restart (its options are the defaults; the output name is the checkpoint's)
    and the remaining steps: the final file and summary are the uninterrupted run's."""
    if CHECKER and case != "blastwave-individual-linear":
        pytest.skip("one case is enough under valgrind or the sanitizers")
    s_full, f_full = full_run(full_runs, tmp_path_factory, case, ranks)
    ck = tmp_path / "ck.h5"
    run(CASES[case] + ["-pic_checkpoint_interval", 20, "-pic_checkpoint_file", ck, "-pic_ts_max_steps", 45,
                       "-pic_output", tmp_path / "part.h5"], ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
    assert ck_attr(ck, "step") == 40 and ck_attr(ck, "ranks") == ranks
    assert ck_attr(ck, "format") == "picgas-checkpoint" and ck_attr(ck, "format_version") == 4
    assert not list(tmp_path.glob("*.tmp")), list(tmp_path.glob("*.tmp"))
    res = run(["-pic_restart", ck, "-pic_ts_max_steps", 100000, "-pic_output", tmp_path / "rest.h5"], ranks=ranks,
              cwd=tmp_path, timeout=TIMEOUT)
    assert res.summary["restart_step"] == 40
    assert res.summary["steps"] == s_full["steps"] > 45
    same_summary(res.summary, s_full)
    assert_identical_files(tmp_path / "rest.h5", f_full)


@pytest.mark.slow
@pytest.mark.parametrize("case", ["blastwave-individual-linear", "toro1-inflow-outflow", "sod-lagrange", "blastwave-adaptive-resample"])
def test_restart_on_other_rank_counts(tmp_path, tmp_path_factory, full_runs, case):
    """A checkpoint written on 2 ranks, continued on 1 and on 3: the same steps and final time, the
    fields to round-off, mass conserved exactly against the original initial mass, energy to
    round-off against the original initial energy."""
    if CHECKER and case != "blastwave-individual-linear":
        pytest.skip("one case is enough under valgrind or the sanitizers")
    s_full, f_full = full_run(full_runs, tmp_path_factory, case, 2)
    ck = tmp_path / "ck.h5"
    run(CASES[case] + ["-pic_checkpoint_interval", 30, "-pic_checkpoint_file", ck, "-pic_ts_max_steps", 30],
        ranks=2, cwd=tmp_path, timeout=TIMEOUT)
    full = load(f_full)
    runs = {"the uninterrupted run on 2 ranks": (s_full, full)}
    for r in (1, 3):
        out = tmp_path / ("r%d.h5" % r)
        res = run(["-pic_restart", ck, "-pic_ts_max_steps", 100000, "-pic_output", out, "-pic_checkpoint_file",
                   tmp_path / ("ck%d.h5" % r)], ranks=r, cwd=tmp_path, timeout=TIMEOUT)
        s = res.summary
        assert s["ranks"] == r and s["restart_step"] == 30
        o = load(out)
        assert o.attrs["mass_initial"] == full.attrs["mass_initial"]
        assert o.attrs["energy_initial"] == full.attrs["energy_initial"]
        if "mass_in" not in s:
            assert s["mass_rel_change"] == 0.0
        assert abs(s["mass_rel_change"]) < 1e-13 and abs(s["energy_rel_change"]) < 1e-12
        runs["restarted on %d rank%s" % (r, "s" if r > 1 else "")] = (s, o)
    # the same steps and final time, the fields and the particles (as sorted arrays) to round-off
    assert_runs_agree(runs, 1e-10, reference="the uninterrupted run on 2 ranks", particles=("sorted",),
                      ignore=("restart_step",))


@pytest.mark.slow
def test_restart_by_simulated_time(tmp_path):
    """-pic_checkpoint_time 0.05: the checkpoint is written after the first step that reaches a
    multiple of 0.05, and the step before it had not."""
    args = CASES["sod-classic-quadratic"]
    ck = tmp_path / "ck.h5"
    res = run(args + ["-pic_checkpoint_time", 0.05, "-pic_checkpoint_file", ck, "-pic_ts_max_steps", 50,
                      "-pic_ts_monitor"], cwd=tmp_path, timeout=TIMEOUT)
    times = {int(m.group(1)): float(m.group(2)) for m in re.finditer(r"^(\d+) TS dt \S+ time (\S+)", res.stdout, re.M)}
    t_end = times[50]
    k = ck_attr(ck, "step")
    t = ck_attr(ck, "time")
    last = np.floor(t_end / 0.05) * 0.05
    assert 0 < last <= t_end
    assert t >= last - 1e-12 and times[k - 1] < last - 1e-12
    assert abs(times[k] - t) <= 1e-5 * t  # the monitor prints 6 significant digits


def wait_for_step(proc, step, timeout=60):
    """Reads the -pic_ts_monitor lines of proc until it reports step; returns the lines."""
    lines, t0 = [], time.time()
    for ln in proc.stdout:
        lines.append(ln)
        m = re.match(r"^(\d+) TS dt", ln)
        if m and int(m.group(1)) >= step:
            return lines
        assert time.time() - t0 < timeout, "no step %d within %ds" % (step, timeout)
    pytest.fail("the run ended before step %d:\n%s" % (step, "".join(lines[-5:])))


LONG, SLOW = STOPPABLE_RUN, SLOW_STEPS  # tests/conftest.py says why 12 ms a step


@pytest.mark.slow
@pytest.mark.no_valgrind
@pytest.mark.parametrize("ranks", [1, 2])
def test_sigkill_then_restart(tmp_path, ranks):
    """SIGKILL to the whole run (mpirun and every rank at once) after step 60, with a checkpoint every 20
    steps: the last complete checkpoint (step 20 or a later multiple of 20) restarts to the
    uninterrupted run's final state, bit for bit on the same ranks."""
    ck = tmp_path / "ck.h5"
    p = start(LONG + SLOW + ["-pic_checkpoint_interval", 20, "-pic_checkpoint_file", ck, "-pic_output", "out.h5"],
              ranks, tmp_path)
    try:
        wait_for_step(p, 60)
        # Open MPI puts the ranks in process groups of their own: kill them one by one
        victims = list(rank_pids(p.pid).values()) if ranks > 1 else []
        assert len(victims) == (ranks if ranks > 1 else 0)
        for pid in victims + [p.pid]:
            os.kill(pid, signal.SIGKILL)
    finally:
        p.wait(timeout=60)
    assert p.returncode == -signal.SIGKILL
    for pid in victims:
        wait_gone(pid)
    finished(p)
    assert not (tmp_path / "out.h5").exists(), "the killed run has no output"
    k = ck_attr(ck, "step")
    assert k % 20 == 0 and 20 <= k
    res = run(["-pic_restart", ck], ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
    assert res.summary["restart_step"] == k
    s_full, _ = run_and_load([a for a in LONG if a != "-pic_ts_monitor"], tmp_path, name="full.h5", ranks=ranks)
    same_summary(res.summary, s_full)
    assert_identical_files(tmp_path / "out.h5", tmp_path / "full.h5")


@pytest.mark.slow
@pytest.mark.no_valgrind
def test_killed_inside_a_checkpoint_write_keeps_the_previous_one(tmp_path):
    """A run killed while it writes its third checkpoint (hidden -pic_test_kill_in_checkpoint 3)
    leaves the second, complete, under the name and the partial one as FILE.XXXXXX.tmp; the second
    restarts to the uninterrupted result."""
    args = CASES["blastwave-individual-linear"]
    ck = tmp_path / "ck.h5"
    res = run(args + ["-pic_checkpoint_interval", 20, "-pic_checkpoint_file", ck, "-pic_test_kill_in_checkpoint", 3,
                      "-pic_output", "out.h5"], cwd=tmp_path, check=False, timeout=TIMEOUT)
    assert res.returncode == -signal.SIGKILL
    assert len(list(tmp_path.glob("ck.h5.*.tmp"))) == 1, list(tmp_path.iterdir())
    assert ck_attr(ck, "step") == 40
    assert not (tmp_path / "out.h5").exists()
    run(["-pic_restart", ck], cwd=tmp_path, timeout=TIMEOUT)
    run_and_load(args, tmp_path, name="full.h5")
    assert_identical_files(tmp_path / "out.h5", tmp_path / "full.h5")


def wait_gone(pid, timeout=30):
    """Waits until process pid has ended (gone, or a zombie nobody has reaped yet)."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        try:
            stat = Path("/proc/%d/stat" % pid).read_text()
        except OSError:
            return
        if stat[stat.rindex(")") + 2] in "ZX":
            return
        time.sleep(0.01)
    pytest.fail("process %d still runs %ds after SIGKILL" % (pid, timeout))


SIGNAL_CASES = {
    # name: (ranks, signal, whom): "run" is the program (mpirun forwards it), "rank1" one rank only
    "sigint-1rank": (1, signal.SIGINT, "run"),
    "sigterm-1rank": (1, signal.SIGTERM, "run"),
    "sigterm-to-mpirun": (2, signal.SIGTERM, "run"),
    "sigterm-to-one-rank": (2, signal.SIGTERM, "rank1"),
}


@pytest.mark.slow
@pytest.mark.no_valgrind
@pytest.mark.parametrize("name", list(SIGNAL_CASES))
def test_signal_finishes_the_step_and_writes_a_checkpoint(tmp_path, name):
    """After step 50 a signal arrives: the run stops after the step it is in (all ranks after the
    same one, even if one rank only got the signal), writes the checkpoint of that step, writes no
    output, exits non-zero with one error line naming the signal, the step and the checkpoint;
    the checkpoint restarts to the uninterrupted result, bit for bit."""
    ranks, sig, whom = SIGNAL_CASES[name]
    ck = tmp_path / "ck.h5"
    p = start(LONG + SLOW + ["-pic_checkpoint_file", ck, "-pic_output", "out.h5"], ranks, tmp_path)
    try:
        wait_for_step(p, 50)
        if whom == "run":
            os.kill(p.pid, sig)
        else:
            pids = rank_pids(p.pid)
            assert sorted(pids) == [0, 1], pids
            os.kill(pids[1], sig)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    assert p.returncode != 0
    finished(p)
    lines = [ln for ln in err.splitlines() if ln.startswith("picgas: error:")]
    assert len(lines) == 1, err
    m = re.search(r"interrupted by (SIG\w+) after step (\d+) \(t = [^)]*\): the checkpoint is in (\S+);", lines[0])
    assert m, lines[0]
    assert m.group(1) == signal.Signals(sig).name and m.group(3) == str(ck)
    k = int(m.group(2))
    assert k >= 50 and ck_attr(ck, "step") == k
    assert "steps=" not in out and not (tmp_path / "out.h5").exists()
    res = run(["-pic_restart", ck], ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
    s_full, _ = run_and_load([a for a in LONG if a != "-pic_ts_monitor"], tmp_path, name="full.h5", ranks=ranks)
    same_summary(res.summary, s_full)
    assert_identical_files(tmp_path / "out.h5", tmp_path / "full.h5")


# ---------------------------------------------------------------------------------------------
# failed steps

# the paper's rules of the individual scheme: with them Noh without viscosity fails (the default
# rules of issue 15 get through it)
NOH_NO_VISC = ["-pic_scene", "noh", "-pic_da_grid_x", 100, "-pic_ppc", 20, "-pic_visc_linear", 0,
               "-pic_visc_quadratic", 0, "-pic_density_update", "exp", "-pic_pressure_average", "mass",
               "-pic_energy_exchange", "mass"]


def error_line(res):
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("picgas: error:")]
    assert len(lines) == 1, res.stderr
    assert "PETSC ERROR" not in res.stderr
    return lines[0]


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_failed_step_names_the_quantity_and_leaves_a_restartable_checkpoint(tmp_path, ranks):
    """Noh without viscosity fails in step 16 (negative internal energy in cell 0, after one
    halving): the message names step, cell and quantity; the checkpoint holds the last good state,
    the same as the checkpoint of a run stopped after 16 steps; restarted from it with viscosity
    switched on (numerical settings may change on a restart) the run finishes, conserving mass
    exactly and energy to round-off against the original initial totals."""
    ck = tmp_path / "ck.h5"
    res = run(NOH_NO_VISC + ["-pic_ts_max_reject", 1, "-pic_checkpoint_file", ck, "-pic_output", "fail.h5"],
              ranks=ranks, cwd=tmp_path, check=False, timeout=TIMEOUT)
    assert res.returncode != 0
    line = error_line(res)
    assert re.search(r"\bstep 16\b.*: negative internal energy in cell 0 after 1 halvings", line), line
    assert "fail.h5" in line and "checkpoint %s" % ck in line
    assert ck_attr(ck, "step") == 16
    good = tmp_path / "good.h5"
    run(NOH_NO_VISC + ["-pic_ts_max_steps", 16, "-pic_checkpoint_interval", 16, "-pic_checkpoint_file", good],
        ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
    # the same state; the options and the counters of retries differ
    assert_identical_files(ck, good, skip_attrs=("wall_time", "run_id", "options", "options_checksum", "attributes_checksum", "retries", "ts_reject"))
    res = run(["-pic_restart", ck, "-pic_visc_linear", 0.5, "-pic_visc_quadratic", 2, "-pic_ts_max_reject", 10,
               "-pic_output", "fixed.h5"],
              ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
    s = res.summary
    assert s["restart_step"] == 16 and s["time"] == 0.6 and s["retries"] >= ck_attr(ck, "retries") == 2
    assert abs(s["mass_rel_change"]) < 1e-13 and abs(s["energy_rel_change"]) < 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_transient_nan_is_retried(tmp_path, ranks):
    """A NaN energy in step 10, twice (hidden -pic_test_fault_kind nan): the step is halved twice,
    the run finishes with retries=2 and its balance, and the monitor names cell and quantity."""
    args = CASES["blastwave-individual-linear"] + ["-pic_test_fault_kind", "nan", "-pic_test_fault_step", 10,
                                                    "-pic_test_fault_retries", 2, "-pic_test_fault_rank", ranks - 1]
    res = run(args + ["-pic_ts_monitor"], ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
    cell = 0 if ranks == 1 else 30
    rejected = re.findall(r"^10 TS step rejected: (.*) in cell (\d+)", res.stdout, re.M)
    assert rejected == [("non-finite internal energy (NaN or Inf)", str(cell))] * 2, res.stdout
    assert res.summary["retries"] == 2 and res.summary["mass_rel_change"] == 0
    assert abs(res.summary["energy_rel_change"]) < 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_persistent_nan_stops_after_writing_the_last_good_state(tmp_path, ranks):
    """A NaN that every retry of step 10 meets: after -pic_ts_max_reject 3 halvings the run stops
    with a message naming step 10, the cell and the quantity; the output (status "failed: ...")
    is the state after 10 steps, bit for bit the output of a run stopped there."""
    args = CASES["blastwave-individual-linear"]
    res = run(args + ["-pic_test_fault_kind", "nan", "-pic_test_fault_step", 10, "-pic_test_fault_rank", ranks - 1,
                      "-pic_ts_max_reject", 3, "-pic_output", "fail.h5"], ranks=ranks, cwd=tmp_path, check=False,
              timeout=TIMEOUT)
    assert res.returncode != 0
    cell = 0 if ranks == 1 else 30
    line = error_line(res)
    assert re.search(r"\bstep 10 at t = \S+: non-finite internal energy \(NaN or Inf\) in cell %d after 3 halvings" % cell,
                     line), line
    assert "fail.h5" in line
    run_and_load(args + ["-pic_ts_max_steps", 10], tmp_path, name="good.h5", ranks=ranks)
    failed = load(tmp_path / "fail.h5")
    assert failed.attrs["status"].startswith("failed: ") and failed.attrs["steps"] == 10
    d_fail, _ = datasets(tmp_path / "fail.h5")
    d_good, _ = datasets(tmp_path / "good.h5")
    for k in d_good:
        assert d_fail[k].tobytes() == d_good[k].tobytes(), k


# ---------------------------------------------------------------------------------------------
# one rank fails alone

RANK_FAULTS = {
    # name: (ranks, kind, what stderr must say)
    "error-on-rank-1-of-2": (2, "error", r"picgas: error: fault injected on rank 1 in step 5"),
    "error-on-rank-2-of-3": (3, "error", r"picgas: error: fault injected on rank 2 in step 5"),
    "segv-on-rank-1-of-2": (2, "segv", r"signal|SEGV|Segmentation"),
    "exit-on-rank-0-of-2": (2, "exit", r""),
}


@pytest.mark.slow
@pytest.mark.no_valgrind
@pytest.mark.parametrize("name", list(RANK_FAULTS))
def test_one_rank_failing_ends_the_job(tmp_path, name):
    """A fault on one rank only in step 5 (a PETSc error, a segmentation fault, an exit without
    MPI_Finalize; the other ranks go on to the next collective call): the job ends with a non-zero
    status within the timeout (no hang), the error is reported once, and no output is left."""
    ranks, kind, pattern = RANK_FAULTS[name]
    rank = {"error-on-rank-2-of-3": 2, "exit-on-rank-0-of-2": 0}.get(name, 1)
    t0 = time.time()
    res = run(CASES["blastwave-individual-linear"] + ["-pic_test_fault_kind", kind, "-pic_test_fault_step", 5,
                                                       "-pic_test_fault_rank", rank, "-pic_output", "out.h5"],
              ranks=ranks, cwd=tmp_path, check=False, timeout=60)
    assert res.returncode != 0
    assert time.time() - t0 < 60
    assert re.search(pattern, res.stderr), res.stderr
    if kind == "error":
        assert len([ln for ln in res.stderr.splitlines() if ln.startswith("picgas: error:")]) == 1, res.stderr
    assert "steps=" not in res.stdout
    assert not (tmp_path / "out.h5").exists() and not list(tmp_path.glob("*.tmp"))
