"""What a new user meets first (issue 17, "Help"): the spellings of help and version, a
positional argument, -help's listing, the TS monitor's frequency, options that reach nothing.

Each test runs the program (or the library through petsc4py) in its own temporary directory and
asserts on the exit status and the text printed.
"""
import re
import subprocess

import pytest

from conftest import BINARY, MPI_ENV, SLOW, SOURCE_DIR, command, slow_except

SMALL = ["-pic_scene", "sod", "-pic_da_grid_x", 20, "-pic_ppc", 4]
TIMEOUT = 60


def picgas(args, cwd):
    """Runs picgas with args in cwd; the CompletedProcess (text)."""
    assert BINARY.exists(), "program not found at %s (set PICGAS_BUILD_DIR)" % BINARY
    env = dict(__import__("os").environ)
    env.update(MPI_ENV)
    env.pop("PETSC_OPTIONS", None)
    return subprocess.run(command([str(a) for a in args]), cwd=str(cwd), env=env, stdin=subprocess.DEVNULL,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=TIMEOUT)


def ran(p):
    """Whether the run went to its end (the summary line)."""
    return any(ln.startswith("picgas: scene=") for ln in p.stdout.splitlines())


def one_error_line(p):
    """The single 'picgas: error:' line of a failed run"""
    assert p.returncode != 0, "accepted:\n%s\n%s" % (p.stdout, p.stderr)
    lines = [ln for ln in p.stderr.splitlines() if ln.startswith("picgas: error:")]
    assert len(lines) == 1, p.stderr
    assert "PETSC ERROR" not in p.stderr, p.stderr
    assert not ran(p), p.stdout
    return lines[0]


@pytest.mark.parametrize("word", slow_except(["-help", "-h", "--help"], "-help"))
def test_help_spellings_list_the_options_and_do_not_run(tmp_path, word):
    """-h and --help are -help: the options listed, no run (they used to run the blast wave, or
    be refused as an option with two dashes)"""
    p = picgas([word], tmp_path)
    assert p.returncode == 0, p.stderr
    assert "-pic_scene" in p.stdout and "-pic_ppc" in p.stdout
    assert "picgas: -help given: options listed above, not running" in p.stdout
    assert not ran(p)


@pytest.mark.parametrize("args,value", [(["sod"], "sod"), pytest.param(["-pic_ppc", 4, "toro1"], "toro1", marks=SLOW)])
def test_a_positional_argument_says_how_to_choose_a_scene(tmp_path, args, value):
    """picgas sod used to run the default blast wave"""
    line = one_error_line(picgas(args, tmp_path))
    assert "'%s' on the command line is neither an option nor the value of one" % value in line
    assert "-pic_scene %s" % value in line, line


@pytest.mark.parametrize("word", slow_except(["-version", "--version"], "-version"))
def test_version_names_picgas_then_petsc_and_does_not_run(tmp_path, word):
    """picgas's version (the CMake project's, with git describe of a git checkout) first, then
    PETSc's; no run"""
    p = picgas([word] + SMALL, tmp_path)
    assert p.returncode == 0, p.stderr
    lines = [ln for ln in p.stdout.splitlines() if ln.strip() and not ln.startswith("---")]
    version = re.search(r"project\(picgas VERSION ([0-9.]+)", (SOURCE_DIR / "CMakeLists.txt").read_text()).group(1)
    assert re.match(r"picgas %s( \(git [^ ]+\))?$" % re.escape(version), lines[0]), p.stdout
    assert any(ln.startswith("Petsc Release Version 3.") for ln in lines[1:]), p.stdout
    assert not ran(p), p.stdout


@pytest.mark.slow
def test_monitor_frequency_prints_every_nth_step_and_the_last(tmp_path):
    """-pic_ts_monitor_frequency 10: the lines of -pic_ts_monitor and -pic_monitor_totals at steps
    0, 10, 20, ... and at the last step (PETSc 3.18 read the option and printed every step)"""
    p = picgas(SMALL + ["-pic_ts_monitor", "-pic_monitor_totals", "-pic_ts_monitor_frequency", 10], tmp_path)
    assert p.returncode == 0, p.stderr
    steps = int(re.search(r" steps=(\d+)", p.stdout).group(1))
    assert steps > 25, p.stdout
    expect = sorted(set(range(0, steps + 1, 10)) | {steps})
    ts = [int(m.group(1)) for m in re.finditer(r"^(\d+) TS dt ", p.stdout, re.M)]
    totals = [int(m.group(1)) for m in re.finditer(r"^pic step (\d+) time ", p.stdout, re.M)]
    assert ts == expect, p.stdout
    assert totals == expect, p.stdout
    every = picgas(SMALL + ["-pic_ts_monitor"], tmp_path)
    assert [int(m.group(1)) for m in re.finditer(r"^(\d+) TS dt ", every.stdout, re.M)] == list(range(steps + 1))


