"""The history of a run (-pic_history, -pic_history_csv FILE, -pic_history_interval N; src/history.c):
one record after set-up, every N steps and at the last step, of the step, time, step length, the
totals (mass, momentum, kinetic, internal, total energy), what came in through the open ends, the
balance residuals and the extrema; kept for /history of the final output and /picgas/history of the
time series, and written as CSV as the run goes.

What is checked: on a closed scene the mass column is the same number in every record and the
total energy stays to round-off; on open ends the balance residual stays to round-off while the
energy changes by much more; the last record is the final output's state (its attributes and
fields); the CSV holds the datasets' numbers bit for bit; the interval picks those records of an
every-step history; 1 and 2 ranks agree; a killed run leaves whole CSV lines; bad input is one
clear error before the run.

Across a restart (the checkpoint's /checkpoint/history): the restarted run's /history, the series'
/picgas/history and the CSV file are the uninterrupted run's bit for bit (byte for byte), on 1 rank,
2 ranks and from 1 to 2 and 2 to 1 ranks; the checkpoint's records are the uninterrupted run's up
to its step, its own step's included; an interval changed at the restart keeps the old records
and continues on the new one; a restart without the history options writes none and leaves the
CSV file alone; a damaged history is one error naming the dataset, before anything is written; a
checkpoint without records (an older picgas's) starts the history at its step.
"""
import csv
import os
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

from conftest import BUILD_DIR, load, need_tool, run, slow_except, slow_except_ids, start
from test_errors import _checksum, check_failed_cleanly  # the checkpoint checksum (src/checkpoint.c)

BLAST = ["-pic_scene", "blastwave", "-pic_da_grid_x", 100, "-pic_ppc", 10]
OPEN = ["-pic_scene", "sod", "-pic_bc_left", "outflow", "-pic_bc_right", "outflow", "-pic_ts_max_time", 0.5,
        "-pic_da_grid_x", 100, "-pic_ppc", 20]
COLUMNS = ["step", "t", "dt", "mass", "momentum", "kinetic", "internal", "energy", "mass_in", "energy_in",
           "mass_residual", "energy_residual", "rho_min", "rho_max", "u_min", "u_max", "p_min", "p_max"]
VALIDATOR = os.environ.get("PICGAS_OPENPMD_CHECK", str(BUILD_DIR / "test-tools" / "bin" / "openPMD_check_h5"))


def history(h5, group="history"):
    """The columns of a history group as a dict of arrays."""
    with h5py.File(str(h5), "r") as f:
        return {k: f[group][k][...] for k in f[group]}


def read_csv(path):
    """(header, dict of float arrays) of a history CSV file; every line has every column."""
    with open(path, newline="") as fp:
        rows = list(csv.reader(fp))
    header = rows[0]
    assert all(len(r) == len(header) for r in rows[1:]), "a CSV line with a missing column"
    return header, {k: np.array([float(r[i]) for r in rows[1:]]) for i, k in enumerate(header)}


@pytest.fixture(scope="module")
def closed(tmp_path_factory):
    """The blast wave (walls at both ends), individual scheme, with every output of the history."""
    d = tmp_path_factory.mktemp("closed")
    res = run(BLAST + ["-pic_history", "-pic_history_csv", d / "h.csv", "-pic_output", d / "out.h5",
                       "-pic_output_series", d / "s.h5", "-pic_output_interval", 1000], cwd=d)
    return res.summary, d


def test_columns_and_steps(closed):
    """Every column, one record per step from 0 to the last, t increasing, dt the step just taken
    (0 at step 0): its sum is the time."""
    summary, d = closed
    h = history(d / "out.h5")
    assert sorted(h) == sorted(COLUMNS + ["rho_particle_min"])
    n = summary["steps"] + 1
    assert all(v.shape == (n,) for v in h.values())
    assert np.array_equal(h["step"], np.arange(n))
    assert h["dt"][0] == 0 and np.all(np.diff(h["t"]) > 0)
    assert np.allclose(h["dt"][1:], np.diff(h["t"]), rtol=1e-12, atol=0)
    assert abs(np.sum(h["dt"]) - h["t"][-1]) < 1e-14


