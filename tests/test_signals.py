"""Signals at any moment of a run: SIGINT, SIGTERM or SIGHUP (while picgas catches signals, its
default) leave either the complete output or a checkpoint to finish from, and say which.

Each case is a signal at one point of the run, on 1 or 2 ranks:
  steps             sent by the test after step 50 (steps slowed by the hidden -pic_test_sleep)
  retries           sent by the test while step 5 is being retried (the hidden NaN fault of
                    -pic_test_fault_kind nan, each retry slowed by -pic_test_sleep)
  retries-hook      raised by the program in the 2nd retry of step 10 (-pic_test_raise_in_retry)
  periodic-checkpoint  raised inside the 2nd periodic checkpoint write, of step 200
                    (-pic_test_raise_in_write checkpoint -pic_test_raise_in_write_count 2)
  output            raised inside the final output write (-pic_test_raise_in_write output)
  second-in-checkpoint  sent after step 50, and a second one raised inside the checkpoint
                    write that the first one started
  second-in-checkpoint-retries  raised in a retry, and again inside the checkpoint it started
On 2 ranks the signal reaches one rank only (rank 1), so the ranks must agree.

Every case: exit status != 0, exactly one "picgas: error:" line (no PETSc traceback) that names
the signal and says which file holds what, that file exists and is complete, and no temporary is
left. A checkpoint is the state after the step the line names; restarted from it (nothing but
-pic_restart) the run finishes with exit 0 and its output equals the uninterrupted run's, bit
for bit (the /grid and /particles datasets). The output of the "output" case is the uninterrupted
run's. A second signal prints one line of its own and loses nothing.

Marked no_valgrind: these look at process trees and signals.
"""
import os
import re
import signal
import time
from pathlib import Path

import h5py
import pytest

from conftest import SANITIZER, SLOW_STEPS, STOPPABLE_RUN, finished, rank_pids, run, slow_except, start

pytestmark = pytest.mark.no_valgrind

TIMEOUT = 120 if SANITIZER else 60
LONG, SLOW = STOPPABLE_RUN, SLOW_STEPS  # tests/conftest.py says why 12 ms a step
NAN_SLOW = ["-pic_test_fault_kind", "nan", "-pic_test_fault_step", 5, "-pic_test_fault_retries", 20,
            "-pic_ts_max_reject", 30, "-pic_test_sleep", 0.2]
NAN_HOOK = ["-pic_test_fault_kind", "nan", "-pic_test_fault_step", 10, "-pic_test_fault_retries", 3,
            "-pic_test_raise_in_retry", 2]
SIGNALS = {"INT": signal.SIGINT, "TERM": signal.SIGTERM, "HUP": signal.SIGHUP}

# point: (options, what the test waits for before it signals (None: the program raises it), the
# words of the message before "after step", what holds the state, the step it must be (None: >= 50),
# whether a second signal is expected)
POINTS = {
    "steps": (LONG + SLOW, r"^(\d+) TS dt", 50, "", "checkpoint", None, False),
    "retries": (LONG + NAN_SLOW, r"^(\d+) TS step rejected", 5, "while retrying a failed step ", "checkpoint", 5, False),
    "retries-hook": (LONG + NAN_HOOK, None, None, "while retrying a failed step ", "checkpoint", 10, False),
    "periodic-checkpoint": (LONG + ["-pic_checkpoint_interval", 100, "-pic_test_raise_in_write", "checkpoint",
                                    "-pic_test_raise_in_write_count", 2], None, None, "while writing the checkpoint ",
                            "checkpoint", 200, False),
    "output": (LONG + ["-pic_test_raise_in_write", "output"], None, None, "while writing the output ", "output", None, False),
    "second-in-checkpoint": (LONG + SLOW + ["-pic_test_raise_in_write", "checkpoint"], r"^(\d+) TS dt", 50, "",
                             "checkpoint", None, True),
    "second-in-checkpoint-retries": (LONG + NAN_HOOK + ["-pic_test_raise_in_write", "checkpoint"], None, None,
                                     "while retrying a failed step ", "checkpoint", 10, True),
}

CASES = [(p, s, 1) for p in POINTS for s in SIGNALS] + [
    ("steps", "TERM", 2), ("steps", "HUP", 2), ("retries", "INT", 2), ("retries-hook", "HUP", 2),
    ("periodic-checkpoint", "INT", 2), ("output", "TERM", 2), ("output", "HUP", 2),
    ("second-in-checkpoint", "TERM", 2), ("second-in-checkpoint-retries", "INT", 2),
]