def test_monitor_frequency_zero_is_refused(tmp_path):
    line = one_error_line(picgas(SMALL + ["-pic_ts_monitor", "-pic_ts_monitor_frequency", 0], tmp_path))
    assert "-pic_ts_monitor_frequency 0 is out of range" in line and "N >= 1" in line, line


def option_lines(text):
    """The option names -help lists, one per line that starts with one (in its order)"""
    return [m.group(1) for m in re.finditer(r"^\s+(-[a-z][a-z0-9_]*)[ :<\[]", text, re.M)]


def test_help_lists_what_the_run_can_use_with_its_defaults(tmp_path):
    """-help was 701 lines, 335 of them -pic_snes_*/-pic_ksp_* of solvers an explicit scheme never
    makes; -pic_da_grid_x twice; -pic_domain <0.> and -pic_ts_time_span <6.95314e-310>. Now 159
    lines (measured, blast wave): the PIC block, the few TS and DMDA options picgas reads (with
    the TS's values), the viewers of picgas's monitors."""
    p = picgas(["-help", "-pic_scene", "shuosher"], tmp_path)
    assert p.returncode == 0, p.stderr
    names = option_lines(p.stdout)
    assert len(p.stdout.splitlines()) < 250, len(p.stdout.splitlines())
    assert not [n for n in names if re.match(r"-pic_(snes|ksp|pc|sf)_", n)], names
    assert not [n for n in names if re.match(r"-(snes|ksp|is|sf|dm)_", n)], names
    assert "-pic_ts_time_span" not in names
    for once in ("-pic_da_grid_x", "-pic_ts_max_time", "-pic_domain", "-pic_ts_monitor_frequency"):
        assert names.count(once) == 1, (once, names.count(once))
    assert re.search(r"^\s+-pic_domain <-5\.?,5\.?>", p.stdout, re.M), p.stdout
    assert re.search(r"^\s+-pic_inflow_left <[^,>]+,[^,>]+,[^,>]+>", p.stdout, re.M), p.stdout
    assert re.search(r"^\s+-pic_ts_max_time <1\.8>", p.stdout, re.M), p.stdout
    assert re.search(r"^\s+-pic_ts_max_steps <2147483647>", p.stdout, re.M), p.stdout
    assert not ran(p)


@pytest.mark.slow
def test_help_leaves_petscs_general_options_to_help_all(tmp_path):
    """-help began with about 70 lines of PETSc's options for all programs (debugger, malloc,
    devices) before picgas's own; they now come with -help all only, and -help intro is PETSc's."""
    p = picgas(["-help", "-pic_scene", "sod"], tmp_path)
    assert p.returncode == 0, p.stderr
    assert "Options for all PETSc programs" not in p.stdout and "-on_error_attach_debugger" not in p.stdout
    assert "-help all" in p.stdout.splitlines()[2], p.stdout[:400]
    assert p.stdout.rstrip().splitlines()[-1] == "picgas: -help given: options listed above, not running"
    assert len(p.stdout.splitlines()) < 130, len(p.stdout.splitlines())
    full = picgas(["-help", "all", "-pic_scene", "sod"], tmp_path)
    assert full.returncode == 0, full.stderr
    assert "Options for all PETSc programs" in full.stdout
    assert set(option_lines(p.stdout)) <= set(option_lines(full.stdout))
    intro = picgas(["-help", "intro"], tmp_path)
    assert intro.returncode == 0 and "Petsc Release Version" in intro.stdout and "-pic_scene" not in intro.stdout
    assert not ran(p) and not ran(full) and not ran(intro)


