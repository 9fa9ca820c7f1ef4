"""The scenes of issue 3 with an exact solution (sod, vacuum, riemann, toro1-5, leblanc, noh, sedov,
and examples/mach1000.opts for riemann), and shuosher, which has none.

Every scene runs at a few resolutions (the scene's own domain, final time, gamma, viscosity and
ends; modest cells and particles per cell so that the module stays fast). For each run:

- it lands exactly on the final time, with status "complete", and the ends are the ones the
  scene's file comment describes (bc_left/bc_right);
- conservation: between walls (sod, vacuum, sedov) mass_rel_change is exactly 0 and nothing
  enters (mass_in = energy_in = 0); with open ends mass_rel_change/energy_rel_change are the
  balance residuals (mass - mass0 - mass_in)/mass0, below 1e-12 (measured: 3e-16 for mass,
  1e-13 for energy at most), and the same residuals recomputed from the HDF5 attributes agree;
- no NaN, no negative density, energy or pressure on the grid, no particle with m <= 0, e < 0
  or an individual density <= 0;
- l1_rho below 1.5 times the value measured at the tested resolution (MEASURED below, the
  numbers of the convergence runs made when this file was written; this machine, these
  options), and, where it holds, decreasing under refinement at fixed particles per cell;
- the program's l1_rho agrees with the exact Riemann solution computed here in Python
  (conftest.RiemannSolution, independent of src/riemann.c) within 5 %: the program averages the
  exact density over a cell with a 16-point midpoint rule, the Python side integrates piecewise
  between the wave fronts by Gauss-Legendre, which differ where a front lies inside a cell
  (measured differences at the tested resolutions: 2.7 % for toro3, 1.6 % for toro5, below
  1 % for the others).

The scenes whose ends are crossed by a uniform far-field state also check mass_in against the
flux of that state, (rho u)_left - (rho u)_right times t: particles enter and leave whole, so
it may differ by at most one particle mass, rho h/ppc of the denser end (measured: 0.25 of one
at most, mach1000; 0.16 toro4, 0 for the others). energy_in also includes the work of the end pressure; it must agree with
[u (rho u^2/2 + p/(gamma-1) + p)]_left - [...]_right times t within 1.5e-4 of the sum of the
two fluxes' magnitudes (measured: 8.4e-5 for toro5, 5.1e-5 for mach1000, 1.1e-5 for toro4,
1.5e-6 for toro2, below 1e-7 for the others).

Convergence, l1_rho at 100 / 200 / 400 cells (50 particles per cell unless said):
  sod       9.838e-3  6.147e-3  4.619e-3
  vacuum    7.186e-3  4.346e-3  2.668e-3
  riemann   2.291e-2  1.125e-2  7.315e-3  (L (1, 0.5, 1), R (0.25, 0.5, 0.2), x0 0.3 on [-0.5, 1.5], t 0.25)
  toro1     1.200e-2  6.984e-3  4.278e-3
  toro2     3.119e-2  1.843e-2  1.182e-2
  toro3     4.464e-2  3.155e-2  2.334e-2
  toro4     4.789e-1  2.904e-1  2.232e-1
  toro5     6.762e-2  4.463e-2  3.329e-2
  noh       8.760e-2  6.000e-2  4.260e-2
  mach1000  9.158e-2  5.383e-2  3.668e-2
  leblanc   1.578e-1  1.352e-1  1.051e-1  (20 particles per cell; 900 cells: 1.062e-1)
  sedov     6.949e-2  5.450e-2  9.978e-2  (20 per cell: 8.92e-2, 1.38e-1, 2.65e-1)
The tested resolution is 200 cells (leblanc 400) and the bound 1.5 times the value there.

Limitations (documented, tested for what does hold):
- leblanc: PIC puts the shock at x = 8.6 instead of 7.97 (energy spike at the contact: the cell
  energy peaks at 5 to 30 against 0.19 in the exact right star state); at 200, 225, 300 and
  450 cells the shock even reaches the right end by t = 6 and gas leaves (mass_in < 0, e.g.
  -2.3e-3 at 200 cells), so mass_in = 0 is not asserted. What holds: conservation, positivity,
  an l1_rho that decreases from 100 to 400 cells (not beyond: 900 cells give the same), and the
  rarefaction, where the pressure converges: mean relative pressure error over 1.2 < x < 5
  (between the head at 1.0 and the tail at 5.97) 8.4e-2, 5.4e-2, 2.6e-2 at 100, 200, 400
  cells (1.7e-2 at 900). The density there does not converge at fixed particles per cell: it is
  M_i/h, counted in quanta of 1/20 of the left density (about 5 % error at any resolution).
- sedov: the shock trails (the density crossing rho = 3.5, half the jump 1 -> 6, is at
  0.7703 at 200 cells x 50, 0.51 % behind x = 0.7742; 0.73 % at 400 x 50, 0.91 % at
  400 x 100), and at fixed particles per cell l1_rho grows with refinement beyond 200 cells
  (table above), so only the 200-cell run is tested: l1_rho bound and the shock within 1 %.
- shuosher: no exact solution. The shock (the right-most crossing of p = (1 + 10.333)/2) is at
  2.3710 at 400 cells x 20 (2.3718 at 200, 2.3701 at 800), while a second-order MUSCL-HLL
  solution of the same problem at 8000 cells (written in numpy for this check, not part of the
  suite) has it at 2.3966, and a Mach 3 shock into rho = 1, p = 1 alone would be at
  -4 + 3 sqrt(1.4) 1.8 = 2.389: PIC trails by 0.026 without converging under refinement. The
  test asserts |x_shock - 2.39| < 0.03 (measured 0.019, 1.5x), the balance, and mass_in
  against the inflow flux rho u t of the post-shock state.
- sod (and every shock): with the individual-density scheme at CFL 0.5 the shocked plateau
  converges to a density 0.4 % too high and a pressure 0.3 % too low (0.26656 and 0.30223 at
  400 cells against 0.26557 and 0.30313; 0.26677 at 1600 cells), and the shock trails by
  0.0012 at 400, 800 and 1600 cells; the classic scheme gets 0.26552 at 400 cells, and the
  individual scheme at -pic_cfl 0.1 gets 0.26563. The update rho_k exp(-tau div u) of the
  particle densities across a shock has an error of order tau that does not vanish under
  refinement at fixed CFL: test_sod_shocked_plateau_classic asserts 0.1 %,
  test_sod_shocked_plateau_individual bounds the bias and checks that it shrinks with the step.
"""
import math

