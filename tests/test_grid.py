"""Non-uniform grids (-pic_grid uniform|stretched|adaptive, src/grid.c) and the splitting and
merging of particles (-pic_ppc_min/-pic_ppc_max, PICParticlesResample in src/schemes/pic/resample.c).

- A stretched grid of ratio 1 runs the non-uniform code path (cells found by comparison with the
  faces, quadratic weights for unequal widths, local widths in the cell loops) on an equal grid:
  it must give the uniform results to round-off (measured 1e-14 relative on the blast wave and
  Sod; asserted < 1e-10), for both schemes and both interpolations and for wall, open and
  periodic ends.
- Sod on stretched grids (geometric r = 1.01, and a face table refined in the middle): mass
  exact, energy to round-off, the L1 density error within 1.5x of the uniform grid's at the same
  cell count and decreasing by at least 10 % when the cells double. Measured with 50 particles
  per cell at 100/200 cells: the ratio to uniform 0.93-1.11 (r = 1.01) and 0.72-0.84 (table), the
  decrease 0.57-0.63 (r = 1.01, nested: r^(1/2) at 200 cells) and 0.68-0.69 (table).
- A face table (-pic_grid_faces) gives exactly its faces, the cell count and the centres.
- The first time step uses the narrowest cell: cfl min_i h_i / c in a gas at rest.
- Adaptive blast wave: the limits on the widths and their ratios hold, a regrid is a re-binning
  (mass exact, energy to round-off, also regridding every step), the regrid count is steps/interval,
  and on Sod the adaptive grid beats the uniform one (measured 0.68-0.69 of its error).
- Splitting and merging keep mass and energy and leave every cell with [ppc_min, ppc_max]
  particles after a resample step (the resample follows the step numbered k * interval).
- MPI: 2 and 3 ranks agree with 1 (adaptive: measured 2.5e-11 relative on the fields, 4.4e-13
  on the faces; asserted 1e-8 and 1e-10).
- The Lagrangian scheme on a stretched grid; a reference file from a non-uniform run; restarts.
"""
import math

import numpy as np
import pytest

from conftest import RiemannSolution, SOD, load, ranks_agree, relmax, run, run_and_load, slow_except

GRID_FIELDS = ("x", "rho", "u", "e", "p")


# ---------------------------------------------------------------------------------------------
# helpers

def write_faces(path, faces, header="# face positions\n"):
    """A face table, 17 significant digits (read back exactly by strtod)."""
    path.write_text(header + "\n".join(repr(float(f)) for f in faces) + "\n")
    return path


def refined_middle(n, a=0.5):
    """n + 1 faces on [0, 1] from x = s + a sin(2 pi s)/(2 pi) of equal s: widths (1 - a)/n in the
    middle, (1 + a)/n at the ends (a ratio of 3 for a = 0.5); nested for n, 2n."""
    s = np.arange(n + 1) / n
    x = s + a * np.sin(2 * np.pi * s) / (2 * np.pi)
    x[0], x[-1] = 0.0, 1.0
    return x


def geometric(n, r):
    """The faces of -pic_grid_stretch r on [0, 1] (widths h_0 r^c), as src/grid.c builds them."""
    w = r ** np.arange(n)
    f = np.concatenate(([0.0], np.cumsum(w)))
    return f / f[-1]


def cell_of(faces, x):
    """The cell c with faces[c] <= x < faces[c+1], clamped (PICCellOfFaces)."""
    return np.clip(np.searchsorted(faces, x, side="right") - 1, 0, faces.size - 2)


SOD_SOLUTION = RiemannSolution(SOD["L"], SOD["R"], SOD["x0"], SOD["g"])


def python_l1_rho(out):
    """sum_i |rho_i - exact average_i| h_i on the output's own faces, computed here."""
    f = out.grid["faces"]
    exact = SOD_SOLUTION.average_density_over(f, out.attrs["time"])
    return float(np.sum(np.abs(out.grid["rho"] - exact) * np.diff(f)))


