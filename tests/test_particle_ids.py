"""Lasting particle ids (-pic_particle_ids): DMSwarm's pid field, set at the creation of the
particles, by splits and at the inflow ends (src/schemes/pic/particle.c, resample.c, deposit.c),
carried by every move of a particle, written as /particles/id (uint64) of the output, the id
record of the series and the checkpoint (src/schemes/pic/checkpoint.c).

- the initial ids are 0 .. N-1 in the order of position (vacuum cells have none), the same on
  any number of ranks;
- at the end of a run the 1D move has kept the particles in order, so the id order is the
  position order: migration and the sort must carry the ids (they fail this if they scramble
  them); 1, 2 and 3 ranks give the same ids with the same particle states;
- splits give the pieces new main ids, one per piece (without merges: exactly 0 .. N-1, as many
  new as the splits reported); each initial particle keeps its id with a power-of-two share of
  its own mass; with merges too, the ids stay unique and 1 and 2 ranks agree;
- particles entering at an inflow end get the ids of that end's space, in the order they entered;
- a restart continues the ids exactly (same rank count: the uninterrupted run's file; other rank
  counts: the same ids with the same states to round-off); from a checkpoint without ids, fresh
  ids in the order of position; a damaged id is refused;
- the series has the id record, particles followed by id move continuously between iterations,
  and the openPMD validator finds no error and no warning;
- the option is refused by a scheme without particles; without it the output has no id.
"""
import math
import os
import shutil
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest

from conftest import BUILD_DIR, SLOW, load, need_tool, run, run_and_load
from test_errors import _checksum

IDS = ["-pic_particle_ids"]
BLAST = ["-pic_scene", "blastwave", "-pic_da_grid_x", 60, "-pic_ppc", 10]
LEFT, RIGHT, END = 2 ** 51, 2 ** 52, 2 ** 53  # the inflow ends' id spaces (src/picimpl.h)
TOL = 1e-10  # the rank-count agreement of tests/test_parallel.py: sums over ranks in another order
VALIDATOR = Path(os.environ.get("PICGAS_OPENPMD_CHECK", BUILD_DIR / "test-tools" / "bin" / "openPMD_check_h5"))


def by_id(p):
    """The particle fields sorted by id (the ids unique: asserted)."""
    ids = p["id"]
    assert ids.dtype == np.uint64, ids.dtype
    assert np.unique(ids).size == ids.size, "%d duplicate ids" % (ids.size - np.unique(ids).size)
    i = np.argsort(ids, kind="stable")
    return {k: v[i] for k, v in p.items()}


def assert_same_particles(a, b, what, rtol=TOL):
    """The same ids, and each id's state within rtol of the largest magnitude of the field."""
    a, b = by_id(a), by_id(b)
    assert a["id"].size == b["id"].size and np.array_equal(a["id"], b["id"]), "%s: the ids differ" % what
    for k in sorted(set(b) - {"id"}):
        d = np.max(np.abs(a[k] - b[k])) if a[k].size else 0.0
        assert d <= rtol * np.max(np.abs(b[k])), "%s: /particles/%s of the same id differs by %g" % (what, k, d)


def assert_id_order_is_position_order(p):
    """Main ids increase with x, the left inflow end's decrease with x (a later one entered
    after, so lies further left) and lie left of every main particle, the right end's increase
    and lie right of them: in 1D the move keeps the particles in order."""
    q = by_id(p)
    ids, x = q["id"], q["x"]
    main, left, right = ids < LEFT, (ids >= LEFT) & (ids < RIGHT), ids >= RIGHT
    assert np.all(np.diff(x[main]) >= 0), "main ids out of position order at %s" % np.nonzero(np.diff(x[main]) < 0)[0][:5]
    assert np.all(np.diff(x[left]) <= 0) and np.all(np.diff(x[right]) >= 0), "inflow ids out of order"
    if left.any() and main.any():
        assert x[left].max() <= x[main].min()
    if right.any() and main.any():
        assert x[right].min() >= x[main].max()


