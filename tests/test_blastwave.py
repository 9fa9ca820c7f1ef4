"""Woodward-Colella blast waves (the default scene) at 200 and 400 cells with 50 particles per
cell, for the default (individual, linear) and the classic scheme.

Peak density. The converged solution at t = 0.038 has its density peak of about 6 at
x = 0.78-0.80 (Woodward & Colella 1984). PIC approaches it from above as the grid is refined:
measured with 50 ppc, peak 9.1 / 7.8-8.1 / 7.2-7.5 / 6.7-7.2 at 100 / 200 / 400 / 800 cells
(both schemes, both interpolations), always at x = 0.785-0.797. The bounds are therefore
  200 cells: 6.0 < peak < 8.6    (measured 7.82 classic, 8.08 individual; +6 % margin)
  400 cells: 6.0 < peak < 8.0    (measured 7.28 classic, 7.24 individual; +6 % margin)
The lower bound 6 is the converged peak: the particles keep the contacts that bound the spike
sharp, and a peak below it at these resolutions would mean the spike is being smeared away (as
in a first-order Eulerian scheme, which gives 4-5 at 400 cells). Refining from 200 to 400 cells
must lower the peak (convergence from above), and its position must lie within 0.74..0.84.
"""
import numpy as np
import pytest

from conftest import assert_finite_fields, run_and_load, slow_except

PEAK_BOUNDS = {200: (6.0, 8.6), 400: (6.0, 8.0)}
PPC = 50


@pytest.fixture(scope="module", params=slow_except(["individual", "classic"], "individual"))
def runs(request, tmp_path_factory):
    d = tmp_path_factory.mktemp("blast")
    args = [] if request.param == "individual" else ["-pic_scheme", "classic"]
    return request.param, {n: run_and_load(args + ["-pic_da_grid_x", n, "-pic_ppc", PPC], d, name="b%d.h5" % n)
                           for n in PEAK_BOUNDS}


def each(runs):
    scheme, r = runs
    for n, (s, out) in r.items():
        yield n, s, out


def test_defaults_are_blastwave_individual_linear(runs):
    scheme, _ = runs
    for n, s, out in each(runs):
        assert (s["scene"], s["scheme"], s["interp"]) == ("blastwave", scheme, "linear")
        assert (out.attrs["scene"], out.attrs["scheme"], out.attrs["interp"]) == ("blastwave", scheme, "linear")
        assert s["cells"] == n and s["ppc"] == PPC


def test_reaches_final_time_exactly(runs):
    for n, s, out in each(runs):
        assert out.attrs["time"] == 0.038
        assert s["time"] == 0.038


@pytest.mark.parametrize("n", sorted(PEAK_BOUNDS))
def test_peak_density(runs, n):
    _, r = runs
    _, out = r[n]
    rho, x = out.grid["rho"], out.grid["x"]
    i = int(np.argmax(rho))
    lo, hi = PEAK_BOUNDS[n]
    assert lo < rho[i] < hi, "peak %.3f at x=%.4f" % (rho[i], x[i])
    assert 0.74 <= x[i] <= 0.84, "peak %.3f at x=%.4f" % (rho[i], x[i])


def test_peak_decreases_under_refinement(runs):
    _, r = runs
    p200 = r[200][1].grid["rho"].max()
    p400 = r[400][1].grid["rho"].max()
    assert p400 < p200


def test_no_nan_or_negative_grid_fields(runs):
    for n, s, out in each(runs):
        assert_finite_fields(out)
        for k in ("rho", "e", "p"):
            assert np.all(out.grid[k] >= 0), "negative /grid/%s at %d cells" % (k, n)
        # walls at both ends: no cell empties at these resolutions (the minimum density is ~0.14)
        assert np.all(out.grid["rho"] > 0)


def test_no_nan_or_negative_particle_fields(runs):
    for n, s, out in each(runs):
        P = out.particles
        assert P["x"].size == n * PPC
        assert np.all(P["m"] > 0)
        assert np.all(P["e"] >= 0), "negative particle energy at %d cells" % n


def test_particles_inside_domain(runs):
    for n, s, out in each(runs):
        x = out.particles["x"]
        assert np.all((x >= 0.0) & (x <= 1.0)), "particles outside [0,1]: %g %g" % (x.min(), x.max())


def test_individual_particle_densities_positive(runs):
    scheme, _ = runs
    for n, s, out in each(runs):
        if scheme == "individual":
            assert "rho" in out.particles
            assert np.all(out.particles["rho"] > 0)
        else:
            assert "rho" not in out.particles


def test_grid_pressure_consistent_with_equation_of_state(runs):
    """Classic: p_i = (gamma - 1) rho_i e_i in every cell, to round-off. Individual: p_i is the mass
    average of the particle pressures, which differs from that but must stay of the same size
    (measured p_i / ((gamma-1) rho_i e_i) within 0.87..1.19; asserted within 0.7..1.4)."""
    scheme, _ = runs
    for n, s, out in each(runs):
        g = out.attrs["gamma"]
        eos = (g - 1.0) * out.grid["rho"] * out.grid["e"]
        p = out.grid["p"]
        if scheme == "classic":
            assert np.max(np.abs(p - eos) / np.maximum(p, 1e-300)) < 1e-12
        else:
            ratio = p / eos
            assert np.all((ratio > 0.7) & (ratio < 1.4)), (ratio.min(), ratio.max())
