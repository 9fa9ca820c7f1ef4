"""Load balancing, re-sorting of the particles, and what -pic_view and the summary say about memory.

The load balancer (-pic_balance_interval K -pic_balance_threshold T, default 20 and 1.03, 0 turns
it off) repartitions the cells by particle count every K steps when the largest rank holds more
than T times the mean. It changes
which rank owns which cells and where particles sit in memory, never the state: the balanced run
must equal the unbalanced one (and the one-rank run) to round-off, with mass exact. The blast
wave piles the gas up in the right half, so the balancer does act there (the summary's
repartitions= says how often; the tests assert that it did, or they would test nothing).

Tolerance 1e-10 relative, as in test_parallel.py: sums over ranks in another order differ at
1e-13; a particle lost or deposited on the wrong rank in a repartition would show at 1e-3.
"""
import re

import pytest

from conftest import assert_runs_agree, run, run_and_load, runs_on_ranks, slow_except

TOL = 1e-10
BLAST = ["-pic_scene", "blastwave", "-pic_da_grid_x", 100, "-pic_ppc", 40]
BALANCE = ["-pic_balance_interval", 5, "-pic_balance_threshold", 1.01]
NOBALANCE = ["-pic_balance_interval", 0]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    return runs_on_ranks(BLAST, tmp_path_factory.mktemp("bal1"), (1,))[1]


def assert_same_run(runs, reference):
    """The runs agree with runs[reference] (steps, time, summary, grid, the particles as states
    sorted by position) and each conserves mass exactly and energy to round-off."""
    assert_runs_agree(runs, TOL, reference=reference, particles=("by_x",))
    for key, (s, _) in runs.items():
        assert s["mass_rel_change"] == 0.0, key
        assert abs(s["energy_rel_change"]) < 1e-12, key


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [2, 4, 8])
def test_balanced_run_equals_one_rank(tmp_path, reference, ranks):
    """2 ranks on the cores, 4 and 8 oversubscribed: the balancer repartitions, and the fields,
    the particles (as states sorted by position), the steps and the conservation are the
    one-rank run's."""
    bal = runs_on_ranks(BLAST + BALANCE, tmp_path, (ranks,))
    assert bal[ranks][0].get("repartitions", 0) >= 1, "the balancer never repartitioned: %s" % bal[ranks][0]
    assert_same_run({1: reference, ranks: bal[ranks]}, 1)


@pytest.mark.slow
def test_balanced_equals_unbalanced(tmp_path):
    """The same two-rank run with and without the balancer, and the balancer as often as it
    goes (every step, any imbalance): equal to round-off, mass exact after every repartition."""
    runs = {"unbalanced": runs_on_ranks(BLAST + NOBALANCE, tmp_path, (2,), prefix="plain-")[2]}
    assert "repartitions" not in runs["unbalanced"][0]
    for opts in (BALANCE, ["-pic_balance_interval", 1, "-pic_balance_threshold", 1]):
        label = " ".join(map(str, opts))
        runs[label] = runs_on_ranks(BLAST + opts, tmp_path, (2,), prefix="bal%d-" % len(runs))[2]
        assert runs[label][0]["repartitions"] >= 1, label
    assert_same_run(runs, "unbalanced")


@pytest.mark.slow
def test_balancing_evens_out_the_particles(tmp_path):
    """At the end of the blast wave the default split leaves far more particles on the right rank
    (imbalance = the fullest rank's particles over the mean); the balancer keeps it near 1, to
    within a few cells' worth of particles."""
    args = ["-pic_scene", "blastwave", "-pic_da_grid_x", 200, "-pic_ppc", 50]
    plain = run(args + NOBALANCE, ranks=2, cwd=tmp_path).summary
    bal = run(args + BALANCE, ranks=2, cwd=tmp_path).summary
    assert plain["imbalance"] > 1.3, plain
    assert bal["imbalance"] < 1.1 and bal["repartitions"] >= 1, bal
    # and so does the default (-pic_balance_interval 20 -pic_balance_threshold 1.03)
    dflt = run(args, ranks=2, cwd=tmp_path).summary
    assert dflt["imbalance"] < 1.15 and dflt["repartitions"] >= 1, dflt


@pytest.mark.slow
def test_restart_of_a_balanced_run_is_bit_for_bit(tmp_path):
    """A checkpoint stores the partition; a restart on the same ranks takes it over, so a balanced
    run continues bit for bit."""
    import h5py
    full = tmp_path / "full.h5"
    run(BLAST + BALANCE + ["-pic_output", full], ranks=2, cwd=tmp_path)
    ck = tmp_path / "ck.h5"
    res = run(BLAST + BALANCE + ["-pic_checkpoint_interval", 50, "-pic_checkpoint_file", ck, "-pic_ts_max_steps", 320],
              ranks=2, cwd=tmp_path)
    assert res.summary["repartitions"] >= 1
    with h5py.File(str(ck), "r") as f:
        starts = f["checkpoint/cell_starts"][...]
    assert starts[1] != 50, "the balancer left the default partition: the test would not test the take-over"
    rest = tmp_path / "rest.h5"
    run(["-pic_restart", ck, "-pic_ts_max_steps", 100000, "-pic_output", rest], ranks=2, cwd=tmp_path)
    with h5py.File(str(full), "r") as a, h5py.File(str(rest), "r") as b:
        for g in ("grid", "particles"):
            for k in a[g]:
                assert a[g][k][...].tobytes() == b[g][k][...].tobytes(), "%s/%s differs" % (g, k)