def assert_conserved(s, out=None, mass_tol=0.0):
    if mass_tol == 0.0:
        assert s["mass_rel_change"] == 0.0, s["mass_rel_change"]
    else:
        assert abs(s["mass_rel_change"]) < mass_tol, s["mass_rel_change"]
    assert abs(s["energy_rel_change"]) < 1e-12, s["energy_rel_change"]
    if out is not None:
        m0 = out.attrs["mass_initial"]
        assert abs(out.attrs["mass_final"] - m0) <= mass_tol * m0
        assert abs(math.fsum(out.particles["m"]) - m0) < 1e-14 * m0


def assert_faces_sane(out, cells):
    f = out.grid["faces"]
    assert f.shape == (cells + 1,)
    assert f[0] == 0.0 and f[-1] == 1.0
    assert np.all(np.diff(f) > 0)
    assert np.allclose(out.grid["x"], 0.5 * (f[1:] + f[:-1]), rtol=0, atol=1e-15)


# ---------------------------------------------------------------------------------------------
# 1. stretched with ratio 1 == uniform

RATIO1_CASES = [(s, i, []) for s in ("classic", "individual") for i in ("linear", "quadratic")] + [
    ("individual", "quadratic", ["-pic_scene", "riemann"]),  # open ends (outflow)
    ("classic", "quadratic", ["-pic_scene", "sod", "-pic_bc_left", "periodic", "-pic_bc_right", "periodic"]),
]


@pytest.mark.slow
@pytest.mark.parametrize("scheme,interp,extra", slow_except(RATIO1_CASES, RATIO1_CASES[0], unpack=True),
                         ids=["%s-%s%s" % (s, i, "-" + e[1] if e else "") for s, i, e in RATIO1_CASES])
def test_stretched_ratio_one_equals_uniform(tmp_path, scheme, interp, extra):
    args = ["-pic_scene", "blastwave", "-pic_scheme", scheme, "-pic_interp", interp,
            "-pic_da_grid_x", 150, "-pic_ppc", 20] + extra
    su, ou = run_and_load(args, tmp_path, name="u.h5")
    ss, os_ = run_and_load(args + ["-pic_grid", "stretched"], tmp_path, name="s.h5")
    assert ou.attrs["grid"] == "uniform" and os_.attrs["grid"] == "stretched"
    assert ss["steps"] == su["steps"] and ss["time"] == su["time"]
    assert np.allclose(os_.grid["faces"], np.linspace(0.0, 1.0, 151), rtol=0, atol=1e-15)
    for k in GRID_FIELDS:
        d = relmax(os_.grid[k], ou.grid[k])
        assert d < 1e-10, "/grid/%s differs by %.3g (relative)" % (k, d)
    for k in ou.particles:
        d = relmax(np.sort(os_.particles[k]), np.sort(ou.particles[k]))
        assert d < 1e-10, "sorted /particles/%s differs by %.3g (relative)" % (k, d)


# ---------------------------------------------------------------------------------------------
# 2. Sod on stretched grids: conservation, accuracy against uniform, convergence

SOD_PPC = 50
SOD_N = (100, 200)


def sod_grid_args(kind, n, d):
    if kind == "uniform":
        return ["-pic_da_grid_x", n]
    if kind == "geometric":  # nested: r at n cells, r^(1/2) at 2n
        return ["-pic_da_grid_x", n, "-pic_grid", "stretched", "-pic_grid_stretch", repr(1.01 ** (100.0 / n))]
    return ["-pic_grid", "stretched", "-pic_grid_faces", write_faces(d / ("mid%d.txt" % n), refined_middle(n))]


@pytest.fixture(scope="module", params=["linear", "quadratic"])
def sod_runs(request, tmp_path_factory):
    d = tmp_path_factory.mktemp("sodgrid")
    interp = request.param
    return {(kind, n): run_and_load(["-pic_scene", "sod", "-pic_interp", interp, "-pic_ppc", SOD_PPC]
                                    + sod_grid_args(kind, n, d), d, name="%s%d.h5" % (kind, n))
            for kind in ("uniform", "geometric", "table") for n in SOD_N}


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["geometric", "table"])
def test_sod_stretched_conserves(sod_runs, kind):
    for n in SOD_N:
        s, out = sod_runs[kind, n]
        assert out.attrs["grid"] == "stretched" and s["cells"] == n
        assert_conserved(s, out)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["geometric", "table"])
