"""Equations of state: the built-in stiffened gas p = (gamma - 1) rho e - gamma p_inf and the
water scene (a stiffened-gas shock tube, gamma 4.4, p_inf 0.6, src/scenes/water.c).

The exact solution of a stiffened-gas Riemann problem is the ideal-gas one of the states with
p + p_inf; it is computed here independently (conftest.RiemannSolution of the shifted states)."""
import numpy as np
import pytest

from conftest import RiemannSolution, ranks_agree, run, run_and_load, slow_except

FIELDS = ("rho", "u", "e", "p")
WATER = dict(L=(1.0, 0.0, 1.0), R=(1.0, 0.0, 1e-4), x0=0.5, g=4.4, pinf=0.6, t=0.15)


def water_exact():
    w = WATER
    shift = lambda s: (s[0], s[1], s[2] + w["pinf"])
    return RiemannSolution(shift(w["L"]), shift(w["R"]), w["x0"], w["g"])


@pytest.mark.slow
@pytest.mark.parametrize("scheme", ["individual", "classic", "lagrange"])
def test_stiffened_with_pinf_0_is_the_ideal_gas_bit_for_bit(tmp_path, scheme):
    args = ["-pic_scene", "sod", "-pic_da_grid_x", 100, "-pic_ppc", 20, "-pic_scheme", scheme]
    s1, o1 = run_and_load(args + ["-pic_eos", "stiffened", "-pic_eos_pinf", 0], tmp_path, name="s.h5")
    s2, o2 = run_and_load(args, tmp_path, name="i.h5")
    assert o1.attrs["eos"] == "stiffened" and o1.attrs["pinf"] == 0.0 and o2.attrs["eos"] == "ideal"
    assert s1["steps"] == s2["steps"] and s1["l1_rho"] == s2["l1_rho"]
    for k in FIELDS:
        assert np.array_equal(o1.grid[k], o2.grid[k]), k


@pytest.mark.slow
def test_water_scene_defaults(tmp_path):
    s, out = run_and_load(["-pic_scene", "water", "-pic_ppc", 10, "-pic_ts_max_steps", 2], tmp_path)
    assert out.attrs["eos"] == "stiffened" and out.attrs["pinf"] == 0.6 and out.attrs["gamma"] == 4.4
    assert s["cells"] == 200
    # the initial states are pressures turned into energies by the stiffened gas
    e_left = (1.0 + 4.4 * 0.6) / (3.4 * 1.0)
    assert np.isclose(out.particles["e"].max(), e_left, rtol=1e-3)


WATER_BOUNDS = [
    # measured l1_rho: individual 7.68e-3 (200 x 50), 2.62e-3 (400 x 100); lagrange 2.20e-3 (200)
    ("individual", 200, 50, 1.15e-2),
    ("individual", 400, 100, 3.9e-3),
    ("lagrange", 200, 1, 3.3e-3),
]


@pytest.mark.parametrize("scheme,cells,ppc,bound", slow_except(WATER_BOUNDS, WATER_BOUNDS[0], unpack=True))
def test_water_against_the_exact_solution(tmp_path, scheme, cells, ppc, bound):
    """The program's l1_rho (its own exact solution by the p_inf shift) is small, converges, and
    agrees with the density error computed here from the independent solver."""
    s, out = run_and_load(["-pic_scene", "water", "-pic_scheme", scheme, "-pic_da_grid_x", cells, "-pic_ppc", ppc], tmp_path)
    assert s["time"] == 0.15
    assert s["l1_rho"] < bound, s["l1_rho"]
    exact = water_exact().cell_average_density(0.0, 1.0, cells, 0.15)
    l1 = float(np.sum(np.abs(out.grid["rho"] - exact)) / cells)
    assert l1 == pytest.approx(s["l1_rho"], rel=0.02)
    assert s["mass_rel_change"] == 0.0 and abs(s["energy_rel_change"]) < 1e-13


@pytest.mark.slow
def test_water_lagrange_converges_at_first_order(tmp_path):
    """Measured 2.20e-3 and 5.71e-4 at 200 and 800 cells (order 0.97)."""
    e = [run(["-pic_scene", "water", "-pic_scheme", "lagrange", "-pic_da_grid_x", n], cwd=tmp_path).summary["l1_rho"]
         for n in (200, 800)]
    assert 0.8 < np.log2(e[0] / e[1]) / 2 < 1.3, e


@pytest.mark.slow
def test_water_on_two_ranks(tmp_path):
    runs = ranks_agree(["-pic_scene", "water", "-pic_da_grid_x", 100, "-pic_ppc", 20], tmp_path, (1, 2), rtol=1e-10)
    s2 = runs[2][0]
    assert s2["mass_rel_change"] == 0.0 and abs(s2["energy_rel_change"]) < 1e-13


@pytest.mark.slow
def test_individual_densities_remove_the_pressure_noise_in_water(tmp_path):
    """In water the pressure is stiff in the density (c^2 rho = 2.6): the counting noise of the
    cell density M_i/h drives the classic scheme's pressure, while the individual scheme's comes
    from the particles' own densities. Total variation of p inside the four constant states of
    the exact solution, 400 cells x 10 particles: measured 21.3 classic, 0.54 individual; L1 of
    p 6.6e-2 against 6.2e-3."""
    tv, l1p = {}, {}
    for scheme in ("classic", "individual"):
        s, out = run_and_load(["-pic_scene", "water", "-pic_scheme", scheme, "-pic_da_grid_x", 400, "-pic_ppc", 10],
                              tmp_path, name=scheme + ".h5")
        x, p = out.grid["x"], out.grid["p"]
        tv[scheme] = sum(np.sum(np.abs(np.diff(p[(x > a) & (x < b)]))) for a, b in ((0.02, 0.08), (0.23, 0.50), (0.57, 0.76), (0.83, 0.98)))
        l1p[scheme] = s["l1_p"]
    assert tv["individual"] < 0.1 * tv["classic"], tv
    assert l1p["individual"] < 0.3 * l1p["classic"], l1p


@pytest.mark.slow
def test_exact_solutions_that_need_the_ideal_gas(tmp_path):
    """noh's and sedov's exact solutions are the ideal gas's: with a stiffened gas the run goes
    without a reference by default, and -pic_reference exact fails up front naming the scene."""
    args = ["-pic_scene", "noh", "-pic_da_grid_x", 20, "-pic_ppc", 5, "-pic_eos", "stiffened", "-pic_eos_pinf", 0.1]
    s = run(args, cwd=tmp_path).summary
    assert "l1_rho" not in s and s["mass_rel_change"] == pytest.approx(0, abs=1e-14)
    res = run(args + ["-pic_reference", "exact"], cwd=tmp_path, check=False)
    assert res.returncode != 0
    line = [ln for ln in res.stderr.splitlines() if ln.startswith("picgas: error:")]
    assert len(line) == 1 and "noh" in line[0] and "-pic_eos ideal" in line[0]
