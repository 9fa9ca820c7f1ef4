"""Options files and the other sources of options PETSc reads at start-up (src/cli/optfile.c,
src/cli/main.c): every -options_file (on the command line, in PETSC_OPTIONS, inside another
options file), -options_file_yaml, PETSC_OPTIONS itself and the files read by default (~/.petscrc,
./.petscrc, ./petscrc). Bad input there used to crash PETSc (a file including itself: SIGSEGV),
hang it (a FIFO) or print its 20-line traceback.

Every bad case must stop with exit status != 0 and exactly one line "picgas: error: ..." on stderr
that names the file and line (or the source), what is wrong and what is allowed; no PETSc
traceback, no Python traceback, nothing new in the run's directory (it is given -pic_output out.h5
and small valid sizes first, so that a case wrongly accepted still ends fast), and within a hang
limit. A case is one row of CASES: its files (a dict name -> text or bytes, or a function of the
run's directory), its options, its environment and the fragments of the error line (a tuple:
any one of them). HOME is a directory of its own in every run (a real ~/.petscrc must not count),
and PETSC_OPTIONS is unset unless the case sets it.

The good cases check that what the check lets through still works: an included file's options
take effect, comments, blank lines, tabs and CRLF line endings are fine, -skip_petscrc skips a bad
./.petscrc. Also here: a failed allocation is one line with its size (run under an address-space
limit), and a long message (a long path) is not cut.
"""
import os
import re
import resource
import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import (BINARY, MPI_ENV, SANITIZER, VALGRIND, check_sanitizer_logs, command, parse_summary, sanitizer_env,
                      slow_except_ids)

TIMEOUT = 30
SMALL = ["-pic_da_grid_x", 20, "-pic_ppc", 5]


def run_env(args, cwd, env=None, ranks=1, preexec_fn=None, timeout=TIMEOUT):
    """Runs picgas in cwd with HOME=cwd/home (created), no PETSC_OPTIONS and env on top of the
    environment; returns the CompletedProcess (text). Fails the test on a hang."""
    assert BINARY.exists(), "program not found at %s (set PICGAS_BUILD_DIR)" % BINARY
    full = dict(os.environ)
    full.update(MPI_ENV)
    full.pop("PETSC_OPTIONS", None)
    full.pop("PETSC_OPTIONS_YAML", None)
    home = Path(cwd) / "home"
    home.mkdir(exist_ok=True)
    full["HOME"] = str(home)
    full.update(env or {})
    logdir = None
    if SANITIZER:
        logdir = Path(cwd).parent / ("sanitizer-" + Path(cwd).name)
        logdir.mkdir(exist_ok=True)
        sanitizer_env(full, logdir)
    cmd = command([str(a) for a in args], ranks)
    try:
        p = subprocess.run(cmd, cwd=str(cwd), env=full, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, timeout=timeout, preexec_fn=preexec_fn)
    except subprocess.TimeoutExpired as exc:
        pytest.fail("picgas did not finish within %ss: %s\nstderr: %s" % (timeout, " ".join(cmd), exc.stderr))
    if logdir:
        check_sanitizer_logs(logdir, cmd)
    # bytes: a message must stay readable whatever the file held
    p.stdout = p.stdout.decode("utf-8")
    p.stderr = p.stderr.decode("utf-8")
    return p


def check_one_error_line(p, fragments):
    """The run failed with one 'picgas: error:' line holding every fragment (a tuple: one of them)."""
    assert p.returncode != 0, "bad input accepted:\n%s\n%s" % (p.stdout, p.stderr)
    assert p.returncode > 0, "killed by signal %d:\n%s" % (-p.returncode, p.stderr)
    lines = [ln for ln in p.stderr.splitlines() if ln.startswith("picgas: error:")]
    assert len(lines) == 1, "expected one 'picgas: error:' line on stderr, got:\n%s" % p.stderr
    line = lines[0]
    for frag in fragments:
        if isinstance(frag, tuple):
            assert any(f in line for f in frag), "none of %r in %r" % (frag, line)
        else:
            assert frag in line, "%r not in %r" % (frag, line)
    assert "PETSC ERROR" not in p.stderr, p.stderr
    assert "Traceback" not in p.stderr, p.stderr
    assert "(null)" not in line
    assert not [ln for ln in p.stdout.splitlines() if ln.startswith("picgas:") and "steps=" in ln], p.stdout
    return line