# --- the initial ids ---------------------------------------------------------------------------

@pytest.mark.parametrize("scene,scheme,ranks", [("blastwave", "individual", 1), ("sod", "classic", 2),
                                                pytest.param("vacuum", "individual", 3, marks=SLOW)])
def test_initial_ids_in_position_order(tmp_path, scene, scheme, ranks):
    """Step 0: the ids are 0 .. N-1 in the file (rank by rank, in each rank's order of cells and
    positions), so the id order is the position order, strictly; vacuum cells have no particles
    and use no id."""
    _, out = run_and_load(["-pic_scene", scene, "-pic_scheme", scheme, "-pic_da_grid_x", 40, "-pic_ppc", 5,
                           "-pic_ts_max_steps", 0] + IDS, tmp_path, ranks=ranks)
    p = out.particles
    assert p["id"].dtype == np.uint64
    assert np.array_equal(p["id"], np.arange(p["x"].size, dtype=np.uint64))
    assert np.all(np.diff(p["x"]) > 0)
    assert p["x"].size == (100 if scene == "vacuum" else 200)  # the vacuum's right half is empty


# --- migration and sort carry the ids; the rank count does not change them ---------------------

@pytest.fixture(scope="module")
def blast_runs(tmp_path_factory):
    """The blast wave with ids on 1, 2 and 3 ranks, and its step 0: {ranks or 0: Output}."""
    d = tmp_path_factory.mktemp("blast")
    runs = {0: run_and_load(BLAST + IDS + ["-pic_ts_max_steps", 0], d, name="t0.h5")[1]}
    for r in (1, 2, 3):
        runs[r] = run_and_load(BLAST + IDS, d, name="r%d.h5" % r, ranks=r)[1]
    return runs


@pytest.mark.slow  # with blast_runs (1, 2 and 3 ranks); quick on 2 ranks: test_initial_ids_in_position_order
def test_ids_follow_particles_through_migration(blast_runs):
    """At the end, the id order is still the position order (the 1D move keeps the order; a
    migration or a sort that lost the ids would scramble them), and particles did change ranks:
    some ended in another third of the domain (the 3-rank start) than they began."""
    x0 = by_id(blast_runs[0].particles)["x"]
    for r in (1, 2, 3):
        assert_id_order_is_position_order(blast_runs[r].particles)
        x = by_id(blast_runs[r].particles)["x"]
        assert x.size == x0.size
        assert np.any(np.floor(3 * x0) != np.floor(3 * x)), "no particle moved to another rank's third"


@pytest.mark.slow
def test_ranks_agree_by_id(blast_runs):
    """1, 2 and 3 ranks: the same ids, and the same state of each id to round-off (the masses,
    never summed, exactly)."""
    for r in (2, 3):
        assert_same_particles(blast_runs[r].particles, blast_runs[1].particles, "%d ranks against 1" % r)
        assert np.array_equal(by_id(blast_runs[r].particles)["m"], by_id(blast_runs[1].particles)["m"])


# --- splits and merges -------------------------------------------------------------------------

STRETCHED = BLAST + ["-pic_grid", "stretched", "-pic_grid_stretch", 1.02]


@pytest.mark.slow
def test_split_ids(tmp_path):
    """Splitting only (-pic_ppc_min 8 of 10: every split halves): the ids are exactly 0 .. N-1,
    N minus the initial count is the splits reported, and each initial particle still has its id
    with a power-of-two fraction of its own initial mass (the stretched grid gives every cell
    another mass, so an id moved to another particle would show)."""
    _, out0 = run_and_load(STRETCHED + IDS + ["-pic_ts_max_steps", 0], tmp_path, name="t0.h5")
    s, out = run_and_load(STRETCHED + IDS + ["-pic_ppc_min", 8], tmp_path)
    n0, p = out0.particles["x"].size, by_id(out.particles)
    assert s["splits"] > 0 and s["merges"] == 0
    assert np.array_equal(p["id"], np.arange(p["id"].size, dtype=np.uint64))
    assert p["id"].size - n0 == s["splits"]
    ratio = out0.particles["m"] / p["m"][:n0]
    assert np.unique(out0.particles["m"]).size > 10  # the test needs different initial masses
    assert np.all(ratio >= 1) and np.array_equal(2.0 ** np.round(np.log2(ratio)), ratio), "not a power-of-two share"