def test_sod_stretched_error_close_to_uniform(sod_runs, kind):
    for n in SOD_N:
        e, eu = sod_runs[kind, n][0]["l1_rho"], sod_runs["uniform", n][0]["l1_rho"]
        assert e <= 1.5 * eu, "%d cells: l1_rho %.4g on the %s grid, %.4g uniform" % (n, e, kind, eu)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["uniform", "geometric", "table"])
def test_sod_stretched_converges(sod_runs, kind):
    e1, e2 = (sod_runs[kind, n][0]["l1_rho"] for n in SOD_N)
    assert e2 < 0.9 * e1, "l1_rho %.4g at %d cells, %.4g at %d" % (e1, SOD_N[0], e2, SOD_N[1])


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["geometric", "table"])
def test_sod_stretched_l1_matches_python(sod_runs, kind):
    """The program's l1_rho (16-point cell averages of the exact solution, weighted by the local
    widths) against exact averages over the output's own faces computed here: within 5 %
    (as test_sod.py for the uniform grid); the faces are the asked-for ones."""
    for n in SOD_N:
        s, out = sod_runs[kind, n]
        f = out.grid["faces"]
        want = geometric(n, 1.01 ** (100.0 / n)) if kind == "geometric" else refined_middle(n)
        assert np.allclose(f, want, rtol=0, atol=1e-14)
        mine = python_l1_rho(out)
        assert abs(s["l1_rho"] - mine) <= 0.05 * mine, (s["l1_rho"], mine)


# ---------------------------------------------------------------------------------------------
# 3. a face table

def _odd_faces(n=37, seed=3):
    """n + 1 increasing faces on [0, 1] with widths between 0.2 and 3 times the mean (random)."""
    w = np.random.default_rng(seed).uniform(0.2, 3.0, n)
    f = np.concatenate(([0.0], np.cumsum(w) / np.sum(w)))
    f[-1] = 1.0
    return f


@pytest.mark.parametrize("ranks", slow_except([1, 2], 1))
def test_face_table_gives_exactly_its_faces(tmp_path, ranks):
    """Comments, commas and several numbers on a line are allowed; the cell count is the table's
    (no -pic_da_grid_x); rank 0 reads the file and every rank gets the same faces."""
    f = _odd_faces()
    lines = ["# a table of %d faces" % f.size]
    for i in range(0, f.size, 3):
        lines.append(", ".join(repr(float(v)) for v in f[i:i + 3]) + "   # faces %d.." % i)
    (tmp_path / "faces.txt").write_text("\n".join(lines) + "\n")
    s, out = run_and_load(["-pic_scene", "sod", "-pic_ppc", 20, "-pic_grid", "stretched",
                           "-pic_grid_faces", tmp_path / "faces.txt"], tmp_path, ranks=ranks)
    assert s["cells"] == f.size - 1 and s["grid"] == "stretched"
    assert out.attrs["grid"] == "stretched" and out.attrs["cells"] == f.size - 1
    assert np.array_equal(out.grid["faces"], f)
    assert np.array_equal(out.grid["x"], 0.5 * (f[1:] + f[:-1]))
    assert_conserved(s, out)


@pytest.mark.slow
def test_face_table_with_matching_cell_count_and_domain(tmp_path):
    """-pic_da_grid_x equal to the table's cells is accepted; a table on another domain works with
    that -pic_domain (the faces are the table's, not [0, 1] scaled)."""
    f = -0.7 + 2.0 * refined_middle(40)
    write_faces(tmp_path / "f.txt", f)
    s, out = run_and_load(["-pic_scene", "riemann", "-pic_domain", "-0.7,1.3", "-pic_da_grid_x", 40, "-pic_ppc", 10,
                           "-pic_grid_faces", tmp_path / "f.txt"], tmp_path)
    assert s["cells"] == 40
    assert np.array_equal(out.grid["faces"], f)


# ---------------------------------------------------------------------------------------------
# 4. the first time step uses the narrowest cell