def listing(d):
    return sorted(str(p.relative_to(d)) for p in Path(d).rglob("*"))


# ---- the files of the cases -------------------------------------------------------------------

def _chain(n):
    """d0.opts includes d1.opts ... includes d<n>.opts (which sets -pic_da_grid_x 24)"""
    def make(d):
        for i in range(n):
            (d / ("d%d.opts" % i)).write_text("-options_file d%d.opts\n" % (i + 1))
        (d / ("d%d.opts" % n)).write_text("-pic_da_grid_x 24\n")
    return make


def _random_bytes(d):
    data = np.random.default_rng(13).integers(1, 256, 4000, dtype=np.uint8).tobytes()  # no NUL
    (d / "random.opts").write_bytes(b"\x8f" + data)


def _symlink_to_a(d):
    (d / "a.opts").write_text("-pic_ppc 5\n-options_file link.opts\n")
    os.symlink("a.opts", d / "link.opts")


def _fifo(name):
    def make(d):
        (d / name).parent.mkdir(parents=True, exist_ok=True)
        os.mkfifo(d / name)
    return make


def _directory(d):
    (d / "dir.opts").mkdir()


def _symlink_loop(name):
    def make(d):
        (d / name).parent.mkdir(parents=True, exist_ok=True)
        os.symlink(Path(name).name, d / name)
    return make


def _huge(d):
    with open(d / "huge.opts", "wb") as f:
        f.write(b"-pic_ppc 5\n")
        f.truncate(17 * 1024 * 1024)


def _unreadable(d):
    (d / "secret.opts").write_text("-pic_ppc 5\n")
    os.chmod(d / "secret.opts", 0)


LONG = "/".join(["d" * 99] * 30) + "/x.opts"  # 3006 characters


