"""examples/plugin-scheme: particle schemes built out of the tree against the installed package.

A fresh "cmake --install" of this build into a temporary prefix (conftest.install_prefix); the
example (its own CMakeLists.txt, find_package(picgas)) is configured and built against that
prefix only (conftest.build_example, as tests/test_embed.py builds examples/embed). Its host
program registers two schemes made from the pieces of the installed implementation header
<picgas/private/picimpl.h> and runs like picgas:

- myindividual: the individual scheme rebuilt from the pieces (its own operations, no call of a
  built-in's create routine or operations): the built-in's output bit for bit, on 1 and 2
  ranks, with both interpolations, and through a checkpoint and restart;
- flip: a FLIP/PIC blend of the particle velocity update, u_k <- u1_i + a (u_k - u_i)
  (-pic_flip_alpha a), with the energy correction of the normalisation (18): mass exact, the
  total energy to round-off on the closed blast wave, a = 0 the built-in bit for bit, and its
  effect on the blast wave's noise and L1 error.
"""
import math

import h5py
import numpy as np
import pytest

from conftest import (SOURCE_DIR, assert_physical, build_example, linked_picgas, load, run, run_and_load, sh,
                      slow_except, total_variation)

# small blast waves (rigid walls: a closed domain), 60 cells x 10 particles
SMALL = ["-pic_scene", "blastwave", "-pic_da_grid_x", 60, "-pic_ppc", 10]
# summary keys that name the scheme or depend on the machine and the run
VOLATILE = {"scheme", "wall", "particle_steps_per_s", "peak_rss_mb", "restart_step", "sorts", "repartitions"}
# root attributes that name the scheme or the run
VOLATILE_ATTRS = {"scheme", "wall_time", "run_id", "options"}
HEADER = "include/picgas/private/picimpl.h"
PIECES = "include/picgas/private/particleimpl.h"  # included by HEADER


@pytest.fixture(scope="module")
def example(install_prefix, tmp_path_factory):
    """examples/plugin-scheme built against the fresh prefix, outside the source tree."""
    return build_example("plugin-scheme", "picgas-plugin-scheme", install_prefix, tmp_path_factory)


