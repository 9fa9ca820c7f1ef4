"""The output's /exact datasets (src/io.c, reference.c): the cell averages of the scene's exact
solution at the final time, which the l1_* errors compare with.

- from /exact and /grid the L1 errors are the file's l1_* attributes (so /exact is what the errors
  used);
- on Riemann scenes /exact's density is the test suite's own exact solution (tests/conftest.py,
  an independent Python solver with exact cell averages) to the accuracy of the library's
  16-point averages in a fan;
- a scene without an exact solution (blastwave) or a reference file gives no /exact;
- the root attributes version and units are written.
"""
import h5py
import numpy as np
import pytest

from conftest import riemann_solution, run_and_load, slow_except

ARGS = ["-pic_da_grid_x", 80, "-pic_ppc", 20]


@pytest.mark.parametrize("scene", slow_except(["sod", "toro3", "water", "noh"], "sod"))
def test_exact_is_the_errors_reference(tmp_path, scene):
    _, out = run_and_load(["-pic_scene", scene] + ARGS, tmp_path)
    faces = out.grid["faces"]
    h = np.diff(faces)
    with h5py.File(str(tmp_path / "out.h5"), "r") as f:
        ex = {k: f["exact"][k][...] for k in ("rho", "u", "p", "e")}
    for k in ("rho", "u", "p", "e"):
        l1 = np.sum(np.abs(out.grid[k] - ex[k]) * h)
        assert abs(l1 - out.attrs["l1_" + k]) <= 1e-12 * max(1.0, out.attrs["l1_" + k]), (k, l1, out.attrs["l1_" + k])
    assert out.attrs["version"] and "dimensionless" in out.attrs["units"]


@pytest.mark.parametrize("scene", slow_except(["sod", "toro3"], "sod"))
def test_exact_matches_python_oracle(tmp_path, scene):
    sol, dom, t = riemann_solution(scene)
    _, out = run_and_load(["-pic_scene", scene] + ARGS, tmp_path)
    with h5py.File(str(tmp_path / "out.h5"), "r") as f:
        rho = f["exact/rho"][...]
    want = sol.cell_average_density(dom[0], dom[1], rho.size, t)
    # the library averages 16 points per cell: exact on constant states and cells with one jump
    # at a sample boundary, within O(h / 16) of the jump's strength where a front cuts a cell
    assert np.mean(np.abs(rho - want)) < 0.02 * np.abs(want).max() / 16, np.abs(rho - want).max()
    assert np.median(np.abs(rho - want)) <= 1e-12 * np.abs(want).max()


@pytest.mark.parametrize("args", slow_except([["-pic_scene", "blastwave"], ["-pic_scene", "sod", "-pic_reference", "none"]],
                                              ["-pic_scene", "blastwave"]))
def test_no_exact_without_exact_reference(tmp_path, args):
    run_and_load(args + ARGS, tmp_path)
    with h5py.File(str(tmp_path / "out.h5"), "r") as f:
        assert "exact" not in f
