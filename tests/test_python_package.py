"""The picgas Python package (python/picgas): its readers give what the files hold, its exact
solutions are the library's /exact, and an install puts it where python3 finds it.

- read_output(): every dataset and attribute of a final output, /exact and /history included;
- read_series(): the complete iterations, their times, fields and particles as in the file, and
  the run's status;
- (picgas.exact's solutions are the tests' Riemann oracle: tests/test_exact_output.py checks them
  against the library's /exact, two independent solvers);
- cmake --install puts the package under <prefix>/lib/python3/dist-packages, importable from there
  in a fresh interpreter (not from the source tree) and reading a series.
"""
import os
import subprocess
import sys

import h5py
import numpy as np

from conftest import cmake_install, run

from picgas.io import read_output, read_series

ARGS = ["-pic_scene", "sod", "-pic_da_grid_x", 80, "-pic_ppc", 10]


def test_readers_give_the_files(tmp_path):
    out, ser = tmp_path / "out.h5", tmp_path / "s.h5"
    run(ARGS + ["-pic_output", out, "-pic_output_series", ser, "-pic_output_interval", 40, "-pic_history"], cwd=tmp_path)
    o = read_output(out)
    with h5py.File(str(out), "r") as f:
        for grp, got in (("grid", o.grid), ("particles", o.particles), ("exact", o.exact), ("history", o.history)):
            assert set(got) == set(f[grp]), grp
            for k in got:
                assert np.array_equal(got[k], f[grp][k][...]), (grp, k)
        assert o.attrs["scene"] == "sod" and o.attrs["steps"] == int(f.attrs["steps"])
    s = read_series(ser)
    assert s.status == "complete"
    with h5py.File(str(ser), "r") as f:
        assert s.steps == sorted(int(k) for k in f["data"])
        assert s.times == [float(f["data"][str(k)].attrs["time"]) for k in s.steps]
        last = s.iteration(s.steps[-1])
        g = f["data"][str(s.steps[-1])]
        for q in ("rho", "u", "p", "e"):
            assert np.array_equal(last.meshes[q], g["meshes"][q][...]), q
        assert np.array_equal(last.faces, g["picgas/faces"][...])
    for q in ("x", "u", "m", "e", "rho"):
        assert np.array_equal(last.particles[q], o.particles[q]), q
    assert last.time == o.attrs["time"]


def test_installed_package(tmp_path):
    prefix = cmake_install(tmp_path / "prefix")
    site = prefix / "lib" / "python3" / "dist-packages"
    assert (site / "picgas" / "__init__.py").exists() and (site / "picgas" / "exact.py").exists()
    ser = tmp_path / "s.h5"
    run(ARGS + ["-pic_output_series", ser, "-pic_output_interval", 40], cwd=tmp_path)
    env = dict(os.environ, PYTHONPATH=str(site))
    code = ("import picgas, sys; s = picgas.read_series(sys.argv[1]); "
            "print(picgas.__file__); print(len(s.steps), s.status)")
    p = subprocess.run([sys.executable, "-c", code, str(ser)], cwd=str(tmp_path), env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True)
    assert p.returncode == 0, p.stderr
    where, line = p.stdout.split("\n")[:2]
    assert where.startswith(str(site))
    assert line.split() == [str(len(read_series(ser).steps)), "complete"]
