"""Plug-ins of every family registered by a host program through the public API
(tests/c/plugins.c, built as build/bin/picgas-test-plugins). Each plug-in is a second
implementation of a built-in, written as the array routine a host would write (called once per
pass, never per particle), so the plug-in path must reproduce the built-in's numbers:

  stiffened_arrays  the stiffened gas as three array routines: a general EOS to the library
  linear_arrays     linear interpolation as a whole-pass kernel (PICInterpolationSetKernel())
  standard_arrays   the standard viscosity (13)-(15) on arrays
  volume_arrays     the density update "volume" on arrays (PICDensityUpdateSetFunction())
  harlow            a scheme made with PICSchemeSetParticleMethod(pic, PETSC_FALSE)

and cell_average, a different kernel, shows that a registered kernel really moves the particles.
"""
import re

import numpy as np
import pytest

from conftest import BUILD_DIR, run, run_and_load, slow_except_ids

HOST = BUILD_DIR / "bin" / "picgas-test-plugins"
SMALL = ["-pic_da_grid_x", 100, "-pic_ppc", 20]
FIELDS = ("rho", "u", "e", "p")


def maxrel(a, b):
    return max(float(np.max(np.abs(a.grid[k] - b.grid[k])) / np.max(np.abs(b.grid[k]))) for k in FIELDS)


def pair(tmp_path, plugin_args, builtin_args, ranks=1):
    s1, o1 = run_and_load(SMALL + plugin_args, tmp_path, name="plugin.h5", ranks=ranks, binary=HOST)
    s2, o2 = run_and_load(SMALL + builtin_args, tmp_path, name="builtin.h5", ranks=ranks)
    return s1, o1, s2, o2


@pytest.mark.parametrize("name,plugin,builtin", slow_except_ids([
    ("linear-kernel", ["-pic_scene", "sod", "-pic_interp", "linear_arrays"], ["-pic_scene", "sod"]),
    ("linear-kernel-periodic-2-ranks", ["-pic_scene", "riemann", "-pic_bc_left", "periodic", "-pic_bc_right", "periodic",
                                        "-pic_interp", "linear_arrays", "-pic_reference", "none"],
     ["-pic_scene", "riemann", "-pic_bc_left", "periodic", "-pic_bc_right", "periodic", "-pic_reference", "none"]),
    # the volume exchange: relax takes the built-in standard viscosity's quadratic part as the
    # shock's share, where a registered viscosity, which has no such split, counts all of its w
    ("viscosity", ["-pic_scene", "blastwave", "-pic_visc_type", "standard_arrays", "-pic_energy_exchange", "volume"],
     ["-pic_scene", "blastwave", "-pic_energy_exchange", "volume"]),
    ("scheme", ["-pic_scene", "toro1", "-pic_scheme", "harlow"], ["-pic_scene", "toro1", "-pic_scheme", "classic"]),
    ("density-update", ["-pic_scene", "sod", "-pic_density_update", "volume_arrays"], ["-pic_scene", "sod", "-pic_density_update", "volume"]),
    ("eos-classic", ["-pic_scene", "water", "-pic_scheme", "classic", "-pic_eos", "stiffened_arrays", "-pic_eos_arrays_pinf", 0.6],
     ["-pic_scene", "water", "-pic_scheme", "classic"]),
], "scheme", keep_id=True))
def test_plugin_reproduces_the_builtin_bit_for_bit(tmp_path, name, plugin, builtin):
    """The plug-in does the built-in's arithmetic in the same order, so every field and the step
    count are identical to the last bit."""
    ranks = 2 if "2-ranks" in name else 1
    s1, o1, s2, o2 = pair(tmp_path, plugin, builtin, ranks)
    assert s1["steps"] == s2["steps"]
    for k in FIELDS:
        assert np.array_equal(o1.grid[k], o2.grid[k]), k
    assert np.array_equal(np.sort(o1.particles["x"]), np.sort(o2.particles["x"]))


@pytest.mark.slow
@pytest.mark.parametrize("scene,ranks", [("water", 1), ("toro1", 1), ("toro1", 2)])
def test_general_eos_in_the_individual_scheme(tmp_path, scene, ranks):
    """A registered EOS with the individual scheme: the particle pressures come from one call of
    the EOS over all particles and sum m_k p_k is deposited in a second pass (for the built-in
    stiffened gas the fused pass deposits sum m_k rho_k e_k instead). Same cell pressures up to
    the rounding of the two sums, through inflow, outflow and rank boundaries (toro1); mass
    exact, energy to round-off."""
    pinf = ["-pic_eos_arrays_pinf", 0.6] if scene == "water" else []
    # a registered EOS has the mass average (and the mass exchange) by default: the built-in with the same rules
    s1, o1, s2, o2 = pair(tmp_path, ["-pic_scene", scene, "-pic_eos", "stiffened_arrays"] + pinf,
                          ["-pic_scene", scene, "-pic_pressure_average", "mass", "-pic_energy_exchange", "mass"], ranks)
    assert s1["steps"] == s2["steps"]
    assert maxrel(o1, o2) < 1e-10, maxrel(o1, o2)
    assert maxrel(o1, o2) > 0  # the second pass really ran: the sums round differently
    assert abs(s1["mass_rel_change"]) < 1e-15 and abs(s1["energy_rel_change"]) < 1e-13
    assert o1.attrs["eos"] == "stiffened_arrays" and "pinf" not in o1.attrs


