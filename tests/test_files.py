"""Files are never clobbered or lost (issue 13, src/fileio.c): the output and the checkpoints are
written under a temporary name of their own beside the file (FILE.XXXXXX.tmp) and renamed over it
only when complete.

- Anything that is not a regular file (a character device, a FIFO, a socket, a directory, also
  behind a symbolic link) is refused at set-up in one line that names the option, the file and
  what it is, and is still what it was afterwards; a symbolic link is written through (the file
  it points to is replaced, the link stays a link; a dangling one creates its target).
- Two runs writing the same -pic_output at once both exit 0, and the file is one complete run's
  output (its options and data), with a run id; nothing is left behind.
- A full disk (a 64 KiB tmpfs, as root; skipped where mount is not permitted) or a file-size
  limit (RLIMIT_FSIZE, set in the child) stops the run with one line: "no space left on device" or
  "file too large (the file-size limit, ulimit -f, is N bytes)", the file, what was kept (the
  previous file, byte for byte) and where the state is: a failed final output leaves a checkpoint
  of the final state in TMPDIR (or says that none could be written), which restarts to the
  uninterrupted run's output; a failed periodic checkpoint says which checkpoint is left. No HDF5
  trace, no crash at the end (exit status 1), and no temporary of any name in any directory.

A new case of a class is one row of NOT_REGULAR, LINKS, FILE_SIZE_LIMIT or DISK_FULL.
"""
import os
import re
import resource
import socket
import stat
import subprocess
import tempfile
from pathlib import Path

import h5py
import numpy as np
import pytest

from conftest import MPI_ENV, SANITIZER, check_sanitizer_logs, command, load, run, sanitizer_env, slow_except, slow_except_ids

TIMEOUT = 120
SMALL = ["-pic_da_grid_x", 20, "-pic_ppc", 5]
# an output of about 850 kB: far more than a 64 KiB tmpfs holds
BIG = ["-pic_da_grid_x", 200, "-pic_ppc", 100]
ROOT = os.geteuid() == 0


def listing(d, skip=()):
    """Every path under d (relative), but those under the directories skip."""
    d = Path(d)
    out = []
    for p in d.rglob("*"):
        rel = p.relative_to(d)
        if rel.parts and rel.parts[0] in skip:
            continue
        out.append(str(rel))
    return sorted(out)


def temporaries(d):
    return sorted(str(p) for p in Path(d).rglob("*.tmp"))


def error_line(res):
    """The one "picgas: error:" line of a failed run (and nothing of HDF5, PETSc or a crash)."""
    assert res.returncode == 1, "expected exit status 1, got %d:\n%s" % (res.returncode, res.stderr)
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("picgas: error:")]
    assert len(lines) == 1, "expected one 'picgas: error:' line, got:\n%s" % res.stderr
    for bad in ("PETSC ERROR", "HDF5-DIAG", "mca_fbtl", "Segmentation", "signal"):
        assert bad not in res.stderr, res.stderr
    assert "steps=" not in res.stdout
    return lines[0]


def datasets(path):
    out = {}
    with h5py.File(str(path), "r") as f:
        f.visititems(lambda n, o: out.__setitem__(n, o[...]) if isinstance(o, h5py.Dataset) else None)
    return out


def assert_same_data(a, b, skip_attrs=("wall_time", "run_id", "options")):
    """Every dataset of a and b byte for byte, and the root attributes but those of the run."""
    da, db = datasets(a), datasets(b)
    assert sorted(da) == sorted(db)
    for k in da:
        assert da[k].dtype == db[k].dtype and da[k].tobytes() == db[k].tobytes(), "dataset %s differs" % k
    aa, ab = load(a).attrs, load(b).attrs
    assert set(aa) == set(ab)
    for k in aa:
        if k not in skip_attrs:
            assert np.array_equal(np.asarray(aa[k]), np.asarray(ab[k])), (k, aa[k], ab[k])


def child_env(env=None):
    """The environment of a picgas process started here (and the sanitizers' log directory)."""
    e = dict(os.environ)
    e.update(MPI_ENV)
    e.update(env or {})
    logdir = None
    if SANITIZER:
        logdir = tempfile.mkdtemp(prefix="picgas-sanitizer-")
        sanitizer_env(e, logdir)
    return e, logdir


def run_env(args, ranks=1, cwd=None, env=None, limit=None, umask=None, timeout=TIMEOUT):
    """Runs picgas with extra environment variables, a file-size limit (bytes) and a umask."""
    e, logdir = child_env(env)

    def child():
        if limit is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        if umask is not None:
            os.umask(umask)

    p = subprocess.run(command(args, ranks), cwd=str(cwd), env=e, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True, timeout=timeout, preexec_fn=child)
    if logdir:
        check_sanitizer_logs(logdir, p.args)
    return p


# ---------------------------------------------------------------------------------------------
# not a regular file


def make_socket(path):
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.bind(str(path))
    s.close()


