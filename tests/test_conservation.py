"""Conservation of mass and total energy.

The scheme conserves both by construction: particles never change mass and none is lost, and the
face velocities of (10) make the grid step conserve total energy exactly; the program sums the
totals with compensation. All three scenes have rigid walls at both ends, so nothing enters or
leaves: mass must not change at all and total energy only at round-off (the README's contract:
mass_rel_change exactly 0, |energy_rel_change| < 1e-12).

The initial totals are also checked against the scenes' analytic values (the discontinuities lie
on cell faces for the grids used here, so the evenly spaced particles carry them exactly):
  blastwave  mass 1,                      energy (1000*0.1 + 0.01*0.8 + 100*0.1)/(gamma-1) = 275.02
  sod        mass 0.5*1 + 0.5*0.125,      energy (1*0.5 + 0.1*0.5)/(gamma-1)               = 1.375
  vacuum     mass 0.5,                    energy (1*0.5)/(gamma-1)                           = 1.25
"""
import math

import numpy as np
import pytest

from conftest import rel_change, run_and_load, slow_except

GAMMA = 1.4
SCENES = {
    # scene: (cells, ppc, mass, energy)
    "blastwave": (200, 50, 1.0, (1000 * 0.1 + 0.01 * 0.8 + 100 * 0.1) / (GAMMA - 1)),
    "sod": (100, 50, 0.5 * 1.0 + 0.5 * 0.125, (1.0 * 0.5 + 0.1 * 0.5) / (GAMMA - 1)),
    "vacuum": (100, 50, 0.5, 1.0 * 0.5 / (GAMMA - 1)),
}


@pytest.fixture(scope="module", params=slow_except([(sc, s, i) for sc in SCENES for s in ("classic", "individual")
                                                    for i in ("linear", "quadratic")], ("sod", "individual", "linear")),
                ids=lambda p: "-".join(p))
def result(request, tmp_path_factory):
    scene, scheme, interp = request.param
    cells, ppc, _, _ = SCENES[scene]
    d = tmp_path_factory.mktemp("cons")
    summary, out = run_and_load(["-pic_scene", scene, "-pic_scheme", scheme, "-pic_interp", interp,
                                 "-pic_da_grid_x", cells, "-pic_ppc", ppc], d)
    return scene, summary, out


@pytest.mark.slow
@pytest.mark.parametrize("scene,scheme", [("blastwave", "classic"), ("vacuum", "individual")])
def test_conservation_with_new_move_velocity(scene, scheme, tmp_path):
    """-pic_move_velocity new moves the particles with the new face velocity instead of the one
    that does the work in (7): the grid step still conserves energy, the move conserves mass."""
    cells, ppc, _, _ = SCENES[scene]
    s, out = run_and_load(["-pic_scene", scene, "-pic_scheme", scheme, "-pic_move_velocity", "new",
                           "-pic_da_grid_x", cells, "-pic_ppc", ppc], tmp_path)
    assert s["mass_rel_change"] == 0.0
    assert abs(s["energy_rel_change"]) < 1e-12
    assert rel_change(out.attrs["energy_final"], out.attrs["energy_initial"]) < 1e-12
    assert rel_change(math.fsum(out.particles["m"]), out.attrs["mass_initial"]) < 1e-14


def test_summary_mass_exact(result):
    _, s, _ = result
    assert s["mass_rel_change"] == 0.0


def test_summary_energy_roundoff(result):
    _, s, _ = result
    assert abs(s["energy_rel_change"]) < 1e-12


def test_hdf5_mass_exact(result):
    _, _, out = result
    assert out.attrs["mass_final"] == out.attrs["mass_initial"]


def test_hdf5_energy_roundoff(result):
    _, _, out = result
    assert rel_change(out.attrs["energy_final"], out.attrs["energy_initial"]) < 1e-12


def test_particle_masses_sum_to_initial_mass(result):
    _, _, out = result
    m = out.particles["m"]
    assert np.all(m > 0)
    assert rel_change(math.fsum(m), out.attrs["mass_initial"]) < 1e-14


def test_initial_totals_match_scene(result):
    scene, _, out = result
    _, _, mass, energy = SCENES[scene]
    assert rel_change(out.attrs["mass_initial"], mass) < 1e-14
    assert rel_change(out.attrs["energy_initial"], energy) < 1e-13


def test_run_reached_final_time(result):
    scene, s, out = result
    final = {"blastwave": 0.038, "sod": 0.2, "vacuum": 0.05}[scene]
    assert s["time"] == final and out.attrs["time"] == final
    assert s["steps"] == out.attrs["steps"] > 0