@pytest.mark.slow
def test_a_different_kernel_moves_the_particles_differently(tmp_path):
    """cell_average gives every particle of a cell the same velocity: the density differs from
    the linear kernel's by far more than round-off, and is worse against the exact solution;
    the plug-in still conserves mass exactly and energy to round-off."""
    s1, o1 = run_and_load(SMALL + ["-pic_scene", "sod", "-pic_interp", "cell_average"], tmp_path, name="c.h5", binary=HOST)
    s2, o2 = run_and_load(SMALL + ["-pic_scene", "sod"], tmp_path, name="l.h5")
    assert np.mean(np.abs(o1.grid["rho"] - o2.grid["rho"])) > 5e-3
    assert s1["l1_rho"] > 1.2 * s2["l1_rho"]
    assert s1["mass_rel_change"] == 0.0 and abs(s1["energy_rel_change"]) < 1e-13
    assert s1["interp"] == "cell_average"


@pytest.mark.slow
def test_exact_reference_needs_a_stiffened_gas(tmp_path):
    """With a registered EOS the shock tube's exact Riemann solution does not hold: by default
    there is then no reference (no l1_* in the summary), and asking for it fails up front with
    a message that names the EOS and the way out."""
    s, _ = run_and_load(SMALL + ["-pic_scene", "sod", "-pic_eos", "stiffened_arrays"], tmp_path, binary=HOST)
    assert "l1_rho" not in s
    res = run(SMALL + ["-pic_scene", "sod", "-pic_eos", "stiffened_arrays", "-pic_reference", "exact"], cwd=tmp_path,
              check=False, binary=HOST)
    assert res.returncode != 0 and "steps=" not in res.stdout
    assert "stiffened_arrays" in res.stderr and "-pic_reference none" in res.stderr


@pytest.mark.slow
def test_help_and_errors_list_the_plugins(tmp_path):
    res = run(["-help", "-pic_eos", "stiffened_arrays"], cwd=tmp_path, check=False, binary=HOST)
    assert res.returncode == 0
    for opt, names in (("-pic_scheme", "classic individual lagrange harlow"), ("-pic_interp", "linear quadratic linear_arrays cell_average quadratic_faces"),
                       ("-pic_eos", "ideal stiffened stiffened_arrays"), ("-pic_visc_type", "standard none standard_arrays")):
        line = [ln for ln in res.stdout.splitlines() if re.match(r"\s*%s <" % opt, ln)]
        assert line and "(one of) %s (" % names in line[0], (opt, line)
    assert "-pic_eos_arrays_pinf" in res.stdout  # the plug-in's own option
    bad = run(SMALL + ["-pic_interp", "cubic"], cwd=tmp_path, check=False, binary=HOST)
    assert bad.returncode != 0
    assert "unknown interpolation 'cubic' for -pic_interp: choose one of linear, quadratic, linear_arrays, cell_average, quadratic_faces" in bad.stderr


@pytest.mark.slow
@pytest.mark.parametrize("grid", [[], ["-pic_grid", "stretched", "-pic_grid_stretch", 1.01], ["-pic_grid", "adaptive"]],
                         ids=["uniform", "stretched", "adaptive"])
def test_quadratic_on_any_grid_matches_an_independent_implementation(tmp_path, grid):
    """The fused kernel's continuous quadratic with the weights for unequal widths (src/grid.c)
    against the same interpolant written out with Lagrange parabolas on the faces
    (tests/c/plugins.c quadratic_faces): the particles end where the independent version puts
    them, to round-off; linear interpolation puts them elsewhere (the check is not vacuous).
    linear_arrays (which locates particles by the face table) reproduces the built-in linear."""
    base = ["-pic_scene", "sod", "-pic_da_grid_x", 100, "-pic_ppc", 20] + grid
    s1, o1 = run_and_load(base + ["-pic_interp", "quadratic_faces"], tmp_path, name="indep.h5", binary=HOST)
    s2, o2 = run_and_load(base + ["-pic_interp", "quadratic"], tmp_path, name="builtin.h5")
    s3, o3 = run_and_load(base + ["-pic_interp", "linear"], tmp_path, name="linear.h5")
    s4, o4 = run_and_load(base + ["-pic_interp", "linear_arrays"], tmp_path, name="linarr.h5", binary=HOST)
    x1, x2, x3, x4 = (np.sort(o.particles["x"]) for o in (o1, o2, o3, o4))
    assert s1["steps"] == s2["steps"]
    assert np.abs(x1 - x2).max() < 1e-13, np.abs(x1 - x2).max()
    assert np.abs(x2 - x3).max() > 1e-5
    assert np.abs(x3 - x4).max() < 1e-13, np.abs(x3 - x4).max()