def test_closed_mass_exact_energy_round_off(closed):
    """Between walls: the mass column is one number, the total energy changes by round-off only
    (measured 3.3e-15 over 507 steps), the residual columns say so, nothing comes in; kinetic and
    internal energy add up to the total while the kinetic energy grows from 0 (the blast)."""
    _, d = closed
    h = history(d / "out.h5")
    assert np.all(h["mass"] == h["mass"][0]) and np.all(h["mass_residual"] == 0)
    e0 = h["energy"][0]
    assert np.max(np.abs(h["energy"] - e0)) / e0 < 1e-13
    assert np.max(np.abs(h["energy_residual"])) < 1e-13
    assert np.array_equal(h["energy_residual"], (h["energy"] - e0 - h["energy_in"]) / e0)
    assert np.all(h["mass_in"] == 0) and np.all(h["energy_in"] == 0)
    assert np.max(np.abs(h["kinetic"] + h["internal"] - h["energy"])) / e0 < 1e-12
    assert h["kinetic"][0] == 0 and h["kinetic"][-1] > 0.05 * e0


def test_last_record_is_the_final_output(closed):
    """The last record: the output's time, steps, mass and energy (and what came in) exactly, its
    extrema those of the written fields, the smallest particle density that of the particles."""
    _, d = closed
    h = history(d / "out.h5")
    out = load(d / "out.h5")
    a = out.attrs
    assert (h["t"][-1], h["step"][-1]) == (a["time"], a["steps"])
    assert (h["mass"][-1], h["energy"][-1]) == (a["mass_final"], a["energy_final"])
    assert (h["mass"][0], h["energy"][0]) == (a["mass_initial"], a["energy_initial"])
    assert (h["mass_in"][-1], h["energy_in"][-1]) == (a["mass_in"], a["energy_in"])
    for q in ("rho", "u", "p"):
        assert (h[q + "_min"][-1], h[q + "_max"][-1]) == (out.grid[q].min(), out.grid[q].max()), q
    assert h["rho_particle_min"][-1] == out.particles["rho"].min()


def test_csv_equals_datasets(closed):
    """The CSV file: a header with the columns in order, then the datasets' numbers bit for bit."""
    _, d = closed
    h = history(d / "out.h5")
    header, c = read_csv(d / "h.csv")
    assert header == COLUMNS + ["rho_particle_min"]
    for k in header:
        assert np.array_equal(c[k], h[k]), k


