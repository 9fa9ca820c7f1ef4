"""Sod's shock tube: convergence of the L1 density error, and the program's l1_rho checked
against an exact Riemann solution computed here in Python (conftest.RiemannSolution, written
independently of src/riemann.c; the cell averages are integrated piecewise between the wave
fronts by Gauss-Legendre quadrature).

With a fixed number of particles per cell the error is dominated by the smeared shock and contact
(first order at best for discontinuities, with a contact that PIC spreads over a few cells), so the
observed order is below 1: measured 0.76 (classic) and 0.78 (individual) on average over
50 -> 100 -> 200 cells with 50 particles per cell (0.9 with 100 ppc; at 20 ppc the particle noise
floor is reached and the order drops to ~0.4, which is why 50 ppc is used). The threshold 0.6
requires clear convergence of both schemes while leaving room for the noise of the particle
representation.
"""
import math

import numpy as np
import pytest

from conftest import exact_for, l1_density_error, run_and_load, slow_except

RESOLUTIONS = (50, 100, 200)
PPC = 50


@pytest.fixture(scope="module", params=slow_except(["classic", "individual"], "classic"))
def series(request, tmp_path_factory):
    d = tmp_path_factory.mktemp("sod")
    return {n: run_and_load(["-pic_scene", "sod", "-pic_scheme", request.param, "-pic_da_grid_x", n,
                             "-pic_ppc", PPC], d, name="sod%d.h5" % n) for n in RESOLUTIONS}


def test_l1_error_decreases(series):
    errors = [series[n][0]["l1_rho"] for n in RESOLUTIONS]
    assert all(e > 0 for e in errors)
    assert errors[0] > errors[1] > errors[2], errors


def test_observed_order(series):
    errors = [series[n][0]["l1_rho"] for n in RESOLUTIONS]
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(len(errors) - 1)]
    assert np.mean(orders) >= 0.6, "observed orders %s from errors %s" % (orders, errors)


def test_l1_error_is_small_against_doing_nothing(series):
    """The finest run must beat the initial state left in place by more than a factor 10: the
    L1 distance between the initial and the exact density at t = 0.2 is 0.158 (computed here)."""
    sol, t = exact_for("sod")
    n = RESOLUTIONS[-1]
    x = (np.arange(n) + 0.5) / n
    nothing = np.sum(np.abs(np.where(x < 0.5, 1.0, 0.125) - sol.cell_average_density(0.0, 1.0, n, t))) / n
    assert series[n][0]["l1_rho"] < 0.1 * nothing


@pytest.mark.parametrize("n", RESOLUTIONS)
def test_reported_l1_matches_python_exact_solution(series, n):
    summary, out = series[n]
    assert out.attrs["time"] == 0.2
    mine = l1_density_error(out, "sod")
    assert abs(summary["l1_rho"] - mine) <= 0.05 * mine, (summary["l1_rho"], mine)


def test_star_state(series):
    """The star state between the rarefaction's tail and the shock, where pressure and velocity
    are constant: the Python solver's is the textbook one (Toro, table 4.2: p* = 0.30313,
    u* = 0.92745), so the cross-check above is not circular, and the program's mean pressure and
    velocity there (200 cells, 5 cells away from the tail and the shock at the program's final
    time) are that state's to 2 % and 0.5 % (measured 0.6 % and 0.07 %, both schemes; cell by
    cell the pressure has blips of 15-20 % at the contact)."""
    sol, _ = exact_for("sod")
    assert abs(sol.ps - 0.30313) < 1e-5
    assert abs(sol.us - 0.92745) < 1e-5
    n = RESOLUTIONS[-1]
    _, out = series[n]
    x, h = out.grid["x"], 1.0 / n
    _, tail, _, shock = sol.breakpoints(out.attrs["time"])
    star = (x > tail + 5 * h) & (x < shock - 5 * h)
    assert star.sum() > 50
    p, u = float(np.mean(out.grid["p"][star])), float(np.mean(out.grid["u"][star]))
    assert abs(p / sol.ps - 1.0) < 0.02, (p, sol.ps)
    assert abs(u / sol.us - 1.0) < 0.005, (u, sol.us)