import numpy as np
import pytest

from conftest import (EXAMPLES_DIR, RIEMANN_SCENES, RiemannSolution, assert_physical, balance_residuals,
                      front, l1_python, riemann_solution, run_and_load, slow_except)

RIEMANN_ARGS = ["-pic_scene", "riemann", "-pic_riemann_left", "1,0.5,1", "-pic_riemann_right", "0.25,0.5,0.2",
                "-pic_riemann_x0", 0.3, "-pic_domain", "-0.5,1.5", "-pic_ts_max_time", 0.25]
RIEMANN_STATES = ((1.0, 0.5, 1.0), (0.25, 0.5, 0.2), 0.3, 1.4, (-0.5, 1.5), 0.25)

# scene: (options, final time, (bc_left, bc_right), resolutions, ppc, tested cells,
#         measured l1_rho by cells, whether l1_rho decreases under refinement)
SCENES = {
    "sod": (["-pic_scene", "sod"], 0.2, ("wall", "wall"), (100, 200, 400), 50, 200,
            {100: 9.838e-3, 200: 6.147e-3, 400: 4.619e-3}, True),
    "vacuum": (["-pic_scene", "vacuum"], 0.05, ("wall", "wall"), (100, 200, 400), 50, 200,
               {100: 7.186e-3, 200: 4.346e-3, 400: 2.668e-3}, True),
    "riemann": (RIEMANN_ARGS, 0.25, ("inflow", "outflow"), (100, 200, 400), 50, 200,
                {100: 2.291e-2, 200: 1.125e-2, 400: 7.315e-3}, True),
    "toro1": (["-pic_scene", "toro1"], 0.2, ("inflow", "outflow"), (100, 200, 400), 50, 200,
              {100: 1.200e-2, 200: 6.984e-3, 400: 4.278e-3}, True),
    "toro2": (["-pic_scene", "toro2"], 0.15, ("outflow", "outflow"), (100, 200, 400), 50, 200,
              {100: 3.119e-2, 200: 1.843e-2, 400: 1.182e-2}, True),
    "toro3": (["-pic_scene", "toro3"], 0.012, ("outflow", "outflow"), (100, 200, 400), 50, 200,
              {100: 4.464e-2, 200: 3.155e-2, 400: 2.334e-2}, True),
    "toro4": (["-pic_scene", "toro4"], 0.035, ("inflow", "inflow"), (100, 200, 400), 50, 200,
              {100: 4.789e-1, 200: 2.904e-1, 400: 2.232e-1}, True),
    "toro5": (["-pic_scene", "toro5"], 0.012, ("outflow", "inflow"), (100, 200, 400), 50, 200,
              {100: 6.762e-2, 200: 4.463e-2, 400: 3.329e-2}, True),
    "noh": (["-pic_scene", "noh"], 0.6, ("wall", "inflow"), (100, 200, 400), 50, 200,
            {100: 8.760e-2, 200: 6.000e-2, 400: 4.260e-2}, True),
    "mach1000": (["-options_file", EXAMPLES_DIR / "mach1000.opts"], 4.2e-4, ("inflow", "outflow"), (100, 200, 400), 50, 200,
                 {100: 9.158e-2, 200: 5.383e-2, 400: 3.668e-2}, True),
    "leblanc": (["-pic_scene", "leblanc"], 6.0, ("outflow", "outflow"), (100, 200, 400), 20, 400,
                {100: 1.578e-1, 200: 1.352e-1, 400: 1.051e-1}, True),
    "sedov": (["-pic_scene", "sedov"], 0.5, ("wall", "wall"), (200,), 50, 200,
              {100: 6.949e-2, 200: 5.450e-2, 400: 9.978e-2}, False),
}

