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
import h5py
import numpy as np
import pytest

from conftest import assert_runs_agree, run, runs_on_ranks, slow_except

TOL = 1e-10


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


QUICK = "sod-classic-linear"  # the quick subset's case


@pytest.fixture(scope="module", params=slow_except(list(CASES), QUICK))
def runs(request, tmp_path_factory):
    args, ranks = CASES[request.param]
    return runs_on_ranks(args, tmp_path_factory.mktemp("par"), ranks)


def test_ranks_agree(runs):
    """The same steps and final time, the same summary and attributes, every /grid dataset cell
    by cell, the particles as sorted arrays (the same multisets) and, stronger than sorting each
    field on its own, as states sorted by position (the particle order along x is kept by the
    1D move): the mass and energy a particle carries are the same."""
    assert_runs_agree(runs, TOL, particles=("sorted", "by_x"))


@pytest.mark.slow
@pytest.mark.parametrize("case", list(CASES))
def test_every_rank_holds_cells_and_particles(tmp_path, case):
    """The run is really split over its ranks: a checkpoint of the last step (after 5 steps)
    lists each rank's first cell and particle count (checkpoint/cell_starts, particle_counts): one
    per rank, every rank with at least one cell and one particle, the counts adding up to the
    particles of the output, and the summary's imbalance is the fullest rank's count over the
    mean of those counts."""
    args, ranks = CASES[case]
    r, ck, out = max(ranks), tmp_path / "ck.h5", tmp_path / "out.h5"
    s = run(args + ["-pic_ts_max_steps", 5, "-pic_checkpoint_interval", 5, "-pic_checkpoint_file", ck,
                    "-pic_balance_interval", 0, "-pic_output", out], ranks=r, cwd=tmp_path).summary
    with h5py.File(str(ck), "r") as f:
        assert f.attrs["step"] == s["steps"] == 5
        starts, counts = f["checkpoint/cell_starts"][...], f["checkpoint/particle_counts"][...]
    with h5py.File(str(out), "r") as f:
        total = f["particles/x"].size
    assert starts.size == r and counts.size == r, (starts, counts)
    assert starts[0] == 0 and np.all(np.diff(starts) >= 1) and starts[-1] < s["cells"], starts
    assert np.all(counts >= 1) and counts.sum() == total, (counts, total)
    assert s["imbalance"] == pytest.approx(counts.max() * r / counts.sum(), abs=5e-4), (s["imbalance"], counts)


def test_conservation_on_every_rank_count(runs):
    for r, (s, out) in runs.items():
        assert s["mass_rel_change"] == 0.0, "ranks=%d" % r
        assert abs(s["energy_rel_change"]) < 1e-12, "ranks=%d" % r
