"""The time series (-pic_output_series FILE, src/series.c): iterations in the openPMD layout, written
as the run goes, with an XDMF file beside it.

- which steps are written: every -pic_output_interval steps, the first step at or after each of
  -pic_output_times (checked against a run that writes every step), the first and the last;
- what an iteration holds: its last one is the final output bit for bit, and every iteration
  carries the run's mass exactly and its total energy to round-off;
- the file is marked complete only when the run ends, and a restart continues the series with the
  same iterations as a run without the restart (bit for bit);
- the same series on 1 and 2 ranks (to round-off, as tests/test_parallel.py);
- the openPMD project's own validator (openPMD-validator, pip, installed by scripts/bootstrap.sh
  into BUILD_DIR/test-tools) finds no error and no warning in a series of 1 and of 2 ranks (the
  particlePatches it recommends are written);
- the XDMF file is well-formed and every dataset it names exists with the size it says, and
  ParaView's own XDMF reader (pvpython) reads every time step with the HDF5 file's values, on 1
  and 2 ranks;
- bad input is a clear error before the run.
"""
import json
import math
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

from conftest import BUILD_DIR, SLOW, load, need_tool, run, start

BASE = ["-pic_scene", "blastwave", "-pic_da_grid_x", 60, "-pic_ppc", 10]
VALIDATOR = Path(os.environ.get("PICGAS_OPENPMD_CHECK", BUILD_DIR / "test-tools" / "bin" / "openPMD_check_h5"))


def iterations(h5):
    with h5py.File(str(h5), "r") as f:
        return sorted(int(k) for k in f["data"])


def iteration(f, it):
    g = f["data"][str(it)]
    meshes = {k: g["meshes"][k][...] for k in g["meshes"]}
    parts = {}
    if "particles" in g:
        p = g["particles/gas"]
        parts = {"x": p["position/x"][...], "u": p["velocity/x"][...], "m": p["mass"][...],
                 "e": p["internal_energy"][...]}
        if "density" in p:
            parts["rho"] = p["density"][...]
    return dict(g.attrs), meshes, parts


def test_interval_and_final_state(tmp_path):
    """Iterations 0, 40, 80, ... and the last step; the last is the final output's state bit for
    bit; mass exact and total energy to 1e-13 in every iteration; status complete at the end."""
    ser, out = tmp_path / "s.h5", tmp_path / "out.h5"
    s = run(BASE + ["-pic_output_series", ser, "-pic_output_interval", 40, "-pic_output", out], cwd=tmp_path).summary
    n = s["steps"]
    assert iterations(ser) == sorted(set(list(range(0, n + 1, 40)) + [n]))
    final = load(out)
    with h5py.File(str(ser), "r") as f:
        assert f.attrs["picgas_status"] == b"complete"
        assert f.attrs["openPMD"] == b"1.1.0" and f.attrs["iterationEncoding"] == b"groupBased"
        a, meshes, parts = iteration(f, n)
        assert a["time"] == final.attrs["time"]
        for q in ("rho", "u", "p", "e"):
            assert np.array_equal(meshes[q], final.grid[q]), q
        for q in ("x", "u", "m", "e", "rho"):
            assert np.array_equal(parts[q], final.particles[q]), q
        assert np.array_equal(f["data"][str(n)]["picgas/faces"][...], final.grid["faces"])
        m0 = e0 = None
        for it in iterations(ser):
            _, _, p = iteration(f, it)
            m = math.fsum(p["m"])
            e = math.fsum(p["m"] * (p["e"] + 0.5 * p["u"] ** 2))
            if m0 is None:
                m0, e0 = m, e
            assert m == m0, (it, m, m0)
            assert abs(e - e0) <= 1e-13 * abs(e0), (it, e, e0)


@pytest.mark.slow
def test_times_first_step_at_or_after(tmp_path):
    """-pic_output_times t1,t2,...: the iteration is the first step at or after each time, as read
    off a run that writes every step."""
    every, some = tmp_path / "every.h5", tmp_path / "some.h5"
    args = BASE + ["-pic_ts_max_time", 0.02]
    run(args + ["-pic_output_series", every, "-pic_output_interval", 1], cwd=tmp_path)
    times = [0.003, 0.00301, 0.01, 0.0175]
    run(args + ["-pic_output_series", some, "-pic_output_times", ",".join(map(str, times))], cwd=tmp_path)
    with h5py.File(str(every), "r") as f:
        t_of = {it: f["data"][str(it)].attrs["time"] for it in iterations(every)}
    steps = sorted(t_of)
    want = {0, steps[-1]} | {min(s for s in steps if t_of[s] >= t) for t in times}
    assert iterations(some) == sorted(want)
    assert len(want) == 5  # 0.003 and 0.00301 fall on one step: one iteration for both


