"""Open and periodic ends (-pic_bc_left/-pic_bc_right wall|outflow|inflow|periodic,
-pic_inflow_left/-pic_inflow_right rho,u,p) and the balance they report.

On an open domain the summary carries mass_in= and energy_in= (what entered through the ends,
negative for what left) and mass_rel_change/energy_rel_change are the balance residuals
(mass - mass0 - mass_in)/mass0; the HDF5 file has the attributes mass_in, energy_in, bc_left,
bc_right.

- Outflow at both ends, Sod's tube at t = 0.5 (100 cells x 50): the shock (speed 1.75) and the
  gas behind it have left through the right end, the rarefaction's head (speed -1.18) through the
  left one. Measured: mass_in = -0.053675, exactly the mass of the 2147 right-state particles
  that are gone (2.5e-5 each); no left-state particle left (behind the head the gas moves right,
  u = 0.18 at the left end, so nothing crosses it); residuals 2.5e-17 and 4e-16; 1 and 2 ranks
  agree to 1.2e-14. Once the rarefaction's head has passed the left end the gas there flows in
  (exact u > 0); an outflow end then lets gas of its boundary cell's state in, so the first cell
  keeps its density: measured 0.838 against the exact 0.81 at t = 0.5 (it emptied to 0.1 before
  the outflow end let gas in); test_outflow_end_lets_the_returning_gas_in asserts 6 %.
- A uniform stream (1, 1, 1) through an inflow end and out of an outflow end, on 100 cells x 50
  to t = 1.23457 (the gas crosses the domain 1.2 times, a time that is not a whole number of
  particle spacings h/ppc/u): measured exactly 50 particles in every cell, rho exactly 1,
  |u - 1| 4.3e-15, |p - 1| 4.8e-14, |e - 2.5| 1.3e-13, mass_in 0 (1.1e-16 at t = 0.5),
  |energy_in| 6.2e-14 (of a stream energy of 3 per unit time). Asserted: every cell holds
  ppc +- 1 particles, the fields within 1e-11 (relative), mass_in within 1e-15, |energy_in| below
  1e-12. The same in the mirror direction (u = -1, inflow at the right).
- Periodic: Sod's states in a periodic box (two discontinuities, at 0.5 and at 0 = 1), t = 0.5,
  100 cells x 50: mass_rel_change exactly 0 (measured), energy_rel_change 3e-16, 5000 particles
  throughout, the solution mirror-symmetric about x = 0.25 and x = 0.75 (measured: rho exactly,
  u to 4e-15 of its maximum), and 1, 2, 3 ranks agree (1.1e-14 measured; tolerance 1e-9).
- Bad ends: each a single clear error line naming the option (conftest-style check from
  test_errors.py), no output. Five cases FAIL: an inflow state with four numbers is accepted
  silently (the fourth is ignored), and the messages for rho <= 0, p < 0 and a non-number do
  not name the option ("inflow state 0.,1.,1. is out of range: need rho > 0, p >= 0, finite u";
  "Input string a has no numeric value").
"""
import math

import numpy as np
import pytest

from conftest import assert_runs_agree, balance_residuals, exact_for, run, run_and_load, runs_on_ranks, slow_except
from test_errors import check_failed_cleanly

# --- outflow -----------------------------------------------------------------------------------

OUTFLOW = ["-pic_scene", "sod", "-pic_bc_left", "outflow", "-pic_bc_right", "outflow", "-pic_ts_max_time", 0.5,
           "-pic_da_grid_x", 100, "-pic_ppc", 50]


@pytest.fixture(scope="module")
def outflow(tmp_path_factory):
    return runs_on_ranks(OUTFLOW, tmp_path_factory.mktemp("outflow"), (1, 2))


@pytest.mark.slow
def test_outflow_mass_leaves(outflow):
    s, out = outflow[1]
    assert (out.attrs["bc_left"], out.attrs["bc_right"]) == ("outflow", "outflow")
    assert s["time"] == 0.5
    assert s["mass_in"] < 0 and s["energy_in"] < 0
    assert out.attrs["mass_in"] < 0 and out.attrs["energy_in"] < 0
    assert s["mass_in"] == pytest.approx(out.attrs["mass_in"], rel=1e-6)
    assert s["energy_in"] == pytest.approx(out.attrs["energy_in"], rel=1e-6)


@pytest.mark.slow
def test_outflow_balance(outflow):
    for r, (s, out) in outflow.items():
        mres, eres = balance_residuals(out.attrs)
        assert abs(mres) < 1e-12 and abs(eres) < 1e-12, (r, mres, eres)
        assert abs(s["mass_rel_change"]) < 1e-12 and abs(s["energy_rel_change"]) < 1e-12
        # the final mass is the mass of the particles still there
        assert math.fsum(out.particles["m"]) == pytest.approx(out.attrs["mass_final"], rel=1e-14)