def test_series_holds_the_history(closed):
    """The time series has the same history under /picgas/history, outside openPMD's /data, and
    the openPMD validator still reports no error."""
    _, d = closed
    h, s = history(d / "out.h5"), history(d / "s.h5", "picgas/history")
    assert sorted(s) == sorted(h)
    for k in h:
        assert np.array_equal(s[k], h[k]), k
    need_tool(VALIDATOR, "openPMD validator", "it")
    p = subprocess.run([VALIDATOR, "-i", str(d / "s.h5")], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert p.returncode == 0 and "Result: 0 Errors" in p.stdout, p.stdout


def test_open_ends_balance(tmp_path):
    """Sod between two outflow ends to t = 0.5: gas leaves (mass_in < 0) and the total energy
    changes by several percent, while the balance residual stays at round-off in every record
    (measured 1e-15)."""
    run(OPEN + ["-pic_history", "-pic_output", tmp_path / "out.h5"], cwd=tmp_path)
    h = history(tmp_path / "out.h5")
    a = load(tmp_path / "out.h5").attrs
    e0, m0 = h["energy"][0], h["mass"][0]
    assert h["mass_in"][-1] < -0.01 * m0 and abs(h["energy_in"][-1]) > 0.01 * e0
    assert np.max(np.abs(h["energy"] - e0)) > 0.01 * e0
    assert np.max(np.abs(h["energy_residual"])) < 1e-12
    assert np.max(np.abs(h["mass_residual"])) < 1e-13
    assert (h["mass_in"][-1], h["energy_in"][-1]) == (a["mass_in"], a["energy_in"])


@pytest.mark.slow
def test_interval_and_csv_only(tmp_path):
    """-pic_history_interval 7 with the CSV file only: the records of steps 0, 7, 14, ... and the
    last, each equal to that step's record of an every-step history (the history changes no
    result); without -pic_history the output has no /history."""
    every, sparse = tmp_path / "every.csv", tmp_path / "sparse.csv"
    run(BLAST + ["-pic_history_csv", every, "-pic_ts_max_steps", 60], cwd=tmp_path)
    run(BLAST + ["-pic_history_csv", sparse, "-pic_history_interval", 7, "-pic_ts_max_steps", 60,
                 "-pic_output", tmp_path / "out.h5"], cwd=tmp_path)
    _, e = read_csv(every)
    _, s = read_csv(sparse)
    assert list(s["step"]) == list(range(0, 60, 7)) + [60]
    idx = s["step"].astype(int)
    for k in e:
        assert np.array_equal(s[k], e[k][idx]), k
    with h5py.File(str(tmp_path / "out.h5"), "r") as f:
        assert "history" not in f and "grid" in f


def test_lagrange_has_no_particle_density(tmp_path):
    """A scheme without particles: no rho_particle_min column; mass exact and energy to round-off
    between walls from the scheme's own totals."""
    run(["-pic_scene", "sod", "-pic_scheme", "lagrange", "-pic_da_grid_x", 100, "-pic_history",
         "-pic_output", tmp_path / "out.h5"], cwd=tmp_path)
    h = history(tmp_path / "out.h5")
    assert sorted(h) == sorted(COLUMNS)
    assert np.all(h["mass"] == h["mass"][0])
    assert np.max(np.abs(h["energy_residual"])) < 1e-13


@pytest.mark.slow
def test_ranks_agree(tmp_path):
    """1 and 2 ranks (open ends, 370 steps): the same steps, every column to round-off (measured:
    at most 1.5e-14 of the column's largest value, in u_min and dt; the residuals within 1e-15)."""
    hs = {}
    for r in (1, 2):
        run(OPEN + ["-pic_history", "-pic_output", tmp_path / ("out%d.h5" % r)], ranks=r, cwd=tmp_path)
        assert load(tmp_path / ("out%d.h5" % r)).attrs["ranks"] == r
        hs[r] = history(tmp_path / ("out%d.h5" % r))
    a, b = hs[1], hs[2]
    assert np.array_equal(a["step"], b["step"])
    for k in a:
        scale = max(np.max(np.abs(a[k])), 1e-300)
        tol = 1e-13 if k.endswith("residual") else 1e-12 * scale
        assert np.max(np.abs(a[k] - b[k])) <= tol, (k, np.max(np.abs(a[k] - b[k])))


@pytest.mark.slow
def test_killed_run_leaves_whole_csv_lines(tmp_path):
    """SIGKILL during a long run: the CSV file has its header and every record written so far, each
    line whole (flushed every record)."""
    path = tmp_path / "k.csv"
    p = start(["-pic_da_grid_x", 100, "-pic_ppc", 50, "-pic_ts_max_time", 10, "-pic_history_csv", path], 1, tmp_path)
    deadline = time.time() + 120
    while time.time() < deadline and (not path.exists() or path.stat().st_size < 50_000):
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGKILL)
    p.communicate()
    text = path.read_text()
    assert text.endswith("\n") and len(text) >= 50_000, len(text)
    header, c = read_csv(path)
    assert header[0] == "step" and len(c["step"]) > 50
    assert np.array_equal(c["step"], np.arange(len(c["step"])))
    assert np.all(c["mass"] == c["mass"][0])