# the exact solutions computed here: Riemann problems, and Noh's shock
PYTHON_EXACT = dict(RIEMANN_SCENES, riemann=RIEMANN_STATES)

# scenes whose open ends are crossed by a uniform far-field state up to the final time
FLUX_SCENES = ("riemann", "toro1", "toro2", "toro4", "toro5", "noh", "mach1000")

# Noh's problem (src/scenes/noh.c): cold gas (1, -1, 1e-6) onto the wall at x = 0, gamma 5/3
NOH = dict(rho0=1.0, u0=-1.0, p0=1e-6, g=5.0 / 3.0)


def noh_exact_cell_average(n, t):
    """Cell averages on [0, 1] of the density of Noh's planar problem: the shock x = D t from the
    quadratic D^2 + (3 - g)/2 U D - ((g - 1)/2 U^2 + c0^2) = 0 (jump conditions with p0)."""
    g, U, r0, p0 = NOH["g"], -NOH["u0"], NOH["rho0"], NOH["p0"]
    c2 = g * p0 / r0
    b = 0.5 * (3.0 - g) * U
    D = 0.5 * (-b + math.sqrt(b * b + 4.0 * (0.5 * (g - 1.0) * U * U + c2)))
    rho1 = r0 * (U + D) / D
    xs = D * t
    edges = np.linspace(0.0, 1.0, n + 1)
    behind = np.clip(xs - edges[:-1], 0.0, edges[1:] - edges[:-1]) * n  # fraction of the cell behind the shock
    return rho1 * behind + r0 * (1.0 - behind)


def state_fluxes(w, g):
    """(mass flux, energy flux) of a uniform state (rho, u, p)."""
    rho, u, p = w
    if rho == 0:
        return 0.0, 0.0
    return rho * u, u * (0.5 * rho * u * u + p / (g - 1.0) + p)


_RUNS = {}


def scene_runs(name, tmp_path_factory):
    """{cells: (summary, Output)} of a scene at its resolutions, run once per session."""
    if name not in _RUNS:
        args, _, _, cells, ppc, _, _, _ = SCENES[name]
        d = tmp_path_factory.mktemp(name)
        _RUNS[name] = {n: run_and_load(list(args) + ["-pic_da_grid_x", n, "-pic_ppc", ppc], d, name="%s%d.h5" % (name, n))
                       for n in cells}
    return _RUNS[name]


@pytest.fixture(scope="module", params=slow_except(list(SCENES), "sedov"))
def series(request, tmp_path_factory):
    return request.param, scene_runs(request.param, tmp_path_factory)


def test_final_time_and_status(series):
    name, runs = series
    tfinal = SCENES[name][1]
    for n, (s, out) in runs.items():
        assert s["time"] == tfinal and out.attrs["time"] == tfinal, (n, s["time"], out.attrs["time"])
        assert out.attrs["status"] == "complete"
        assert s["cells"] == n and out.grid["rho"].size == n


def test_ends_are_the_scenes(series):
    name, runs = series
    for s, out in runs.values():
        assert (out.attrs["bc_left"], out.attrs["bc_right"]) == SCENES[name][2]


