"""Expansion into vacuum: gas (rho, u, p) = (1, 0, 1) on [0, 0.5], no particles on (0.5, 1],
gamma 1.4, t = 0.05. The exact solution is a rarefaction fan from x = 0.5 - c t to the vacuum
front x_f = 0.5 + 2 c/(gamma-1) t = 0.796 (c = sqrt(gamma)). The scene exercises empty cells: a
cell with no particle is vacuum (rho = p = e = u = 0 exactly, no NaN from 0/0).

Run at 200 cells with 50 particles per cell, both schemes, on 1 and 2 ranks (the front crosses
no rank boundary on 2 ranks, but the empty half of the domain is then a whole rank).
"""
import math

import numpy as np
import pytest

from conftest import (VACUUM, assert_finite_fields, assert_runs_agree, exact_for, front, l1_density_error, rel_change,
                      run_and_load, runs_on_ranks, slow_except)

CELLS, PPC = 200, 50
H = 1.0 / CELLS
C0 = math.sqrt(VACUUM["g"] * VACUUM["L"][2] / VACUUM["L"][0])
FRONT = VACUUM["x0"] + 2.0 * C0 / (VACUUM["g"] - 1.0) * VACUUM["t"]


def do_nothing_l1():
    """L1 distance between the initial state left in place and the exact solution: 0.0396."""
    sol, t = exact_for("vacuum")
    x = (np.arange(CELLS) + 0.5) / CELLS
    return float(np.sum(np.abs((x < 0.5) * 1.0 - sol.cell_average_density(0.0, 1.0, CELLS, t))) / CELLS)


_cache = {}


def get(scheme, ranks, tmp_path_factory):
    """(summary, Output) of the vacuum run, made once per module."""
    key = (scheme, ranks)
    if key not in _cache:
        d = tmp_path_factory.mktemp("vac")
        _cache[key] = runs_on_ranks(["-pic_scene", "vacuum", "-pic_scheme", scheme, "-pic_da_grid_x", CELLS,
                                     "-pic_ppc", PPC], d, (ranks,))[ranks]
    return _cache[key]


@pytest.fixture(params=slow_except([(s, r) for s in ("classic", "individual") for r in (1, 2)], ("classic", 1)),
                ids=lambda p: "%s-%dranks" % p)
def result(request, tmp_path_factory):
    s, out = get(*request.param, tmp_path_factory)
    return request.param, s, out


def test_fan_where_the_exact_solution_has_it(result):
    """The run ends at t = 0.05, where the exact solution's fronts are (FRONT, used below, is the
    vacuum front of that time), and the program's density crosses 0.9, 0.5, 0.2 and 0.1 of the
    left density where the exact cell averages at the program's final time do, to 2 cells
    (measured at most 1.3 cells, both schemes, 1 and 2 ranks). Below 0.1 a cell holds a few
    particles and the crossing is counting noise; the front itself is tested against the
    particle resolution below."""
    _, _, out = result
    t = out.attrs["time"]
    assert t == VACUUM["t"]
    sol, _ = exact_for("vacuum")
    assert sol.breakpoints(t)[-1] == pytest.approx(FRONT, rel=1e-14)
    x, rho = out.grid["x"], out.grid["rho"]
    exact = sol.cell_average_density(0.0, 1.0, CELLS, t)
    for level in (0.9, 0.5, 0.2, 0.1):
        xp, xe = front(x, rho, level * VACUUM["L"][0]), front(x, exact, level * VACUUM["L"][0])
        assert abs(xp - xe) <= 2 * H, "density %g crosses at %.4f, exactly at %.4f (%.1f cells)" % (
            level, xp, xe, (xp - xe) / H)


def test_no_nan_anywhere(result):
    _, s, out = result
    assert_finite_fields(out)
    for k in ("mass_rel_change", "energy_rel_change", "l1_rho"):
        assert math.isfinite(s[k])


def test_no_negative_fields(result):
    _, _, out = result
    for k in ("rho", "e", "p"):
        assert np.all(out.grid[k] >= 0)
    assert np.all(out.particles["e"] >= 0)
    if "rho" in out.particles:
        assert np.all(out.particles["rho"] > 0)


def test_cells_beyond_front_are_vacuum(result):
    _, _, out = result
    xr = out.particles["x"].max()
    beyond = out.grid["x"] - 0.5 * H > xr  # cells entirely to the right of the right-most particle
    assert beyond.sum() > 0
    for k in ("rho", "p", "e", "u"):
        assert np.all(out.grid[k][beyond] == 0.0), "/grid/%s not exactly 0 beyond the front" % k


def test_empty_cells_have_zero_pressure(result):
    _, _, out = result
    empty = out.grid["rho"] == 0.0
    assert np.all(out.grid["p"][empty] == 0.0)
    assert np.all(out.grid["e"][empty] == 0.0)


