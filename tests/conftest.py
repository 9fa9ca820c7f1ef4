"""Shared helpers of the picgas test suite.

Every test runs the real program (build/bin/picgas) on a small problem and checks its summary line,
its HDF5 output or its error message. The helpers are plain functions, importable from the test
modules (``from conftest import run, load``), plus a few fixtures.

  run(args, ranks=1, cwd=None, check=True)  -> Result(returncode, stdout, stderr, summary)
  load(h5file)                               -> Output(grid, particles, attrs)
  RiemannSolution(L, R, x0, gamma), exact_for(scene): an exact Riemann solver written here,
      independently of src/riemann.c, to check the program's l1_rho and fronts.
  ranks_agree(args, tmpdir, ranks=(1, 2, 3), rtol=...)  -> {ranks: (summary, Output)}: the same
      options on each rank count, asserted to agree (runs_on_ranks + assert_runs_agree; the
      latter also compares any runs that must give the same result, e.g. with and without the
      load balancer).

Tests that take more than about a second are marked slow (@pytest.mark.slow, registered in
pytest.ini), and so are the rows of a table but one or two representative ones (slow_except;
slow_except_ids for tables whose rows start with their id): python3 -m pytest -m "not slow" -n 2
tests/ is the quick subset to run while editing (under a minute on 2 cores), every file with some
quick tests of its area; without -m (and in ctest) everything runs.

Only /usr/bin/python3 (Debian's, with h5py and petsc4py) runs this suite.
"""
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections import namedtuple
from pathlib import Path

import numpy as np
import pytest

# Open MPI's start-up, for the test runs only (every picgas process here and the petsc4py of this
# process inherit it; a value set in the environment wins): no probing for network transports
# (the UCX pml and the tcp btl: ranks of a test share one machine). A run's start-up falls from
# about 0.43 s to 0.18 s (one rank) and from 0.59 s to 0.39 s (mpirun, two ranks); the suite starts
# a few thousand runs. The results do not depend on it (the collectives' algorithms are chosen by
# message size and rank count, not by the transport). Not ess_singleton_isolated (one rank without
# an orted, 0.06 s): such processes share one session directory in /tmp, and two of them starting
# at once fail in orte_init ("A call to mkdir was unable to create the desired directory").
for _k, _v in (("OMPI_MCA_pml", "ob1"), ("OMPI_MCA_btl", "self,vader")):
    os.environ.setdefault(_k, _v)

SOURCE_DIR = Path(os.environ.get("PICGAS_SOURCE_DIR", Path(__file__).resolve().parent.parent))
BUILD_DIR = Path(os.environ.get("PICGAS_BUILD_DIR", SOURCE_DIR / "build"))
# the picgas Python package of this source tree (python/picgas): the readers and the exact solutions
sys.path.insert(0, str(SOURCE_DIR / "python"))
# The exact Riemann solver (independent of src/riemann.c) and the Riemann-type scenes' states are the picgas Python package's
# (python/picgas/exact.py); its readers load the outputs.
from picgas.exact import SCENES, RiemannSolution, _f_and_df, riemann_star  # noqa: E402,F401
from picgas.io import decode, read_output  # noqa: E402
BINARY = BUILD_DIR / "bin" / "picgas"

# one run of the small problems used here takes well under a second; the limit only catches hangs
# (e.g. an error raised on some ranks only that leaves the others waiting in a collective call)
DEFAULT_TIMEOUT = 120

MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}

Result = namedtuple("Result", "returncode stdout stderr summary")
Output = namedtuple("Output", "grid particles attrs")

GRID_FIELDS = ("x", "rho", "u", "e", "p")
PARTICLE_FIELDS = ("x", "m", "u", "e")  # plus "rho" for the individual scheme


def _convert(value):
    for conv in (int, float):
        try:
            return conv(value)
        except ValueError:
            pass
    return value


def parse_summary(stdout):
    """The dict of key=value tokens of the single line starting with "picgas:" that has them.

    Raises AssertionError unless there is exactly one such line."""
    lines = [ln for ln in stdout.splitlines() if ln.startswith("picgas:") and "=" in ln]
    assert len(lines) == 1, "expected exactly one 'picgas:' summary line, got %d:\n%s" % (len(lines), stdout)
    summary = {}
    for tok in lines[0].split()[1:]:
        key, sep, value = tok.partition("=")
        assert sep, "token %r of the summary line is not key=value" % tok
        summary[key] = _convert(value)
    return summary


