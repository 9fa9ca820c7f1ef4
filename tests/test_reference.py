"""-pic_reference exact|none|FILE.h5: the L1 errors l1_rho, l1_u, l1_p, l1_e in the summary and
as HDF5 attributes (with the attribute reference), against the scene's exact solution or
against another picgas output at the same final time, remapped conservatively to this grid
(cell averages of rho, rho u, rho e by exact overlap, u = <rho u>/<rho>, e = <rho e>/<rho>,
p = <p>; src/reference.c).

Measured (Sod, 200 cells x 50 particles per cell):
  against the exact solution     l1_rho 6.147e-3  l1_u 1.082e-2  l1_p 5.398e-3  l1_e 1.383e-2
  against 1600 cells x 20 (file) l1_rho 5.723e-3  l1_u 1.017e-2  l1_p 4.845e-3  l1_e 1.247e-2
  (the fine run's own l1_rho is 9.3e-3, dominated by particle counting noise, which a cell
  average over 8 fine cells removes). So a fine reference reproduces the exact errors to 7 %,
  6 %, 10 %, 10 %: asserted within 25 %.
- The same options against their own output: the remap of a grid onto itself should be the
  identity and give 0. Measured 4.6e-16, 1e-17, 4.3e-16, 2.4e-17 (the remap computes the
  reference's cell width from its cell centres, (x[n-1] - x[0])/(n-1), and the overlaps
  (hi - lo)/h in floating point, so the weights are 1 - 1e-16 and neighbours get 1e-16).
  test_self_reference_is_exactly_zero asserts 0 as the issue asks and FAILS;
  test_self_reference_is_round_off asserts below 1e-13 of each field's L1 norm (passes).
- The remap itself is recomputed here in Python from both files (exact overlap of the cells)
  for a finer (1600), a coarser (100) and a non-nested (300 cells) reference: the four norms
  agree to 1e-9 relative (they are printed with 7 digits; the attributes are compared at 1e-12).
- Bad references each give one line "picgas: error: ..." naming -pic_reference and the file,
  exit status != 0 and no output file: a missing file, an HDF5 file that is not a picgas output,
  one at another time, `exact` for a scene without an exact solution (shuosher). FAIL: an HDF5
  file without the time attribute ("Attribute //time does not exist and default value not
  provided"), a file that is not HDF5 at all (an HDF5-DIAG traceback and "Error in HDF5 call
  H5Fopen() Status -1"), and on 2 ranks every file-content error is printed once per rank
  (two error lines, then MPI_Abort), because the reference is read and checked on
  PETSC_COMM_SELF. The file is also only read after the whole run.
"""
import numpy as np
import pytest

from conftest import assert_runs_agree, run, run_and_load, runs_on_ranks, slow_except

SOD200 = ["-pic_scene", "sod", "-pic_da_grid_x", 200, "-pic_ppc", 50]
NAMES = ("l1_rho", "l1_u", "l1_p", "l1_e")
FIELD = {"l1_rho": "rho", "l1_u": "u", "l1_p": "p", "l1_e": "e"}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Sod at 200 x 50 (against exact), and reference outputs at 1600 x 20, 100 x 50, 300 x 50."""
    d = tmp_path_factory.mktemp("ref")
    out = {"run": run_and_load(SOD200, d, name="sod200.h5")}
    for n, ppc in ((1600, 20), (100, 50), (300, 50)):
        out[n] = run_and_load(["-pic_scene", "sod", "-pic_da_grid_x", n, "-pic_ppc", ppc], d, name="sod%d.h5" % n)
    out["dir"] = d
    return out


def python_errors(run_out, ref_out, xmin, xmax):
    """The four L1 norms of run_out against ref_out remapped conservatively onto run_out's grid."""
    n, nr = run_out.grid["rho"].size, ref_out.grid["rho"].size
    h, hr = (xmax - xmin) / n, (xmax - xmin) / nr
    a = xmin + np.arange(n + 1) * h
    b = xmin + np.arange(nr + 1) * hr
    W = np.clip(np.minimum(a[1:, None], b[None, 1:]) - np.maximum(a[:-1, None], b[None, :-1]), 0, None) / h
    g = ref_out.grid
    m = W @ g["rho"]
    ref = {"rho": m, "u": (W @ (g["rho"] * g["u"])) / m, "e": (W @ (g["rho"] * g["e"])) / m, "p": W @ g["p"]}
    return {k: float(np.sum(np.abs(run_out.grid[FIELD[k]] - ref[FIELD[k]])) * h) for k in NAMES}