@pytest.mark.slow
def test_split_merge_ranks_agree(tmp_path):
    """Splitting and merging (-pic_ppc_min 6, -pic_ppc_max 14): unique ids, the same on 1 and 2
    ranks with the same states; the total mass of the particles the same."""
    args = STRETCHED + IDS + ["-pic_ppc_min", 6, "-pic_ppc_max", 14]
    s1, o1 = run_and_load(args, tmp_path, name="r1.h5")
    s2, o2 = run_and_load(args, tmp_path, name="r2.h5", ranks=2)
    assert s1["splits"] > 0 and s1["merges"] > 0
    assert (s1["splits"], s1["merges"]) == (s2["splits"], s2["merges"])
    assert_same_particles(o2.particles, o1.particles, "2 ranks against 1")
    assert o1.particles["id"].max() >= 600  # new ids were made
    assert math.fsum(o1.particles["m"]) == math.fsum(o2.particles["m"])


# --- the inflow ends ---------------------------------------------------------------------------

def stream(u, t=0.3):
    """A uniform stream through an inflow end and out of an outflow end (tests/test_boundaries.py)."""
    w = "1,%g,1" % u
    side, other = ("left", "right") if u > 0 else ("right", "left")
    return ["-pic_scene", "riemann", "-pic_riemann_left", w, "-pic_riemann_right", w, "-pic_bc_" + side, "inflow",
            "-pic_inflow_" + side, w, "-pic_bc_" + other, "outflow", "-pic_ts_max_time", t, "-pic_da_grid_x", 40,
            "-pic_ppc", 5]


@pytest.mark.parametrize("u", [pytest.param(1.0, marks=SLOW), pytest.param(-1.0, marks=SLOW)], ids=["left", "right"])
def test_inflow_ids(tmp_path, u):
    """The particles that entered have the ids of their end's space, 0, 1, 2, ... in the order
    they entered (the latest nearest the end), those of the start keep theirs (the ones that left
    through the other end are gone); 1 and 2 ranks agree."""
    s1, o1 = run_and_load(stream(u) + IDS, tmp_path, name="r1.h5")
    s2, o2 = run_and_load(stream(u) + IDS, tmp_path, name="r2.h5", ranks=2)
    p = by_id(o1.particles)
    base = LEFT if u > 0 else RIGHT
    new = p["id"][p["id"] >= LEFT]
    assert new.size > 50  # 0.3 of the domain's 200 particles
    assert np.array_equal(new, base + np.arange(new.size, dtype=np.uint64))
    # the start's 200 particles: those nearest the outflow end (the highest ids at the right end,
    # the lowest at the left) have left
    old = p["id"][p["id"] < LEFT]
    assert 0 < old.size < 200
    assert np.array_equal(old, np.arange(old.size, dtype=np.uint64) + np.uint64(0 if u > 0 else 200 - old.size))
    assert_id_order_is_position_order(o1.particles)
    assert_same_particles(o2.particles, o1.particles, "2 ranks against 1")


# --- checkpoints and restarts -----------------------------------------------------------------

RESTART_CASES = {
    # adaptive grid, splitting and merging; regrids every 7 steps
    "adaptive-resample": ["-pic_scene", "blastwave", "-pic_grid", "adaptive", "-pic_grid_interval", 7, "-pic_ppc_min", 6,
                          "-pic_ppc_max", 24, "-pic_da_grid_x", 60, "-pic_ppc", 10],
    # the left end's inflow counter (rank 0 on every rank count)
    "toro1-inflow": ["-pic_scene", "toro1", "-pic_da_grid_x", 40, "-pic_ppc", 10],
    # the right end's inflow counter, kept by the last rank: another rank after the restart
    "stream-right": stream(-1.0),
}