@pytest.mark.slow
def test_outflow_mass_is_the_removed_particles(outflow):
    """What crossed the ends is a whole number of particles: the initial particles of the left
    state weigh 1 * h/ppc = 2e-4, those of the right state 0.125 * h/ppc = 2.5e-5; particles of
    other masses entered through the left end once the rarefaction turned the flow there inward
    (an outflow end lets gas in with its boundary cell's state). mass_in is the mass of those
    that entered minus the mass of the initial ones that are missing, to round-off."""
    _, out = outflow[1]
    m = out.particles["m"]
    heavy, light = 1.0 * 0.01 / 50, 0.125 * 0.01 / 50
    ish, isl = np.isclose(m, heavy, rtol=1e-12), np.isclose(m, light, rtol=1e-12)
    nh, nl = int(np.sum(ish)), int(np.sum(isl))
    entered = m[~(ish | isl)]
    assert nl < 2500  # the shocked gas has left through the right end
    assert np.all(entered < heavy)  # what entered is the expanded gas of the left end
    removed = (2500 - nh) * heavy + (2500 - nl) * light
    assert out.attrs["mass_in"] == pytest.approx(math.fsum(entered) - removed, rel=1e-12)


@pytest.mark.slow
def test_outflow_end_lets_the_returning_gas_in(outflow):
    """See the module docstring: the left cell at t = 0.5 within 6 % of the exact density."""
    sol, _ = exact_for("sod")
    _, out = outflow[1]
    exact = sol.cell_average_density(0.0, 1.0, out.grid["rho"].size, 0.5)[0]
    assert abs(out.grid["rho"][0] / exact - 1) < 0.06, (out.grid["rho"][0], exact)


@pytest.mark.slow
def test_outflow_ranks_agree(outflow):
    """The fields to 1e-9, what crossed the ends (mass_in, energy_in) and the other totals to
    1e-12."""
    assert_runs_agree(outflow, 1e-9, scalar_rtol=1e-12)


# --- inflow: a uniform stream --------------------------------------------------------------------

STREAM_T = 1.23457


def stream_args(u):
    w = "1,%g,1" % u
    side, other = ("left", "right") if u > 0 else ("right", "left")
    return ["-pic_scene", "riemann", "-pic_riemann_left", w, "-pic_riemann_right", w,
            "-pic_bc_" + side, "inflow", "-pic_inflow_" + side, w, "-pic_bc_" + other, "outflow",
            "-pic_ts_max_time", STREAM_T, "-pic_da_grid_x", 100, "-pic_ppc", 50]


@pytest.mark.parametrize("u,ranks", slow_except([(1.0, 1), (-1.0, 1), (1.0, 2)], (1.0, 1), unpack=True),
                         ids=["right", "left", "right-2ranks"])
def test_uniform_stream_stays_uniform(tmp_path, u, ranks):
    s, out = run_and_load(stream_args(u), tmp_path, ranks=ranks)
    assert s["time"] == STREAM_T
    ends = ("inflow", "outflow") if u > 0 else ("outflow", "inflow")
    assert (out.attrs["bc_left"], out.attrs["bc_right"]) == ends
    g = out.grid
    assert np.max(np.abs(g["rho"] - 1.0)) < 1e-11
    assert np.max(np.abs(g["u"] - u)) < 1e-11
    assert np.max(np.abs(g["p"] - 1.0)) < 1e-11
    assert np.max(np.abs(g["e"] - 2.5)) < 1e-11 * 2.5
    p = out.particles
    assert np.max(np.abs(p["u"] - u)) < 1e-11 and np.max(np.abs(p["e"] - 2.5)) < 1e-11 * 2.5
    assert np.max(np.abs(p["rho"] - 1.0)) < 1e-11
    counts = np.bincount(np.floor(p["x"] * 100).astype(int), minlength=100)
    assert counts.size == 100 and counts.min() >= 49 and counts.max() <= 51, (counts.min(), counts.max())
    # in steady flow what enters leaves: nothing is gained or lost
    assert abs(s["mass_in"]) < 1e-15 and abs(out.attrs["mass_in"]) < 1e-15
    assert abs(out.attrs["energy_in"]) < 1e-12
    mres, eres = balance_residuals(out.attrs)
    assert abs(mres) < 1e-12 and abs(eres) < 1e-12


@pytest.mark.slow
def test_riemann_scene_chooses_inflow_where_gas_enters(tmp_path):
    """Without -pic_bc_*: the riemann scene makes an end where the adjacent state flows in an
    inflow end with that state, the others outflow ends (src/scenes/riemann.c), so the stream
    given only by its states is the same as the explicit one above (to the last bit)."""
    s, out = run_and_load(["-pic_scene", "riemann", "-pic_riemann_left", "1,1,1", "-pic_riemann_right", "1,1,1",
                           "-pic_ts_max_time", STREAM_T, "-pic_da_grid_x", 100, "-pic_ppc", 50], tmp_path, name="a.h5")
    s2, out2 = run_and_load(stream_args(1.0), tmp_path, name="b.h5")
    assert (out.attrs["bc_left"], out.attrs["bc_right"]) == ("inflow", "outflow")
    assert s["steps"] == s2["steps"]
    for k in ("rho", "u", "e", "p"):
        assert np.array_equal(out.grid[k], out2.grid[k]), k