KINDS = {
    # kind: (make it, test its type, the words of the message, needs root)
    "char-device": (lambda p: os.mknod(str(p), stat.S_IFCHR | 0o666, os.makedev(1, 3)), stat.S_ISCHR,
                    "a character device, not a regular file", True),
    "fifo": (lambda p: os.mkfifo(str(p)), stat.S_ISFIFO, "a FIFO (named pipe), not a regular file", False),
    "socket": (make_socket, stat.S_ISSOCK, "a socket, not a regular file", False),
    "directory": (lambda p: os.mkdir(str(p)), stat.S_ISDIR, "a directory, not a regular file", False),
}

NOT_REGULAR = [
    # (id, option, kind, through a symbolic link, ranks)
    ("output-char-device", "-pic_output", "char-device", False, 1),
    ("output-char-device-2-ranks", "-pic_output", "char-device", False, 2),
    ("output-fifo", "-pic_output", "fifo", False, 1),
    ("output-socket", "-pic_output", "socket", False, 1),
    ("output-directory", "-pic_output", "directory", False, 1),
    ("output-link-to-char-device", "-pic_output", "char-device", True, 1),
    ("output-link-to-fifo", "-pic_output", "fifo", True, 1),
    ("checkpoint-char-device", "-pic_checkpoint_file", "char-device", False, 1),
    ("checkpoint-fifo", "-pic_checkpoint_file", "fifo", False, 1),
    ("checkpoint-fifo-2-ranks", "-pic_checkpoint_file", "fifo", False, 2),
    ("checkpoint-directory", "-pic_checkpoint_file", "directory", False, 1),
    ("checkpoint-link-to-char-device", "-pic_checkpoint_file", "char-device", True, 1),
]


@pytest.mark.parametrize("option,kind,link,ranks", slow_except_ids(NOT_REGULAR, "output-directory"))
def test_not_a_regular_file_is_refused_and_left_alone(tmp_path, option, kind, link, ranks):
    make, is_kind, words, needs_root = KINDS[kind]
    if needs_root and not ROOT:
        pytest.skip("mknod of a character device needs root")
    node = tmp_path / "node"
    make(node)
    given = "node"
    if link:
        os.symlink("node", str(tmp_path / "link"))
        given = "link"
    before = listing(tmp_path)
    extra = ["-pic_output", "out.h5", "-pic_checkpoint_interval", 10] if option == "-pic_checkpoint_file" else []
    res = run(SMALL + extra + [option, given], ranks=ranks, cwd=tmp_path, check=False, timeout=TIMEOUT)
    line = error_line(res)
    assert "%s '%s'" % (option, given) in line, line
    assert words in line, line
    assert ("symbolic link to 'node'" in line) == link, line
    if option == "-pic_output":
        assert "-pic_output none" in line, line
    assert is_kind(os.lstat(str(node)).st_mode), "the %s was replaced" % kind
    if link:
        assert os.path.islink(str(tmp_path / "link")) and os.readlink(str(tmp_path / "link")) == "node"
    assert listing(tmp_path) == before


# ---------------------------------------------------------------------------------------------
# symbolic links are written through

LINKS = [
    # (id, option, what the link points to: "existing" file, "dangling" name, "subdir" name, ranks)
    ("output-to-existing-file", "-pic_output", "existing", 1),
    ("output-dangling", "-pic_output", "dangling", 1),
    ("output-into-another-directory", "-pic_output", "subdir", 1),
    ("output-to-existing-file-2-ranks", "-pic_output", "existing", 2),
    ("checkpoint-to-existing-file", "-pic_checkpoint_file", "existing", 1),
    ("checkpoint-dangling", "-pic_checkpoint_file", "dangling", 1),
]


