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
"""
import csv
import os
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

from conftest import BUILD_DIR, load, need_tool, run, slow_except, start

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


@pytest.mark.parametrize("args, text", slow_except(BAD, BAD[0], BAD[3], unpack=True))
def test_bad_input(tmp_path, args, text):
    """One line 'picgas: error: ...' naming the option, before the run, and nothing written."""
    r = run(BLAST + args + ["-pic_output", "out.h5"], cwd=tmp_path, check=False)
    assert r.returncode != 0
    lines = [ln for ln in (r.stdout + r.stderr).splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("picgas: error: ") and text in lines[0], lines
    assert not list(tmp_path.iterdir())
