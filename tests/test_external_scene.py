"""A scene registered from outside the library (tests/c/external_scene.c, built as
build/bin/picgas-test-scene): an acoustic pulse rho = 1 + a exp(-((x-0.5)/0.05)^2), u = 0,
p = rho^gamma in a periodic box, registered with PICSceneRegister() and set up only through the
public API (domain, final time, gamma, cells, viscosity off, periodic ends, its own option
-pic_pulse_amplitude)."""
import math

import numpy as np
import pytest

from conftest import BUILD_DIR, ranks_agree, run, run_and_load

HOST = BUILD_DIR / "bin" / "picgas-test-scene"
ARGS = ["-pic_scene", "pulse", "-pic_ppc", 100]


def test_the_registered_scene_runs_and_conserves(tmp_path):
    s, out = run_and_load(ARGS, tmp_path, binary=HOST)
    assert s["scene"] == "pulse" and s["time"] == 0.1
    assert out.attrs["bc_left"] == out.attrs["bc_right"] == "periodic"
    assert s["mass_rel_change"] == 0.0
    assert abs(s["energy_rel_change"]) < 1e-12
    assert out.attrs["mass_in"] == 0.0 and out.attrs["energy_in"] == 0.0
    # periodic: no particle is lost or leaves [0, 1]
    x = out.particles["x"]
    assert x.size == 100 * 100 and np.all((x >= 0) & (x <= 1))


@pytest.mark.slow
def test_the_pulse_splits_into_two_sound_waves(tmp_path):
    """Linear acoustics: the pulse splits into two halves moving at -c and +c, c = sqrt(gamma) =
    1.183 (p = rho^gamma, rho = 1), so at t = 0.1 they are centred at 0.5 -+ 0.118. The centre of
    each half is the centroid of rho - 1 (the cell density is too noisy at 100 particles per cell
    for its maximum to locate a 2.5 % bump). Measured: 0.5 -+ 0.1166, so within one cell."""
    _, out = run_and_load(ARGS + ["-pic_da_grid_x", 200], tmp_path, binary=HOST)
    x, q = out.grid["x"], out.grid["rho"] - 1.0
    c = math.sqrt(1.4)
    for half, centre in ((x < 0.5, 0.5 - 0.1 * c), (x > 0.5, 0.5 + 0.1 * c)):
        centroid = np.sum(x[half] * q[half]) / np.sum(q[half])
        assert abs(centroid - centre) < 1.0 / 200, (centroid, centre)


@pytest.mark.slow
def test_the_host_option_is_read(tmp_path):
    s1, o1 = run_and_load(ARGS + ["-pic_pulse_amplitude", 0.1], tmp_path, name="a.h5", binary=HOST)
    s2, o2 = run_and_load(ARGS, tmp_path, name="b.h5", binary=HOST)
    # the initial mass is 1 + a * sqrt(pi) * 0.05 (to the midpoint-rule accuracy of the particles)
    for a, o in ((0.1, o1), (0.05, o2)):
        assert o.attrs["mass_initial"] == pytest.approx(1.0 + a * math.sqrt(math.pi) * 0.05, rel=1e-6)


def test_help_lists_the_registered_scene(tmp_path):
    res = run(ARGS + ["-help", "-pic_ts_max_steps", 1], cwd=tmp_path, check=False, binary=HOST)
    assert res.returncode == 0
    line = [ln for ln in res.stdout.splitlines() if "-pic_scene <" in ln][0]
    assert " pulse " in line and " blastwave " in line
    assert "-pic_pulse_amplitude" in res.stdout


@pytest.mark.slow
def test_ranks_agree(tmp_path):
    """The fields to 1e-10, the totals (energy_final among the attributes) to 1e-12."""
    ranks_agree(ARGS, tmp_path, (1, 2, 3), rtol=1e-10, scalar_rtol=1e-12, binary=HOST)