def test_grid_covers_the_domain(series):
    """Cell centres are those of the scene's domain (-pic_domain for riemann)."""
    name, runs = series
    dom = PYTHON_EXACT[name][4] if name in PYTHON_EXACT else (0.0, 1.0)  # noh, sedov: [0, 1]
    for n, (s, out) in runs.items():
        h = (dom[1] - dom[0]) / n
        assert np.allclose(out.grid["x"], dom[0] + (np.arange(n) + 0.5) * h, rtol=0, atol=1e-12 * (dom[1] - dom[0]))
        assert out.particles["x"].min() >= dom[0] and out.particles["x"].max() <= dom[1]


def test_conservation(series):
    name, runs = series
    closed = SCENES[name][2][0] in ("wall", "periodic") and SCENES[name][2][1] in ("wall", "periodic")
    for n, (s, out) in runs.items():
        mres, eres = balance_residuals(out.attrs)
        assert abs(mres) < 1e-12 and abs(eres) < 1e-12, (n, mres, eres)
        assert abs(s["energy_rel_change"]) < 1e-12, (n, s["energy_rel_change"])
        if closed:
            assert s["mass_rel_change"] == 0.0, (n, s["mass_rel_change"])
            assert out.attrs["mass_in"] == 0.0 and out.attrs["energy_in"] == 0.0
            assert "mass_in" not in s
        else:
            assert abs(s["mass_rel_change"]) < 1e-12, (n, s["mass_rel_change"])
            # the summary's residuals are the balance ones, and its mass_in/energy_in the attributes'
            assert abs(s["mass_rel_change"] - mres) < 1e-14 and abs(s["energy_rel_change"] - eres) < 1e-13
            assert s["mass_in"] == pytest.approx(out.attrs["mass_in"], rel=1e-6, abs=1e-15)
            assert s["energy_in"] == pytest.approx(out.attrs["energy_in"], rel=1e-6, abs=1e-12)


def test_physical(series):
    _, runs = series
    for s, out in runs.values():
        assert_physical(out)


def test_l1_bound(series):
    name, runs = series
    _, _, _, _, _, tested, measured, _ = SCENES[name]
    l1 = runs[tested][0]["l1_rho"]
    assert 0 < l1 < 1.5 * measured[tested], "%s at %d cells: l1_rho %.4e, measured %.4e" % (name, tested, l1, measured[tested])


@pytest.mark.slow
@pytest.mark.parametrize("name", [k for k in SCENES if SCENES[k][7]])
def test_l1_decreases(name, tmp_path_factory):
    """Not sedov: documented above, l1_rho grows with refinement at fixed ppc. leblanc with the
    individual scheme's default rules (issue 15, the relax exchange): 1.239e-1, 1.278e-1, 9.62e-2 at
    100, 200, 400 cells (the volume exchange 1.224e-1, 1.267e-1, 9.63e-2; the paper's rules:
    1.578e-1, 1.352e-1, 1.051e-1), lower at each resolution but not
    falling from 100 to 200: for it the finest must be the lowest and below the coarsest by 15 %."""
    runs = scene_runs(name, tmp_path_factory)
    errors = [runs[n][0]["l1_rho"] for n in sorted(runs)]
    if name == "leblanc":
        assert errors[-1] == min(errors) and errors[-1] < 0.85 * errors[0], "%s: %s" % (name, errors)
        return
    assert all(a > b for a, b in zip(errors, errors[1:])), "%s: %s" % (name, errors)


@pytest.mark.slow
@pytest.mark.parametrize("name", [k for k in SCENES if k != "sedov"])
def test_l1_matches_python(name, tmp_path_factory):
    """Not sedov: no independent exact solution here (the similarity solution is in sedov.c)."""
    runs = scene_runs(name, tmp_path_factory)
    n = SCENES[name][5]
    s, out = runs[n]
    if name == "noh":
        mine = float(np.sum(np.abs(out.grid["rho"] - noh_exact_cell_average(n, out.attrs["time"]))) / n)
    else:
        L, R, x0, g, dom, _ = PYTHON_EXACT[name]
        mine = l1_python(out, RiemannSolution(L, R, x0, g), dom)
    assert abs(s["l1_rho"] - mine) <= 0.05 * mine, (name, s["l1_rho"], mine)


