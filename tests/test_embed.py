"""Embedding: the installed library as a larger code uses it.

A fresh "cmake --install" of this build into a temporary prefix; examples/embed (its own
CMakeLists.txt, find_package(picgas) -> picgas::picgas) is configured and built against that
prefix only, and also compiled with pkg-config (picgas.pc). The host program (examples/embed/
host.c) registers its own EOS (noble_abel, p = (gamma-1) rho e / (1 - b rho)) and scene
(host_sod), runs two PIC objects with the prefixes left_ and right_ in one process, on two
sub-communicators with -embed_split, drives them with its own PICStep() loop (or PICSolve()),
watches them with its own monitor, reads the results through the API and writes HDF5. The
outputs are read with petsc4py (Viewer HDF5 + Vec.load) and compared with the command-line runs
of the same options.
"""
import re
from pathlib import Path

import numpy as np
import pytest

from conftest import SOURCE_DIR, build_example, command, linked_picgas, load, petsc_load_grid, run, run_and_load, sh

FIELDS = ("rho", "u", "e", "p")
VERSION = "0.2.0"
# small runs: left is the host's sod tube with noble_abel (b = 0: the ideal gas), right water
SMALL = ["-left_pic_da_grid_x", 100, "-left_pic_ppc", 20, "-left_pic_eos_covolume", 0,
         "-right_pic_da_grid_x", 100, "-right_pic_ppc", 20]
# the host's left object has a registered EOS, whose individual scheme defaults to the mass average
# and the mass exchange (the volume rules are a stiffened gas's): the CLI's sod with the same rules
CLI_LEFT = ["-pic_scene", "sod", "-pic_da_grid_x", 100, "-pic_ppc", 20, "-pic_pressure_average", "mass",
            "-pic_energy_exchange", "mass"]
# the classic scheme has no such rules (naming them with it is an error)
CLI_LEFT_CLASSIC = ["-pic_scene", "sod", "-pic_da_grid_x", 100, "-pic_ppc", 20, "-pic_scheme", "classic"]
CLI_RIGHT = ["-pic_scene", "water", "-pic_da_grid_x", 100, "-pic_ppc", 20]


@pytest.fixture(scope="module")
def host(install_prefix, tmp_path_factory):
    """examples/embed configured and built against the fresh prefix, outside the source tree."""
    return build_example("embed", "picgas-embed", install_prefix, tmp_path_factory)


def run_host(host, args, cwd, ranks=1, check=True):
    p = sh(command(args, ranks, host["exe"]), cwd=cwd)
    if check:
        assert p.returncode == 0, "picgas-embed failed:\n%s\n%s" % (p.stdout, p.stderr)
    lines = {}
    for ln in p.stdout.splitlines():
        if ln.startswith("embed:"):
            d = dict(tok.split("=", 1) for tok in ln.split()[1:])
            lines[d["object"]] = d
    return p, lines


def test_the_install_tree(install_prefix, tmp_path):
    """Library, header, CMake package, pkg-config file and program; the installed program uses
    the installed library and runs."""
    for f in ("include/picgas.h", "lib/libpicgas.so", "lib/cmake/picgas/picgasConfig.cmake",
              "lib/cmake/picgas/picgasConfigVersion.cmake", "lib/cmake/picgas/picgasTargets.cmake",
              "lib/pkgconfig/picgas.pc", "bin/picgas"):
        assert (install_prefix / f).exists(), f
    env = {"PKG_CONFIG_PATH": str(install_prefix / "lib" / "pkgconfig")}
    p = sh(["pkg-config", "--modversion", "picgas"], env=env)
    assert p.returncode == 0 and p.stdout.strip() == VERSION, p.stdout + p.stderr
    p = sh(["pkg-config", "--cflags", "--libs", "picgas"], env=env)
    assert "-I%s" % (install_prefix / "include") in p.stdout and "-lpicgas" in p.stdout and "-lpetsc" in p.stdout
    exe = install_prefix / "bin" / "picgas"
    assert linked_picgas(exe).parent == (install_prefix / "lib").resolve()
    res = run(["-pic_scene", "sod", "-pic_da_grid_x", 40, "-pic_ppc", 5], cwd=tmp_path, binary=exe)
    assert res.summary["mass_rel_change"] == 0.0 and res.summary["time"] == 0.2


@pytest.mark.slow
def test_the_example_builds_against_the_install_only(host):
    """find_package found the package in the fresh prefix (not the build tree), and the host
    links the installed library."""
    cache = (host["build"] / "CMakeCache.txt").read_text()
    m = re.search(r"^picgas_DIR:PATH=(.*)$", cache, re.M)
    assert m and Path(m.group(1)).resolve() == (host["prefix"] / "lib" / "cmake" / "picgas").resolve(), m and m.group(1)
    assert linked_picgas(host["exe"]).parent == (host["prefix"] / "lib").resolve()


