"""Noise of the individual-density scheme against the classic one, at equal particles per cell.

In the classic scheme the cell pressure is (gamma-1) rho_i e_i with rho_i = M_i/h, so the counting
noise of M_i (an integer number of particles in the cell, +-1 of ~20) drives pressure and then
velocity. With individual particle densities the pressure is the mass average of particle
pressures, which does not see the count: pressure and velocity are much smoother. The density
itself, M_i/h, is particle counting in both schemes, so its total variation (TV) is the same in
both (counting noise is not changed by the modification); that is checked for linear
interpolation, and the assertions on the benefit are on pressure and velocity.

Measured on Sod's tube, TV summed over the plateaus 0.50 < x < 0.67 and 0.71 < x < 0.83
(exactly constant in the exact solution), individual / classic, with the paper's rules of the
individual scheme (before issue 15; with today's default rules, the relax exchange, at 400 cells:
10 ppc linear 0.05, 0.08, 1.05; quadratic 0.03, 0.04, 1.09; 50 ppc linear 0.22, 0.38, 1.00;
quadratic 0.10, 0.14, 1.00; with the volume exchange 0.06, 0.09 / 0.03, 0.05 / 0.25, 0.40 / 0.11,
0.14):

   cells ppc interp      pressure   velocity   density
    400   10  linear       0.05       0.07       1.08
    400   10  quadratic    0.05       0.07       1.08
    400   50  linear       0.20       0.34       0.98
    400   50  quadratic    0.19       0.32       1.35
    200   10  linear       0.13       0.21       1.00
    200   50  linear       0.58       0.72       0.99

400 cells are used: the TV of the noise grows with the number of cells in the plateaus, while
both schemes share a deterministic start-up wave in the velocity at the rarefaction tail
(~0.02 in u) that at 200 cells and 50 ppc is as large as the noise and hides the difference
(ratio 0.72 for velocity). At 400 cells the worst measured ratio is 0.34, so "ratio < 0.7" asks
for a clear factor (> 1.4) with a 2x margin over the measurements.
"""
import numpy as np
import pytest

from conftest import exact_for, run_and_load, slow_except, total_variation

CELLS = 400
PLATEAUS = ((0.50, 0.67), (0.71, 0.83))
RATIO = 0.7


def plateau_tv(out, field):
    x, v = out.grid["x"], out.grid[field]
    return sum(total_variation(v[(x > a) & (x < b)]) for a, b in PLATEAUS)


_cache = {}


def pair(ppc, interp, tmp_path_factory):
    """The classic and the individual run at (ppc, interp), each made once per module."""
    key = (ppc, interp)
    if key not in _cache:
        d = tmp_path_factory.mktemp("noise")
        res = {}
        for scheme in ("classic", "individual"):
            _, out = run_and_load(["-pic_scene", "sod", "-pic_scheme", scheme, "-pic_interp", interp,
                                   "-pic_da_grid_x", CELLS, "-pic_ppc", ppc], d, name="%s.h5" % scheme)
            res[scheme] = out
        _cache[key] = res
    return _cache[key]


CASES = [(ppc, interp) for ppc in (10, 50) for interp in ("linear", "quadratic")]
TABLE = slow_except(CASES, (10, "linear"), unpack=True)  # the quick subset: one pair of runs


@pytest.mark.parametrize("ppc,interp", TABLE)
def test_plateaus_are_constant_states_of_the_runs(ppc, interp, tmp_path_factory):
    """The TV is a measure of noise only where the run's solution is constant, so the windows
    PLATEAUS are checked against both runs: at the program's final time each window lies inside
    one constant state of the exact solution, at least 5 of the program's cells from the nearest
    wave front (the smeared fronts reach 2-3 cells), holds at least 40 of its cells, and the
    run's mean density, velocity and pressure over the window are that state's to 2 % (measured
    0.65 % at most; a front reaching into a window would move the mean density by more: the
    contact's jump is 40 % of the state)."""
    sol, _ = exact_for("sod")
    for scheme, out in pair(ppc, interp, tmp_path_factory).items():
        t, x, faces = out.attrs["time"], out.grid["x"], out.grid["faces"]
        fronts = np.array(sol.breakpoints(t))
        for a, b in PLATEAUS:
            inside = (x > a) & (x < b)
            h = np.diff(faces)[inside].max()
            assert inside.sum() >= 40, (scheme, a, b, inside.sum())
            near = fronts[(fronts > a - 5 * h) & (fronts < b + 5 * h)]
            assert near.size == 0, "%s: a wave front at %s within 5 cells of the window (%g, %g) at t = %g" % (
                scheme, near, a, b, t)
            state = [v[0] for v in sol.sample(np.array([0.5 * (a + b)]), t)]
            for name, exact in zip(("rho", "u", "p"), state):
                mean = float(np.mean(out.grid[name][inside]))
                assert abs(mean / exact - 1.0) < 0.02, "%s: mean %s %.5f over (%g, %g), exact %.5f" % (
                    scheme, name, mean, a, b, exact)


@pytest.mark.parametrize("field", ["p", "u"])
@pytest.mark.parametrize("ppc,interp", TABLE)
def test_individual_is_smoother(ppc, interp, field, tmp_path_factory):
    res = pair(ppc, interp, tmp_path_factory)
    tv_c = plateau_tv(res["classic"], field)
    tv_i = plateau_tv(res["individual"], field)
    assert tv_c > 0
    assert tv_i / tv_c < RATIO, "TV(%s) classic %.4f individual %.4f (ppc %d, %s)" % (field, tv_c, tv_i, ppc, interp)


@pytest.mark.parametrize("ppc", slow_except([10, 50], 10))
def test_density_noise_is_not_changed(ppc, tmp_path_factory):
    """Counting noise of M_i/h is the same for both schemes (linear interpolation; measured
    ratios 0.98-1.08)."""
    res = pair(ppc, "linear", tmp_path_factory)
    ratio = plateau_tv(res["individual"], "rho") / plateau_tv(res["classic"], "rho")
    assert 0.8 < ratio < 1.25, ratio