CASES = [
    # (id, files, options, environment, fragments of the error line)
    # loops and depth
    ("self-include", {"self.opts": "-pic_ppc 5\n-options_file self.opts\n"}, ["-options_file", "self.opts"], {},
     ["options file 'self.opts' line 2", "includes itself", "'self.opts' line 2 -> 'self.opts'", "cannot include itself"]),
    ("cycle-a-b-a", {"a.opts": "-pic_ppc 5\n-options_file b.opts\n", "b.opts": "# b\n-options_file a.opts\n"}, ["-options_file", "a.opts"], {},
     ["options file 'b.opts' (included by 'a.opts' line 2) line 2", "'a.opts' line 2 -> 'b.opts' line 2 -> 'a.opts'", "cannot include itself"]),
    ("cycle-through-a-symlink", _symlink_to_a, ["-options_file", "a.opts"], {}, ["'link.opts'", "includes itself"]),
    ("include-depth-20", _chain(20), ["-options_file", "d0.opts"], {}, ["nested more than 16 deep", "'d0.opts' -> 'd1.opts'", "at most 16"]),
    ("include-missing", {"a.opts": "-options_file nope.opts\n"}, ["-options_file", "a.opts"], {},
     ["options file 'a.opts' line 1", "cannot read -options_file 'nope.opts'", "No such file"]),
    ("include-without-name", {"a.opts": "-pic_ppc 5\n-options_file\n"}, ["-options_file", "a.opts"], {},
     ["options file 'a.opts' line 2", "-options_file needs a file name"]),
    # binary data
    ("random-bytes", _random_bytes, ["-options_file", "random.opts"], {},
     ["options file 'random.opts' line", ("is not an option", "control character")]),
    ("nul-bytes", {"nul.opts": b"-pic_ppc 5\n\x00\x01\x02binary\n"}, ["-options_file", "nul.opts"], {}, ["options file 'nul.opts' line 2", "NUL byte", "text"]),
    ("control-character", {"c.opts": "-pic_ppc 5\x0c\n"}, ["-options_file", "c.opts"], {}, ["line 1", "control character 0x0c"]),
    ("byte-order-mark", {"bom.opts": "\ufeff-pic_ppc 5\n"}, ["-options_file", "bom.opts"], {}, ["line 1", "byte-order mark"]),
    # grammar
    ("no-dash", {"x.opts": "# cells\npic_ppc 5\n"}, ["-options_file", "x.opts"], {},
     ["options file 'x.opts' line 2", "'pic_ppc' is not an option", "did you mean '-pic_ppc'", "'-name [value]'", "'#' starts a comment"]),
    ("two-options-on-a-line", {"x.opts": "-pic_ppc 5\n-pic_da_grid_x 20 -pic_cfl 0.3\n"}, ["-options_file", "x.opts"], {},
     ["line 2", "two options on one line ('-pic_da_grid_x 20 -pic_cfl 0.3')", "one option per line"]),
    ("two-values", {"x.opts": "-pic_domain 0 1\n"}, ["-options_file", "x.opts"], {}, ["line 1", "more than one value for -pic_domain", "quote a value"]),
    ("equals-spaced", {"x.opts": "\n\n-pic_ppc = 5\n"}, ["-options_file", "x.opts"], {},
     ["options file 'x.opts' line 3", "'-pic_ppc = 5'", "without '='", "(-pic_ppc 5)"]),
    ("equals-joined", {"x.opts": "-pic_ppc=5\n"}, ["-options_file", "x.opts"], {}, ["'-pic_ppc=5'", "without '='", "(-pic_ppc 5)"]),
    ("equals-before-value", {"x.opts": "-pic_ppc =5\n"}, ["-options_file", "x.opts"], {}, ["without '='", "(-pic_ppc 5)"]),
    ("equals-after-name", {"x.opts": "-pic_ppc= 5\n"}, ["-options_file", "x.opts"], {}, ["without '='", "(-pic_ppc 5)"]),
    ("alias-one-name", {"x.opts": "alias -pic_x\n"}, ["-options_file", "x.opts"], {}, ["line 1", "'alias -pic_x'", "alias -newname -oldname"]),
    ("alias-no-dash", {"x.opts": "alias cells -pic_da_grid_x\n"}, ["-options_file", "x.opts"], {}, ["'alias cells -pic_da_grid_x'", "alias -newname -oldname"]),
    ("key-digit", {"x.opts": "-1abc 3\n"}, ["-options_file", "x.opts"], {}, ["line 1", "'-1abc' is not an option name", "a letter"]),
    ("key-dash-alone", {"x.opts": "-pic_ppc 5\n-\n"}, ["-options_file", "x.opts"], {}, ["line 2", "'-' is not an option name"]),
    ("key-a-number", {"x.opts": "-pic_ppc\n-5\n"}, ["-options_file", "x.opts"], {}, ["line 2", "'-5' is a number", "on the line of its option"]),
    ("hash-inside-quotes", {"x.opts": '-pic_output "a#b.h5"\n'}, ["-options_file", "x.opts"], {}, ["line 1", "'#' inside quotes"]),
    ("quote-inside-value", {"x.opts": '-pic_output a"b.h5\n'}, ["-options_file", "x.opts"], {}, ["line 1", "inside a value"]),
    ("prefix-pop-without-push", {"x.opts": "-prefix_pop\n"}, ["-options_file", "x.opts"], {}, ["line 1", "-prefix_pop without a -prefix_push"]),
    # not a regular file, unreadable, too big
    ("fifo", _fifo("fifo.opts"), ["-options_file", "fifo.opts"], {}, ["-options_file 'fifo.opts'", "FIFO", "not a regular file"]),
    ("fifo-included", lambda d: (_fifo("fifo.opts")(d), (d / "a.opts").write_text("-options_file fifo.opts\n")), ["-options_file", "a.opts"], {},
     ["options file 'a.opts' line 1", "FIFO", "not a regular file"]),
    ("directory", _directory, ["-options_file", "dir.opts"], {}, ["-options_file 'dir.opts'", "a directory, not a regular file"]),
    ("symlink-loop", _symlink_loop("loop.opts"), ["-options_file", "loop.opts"], {},
     ["cannot read -options_file 'loop.opts'", "Too many levels of symbolic links"]),
    pytest.param("unreadable", _unreadable, ["-options_file", "secret.opts"], {}, ["cannot read -options_file 'secret.opts'", "Permission denied"],
                 marks=pytest.mark.skipif(os.geteuid() == 0, reason="root reads a file of mode 000 (the symlink-loop case is the unreadable file here)")),
    ("huge", _huge, ["-options_file", "huge.opts"], {}, ["-options_file 'huge.opts' is 17.0 MiB", "at most 16 MiB"]),
    ("long-missing-path", {}, ["-options_file", LONG], {}, ["cannot read -options_file '%s'" % LONG, "No such file"]),
    ("name-brace-unclosed", {}, ["-options_file", "a${b.opts"], {}, ["-options_file 'a${b.opts'", "'${' without a closing '}'"]),
    ("name-variable-unset", {}, ["-options_file", "${PICGAS_NO_SUCH_VARIABLE}/a.opts"], {}, ["no environment variable PICGAS_NO_SUCH_VARIABLE"]),
    # the command line
    ("command-line-equals", {}, ["-pic_ppc=5"], {}, ["command line", "'-pic_ppc=5'", "(-pic_ppc 5)"]),
    ("command-line-stray-file", {"run.opts": "-pic_ppc 5\n"}, ["run.opts"], {}, ["'run.opts' on the command line", "-options_file run.opts"]),
    ("command-line-no-file-name", {}, ["-options_file"], {}, ["-options_file needs a file name"]),
    # PETSC_OPTIONS
    ("petsc-options-missing-file", {}, [], {"PETSC_OPTIONS": "-pic_cfl 0.3 -options_file nope.opts"},
     ["PETSC_OPTIONS", "cannot read -options_file 'nope.opts'", "No such file"]),
    ("petsc-options-no-file-name", {}, [], {"PETSC_OPTIONS": "-pic_cfl 0.3 -options_file"}, ["PETSC_OPTIONS", "-options_file needs a file name"]),
    ("petsc-options-self-include", {"self.opts": "-options_file self.opts\n"}, [], {"PETSC_OPTIONS": "-options_file self.opts"},
     ["options file 'self.opts' (named in PETSC_OPTIONS) line 1", "includes itself"]),
    ("petsc-options-bad-file", {"x.opts": "-pic_ppc = 5\n"}, [], {"PETSC_OPTIONS": "-options_file x.opts"},
     ["options file 'x.opts' (named in PETSC_OPTIONS) line 1", "without '='"]),
    ("petsc-options-newline", {}, [], {"PETSC_OPTIONS": "-pic_cfl 0.3\n-pic_ppc 5"}, ["PETSC_OPTIONS", "control character 0x0a"]),
    # the files read by default
    ("dot-petscrc", {".petscrc": "-pic_ppc 5\njunk here\n"}, [], {},
     ["options file '.petscrc'", "-skip_petscrc", "line 2", "'junk' is not an option"]),
    ("petscrc", {"petscrc": "-pic_ppc = 5\n"}, [], {}, ["options file 'petscrc'", "-skip_petscrc", "without '='"]),
    ("home-petscrc", {"home/.petscrc": "-pic_ppc 5 -pic_cfl 0.3\n"}, [], {}, ["home/.petscrc'", "-skip_petscrc", "line 1", "two options on one line"]),
    ("home-petscrc-fifo", _fifo("home/.petscrc"), [], {}, ["home/.petscrc'", "FIFO"]),
    ("home-petscrc-unreadable", _symlink_loop("home/.petscrc"), [], {}, ["cannot read options file", "home/.petscrc'", "Too many levels of symbolic links"]),
    ("home-petscrc-self-include", lambda d: (d / "home").mkdir(exist_ok=True) or (d / "home" / ".petscrc").write_text("-options_file %s/home/.petscrc\n" % d), [], {},
     ["home/.petscrc", "includes itself"]),
    # a file the run would write over an options file it read (by device and inode)
    ("output-is-the-options-file", {"run.opts": "-pic_ppc 5\n"}, ["-options_file", "run.opts", "-pic_output", "run.opts"], {},
     ["-pic_output 'run.opts' is also the -options_file file 'run.opts'", "a run never writes over a file it reads"]),
    ("checkpoint-is-the-options-file", {"run.opts": "-pic_ppc 5\n"}, ["-options_file", "run.opts", "-pic_checkpoint_file", "run.opts"], {},
     ["-pic_checkpoint_file 'run.opts' is also the -options_file file 'run.opts'", "give -pic_checkpoint_file another name"]),
    ("output-is-an-included-options-file", {"a.opts": "-options_file b.opts\n", "b.opts": "-pic_ppc 5\n"},
     ["-options_file", "a.opts", "-pic_output", "b.opts"], {}, ["-pic_output 'b.opts' is also the -options_file file 'b.opts'"]),
    ("output-is-the-options-file-through-a-link", lambda d: ((d / "run.opts").write_text("-pic_ppc 5\n"), os.symlink("run.opts", str(d / "lnk.opts"))),
     ["-options_file", "run.opts", "-pic_output", "lnk.opts"], {}, ["-pic_output 'lnk.opts' is also the -options_file file 'run.opts'"]),
    ("output-is-dot-petscrc", {".petscrc": "-pic_ppc 5\n"}, ["-pic_output", ".petscrc"], {},
     ["-pic_output '.petscrc' is also the options file '.petscrc' (read at start-up)"]),
    # options that reach nothing (src/cli/main.c, after the set-up)
    ("ts-option-without-its-prefix", {}, ["-ts_max_steps", 3], {},
     ["-ts_max_steps: the time stepper's options start with -pic_: did you mean -pic_ts_max_steps?"]),
    ("da-option-without-its-prefix", {}, ["-da_grid_x", 40], {}, ["-da_grid_x: the grid's (DMDA) options start with -pic_: did you mean -pic_da_grid_x?"]),
    ("vec-option-without-its-prefix", {}, ["-vec_type", "mpi"], {}, ["-vec_type:", "did you mean -pic_vec_type?"]),
    ("two-dashes", {}, ["--pic_cfl", 0.1], {}, ["--pic_cfl: options take one dash: -pic_cfl"]),
    ("two-dashes-in-a-file", {"x.opts": "--pic_ppc 4\n"}, ["-options_file", "x.opts"], {}, ["--pic_ppc: options take one dash: -pic_ppc"]),
    # what PETSc refuses after the check: one line all the same
    ("yaml-malformed", {"bad.yaml": "pic_ppc: [\n"}, ["-options_file", "bad.yaml"], {}, ["PETSc initialisation", "YAML"]),
    ("skip-petscrc-not-a-bool", {}, ["-skip_petscrc", "maybe"], {}, ["Unknown logical value: maybe"]),
]