REST = ["-pic_scene", "riemann", "-pic_riemann_left", "1,0,1", "-pic_riemann_right", "1,0,1",
        "-pic_bc_left", "wall", "-pic_bc_right", "wall", "-pic_ppc", 20, "-pic_cfl", 0.4, "-pic_ts_max_steps", 1]


@pytest.mark.slow
@pytest.mark.parametrize("grid", ["geometric-0.98", "geometric-1.03", "table"])
@pytest.mark.parametrize("scheme", ["classic", "individual"])
def test_first_step_is_local_cfl(tmp_path, grid, scheme):
    """A gas at rest (rho = p = 1, c = sqrt(gamma)) has no velocity and no viscosity: the first step
    is cfl min_i h_i / c. The narrowest cell is the last (r = 0.98), the first (r = 1.03) or in the
    middle (the table); the mean width would give a step 3-6 times as long."""
    if grid == "table":
        g = ["-pic_grid_faces", write_faces(tmp_path / "f.txt", refined_middle(100, a=0.8))]
    else:
        g = ["-pic_da_grid_x", 100, "-pic_grid", "stretched", "-pic_grid_stretch", grid.split("-")[1]]
    s, out = run_and_load(REST + ["-pic_scheme", scheme] + g, tmp_path)
    assert s["steps"] == 1
    h = np.diff(out.grid["faces"])
    assert h.min() < 0.35 * h.mean()
    c = math.sqrt(out.attrs["gamma"] * 1.0 / 1.0)
    want = 0.4 * h.min() / c
    assert abs(out.attrs["time"] - want) <= 1e-12 * want, (out.attrs["time"], want, 0.4 * h.mean() / c)


# ---------------------------------------------------------------------------------------------
# 5. the adaptive grid

BLAST = ["-pic_scene", "blastwave", "-pic_da_grid_x", 200, "-pic_ppc", 50]
ADAPT_CASES = {
    # name: (extra options, interval, min width, ratio)
    "defaults": ([], 20, 0.5, 1.2),
    "every-step": (["-pic_grid_interval", 1], 1, 0.5, 1.2),
    "tight-limits": (["-pic_grid_min_width", 0.3, "-pic_grid_ratio", 1.1, "-pic_grid_interval", 7], 7, 0.3, 1.1),
}


@pytest.fixture(scope="module", params=slow_except(list(ADAPT_CASES), "defaults"))
def adaptive(request, tmp_path_factory):
    extra, interval, minw, ratio = ADAPT_CASES[request.param]
    s, out = run_and_load(BLAST + ["-pic_grid", "adaptive"] + extra, tmp_path_factory.mktemp("adapt"))
    return s, out, interval, minw, ratio


def test_adaptive_regrid_count(adaptive):
    s, out, interval, _, _ = adaptive
    assert s["grid"] == "adaptive" and out.attrs["grid"] == "adaptive"
    assert s["time"] == 0.038  # the whole run
    assert s["regrids"] == s["steps"] // interval > 0
    assert out.attrs["regrids"] == s["regrids"]


def test_adaptive_conserves(adaptive):
    """A regrid re-bins the particles: mass is exact and energy round-off, even regridding every step."""
    s, out, _, _, _ = adaptive
    assert_conserved(s, out)


def test_adaptive_width_limits(adaptive):
    s, out, _, minw, ratio = adaptive
    assert_faces_sane(out, 200)
    h = np.diff(out.grid["faces"])
    hu = 1.0 / 200
    assert h.min() >= minw * hu * (1 - 1e-6), (h.min() / hu, minw)
    q = np.maximum(h[1:] / h[:-1], h[:-1] / h[1:])
    assert q.max() <= ratio * (1 + 1e-6), (q.max(), ratio)
    assert h.max() <= 2.0 * hu * (1 + 1e-6), h.max() / hu  # -pic_grid_max_width 2 (the default)
    # and it did adapt: narrow cells at the fronts, wide ones in the smooth parts
    assert h.min() < 0.9 * hu and h.max() > 1.5 * hu, (h.min() / hu, h.max() / hu)


