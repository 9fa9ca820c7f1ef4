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

import numpy as np
import pytest

from conftest import run, run_and_load, load

TOL = 1e-10
BLAST = ["-pic_scene", "blastwave", "-pic_da_grid_x", 100, "-pic_ppc", 40]
BALANCE = ["-pic_balance_interval", 5, "-pic_balance_threshold", 1.01]
NOBALANCE = ["-pic_balance_interval", 0]


def relmax(a, b):
    scale = np.max(np.abs(b))
    return float(np.max(np.abs(a - b)) / scale) if scale > 0 else float(np.max(np.abs(a - b)))


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    d = tmp_path_factory.mktemp("bal1")
    return run_and_load(BLAST, d, name="one.h5", ranks=1)


def assert_same_run(s, o, s1, o1, what):
    assert s["steps"] == s1["steps"] and s["time"] == s1["time"], what
    for k in ("rho", "u", "e", "p"):
        d = relmax(o.grid[k], o1.grid[k])
        assert d < TOL, "%s: /grid/%s differs by %.3g" % (what, k, d)
    assert o.particles["x"].size == o1.particles["x"].size, what
    i, i1 = np.argsort(o.particles["x"], kind="stable"), np.argsort(o1.particles["x"], kind="stable")
    for k in o1.particles:
        d = relmax(o.particles[k][i], o1.particles[k][i1])
        assert d < TOL, "%s: /particles/%s sorted by x differs by %.3g" % (what, k, d)
    assert s["mass_rel_change"] == 0.0, what
    assert abs(s["energy_rel_change"]) < 1e-12, what


@pytest.mark.parametrize("ranks", [2, 4, 8])
def test_balanced_run_equals_one_rank(tmp_path, reference, ranks):
    """2 ranks on the cores, 4 and 8 oversubscribed: the balancer repartitions, and the fields,
    the particles (as states sorted by position), the steps and the conservation are the
    one-rank run's."""
    s1, o1 = reference
    s, o = run_and_load(BLAST + BALANCE, tmp_path, name="bal.h5", ranks=ranks)
    assert s.get("repartitions", 0) >= 1, "the balancer never repartitioned: %s" % s
    assert_same_run(s, o, s1, o1, "ranks=%d balanced" % ranks)


def test_balanced_equals_unbalanced(tmp_path):
    """The same two-rank run with and without the balancer, and the balancer as often as it
    goes (every step, any imbalance): equal to round-off, mass exact after every repartition."""
    s0, o0 = run_and_load(BLAST + NOBALANCE, tmp_path, name="plain.h5", ranks=2)
    assert "repartitions" not in s0
    for opts in (BALANCE, ["-pic_balance_interval", 1, "-pic_balance_threshold", 1]):
        s, o = run_and_load(BLAST + opts, tmp_path, name="bal.h5", ranks=2)
        assert s["repartitions"] >= 1
        assert_same_run(s, o, s0, o0, " ".join(map(str, opts)))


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


def test_sorting_changes_round_off_only(tmp_path):
    """The particles re-sorted whenever the pass meets any disorder (threshold tiny) and never
    (0): the same run to round-off. On 4 ranks the exchange breaks the order all the time, so
    the sort does happen (sorts= in the summary)."""
    s0, o0 = run_and_load(BLAST + ["-pic_sort_threshold", 0], tmp_path, name="nosort.h5", ranks=4)
    assert "sorts" not in s0
    s, o = run_and_load(BLAST + ["-pic_sort_threshold", 1e-9], tmp_path, name="sort.h5", ranks=4)
    assert s["sorts"] >= 1
    assert_same_run(s, o, s0, o0, "sorted")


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


def test_summary_reports_peak_memory(tmp_path):
    """peak_rss_mb is the largest rank's peak resident set: more particles, more memory (a
    million particles of 52 bytes are 52 MB more than ten thousand)."""
    small = run(["-pic_scene", "sod", "-pic_da_grid_x", 100, "-pic_ppc", 100, "-pic_ts_max_steps", 2], cwd=tmp_path)
    big = run(["-pic_scene", "sod", "-pic_da_grid_x", 100, "-pic_ppc", 10000, "-pic_ts_max_steps", 2], cwd=tmp_path)
    assert 10 < small.summary["peak_rss_mb"] < big.summary["peak_rss_mb"]
    assert big.summary["peak_rss_mb"] - small.summary["peak_rss_mb"] > 45


@pytest.mark.parametrize("opt,value,message", [
    ("-pic_balance_interval", -1, "-pic_balance_interval -1 is out of range: need >= 0 steps"),
    ("-pic_balance_threshold", 0.5, "-pic_balance_threshold 0.5 is out of range: need >= 1"),
    ("-pic_sort_threshold", -1, "is out of range: need >= 0 (0: never re-sort)"),
    ("-pic_balance_interval", "often", "-pic_balance_interval 'often' is not an integer"),
])
def test_bad_balance_options_are_refused(tmp_path, opt, value, message):
    """Out-of-range or non-numeric values stop the run up front, naming the option."""
    res = run(["-pic_scene", "sod", "-pic_da_grid_x", 20, "-pic_ppc", 5, opt, value], cwd=tmp_path, check=False)
    assert res.returncode != 0
    assert opt in res.stderr and message in res.stderr, res.stderr


@pytest.mark.parametrize("name,args,ranks", [
    ("periodic", ["-pic_scene", "sod", "-pic_bc_left", "periodic", "-pic_bc_right", "periodic", "-pic_ts_max_time", 0.5,
                  "-pic_da_grid_x", 100, "-pic_ppc", 50], 4),
    ("open-quadratic", ["-pic_scene", "toro1", "-pic_interp", "quadratic", "-pic_da_grid_x", 100, "-pic_ppc", 50], 3),
])
def test_balancing_with_periodic_and_open_ends(tmp_path, name, args, ranks):
    """The balancer as often as it goes on a periodic ring (the end ranks are neighbours) and with
    open ends and the quadratic kernel (whose faces reach two cells): the one-rank fields to
    round-off, the same steps, the balance residuals at round-off."""
    s1, o1 = run_and_load(args, tmp_path, name="one.h5", ranks=1)
    s, o = run_and_load(args + ["-pic_balance_interval", 1, "-pic_balance_threshold", 1], tmp_path, name="bal.h5", ranks=ranks)
    assert s["repartitions"] >= 1, s
    assert s["steps"] == s1["steps"] and s["time"] == s1["time"]
    for k in ("rho", "u", "e", "p"):
        assert relmax(o.grid[k], o1.grid[k]) < TOL, k
    assert o.particles["x"].size == o1.particles["x"].size
    assert abs(s["mass_rel_change"]) < 1e-13 and abs(s["energy_rel_change"]) < 1e-12