def _make(d, files):
    if callable(files):
        files(d)
        return
    for name, text in files.items():
        p = d / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(text, bytes):
            p.write_bytes(text)
        else:
            p.write_text(text, newline="")


@pytest.mark.parametrize("files,args,env,fragments", slow_except_ids(CASES, "self-include", "fifo"))
def test_bad_options_source(tmp_path, files, args, env, fragments):
    (tmp_path / "home").mkdir(exist_ok=True)
    _make(tmp_path, files)
    before = listing(tmp_path)
    p = run_env(SMALL + ["-pic_output", "out.h5"] + args, tmp_path, env=env)
    check_one_error_line(p, [f.replace("TMP", str(tmp_path)) for f in fragments if isinstance(f, str)] +
                         [f for f in fragments if isinstance(f, tuple)])
    assert listing(tmp_path) == before
    assert not (tmp_path / "out.h5").exists() and not (tmp_path / "out.h5.tmp").exists()


@pytest.mark.slow
def test_bad_options_file_on_2_ranks(tmp_path):
    """The check runs on rank 0 (where PETSc reads the files): one line, every rank ends."""
    (tmp_path / "self.opts").write_text("-options_file self.opts\n")
    p = run_env(SMALL + ["-pic_output", "out.h5", "-options_file", "self.opts"], tmp_path, ranks=2)
    check_one_error_line(p, ["options file 'self.opts' line 1", "includes itself"])
    assert not (tmp_path / "out.h5").exists()