def datasets(path):
    with h5py.File(str(path), "r") as f:
        out = {}
        f.visititems(lambda n, o: out.__setitem__(n, o[...]) if isinstance(o, h5py.Dataset) else None)
    return out


@pytest.mark.parametrize("case", [pytest.param(c, marks=SLOW) for c in RESTART_CASES])  # three restarts of a 2-rank run
def test_restart_continues_ids(tmp_path, case):
    """A run on 2 ranks stopped at a checkpoint (step 30) and restarted: on 2 ranks its final
    output is the uninterrupted run's bit for bit (the ids too); on 1 and 3 ranks the same ids
    with the same states to round-off."""
    args = RESTART_CASES[case] + IDS
    _, full = run_and_load(args, tmp_path, name="full.h5", ranks=2)
    ck = tmp_path / "ck.h5"
    run(args + ["-pic_checkpoint_interval", 30, "-pic_checkpoint_file", ck, "-pic_ts_max_steps", 30], ranks=2, cwd=tmp_path)
    with h5py.File(str(ck), "r") as f:
        assert f["particles/id"].dtype == np.float64 and "particle_id_counters" in f["checkpoint"]
    for r in (2, 1, 3) if case == "adaptive-resample" else (1, 3):
        out = tmp_path / ("rest%d.h5" % r)
        run(["-pic_restart", ck, "-pic_ts_max_steps", 100000, "-pic_output", out, "-pic_checkpoint_file",
             tmp_path / ("ck%d.h5" % r)], ranks=r, cwd=tmp_path)
        if r == 2:
            a, b = datasets(out), datasets(tmp_path / "full.h5")
            assert sorted(a) == sorted(b)
            for k in b:
                assert a[k].dtype == b[k].dtype and a[k].tobytes() == b[k].tobytes(), k
        else:
            assert_same_particles(load(out).particles, full.particles, "restarted on %d ranks" % r)


@pytest.fixture(scope="module")
def plain_checkpoint(tmp_path_factory):
    """A checkpoint (step 30 of the adaptive, resampling blast wave on 2 ranks) written without ids."""
    d = tmp_path_factory.mktemp("plain")
    run(RESTART_CASES["adaptive-resample"] + ["-pic_checkpoint_interval", 30, "-pic_checkpoint_file", d / "ck.h5",
                                               "-pic_ts_max_steps", 30], ranks=2, cwd=d)
    return d / "ck.h5"


@pytest.mark.slow
def test_restart_without_ids_in_checkpoint(tmp_path, plain_checkpoint):
    """Without the option the checkpoint has no ids, and a restart with it numbers the particles
    afresh in the order of position (saying so with -info) while the run continues as without it:
    the grid of both restarts the same bit for bit."""
    with h5py.File(str(plain_checkpoint), "r") as f:
        assert "id" not in f["particles"] and "particle_id_counters" not in f["checkpoint"]
    base = ["-pic_restart", plain_checkpoint, "-pic_checkpoint_file", tmp_path / "ck2.h5"]
    # no step after the restart: the checkpoint's particles with their fresh ids
    res = run(base + IDS + ["-pic_ts_max_steps", 30, "-pic_output", tmp_path / "now.h5", "-info"], ranks=3, cwd=tmp_path)
    assert "checkpoint has no particle ids" in res.stdout + res.stderr
    p = by_id(load(tmp_path / "now.h5").particles)
    assert np.array_equal(p["id"], np.arange(p["id"].size, dtype=np.uint64))
    assert np.all(np.diff(p["x"]) >= 0)
    # 10 steps more (a resample at step 35 among them): as the run without ids
    run(base + IDS + ["-pic_ts_max_steps", 40, "-pic_output", tmp_path / "ids.h5"], cwd=tmp_path)
    run(base + ["-pic_ts_max_steps", 40, "-pic_output", tmp_path / "plain.h5"], cwd=tmp_path)
    a, b = load(tmp_path / "ids.h5"), load(tmp_path / "plain.h5")
    assert "id" in a.particles and "id" not in b.particles
    for k in b.grid:
        assert np.array_equal(a.grid[k], b.grid[k]), k
    for k in b.particles:
        assert np.array_equal(a.particles[k], b.particles[k]), k
    by_id(a.particles)  # unique


