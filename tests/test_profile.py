"""Initial data from a file: -pic_scene profile -pic_profile FILE -pic_profile_values point|average
(src/scenes/profile.c).

- Sod's states as cell averages on the grid's cells, from CSV and from HDF5, give the built-in sod
  scene's run bit for bit (the same particles, the same steps);
- point values: every particle starts at the linear interpolant of the points (checked on the
  series' first iteration), and the domain is the file's;
- bad files and options are clear errors that name the file, the row and the column.
"""
import h5py
import numpy as np
import pytest

from conftest import SLOW, load, run, slow_except

SOD_ARGS = ["-pic_da_grid_x", 100, "-pic_ppc", 20, "-pic_reference", "none"]


def sod_cells(n=100):
    xl = np.linspace(0.0, 1.0, n + 1)[:-1]
    xr = np.linspace(0.0, 1.0, n + 1)[1:]
    xc = 0.5 * (xl + xr)
    rho = np.where(xc < 0.5, 1.0, 0.125)
    p = np.where(xc < 0.5, 1.0, 0.1)
    return xl, xr, rho, np.zeros(n), p


def write_csv(path, header, cols, extra=""):
    with open(path, "w") as f:
        f.write("# a comment line\n" + ",".join(header) + "\n")
        for row in zip(*cols):
            f.write(",".join("%.17g" % v for v in row) + "\n")
        f.write(extra)


@pytest.mark.slow
def test_averages_reproduce_sod_csv_and_hdf5(tmp_path):
    """Sod's states as averages over the 100 grid cells (CSV, columns in another order, and HDF5)
    run exactly as -pic_scene sod: every grid field and particle bit for bit."""
    xl, xr, rho, u, p = sod_cells()
    csv, h5 = tmp_path / "sod.csv", tmp_path / "sod.h5"
    write_csv(csv, ["rho", "x_left", "u", "x_right", "p"], [rho, xl, u, xr, p])
    with h5py.File(str(h5), "w") as f:
        for k, v in (("x_left", xl), ("x_right", xr), ("rho", rho), ("u", u), ("p", p)):
            f[k] = v
    ref = tmp_path / "ref.h5"
    run(["-pic_scene", "sod"] + SOD_ARGS + ["-pic_output", ref], cwd=tmp_path)
    want = load(ref)
    for src in (csv, h5):
        out = tmp_path / ("out_%s.h5" % src.suffix[1:])
        s = run(["-pic_scene", "profile", "-pic_profile", src, "-pic_profile_values", "average"] + SOD_ARGS
                + ["-pic_output", out], cwd=tmp_path).summary
        got = load(out)
        assert s["steps"] == want.attrs["steps"]
        for q in want.grid:
            assert np.array_equal(got.grid[q], want.grid[q]), (src, q)
        for q in want.particles:
            assert np.array_equal(got.particles[q], want.particles[q]), (src, q)


def test_point_values_interpolated(tmp_path):
    """Point values on [0.2, 1.7]: the domain is the file's, and every particle of the first
    iteration has the linear interpolant's density, velocity and pressure (to round-off)."""
    xs = np.linspace(0.2, 1.7, 23) ** 1.1  # uneven points
    rho = 1.0 + 0.5 * np.sin(3 * xs)
    u = 0.1 * np.cos(2 * xs)
    p = 1.0 + 0.2 * xs
    csv, ser = tmp_path / "smooth.csv", tmp_path / "s.h5"
    write_csv(csv, ["x", "rho", "u", "p"], [xs, rho, u, p])
    run(["-pic_scene", "profile", "-pic_profile", csv, "-pic_profile_values", "point", "-pic_da_grid_x", 50,
         "-pic_ppc", 8, "-pic_ts_max_steps", 1, "-pic_output_series", ser], cwd=tmp_path)
    with h5py.File(str(ser), "r") as f:
        g = f["data/0/particles/gas"]
        x, r, v = g["position/x"][...], g["density"][...], g["velocity/x"][...]
        faces = f["data/0/picgas/faces"][...]
        pc = f["data/0/meshes/p"][...]
    assert faces[0] == xs[0] and faces[-1] == xs[-1]
    assert np.allclose(r, np.interp(x, xs, rho), rtol=1e-14, atol=0)
    assert np.allclose(v, np.interp(x, xs, u), rtol=1e-13, atol=1e-16)
    # the cell pressure is an average of the particles' (a linear p: the average at the cell's particles)
    assert np.all(np.abs(pc - np.interp(0.5 * (faces[:-1] + faces[1:]), xs, p)) < 1e-3)