# ---- what the check lets through ----------------------------------------------------------

GOOD = [
    # (id, files, options, environment, summary items expected). The command line comes after
    # the files read by default and PETSC_OPTIONS (and wins), so those cases give no sizes there.
    ("include", {"main.opts": "# the scene\n-options_file cells.opts\n-pic_scene sod\n", "cells.opts": "-pic_da_grid_x 30\n-pic_ppc 4\n"},
     SMALL + ["-options_file", "main.opts"], {}, {"cells": 30, "ppc": 4, "scene": "sod"}),
    ("comments-blanks-tabs-crlf", {"x.opts": "# a comment\r\n\r\n   \r\n-pic_da_grid_x 26\r\n\t-pic_ppc\t3   # three\r\n#-pic_ppc 9\r\n"},
     SMALL + ["-options_file", "x.opts"], {}, {"cells": 26, "ppc": 3}),
    ("no-newline-at-end", {"x.opts": "-pic_da_grid_x 22"}, SMALL + ["-options_file", "x.opts"], {}, {"cells": 22}),
    ("same-file-twice-not-a-loop", {"a.opts": "-options_file c.opts\n-options_file b.opts\n", "b.opts": "-options_file c.opts\n-pic_ppc 3\n",
                                    "c.opts": "-pic_da_grid_x 28\n"}, SMALL + ["-options_file", "a.opts"], {}, {"cells": 28, "ppc": 3}),
    ("include-depth-16", _chain(15), SMALL + ["-options_file", "d0.opts"], {}, {"cells": 24}),
    ("alias", {"x.opts": "alias -cells -pic_da_grid_x\n-cells 32\n"}, SMALL + ["-options_file", "x.opts"], {}, {"cells": 32}),
    ("yaml", {"x.yaml": "pic_da_grid_x: 34\npic_ppc: 3\n"}, SMALL + ["-options_file", "x.yaml"], {}, {"cells": 34, "ppc": 3}),
    ("skip-petscrc", {".petscrc": "junk\n", "petscrc": "-pic_ppc = 5\n"}, SMALL + ["-skip_petscrc"], {}, {"cells": 20}),
    ("home-petscrc", {"home/.petscrc": "# mine\n-pic_da_grid_x 36\n-pic_ppc 3\n"}, [], {}, {"cells": 36, "ppc": 3}),
    ("dot-petscrc", {".petscrc": "-pic_da_grid_x 42\n-pic_ppc 3\n"}, [], {}, {"cells": 42, "ppc": 3}),
    ("dot-petscrc-directory", lambda d: (d / ".petscrc").mkdir(), SMALL, {}, {"cells": 20}),
    ("petsc-options", {"x.opts": "-pic_da_grid_x 38\n"}, [], {"PETSC_OPTIONS": " -pic_ppc 3  -options_file x.opts "}, {"cells": 38, "ppc": 3}),
    ("name-variable", {"x.opts": "-pic_da_grid_x 40\n"}, SMALL + ["-options_file", "${PICGAS_TEST_DIR}/x.opts"], {"PICGAS_TEST_DIR": "TMP"}, {"cells": 40}),
    # PETSc's own options read at the end stay allowed (not in the families of -pic_ objects)
    ("petsc-late-options", {}, SMALL + ["-malloc_dump", "-options_left", "0"], {}, {"cells": 20}),
    # the checkpoint file may be an existing file that is not an options file
    ("options-file-beside-the-output", {"run.opts": "-pic_da_grid_x 24\n"}, SMALL + ["-options_file", "run.opts"], {}, {"cells": 24}),
]