@pytest.mark.slow
@pytest.mark.parametrize("interp", ["linear", "quadratic"])
def test_adaptive_sod_beats_uniform(tmp_path, interp):
    args = ["-pic_scene", "sod", "-pic_interp", interp, "-pic_da_grid_x", 100, "-pic_ppc", SOD_PPC]
    su, _ = run_and_load(args, tmp_path, name="u.h5")
    sa, oa = run_and_load(args + ["-pic_grid", "adaptive"], tmp_path, name="a.h5")
    assert_conserved(sa, oa)
    assert sa["regrids"] > 0
    assert sa["l1_rho"] < 0.9 * su["l1_rho"], (sa["l1_rho"], su["l1_rho"])
    mine = python_l1_rho(oa)
    assert abs(sa["l1_rho"] - mine) <= 0.05 * mine, (sa["l1_rho"], mine)


# ---------------------------------------------------------------------------------------------
# 6. splitting and merging

RESAMPLE_CASES = {
    # name: (options, -pic_ts_max_steps: a multiple of the interval, so that the last step resamples;
    #        well before the final time, which the blast wave reaches in ~1300 steps)
    "adaptive": (BLAST + ["-pic_grid", "adaptive"], 400),
    "adaptive-classic-quadratic": (BLAST + ["-pic_grid", "adaptive", "-pic_scheme", "classic", "-pic_interp", "quadratic"],
                                   600),
    "stretched": (BLAST + ["-pic_grid", "stretched", "-pic_grid_stretch", 1.01], 400),
    "stretched-interval-7": (BLAST + ["-pic_grid", "stretched", "-pic_grid_stretch", 1.01, "-pic_grid_interval", 7], 350),
}
PPC_MIN, PPC_MAX = 30, 80


@pytest.mark.slow
@pytest.mark.parametrize("case", slow_except(list(RESAMPLE_CASES), "stretched"))
def test_split_merge(tmp_path, case):
    """The resample follows the step numbered k * interval (PICGridAdaptStep(pic, ts->steps + 1)
    in src/tspic.c), after the regrid of the same step: the output of a run of k * interval steps
    is right after a resample, when every cell with particles must hold [ppc_min, ppc_max] of them
    (a split of nc < ppc_min particles into 2^d pieces gives fewer than 2 ppc_min <= ppc_max).
    The adaptive cases with merging overran the heap before the fix of PICParticlesResample
    ("double free or corruption", then a hang)."""
    args, steps = RESAMPLE_CASES[case]
    s, out = run_and_load(args + ["-pic_ppc_min", PPC_MIN, "-pic_ppc_max", PPC_MAX, "-pic_ts_max_steps", steps], tmp_path)
    assert s["steps"] == steps
    assert s["splits"] > 0 and s["merges"] > 0, s
    assert_conserved(s, out, mass_tol=1e-14)
    f = out.grid["faces"]
    counts = np.bincount(cell_of(f, out.particles["x"]), minlength=f.size - 1)
    bad = np.nonzero((counts > 0) & ((counts < PPC_MIN) | (counts > PPC_MAX)))[0]
    assert bad.size == 0, "cells %s hold %s particles, outside [%d, %d]" % (bad[:10], counts[bad[:10]], PPC_MIN, PPC_MAX)
    assert out.particles["m"].size == counts.sum()
    assert np.all(out.particles["m"] > 0) and np.all(out.particles["e"] >= 0)


# ---------------------------------------------------------------------------------------------
# 7. MPI