BAD = [
    ("x,rho,u,p\n0,1,0,1\n0.5,1,0,1\n0.4,1,0,1\n", "point", "point 3: x = 0.40000000000000002 is not above"),
    ("x,rho,u,p\n0,1,0,1\n1,0,0,1\n", "point", "point 2: rho = 0.; need rho > 0"),
    ("x,rho,u,p\n0,1,0,1\n1,1,0,-1\n", "point", "point 2: p = -1.; need p > 0"),
    ("x,rho,u,p\n0,1,0,1\n1,one,0,1\n", "point", "line 3: column rho is 'one', not a finite number"),
    ("x,rho,u,p\n0,1,0,1\n1,1,0\n", "point", "line 3: 3 fields where the header has 4"),
    ("x,rho,p\n0,1,1\n1,1,1\n", "point", "no column u in the header"),
    ("x,rho,u,p\n0,1,0,1\n", "point", "1 points; need at least two points"),
    ("x_left,x_right,rho,u,p\n0,0.5,1,0,1\n0.6,1,1,0,1\n", "average", "cell 2: x_left = 0.59999999999999998 is not the x_right"),
    ("x,rho,u,p\n0,1,0,1\n1,1,0,1\n", "average", "no column x_left in the header"),
    ("x,rho,u,p\n0,1,0,1\n1,1,0,1\n", "sideways", "unknown value 'sideways' for -pic_profile_values: choose one of point, average"),
    ("", "point", "the file is empty"),
    # a row that began with a NUL byte read as a blank line and was dropped without a word (its rho 2 lost)
    ("x,rho,u,p\n0,1,0,1\n\x000.5,2,0,1\n1,1,0,1\n", "point", "byte 19 is a NUL (a binary file?)"),
]


@pytest.mark.parametrize("text, kind, msg", slow_except(BAD, BAD[7], unpack=True))
def test_bad_file(tmp_path, text, kind, msg):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    r = run(["-pic_scene", "profile", "-pic_profile", f, "-pic_profile_values", kind], cwd=tmp_path, check=False)
    assert r.returncode != 0
    assert msg in r.stdout + r.stderr, r.stdout + r.stderr


@pytest.mark.parametrize("args, msg", [
    ([], "-pic_scene profile needs -pic_profile FILE"),
    pytest.param(["-pic_profile", "GOOD"], "needs -pic_profile_values point|average", marks=SLOW),
    pytest.param(["-pic_profile", "nofile.csv", "-pic_profile_values", "point"], "-pic_profile nofile.csv: no such readable file",
                 marks=SLOW),
    pytest.param(["-pic_profile", "GOOD", "-pic_profile_values", "point", "-pic_domain", "0,2"], "the profile must cover the domain",
                 marks=SLOW),
    pytest.param(["-pic_profile", "H5", "-pic_profile_values", "point"], "no dataset /x", marks=SLOW),
])
def test_bad_options(tmp_path, args, msg):
    good, h5 = tmp_path / "good.csv", tmp_path / "cells.h5"
    good.write_text("x,rho,u,p\n0,1,0,1\n1,1,0,1\n")
    with h5py.File(str(h5), "w") as f:
        f["rho"] = np.ones(3)
    args = [{"GOOD": str(good), "H5": str(h5)}.get(a, a) for a in args]
    r = run(["-pic_scene", "profile"] + args, cwd=tmp_path, check=False)
    assert r.returncode != 0
    assert msg in r.stdout + r.stderr, r.stdout + r.stderr