@pytest.mark.slow
@pytest.mark.parametrize("name", FLUX_SCENES)
def test_boundary_flux_is_the_far_field_flux(name, tmp_path_factory):
    """mass_in and energy_in against the fluxes of the uniform states at the two ends (see the
    module docstring for the bounds), at the tested resolution."""
    _, tfinal, _, _, ppc, n, _, _ = SCENES[name]
    s, _ = scene_runs(name, tmp_path_factory)[n]
    if name == "noh":
        L = R = (NOH["rho0"], NOH["u0"], NOH["p0"])
        g, dom = NOH["g"], (0.0, 1.0)
        fl = (0.0, 0.0)  # a wall at the left
    else:
        L, R, _, g, dom, _ = PYTHON_EXACT[name]
        fl = state_fluxes(L, g)
    fr = state_fluxes(R, g)
    h = (dom[1] - dom[0]) / n
    particle = max(L[0], R[0]) * h / ppc
    dm = s["mass_in"] - (fl[0] - fr[0]) * tfinal
    de = (s["energy_in"] - (fl[1] - fr[1]) * tfinal) / ((abs(fl[1]) + abs(fr[1])) * tfinal)
    assert abs(dm) <= particle * (1 + 1e-9), (name, s["mass_in"], dm, particle)
    assert abs(de) < 1.5e-4, (name, s["energy_in"], de)


# --- leblanc: what holds -------------------------------------------------------------------------

@pytest.mark.slow
def test_leblanc_rarefaction_pressure_converges(tmp_path_factory):
    """Mean relative pressure error over 1.2 < x < 5, inside the rarefaction: 8.4e-2, 5.4e-2,
    2.6e-2 at 100, 200, 400 cells (20 ppc); bound 1.5x at 400 cells, and decreasing."""
    runs = scene_runs("leblanc", tmp_path_factory)
    sol, _, t = riemann_solution("leblanc")
    errs = []
    for n in sorted(runs):
        out = runs[n][1]
        x = out.grid["x"]
        _, _, pex = sol.sample(x, t)
        sel = (x > 1.2) & (x < 5.0)
        errs.append(float(np.mean(np.abs(out.grid["p"][sel] - pex[sel]) / pex[sel])))
    assert errs[0] > errs[1] > errs[2], errs
    assert errs[2] < 1.5 * 2.6e-2, errs


# --- sedov: the shock position --------------------------------------------------------------------

def test_sedov_shock_position(tmp_path_factory):
    """The crossing of rho = 3.5 (half the jump 1 -> 6) within 1 % of the exact shock x = 0.7742
    (measured 0.7703, 0.51 % behind, at 200 cells x 50; see the module docstring)."""
    out = scene_runs("sedov", tmp_path_factory)[200][1]
    xs = front(out.grid["x"], out.grid["rho"], 3.5)
    assert abs(xs / 0.7742 - 1.0) < 0.01, xs
    # the similarity solution's peak density is (gamma+1)/(gamma-1) = 6 at the shock; the
    # smeared peak is lower, but not above it (measured 5.68)
    assert 4.5 < out.grid["rho"].max() <= 6.0 + 1e-12


# --- shuosher: no exact solution ---------------------------------------------------------------

SHUOSHER_L = (3.857143, 2.629369, 10.33333)


@pytest.fixture(scope="module")
def shuosher(tmp_path_factory):
    d = tmp_path_factory.mktemp("shuosher")
    return run_and_load(["-pic_scene", "shuosher", "-pic_ppc", 20], d)


@pytest.mark.slow
def test_shuosher_runs_and_balances(shuosher):
    s, out = shuosher
    assert s["time"] == 1.8 and out.attrs["time"] == 1.8 and out.attrs["status"] == "complete"
    assert s["cells"] == 400
    assert (out.attrs["bc_left"], out.attrs["bc_right"]) == ("inflow", "outflow")
    assert "l1_rho" not in s and "l1_rho" not in out.attrs  # no exact solution: reference none
    mres, eres = balance_residuals(out.attrs)
    assert abs(mres) < 1e-12 and abs(eres) < 1e-12, (mres, eres)
    assert abs(s["mass_rel_change"]) < 1e-12 and abs(s["energy_rel_change"]) < 1e-12
    assert_physical(out)


@pytest.mark.slow
def test_shuosher_inflow_mass(shuosher):
    """Only the post-shock state flows in at the left (the gas at the right end is at rest), so
    mass_in = rho u t = 18.2555 within one particle mass, 3.857 * 0.025/20 = 4.8e-3 (measured
    3.6e-4)."""
    s, _ = shuosher
    expected = SHUOSHER_L[0] * SHUOSHER_L[1] * 1.8
    assert abs(s["mass_in"] - expected) <= SHUOSHER_L[0] * 0.025 / 20, (s["mass_in"], expected)


