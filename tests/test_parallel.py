"""The result does not depend on the number of MPI ranks (to round-off).

The grid fields are written in global cell order whatever the rank count, so they are compared
cell by cell; the particles are written rank by rank, so their fields are compared as sorted
arrays (the sorted positions, masses, velocities, energies and densities must be the same
multisets). The step count and the final time must be identical: the time step is a global
minimum, and a rank-dependent step would show up there first.

Tolerance 1e-10 relative to the field's largest magnitude: the measured differences are 1e-13
at most (sums over ranks in a different order), so 1e-10 leaves room for round-off growth over
~1000 steps while still catching any real decomposition error (a lost ghost update or a particle
deposited on the wrong rank changes fields at the 1e-3 level or more).
"""
import numpy as np
import pytest

from conftest import run_and_load

TOL = 1e-10


def relmax(a, b):
    scale = np.max(np.abs(b))
    return np.max(np.abs(a - b)) / scale if scale > 0 else np.max(np.abs(a - b))


CASES = {
    # name: (options, rank counts)
    "blastwave-individual-linear": (["-pic_scene", "blastwave", "-pic_scheme", "individual", "-pic_interp", "linear",
                                     "-pic_da_grid_x", 200, "-pic_ppc", 50], (1, 2, 3)),
    "blastwave-classic-quadratic": (["-pic_scene", "blastwave", "-pic_scheme", "classic", "-pic_interp", "quadratic",
                                     "-pic_da_grid_x", 200, "-pic_ppc", 50], (1, 2, 3)),
    "sod-individual-quadratic": (["-pic_scene", "sod", "-pic_scheme", "individual", "-pic_interp", "quadratic",
                                  "-pic_da_grid_x", 100, "-pic_ppc", 50], (1, 2, 3)),
    "sod-classic-linear": (["-pic_scene", "sod", "-pic_scheme", "classic", "-pic_interp", "linear",
                            "-pic_da_grid_x", 100, "-pic_ppc", 50], (1, 2, 3)),
    # a small grid on 4 ranks (oversubscribed on 2 cores): 10 cells per rank, so particles cross
    # rank boundaries all the time and the ghost layers of neighbours overlap the walls' mirrors
    # the smallest decomposition allowed: one cell per rank (the ghost layers, two cells wide, then
    # reach beyond the neighbour)
    "blastwave-one-cell-per-rank": (["-pic_scene", "blastwave", "-pic_da_grid_x", 3, "-pic_ppc", 10], (1, 3)),
    "blastwave-4ranks-small": (["-pic_scene", "blastwave", "-pic_da_grid_x", 40, "-pic_ppc", 20], (1, 4)),
    # 8 ranks on 2 cores (oversubscribed): 10 cells per rank
    "blastwave-8ranks-small": (["-pic_scene", "blastwave", "-pic_da_grid_x", 80, "-pic_ppc", 20], (1, 8)),
}


@pytest.fixture(scope="module", params=list(CASES))
def runs(request, tmp_path_factory):
    args, ranks = CASES[request.param]
    d = tmp_path_factory.mktemp("par")
    return {r: run_and_load(args, d, name="r%d.h5" % r, ranks=r) for r in ranks}


def others(runs):
    return [r for r in runs if r != 1]


def test_ranks_reported(runs):
    for r, (s, out) in runs.items():
        assert s["ranks"] == r
        assert out.attrs["ranks"] == r


def test_same_steps_and_time(runs):
    s1, o1 = runs[1]
    for r in others(runs):
        s, o = runs[r]
        assert s["steps"] == s1["steps"], "ranks=%d" % r
        assert s["time"] == s1["time"] and o.attrs["time"] == o1.attrs["time"], "ranks=%d" % r
        assert o.attrs["steps"] == o1.attrs["steps"]


@pytest.mark.parametrize("field", ["x", "rho", "u", "e", "p"])
def test_grid_fields_agree(runs, field):
    _, o1 = runs[1]
    for r in others(runs):
        _, o = runs[r]
        assert o.grid[field].shape == o1.grid[field].shape
        d = relmax(o.grid[field], o1.grid[field])
        assert d < TOL, "ranks=%d: /grid/%s differs by %.3g (relative)" % (r, field, d)


def test_particle_count_agrees(runs):
    _, o1 = runs[1]
    for r in others(runs):
        _, o = runs[r]
        assert set(o.particles) == set(o1.particles)
        for k in o.particles:
            assert o.particles[k].size == o1.particles[k].size


def test_particle_fields_agree_as_sorted_arrays(runs):
    _, o1 = runs[1]
    for r in others(runs):
        _, o = runs[r]
        for k in o1.particles:
            d = relmax(np.sort(o.particles[k]), np.sort(o1.particles[k]))
            assert d < TOL, "ranks=%d: sorted /particles/%s differs by %.3g (relative)" % (r, k, d)


def test_particles_agree_as_sorted_states(runs):
    """Stronger than sorting each field on its own: the particles sorted by position carry the
    same mass and energy (the particle order along x is kept by the 1D move)."""
    _, o1 = runs[1]
    i1 = np.argsort(o1.particles["x"], kind="stable")
    for r in others(runs):
        _, o = runs[r]
        i = np.argsort(o.particles["x"], kind="stable")
        for k in ("m", "e"):
            d = relmax(o.particles[k][i], o1.particles[k][i1])
            assert d < TOL, "ranks=%d: /particles/%s sorted by x differs by %.3g" % (r, k, d)


def test_conservation_on_every_rank_count(runs):
    for r, (s, out) in runs.items():
        assert s["mass_rel_change"] == 0.0, "ranks=%d" % r
        assert abs(s["energy_rel_change"]) < 1e-12, "ranks=%d" % r