@pytest.mark.slow
def test_exact_times_and_no_drift(tmp_path):
    """-pic_output_exact_times: every requested time is an iteration's time exactly (the steps
    that would pass one end on it); without it the series changes nothing: the final output of a
    run with a series is the one of a run without, bit for bit."""
    times = [0.003, 0.00301, 0.01, 0.0175]
    ser, out, ref = tmp_path / "s.h5", tmp_path / "out.h5", tmp_path / "ref.h5"
    run(BASE + ["-pic_output_series", ser, "-pic_output_times", ",".join(map(str, times)), "-pic_output_exact_times"],
        cwd=tmp_path)
    with h5py.File(str(ser), "r") as f:
        got = [float(f["data"][str(it)].attrs["time"]) for it in iterations(ser)]
    assert got[1:-1] == times and got[0] == 0.0
    run(BASE + ["-pic_output_series", tmp_path / "s2.h5", "-pic_output_interval", 7, "-pic_output_times", "0.01",
                "-pic_output", out], cwd=tmp_path)
    run(BASE + ["-pic_output", ref], cwd=tmp_path)
    a, b = load(out), load(ref)
    assert a.attrs["steps"] == b.attrs["steps"]
    for q in b.grid:
        assert np.array_equal(a.grid[q], b.grid[q]), q
    for q in b.particles:
        assert np.array_equal(a.particles[q], b.particles[q]), q


@pytest.mark.slow
def test_restart_continues_series(tmp_path):
    """A run stopped at step 45 with a checkpoint at step 30, restarted to step 60: the series drops
    the iterations after 30 and ends with the same iterations as one run to step 60, bit for bit."""
    ser, ref, ck = tmp_path / "s.h5", tmp_path / "ref.h5", tmp_path / "ck.h5"
    run(BASE + ["-pic_ts_max_steps", 60, "-pic_output_series", ref, "-pic_output_interval", 20], cwd=tmp_path)
    run(BASE + ["-pic_ts_max_steps", 45, "-pic_output_series", ser, "-pic_output_interval", 20,
                "-pic_checkpoint_interval", 30, "-pic_checkpoint_file", ck], cwd=tmp_path)
    assert iterations(ser) == [0, 20, 40, 45]
    run(["-pic_restart", ck, "-pic_ts_max_steps", 60, "-pic_output_series", ser, "-pic_output_interval", 20], cwd=tmp_path)
    assert iterations(ser) == iterations(ref) == [0, 20, 40, 60]
    with h5py.File(str(ser), "r") as f, h5py.File(str(ref), "r") as g:
        assert f.attrs["picgas_status"] == b"complete"
        for it in iterations(ref):
            a, ma, pa = iteration(f, it)
            b, mb, pb = iteration(g, it)
            assert a["time"] == b["time"], it
            for q in mb:
                assert np.array_equal(ma[q], mb[q]), (it, q)
            for q in pb:
                assert np.array_equal(pa[q], pb[q]), (it, q)
    xdmf = ET.parse(str(tmp_path / "s.xdmf")).getroot()
    assert [float(t.get("Value")) for t in xdmf.iter("Time")][:4] == [iteration(h5py.File(str(ref), "r"), it)[0]["time"] for it in [0, 20, 40, 60]]


def test_failed_run_says_so(tmp_path):
    """A run stopped by a run bound (more steps needed than -pic_max_steps_needed) exits non-zero;
    its series keeps what was written, readable, and its status names the failure."""
    ser = tmp_path / "s.h5"
    r = run(BASE + ["-pic_output_series", ser, "-pic_output_interval", 10, "-pic_max_steps_needed", 5],
            cwd=tmp_path, check=False)
    assert r.returncode != 0
    with h5py.File(str(ser), "r") as f:
        status = f.attrs["picgas_status"].decode()
        assert status.startswith("failed"), status
        assert iterations(ser)[0] == 0