def _damaged_ids(change, fix_checksum):
    def make(ck, d):
        p = d / "ck.h5"
        shutil.copyfile(ck, p)
        with h5py.File(str(p), "r+") as f:
            ds = f["particles/id"]
            v = ds[...]
            change(v)
            ds[...] = v
            if fix_checksum:
                ds.attrs["checksum"] = np.bytes_(_checksum(v, "/particles/id"))
        return p
    return make


def _dup(v):
    v[3] = v[4]


def _half(v):
    v[3] += 0.5


def _beyond(v):
    v[3] = 2.0 ** 53


def _unissued(v):
    v[3] = 2.0 ** 50  # a main id past the counter: never given


@pytest.fixture(scope="module")
def id_checkpoint(tmp_path_factory):
    d = tmp_path_factory.mktemp("idck")
    run(RESTART_CASES["toro1-inflow"] + IDS + ["-pic_checkpoint_interval", 30, "-pic_checkpoint_file", d / "ck.h5",
                                                "-pic_ts_max_steps", 30], cwd=d)
    return d / "ck.h5"


@pytest.mark.parametrize("make,fragment", [
    pytest.param(_damaged_ids(_dup, True), "appears more than once", marks=SLOW),
    pytest.param(_damaged_ids(_half, False), "is not a whole number", marks=SLOW),
    pytest.param(_damaged_ids(_beyond, False), "out of range", marks=SLOW),
    pytest.param(_damaged_ids(_unissued, True), "not below its space's counter", marks=SLOW),
], ids=["duplicate", "not-whole", "beyond-2^53", "never-given"])
def test_damaged_ids_refused(tmp_path, id_checkpoint, make, fragment):
    """A checkpoint whose ids are damaged (with a matching checksum where the checksum alone
    would tell) is refused before anything is loaded, naming the dataset; without the option the
    ids are not read, and the same file restarts."""
    p = make(id_checkpoint, tmp_path)
    res = run(["-pic_restart", p, "-pic_output", tmp_path / "o.h5", "-pic_checkpoint_file", tmp_path / "c.h5"] + IDS,
              cwd=tmp_path, check=False)
    assert res.returncode != 0 and fragment in res.stdout + res.stderr, res.stdout + res.stderr
    assert "/particles/id" in res.stdout + res.stderr
    assert not (tmp_path / "o.h5").exists()
    run(["-pic_restart", p, "-pic_particle_ids", "0", "-pic_output", tmp_path / "o.h5", "-pic_checkpoint_file",
         tmp_path / "c.h5"], cwd=tmp_path)
    assert "id" not in load(tmp_path / "o.h5").particles


# --- the series --------------------------------------------------------------------------------