@pytest.mark.slow
def test_pkg_config_build_gives_the_same_program(host, tmp_path):
    """mpicc host.c $(pkg-config --cflags --libs picgas) builds the same host: same results."""
    env = {"PKG_CONFIG_PATH": str(host["prefix"] / "lib" / "pkgconfig")}
    flags = sh(["pkg-config", "--cflags", "--libs", "picgas"], env=env).stdout.split()
    exe = tmp_path / "embed-pc"
    p = sh(["mpicc", "-O2", SOURCE_DIR / "examples" / "embed" / "host.c", "-o", exe] + flags + ["-Wl,-rpath,%s" % (host["prefix"] / "lib"), "-lm"])
    assert p.returncode == 0, p.stderr
    args = ["-left_pic_da_grid_x", 40, "-left_pic_ppc", 5, "-right_pic_da_grid_x", 40, "-right_pic_ppc", 5]
    _, a = run_host(dict(host, exe=exe), args, tmp_path)
    _, b = run_host(host, args, tmp_path)
    assert a == b and set(a) == {"left", "right"}


@pytest.fixture(scope="module")
def two(host, tmp_path_factory):
    """One process, both objects, the host's own PICStep loop; and the CLI runs of the same
    options; outputs read with petsc4py."""
    d = tmp_path_factory.mktemp("two")
    p, lines = run_host(host, SMALL + ["-embed_output_left", "left.h5", "-embed_output_right", "right.h5"], d)
    run_and_load(CLI_LEFT, d, name="cli_left.h5")
    run_and_load(CLI_LEFT_CLASSIC, d, name="cli_left_classic.h5")
    run_and_load(CLI_RIGHT, d, name="cli_right.h5")
    return dict(dir=d, lines=lines, stdout=p.stdout)


@pytest.mark.slow
def test_two_objects_report_through_the_api(two):
    lines = two["lines"]
    assert set(lines) == {"left", "right"}
    left, right = lines["left"], lines["right"]
    assert (left["scene"], left["eos"], left["scheme"]) == ("host_sod", "noble_abel", "individual")
    assert (right["scene"], right["eos"], right["scheme"]) == ("water", "stiffened", "individual")
    assert float(left["time"]) == 0.2 and float(right["time"]) == 0.15
    for o in (left, right):
        assert int(o["particles"]) == 100 * 20
        assert float(o["mass_change"]) == 0.0 and abs(float(o["energy_change"])) < 1e-13
        # the host's monitor saw step 0 and every step, once each, in order
        assert int(o["monitor_calls"]) == int(o["steps"]) + 1
    # what the host read with PICGetCellField() is what the HDF5 output holds
    for name in ("left", "right"):
        rho = petsc_load_grid(two["dir"] / ("%s.h5" % name), ["rho"])["rho"]
        assert float(lines[name]["rho_min"]) == pytest.approx(rho.min(), rel=1e-9)
        assert float(lines[name]["rho_max"]) == pytest.approx(rho.max(), rel=1e-9)


@pytest.mark.slow
def test_right_object_equals_the_command_line_run(two):
    """The built-in water tube in the host, read with petsc4py, is the command-line run, bit
    for bit (same options, same code, same rank count)."""
    a = petsc_load_grid(two["dir"] / "right.h5")
    b = petsc_load_grid(two["dir"] / "cli_right.h5")
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    assert load(two["dir"] / "right.h5").attrs["steps"] == load(two["dir"] / "cli_right.h5").attrs["steps"]


@pytest.mark.slow
def test_host_scene_and_eos_equal_the_builtins(two, host, tmp_path):
    """host_sod with noble_abel at b = 0 is Sod's tube in an ideal gas through the host's own
    scene and array EOS: with the individual scheme (particle pressures by one EOS call per
    step) the same as the CLI's sod to round-off; with the classic scheme bit for bit."""
    a = petsc_load_grid(two["dir"] / "left.h5")
    b = petsc_load_grid(two["dir"] / "cli_left.h5")
    for k in FIELDS:
        assert np.max(np.abs(a[k] - b[k])) <= 1e-10 * np.max(np.abs(b[k])), k
    run_host(host, SMALL + ["-left_pic_scheme", "classic", "-embed_output_left", "lc.h5"], tmp_path)
    a = petsc_load_grid(tmp_path / "lc.h5")
    b = petsc_load_grid(two["dir"] / "cli_left_classic.h5")
    for k in a:
        assert np.array_equal(a[k], b[k]), k


@pytest.mark.slow
def test_prefixes_keep_the_objects_apart(two, host, tmp_path):
    """Options of one prefix change that object only; each object's monitor lines carry its
    prefix."""
    _, lines = run_host(host, SMALL + ["-left_pic_ppc", 10, "-right_pic_da_grid_x", 60, "-left_pic_host_sod_left_pressure", 2,
                                        "-left_pic_monitor_totals", "-embed_output_right", "right.h5"], tmp_path)
    assert int(lines["left"]["particles"]) == 100 * 10 and int(lines["right"]["particles"]) == 60 * 20
    p, lines = run_host(host, SMALL + ["-left_pic_host_sod_left_pressure", 2, "-left_pic_monitor_totals",
                                       "-embed_output_right", "right.h5"], tmp_path)
    steps = int(lines["left"]["steps"])
    assert len([ln for ln in p.stdout.splitlines() if ln.startswith("left_pic step")]) == steps + 1
    assert "right_pic step" not in p.stdout
    assert steps != int(two["lines"]["left"]["steps"])  # the left pressure 2 changed the left tube
    a, b = petsc_load_grid(tmp_path / "right.h5"), petsc_load_grid(two["dir"] / "right.h5")
    for k in a:
        assert np.array_equal(a[k], b[k]), k  # and not the right one