def test_killed_run_leaves_readable_series(tmp_path):
    """SIGKILL in the middle of a run that writes every step: the file opens, says it is still
    running, and every iteration that has its time attribute (written last) reads whole, with the
    run's mass exact; at most the one being written when the run died lacks it."""
    ser = tmp_path / "k.h5"
    p = start(["-pic_da_grid_x", 100, "-pic_ppc", 50, "-pic_ts_max_time", 10, "-pic_output_series", ser,
               "-pic_output_interval", 1], 1, tmp_path)
    deadline = time.time() + 120
    while time.time() < deadline and (not ser.exists() or ser.stat().st_size < 2_000_000):
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGKILL)
    p.communicate()
    assert ser.exists() and ser.stat().st_size >= 2_000_000, "the run wrote too little in 120 s"
    with h5py.File(str(ser), "r") as f:
        assert f.attrs["picgas_status"] == b"running"
        its = sorted(int(k) for k in f["data"])
        whole = [it for it in its if "time" in f["data"][str(it)].attrs]
        assert len(whole) >= 5 and whole == its[:len(whole)] and len(its) - len(whole) <= 1, (its, whole)
        m0 = None
        for it in whole:
            _, meshes, parts = iteration(f, it)
            assert all(v.size == 100 for v in meshes.values())
            m = math.fsum(parts["m"])
            m0 = m if m0 is None else m0
            assert m == m0, it


@pytest.mark.slow
def test_ranks_agree(tmp_path):
    """1 and 2 ranks: the same iterations and times, meshes cell by cell and particles as sorted
    arrays to 1e-10 of the field's largest magnitude (tests/test_parallel.py's rule)."""
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    run(BASE + ["-pic_output_series", a, "-pic_output_interval", 50], cwd=tmp_path)
    run(BASE + ["-pic_output_series", b, "-pic_output_interval", 50], ranks=2, cwd=tmp_path)
    assert iterations(a) == iterations(b)
    with h5py.File(str(a), "r") as f, h5py.File(str(b), "r") as g:
        for it in iterations(a):
            x, mx, px = iteration(f, it)
            y, my, py = iteration(g, it)
            assert x["time"] == y["time"]
            for q in mx:
                assert np.abs(mx[q] - my[q]).max() <= 1e-10 * np.abs(mx[q]).max(), (it, q)
            for q in px:
                assert np.abs(np.sort(px[q]) - np.sort(py[q])).max() <= 1e-10 * np.abs(px[q]).max(), (it, q)


def check_xdmf(xdmf):
    """Every HDF5 dataset the XDMF file names exists and has the size of its DataItem."""
    root = ET.parse(str(xdmf)).getroot()
    items = [d for d in root.iter("DataItem") if d.get("Format") == "HDF"]
    assert items
    for d in items:
        fname, path = d.text.strip().split(":", 1)
        with h5py.File(str(Path(xdmf).parent / fname), "r") as f:
            assert path in f, path
            assert f[path].size == int(d.get("Dimensions").split()[-1]), path
    return root