@pytest.mark.parametrize("files,args,env,expect", slow_except_ids(GOOD, "include"))
def test_good_options_source(tmp_path, files, args, env, expect):
    (tmp_path / "home").mkdir(exist_ok=True)
    _make(tmp_path, files)
    env = {k: v.replace("TMP", str(tmp_path)) for k, v in env.items()}
    p = run_env(["-pic_output", "out.h5"] + args, tmp_path, env=env)
    assert p.returncode == 0, "run failed:\n%s\n%s" % (p.stdout, p.stderr)
    summary = parse_summary(p.stdout)
    for k, v in expect.items():
        assert summary[k] == v, (k, summary[k], v)
    assert (tmp_path / "out.h5").exists()


@pytest.mark.slow
def test_quoted_value_with_a_blank(tmp_path):
    """A value in quotes keeps its blank (the output file's name here)."""
    (tmp_path / "x.opts").write_text('-pic_output "my out.h5"\n')
    p = run_env(SMALL + ["-options_file", "x.opts"], tmp_path)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "my out.h5").exists()


# ---- out of memory, long messages -------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.skipif(VALGRIND or SANITIZER, reason="an address-space limit and the sanitizers' or valgrind's own mappings do not mix")
def test_out_of_memory_is_one_line_with_the_size(tmp_path):
    """An allocation that fails (here the Lagrangian scheme's grid of 5e6 cells under a 1 GiB
    address-space limit, which PETSc and Open MPI start within) is one line that says how much
    was asked for, where, and what to do."""
    limit = 1 << 30

    def limit_address_space():
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    small = run_env(["-pic_scene", "sod", "-pic_scheme", "lagrange", "-pic_da_grid_x", 20, "-pic_ppc", 1, "-pic_output", "small.h5"],
                    tmp_path, preexec_fn=limit_address_space)
    assert small.returncode == 0, "a small run does not start under the limit:\n%s" % small.stderr
    before = listing(tmp_path)
    p = run_env(["-pic_scene", "sod", "-pic_scheme", "lagrange", "-pic_da_grid_x", 5000000, "-pic_ppc", 1, "-pic_output", "out.h5"],
                tmp_path, preexec_fn=limit_address_space, timeout=60)
    line = check_one_error_line(p, ["out of memory", "fewer", "more MPI ranks"])
    m = re.search(r"a request for (\d+) bytes \((\d+\.\d) (MiB|GiB)\) failed in (\w+)", line)
    assert m, line
    nbytes, shown, unit = int(m.group(1)), float(m.group(2)), m.group(3)
    assert nbytes > 1 << 20
    assert abs(nbytes / (1 << (20 if unit == "MiB" else 30)) - shown) <= 0.05
    assert not m.group(4).startswith("PetscMalloc"), line
    assert listing(tmp_path) == before


