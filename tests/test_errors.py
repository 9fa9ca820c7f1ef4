"""Bad input: the run stops before it starts with exit status != 0 and exactly one line
"picgas: error: <message>" on standard error that names the option (and the valid choices or
range), no PETSc traceback, no summary line, no output file (nor FILE.tmp) left behind, and it
does so promptly (an error raised on some ranks only must not leave the others hanging).

Every case is given -pic_output out.h5 in its own temporary directory (except the missing
directory case, which names its own path), and small valid sizes first so that a bad value that
were silently accepted would still finish quickly and be reported as a failure, not a hang.
"""
import re

import pytest

from conftest import run

TIMEOUT = 60
SMALL = ["-pic_da_grid_x", 20, "-pic_ppc", 5]  # later occurrences of an option override these

CASES = [
    # (id, options, ranks, fragments that the error line must contain)
    ("scene-unknown", ["-pic_scene", "foo"], 1, ["'foo'", "-pic_scene", "blastwave, sod, vacuum"]),
    ("scheme-unknown", ["-pic_scheme", "bar"], 1, ["'bar'", "-pic_scheme", "classic, individual"]),
    ("interp-unknown", ["-pic_interp", "cubic"], 1, ["'cubic'", "-pic_interp", "linear, quadratic"]),
    ("move-velocity-unknown", ["-pic_move_velocity", "foo"], 1, ["'foo'", "-pic_move_velocity", "average, new"]),
    ("ppc-0", ["-pic_ppc", 0], 1, ["-pic_ppc", "at least 1"]),
    ("ppc-negative", ["-pic_ppc", -1], 1, ["-pic_ppc", "at least 1"]),
    ("cells-1", ["-pic_da_grid_x", 1], 1, ["-pic_da_grid_x", "at least 2"]),
    ("cells-1-on-2-ranks", ["-pic_da_grid_x", 1], 2, ["-pic_da_grid_x"]),
    ("cells-2-on-3-ranks", ["-pic_da_grid_x", 2], 3, ["-pic_da_grid_x", "3 ranks"]),
    ("cfl-0", ["-pic_cfl", 0], 1, ["-pic_cfl", "0 < cfl < 1"]),
    ("cfl-1", ["-pic_cfl", 1], 1, ["-pic_cfl", "0 < cfl < 1"]),
    ("cfl-1.5", ["-pic_cfl", 1.5], 1, ["-pic_cfl", "0 < cfl < 1"]),
    ("gamma-1", ["-pic_gamma", 1], 1, ["-pic_gamma", "gamma > 1"]),
    ("gamma-0.5", ["-pic_gamma", 0.5], 1, ["-pic_gamma", "gamma > 1"]),
    ("visc-linear-negative", ["-pic_visc_linear", -1], 1, ["-pic_visc_linear", ">= 0"]),
    ("visc-quadratic-negative", ["-pic_visc_quadratic", -0.5], 1, ["-pic_visc_quadratic", ">= 0"]),
    ("ppc-not-a-number", ["-pic_ppc", "abc"], 1, ["-pic_ppc", "abc"]),
    ("cfl-not-a-number", ["-pic_cfl", "x"], 1, ["-pic_cfl", "'x'"]),
    ("options-file-missing", ["-options_file", "no-such-file.opts"], 1, ["-options_file", "no-such-file.opts"]),
    ("ts-type-euler", ["-pic_ts_type", "euler"], 1, ["-pic_ts_type"]),
    ("scene-unknown-on-2-ranks", ["-pic_scene", "foo"], 2, ["-pic_scene", "blastwave, sod, vacuum"]),
    ("eos-unknown", ["-pic_eos", "vdw"], 1, ["'vdw'", "-pic_eos", "ideal, stiffened"]),
    ("visc-type-unknown", ["-pic_visc_type", "foo"], 1, ["'foo'", "-pic_visc_type", "standard, none"]),
    ("pinf-negative", ["-pic_eos", "stiffened", "-pic_eos_pinf", -1], 1, ["-pic_eos_pinf", ">= 0"]),
    ("pinf-not-a-number", ["-pic_eos", "stiffened", "-pic_eos_pinf", "abc"], 1, ["-pic_eos_pinf", "'abc'"]),
    ("stiffened-vacuum-exact", ["-pic_scene", "vacuum", "-pic_eos", "stiffened", "-pic_eos_pinf", 1, "-pic_reference", "exact"], 1,
     ["vacuum", "-pic_reference none"]),
]


