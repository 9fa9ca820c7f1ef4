"""The built-in monitors (-pic_monitor_totals, -pic_monitor_extrema; PICMonitorSet() in
src/monitor.c): one line after set-up and one after every step, with the numbers of the summary
line at the end, also into a file through a PETSc viewer (ascii:FILE)."""
import re

import pytest

from conftest import load, run

ARGS = ["-pic_scene", "sod", "-pic_da_grid_x", 50, "-pic_ppc", 10, "-pic_ts_max_time", 0.05]


def parse(lines, what):
    out = []
    for ln in lines:
        m = re.match(r"\s*pic step (\d+) time (\S+) %s (.*)$" % what, ln)
        if m:
            out.append((int(m.group(1)), float(m.group(2)), m.group(3).split()))
    return out


def test_totals_monitor_follows_every_step(tmp_path):
    res = run(ARGS + ["-pic_monitor_totals"], cwd=tmp_path)
    rows = parse(res.stdout.splitlines(), "dt")
    steps = res.summary["steps"]
    assert [r[0] for r in rows] == list(range(steps + 1))
    assert rows[-1][1] == res.summary["time"] and rows[0][1] == 0.0
    times = [r[1] for r in rows]
    assert times == sorted(times)
    last = dict(zip(rows[-1][2][1::2], rows[-1][2][2::2]))
    assert float(last["mass_rel_change"]) == res.summary["mass_rel_change"] == 0.0
    assert float(last["energy_rel_change"]) == res.summary["energy_rel_change"]


@pytest.mark.slow
def test_extrema_monitor_into_a_file(tmp_path):
    """Its last line has the extrema of the final state (those of the HDF5 output, to the 7
    digits printed); every line lies in the range Sod's tube allows: density within the initial
    states up to the counting noise of 10 particles per cell, velocity from 0 to u* = 0.93 plus
    the start-up overshoot (1.34 at t = 0.02), pressure within the initial states."""
    res = run(ARGS + ["-pic_monitor_extrema", "ascii:extrema.txt", "-pic_output", "out.h5"], cwd=tmp_path)
    assert "pic step" not in res.stdout
    rows = parse((tmp_path / "extrema.txt").read_text().splitlines(), "rho")
    assert len(rows) == res.summary["steps"] + 1
    for _, _, v in rows:
        rmin, rmax, umin, umax, pmin, pmax = float(v[0]), float(v[1]), float(v[3]), float(v[4]), float(v[6]), float(v[7])
        assert 0.125 * 0.8 <= rmin <= rmax <= 1.0 * 1.2
        assert -0.05 < umin <= umax < 1.5
        assert 0.09 < pmin <= pmax <= 1.0 + 1e-9
    out = load(tmp_path / "out.h5")
    v = rows[-1][2]
    for k, lo, hi in (("rho", 0, 1), ("u", 3, 4), ("p", 6, 7)):
        assert float(v[lo]) == pytest.approx(out.grid[k].min(), rel=1e-6, abs=1e-12), k
        assert float(v[hi]) == pytest.approx(out.grid[k].max(), rel=1e-6), k


def test_monitor_when_the_step_limit_stops_the_run(tmp_path):
    res = run(["-pic_ts_max_steps", 2, "-pic_da_grid_x", 20, "-pic_ppc", 5, "-pic_monitor_totals"], cwd=tmp_path)
    assert [r[0] for r in parse(res.stdout.splitlines(), "dt")] == [0, 1, 2]