@pytest.mark.parametrize("ranks", [1, pytest.param(2, marks=SLOW)])
def test_series_ids_move_continuously(tmp_path, ranks):
    """The series' id record: the particles followed by id from one iteration to the next move
    at most max |u| (t2 - t1) (times 1.5: the face velocities are averages of the cells'), the
    ids are those of the final output, the XDMF file names them as unsigned 8-byte integers, and
    the openPMD validator finds no error and no warning (particlePatches written)."""
    from picgas.io import read_series
    ser, out = tmp_path / "s.h5", tmp_path / "o.h5"
    run(BLAST + IDS + ["-pic_output_series", ser, "-pic_output_interval", 10, "-pic_output", out], ranks=ranks, cwd=tmp_path)
    s = read_series(ser)
    prev = None
    for step in s.steps:
        it = s.iteration(step)
        assert_id_order_is_position_order(it.particles)
        p = by_id(it.particles)
        if prev is not None:
            assert np.array_equal(p["id"], prev[0]["id"])
            umax = max(np.abs(p["u"]).max(), np.abs(prev[0]["u"]).max())
            dx = np.abs(p["x"] - prev[0]["x"]).max()
            assert 0 < dx <= 1.5 * umax * (it.time - prev[1]), (step, dx, umax * (it.time - prev[1]))
        prev = (p, it.time)
    assert np.array_equal(prev[0]["id"], by_id(load(out).particles)["id"])
    text = (tmp_path / "s.xdmf").read_text()
    assert text.count('NumberType="UInt" Precision="8"') == len(s.steps)
    with h5py.File(str(ser), "r") as f:
        pp = f["data"][str(s.steps[-1])]["particles/gas/particlePatches"]
        n = pp["numParticles"][...]
        assert pp["numParticles"].dtype == np.uint64 and n.size == ranks and n.sum() == prev[0]["id"].size
        assert np.array_equal(pp["numParticlesOffset"][...], np.concatenate([[0], np.cumsum(n)[:-1]]))
        x = f["data"][str(s.steps[-1])]["particles/gas/position/x"][...]
        lo, ext = pp["offset/x"][...], pp["extent/x"][...]
        for r in range(ranks):  # each patch holds its particles
            xr = x[int(pp["numParticlesOffset"][r]):][:int(n[r])]
            assert np.all(xr >= lo[r]) and np.all(xr < lo[r] + ext[r])
        assert lo[0] == 0.0 and lo[-1] + ext[-1] >= 1.0
    need_tool(VALIDATOR, "openPMD validator", "it")
    v = subprocess.run([str(VALIDATOR), "-i", str(ser)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert v.returncode == 0 and "Result: 0 Errors and 0 Warnings" in v.stdout, v.stdout


# --- options and layout ------------------------------------------------------------------------

def test_lagrange_refuses_ids(tmp_path):
    """A scheme without particles: a clear error, non-zero exit, no output."""
    res = run(["-pic_scene", "sod", "-pic_scheme", "lagrange", "-pic_da_grid_x", 20, "-pic_output", tmp_path / "o.h5"] + IDS,
              cwd=tmp_path, check=False)
    assert res.returncode != 0
    assert "-pic_particle_ids" in res.stderr and "scheme 'lagrange' has no particles" in res.stderr, res.stderr
    assert not (tmp_path / "o.h5").exists()


def test_bad_value_named(tmp_path):
    res = run(BLAST + ["-pic_particle_ids", "maybe"], cwd=tmp_path, check=False)
    assert res.returncode != 0 and "-pic_particle_ids maybe" in res.stderr, res.stderr


def test_no_ids_without_the_option(tmp_path):
    """Without the option: /particles has x m u e rho only, the checkpoint no id datasets, the
    series no id record (the layouts of before)."""
    ser, ck = tmp_path / "s.h5", tmp_path / "ck.h5"
    _, out = run_and_load(BLAST + ["-pic_output_series", ser, "-pic_checkpoint_interval", 20, "-pic_checkpoint_file", ck,
                                   "-pic_ts_max_steps", 20], tmp_path)
    assert sorted(out.particles) == ["e", "m", "rho", "u", "x"]
    with h5py.File(str(ck), "r") as f:
        assert sorted(f["particles"]) == ["e", "m", "rho", "u", "x"]
        assert sorted(f["checkpoint"]) == ["acc", "cell_starts", "emin", "faces", "particle_counts"]
    with h5py.File(str(ser), "r") as f:
        assert all("id" not in f["data"][k]["particles/gas"] for k in f["data"])