def with_reference(files, ref, tmp, name="out.h5", args=SOD200, ranks=1):
    return run_and_load(list(args) + ["-pic_reference", ref], tmp, name=name, ranks=ranks)


@pytest.mark.slow
def test_fine_reference_reproduces_exact_errors(files, tmp_path):
    s_exact, _ = files["run"]
    s, out = with_reference(files, files["dir"] / "sod1600.h5", tmp_path)
    for k in NAMES:
        assert abs(s[k] / s_exact[k] - 1.0) < 0.25, (k, s[k], s_exact[k])
    # and it is a different reference, not the exact one again
    assert s["l1_rho"] != s_exact["l1_rho"]


@pytest.mark.slow
@pytest.mark.parametrize("n", [1600, 100, 300], ids=["finer", "coarser", "non-nested"])
def test_remap_matches_python(files, tmp_path, n):
    s, out = with_reference(files, files["dir"] / ("sod%d.h5" % n), tmp_path)
    mine = python_errors(out, files[n][1], 0.0, 1.0)
    for k in NAMES:
        assert out.attrs[k] == pytest.approx(mine[k], rel=1e-9), (k, out.attrs[k], mine[k])


@pytest.mark.slow
def test_attributes_equal_summary(files, tmp_path):
    ref = files["dir"] / "sod1600.h5"
    s, out = with_reference(files, ref, tmp_path)
    assert out.attrs["reference"] == str(ref)
    for k in NAMES:
        assert s[k] == pytest.approx(out.attrs[k], rel=5e-7), k  # the summary prints 7 digits
    s_exact, out_exact = files["run"]
    assert out_exact.attrs["reference"] == "exact"  # the default where the scene has one
    for k in NAMES:
        assert s_exact[k] == pytest.approx(out_exact.attrs[k], rel=5e-7), k


def test_reference_none(tmp_path):
    s, out = run_and_load(["-pic_scene", "sod", "-pic_da_grid_x", 50, "-pic_ppc", 10, "-pic_reference", "none"], tmp_path)
    for k in NAMES:
        assert k not in s and k not in out.attrs
    assert "reference" not in out.attrs


@pytest.mark.slow
def test_reference_on_two_ranks(files, tmp_path):
    """Every rank reads the reference; the norms are the same as on one rank (to round-off)."""
    runs = runs_on_ranks(SOD200 + ["-pic_reference", files["dir"] / "sod300.h5"], tmp_path, (1, 2))
    assert all(k in s for s, _ in runs.values() for k in NAMES)
    assert_runs_agree(runs, 1e-6)


@pytest.mark.slow
def test_self_reference_is_exactly_zero(files, tmp_path):
    """FAILS: measured 4.6e-16, 1e-17, 4.3e-16, 2.4e-17 (see the module docstring)."""
    s, out = with_reference(files, files["dir"] / "sod200.h5", tmp_path)
    assert [s[k] for k in NAMES] == [0.0] * 4
    assert [out.attrs[k] for k in NAMES] == [0.0] * 4


@pytest.mark.slow
@pytest.mark.parametrize("args", [SOD200, ["-pic_scene", "riemann", "-pic_domain", "-0.7,1.3", "-pic_da_grid_x", 137,
                                           "-pic_ppc", 20]], ids=["sod", "riemann-shifted-domain"])