@pytest.mark.slow
def test_restart_history(tmp_path):
    """A restart may add -pic_history (an output option): its records start at the checkpoint's
    step, the balance residual continues from the run's start (round-off), and its last record
    is the same as the one of a run without the stop."""
    ck = tmp_path / "ck.h5"
    run(BLAST + ["-pic_history", "-pic_ts_max_steps", 60, "-pic_output", tmp_path / "ref.h5"], cwd=tmp_path)
    run(BLAST + ["-pic_ts_max_steps", 30, "-pic_checkpoint_interval", 30, "-pic_checkpoint_file", ck], cwd=tmp_path)
    run(["-pic_restart", ck, "-pic_ts_max_steps", 60, "-pic_history", "-pic_output", tmp_path / "out.h5"], cwd=tmp_path)
    h, ref = history(tmp_path / "out.h5"), history(tmp_path / "ref.h5")
    assert list(h["step"]) == list(range(30, 61))
    for k in ref:
        if k != "dt":  # 0 at a history's first record
            assert np.array_equal(h[k], ref[k][30:]), k
    assert np.array_equal(h["dt"][1:], ref["dt"][31:])


BAD = [
    (["-pic_history", "-pic_history_interval", -2], "-pic_history_interval -2 is out of range: need >= 1 steps"),
    (["-pic_history", "-pic_history_interval", 0], "-pic_history_interval 0 is out of range: need >= 1 steps"),
    (["-pic_history_interval", 5], "-pic_history_interval needs -pic_history or -pic_history_csv FILE"),
    (["-pic_history_csv", "nodir/h.csv"], "cannot write -pic_history_csv 'nodir/h.csv': No such file or directory"),
    (["-pic_history_csv", "."], "-pic_history_csv '.' is a directory"),
    (["-pic_history", "maybe"], "-pic_history maybe: give 1 or 0"),
]