@pytest.mark.parametrize("args,fragments", [
    (["-pic_ppcc", 5], ["unknown option -pic_ppcc: did you mean -pic_ppc?"]),
    pytest.param(["-pic_clf", 0.3], ["unknown option -pic_clf: did you mean -pic_cfl?"], marks=SLOW),
    pytest.param(["-pic_ts_max_tme", 0.1], ["-pic_ts_max_tme is not used by picgas's time stepper", "did you mean -pic_ts_max_time?"],
                 marks=SLOW),
    pytest.param(["-pic_zzz", 1], ["unknown option -pic_zzz: no part of this run", "-help lists the options"], marks=SLOW),
    # an option of another scheme is not a typo of itself
    pytest.param(["-pic_lagrange_predictor", 0], ["option -pic_lagrange_predictor is not read by this run: it belongs to another scene or scheme"],
                 marks=SLOW),
    pytest.param(["-ts_max_time", 0.1], ["-ts_max_time: the time stepper's options start with -pic_: did you mean -pic_ts_max_time?"],
                 marks=SLOW),
    pytest.param(["-ts_monitor"], ["did you mean -pic_ts_monitor?"], marks=SLOW),
    pytest.param(["-snes_rtol", 1e-3], ["-snes_rtol: the solvers' options start with -pic_"], marks=SLOW),
])
def test_options_that_reach_nothing_are_refused_with_a_near_name(tmp_path, args, fragments):
    """-ts_max_time 0.1 used to be ignored (the run went to t = 0.2); a typo of a -pic_ option now
    names the nearest option read (edit distance)"""
    line = one_error_line(picgas(SMALL + args, tmp_path))
    for f in fragments:
        assert f in line, line


def test_petsc_late_options_stay_allowed(tmp_path):
    p = picgas(SMALL + ["-log_view", "ascii:log.txt", "-options_left", "0", "-malloc_dump", "-info", ":vec", "-fp_trap",
                        "-viewer_hdf5_collective", "0", "-pic_output", "out.h5"], tmp_path)
    assert p.returncode == 0, p.stderr
    assert ran(p)


LIBRARY = r'''
import ctypes, sys
import petsc4py
petsc4py.init(sys.argv[:1])
from petsc4py import PETSc
PETSc.Sys.pushErrorHandler("traceback")  # the message on stderr
lib = ctypes.CDLL(sys.argv[1])
c_void_p, byref = ctypes.c_void_p, ctypes.byref
for name in ("PICCreate", "PICSetOptionsPrefix", "PICSetFromOptions", "PICSetUp", "PICDestroy", "PICSetCheckOptions", "PICGetVersion"):
    getattr(lib, name).restype = ctypes.c_int
comm = c_void_p.in_dll(lib, "PETSC_COMM_WORLD")
version = ctypes.c_char_p()
assert lib.PICGetVersion(byref(version)) == 0
print("version", version.value.decode())
opts = PETSc.Options()
for k, v in [("pic_scene", "sod"), ("pic_da_grid_x", "20"), ("pic_ppc", "4"), ("pic_ppcc", "5")]:
    opts["py_" + k] = v
for how in sys.argv[2].split(","):
    pic = c_void_p()
    assert lib.PICCreate(comm, byref(pic)) == 0
    assert lib.PICSetOptionsPrefix(pic, b"py_") == 0
    if how == "option":
        opts["py_pic_check_options"] = "0"
    assert lib.PICSetFromOptions(pic) == 0
    if how == "setter":
        assert lib.PICSetCheckOptions(pic, 0) == 0
    print(how, "setup", lib.PICSetUp(pic), flush=True)
    assert lib.PICDestroy(byref(pic)) == 0
    opts.delValue("py_pic_check_options") if how == "option" else None
'''


@pytest.mark.slow
def test_the_library_refuses_unread_options_unless_the_host_turns_the_check_off(tmp_path):
    """In a host program (here petsc4py and ctypes, the build's library) PICSetUp() refuses an
    option of the object that nothing read, naming the near one with the object's prefix; a host
    turns the check off with PICSetCheckOptions() or -<prefix>pic_check_options 0. PICGetVersion()
    gives the version picgas -version prints."""
    lib = BINARY.parent.parent / "lib" / "libpicgas.so"
    script = tmp_path / "host.py"
    script.write_text(LIBRARY)
    env = dict(__import__("os").environ)
    env.update(MPI_ENV)
    env.pop("PETSC_OPTIONS", None)
    p = subprocess.run(["/usr/bin/python3", str(script), str(lib), "default,setter,option"], cwd=str(tmp_path), env=env,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=TIMEOUT)
    assert p.returncode == 0, p.stdout + p.stderr
    res = dict(ln.split(" ", 1) for ln in p.stdout.splitlines())
    assert res["default"] != "setup 0", p.stdout
    assert "unknown option -py_pic_ppcc: did you mean -py_pic_ppc?" in p.stderr, p.stderr
    assert res["setter"] == "setup 0" and res["option"] == "setup 0", p.stdout + p.stderr
    cli = picgas(["-version"], tmp_path).stdout.splitlines()[0]
    assert res["version"] == cli, (res["version"], cli)