@pytest.mark.slow
def test_long_message_is_not_cut(tmp_path):
    """A message of the library longer than 1024 characters (a long -pic_output path in a
    missing directory) reaches the error line whole."""
    target = str(tmp_path) + "/" + "/".join(["d" * 97] * 11)
    target = target[:994] + "/x.h5"  # 999 characters: -pic_output takes at most 1000
    assert len(target) == 999
    p = run_env(SMALL + ["-pic_output", target], tmp_path)
    line = check_one_error_line(p, ["-pic_output", "'%s'" % target, "No such file or directory"])
    assert len(line) > 1024


# ---- standard output ------------------------------------------------------------------------

def _stdout_pipe_closed(d):
    """A pipe whose reader is gone (picgas ... | head -1 after head has ended)."""
    r, w = os.pipe()
    os.close(r)
    return w


def _stdout_full(d):
    if os.geteuid() != 0:
        pytest.skip("mknod of a character device needs root")
    os.mknod(str(d / "full"), 0o666 | 0o020000, os.makedev(1, 7))  # like /dev/full
    return os.open(str(d / "full"), os.O_WRONLY)


STDOUT_FAULTS = [
    # (id, the descriptor given as standard output (None: closed), the cause in the message)
    ("pipe-without-reader", _stdout_pipe_closed, "Broken pipe"),
    ("full-device", _stdout_full, "No space left on device"),
    ("closed", None, "Bad file descriptor"),
]