@pytest.mark.parametrize("args, text", slow_except(BAD, BAD[0], unpack=True))
def test_bad_input(tmp_path, args, text):
    """One line 'picgas: error: ...' naming the option, before the run, and nothing written."""
    r = run(BLAST + args + ["-pic_output", "out.h5"], cwd=tmp_path, check=False)
    assert r.returncode != 0
    lines = [ln for ln in (r.stdout + r.stderr).splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("picgas: error: ") and text in lines[0], lines
    assert not list(tmp_path.iterdir())


# ---------------------------------------------------------------------------------------------
# The history across a restart. BLAST (walls at both ends, individual scheme) runs 60 steps; the
# interrupted run stops after 45 with a checkpoint every 20 (the last at step 40) and is restarted
# to step 60. The blast wave's state is the same bit for bit on 1 and 2 ranks (so is its history,
# summed over the ranks as the totals are), which makes the runs across rank counts comparable bit
# for bit too.

STOP = ["-pic_ts_max_steps", 45, "-pic_checkpoint_interval", 20]
# (every restart here gets its own -pic_checkpoint_file: it would write the checkpoint's own at
# step 60, with the checkpoint's options)


def records(h):
    """{step: tuple of the bit patterns of a history's record} of a dict of columns."""
    keys = sorted(h)
    return {int(s): tuple(h[k][i].tobytes() for k in keys) for i, s in enumerate(h["step"])}


def assert_same_history(h, ref):
    assert sorted(h) == sorted(ref)
    for k in ref:
        assert h[k].dtype == ref[k].dtype and h[k].tobytes() == ref[k].tobytes(), (k, h[k], ref[k])


def full_run(d, interval=1, ranks=1, series=True):
    """The uninterrupted run: (its /history, CSV bytes, series /picgas/history or None)."""
    args = BLAST + ["-pic_history", "-pic_history_csv", d / "ref.csv", "-pic_history_interval", interval,
                    "-pic_ts_max_steps", 60, "-pic_output", d / "ref.h5"]
    run(args + (["-pic_output_series", d / "ref-s.h5"] if series else []), ranks=ranks, cwd=d)
    return (history(d / "ref.h5"), (d / "ref.csv").read_bytes(),
            history(d / "ref-s.h5", "picgas/history") if series else None)


@pytest.fixture(scope="module")
def every_step(tmp_path_factory):
    """The uninterrupted run with a record every step (1 rank)."""
    return full_run(tmp_path_factory.mktemp("every"))


@pytest.fixture(scope="module")
def stopped(tmp_path_factory):
    """The run stopped after 45 steps with -pic_history and a CSV file: (dir, checkpoint of step 40,
    the CSV file as the run left it). A restart from it gets its own -pic_checkpoint_file (the
    checkpoint's options have this one, every 20 steps)."""
    d = tmp_path_factory.mktemp("stopped")
    run(BLAST + ["-pic_history", "-pic_history_csv", d / "h.csv", "-pic_checkpoint_file", d / "ck.h5"] + STOP,
        cwd=d)
    return d, d / "ck.h5", (d / "h.csv").read_bytes()


@pytest.mark.parametrize("interval", slow_except([1, 7]))  # three runs and the every-step fixture: over a second
def test_restart_continues_the_history(tmp_path, every_step, interval):
    """Interval 1 and 7 on 1 rank: the checkpoint's records are the uninterrupted run's up to step
    40, then that step's own (with interval 7 a record of the checkpoint only, equal to the every-
    step run's: the restart drops it, 40 is no multiple of 7); the restarted run's /history, its
    series' /picgas/history and its CSV file are the uninterrupted run's, bit for bit and byte for
    byte, and no temporary is left."""
    ref, ref_csv, ref_series = every_step if interval == 1 else full_run(tmp_path, interval)
    ck = tmp_path / "ck.h5"
    opts = ["-pic_history", "-pic_history_csv", tmp_path / "h.csv", "-pic_history_interval", interval,
            "-pic_output_series", tmp_path / "s.h5", "-pic_checkpoint_file", ck]
    run(BLAST + opts + STOP, cwd=tmp_path)
    saved = records(history(ck, "checkpoint/history"))
    want = {s: r for s, r in records(ref).items() if s < 40}
    assert {s: r for s, r in saved.items() if s < 40} == want and max(saved) == 40
    assert saved[40] == records(every_step[0])[40]
    run(["-pic_restart", ck, "-pic_ts_max_steps", 60, "-pic_output", tmp_path / "out.h5", "-pic_checkpoint_file",
         tmp_path / "ck1.h5"], cwd=tmp_path)
    assert_same_history(history(tmp_path / "out.h5"), ref)
    assert_same_history(history(tmp_path / "s.h5", "picgas/history"), ref_series)
    assert (tmp_path / "h.csv").read_bytes() == ref_csv
    assert not list(tmp_path.glob("*.tmp")), list(tmp_path.glob("*.tmp"))


@pytest.mark.parametrize("ck_ranks,ranks", slow_except([(2, 1), (2, 2), (1, 2)], unpack=True))
def test_restart_on_ranks(tmp_path, ck_ranks, ranks):
    """A checkpoint of ck_ranks ranks continued on ranks: the uninterrupted runs on both rank
    counts have the same history (the premise), and the restarted run's /history and CSV are it,
    bit for bit and byte for byte."""
    ref, ref_csv, _ = full_run(tmp_path, ranks=ck_ranks, series=False)
    if ranks != ck_ranks:
        other = tmp_path / "other"
        other.mkdir()
        h2, csv2, _ = full_run(other, ranks=ranks, series=False)
        assert_same_history(h2, ref)
        assert csv2 == ref_csv
    ck = tmp_path / "ck.h5"
    run(BLAST + ["-pic_history", "-pic_history_csv", tmp_path / "h.csv", "-pic_checkpoint_file", ck] + STOP,
        ranks=ck_ranks, cwd=tmp_path)
    res = run(["-pic_restart", ck, "-pic_ts_max_steps", 60, "-pic_output", tmp_path / "out.h5", "-pic_checkpoint_file",
               tmp_path / "ck1.h5"], ranks=ranks, cwd=tmp_path)
    assert res.summary["ranks"] == ranks and res.summary["restart_step"] == 40
    assert_same_history(history(tmp_path / "out.h5"), ref)
    assert (tmp_path / "h.csv").read_bytes() == ref_csv


@pytest.mark.slow
def test_restart_changes_the_interval(tmp_path, every_step):
    """A checkpoint of a CSV-only history every 7 steps (records 0, 7, ..., 35 and the
    checkpoint's step 40), restarted with -pic_history -pic_history_interval 8: the old records as
    they were, 40 (a multiple of 8: the checkpoint's own record kept, its dt the step before it),
    then every 8th step and the last; every record is the every-step run's of its step, bit for
    bit, and the CSV file holds the same numbers."""
    ck = tmp_path / "ck.h5"
    run(BLAST + ["-pic_history_csv", tmp_path / "h.csv", "-pic_history_interval", 7, "-pic_checkpoint_file", ck]
        + STOP, cwd=tmp_path)
    run(["-pic_restart", ck, "-pic_history", "-pic_history_interval", 8, "-pic_ts_max_steps", 60, "-pic_output",
         tmp_path / "out.h5", "-pic_checkpoint_file", tmp_path / "ck1.h5"], cwd=tmp_path)
    h = history(tmp_path / "out.h5")
    assert list(h["step"]) == [0, 7, 14, 21, 28, 35, 40, 48, 56, 60]
    every = records(every_step[0])
    assert all(every[s] == r for s, r in records(h).items())
    _, c = read_csv(tmp_path / "h.csv")
    for k in h:
        assert np.array_equal(c[k], h[k]), k
    # a restart that takes no step: the record of the checkpoint's step (its last) is made again,
    # with the length of the step before it from the checkpoint
    run(["-pic_restart", ck, "-pic_history", "-pic_ts_max_steps", 40, "-pic_output", tmp_path / "none.h5",
         "-pic_checkpoint_file", tmp_path / "ck2.h5"], cwd=tmp_path)
    h = history(tmp_path / "none.h5")
    assert list(h["step"]) == [0, 7, 14, 21, 28, 35, 40] and h["dt"][-1] > 0
    assert all(every[s] == r for s, r in records(h).items())


@pytest.mark.slow
def test_restart_without_history(tmp_path, stopped):
    """-pic_history 0 -pic_history_csv none on a checkpoint of a run with both: no /history, and
    the CSV file the checkpoint's run left is not touched. A checkpoint of a run with an interval
    restarts so too (its -pic_history_interval, among the restored options, is no error)."""
    d, ck, csv_bytes = stopped
    run(["-pic_restart", ck, "-pic_history", 0, "-pic_history_csv", "none", "-pic_ts_max_steps", 60,
         "-pic_output", tmp_path / "out.h5", "-pic_checkpoint_file", tmp_path / "new-ck.h5"], cwd=tmp_path)
    with h5py.File(str(tmp_path / "out.h5"), "r") as f:
        assert "history" not in f and "grid" in f
    assert (d / "h.csv").read_bytes() == csv_bytes
    ck7 = tmp_path / "ck7.h5"
    run(BLAST + ["-pic_history_csv", tmp_path / "h7.csv", "-pic_history_interval", 7, "-pic_checkpoint_file", ck7]
        + STOP, cwd=tmp_path)
    before = (tmp_path / "h7.csv").read_bytes()
    run(["-pic_restart", ck7, "-pic_history_csv", "none", "-pic_ts_max_steps", 60, "-pic_output", tmp_path / "o7.h5",
         "-pic_checkpoint_file", tmp_path / "new-ck7.h5"], cwd=tmp_path)
    assert (tmp_path / "h7.csv").read_bytes() == before


def _set(col, change):
    """column col of /checkpoint/history changed by change(values) (in place), its checksum made
    to match, so that only the check of the values can tell"""
    def make(f):
        ds = f["checkpoint/history/" + col]
        v = ds[...]
        change(v)
        ds[...] = v
        ds.attrs["checksum"] = np.bytes_(_checksum(v, "/checkpoint/history/" + col))
    return make


def _bit_rot(f):
    ds = f["checkpoint/history/mass"]
    v = ds[...]
    v[3] = np.nextafter(v[3], 2 * v[3])
    ds[...] = v


def _shorter(f):
    v = f["checkpoint/history/t"][...][:-1]
    del f["checkpoint/history/t"]
    f["checkpoint/history/t"] = v
    f["checkpoint/history/t"].attrs["checksum"] = np.bytes_(_checksum(v, "/checkpoint/history/t"))


def _missing(f):
    del f["checkpoint/history/energy"]


DAMAGED = [
    ("bit-rot", _bit_rot, ["corrupted", "checksum of dataset /checkpoint/history/mass"]),
    ("nan", _set("u_max", lambda v: v.__setitem__(2, np.nan)), ["damaged", "/checkpoint/history/u_max[2] = nan", "out of range"]),
    ("missing-column", _missing, ["damaged", "no dataset /checkpoint/history/energy"]),
    ("shorter-column", _shorter, ["damaged", "dataset /checkpoint/history/t has 40 values, expected 41"]),
    ("steps-not-increasing", _set("step", lambda v: v.__setitem__(5, v[4])), ["damaged", "/checkpoint/history/step is not whole increasing steps", "record 5"]),
    ("step-not-whole", _set("step", lambda v: v.__setitem__(3, 2.5)), ["damaged", "/checkpoint/history/step is not whole increasing steps"]),
    ("step-past-the-checkpoint", _set("step", lambda v: v.__setitem__(-1, 41)), ["damaged", "/checkpoint/history/step[40] = 41", "<= 40"]),
    ("last-record-not-its-step", _set("t", lambda v: v.__setitem__(-1, np.nextafter(v[-1], 0))),
     ["damaged", "the last record of /checkpoint/history", "not of the checkpoint's step 40"]),
]


# every row slow: the stopped run, the refused restart and the restart without the history take over a second
@pytest.mark.parametrize("make,fragments", slow_except_ids(DAMAGED))
def test_damaged_history(tmp_path, stopped, make, fragments):
    """A damaged history in the checkpoint: one error line naming -pic_restart, the file and the
    dataset (and how to restart without the records), exit status non-zero, before anything is
    written: no output, no checkpoint, no temporary, the CSV file as the checkpoint's run left it.
    Without the history options the same file restarts."""
    d, ck, csv_bytes = stopped
    bad = tmp_path / "ck.h5"
    bad.write_bytes(ck.read_bytes())
    with h5py.File(str(bad), "r+") as f:
        make(f)
    res = run(["-pic_restart", "ck.h5", "-pic_ts_max_steps", 60, "-pic_output", "out.h5", "-pic_checkpoint_file",
               "new-ck.h5"], cwd=tmp_path, check=False)
    check_failed_cleanly(res, ["-pic_restart 'ck.h5' is"] + fragments + ["-pic_history 0 -pic_history_csv none"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ck.h5"]
    assert (d / "h.csv").read_bytes() == csv_bytes
    run(["-pic_restart", "ck.h5", "-pic_history", 0, "-pic_history_csv", "none", "-pic_ts_max_steps", 60,
         "-pic_output", "out.h5", "-pic_checkpoint_file", "new-ck.h5"], cwd=tmp_path)
    assert (tmp_path / "out.h5").exists() and (d / "h.csv").read_bytes() == csv_bytes


@pytest.mark.slow
def test_checkpoint_without_records(tmp_path, stopped, every_step):
    """The checkpoint as an older picgas wrote it (the same file without /checkpoint/history):
    the restart with the history options says so (PetscInfo) and starts the history at its step
    40, as a restart that adds -pic_history does: the records of steps 40 to 60 are the
    uninterrupted run's, but for the first one's dt (0, the length of no step), and the CSV file
    starts there."""
    _, ck, _ = stopped
    old = tmp_path / "old.h5"
    old.write_bytes(ck.read_bytes())
    with h5py.File(str(old), "r+") as f:
        del f["checkpoint/history"]
    res = run(["-pic_restart", old, "-pic_history_csv", tmp_path / "h.csv", "-pic_ts_max_steps", 60, "-pic_output",
               tmp_path / "out.h5", "-pic_checkpoint_file", tmp_path / "new-ck.h5", "-info", ":pic"], cwd=tmp_path)
    assert "holds no history records" in res.stdout and "starts at its step 40" in res.stdout
    h, ref = history(tmp_path / "out.h5"), every_step[0]
    assert list(h["step"]) == list(range(40, 61))
    for k in ref:
        assert np.array_equal(h[k][1:], ref[k][41:]), k
        if k != "dt":
            assert h[k][0] == ref[k][40], k
    assert h["dt"][0] == 0
    _, c = read_csv(tmp_path / "h.csv")
    assert list(c["step"]) == list(range(40, 61))