@pytest.mark.parametrize("ranks, scheme", [(1, "individual"), (2, "individual"), (1, "classic"), (1, "lagrange")])
def test_openpmd_validator_and_xdmf(tmp_path, ranks, scheme):
    """The openPMD project's validator reports 0 errors and 0 warnings on a series (the
    individual scheme with particle densities, classic without, lagrange without particles), and
    the XDMF file names existing datasets of the right sizes."""
    need_tool(VALIDATOR, "openPMD validator", "it")
    ser = tmp_path / "s.h5"
    run(BASE + ["-pic_scheme", scheme, "-pic_output_series", ser, "-pic_output_interval", 100], ranks=ranks, cwd=tmp_path)
    p = subprocess.run([str(VALIDATOR), "-i", str(ser)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert p.returncode == 0 and "Result: 0 Errors and 0 Warnings." in p.stdout, p.stdout
    root = check_xdmf(tmp_path / "s.xdmf")
    grids = [g for g in root.iter("Grid") if g.get("GridType") == "Uniform"]
    # the cells and (but lagrange) the particles of each iteration
    assert len(grids) == (1 if scheme == "lagrange" else 2) * len(iterations(ser))


PVPYTHON = os.environ.get("PICGAS_PVPYTHON", "/usr/bin/pvpython")


@pytest.mark.slow
@pytest.mark.parametrize("ranks, scheme, ids", [(1, "individual", False), (2, "individual", False), (1, "lagrange", False),
                                               (2, "individual", True)])
def test_paraview_reads_series(tmp_path, ranks, scheme, ids):
    """ParaView's own XDMF reader (pvpython, Debian's python3-paraview) opens the series: every
    iteration as a time step at its time, the cells with rho, u, p, e and the particles with their
    positions and u, m, e, rho (and id, with -pic_particle_ids), all equal to the HDF5 datasets."""
    need_tool(PVPYTHON, "pvpython", "python3-paraview")
    ser = tmp_path / "s.h5"
    run(BASE + ["-pic_scheme", scheme, "-pic_output_series", ser, "-pic_output_interval", 100] + (["-pic_particle_ids"] if ids else []),
        ranks=ranks, cwd=tmp_path)
    p = subprocess.run([PVPYTHON, str(Path(__file__).with_name("pv_read_series.py")), str(tmp_path / "s.xdmf")],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    got = json.loads(p.stdout.strip().splitlines()[-1])
    with h5py.File(str(ser), "r") as f:
        its = iterations(ser)
        assert got["times"] == [f["data"][str(it)].attrs["time"] for it in its]
        for it, step in zip(its, got["steps"]):
            _, meshes, parts = iteration(f, it)
            assert step["cells"]["cells"] == 60
            for q in ("rho", "u", "p", "e"):
                assert np.array_equal(np.array(step["cells"]["arrays"][q]), meshes[q]), (it, q)
            if scheme == "lagrange":  # no particles: the cells only
                assert "particles" not in step and not parts
                continue
            assert step["particles"]["points"] == parts["x"].size
            assert np.array_equal(np.array(step["particles"]["x"]), parts["x"])
            for q in ("u", "m", "e", "rho"):
                assert np.array_equal(np.array(step["particles"]["arrays"][q]), parts[q]), (it, q)
            assert ("id" in step["particles"]["arrays"]) == ids
            if ids:
                assert np.array_equal(np.array(step["particles"]["arrays"]["id"]), f["data"][str(it)]["particles/gas/id"][...])


@pytest.mark.slow
def test_xt_diagram_needs_a_series(tmp_path):
    """The plot script's --xt reads a series: given the final output (no /data) it says so and
    fails; given a series it writes the picture."""
    out, ser, png = tmp_path / "out.h5", tmp_path / "s.h5", tmp_path / "xt.png"
    run(BASE + ["-pic_output", out, "-pic_output_series", ser, "-pic_output_interval", 50], cwd=tmp_path)
    script = [sys.executable, str(Path(__file__).parents[1] / "scripts" / "plot_profiles.py")]
    p = subprocess.run(script + ["--xt", str(out), "-o", str(png)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.returncode == 1 and "is not a picgas series (no /data" in p.stderr, p.stderr
    assert not png.exists()
    p = subprocess.run(script + ["--xt", str(ser), "-o", str(png)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.returncode == 0, p.stderr
    assert png.stat().st_size > 10000


@pytest.mark.parametrize("args, text", [
    (["-pic_output_series", "S", "-pic_output_interval", -3], "-pic_output_interval -3 is out of range"),
    pytest.param(["-pic_output_series", "S", "-pic_output_times", "0.2,0.1"], "0.1 is out of order", marks=SLOW),
    pytest.param(["-pic_output_series", "S", "-pic_output_times", "0.1,abc"], "'abc' is not a number", marks=SLOW),
    pytest.param(["-pic_output_interval", 5], "need -pic_output_series", marks=SLOW),
    pytest.param(["-pic_output_series", "S", "-pic_output_exact_times"], "-pic_output_exact_times needs -pic_output_times", marks=SLOW),
    pytest.param(["-pic_output_series", "nodir/s.h5"], "-pic_output_series", marks=SLOW),
])
def test_bad_input(tmp_path, args, text):
    """A clear error before the run, and no series file left."""
    args = [str(a).replace("S", str(tmp_path / "s.h5")) if a == "S" else a for a in args]
    r = run(BASE + args, cwd=tmp_path, check=False)
    assert r.returncode != 0
    assert text in r.stdout + r.stderr, r.stdout + r.stderr
    assert not list(tmp_path.glob("s.*")), list(tmp_path.iterdir())