@pytest.mark.slow
@pytest.mark.parametrize("make,cause", [c[1:] for c in STDOUT_FAULTS], ids=[c[0] for c in STDOUT_FAULTS])
def test_standard_output_that_cannot_be_written(tmp_path, make, cause):
    """SIGPIPE is ignored: the run goes on, writes its output, and says in one line that the
    summary could not be written (exit status 1). Also a full device and a closed stdout."""
    fd = make(tmp_path) if make else None
    full = dict(os.environ)
    full.update(MPI_ENV)
    full.pop("PETSC_OPTIONS", None)
    (tmp_path / "home").mkdir()
    full["HOME"] = str(tmp_path / "home")
    cmd = command([str(a) for a in SMALL + ["-pic_ts_monitor", "-pic_output", "out.h5"]], 1)

    def child():
        if fd is None:
            os.close(1)

    try:
        p = subprocess.run(cmd, cwd=str(tmp_path), env=full, stdin=subprocess.DEVNULL, stdout=fd if fd is not None else None,
                           stderr=subprocess.PIPE, timeout=TIMEOUT, preexec_fn=child, text=True)
    finally:
        if fd is not None:
            os.close(fd)
    assert p.returncode == 1, (p.returncode, p.stderr)
    lines = [ln for ln in p.stderr.splitlines() if ln.startswith("picgas: error:")]
    assert lines == ["picgas: error: cannot write the summary to standard output: %s; the output 'out.h5' is complete" % cause], p.stderr
    assert "PETSC ERROR" not in p.stderr and "MPI_ABORT" not in p.stderr, p.stderr
    import h5py
    with h5py.File(str(tmp_path / "out.h5"), "r") as f:
        st = f.attrs["status"]
        assert (st.decode() if isinstance(st, bytes) else st) == "complete"
        assert f["grid"]["rho"].shape == (20,)


# ---- signals the program catches outside PICSolve() and during it --------------------------

@pytest.mark.slow
@pytest.mark.parametrize("sig", ["SIGQUIT", "SIGUSR1", "SIGUSR2", "SIGALRM", "SIGXCPU"])
def test_other_signals_do_not_kill_the_run_silently(tmp_path, sig):
    """A signal batch systems send (SIGXCPU for a CPU-time limit, SIGUSR1/2, SIGALRM) or SIGQUIT
    in the middle of the steps: no PETSc trace, no death by the signal, no temporary left; the
    program says what it did (a checkpoint, or a notice that the run finished)."""
    import signal as _signal
    full = dict(os.environ)
    full.update(MPI_ENV)
    full.pop("PETSC_OPTIONS", None)
    (tmp_path / "home").mkdir()
    full["HOME"] = str(tmp_path / "home")
    cmd = command([str(a) for a in SMALL + ["-pic_ts_monitor", "-pic_test_sleep", 0.05, "-pic_output", "out.h5"]], 1)
    p = subprocess.Popen(cmd, cwd=str(tmp_path), env=full, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        for _ in range(3):
            assert " TS dt " in p.stdout.readline()
        os.kill(p.pid, getattr(_signal, sig))
        out, err = p.communicate(timeout=TIMEOUT)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode >= 0, "killed by %s:\n%s" % (sig, err)
    assert "PETSC ERROR" not in err, err
    assert sig in err + out, (out, err)
    assert not [q for q in tmp_path.rglob("*") if q.name.endswith(".tmp")]