def command(args, ranks=1, binary=None):
    """The argv that runs picgas (or another program of the build, binary) with the given
    options on the given number of MPI ranks."""
    args = [str(a) for a in args]
    binary = str(binary or BINARY)
    if ranks == 1:
        return [binary] + args
    mpirun = shutil.which("mpirun") or "mpirun"
    return [mpirun, "--oversubscribe", "-n", str(ranks), binary] + args


# PICGAS_VALGRIND=1 runs every picgas process under valgrind's memcheck (with Open MPI's
# suppressions and tests/valgrind.supp) and fails the test on any error valgrind reports.
VALGRIND = bool(os.environ.get("PICGAS_VALGRIND"))
VALGRIND_SUPP = "/usr/share/openmpi/openmpi-valgrind.supp"
if VALGRIND:
    DEFAULT_TIMEOUT = 600


def _valgrind_command(cmd, ranks, logdir):
    """cmd with valgrind put before the program (after mpirun's own arguments)."""
    vg = ["valgrind", "--tool=memcheck", "--log-file=%s/vg.%%p.log" % logdir, "--num-callers=20"]
    for supp in (VALGRIND_SUPP, str(Path(__file__).resolve().parent / "valgrind.supp")):
        if os.path.exists(supp):
            vg.append("--suppressions=" + supp)
    i = 0 if ranks == 1 else 4  # [mpirun, --oversubscribe, -n, N, program, ...]
    return cmd[:i] + vg + cmd[i:]


def check_valgrind_logs(logdir, cmd, ranks):
    """Fails the test if a valgrind log of the run reports an error, or if fewer than one complete
    log per rank was written. (Open MPI forks a helper that execs another program: its log ends
    at the exec, with no summary, and is not counted.)"""
    complete = 0
    for log in sorted(Path(logdir).glob("vg.*.log")):
        text = log.read_text(errors="replace")
        m = re.search(r"ERROR SUMMARY: (\d+) errors", text)
        if m is None:
            continue
        complete += 1
        if int(m.group(1)) != 0:
            pytest.fail("valgrind reports errors in %s:\n%s" % (" ".join(cmd), text[-8000:]))
    assert complete >= ranks, "valgrind wrote %d complete logs for %d ranks: %s" % (complete, ranks, " ".join(cmd))
    shutil.rmtree(logdir, ignore_errors=True)


# PICGAS_SANITIZER=1 (with PICGAS_BUILD_DIR a -DPICGAS_SANITIZE=ON build): AddressSanitizer and
# UndefinedBehaviorSanitizer write their reports into a directory per run, and any report fails
# the test (leak reports are off: Open MPI and PETSc keep memory to the end on purpose).
SANITIZER = bool(os.environ.get("PICGAS_SANITIZER"))


def sanitizer_env(env, logdir):
    env["ASAN_OPTIONS"] = "detect_leaks=0:abort_on_error=0:log_path=%s/asan" % logdir
    env["UBSAN_OPTIONS"] = "print_stacktrace=1:halt_on_error=1:log_path=%s/ubsan" % logdir
    return env


def check_sanitizer_logs(logdir, cmd):
    reports = sorted(Path(logdir).iterdir())
    if reports:
        pytest.fail("sanitizer reports for %s:\n%s" % (" ".join(cmd), "\n".join(
            r.read_text(errors="replace")[-6000:] for r in reports)))
    shutil.rmtree(logdir, ignore_errors=True)