def datasets(path):
    """{name: array} of every dataset of an HDF5 file (cells and particles), and its attributes."""
    out = {}
    with h5py.File(str(path), "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[...]) if isinstance(obj, h5py.Dataset) else None)
        attrs = {k: f.attrs[k] for k in f.attrs}
    return out, attrs


def differences(a, b, sa=None, sb=None):
    """What differs between the outputs a and b: datasets (byte for byte), attributes and (if
    given) summaries, but for the scheme's name and the run's own."""
    da, aa = datasets(a)
    db, ab = datasets(b)
    assert any(k.startswith("particles/") for k in da) and any(k.startswith("grid/") for k in da), sorted(da)
    if sorted(da) != sorted(db):
        return ["datasets %s against %s" % (sorted(da), sorted(db))]
    out = ["dataset " + k for k in sorted(da) if da[k].dtype != db[k].dtype or da[k].tobytes() != db[k].tobytes()]
    out += ["attribute %s: %r against %r" % (k, aa.get(k), ab.get(k)) for k in sorted(set(aa) | set(ab))
            if k not in VOLATILE_ATTRS and not np.array_equal(np.asarray(aa.get(k)), np.asarray(ab.get(k)))]
    if sa is not None:
        out += ["summary %s: %r against %r" % (k, sa.get(k), sb.get(k)) for k in sorted(set(sa) | set(sb))
                if k not in VOLATILE and sa.get(k) != sb.get(k)]
    return out


_builtin = {}


def builtin(args, ranks, tmp_path_factory):
    """(summary, output) of the built-in program's run of args on ranks, made once per module."""
    key = (tuple(map(str, args)), ranks)
    if key not in _builtin:
        d = tmp_path_factory.mktemp("builtin")
        s, _ = run_and_load(args, d, name="builtin.h5", ranks=ranks)
        _builtin[key] = (s, d / "builtin.h5")
    return _builtin[key]


def plugin(example, args, tmp_path, name="out.h5", ranks=1):
    """(summary, output path) of the example's program."""
    s, _ = run_and_load(args, tmp_path, name=name, ranks=ranks, binary=example["exe"])
    return s, tmp_path / name


def test_the_implementation_header_is_installed_and_listed(example, tmp_path):
    """<prefix>/include/picgas/private/picimpl.h (and particleimpl.h, the pieces' prototypes,
    which it includes) are the source tree's; picgas.pc names it (implheader) and so does the
    CMake package (picgas_IMPLEMENTATION_HEADER, printed by the example's configure); a file that
    includes nothing else and uses the object, the method's data and a piece compiles with
    picgas.pc's flags and -Wall -Wextra -Werror: the header is self-contained."""
    prefix = example["prefix"]
    h = prefix / HEADER
    for name in (HEADER, PIECES):
        assert (prefix / name).read_bytes() == (SOURCE_DIR / name).read_bytes(), name
    env = {"PKG_CONFIG_PATH": str(prefix / "lib" / "pkgconfig")}
    p = sh(["pkg-config", "--variable=implheader", "picgas"], env=env)
    assert p.returncode == 0 and p.stdout.strip() == str(h), p.stdout + p.stderr
    assert "picgas implementation header: %s" % h in example["configure"], example["configure"]
    src = tmp_path / "alone.c"
    src.write_text("#include <picgas/private/picimpl.h>\n"
                   "PetscInt cells(PIC pic) { return PICGetParticleMethod(pic) ? pic->xm : PIC_NF; }\n"
                   "PetscErrorCode (*finish)(PIC, PetscReal) = PICParticleStage;\n")
    flags = sh(["pkg-config", "--cflags", "picgas"], env=env).stdout.split()
    p = sh(["mpicc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-c", src, "-o", tmp_path / "alone.o"] + flags)
    assert p.returncode == 0, p.stderr


def test_the_example_builds_against_the_install_only(example):
    """find_package found the package in the fresh prefix (not the build tree), and the program
    links the installed library. Its schemes are made of the installed header's pieces: the
    program calls PICParticleMethodCreate(), PICEulerStage(), PICParticleStage() ..., and no
    built-in scheme's create routine nor PICSchemeSetParticleMethod()."""
    cache = (example["build"] / "CMakeCache.txt").read_text()
    line = [ln for ln in cache.splitlines() if ln.startswith("picgas_DIR:PATH=")]
    assert line and line[0].split("=", 1)[1] == str(example["prefix"] / "lib" / "cmake" / "picgas"), line
    assert linked_picgas(example["exe"]).parent == (example["prefix"] / "lib").resolve()
    used = set(sh(["nm", "-u", example["exe"]]).stdout.split())
    assert {"PICParticleMethodCreate", "PICEulerStage", "PICParticleStage", "PICParticlesDeposit",
            "PICParticlesCheckpointLoad", "PICParticleMethodDestroy"} <= used, sorted(used)
    assert not {u for u in used if u.startswith("PICSchemeCreate_") or u == "PICSchemeSetParticleMethod"}


RANKS_INTERP = [(1, "linear"), (1, "quadratic"), (2, "linear"), (2, "quadratic")]


@pytest.mark.parametrize("ranks,interp", slow_except(RANKS_INTERP, (1, "linear"), unpack=True))
def test_myindividual_is_the_builtin_individual(example, tmp_path, tmp_path_factory, ranks, interp):
    """The scheme built from the installed header's pieces gives the built-in individual
    scheme's cells, particles, attributes and summary bit for bit."""
    args = SMALL + ["-pic_interp", interp]
    s0, ref = builtin(args, ranks, tmp_path_factory)
    s, out = plugin(example, args + ["-pic_scheme", "myindividual"], tmp_path, ranks=ranks)
    assert s["scheme"] == "myindividual" and load(out).attrs["scheme"] == "myindividual"
    assert not differences(out, ref, s, s0), differences(out, ref, s, s0)


# every row slow: three runs, over a second (quick: test_myindividual_is_the_builtin_individual, test_flip_*)
@pytest.mark.parametrize("scheme,ranks,interp", slow_except(
    [("myindividual", 1, "quadratic"), ("myindividual", 2, "linear"), ("flip", 2, "quadratic")], unpack=True))
def test_restart_is_bit_for_bit(example, tmp_path, tmp_path_factory, scheme, ranks, interp):
    """Stopped after 45 steps with a checkpoint every 20 and restarted (nothing but -pic_restart:
    the scheme and -pic_flip_alpha come from the checkpoint): myindividual ends as the built-in
    individual scheme's uninterrupted run, flip (a = 0.5) as its own, bit for bit."""
    args = SMALL + ["-pic_interp", interp, "-pic_scheme", scheme] + (["-pic_flip_alpha", 0.5] if scheme == "flip" else [])
    if scheme == "myindividual":
        s0, ref = builtin(SMALL + ["-pic_interp", interp], ranks, tmp_path_factory)
    else:
        s0, ref = plugin(example, args, tmp_path, name="full.h5", ranks=ranks)
    ck = tmp_path / "ck.h5"
    run(args + ["-pic_checkpoint_interval", 20, "-pic_checkpoint_file", ck, "-pic_ts_max_steps", 45, "-pic_output",
                tmp_path / "part.h5"], ranks=ranks, cwd=tmp_path, binary=example["exe"])
    res = run(["-pic_restart", ck, "-pic_ts_max_steps", 100000, "-pic_output", tmp_path / "rest.h5"], ranks=ranks,
              cwd=tmp_path, binary=example["exe"])
    assert res.summary["restart_step"] == 40 and res.summary["scheme"] == scheme
    assert res.summary["steps"] == s0["steps"] > 45
    assert not differences(tmp_path / "rest.h5", ref, res.summary, s0), differences(tmp_path / "rest.h5", ref, res.summary, s0)


@pytest.mark.parametrize("ranks,interp", slow_except([(1, "linear"), (2, "quadratic")], (1, "linear"), unpack=True))
def test_flip_alpha_zero_is_the_builtin_individual(example, tmp_path, tmp_path_factory, ranks, interp):
    """a = 0 through flip's own path (the blend variant of the pass, the scaled normalisation)
    is PIC: the built-in individual scheme bit for bit."""
    args = SMALL + ["-pic_interp", interp]
    s0, ref = builtin(args, ranks, tmp_path_factory)
    s, out = plugin(example, args + ["-pic_scheme", "flip", "-pic_flip_alpha", 0], tmp_path, ranks=ranks)
    assert not differences(out, ref, s, s0), differences(out, ref, s, s0)


def energy(p):
    return math.fsum(p["m"] * (p["e"] + 0.5 * p["u"] * p["u"]))


@pytest.mark.parametrize("alpha,ranks", slow_except([(0.5, 1), (1, 1), (0.5, 2), (1, 2)], (0.5, 1), unpack=True))
def test_flip_conserves_mass_exactly_and_energy_to_round_off(example, tmp_path, tmp_path_factory, alpha, ranks):
    """The blast wave between walls: the particle masses are the built-in run's (the same
    multiset, their sum to the last bit); the total energy of the particles, recomputed here,
    within 1e-12 of the initial (measured about 1e-14 here, 3.7e-14 for a = 1 at 400 x 50); every state physical;
    and the run is not the built-in one (the blend did act)."""
    s0, ref = builtin(SMALL, ranks, tmp_path_factory)
    s, out = plugin(example, SMALL + ["-pic_scheme", "flip", "-pic_flip_alpha", alpha], tmp_path, ranks=ranks)
    o, o0 = load(out), load(ref)
    assert np.array_equal(np.sort(o.particles["m"]), np.sort(o0.particles["m"]))
    assert math.fsum(o.particles["m"]) == math.fsum(o0.particles["m"])
    assert s["mass_rel_change"] == 0.0 and o.attrs["mass_final"] == o.attrs["mass_initial"]
    e0 = o.attrs["energy_initial"]
    assert abs(energy(o.particles) - e0) < 1e-12 * e0, (energy(o.particles) - e0) / e0
    assert abs(s["energy_rel_change"]) < 1e-12
    assert_physical(o)
    assert not np.array_equal(o.grid["u"], o0.grid["u"])


@pytest.mark.parametrize("value,what", slow_except([(1.5, "is out of range"), (-0.1, "is out of range"),
                                                   ("nan", "is out of range"), ("abc", "is not a number")],
                                                  (1.5, "is out of range"), unpack=True))
def test_flip_alpha_out_of_range_is_one_error(example, tmp_path, value, what):
    """Exit status 1 and one line naming the option, the value, and what is allowed; no output
    written, nothing left in the run's directory."""
    res = run(SMALL + ["-pic_scheme", "flip", "-pic_flip_alpha", value, "-pic_output", tmp_path / "x.h5"],
              cwd=tmp_path, check=False, binary=example["exe"])
    assert res.returncode == 1
    lines = res.stderr.strip().splitlines()
    assert lines == ["picgas-plugin-scheme: error: -pic_flip_alpha %s %s: the FLIP/PIC blend needs 0 <= alpha <= 1 "
                     "(0: PIC, 1: FLIP)" % (value, what)], res.stderr
    assert not list(tmp_path.iterdir())


# the effect on the blast wave: 400 cells x 50 particles, against a Lagrangian run of 1600 cells
# the blend's effect on the paper's individual scheme (with the default rules of issue 15, alpha = 1
# has a larger L1 than 0.5: 7.54e-2 against 7.44e-2, 7.49e-2 at 0)
EFFECT = ["-pic_scene", "blastwave", "-pic_da_grid_x", 400, "-pic_ppc", 50, "-pic_density_update", "exp",
          "-pic_pressure_average", "mass", "-pic_energy_exchange", "mass"]
PLATEAU = (0.3, 0.55)  # smooth and monotone in the reference: p rises from 83 to 95


@pytest.mark.slow
def test_flip_on_the_blast_wave(example, tmp_path):
    """FLIP keeps the particles' velocity noise instead of resetting it to the cell's: measured
    at 400 x 50, the pressure's total variation over 0.3 < x < 0.55 (where the reference is
    smooth and monotone: its TV is the rise, 11) is 25.5 for a = 0 (PIC), 25.4 for a = 0.5 and
    146 for a = 1, and the L1 density error against the reference 8.60e-2, 8.42e-2, 8.12e-2:
    less dissipation, sharper fronts, a noisier plateau. Asserted: a = 1 at least 3 times as
    noisy as PIC, a = 0.5 within 25 % of PIC, the L1 error falling with a; energy to
    round-off in each."""
    run(["-pic_scene", "blastwave", "-pic_scheme", "lagrange", "-pic_da_grid_x", 1600, "-pic_output",
         tmp_path / "ref.h5"], cwd=tmp_path)
    res = {}
    for alpha in (0, 0.5, 1):
        s, out = plugin(example, EFFECT + ["-pic_scheme", "flip", "-pic_flip_alpha", alpha, "-pic_reference",
                                           tmp_path / "ref.h5"], tmp_path, name="a%s.h5" % alpha)
        o = load(out)
        x = o.grid["x"]
        inside = (x > PLATEAU[0]) & (x < PLATEAU[1])
        res[alpha] = dict(tv_p=total_variation(o.grid["p"][inside]), tv_u=total_variation(o.grid["u"][inside]),
                          l1=s["l1_rho"], de=s["energy_rel_change"], steps=s["steps"])
    print("\nFLIP on the blast wave, %d cells x %d particles (TV over %g < x < %g, L1 against lagrange 1600):"
          % (EFFECT[3], EFFECT[5], PLATEAU[0], PLATEAU[1]))
    for alpha, r in res.items():
        print("  a = %-3g  TV(p) %8.3f  TV(u) %7.3f  L1(rho) %.4e  energy change %+.2e  steps %d"
              % (alpha, r["tv_p"], r["tv_u"], r["l1"], r["de"], r["steps"]))
    for r in res.values():
        assert abs(r["de"]) < 1e-12
    assert res[1]["tv_p"] > 3 * res[0]["tv_p"], res
    assert abs(res[0.5]["tv_p"] / res[0]["tv_p"] - 1) < 0.25, res
    assert res[1]["l1"] < res[0.5]["l1"] < res[0]["l1"], res