@pytest.mark.slow
def test_sorting_changes_round_off_only(tmp_path):
    """The particles re-sorted whenever the pass meets any disorder (threshold tiny) and never
    (0): the same run to round-off. On 4 ranks the exchange breaks the order all the time, so
    the sort does happen (sorts= in the summary)."""
    runs = {"never sorted": runs_on_ranks(BLAST + ["-pic_sort_threshold", 0], tmp_path, (4,), prefix="nosort-")[4],
            "sorted": runs_on_ranks(BLAST + ["-pic_sort_threshold", 1e-9], tmp_path, (4,), prefix="sort-")[4]}
    assert "sorts" not in runs["never sorted"][0]
    assert runs["sorted"][0]["sorts"] >= 1
    assert_same_run(runs, "never sorted")


@pytest.mark.slow
@pytest.mark.parametrize("scheme,fields", [("individual", ("x", "m", "u", "e", "rho")), ("classic", ("x", "m", "u", "e"))])
def test_view_bytes_per_particle_match_the_fields(tmp_path, scheme, fields):
    """-pic_view's bytes per particle are the fields the output stores (8 bytes each) plus DMSwarm's
    id (8) and rank (4); the bytes a step moves are the fields read and written."""
    s, o = run_and_load(["-pic_scene", "sod", "-pic_da_grid_x", 20, "-pic_ppc", 5, "-pic_scheme", scheme,
                         "-pic_view"], tmp_path, name="v.h5")
    res = run(["-pic_scene", "sod", "-pic_da_grid_x", 20, "-pic_ppc", 5, "-pic_scheme", scheme, "-pic_view",
               "-pic_ts_max_steps", 1], cwd=tmp_path)
    m = re.search(r"bytes per particle: (\d+) stored \(([^)]*)\), (\d+) moved per step", res.stdout)
    assert m, res.stdout
    assert sorted(o.particles) == sorted(fields)
    assert all(o.particles[k].dtype.itemsize == 8 for k in fields)
    assert int(m.group(1)) == 8 * len(fields) + 8 + 4
    listed = dict(tok.rsplit(" ", 1) for tok in m.group(2).split(", "))
    assert {k: int(v) for k, v in listed.items()} == dict({k: 8 for k in fields}, id=8, rank=4)
    assert int(m.group(3)) == 2 * 8 * (len(fields) - 1)


@pytest.mark.slow
def test_summary_reports_peak_memory(tmp_path):
    """peak_rss_mb is the largest rank's peak resident set: more particles, more memory (a
    million particles of 52 bytes are 52 MB more than ten thousand)."""
    small = run(["-pic_scene", "sod", "-pic_da_grid_x", 100, "-pic_ppc", 100, "-pic_ts_max_steps", 2], cwd=tmp_path)
    big = run(["-pic_scene", "sod", "-pic_da_grid_x", 100, "-pic_ppc", 10000, "-pic_ts_max_steps", 2], cwd=tmp_path)
    assert 10 < small.summary["peak_rss_mb"] < big.summary["peak_rss_mb"]
    assert big.summary["peak_rss_mb"] - small.summary["peak_rss_mb"] > 45


BAD_OPTIONS = [
    ("-pic_balance_interval", -1, "-pic_balance_interval -1 is out of range: need >= 0 steps"),
    ("-pic_balance_threshold", 0.5, "-pic_balance_threshold 0.5 is out of range: need >= 1"),
    ("-pic_sort_threshold", -1, "is out of range: need >= 0 (0: never re-sort)"),
    ("-pic_balance_interval", "often", "-pic_balance_interval 'often' is not an integer"),
]


@pytest.mark.parametrize("opt,value,message", slow_except(BAD_OPTIONS, BAD_OPTIONS[0], unpack=True))
def test_bad_balance_options_are_refused(tmp_path, opt, value, message):
    """Out-of-range or non-numeric values stop the run up front, naming the option."""
    res = run(["-pic_scene", "sod", "-pic_da_grid_x", 20, "-pic_ppc", 5, opt, value], cwd=tmp_path, check=False)
    assert res.returncode != 0
    assert opt in res.stderr and message in res.stderr, res.stderr


BALANCED_ENDS = [
    # a small blast wave between walls: the quick subset's balancer check
    ("walls-small", ["-pic_scene", "blastwave", "-pic_da_grid_x", 40, "-pic_ppc", 10], 2),
    ("periodic", ["-pic_scene", "sod", "-pic_bc_left", "periodic", "-pic_bc_right", "periodic", "-pic_ts_max_time", 0.5,
                  "-pic_da_grid_x", 100, "-pic_ppc", 50], 4),
    ("open-quadratic", ["-pic_scene", "toro1", "-pic_interp", "quadratic", "-pic_da_grid_x", 100, "-pic_ppc", 50], 3),
]


@pytest.mark.parametrize("name,args,ranks", slow_except(BALANCED_ENDS, BALANCED_ENDS[0], unpack=True))
def test_balancing_with_walls_periodic_and_open_ends(tmp_path, name, args, ranks):
    """The balancer as often as it goes between walls, on a periodic ring (the end ranks are
    neighbours) and with open ends and the quadratic kernel (whose faces reach two cells): the
    one-rank fields to round-off, the same steps, the balance residuals at round-off."""
    runs = runs_on_ranks(args, tmp_path, (1,))
    runs.update(runs_on_ranks(args + ["-pic_balance_interval", 1, "-pic_balance_threshold", 1], tmp_path, (ranks,),
                              prefix="bal-"))
    s = runs[ranks][0]
    assert s["repartitions"] >= 1, s
    assert_runs_agree(runs, TOL)
    assert abs(s["mass_rel_change"]) < 1e-13 and abs(s["energy_rel_change"]) < 1e-12