def signal_run(args, ranks, cwd, wait, sig):
    """Runs picgas; if wait = (pattern, step), sends sig (to the program on 1 rank, to rank 1 on 2)
    once a stdout line matches pattern with a number >= step. Returns (returncode, stdout, stderr)."""
    p = start(args, ranks, cwd)
    lines = []
    try:
        if wait:
            pattern, step = wait
            t0 = time.time()
            for ln in p.stdout:
                lines.append(ln)
                m = re.match(pattern, ln)
                if m and int(m.group(1)) >= step:
                    break
                assert time.time() - t0 < TIMEOUT, "no step %d within %ds" % (step, TIMEOUT)
            else:
                pytest.fail("the run ended before step %d:\n%s" % (step, "".join(lines[-5:])))
            if ranks == 1:
                os.kill(p.pid, sig)
            else:
                pids = rank_pids(p.pid)
                assert sorted(pids) == list(range(ranks)), pids
                os.kill(pids[1], sig)
        out, err = p.communicate(timeout=TIMEOUT)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    finished(p)
    return p.returncode, "".join(lines) + out, err


def datasets(path):
    """The /grid and /particles datasets of an HDF5 file: {name: bytes, dtype, shape}."""
    out = {}
    with h5py.File(str(path), "r") as f:
        for g in ("grid", "particles"):
            for k in f[g]:
                d = f[g][k][...]
                out["/%s/%s" % (g, k)] = (d.dtype.str, d.shape, d.tobytes())
    return out


def assert_same_numerics(a, b):
    da, db = datasets(a), datasets(b)
    assert sorted(da) == sorted(db) and da, (sorted(da), sorted(db))
    for k in da:
        assert da[k] == db[k], "dataset %s differs from the uninterrupted run's" % k


def assert_no_temporaries(d):
    left = [p.name for p in Path(d).rglob("*") if ".tmp" in p.name]
    assert not left, "temporary files left behind: %s" % left


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    """The uninterrupted run's output, per rank count."""
    cache = {}

    def get(ranks):
        if ranks not in cache:
            d = tmp_path_factory.mktemp("full")
            run([a for a in LONG if a != "-pic_ts_monitor"] + ["-pic_output", "full.h5"], ranks=ranks, cwd=d,
                timeout=TIMEOUT)
            cache[ranks] = d / "full.h5"
        return cache[ranks]
    return get


@pytest.mark.parametrize("point,sig,ranks", slow_except(CASES, unpack=True),
                         ids=["%s-SIG%s-%drank" % c for c in CASES])
def test_signal_leaves_the_output_or_a_checkpoint(tmp_path, full, point, sig, ranks):
    args, pattern, step, words, holder, kstep, second = POINTS[point]
    signum = SIGNALS[sig]
    ck = tmp_path / "ck.h5"
    extra = ["-pic_checkpoint_file", ck, "-pic_output", "out.h5"]
    if pattern is None:  # the program raises it: on rank 1 only on 2 ranks
        extra += ["-pic_test_raise_signal", sig] + (["-pic_test_raise_rank", 1] if ranks > 1 else [])
    rc, out, err = signal_run(args + extra, ranks, tmp_path, (pattern, step) if pattern else None, signum)
    assert rc != 0, out + err
    assert "PETSC ERROR" not in err, err
    lines = [ln for ln in err.splitlines() if ln.startswith("picgas: error:")]
    assert len(lines) == 1, err
    again = [ln for ln in err.splitlines() if ln.startswith("picgas: signal received again")]
    assert len(again) == (1 if second else 0), err
    if second:
        assert again[0] == "picgas: signal received again: finishing the checkpoint, then stopping"
    assert "steps=" not in out
    assert_no_temporaries(tmp_path)
    if holder == "output":
        m = re.search(r"interrupted by (SIG\w+) %safter step (\d+) \(t = [^)]*\): the output '(\S+)' is complete$"
                      % re.escape(words), lines[0])
        assert m, lines[0]
        assert m.group(1) == "SIG" + sig and m.group(3) == "out.h5"
        with h5py.File(str(tmp_path / "out.h5"), "r") as f:
            assert int(f.attrs["steps"]) == int(m.group(2))
        assert_same_numerics(tmp_path / "out.h5", full(ranks))
        return
    m = re.search(r"interrupted by (SIG\w+) %safter step (\d+) \(t = [^)]*\): the checkpoint is in (\S+); "
                  r"continue with -pic_restart (\S+)$" % re.escape(words), lines[0])
    assert m, lines[0]
    assert m.group(1) == "SIG" + sig and m.group(3) == m.group(4) == str(ck)
    k = int(m.group(2))
    assert k == kstep if kstep is not None else k >= 50
    assert not (tmp_path / "out.h5").exists(), "a run stopped before its end has no output"
    with h5py.File(str(ck), "r") as f:
        assert int(f.attrs["step"]) == k
    res = run(["-pic_restart", ck], ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
    assert res.summary["restart_step"] == k
    assert_same_numerics(tmp_path / "out.h5", full(ranks))
    assert_no_temporaries(tmp_path)


def test_signals_not_caught_keep_their_default_action(tmp_path):
    """-pic_catch_signals 0: a SIGTERM inside the output write ends the program by the signal, as
    without picgas's handlers (no message, no output under the final name)."""
    rc, out, err = signal_run(LONG + ["-pic_catch_signals", 0, "-pic_test_raise_in_write", "output", "-pic_output",
                                      "out.h5"], 1, tmp_path, None, None)
    assert rc == -signal.SIGTERM, (rc, err)
    assert not (tmp_path / "out.h5").exists()