@pytest.mark.parametrize("option,points,ranks", slow_except_ids(LINKS, "output-dangling"))
def test_symbolic_link_is_written_through(tmp_path, option, points, ranks):
    target = {"existing": "real.h5", "dangling": "new.h5", "subdir": "sub/new.h5"}[points]
    (tmp_path / "sub").mkdir()
    if points == "existing":
        (tmp_path / target).write_bytes(b"the previous file\n")
    os.symlink(target, str(tmp_path / "link.h5"))
    extra = ["-pic_output", "out.h5", "-pic_checkpoint_interval", 50] if option == "-pic_checkpoint_file" else []
    run(SMALL + extra + [option, "link.h5"], ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
    assert os.path.islink(str(tmp_path / "link.h5")) and os.readlink(str(tmp_path / "link.h5")) == target
    with h5py.File(str(tmp_path / target), "r") as f:
        if option == "-pic_output":
            assert f["grid"]["rho"].shape == (20,)
        else:
            assert f.attrs["format"] in (b"picgas-checkpoint", "picgas-checkpoint") and f.attrs["step"] == 100
    assert temporaries(tmp_path) == []


def test_checkpoint_named_like_the_output_through_a_link_is_refused(tmp_path):
    os.symlink("out.h5", str(tmp_path / "ck.h5"))
    res = run(SMALL + ["-pic_output", "out.h5", "-pic_checkpoint_file", "ck.h5"], cwd=tmp_path, check=False,
              timeout=TIMEOUT)
    line = error_line(res)
    assert "-pic_checkpoint_file 'ck.h5' is also the -pic_output file 'out.h5'" in line, line
    assert listing(tmp_path) == ["ck.h5"]


# ---------------------------------------------------------------------------------------------
# which run wrote the file; concurrent writers; the mode of a new file


@pytest.mark.slow
def test_files_say_which_run_wrote_them(tmp_path):
    """run_id (16 hex digits, new for every run, the same in the run's output and checkpoint) and
    the run's options are root attributes of the output; the checkpoint has them too."""
    ids = []
    for ppc in (5, 6):
        run(["-pic_da_grid_x", 20, "-pic_ppc", ppc, "-pic_checkpoint_interval", 50, "-pic_checkpoint_file",
             "ck%d.h5" % ppc, "-pic_output", "out%d.h5" % ppc], cwd=tmp_path, timeout=TIMEOUT)
        a = load(tmp_path / ("out%d.h5" % ppc)).attrs
        assert re.fullmatch(r"[0-9a-f]{16}", a["run_id"]), a["run_id"]
        assert "-pic_ppc %d" % ppc in a["options"] and "-pic_output out%d.h5" % ppc in a["options"]
        with h5py.File(str(tmp_path / ("ck%d.h5" % ppc)), "r") as f:
            ck = f.attrs["run_id"]
        assert (ck.decode() if isinstance(ck, bytes) else ck) == a["run_id"]
        ids.append(a["run_id"])
    assert ids[0] != ids[1]


@pytest.mark.slow
@pytest.mark.parametrize("rounds", [2])
def test_concurrent_writers_of_one_output(tmp_path, rounds):
    """Two runs started at once on the same -pic_output with different -pic_ppc: both exit 0; the
    file is a complete output whose options and data are those of one of them (equal to that run
    written alone); no temporary is left."""
    base = ["-pic_da_grid_x", 100]
    ppcs = (40, 50)
    for ppc in ppcs:
        run(base + ["-pic_ppc", ppc, "-pic_output", "alone%d.h5" % ppc], cwd=tmp_path, timeout=TIMEOUT)
    for _ in range(rounds):
        envs = [child_env() for _ in ppcs]
        procs = [subprocess.Popen(command(base + ["-pic_ppc", ppc, "-pic_output", "shared.h5"]), cwd=str(tmp_path),
                                  env=e, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                  text=True) for ppc, (e, _) in zip(ppcs, envs)]
        for p, (_, logdir) in zip(procs, envs):
            out, err = p.communicate(timeout=TIMEOUT)
            assert p.returncode == 0, err
            if logdir:
                check_sanitizer_logs(logdir, p.args)
        a = load(tmp_path / "shared.h5").attrs
        assert a["ppc"] in ppcs
        assert "-pic_ppc %d" % a["ppc"] in a["options"]
        assert_same_data(tmp_path / "shared.h5", tmp_path / ("alone%d.h5" % a["ppc"]))
        assert temporaries(tmp_path) == []
        assert listing(tmp_path) == ["alone40.h5", "alone50.h5", "shared.h5"]


@pytest.mark.slow
def test_new_file_has_the_mode_of_a_new_file(tmp_path):
    """The temporary is made with mkstemp (mode 0600): the output gets 0666 less the umask."""
    p = run_env(SMALL + ["-pic_output", "out.h5"], cwd=tmp_path, umask=0o027)
    assert p.returncode == 0, p.stderr
    assert stat.S_IMODE(os.stat(str(tmp_path / "out.h5")).st_mode) == 0o640


# ---------------------------------------------------------------------------------------------
# a file-size limit

# the smallest file-size limits under which MPI itself still starts (its shared-memory segments)
MPI_MIN_LIMIT = {1: 4_500_000, 2: 9_000_000}

LAGRANGE = ["-pic_scene", "sod", "-pic_scheme", "lagrange", "-pic_ts_max_steps", 5]
FILE_SIZE_LIMIT = [
    # (id, options, ranks, limit in bytes, a checkpoint of the final state fits under the limit)
    # the Lagrangian output (5.6 MB) is twice its checkpoint (2.8 MB)
    ("lagrange-rescued", LAGRANGE + ["-pic_da_grid_x", 50000], 1, 4_500_000, True),
    # a particle checkpoint is a little larger than the output (6.1 MB here): nothing fits
    ("particles-nothing-fits", ["-pic_da_grid_x", 1000, "-pic_ppc", 150, "-pic_ts_max_steps", 3], 1, 5_000_000,
     False),
    ("particles-nothing-fits-2-ranks", ["-pic_da_grid_x", 2000, "-pic_ppc", 150, "-pic_ts_max_steps", 3], 2,
     9_000_000, False),
]


@pytest.fixture(scope="module")
def mpi_starts_under_limit(tmp_path_factory):
    d = tmp_path_factory.mktemp("limit")

    def check(ranks):
        p = run_env(SMALL + ["-pic_output", "none"], ranks=ranks, cwd=d, limit=MPI_MIN_LIMIT[ranks])
        if p.returncode != 0:
            pytest.skip("MPI does not start under a file-size limit of %d bytes here" % MPI_MIN_LIMIT[ranks])
    return check


@pytest.mark.slow
@pytest.mark.parametrize("args,ranks,limit,rescued", [c[1:] for c in FILE_SIZE_LIMIT],
                         ids=[c[0] for c in FILE_SIZE_LIMIT])
def test_file_size_limit(tmp_path, mpi_starts_under_limit, args, ranks, limit, rescued):
    mpi_starts_under_limit(ranks)
    tmpdir = tmp_path / "tmpdir"
    tmpdir.mkdir()
    previous = b"the previous output, to be kept byte for byte\n"
    (tmp_path / "out.h5").write_bytes(previous)
    p = run_env(args + ["-pic_output", "out.h5"], ranks=ranks, cwd=tmp_path, env={"TMPDIR": str(tmpdir)},
                limit=limit)
    line = error_line(p)
    assert "file too large (the file-size limit, ulimit -f, is %d bytes) writing -pic_output 'out.h5'" % limit in line
    assert "the previous out.h5 is unchanged" in line, line
    assert (tmp_path / "out.h5").read_bytes() == previous
    assert listing(tmp_path, skip=("tmpdir",)) == ["out.h5"]
    assert temporaries(tmp_path) == []
    rescues = sorted(tmpdir.glob("picgas-rescue-*.h5"))
    if not rescued:
        assert "no checkpoint of the final state could be written" in line, line
        assert rescues == []
        return
    assert len(rescues) == 1, rescues
    ck = str(rescues[0])
    assert "the final state is in the checkpoint '%s': write the output with picgas -pic_restart %s -pic_output out.h5" % (
        ck, ck) in line, line
    # the restart at the final time writes the output (no limit now), equal to an uninterrupted run's
    run(["-pic_restart", ck, "-pic_output", "out.h5"], ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
    run(args + ["-pic_output", "full.h5"], ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
    assert_same_data(tmp_path / "out.h5", tmp_path / "full.h5")


# ---------------------------------------------------------------------------------------------
# a full disk


@pytest.fixture
def full(tmp_path):
    """tmp_path/full: a 64 KiB tmpfs (unmounted at the end)."""
    d = tmp_path / "full"
    d.mkdir()
    if not ROOT:
        pytest.skip("mounting a tmpfs needs root")
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(d)], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        pytest.skip("mount of a tmpfs is not permitted here: %s" % p.stdout.strip())
    yield d
    subprocess.run(["umount", "-l", str(d)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


OUT = ["-pic_output", "full/out.h5"]
CK = ["-pic_checkpoint_interval", 50, "-pic_checkpoint_file", "full/ck.h5", "-pic_output", "out.h5"]
# the hidden -pic_test_no_space_check: no free-space check and no reservation before the write, so
# that the disk is found full inside HDF5's writes (here deterministically in a dataset's data)
INSIDE = ["-pic_test_no_space_check"]
DISK_FULL = [
    # (id, options, ranks, fragments of the error line, what survives: "output" (a previous
    # output, and a checkpoint of the final state in TMPDIR), "none", "checkpoint" (of step 50))
    ("output", BIG + OUT, 1, ["no space left on device writing -pic_output 'full/out.h5'"], "output"),
    ("output-2-ranks", BIG + OUT, 2, ["no space left on device writing -pic_output 'full/out.h5'"], "output"),
    ("output-inside-hdf5", BIG + OUT + INSIDE, 1, ["no space left on device writing -pic_output 'full/out.h5'"],
     "output"),
    ("first-checkpoint", BIG + CK, 1,
     ["no space left on device writing the checkpoint 'full/ck.h5' at step 50", "no checkpoint was written before"],
     "none"),
    ("first-checkpoint-2-ranks", BIG + CK, 2,
     ["no space left on device writing the checkpoint 'full/ck.h5' at step 50", "no checkpoint was written before"],
     "none"),
    ("first-checkpoint-inside-hdf5", BIG + CK + INSIDE, 1,
     ["no space left on device writing the checkpoint 'full/ck.h5' at step 50", "no checkpoint was written before"],
     "none"),
    # the first checkpoint (38 kB) fits, the second does not
    ("second-checkpoint", SMALL + CK, 1,
     ["no space left on device writing the checkpoint 'full/ck.h5' at step 100",
      "the previous checkpoint (step 50) is unchanged; free space and continue with -pic_restart full/ck.h5"],
     "checkpoint"),
]


@pytest.mark.slow
@pytest.mark.parametrize("args,ranks,fragments,kept", [c[1:] for c in DISK_FULL], ids=[c[0] for c in DISK_FULL])
def test_disk_full(tmp_path, full, args, ranks, fragments, kept):
    tmpdir = tmp_path / "tmpdir"
    tmpdir.mkdir()
    previous = b"the previous output\n"
    if kept == "output":
        (full / "out.h5").write_bytes(previous)
    before = listing(tmp_path, skip=("tmpdir",))
    p = run_env(args, ranks=ranks, cwd=tmp_path, env={"TMPDIR": str(tmpdir)})
    line = error_line(p)
    for frag in fragments:
        assert frag in line, "%r not in %r" % (frag, line)
    assert temporaries(tmp_path) == []
    plain = [a for a in args if a not in INSIDE]
    if kept == "output":
        assert "the previous full/out.h5 is unchanged" in line, line
        assert (full / "out.h5").read_bytes() == previous
        assert listing(tmp_path, skip=("tmpdir",)) == before
        rescues = sorted(tmpdir.glob("picgas-rescue-*.h5"))
        assert len(rescues) == 1 and "the final state is in the checkpoint '%s'" % rescues[0] in line, line
        run(["-pic_restart", rescues[0], "-pic_output", "restarted.h5"], ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
        run([a if a != "full/out.h5" else "alone.h5" for a in plain], ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
        assert_same_data(tmp_path / "restarted.h5", tmp_path / "alone.h5")
    elif kept == "none":
        assert listing(tmp_path, skip=("tmpdir",)) == before
    else:
        assert listing(tmp_path, skip=("tmpdir",)) == sorted(before + ["full/ck.h5"])
        with h5py.File(str(full / "ck.h5"), "r") as f:
            assert f.attrs["step"] == 50
        run(["-pic_restart", "full/ck.h5", "-pic_checkpoint_file", "ck2.h5", "-pic_output", "restarted.h5"],
            ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
        run(SMALL + ["-pic_output", "alone.h5"], ranks=ranks, cwd=tmp_path, timeout=TIMEOUT)
        assert_same_data(tmp_path / "restarted.h5", tmp_path / "alone.h5")


# ---------------------------------------------------------------------------------------------
# no file the run writes is one it reads (the output, a checkpoint, a monitor's file against the
# reference, the face table, the restart file); the options files are in test_options_files.py


@pytest.fixture(scope="module")
def reference_output(tmp_path_factory):
    """A valid output of SMALL (the sod scene), to be used as -pic_reference."""
    d = tmp_path_factory.mktemp("reference")
    run(SMALL + ["-pic_output", "fine.h5"], cwd=d, timeout=TIMEOUT)
    return (d / "fine.h5").read_bytes()


FACES = "".join("%.3f\n" % (i / 20) for i in range(21))  # 21 faces: 20 cells
INPUT_IS_OUTPUT = [
    # (id, extra options, the error line's start: "OPTION 'FILE' is also the INPUT file...")
    ("output-is-the-reference", ["-pic_reference", "fine.h5", "-pic_output", "fine.h5"],
     "-pic_output 'fine.h5' is also the -pic_reference file:"),
    ("output-is-the-reference-through-a-link", ["-pic_reference", "fine.h5", "-pic_output", "lnk.h5"],
     "-pic_output 'lnk.h5' is also the -pic_reference file 'fine.h5' (the same file through a symbolic link"),
    ("output-is-the-reference-by-another-path", ["-pic_reference", "fine.h5", "-pic_output", "./sub/../fine.h5"],
     "-pic_output './sub/../fine.h5' is also the -pic_reference file 'fine.h5'"),
    ("checkpoint-is-the-reference", ["-pic_reference", "fine.h5", "-pic_checkpoint_file", "fine.h5",
                                     "-pic_checkpoint_interval", 5, "-pic_output", "out.h5"],
     "-pic_checkpoint_file 'fine.h5' is also the -pic_reference file:"),
    ("monitor-file-is-the-reference", ["-pic_reference", "fine.h5", "-pic_monitor_totals", "ascii:fine.h5"],
     "-pic_monitor_totals 'fine.h5' is also the -pic_reference file:"),
    ("output-is-the-face-table", ["-pic_grid", "stretched", "-pic_grid_faces", "faces.txt", "-pic_output", "faces.txt"],
     "-pic_output 'faces.txt' is also the -pic_grid_faces file:"),
    ("checkpoint-is-the-face-table", ["-pic_grid", "stretched", "-pic_grid_faces", "faces.txt", "-pic_checkpoint_file",
                                      "faces.txt", "-pic_output", "out.h5"],
     "-pic_checkpoint_file 'faces.txt' is also the -pic_grid_faces file:"),
]


@pytest.mark.slow
@pytest.mark.parametrize("args,start", [c[1:] for c in INPUT_IS_OUTPUT], ids=[c[0] for c in INPUT_IS_OUTPUT])
def test_a_file_the_run_reads_is_never_written(tmp_path, reference_output, args, start):
    (tmp_path / "fine.h5").write_bytes(reference_output)
    (tmp_path / "faces.txt").write_text(FACES)
    (tmp_path / "sub").mkdir()
    os.symlink("fine.h5", str(tmp_path / "lnk.h5"))
    before = listing(tmp_path)
    res = run(SMALL + args, cwd=tmp_path, check=False, timeout=TIMEOUT)
    line = error_line(res)
    assert line.startswith("picgas: error: " + start), line
    assert "a run never writes over a file it reads" in line, line
    assert (tmp_path / "fine.h5").read_bytes() == reference_output
    assert (tmp_path / "faces.txt").read_text() == FACES
    assert listing(tmp_path) == before


@pytest.mark.slow
def test_output_is_the_restart_file_is_refused_checkpoint_may_be(tmp_path):
    """A run continues its own checkpoint (the checkpoint file is the restart file), but its
    output never replaces the checkpoint it started from."""
    run(SMALL + ["-pic_checkpoint_file", "ck.h5", "-pic_checkpoint_interval", 5, "-pic_ts_max_steps", 5,
                 "-pic_output", "none"], cwd=tmp_path, timeout=TIMEOUT)
    ck = (tmp_path / "ck.h5").read_bytes()
    res = run(["-pic_restart", "ck.h5", "-pic_output", "ck.h5"], cwd=tmp_path, check=False, timeout=TIMEOUT)
    line = error_line(res)
    assert "-pic_output 'ck.h5' is also the -pic_restart file" in line or "is also the -pic_output file" in line, line
    assert (tmp_path / "ck.h5").read_bytes() == ck
    res = run(["-pic_restart", "ck.h5", "-pic_checkpoint_file", "ck.h5", "-pic_output", "out.h5"], cwd=tmp_path,
              timeout=TIMEOUT)
    assert res.summary["restart_step"] == 5 and (tmp_path / "out.h5").exists()


# ---------------------------------------------------------------------------------------------
# input files that are not regular files: refused at once (a FIFO used to block the open, a
# device such as /dev/zero to be read forever)

INPUT_KINDS = {
    # kind: (make it, words, needs root)
    "fifo": (lambda p: os.mkfifo(str(p)), "is a FIFO (named pipe), not a regular file", False),
    "zero-device": (lambda p: os.mknod(str(p), stat.S_IFCHR | 0o666, os.makedev(1, 5)),
                    "is a character device, not a regular file", True),
    "directory": (lambda p: os.mkdir(str(p)), "is a directory, not a regular file", False),
}
INPUT_NOT_REGULAR = [
    # (id, options before the file, option, kind, what the message says is allowed)
    ("faces-fifo", ["-pic_grid", "stretched"], "-pic_grid_faces", "fifo", "a text file of the cells + 1 face positions"),
    ("faces-zero-device", ["-pic_grid", "stretched"], "-pic_grid_faces", "zero-device", "a text file of the"),
    ("faces-directory", ["-pic_grid", "stretched"], "-pic_grid_faces", "directory", "a text file of the"),
    ("faces-fifo-2-ranks", ["-pic_grid", "stretched"], "-pic_grid_faces", "fifo", "a text file of the"),
    ("reference-fifo", [], "-pic_reference", "fifo", "exact, none or a picgas HDF5 output"),
    ("reference-zero-device", [], "-pic_reference", "zero-device", "exact, none or a picgas HDF5 output"),
    ("reference-directory", [], "-pic_reference", "directory", "exact, none or a picgas HDF5 output"),
]


@pytest.mark.parametrize("pre,option,kind,allowed", slow_except_ids(INPUT_NOT_REGULAR, "reference-directory"))
def test_input_that_is_not_a_regular_file_is_refused(tmp_path, pre, option, kind, allowed, request):
    make, words, needs_root = INPUT_KINDS[kind]
    if needs_root and not ROOT:
        pytest.skip("mknod of a character device needs root")
    make(tmp_path / "node")
    before = listing(tmp_path)
    ranks = 2 if request.node.callspec.id.endswith("2-ranks") else 1
    res = run(SMALL + pre + [option, "node", "-pic_output", "out.h5"], ranks=ranks, cwd=tmp_path, check=False,
              timeout=60)
    line = error_line(res)
    assert "%s 'node' %s: give %s" % (option, words, allowed) in line, line
    assert listing(tmp_path) == before


def test_face_table_too_large_is_refused(tmp_path):
    """A face table over 1 GiB (a sparse file here) is refused before it is read."""
    with open(str(tmp_path / "faces.txt"), "wb") as f:
        f.truncate(1024 ** 3 + 1)
    res = run(SMALL + ["-pic_grid", "stretched", "-pic_grid_faces", "faces.txt"], cwd=tmp_path, check=False,
              timeout=60)
    line = error_line(res)
    assert "-pic_grid_faces 'faces.txt' is 1024.0 MiB: at most 1024 MiB" in line, line


# ---------------------------------------------------------------------------------------------
# messages


@pytest.mark.slow
def test_dangling_link_into_a_missing_directory_names_its_target(tmp_path):
    os.symlink("nodir/x.h5", str(tmp_path / "lnk.h5"))
    res = run(SMALL + ["-pic_output", "lnk.h5"], cwd=tmp_path, check=False, timeout=TIMEOUT)
    line = error_line(res)
    assert "cannot write -pic_output 'lnk.h5' (a symbolic link to 'nodir/x.h5'): No such file or directory" in line
    assert listing(tmp_path) == ["lnk.h5"]


@pytest.mark.slow
def test_control_characters_in_a_file_name_stay_on_one_line(tmp_path):
    res = run(SMALL + ["-pic_output", "a\nb\tc/out.h5"], cwd=tmp_path, check=False, timeout=TIMEOUT)
    line = error_line(res)
    assert "cannot write -pic_output 'a\\nb\\tc/out.h5'" in line, line
    assert len(res.stderr.strip().splitlines()) == 1, res.stderr


# ---------------------------------------------------------------------------------------------
# the checkpoint that a signal makes without checkpoint options never replaces a file


@pytest.mark.slow
def test_default_checkpoint_does_not_replace_another_runs(tmp_path):
    """Run A leaves picgas-checkpoint.h5 (asked for); run B, with no checkpoint option, is
    interrupted (a SIGTERM in a retry, raised by the program): its checkpoint is
    picgas-checkpoint-RUNID.h5, named in the message, and A's file is unchanged."""
    run(SMALL + ["-pic_checkpoint_interval", 10, "-pic_ts_max_steps", 10, "-pic_output", "none"], cwd=tmp_path,
        timeout=TIMEOUT)
    a = (tmp_path / "picgas-checkpoint.h5").read_bytes()
    res = run(SMALL + ["-pic_test_fault_step", 3, "-pic_test_fault_kind", "nan", "-pic_test_fault_retries", 1,
                       "-pic_test_raise_in_retry", 1, "-pic_output", "out.h5"], cwd=tmp_path, check=False,
              timeout=TIMEOUT)
    line = error_line(res)
    m = re.search(r"the checkpoint is in (picgas-checkpoint-([0-9a-f]{16})\.h5); continue with -pic_restart \1$", line)
    assert m, line
    assert (tmp_path / "picgas-checkpoint.h5").read_bytes() == a
    with h5py.File(str(tmp_path / m.group(1)), "r") as f:
        rid = f.attrs["run_id"]
        assert (rid.decode() if isinstance(rid, bytes) else rid) == m.group(2)
        assert int(f.attrs["step"]) == 3
    assert sorted(listing(tmp_path)) == sorted(["picgas-checkpoint.h5", m.group(1)])


# ---------------------------------------------------------------------------------------------
# a final output that fails for another reason than space (the directory removed or made
# immutable during the run) still leaves the final state in a checkpoint


def _immutable(d, on):
    p = subprocess.run(["chattr", "+i" if on else "-i", str(d)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True)
    return p.returncode == 0


OUTPUT_DIRECTORY_FAULTS = [
    # (id, what is done to the output's directory after the set-up, the cause in the message)
    ("directory-removed", "remove", "No such file or directory"),
    ("directory-immutable", "immutable", "Operation not permitted"),
]


@pytest.mark.slow
@pytest.mark.parametrize("fault,cause", [c[1:] for c in OUTPUT_DIRECTORY_FAULTS],
                         ids=[c[0] for c in OUTPUT_DIRECTORY_FAULTS])
def test_final_output_failure_leaves_a_rescue_checkpoint(tmp_path, fault, cause):
    sub = tmp_path / "sub"
    sub.mkdir()
    tmpdir = tmp_path / "tmpdir"
    tmpdir.mkdir()
    if fault == "immutable":
        if not ROOT or not _immutable(sub, True) or not _immutable(sub, False):
            pytest.skip("chattr +i is not permitted here")
    e, logdir = child_env({"TMPDIR": str(tmpdir)})
    # the first monitor line comes after the set-up (the output's directory checked); the steps
    # that follow sleep, so that the directory changes before the final write
    p = subprocess.Popen(command(SMALL + ["-pic_ts_monitor", "-pic_test_sleep", 0.05, "-pic_output", "sub/out.h5"]),
                         cwd=str(tmp_path), env=e, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        first = p.stdout.readline()
        assert " TS dt " in first, first
        if fault == "remove":
            sub.rmdir()
        else:
            assert _immutable(sub, True)
        out, err = p.communicate(timeout=TIMEOUT)
    finally:
        if fault == "immutable":
            _immutable(sub, False)
        if p.poll() is None:
            p.kill()
            p.wait()
    if logdir:
        check_sanitizer_logs(logdir, p.args)
    res = subprocess.CompletedProcess(p.args, p.returncode, out, err)
    line = error_line(res)
    assert "cannot write -pic_output 'sub/out.h5': %s: no output was written" % cause in line, line
    rescues = sorted(tmpdir.glob("picgas-rescue-*.h5"))
    assert len(rescues) == 1, rescues
    assert "the final state is in the checkpoint '%s': write the output with picgas -pic_restart %s -pic_output sub/out.h5" % (
        rescues[0], rescues[0]) in line, line
    assert temporaries(tmp_path) == []
    run(["-pic_restart", rescues[0], "-pic_output", "restarted.h5"], cwd=tmp_path, timeout=TIMEOUT)
    run(SMALL + ["-pic_output", "alone.h5"], cwd=tmp_path, timeout=TIMEOUT)
    assert_same_data(tmp_path / "restarted.h5", tmp_path / "alone.h5")


# ---------------------------------------------------------------------------------------------
# the files of viewer options (-pic_monitor_totals ascii:FILE, ...), and two outputs on one file

@pytest.mark.parametrize("option", slow_except(["-pic_monitor_totals", "-pic_monitor_extrema", "-pic_view", "-pic_ts_monitor"], "-pic_ts_monitor"))
def test_viewer_on_a_fifo_is_refused_at_once(tmp_path, option):
    """Opening a FIFO for writing waits for a reader: the run used to hang in its set-up, and a
    SIGTERM did not end it (the handler only sets a flag). -pic_ts_monitor's file is opened by
    PETSc's TSSetFromOptions(), so the check comes before it."""
    os.mkfifo(str(tmp_path / "fifo"))
    res = run(SMALL + [option, "ascii:fifo", "-pic_output", "out.h5"], cwd=tmp_path, check=False, timeout=30)
    line = error_line(res)
    assert "%s 'fifo' is a FIFO (named pipe)" % option in line and "give a regular file" in line, line
    assert listing(tmp_path) == ["fifo"]


def test_viewer_on_a_block_device_is_refused_and_left_alone(tmp_path):
    """As root a viewer would write over a disk: a block device (made here, a loop device number)
    is refused; a character device such as /dev/null stays allowed (test below)."""
    if not ROOT:
        pytest.skip("mknod of a block device needs root")
    os.mknod(str(tmp_path / "bdev"), stat.S_IFBLK | 0o600, os.makedev(7, 250))
    res = run(SMALL + ["-pic_view", "ascii:bdev", "-pic_output", "out.h5"], cwd=tmp_path, check=False, timeout=30)
    line = error_line(res)
    assert "-pic_view 'bdev' is a block device" in line, line
    assert stat.S_ISBLK(os.lstat(str(tmp_path / "bdev")).st_mode) and listing(tmp_path) == ["bdev"]


def test_viewer_on_a_character_device_runs(tmp_path):
    """-pic_monitor_totals ascii:NODE with a null device (made here: tests never touch /dev)"""
    if not ROOT:
        pytest.skip("mknod of a character device needs root")
    os.mknod(str(tmp_path / "null"), stat.S_IFCHR | 0o666, os.makedev(1, 3))
    res = run(SMALL + ["-pic_monitor_totals", "ascii:null", "-pic_monitor_extrema", "ascii:null", "-pic_output", "out.h5"], cwd=tmp_path, timeout=60)
    assert res.summary["mass_rel_change"] == 0.0 and (tmp_path / "out.h5").exists()
    assert stat.S_ISCHR(os.lstat(str(tmp_path / "null")).st_mode)


SAME_FILE = [
    # (id, options, the option named first in the message, the other)
    ("output-and-series", ["-pic_output", "o.h5", "-pic_output_series", "o.h5"], "-pic_output_series 'o.h5'", "-pic_output file"),
    ("output-and-history-csv", ["-pic_output", "o.h5", "-pic_history", "-pic_history_csv", "o.h5"], "-pic_history_csv 'o.h5'", "-pic_output file"),
    ("series-and-history-csv-other-path", ["-pic_output", "none", "-pic_output_series", "s.h5", "-pic_history", "-pic_history_csv", "./s.h5"],
     "-pic_history_csv './s.h5'", "-pic_output_series file 's.h5' (the same file through a symbolic link or another path)"),
    ("output-and-monitor", ["-pic_output", "o.h5", "-pic_monitor_totals", "ascii:o.h5"], "-pic_monitor_totals 'o.h5'", "-pic_output file"),
    ("checkpoint-and-series", ["-pic_output", "none", "-pic_checkpoint_file", "c.h5", "-pic_checkpoint_interval", 10, "-pic_output_series", "c.h5"],
     "-pic_output_series 'c.h5'", "-pic_checkpoint_file file"),
    ("two-monitors", ["-pic_output", "o.h5", "-pic_monitor_totals", "ascii:m.txt", "-pic_monitor_extrema", "ascii:m.txt"],
     "-pic_monitor_extrema 'm.txt'", "-pic_monitor_totals file"),
]


@pytest.mark.parametrize("args,first,second", slow_except_ids(SAME_FILE, "output-and-series"))
def test_two_outputs_on_one_file_are_refused(tmp_path, args, first, second):
    """One file for two of the run's outputs: the last one written used to replace the other
    without a word (exit status 0; a series' XDMF then pointed at data that was gone; two
    monitors overwrote each other's lines)."""
    res = run(SMALL + args, cwd=tmp_path, check=False, timeout=30)
    line = error_line(res)
    assert "%s is also the %s" % (first, second) in line and "give them different names" in line, line
    assert listing(tmp_path) == []


def test_profile_that_is_not_hdf5_is_refused_in_one_line(tmp_path):
    """A .h5 profile that is not HDF5 printed HDF5's 11-line error stack before picgas's line."""
    (tmp_path / "p.h5").write_bytes(bytes(range(256)) * 12)
    res = run(SMALL + ["-pic_scene", "profile", "-pic_profile_values", "point", "-pic_profile", "p.h5", "-pic_output", "out.h5"],
              cwd=tmp_path, check=False, timeout=30)
    line = error_line(res)
    assert "-pic_profile 'p.h5' is not an HDF5 file" in line, line
    assert "HDF5-DIAG" not in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert listing(tmp_path) == ["p.h5"]
