"""The individual scheme's density factor: -pic_density_update exp (the paper's (25)) or volume.

exp(-tau div u) is the exact solution of drho/dt = -rho div u at fixed div u over the step, but
a cell whose faces move with U_l, U_r changes its volume by the factor 1 + tau div u, and the
particles move with those face velocities: through a shock exp under-compresses by O(tau).
On Sod's tube (800 cells, 100 particles per cell, CFL 0.5) the mean particle density in the shocked
plateau was measured 0.26489 with exp (-0.26 % of the exact 0.265574) and 0.26560 with volume
(+0.01 %), both with the paper's pressure and energy rules. The bounds: volume within 0.05 %, exp off
by more than 0.15 % (it is a real lag of the paper's formula, not noise: at this resolution the
plateau holds some 30000 particles); picgas's default rules (jacobian, volume average, relax
exchange) +0.058 % (the volume exchange +0.056 %), bound 0.1 %.
"""
import numpy as np
import pytest

from conftest import exact_for, ranks_agree, run_and_load

CELLS, PPC = 800, 100
PAPER_RULES = ["-pic_pressure_average", "mass", "-pic_energy_exchange", "mass"]


@pytest.fixture(scope="module")
def sod(tmp_path_factory):
    d = tmp_path_factory.mktemp("density")
    # the density updates with the paper's pressure and energy rules, and picgas's default rules
    # (jacobian, which is volume for linear interpolation, with the volume average and the relax exchange)
    rules = {"exp": ["-pic_density_update", "exp"] + PAPER_RULES, "volume": ["-pic_density_update", "volume"] + PAPER_RULES,
             "default": []}
    return {u: run_and_load(["-pic_scene", "sod", "-pic_da_grid_x", CELLS, "-pic_ppc", PPC] + r, d, name="%s.h5" % u)
            for u, r in rules.items()}


def plateau_bias(out):
    sol, t = exact_for("sod")
    fronts = sol.breakpoints(t)
    contact, shock = fronts[-2], fronts[-1]
    x, rho = out.particles["x"], out.particles["rho"]
    sel = (x > contact + 0.03) & (x < shock - 0.03)
    exact = sol.sample(np.array([0.5 * (contact + shock)]), t)[0][0]
    return rho[sel].mean() / exact - 1.0, np.count_nonzero(sel)


@pytest.mark.slow
def test_volume_reaches_the_shock_jump(sod):
    bias, n = plateau_bias(sod["volume"][1])
    assert n > 10000
    assert abs(bias) < 5e-4, bias


@pytest.mark.slow
def test_default_rules_reach_the_shock_jump(sod):
    """the default rules: measured +5.6e-4 (the volume exchange heats the plateau's particles by
    volume, which moves their densities a little; still 5x closer than exp)"""
    bias, _ = plateau_bias(sod["default"][1])
    assert abs(bias) < 1e-3, bias


@pytest.mark.slow
def test_exp_lags_behind_the_shock_jump(sod):
    bias, _ = plateau_bias(sod["exp"][1])
    assert bias < -1.5e-3, bias


@pytest.mark.slow
def test_volume_conserves(sod):
    s = sod["volume"][0]
    assert s["mass_rel_change"] == 0
    assert abs(s["energy_rel_change"]) < 1e-12


def test_volume_same_on_two_ranks(tmp_path):
    ranks_agree(["-pic_scene", "sod", "-pic_density_update", "volume", "-pic_da_grid_x", 100, "-pic_ppc", 20], tmp_path,
                (1, 2), rtol=1e-12)