MPI_CASES = {
    # name: (options, rank counts, field tolerance, face tolerance)
    "adaptive": (BLAST + ["-pic_grid", "adaptive"], (1, 2, 3), 1e-8, 1e-10),
    "adaptive-split-merge": (BLAST + ["-pic_grid", "adaptive", "-pic_ppc_min", PPC_MIN, "-pic_ppc_max", PPC_MAX],
                             (1, 2), 1e-8, 1e-10),
    "stretched": (BLAST + ["-pic_grid", "stretched", "-pic_grid_stretch", 1.01, "-pic_interp", "quadratic"],
                  (1, 2), 1e-10, 0.0),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", list(MPI_CASES))
def test_ranks_agree(tmp_path, case):
    args, ranks, tol, ftol = MPI_CASES[case]
    # the same steps, final time, regrids, splits and merges; the faces to ftol (absolute), the
    # fields to tol (relative), the same particle count
    runs = ranks_agree(args, tmp_path, ranks, rtol=tol, field_tol={"faces": (0.0, ftol)})
    for r in ranks[1:]:
        s, o = runs[r]
        assert_conserved(s, o, mass_tol=1e-14)
        if "adaptive" in case:
            # the partition follows the particles as the faces move (without the balancer the
            # fullest rank ends with 1.6-1.8 times the mean here); the last check was at most 19
            # steps before the end
            assert s["repartitions"] > 0 and s["imbalance"] < 1.15, (s.get("repartitions"), s["imbalance"])


# ---------------------------------------------------------------------------------------------
# the Lagrangian scheme on a stretched grid

@pytest.mark.slow
def test_lagrange_on_stretched_grid(tmp_path):
    """The zones start as the stretched cells and are remapped onto them: mass exact, energy
    round-off, L1 close to the uniform grid's (measured 6.6e-3 against 5.6e-3 at 100 cells)."""
    args = ["-pic_scene", "sod", "-pic_scheme", "lagrange", "-pic_da_grid_x", 100]
    su, _ = run_and_load(args, tmp_path, name="u.h5")
    ss, os_ = run_and_load(args + ["-pic_grid", "stretched", "-pic_grid_stretch", 1.01], tmp_path, name="s.h5")
    assert os_.attrs["grid"] == "stretched"
    assert np.allclose(os_.grid["faces"], geometric(100, 1.01), rtol=0, atol=1e-14)
    assert ss["mass_rel_change"] == 0.0 and abs(ss["energy_rel_change"]) < 1e-12
    assert ss["l1_rho"] <= 1.5 * su["l1_rho"], (ss["l1_rho"], su["l1_rho"])
    mine = python_l1_rho(os_)
    assert abs(ss["l1_rho"] - mine) <= 0.05 * mine, (ss["l1_rho"], mine)


# ---------------------------------------------------------------------------------------------
# a reference file from a non-uniform run (-pic_reference FILE)

def overlap_remap_rho(faces, ref_faces, ref_rho):
    """The reference density averaged over each cell of faces by exact overlap."""
    W = np.clip(np.minimum(faces[1:, None], ref_faces[None, 1:]) - np.maximum(faces[:-1, None], ref_faces[None, :-1]),
                0, None)
    return (W @ ref_rho) / np.diff(faces)


@pytest.mark.slow
@pytest.mark.parametrize("run_grid", ["uniform", "stretched"])
def test_reference_file_on_its_own_faces(tmp_path, run_grid):
    """A 400-cell run on the refined-middle table as the reference of a 100-cell run: the remap
    must use the reference's faces (before the fix it took a uniform width from the first and
    last centres: l1_rho 6.3e-2 instead of 8.5e-3 for the uniform run)."""
    ref = tmp_path / "ref.h5"
    run(["-pic_scene", "sod", "-pic_ppc", 20, "-pic_grid_faces", write_faces(tmp_path / "f.txt", refined_middle(400)),
         "-pic_output", ref], cwd=tmp_path)
    g = ["-pic_grid", "stretched", "-pic_grid_stretch", 1.01] if run_grid == "stretched" else []
    s, out = run_and_load(["-pic_scene", "sod", "-pic_ppc", 20, "-pic_da_grid_x", 100, "-pic_reference", ref] + g, tmp_path)
    r = load(ref)
    f = out.grid["faces"]
    mine = float(np.sum(np.abs(out.grid["rho"] - overlap_remap_rho(f, r.grid["faces"], r.grid["rho"])) * np.diff(f)))
    assert out.attrs["l1_rho"] == pytest.approx(mine, rel=1e-9)


# ---------------------------------------------------------------------------------------------
# restarts

def _restart_pair(tmp_path, args, steps=300, half=150):
    """(straight run to steps, run restarted from the checkpoint at half)"""
    full = run_and_load(args + ["-pic_ts_max_steps", steps], tmp_path, name="full.h5")
    run(args + ["-pic_ts_max_steps", half, "-pic_checkpoint_interval", half, "-pic_checkpoint_file", tmp_path / "ck.h5",
                "-pic_output", tmp_path / "half.h5"], cwd=tmp_path)
    rest = run_and_load(["-pic_restart", tmp_path / "ck.h5", "-pic_ts_max_steps", steps,
                         "-pic_checkpoint_file", tmp_path / "ck2.h5"], tmp_path, name="rest.h5")
    return full, rest


def _assert_same_run(full, rest):
    (sf, of), (sr, orr) = full, rest
    assert sr["restart_step"] == 150 and sr["steps"] == sf["steps"]
    assert np.array_equal(orr.grid["faces"], of.grid["faces"])
    for k in GRID_FIELDS:
        assert np.array_equal(orr.grid[k], of.grid[k]), k
    assert abs(sr["energy_rel_change"]) < 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("extra", [["-pic_grid", "stretched", "-pic_grid_stretch", 1.01],
                                   ["-pic_grid", "stretched", "-pic_ppc_min", PPC_MIN, "-pic_ppc_max", PPC_MAX]],
                         ids=["stretched", "stretched-split-merge"])
def test_restart_stretched_continues_the_run(tmp_path, extra):
    """The stretched faces are rebuilt from the same options: a restart is the same run, bit for bit."""
    _assert_same_run(*_restart_pair(tmp_path, BLAST + extra))


@pytest.mark.slow
def test_restart_adaptive_continues_the_run(tmp_path):
    """The checkpoint holds the faces of its step (and the regrid count): bit for bit."""
    _assert_same_run(*_restart_pair(tmp_path, BLAST + ["-pic_grid", "adaptive"]))


@pytest.mark.slow
def test_restart_with_another_grid_is_refused(tmp_path):
    """The grid type defines the state: a restart with another one stops, naming -pic_grid."""
    run(BLAST + ["-pic_ts_max_steps", 150, "-pic_checkpoint_interval", 150, "-pic_checkpoint_file", tmp_path / "ck.h5",
                 "-pic_output", tmp_path / "half.h5"], cwd=tmp_path)
    res = run(["-pic_restart", tmp_path / "ck.h5", "-pic_ts_max_steps", 300, "-pic_grid", "stretched",
               "-pic_grid_stretch", 1.05, "-pic_checkpoint_file", tmp_path / "ck2.h5", "-pic_output", tmp_path / "r.h5"],
              cwd=tmp_path, check=False)
    assert res.returncode != 0
    assert "-pic_grid" in res.stderr


@pytest.mark.slow
def test_momentum_through_regrids_and_resampling(tmp_path):
    """On a periodic domain the scheme conserves momentum (the face pressures telescope). With
    regrids every 3 steps and splitting and merging, the particles' total momentum stays at its
    initial value (0: the riemann scene starts at rest) to round-off of the momentum that moves,
    and the cells' momentum sum rho_i u_i h_i over the final faces is the particles'."""
    args = ["-pic_scene", "riemann", "-pic_bc_left", "periodic", "-pic_bc_right", "periodic", "-pic_reference", "none",
            "-pic_da_grid_x", 100, "-pic_ppc", 20, "-pic_grid", "adaptive", "-pic_grid_interval", 3,
            "-pic_ppc_min", 15, "-pic_ppc_max", 40, "-pic_ts_max_steps", 300]
    s, out = run_and_load(args, tmp_path)
    assert s["regrids"] > 50 and s["splits"] > 0 and s["merges"] > 0
    m, u = out.particles["m"], out.particles["u"]
    scale = np.sum(m * np.abs(u))
    assert scale > 0.01  # the gas moves
    assert abs(np.sum(m * u)) < 1e-13 * scale, (np.sum(m * u), scale)
    h = np.diff(out.grid["faces"])
    assert abs(np.sum(out.grid["rho"] * out.grid["u"] * h) - np.sum(m * u)) < 1e-13 * scale
    assert s["mass_rel_change"] == 0 and abs(s["energy_rel_change"]) < 1e-12