@pytest.mark.slow
def test_shuosher_shock_position(shuosher):
    """The right-most crossing of the mid pressure (1 + 10.333)/2: measured 2.3710 against the
    known ~2.39 (see the module docstring), bound |x - 2.39| < 0.03. Ahead of it the gas is
    still at rest with p = 1: the smeared foot of the shock decays by a factor ~7 per cell
    (p - 1 = 1.1e-2 one cell ahead of x + 0.1, 1e-14 after 15), so from 0.5 (20 cells) ahead
    on p and u are undisturbed to 1e-8."""
    _, out = shuosher
    x = out.grid["x"]
    xs = front(x, out.grid["p"], 0.5 * (1.0 + SHUOSHER_L[2]))
    assert abs(xs - 2.39) < 0.03, xs
    ahead = x > xs + 0.5
    assert np.max(np.abs(out.grid["p"][ahead] - 1.0)) < 1e-8
    assert np.max(np.abs(out.grid["u"][ahead])) < 1e-8


# --- the shocked plateau of Sod's problem ---------------------------------------------------------

PAPER_RULES = ["-pic_density_update", "exp", "-pic_pressure_average", "mass", "-pic_energy_exchange", "mass"]


def _plateau(scheme, cfl, tmp_path, rules=()):
    _, out = run_and_load(["-pic_scene", "sod", "-pic_scheme", scheme, "-pic_da_grid_x", 400, "-pic_ppc", 50,
                           "-pic_cfl", cfl] + list(rules), tmp_path, name="%s_%g_%d.h5" % (scheme, cfl, len(rules)))
    x = out.grid["x"]
    sel = (x > 0.72) & (x < 0.84)
    return float(np.mean(out.grid["rho"][sel])), float(np.mean(out.grid["p"][sel]))


@pytest.mark.slow
def test_sod_shocked_plateau_classic(tmp_path):
    """Mean density and pressure over 0.72 < x < 0.84 (between the contact at 0.685 and the shock
    at 0.850) at 400 cells x 50 against the exact 0.26557 and 0.30313 (Toro's star state), within
    0.1 %: classic measured 0.26552 and 0.30303 (0.02 %, 0.03 %)."""
    rho, p = _plateau("classic", 0.5, tmp_path)
    assert abs(rho / 0.26557 - 1) < 1e-3 and abs(p / 0.30313 - 1) < 1e-3, (rho, p)


@pytest.mark.slow
def test_sod_shocked_plateau_individual(tmp_path):
    """A limitation of the paper's individual-density scheme (its rules: exp, mass, mass), measured
    and bounded: behind a shock the particle densities, advanced by exp(-tau div u) (25), are not the Rankine-Hugoniot density
    (the continuity equation in that form holds only where the flow is smooth), so the pressure
    the particles carry is off. At CFL 0.5 the plateau density is 0.37 % high (0.26656, pressure
    0.30 % low) and it does not converge with the grid at a fixed CFL (0.26677 at 1600 cells);
    it shrinks with the time step: 0.26563 (0.02 %, pressure 0.12 % low) at CFL 0.1. Asserted:
    within 0.6 % at CFL 0.5; at CFL 0.1 within 0.2 %, and the density error at most a third of
    the CFL-0.5 one."""
    rho5, p5 = _plateau("individual", 0.5, tmp_path, PAPER_RULES)
    rho1, p1 = _plateau("individual", 0.1, tmp_path, PAPER_RULES)
    assert abs(rho5 / 0.26557 - 1) < 6e-3 and abs(p5 / 0.30313 - 1) < 6e-3, (rho5, p5)
    assert abs(rho1 / 0.26557 - 1) < 2e-3 and abs(p1 / 0.30313 - 1) < 2e-3, (rho1, p1)
    assert abs(rho1 / 0.26557 - 1) <= abs(rho5 / 0.26557 - 1) / 3, (rho1, rho5)


@pytest.mark.slow
def test_sod_shocked_plateau_individual_default(tmp_path):
    """The default rules (the jacobian update is the Jacobian of the particle move, so it reaches
    the Rankine-Hugoniot density) have the paper's limitation no more: at CFL 0.5 the plateau
    is within 0.1 % like the classic scheme's, measured 0.26552 and 0.30302 (0.02 %, 0.04 %)."""
    rho, p = _plateau("individual", 0.5, tmp_path)
    assert abs(rho / 0.26557 - 1) < 1e-3 and abs(p / 0.30313 - 1) < 1e-3, (rho, p)