def check_failed_cleanly(res, fragments):
    assert res.returncode != 0, "bad input accepted:\n%s" % res.stdout
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("picgas: error:")]
    assert len(lines) == 1, "expected one 'picgas: error:' line on stderr, got:\n%s" % res.stderr
    for frag in fragments:
        assert frag in lines[0], "%r not in %r" % (frag, lines[0])
    assert "PETSC ERROR" not in res.stderr, res.stderr
    assert "(null)" not in lines[0]
    assert not [ln for ln in res.stdout.splitlines() if ln.startswith("picgas:") and "steps=" in ln], res.stdout
    return lines[0]


@pytest.mark.parametrize("args,ranks,fragments", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input(tmp_path, args, ranks, fragments):
    out = tmp_path / "out.h5"
    res = run(SMALL + args + ["-pic_output", "out.h5"], ranks=ranks, cwd=tmp_path, check=False, timeout=TIMEOUT)
    check_failed_cleanly(res, fragments)
    assert not out.exists()
    assert not (tmp_path / "out.h5.tmp").exists()
    assert not list(tmp_path.glob("*.h5*")), list(tmp_path.iterdir())


def test_unknown_name_lists_exactly_the_choices(tmp_path):
    """The message lists the registered scenes, the same as -help does."""
    res = run(SMALL + ["-pic_scene", "foo"], cwd=tmp_path, check=False, timeout=TIMEOUT)
    line = check_failed_cleanly(res, ["-pic_scene"])
    m = re.search(r"choose one of (.*?)\s*$", line)
    assert m, line
    listed = m.group(1).split(", ")
    helptext = run(SMALL + ["-help"], cwd=tmp_path, check=False, timeout=TIMEOUT).stdout
    hm = re.search(r"-pic_scene <[^>]*>:.*\(one of\) (.*?) \(PICSetScene\)", helptext)
    assert hm, "no -pic_scene line in -help"
    assert listed == hm.group(1).split()
    assert {"blastwave", "sod", "vacuum"} <= set(listed)


def test_output_into_missing_directory(tmp_path):
    target = tmp_path / "no-such-dir" / "x.h5"
    res = run(SMALL + ["-pic_output", target], cwd=tmp_path, check=False, timeout=TIMEOUT)
    check_failed_cleanly(res, ["-pic_output", str(target), "No such file or directory"])
    assert not (tmp_path / "no-such-dir").exists()
    assert list(tmp_path.iterdir()) == []


def test_output_into_missing_directory_on_2_ranks(tmp_path):
    target = tmp_path / "no-such-dir" / "x.h5"
    res = run(SMALL + ["-pic_output", target], ranks=2, cwd=tmp_path, check=False, timeout=TIMEOUT)
    check_failed_cleanly(res, ["-pic_output", str(target)])
    assert list(tmp_path.iterdir()) == []


def test_existing_output_is_not_clobbered_by_a_failed_run(tmp_path):
    """A run that fails on bad input leaves an existing file of the requested name alone."""
    out = tmp_path / "out.h5"
    out.write_bytes(b"previous result")
    res = run(SMALL + ["-pic_cfl", 2, "-pic_output", out], cwd=tmp_path, check=False, timeout=TIMEOUT)
    check_failed_cleanly(res, ["-pic_cfl"])
    assert out.read_bytes() == b"previous result"
    assert not (tmp_path / "out.h5.tmp").exists()


def test_valid_small_run_succeeds(tmp_path):
    """The SMALL options used above are themselves valid (so each failure above is caused by the
    one bad option)."""
    res = run(SMALL + ["-pic_output", "out.h5"], cwd=tmp_path, timeout=TIMEOUT)
    assert res.returncode == 0 and res.summary["cells"] == 20
    assert (tmp_path / "out.h5").exists()