# --- periodic ------------------------------------------------------------------------------------

PERIODIC = ["-pic_scene", "sod", "-pic_bc_left", "periodic", "-pic_bc_right", "periodic", "-pic_ts_max_time", 0.5,
            "-pic_da_grid_x", 100, "-pic_ppc", 50]


@pytest.fixture(scope="module")
def periodic(tmp_path_factory):
    return runs_on_ranks(PERIODIC, tmp_path_factory.mktemp("periodic"), (1, 2, 3))


@pytest.mark.slow
def test_periodic_conserves(periodic):
    for r, (s, out) in periodic.items():
        assert (out.attrs["bc_left"], out.attrs["bc_right"]) == ("periodic", "periodic")
        assert s["time"] == 0.5
        assert s["mass_rel_change"] == 0.0, r
        assert abs(s["energy_rel_change"]) < 1e-12, r
        assert out.attrs["mass_in"] == 0.0 and out.attrs["energy_in"] == 0.0
        assert "mass_in" not in s  # a closed domain
        assert out.particles["x"].size == 5000
        assert out.particles["x"].min() >= 0.0 and out.particles["x"].max() <= 1.0
        assert out.attrs["mass_final"] == out.attrs["mass_initial"]


@pytest.mark.slow
def test_periodic_is_symmetric(periodic):
    """The box holds the left state on [0, 0.5] and the right one on [0.5, 1]: the jumps at 0.5
    and at 0 = 1 are mirror images, so the solution is symmetric about 0.25 and 0.75 (u
    antisymmetric); the wrap through x = 0 must act like the interior."""
    _, out = periodic[1]
    rho, u = out.grid["rho"], out.grid["u"]
    umax = np.max(np.abs(u))
    assert umax > 0.3  # the waves are there (measured 0.413)
    for half in (slice(0, 50), slice(50, 100)):
        assert np.max(np.abs(rho[half] - rho[half][::-1])) <= 1e-12 * np.max(rho)
        assert np.max(np.abs(u[half] + u[half][::-1])) <= 1e-12 * umax


@pytest.mark.slow
def test_periodic_ranks_agree(periodic):
    assert_runs_agree(periodic, 1e-9, particles=("sorted",))


# --- bad ends ------------------------------------------------------------------------------------

SMALL = ["-pic_scene", "sod", "-pic_da_grid_x", 20, "-pic_ppc", 5]

BAD = [
    # (id, options, fragments the error line must contain)
    ("periodic-left-only", ["-pic_bc_left", "periodic"], ["-pic_bc_left", "periodic", "both"]),
    ("periodic-right-only", ["-pic_bc_right", "periodic", "-pic_bc_left", "outflow"], ["-pic_bc_right", "periodic", "both"]),
    ("inflow-left-no-state", ["-pic_bc_left", "inflow"], ["-pic_bc_left", "-pic_inflow_left"]),
    ("inflow-right-no-state", ["-pic_bc_right", "inflow"], ["-pic_bc_right", "-pic_inflow_right"]),
    ("inflow-rho-0", ["-pic_bc_left", "inflow", "-pic_inflow_left", "0,1,1"], ["-pic_inflow_left", "rho > 0"]),
    ("inflow-rho-negative", ["-pic_bc_right", "inflow", "-pic_inflow_right", "-1,-1,1"], ["-pic_inflow_right", "rho > 0"]),
    ("inflow-p-negative", ["-pic_bc_left", "inflow", "-pic_inflow_left", "1,1,-1"], ["-pic_inflow_left", "p >= 0"]),
    ("inflow-two-numbers", ["-pic_bc_left", "inflow", "-pic_inflow_left", "1,1"], ["-pic_inflow_left", "three"]),
    ("inflow-four-numbers", ["-pic_bc_left", "inflow", "-pic_inflow_left", "1,1,1,1"], ["-pic_inflow_left", "three"]),
    ("inflow-not-a-number", ["-pic_bc_left", "inflow", "-pic_inflow_left", "a,b,c"], ["-pic_inflow_left"]),
    ("bc-unknown", ["-pic_bc_right", "open"], ["'open'", "-pic_bc_right", "wall, outflow, inflow, periodic"]),
    ("periodic-left-only-2-ranks", ["-pic_bc_left", "periodic"], ["-pic_bc_left", "periodic"]),
]


BAD_ROWS = [(c[1], c[2], 2 if c[0].endswith("2-ranks") else 1) for c in BAD]


@pytest.mark.parametrize("args,fragments,ranks", slow_except(BAD_ROWS, BAD_ROWS[0], unpack=True), ids=[c[0] for c in BAD])
def test_bad_ends(tmp_path, args, fragments, ranks):
    res = run(SMALL + args + ["-pic_output", "out.h5"], ranks=ranks, cwd=tmp_path, check=False, timeout=60)
    check_failed_cleanly(res, fragments)
    assert list(tmp_path.iterdir()) == []
