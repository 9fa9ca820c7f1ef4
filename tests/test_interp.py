"""Quadratic interpolation of the face velocities must behave like linear on a fine grid.

The paper's literal quadratic interpolant (the parabola through the three faces nearest to the
particle) switches stencil at the cell centre and jumps there by a third difference of the face
velocities, which at a shock is of the size of the jump. Particles then pile up at the centres of
shocked cells and leave holes. On the blast wave at 800 cells x 100 particles per cell that version
gave, with the classic scheme: 8259 steps against linear's 4447, 5 empty cells inside the gas,
particle speeds up to 32.7 (linear: 14.0) and specific energies up to 22300 (linear: 1940).
picgas's continuous quadratic (docs/method.md, Interpolation) measured 4485 steps, no empty cell,
max |u| 13.96, max e 2017. The bounds below sit between the two.

The quick subset runs the same checks at 100 cells x 20 (individual scheme), where they hold by a
wide margin (measured 558 against 543 steps, no empty cell, max |u| 12.61 against 12.56, max e
1686 against 1896): a sanity check of the kernel, not of the collapse the 800-cell runs look for.
"""
import numpy as np
import pytest

from conftest import run_and_load, slow_except

# (scheme, cells, particles per cell)
CASES = [("classic", 800, 100), ("individual", 800, 100), ("individual", 100, 20)]


@pytest.fixture(scope="module", params=slow_except(CASES, CASES[-1]), ids=lambda c: "%s-%d" % c[:2])
def pair(request, tmp_path_factory):
    scheme, cells, ppc = request.param
    d = tmp_path_factory.mktemp("interp")
    out = {}
    for interp in ("linear", "quadratic"):
        out[interp] = run_and_load(["-pic_scheme", scheme, "-pic_interp", interp,
                                    "-pic_da_grid_x", cells, "-pic_ppc", ppc], d, name="%s.h5" % interp)
    return cells, out


def test_time_step_does_not_collapse(pair):
    _, out = pair
    lin, quad = out["linear"][0]["steps"], out["quadratic"][0]["steps"]
    assert quad < 1.1 * lin, "quadratic needed %d steps, linear %d" % (quad, lin)


def test_no_holes_or_runaway_particles(pair):
    cells, out = pair
    p = {k: v[1].particles for k, v in out.items()}
    counts = np.bincount(np.floor(p["quadratic"]["x"] * cells).astype(int).clip(0, cells - 1), minlength=cells)
    assert np.count_nonzero(counts == 0) == 0, "empty cells inside the gas: %s" % np.flatnonzero(counts == 0)
    umax = {k: np.abs(v["u"]).max() for k, v in p.items()}
    emax = {k: v["e"].max() for k, v in p.items()}
    assert umax["quadratic"] < 1.2 * umax["linear"], umax
    assert emax["quadratic"] < 1.5 * emax["linear"], emax


def test_conservation(pair):
    _, out = pair
    for interp, (s, _) in out.items():
        assert s["mass_rel_change"] == 0, interp
        assert abs(s["energy_rel_change"]) < 1e-12, (interp, s["energy_rel_change"])