def run(args, ranks=1, cwd=None, check=True, timeout=DEFAULT_TIMEOUT, binary=None):
    """Runs picgas and returns Result(returncode, stdout, stderr, summary).

    summary is the parsed summary line (dict; values converted to int/float where possible), or
    None when the run failed or check is False and there is no summary line. With check=True a
    non-zero exit fails the test with the run's output. A run exceeding timeout fails the test."""
    binary = Path(binary or BINARY)
    assert binary.exists(), "program not found at %s (set PICGAS_BUILD_DIR)" % binary
    env = dict(os.environ)
    env.update(MPI_ENV)
    cmd = command(args, ranks, binary)
    logdir = None
    if VALGRIND:
        logdir = tempfile.mkdtemp(prefix="picgas-valgrind-")
        cmd = _valgrind_command(cmd, ranks, logdir)
        timeout = max(timeout, 600)
    elif SANITIZER:
        logdir = tempfile.mkdtemp(prefix="picgas-sanitizer-")
        sanitizer_env(env, logdir)
    try:
        p = subprocess.run(cmd, cwd=str(cwd) if cwd else None, env=env, stdin=subprocess.DEVNULL,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        pytest.fail("picgas did not finish within %ss: %s\nstdout: %s\nstderr: %s"
                    % (timeout, " ".join(cmd), exc.stdout, exc.stderr))
    if logdir and VALGRIND:
        check_valgrind_logs(logdir, cmd, ranks)
    elif logdir:
        check_sanitizer_logs(logdir, cmd)
    if check:
        assert p.returncode == 0, "picgas failed (%d): %s\nstdout:\n%s\nstderr:\n%s" % (
            p.returncode, " ".join(cmd), p.stdout, p.stderr)
        summary = parse_summary(p.stdout)
    else:
        lines = [ln for ln in p.stdout.splitlines() if ln.startswith("picgas:") and "=" in ln]
        summary = parse_summary(p.stdout) if (p.returncode == 0 and lines) else None
    return Result(p.returncode, p.stdout, p.stderr, summary)


_decode = decode  # picgas.io's


def load(h5file):
    """Output(grid, particles, attrs) of a picgas HDF5 file: dicts of numpy arrays (every dataset of
    /grid and /particles) and the root attributes (strings decoded, numpy scalars as Python), read
    by the picgas package (picgas.io.read_output)."""
    o = read_output(h5file)
    return Output(o.grid, o.particles, o.attrs)


def run_and_load(args, tmpdir, name="out.h5", ranks=1, binary=None):
    """Runs picgas with -pic_output tmpdir/name; returns (summary, Output)."""
    out = Path(tmpdir) / name
    res = run(list(args) + ["-pic_output", out], ranks=ranks, cwd=tmpdir, binary=binary)
    assert out.exists(), "no output file %s" % out
    left = list(Path(tmpdir).glob(name + ".*.tmp"))  # the output's temporaries (src/fileio.c)
    assert not left, "temporary file left behind: %s" % left
    return res.summary, load(out)


def need_tool(path, name, what):
    """A test tool (not a dependency of picgas) the test needs: in CI its absence fails the test,
    elsewhere it skips it, saying where the tool was looked for."""
    if Path(path).exists():
        return
    msg = "%s not found at %s: bash scripts/bootstrap.sh test installs %s" % (name, path, what)
    if os.environ.get("CI", "") not in ("", "0", "false"):
        pytest.fail(msg)
    pytest.skip(msg)


# The run that test_checkpoint.py and test_signals.py stop from outside (a signal, SIGKILL): a blast
# wave of about 510 steps that prints each step (-pic_ts_monitor), slowed by the hidden
# -pic_test_sleep of SLOW_STEPS (12 ms after each step, not restored on a restart) so that it still
# runs when it is stopped, whatever the machine's speed. The tests stop it early (after step 50 or
# 60): the monitor lines reach the test through mpirun's forwarding, which lags on a loaded
# machine; with 3 ms a step and a signal after step 200, one run in seven under load got it after
# its last step, while writing the output.
STOPPABLE_RUN = ["-pic_scene", "blastwave", "-pic_da_grid_x", 100, "-pic_ppc", 20, "-pic_ts_monitor"]
SLOW_STEPS = ["-pic_test_sleep", 0.012]


def start(args, ranks, cwd):
    """Starts picgas in the background (stdout and stderr piped, text; a session of its own;
    under the sanitizers' logging, as run() does); finished(p) checks the logs after it ended."""
    env = dict(os.environ)
    env.update(MPI_ENV)
    logdir = None
    if SANITIZER:
        logdir = tempfile.mkdtemp(prefix="picgas-sanitizer-")
        sanitizer_env(env, logdir)
    p = subprocess.Popen(command(args, ranks), cwd=str(cwd), env=env, stdin=subprocess.DEVNULL,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    p.logdir = logdir
    return p


def finished(p):
    """After p (of start()) has ended: no sanitizer reports."""
    if p.logdir:
        check_sanitizer_logs(p.logdir, p.args)


def rank_pids(mpirun_pid):
    """{rank: pid} of the picgas processes started by mpirun (from /proc: parent and environment),
    to signal or kill one rank of a run."""
    found = {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
            ppid = int(stat[stat.rindex(")") + 2:].split()[1])
            if ppid != mpirun_pid:
                continue
            env = (d / "environ").read_bytes().split(b"\0")
        except (OSError, ValueError):
            continue
        for e in env:
            if e.startswith(b"OMPI_COMM_WORLD_RANK="):
                found[int(e.split(b"=")[1])] = int(d.name)
    return found


def rel_change(final, initial):
    return abs(final - initial) / abs(initial)


def total_variation(values):
    return float(np.sum(np.abs(np.diff(values))))



SOD = dict(L=(1.0, 0.0, 1.0), R=(0.125, 0.0, 0.1), x0=0.5, g=1.4, t=0.2)
VACUUM = dict(L=(1.0, 0.0, 1.0), R=(0.0, 0.0, 0.0), x0=0.5, g=1.4, t=0.05)


def exact_for(scene):
    d = {"sod": SOD, "vacuum": VACUUM}[scene]
    return RiemannSolution(d["L"], d["R"], d["x0"], d["g"]), d["t"]


def l1_density_error(out, scene):
    """sum_i |rho_i - exact cell average_i| h from an HDF5 output, computed here in Python."""
    sol, _ = exact_for(scene)
    rho = out.grid["rho"]
    n = rho.size
    exact = sol.cell_average_density(0.0, 1.0, n, out.attrs["time"])
    return float(np.sum(np.abs(rho - exact)) / n)


def assert_finite_fields(out):
    for k, v in list(out.grid.items()) + list(out.particles.items()):
        assert np.all(np.isfinite(v)), "non-finite values in %s" % k


# the marker of the tests left out of the quick subset (see the module docstring)
SLOW = pytest.mark.slow


def slow_except(rows, *quick, unpack=False):
    """The rows of a parametrize table, or a fixture's params, each marked slow but those equal to
    one of quick (the area's sanity case in the quick subset). unpack=True for the tuple rows of a
    table with several argument names."""
    unknown = [q for q in quick if q not in rows]
    assert not unknown, "quick rows %s are not in the table" % unknown
    return [row if row in quick else pytest.param(*(row if unpack else (row,)), marks=SLOW) for row in rows]


def slow_except_ids(table, *quick, keep_id=False):
    """The rows of a table whose rows start with their id (also pytest.param rows), as parametrize
    params with that id, each marked slow but those whose id is in quick. keep_id=True: the id
    stays the first argument (the test takes it too). Replaces [c[1:] for c in T], ids=[...]."""
    rows = [(c.values, list(c.marks)) if hasattr(c, "values") else (tuple(c), []) for c in table]
    ids = [v[0] for v, _ in rows]
    unknown = [q for q in quick if q not in ids]
    assert not unknown, "quick rows %s are not in the table" % unknown
    return [pytest.param(*(v if keep_id else v[1:]), id=v[0], marks=marks + ([] if v[0] in quick else [SLOW]))
            for v, marks in rows]


def pytest_collection_modifyitems(config, items):
    if VALGRIND:
        skip = pytest.mark.skip(reason="not run under valgrind (PICGAS_VALGRIND)")
        for item in items:
            if "no_valgrind" in item.keywords:
                item.add_marker(skip)


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_make_scheduler(config, log):
    """With pytest-xdist (-n 2) a file's tests go to one worker together (--dist loadfile), so
    that its module-scope fixtures (the runs its tests share) run once, not once per worker. Any
    --dist other than the default load is kept."""
    if config.getoption("dist") != "load":
        return None
    from xdist.scheduler import LoadFileScheduling
    return LoadFileScheduling(config, log)


@pytest.fixture(scope="session", autouse=True)
def _binary_exists():
    assert BINARY.exists(), "picgas binary not found at %s (build it, or set PICGAS_BUILD_DIR)" % BINARY


# ---------------------------------------------------------------------------------------------
# Helpers of the issue-3 tests (scenes, open ends, references): the Riemann-type scenes' states
# as their src/scenes/*.c comments give them, physical admissibility, boundary balance, fronts.
# ---------------------------------------------------------------------------------------------

EXAMPLES_DIR = SOURCE_DIR / "examples"

# scene: (left state, right state, x0, gamma, (xmin, xmax), final time), each state (rho, u, p)
RIEMANN_SCENES = SCENES


def riemann_solution(name):
    """(RiemannSolution, (xmin, xmax), final time) of a RIEMANN_SCENES entry."""
    L, R, x0, g, dom, t = RIEMANN_SCENES[name]
    return RiemannSolution(L, R, x0, g), dom, t


def l1_python(out, sol, dom):
    """sum_i |rho_i - exact cell average_i| h of an output on the domain dom, computed here."""
    rho = out.grid["rho"]
    exact = sol.cell_average_density(dom[0], dom[1], rho.size, out.attrs["time"])
    return float(np.sum(np.abs(rho - exact)) * (dom[1] - dom[0]) / rho.size)


def assert_physical(out):
    """No NaN or Inf anywhere; density, specific internal energy and pressure >= 0 on the grid;
    particle masses > 0, particle energies >= 0, individual densities > 0 (where written)."""
    assert_finite_fields(out)
    for k in ("rho", "e", "p"):
        v = out.grid[k]
        assert np.all(v >= 0), "negative /grid/%s: min %g in cell %d" % (k, v.min(), int(np.argmin(v)))
    p = out.particles
    assert p["m"].size > 0 and np.all(p["m"] > 0), "particle masses must be > 0"
    assert np.all(p["e"] >= 0), "negative particle energy: min %g" % p["e"].min()
    if "rho" in p:
        assert np.all(p["rho"] > 0), "particle density <= 0: min %g" % p["rho"].min()


def balance_residuals(attrs):
    """(mass, energy) balance residuals from the HDF5 attributes: (final - initial - in)/initial."""
    return ((attrs["mass_final"] - attrs["mass_initial"] - attrs["mass_in"]) / attrs["mass_initial"],
            (attrs["energy_final"] - attrs["energy_initial"] - attrs["energy_in"]) / attrs["energy_initial"])


def front(x, q, level):
    """The right-most position where q crosses level from above (linear interpolation between
    the two cells around the crossing; the last cell centre if q > level there)."""
    above = np.nonzero(q > level)[0]
    assert above.size, "nothing above %g" % level
    i = above.max()
    if i == q.size - 1:
        return float(x[-1])
    return float(x[i] + (level - q[i]) / (q[i + 1] - q[i]) * (x[i + 1] - x[i]))


def relmax(a, b):
    """max |a - b| relative to max |b| (absolute where b is all zero)."""
    scale = np.max(np.abs(b))
    d = np.max(np.abs(a - b))
    return float(d / scale) if scale > 0 else float(d)


# ---------------------------------------------------------------------------------------------
# "1 vs N ranks agree": the same options on several rank counts give the same result to round-off
# (the grid fields are written in global cell order; the particles rank by rank, so they are
# compared as totals, as sorted multisets or as states sorted by position).
#
#   runs_on_ranks(args, tmpdir, ranks=(1, 2, 3))   -> {ranks: (summary, Output)}
#   assert_runs_agree(runs, rtol, ...)             compares every run with the reference run
#   ranks_agree(args, tmpdir, ranks, rtol, ...)    both: run, compare, return the runs
# ---------------------------------------------------------------------------------------------

# summary keys that depend on the rank count or on the machine: never compared between runs
RUN_DEPENDENT_SUMMARY = frozenset({"ranks", "wall", "particle_steps_per_s", "peak_rss_mb", "imbalance",
                                   "repartitions", "sorts"})
# root attributes that name the run rather than its result
RUN_DEPENDENT_ATTRS = frozenset({"ranks", "wall_time", "run_id", "options"})
# summary reals and the significant digits they are printed with (src/pic.c, PICSummary): two runs
# that agree to round-off may still print a different last digit
SUMMARY_DIGITS = {"l1_rho": 7, "l1_u": 7, "l1_p": 7, "l1_e": 7, "mass_in": 7, "energy_in": 7,
                  "mass_rel_change": 4, "energy_rel_change": 4}
# conservation residuals, already relative to the initial totals: compared as absolute numbers
RESIDUALS = frozenset({"mass_rel_change", "energy_rel_change"})
# the same in every run, to the last bit: the time step is a global minimum, the final time is
# hit exactly, counts are counts
EXACT_REALS = frozenset({"time"})
PARTICLE_CHECKS = frozenset({"sorted", "by_x"})


def runs_on_ranks(args, tmpdir, ranks=(1, 2, 3), binary=None, prefix=""):
    """{r: (summary, Output)} of the same options run on each rank count r (output
    tmpdir/<prefix>r<r>.h5).

    Asserts that every run reports the rank count it was started on (summary and HDF5 attribute):
    were the program started as r separate one-rank jobs, every comparison would pass vacuously."""
    runs = {}
    for r in ranks:
        s, out = run_and_load(args, tmpdir, name="%sr%d.h5" % (prefix, r), ranks=r, binary=binary)
        assert s["ranks"] == r and out.attrs["ranks"] == r, \
            "started on %d ranks, the run reports ranks=%s (attribute %s)" % (r, s["ranks"], out.attrs["ranks"])
        runs[r] = (s, out)
    return runs


def _label(key):
    return "%d rank%s" % (key, "" if key == 1 else "s") if isinstance(key, int) else str(key)


def _last_digit(v, digits):
    """One unit of the last printed digit of v (printed with the given significant digits)."""
    return 10.0 ** (math.floor(math.log10(abs(v))) - (digits - 1)) if v else 0.0


def _field_difference(a, b, rtol, atol):
    """(max |a - b|, its index, the bound rtol max |b| + atol) ; max |b| taken as 1 where b is all
    zero (then rtol is absolute, as in relmax)."""
    diff = np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))
    if diff.size == 0:
        return 0.0, None, atol
    i = int(np.argmax(diff))
    scale = float(np.max(np.abs(b))) or 1.0
    return float(diff[i]), i, rtol * scale + atol


def _summary_bound(k, a, b, rtol):
    """The allowed |a - b| of summary item k, None where a and b must be the same: rtol (relative,
    absolute for the residuals) plus one unit of the last digit printed."""
    real = isinstance(a, (int, float)) and isinstance(b, (int, float)) and float in (type(a), type(b))
    if not real or k in EXACT_REALS:
        return None
    digits = SUMMARY_DIGITS.get(k, 10)
    return (rtol if k in RESIDUALS else rtol * abs(b)) + max(_last_digit(a, digits), _last_digit(b, digits))


def _attr_bound(k, a, b, rtol):
    """The allowed |a - b| of HDF5 root attribute k, None where a and b must be the same."""
    return rtol * max(abs(a), abs(b)) if isinstance(a, float) and k not in EXACT_REALS else None


# what _compare_scalars compares: (the run-dependent keys, a key's name in the messages, the keys'
# name, the allowed difference of a real, the test of the others)
SCALARS = {
    "summary": (RUN_DEPENDENT_SUMMARY, "summary", "summary keys", _summary_bound, lambda a, b: a == b),
    "attrs": (RUN_DEPENDENT_ATTRS, "attribute", "HDF5 attributes", _attr_bound,
              lambda a, b: np.array_equal(np.asarray(a), np.asarray(b))),
}


def _compare_scalars(kind, d, d0, rtol, ignore, what):
    """The differences of two summary lines (kind "summary") or two files' root attributes
    ("attrs"), but for their run-dependent keys and ignore: a list of messages."""
    run_dependent, noun, keys_noun, bound, same = SCALARS[kind]
    errors = []
    skip = run_dependent | set(ignore)
    keys, keys0 = set(d) - skip, set(d0) - skip
    if keys != keys0:
        errors.append("%s: %s differ: only in one %s, only in the other %s"
                      % (what, keys_noun, sorted(keys - keys0), sorted(keys0 - keys)))
    for k in sorted(keys & keys0):
        a, b = d[k], d0[k]
        limit = bound(k, a, b, rtol)
        if limit is not None:
            if not abs(a - b) <= limit:
                errors.append("%s: %s %s=%r against %r: differs by %.3g, allowed %.3g" % (what, noun, k, a, b, abs(a - b), limit))
        elif not same(a, b):
            errors.append("%s: %s %s=%r against %r (must be the same)" % (what, noun, k, a, b))
    return errors


def _compare_grids(g, g0, rtol, atol, fields, field_tol, what):
    errors = []
    if fields is None:
        if set(g) != set(g0):
            errors.append("%s: /grid datasets %s against %s" % (what, sorted(g), sorted(g0)))
        fields = sorted(set(g) & set(g0))
    for k in fields:
        if g[k].shape != g0[k].shape:
            errors.append("%s: /grid/%s has shape %s against %s" % (what, k, g[k].shape, g0[k].shape))
            continue
        rt, at = field_tol.get(k, (rtol, atol))
        d, i, bound = _field_difference(g[k], g0[k], rt, at)
        if not d <= bound:
            errors.append("%s: /grid/%s differs by %.3g (%.3g of its largest magnitude) at cell %d; allowed %.3g "
                          "(rtol %g, atol %g)" % (what, k, d, d / (float(np.max(np.abs(g0[k]))) or 1.0), i, bound, rt, at))
    return errors


def particle_totals(p):
    """(count, mass, momentum, energy) of a /particles group, and the momentum's scale sum |m u|."""
    m, u = p["m"], p["u"]
    return (m.size, math.fsum(m), math.fsum(m * u), math.fsum(m * (p["e"] + 0.5 * u * u))), math.fsum(np.abs(m * u))


def _compare_particles(p, p0, rtol, atol, checks, what):
    errors = []
    if not p0 and not p:
        return errors
    if set(p) != set(p0):
        return ["%s: /particles datasets %s against %s" % (what, sorted(p), sorted(p0))]
    sizes = {k: (p[k].size, p0[k].size) for k in p0 if p[k].size != p0[k].size}
    if sizes:
        return ["%s: particle counts differ (this run, reference): %s" % (what, sizes)]
    (_, *tot), _ = particle_totals(p)
    (_, *tot0), mscale = particle_totals(p0)
    for name, a, b, scale in zip(("mass", "momentum", "energy"), tot, tot0, (tot0[0], mscale, tot0[2])):
        if not abs(a - b) <= rtol * abs(scale):
            errors.append("%s: particle total %s %r against %r: differs by %.3g, allowed %.3g"
                          % (what, name, a, b, abs(a - b), rtol * abs(scale)))
    if "sorted" in checks:
        for k in sorted(p0):
            d, _, bound = _field_difference(np.sort(p[k]), np.sort(p0[k]), rtol, atol)
            if not d <= bound:
                errors.append("%s: /particles/%s as a sorted array differs by %.3g; allowed %.3g" % (what, k, d, bound))
    if "by_x" in checks:
        i, i0 = np.argsort(p["x"], kind="stable"), np.argsort(p0["x"], kind="stable")
        for k in sorted(p0):
            d, j, bound = _field_difference(p[k][i], p0[k][i0], rtol, atol)
            if not d <= bound:
                errors.append("%s: /particles/%s of the particles sorted by x differs by %.3g (particle %d from the "
                              "left); allowed %.3g" % (what, k, d, j, bound))
    return errors


def assert_runs_agree(runs, rtol, atol=0.0, reference=None, grid=None, field_tol=None, particles=(),
                      scalar_rtol=None, ignore=()):
    """Asserts that every run of runs ({key: (summary, Output)}, keys rank counts or labels) agrees
    with the reference run (key 1 when there is one, else the first), and names each difference:
    the quantity, the two runs, the difference and what was allowed.

    - summary: the same keys and, but for RUN_DEPENDENT_SUMMARY and ignore, the same strings,
      integers (steps, retries, cells, regrids, splits, merges ...) and final time; reals within
      scalar_rtol relative (residuals absolute) plus one unit of their last printed digit;
    - HDF5 root attributes: the same, but for RUN_DEPENDENT_ATTRS and ignore; reals within
      scalar_rtol of their magnitude, time and integers exactly;
    - every /grid dataset (or those named in grid): max |a - b| <= rtol max |reference| + atol, or
      the (rtol, atol) of field_tol[name];
    - particles: the same datasets and count, the totals of mass, momentum (relative to sum |m u|)
      and energy within rtol, and with particles=("sorted",) each field as a sorted array, with
      ("by_x",) the fields of the particles sorted by position (the 1D move keeps their order).

    scalar_rtol defaults to rtol."""
    unknown = set(particles) - PARTICLE_CHECKS
    assert not unknown, "particle checks %s unknown (known: %s)" % (sorted(unknown), sorted(PARTICLE_CHECKS))
    assert len(runs) >= 2, "nothing to compare: %s" % list(runs)
    if reference is None:
        reference = 1 if 1 in runs else next(iter(runs))
    scalar_rtol = rtol if scalar_rtol is None else scalar_rtol
    s0, o0 = runs[reference]
    errors = []
    for key, (s, o) in runs.items():
        if key == reference:
            continue
        what = "%s against %s" % (_label(key), _label(reference))
        errors += _compare_scalars("summary", s, s0, scalar_rtol, ignore, what)
        errors += _compare_scalars("attrs", o.attrs, o0.attrs, scalar_rtol, ignore, what)
        errors += _compare_grids(o.grid, o0.grid, rtol, atol, grid, field_tol or {}, what)
        errors += _compare_particles(o.particles, o0.particles, rtol, atol, particles, what)
    assert not errors, "the runs do not agree:\n  " + "\n  ".join(errors)


def ranks_agree(args, tmpdir, ranks=(1, 2, 3), rtol=1e-10, binary=None, prefix="", **kwargs):
    """Runs the same options on each rank count (runs_on_ranks) and asserts that the runs agree
    with the first (assert_runs_agree, whose keyword arguments it takes). Returns the runs."""
    runs = runs_on_ranks(args, tmpdir, ranks, binary=binary, prefix=prefix)
    assert_runs_agree(runs, rtol, reference=ranks[0], **kwargs)
    return runs


# ---------------------------------------------------------------------------------------------
# The installed library (issue 5): a fresh "cmake --install" of the build tree
# ---------------------------------------------------------------------------------------------

CMAKE = os.environ.get("PICGAS_CMAKE") or shutil.which("cmake") or "cmake"


def cmake_install(prefix):
    """Installs the build tree into prefix (cmake --install BUILD --prefix prefix); returns prefix."""
    p = subprocess.run([CMAKE, "--install", str(BUILD_DIR), "--prefix", str(prefix)], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=120)
    assert p.returncode == 0, "cmake --install failed:\n" + p.stdout
    return Path(prefix)


@pytest.fixture(scope="module")
def install_prefix(tmp_path_factory):
    """A fresh install prefix holding this build (library, headers, CMake package, picgas.pc)."""
    return cmake_install(tmp_path_factory.mktemp("prefix"))


def sh(cmd, cwd=None, env=None, timeout=300):
    """Runs a command of the build (cmake, pkg-config, a host program) with the MPI environment
    of the tests; returns the CompletedProcess (text stdout and stderr)."""
    e = dict(os.environ)
    e.update(MPI_ENV)
    e.update(env or {})
    return subprocess.run([str(c) for c in cmd], cwd=str(cwd) if cwd else None, env=e, stdin=subprocess.DEVNULL,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=timeout)


def build_example(name, target, prefix, tmp_path_factory):
    """examples/<name> copied out of the source tree, configured with its own CMakeLists.txt
    against the install prefix only (-DCMAKE_PREFIX_PATH=prefix) and built: dict(exe (the
    program target), build (its build directory), prefix, configure (cmake's output))."""
    src = tmp_path_factory.mktemp(name + "-src") / name
    shutil.copytree(SOURCE_DIR / "examples" / name, src)
    build = tmp_path_factory.mktemp(name + "-build")
    p = sh([CMAKE, "-S", src, "-B", build, "-DCMAKE_PREFIX_PATH=%s" % prefix, "-DCMAKE_BUILD_TYPE=Release"])
    assert p.returncode == 0, p.stdout + p.stderr
    configure = p.stdout
    p = sh([CMAKE, "--build", build])
    assert p.returncode == 0, p.stdout + p.stderr
    exe = build / target
    assert exe.exists(), "%s did not build %s" % (name, target)
    return dict(exe=exe, build=build, prefix=Path(prefix), configure=configure)


def linked_picgas(exe):
    """The libpicgas that exe loads (ldd), resolved."""
    m = re.search(r"libpicgas\.so\.0 => (\S+)", sh(["ldd", exe]).stdout)
    assert m, "%s does not link libpicgas" % exe
    return Path(m.group(1)).resolve()


def petsc_load_grid(h5file, names=("x", "rho", "u", "e", "p")):
    """The /grid datasets of a picgas output read with petsc4py (Viewer HDF5 + Vec.load, the
    dataset named by the Vec's full path), as numpy arrays."""
    from petsc4py import PETSc
    out = {}
    viewer = PETSc.Viewer().createHDF5(str(h5file), "r", comm=PETSc.COMM_SELF)
    try:
        for k in names:
            v = PETSc.Vec().create(comm=PETSc.COMM_SELF)
            v.setName("/grid/" + k)
            v.load(viewer)
            out[k] = v.getArray().copy()
            v.destroy()
    finally:
        viewer.destroy()
    return out