@pytest.mark.slow
def test_step_loop_equals_solve(two, host, tmp_path):
    """PICSolve() gives what the host's loop of PICStep() gives, bit for bit."""
    _, lines = run_host(host, SMALL + ["-embed_solve", "-embed_output_left", "l.h5", "-embed_output_right", "r.h5"], tmp_path)
    for name in ("left", "right"):
        assert lines[name]["steps"] == two["lines"][name]["steps"]
        assert int(lines[name]["monitor_calls"]) == int(lines[name]["steps"]) + 1
        a, b = petsc_load_grid(tmp_path / ("%s.h5" % name[0])), petsc_load_grid(two["dir"] / ("%s.h5" % name))
        for k in a:
            assert np.array_equal(a[k], b[k]), (name, k)


@pytest.mark.slow
@pytest.mark.parametrize("ranks,split", [(2, True), (4, True), (2, False)])
def test_sub_communicators(two, host, tmp_path, ranks, split):
    """-embed_split: the first half of the ranks runs left, the second right, each on its own
    sub-communicator. On 2 ranks each object has one rank: the single-process run bit for bit;
    on 4 ranks (2 each), and without the split on 2 ranks (both objects on both ranks), the
    same to round-off."""
    args = SMALL + ["-embed_output_left", "left.h5", "-embed_output_right", "right.h5"] + (["-embed_split"] if split else [])
    _, lines = run_host(host, args, tmp_path, ranks=ranks)
    per = ranks // 2 if split else ranks
    assert set(lines) == {"left", "right"}
    for name in ("left", "right"):
        assert int(lines[name]["ranks"]) == per
        assert lines[name]["steps"] == two["lines"][name]["steps"]
        assert float(lines[name]["mass_change"]) == 0.0
        a, b = petsc_load_grid(tmp_path / ("%s.h5" % name)), petsc_load_grid(two["dir"] / ("%s.h5" % name))
        for k in FIELDS:
            if per == 1:
                assert np.array_equal(a[k], b[k]), (name, k)
            else:
                assert np.max(np.abs(a[k] - b[k])) <= 1e-10 * np.max(np.abs(b[k])), (name, k)


@pytest.mark.slow
def test_host_eos_against_the_lagrangian_scheme(host, tmp_path):
    """The covolume gas with b = 0.3, its only reference a fine Lagrangian run (the exact
    Riemann solution is the ideal gas's). Density of the PIC run (200 cells x 50) against the
    Lagrangian run (800 cells, averaged to 200): measured L1 5.7e-3; against the b = 0 gas's
    Lagrangian run 3.1e-2, so the host's EOS really is the one used. Mass exact, energy to
    round-off, in both schemes."""
    base = ["-right_pic_da_grid_x", 20, "-right_pic_ppc", 5]
    res = {}
    for tag, opts in (("pic", ["-left_pic_eos_covolume", 0.3]),
                      ("lag", ["-left_pic_eos_covolume", 0.3, "-left_pic_scheme", "lagrange", "-left_pic_da_grid_x", 800]),
                      ("lag0", ["-left_pic_eos_covolume", 0, "-left_pic_scheme", "lagrange", "-left_pic_da_grid_x", 800])):
        _, lines = run_host(host, base + opts + ["-embed_output_left", tag + ".h5"], tmp_path)
        assert float(lines["left"]["mass_change"]) == 0.0 and abs(float(lines["left"]["energy_change"])) < 1e-13
        res[tag] = petsc_load_grid(tmp_path / (tag + ".h5"), ["rho"])["rho"]
    pic = res["pic"]
    l1 = lambda ref: float(np.mean(np.abs(pic - ref.reshape(pic.size, -1).mean(axis=1))))
    assert l1(res["lag"]) < 8.5e-3, l1(res["lag"])
    assert l1(res["lag0"]) > 3 * l1(res["lag"]), (l1(res["lag0"]), l1(res["lag"]))


@pytest.mark.slow
def test_errors_come_back_to_the_host(host, tmp_path):
    """picgas never exits: its errors return to the host as PetscErrorCode (the host's main then
    returns it). An unknown scheme lists the registered ones; the host's EOS refuses a density
    beyond 1/b, raised inside the library's pass and passed back."""
    p, _ = run_host(host, ["-left_pic_scheme", "bogus"], tmp_path, check=False)
    assert p.returncode != 0
    assert "unknown scheme 'bogus' for -left_pic_scheme: choose one of classic, individual, lagrange" in p.stderr
    p, _ = run_host(host, ["-left_pic_eos_covolume", 2.0, "-left_pic_da_grid_x", 20, "-left_pic_ppc", 5], tmp_path, check=False)
    assert p.returncode != 0 and "close packing" in p.stderr
    assert "ObjectCreate() at" in p.stderr  # the traceback ends in the host, not in an exit()