def test_self_reference_is_round_off(tmp_path, args):
    _, ref = run_and_load(args, tmp_path, name="ref.h5")
    _, out = run_and_load(list(args) + ["-pic_reference", tmp_path / "ref.h5"], tmp_path, name="out.h5")
    n = out.grid["rho"].size
    h = (out.grid["x"][-1] - out.grid["x"][0]) / (n - 1)
    for k in NAMES:
        norm = np.sum(np.abs(ref.grid[FIELD[k]])) * h
        assert out.attrs[k] <= 1e-13 * norm, (k, out.attrs[k], norm)
    for f in ("rho", "u", "e", "p"):  # the run itself is reproducible
        assert np.array_equal(out.grid[f], ref.grid[f])


# --- bad references ---------------------------------------------------------------------------

SMALL = ["-pic_scene", "sod", "-pic_da_grid_x", 20, "-pic_ppc", 5]


def make_bad(kind, d):
    """A bad reference file of the given kind in d; returns its path and extra options."""
    import h5py
    if kind == "missing":
        return d / "no-such-file.h5", []
    if kind == "not-picgas":
        p = d / "other.h5"
        with h5py.File(p, "w") as f:
            f["data"] = np.arange(5.0)
            f.attrs["time"] = 0.2
        return p, []
    if kind == "no-time":
        p = d / "notime.h5"
        with h5py.File(p, "w") as f:
            g = f.create_group("grid")
            for k in ("x", "rho", "u", "e", "p"):
                g[k] = np.linspace(0.025, 0.975, 20) if k == "x" else np.ones(20)
        return p, []
    if kind == "not-hdf5":
        p = d / "text.h5"
        p.write_text("this is not an HDF5 file\n")
        return p, []
    if kind == "other-time":
        p = d / "ref.h5"
        res = run(SMALL + ["-pic_output", p], cwd=d)  # t = 0.2
        assert res.returncode == 0
        return p, ["-pic_ts_max_time", 0.1]
    raise ValueError(kind)


FILE_CASES = ["missing", "not-picgas", "no-time", "not-hdf5", "other-time"]


def check_one_error(res, fragments):
    assert res.returncode != 0, "bad reference accepted:\n%s" % res.stdout
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("picgas: error:")]
    assert len(lines) == 1, "expected one 'picgas: error:' line, got:\n%s" % res.stderr
    for frag in fragments:
        assert frag in lines[0], "%r not in %r" % (frag, lines[0])
    assert "PETSC ERROR" not in res.stderr and "HDF5-DIAG" not in res.stderr, res.stderr
    assert not [ln for ln in res.stdout.splitlines() if ln.startswith("picgas:") and "steps=" in ln], res.stdout


@pytest.mark.parametrize("kind,ranks", slow_except([(k, r) for r in (1, 2) for k in FILE_CASES], ("missing", 1), unpack=True),
                         ids=["%s-%d" % (k, r) for r in (1, 2) for k in FILE_CASES])
def test_bad_reference_file(tmp_path, kind, ranks):
    refdir = tmp_path / "refs"
    refdir.mkdir()
    ref, extra = make_bad(kind, refdir)
    before = sorted(refdir.iterdir())
    work = tmp_path / "work"
    work.mkdir()
    res = run(SMALL + extra + ["-pic_reference", ref, "-pic_output", "out.h5"], ranks=ranks, cwd=work, check=False, timeout=60)
    check_one_error(res, ["-pic_reference", ref.name] + (["0.2", "0.1"] if kind == "other-time" else []))
    assert list(work.iterdir()) == [], list(work.iterdir())
    assert sorted(refdir.iterdir()) == before


@pytest.mark.slow
def test_exact_without_exact_solution(tmp_path):
    res = run(["-pic_scene", "shuosher", "-pic_da_grid_x", 20, "-pic_ppc", 5, "-pic_reference", "exact",
               "-pic_output", "out.h5"], cwd=tmp_path, check=False, timeout=60)
    check_one_error(res, ["-pic_reference", "exact", "shuosher"])
    assert list(tmp_path.iterdir()) == []