def test_no_particle_left_of_the_walls(result):
    _, _, out = result
    x = out.particles["x"]
    assert np.all((x >= 0.0) & (x <= 1.0))
    assert x.size == (CELLS // 2) * PPC


def test_conservation(result):
    _, s, out = result
    assert s["mass_rel_change"] == 0.0
    assert abs(s["energy_rel_change"]) < 1e-12
    assert out.attrs["mass_final"] == out.attrs["mass_initial"]
    assert rel_change(out.attrs["energy_final"], out.attrs["energy_initial"]) < 1e-12
    assert rel_change(math.fsum(out.particles["m"]), out.attrs["mass_initial"]) < 1e-14


def test_front_position(result):
    """The right-most particle is within 3 cells + 20 % of the exact front x_f = 0.796 (of its
    position; tolerance 0.174 at 200 cells)."""
    _, _, out = result
    xr = out.particles["x"].max()
    tol = 3 * H + 0.2 * FRONT
    assert abs(xr - FRONT) <= tol, "right-most particle at %.4f, exact front %.4f (%.1f cells behind), tolerance %.4f" % (
        xr, FRONT, (FRONT - xr) / H, tol)


def particle_front(m):
    """Where the right-most particle of mass m belongs: the point of the exact solution with mass
    m/2 to its right. Near the front the density falls as rho_L (k d)^n, n = 2/(gamma-1) = 5,
    d = x_f - x, k = (gamma-1)/((gamma+1) c t), so the mass beyond x_f - d is
    rho_L k^n d^(n+1)/(n+1). With 200 cells and 50 particles per cell (m = 1e-4) this point is at
    0.687, 0.109 behind x_f: no particle method can put its last particle closer to x_f than
    about that, which test_front_position's 20 % allows for. Checked against a direct
    integration of the exact solution in test_front_position_against_particle_resolution."""
    g, (rho_l, _, _), t = VACUUM["g"], VACUUM["L"], VACUUM["t"]
    n = 2.0 / (g - 1.0)
    k = (g - 1.0) / ((g + 1.0) * C0 * t)
    d = ((n + 1.0) * 0.5 * m / (rho_l * k ** n)) ** (1.0 / (n + 1.0))
    return FRONT - d


def test_front_position_against_particle_resolution(result):
    """Sharper: the right-most particle is behind particle_front(m), the exact position of the
    last particle's mass, by at most 15 cells at 200 cells. A PIC particle at the front moves with
    the mass-averaged velocity of its cell, slower than the exact front gas, so the front lags by
    about ten cells here (measured 10.9); test_front_converges checks that the lag shrinks with
    refinement."""
    _, _, out = result
    xr, m = out.particles["x"].max(), out.particles["m"].max()
    xq = particle_front(m)
    # particle_front at the program's particle mass and final time: the exact solution holds m/2
    # to the right of xq (Gauss-Legendre over [xq, x_f], where the density is a polynomial)
    sol, _ = exact_for("vacuum")
    t = out.attrs["time"]
    assert t == VACUUM["t"]
    gx, gw = np.polynomial.legendre.leggauss(20)
    xs = 0.5 * (FRONT - xq) * gx + 0.5 * (FRONT + xq)
    mass = 0.5 * (FRONT - xq) * np.sum(gw * sol.sample(xs, t)[0])
    assert abs(mass - 0.5 * m) < 1e-6 * m, (mass, m)
    assert xr <= FRONT
    assert xq - xr <= 15 * H, "right-most particle at %.4f, its exact place %.4f (%.1f cells behind)" % (
        xr, xq, (xq - xr) / H)


@pytest.mark.slow
@pytest.mark.parametrize("scheme", ["classic", "individual"])
def test_front_converges(scheme, tmp_path):
    """The distance from the right-most particle to the exact front x_f shrinks under refinement
    (100, 200, 400 cells at 50 particles per cell): measured 0.20, 0.16, 0.12, an order of about
    0.4; assert a factor of at least 1.15 per doubling."""
    lags = []
    for cells in (100, 200, 400):
        d = tmp_path / str(cells)
        d.mkdir()
        _, out = run_and_load(["-pic_scene", "vacuum", "-pic_scheme", scheme, "-pic_da_grid_x", cells, "-pic_ppc", PPC], d)
        lags.append(FRONT - out.particles["x"].max())
    assert all(lag > 0 for lag in lags), lags
    assert lags[0] / lags[1] >= 1.15 and lags[1] / lags[2] >= 1.15, lags


def test_expansion_does_not_heat_the_gas(result):
    """The fan is isentropic: a particle's specific internal energy can only fall, e = e0
    (rho/rho0)^(gamma-1) <= e0 = 2.5. Factor 2 of room for PIC's conversion of the velocity spread
    in a cell into heat (22) and for noise: no particle may exceed 2 e0 = 5."""
    _, _, out = result
    e0 = VACUUM["L"][2] / ((VACUUM["g"] - 1.0) * VACUUM["L"][0])
    e, x = out.particles["e"], out.particles["x"]
    hot = e > 2.0 * e0
    assert not hot.any(), "%d particles hotter than 2 e0 (max e %.2f, at x %.4f..%.4f; right-most particle %.4f)" % (
        hot.sum(), e.max(), x[hot].min(), x[hot].max(), x.max())


def test_front_moves_into_vacuum(result):
    """Weaker than test_front_position: the gas must at least spread by more than 10 cells
    into the empty half (it does by 16-24 cells at this resolution)."""
    _, _, out = result
    assert out.particles["x"].max() > VACUUM["x0"] + 10 * H


def test_l1_error(result):
    """Bound: half the L1 error of the initial state left in place (0.0396 at this grid): the
    solver must capture most of the expansion. Measured 0.011-0.015 (both schemes, 1 and 2
    ranks), so the bound 0.0198 has a 30 % margin."""
    _, s, _ = result
    assert s["l1_rho"] < 0.5 * do_nothing_l1()


def test_reported_l1_matches_python_exact_solution(result):
    _, s, out = result
    mine = l1_density_error(out, "vacuum")
    assert abs(s["l1_rho"] - mine) <= 0.05 * mine, (s["l1_rho"], mine)


@pytest.mark.slow
@pytest.mark.parametrize("scheme", ["classic", "individual"])
def test_same_on_one_and_two_ranks(scheme, tmp_path_factory):
    runs = {r: get(scheme, r, tmp_path_factory) for r in (1, 2)}
    assert_runs_agree(runs, 1e-10)
    # vacuum stays exactly vacuum, in the same cells, on any rank count
    assert np.array_equal(runs[2][1].grid["rho"] == 0, runs[1][1].grid["rho"] == 0)
