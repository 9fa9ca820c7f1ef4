"""The particle pass's instruction set is chosen at run time (src/schemes/pic/pass.c,
PICParticlePassISA): the library is compiled for the baseline of its target, the particle pass a
second time for AVX2 (CMake option PICGAS_AVX2, default on where the compiler can), and the AVX2
copy runs where the processor supports it. The environment variable PICGAS_ISA (auto, avx2,
baseline) forces one; -pic_view names the one that runs ("particle pass: avx2").

- the automatic choice is AVX2 exactly when this build has the copy and this processor has AVX2;
- both copies give the same output bit for bit: every numeric dataset, the deterministic
  attributes and summary fields (the hashes of scripts/output_hashes.py), on each configuration
  of the table (schemes, interpolations, grids, open and periodic ends, 1 and 2 ranks, a restart;
  ppc 150 so that the vectorised phase A runs full chunks of 128 particles, as well as ppc 10);
- a PICGAS_ISA that names no instruction set, or AVX2 where there is none, stops the run before
  it starts with one "picgas: error:" line naming the variable and the allowed values.
"""
import sys
from pathlib import Path

import pytest

from conftest import BUILD_DIR, SLOW, SOURCE_DIR, run, slow_except

sys.path.insert(0, str(SOURCE_DIR / "scripts"))
import output_hashes as oh  # noqa: E402

BLAST = ["-pic_scene", "blastwave", "-pic_da_grid_x", 50, "-pic_ppc", 150]
SOD = ["-pic_scene", "sod", "-pic_da_grid_x", 40, "-pic_ppc", 150]
STRETCHED = ["-pic_grid", "stretched", "-pic_grid_stretch", 1.02]

# name -> a configuration of scripts/output_hashes.py (args, ranks, restart)
CASES = {
    "blast-individual-linear": dict(args=BLAST),
    "blast-individual-quadratic-2ranks": dict(args=BLAST + ["-pic_interp", "quadratic"], ranks=2),
    "blast-classic-linear-stretched": dict(args=BLAST + ["-pic_scheme", "classic"] + STRETCHED),
    "blast-classic-quadratic-stretched-2ranks": dict(args=BLAST + ["-pic_scheme", "classic", "-pic_interp", "quadratic"] + STRETCHED, ranks=2),
    "sod-individual-quadratic-stretched": dict(args=SOD + ["-pic_interp", "quadratic"] + STRETCHED),
    "sod-classic-linear-2ranks": dict(args=SOD + ["-pic_scheme", "classic"], ranks=2),
    "sod-individual-volume": dict(args=SOD + ["-pic_density_update", "volume"]),
    "sod-inflow-outflow": dict(args=SOD + ["-pic_bc_left", "inflow", "-pic_inflow_left", "1,0.5,1",
                                           "-pic_bc_right", "outflow", "-pic_ts_max_time", 0.15]),
    "sod-periodic-2ranks": dict(args=SOD + ["-pic_bc_left", "periodic", "-pic_bc_right", "periodic",
                                            "-pic_ts_max_time", 0.3], ranks=2),
    "blast-adaptive-ppc10-2ranks": dict(args=["-pic_scene", "blastwave", "-pic_da_grid_x", 60, "-pic_ppc", 10,
                                              "-pic_grid", "adaptive", "-pic_grid_interval", 7,
                                              "-pic_ppc_min", 6, "-pic_ppc_max", 24], ranks=2),
    "restart-blast-individual-linear": dict(args=BLAST, restart=(20, 45)),
}

SMALL = ["-pic_scene", "sod", "-pic_da_grid_x", 20, "-pic_ppc", 5]


def pass_isa(stdout):
    """The instruction sets that -pic_view says the particle pass runs with."""
    return [ln.split("particle pass:")[1].strip() for ln in stdout.splitlines() if "particle pass:" in ln]


def avx2_expected():
    """True if this build has the AVX2 copy (its CMake cache) and this processor has AVX2."""
    cache = Path(BUILD_DIR) / "CMakeCache.txt"
    lines = cache.read_text().splitlines() if cache.exists() else []
    built = "PICGAS_AVX2:BOOL=ON" in lines and "PICGAS_HAVE_AVX2_CLONE:INTERNAL=1" in lines
    try:
        flags = [ln for ln in Path("/proc/cpuinfo").read_text().splitlines() if ln.startswith("flags")]
    except OSError:
        flags = []
    return built and bool(flags) and "avx2" in flags[0].split()


@pytest.mark.parametrize("isa", slow_except(["", "auto", "baseline"], ""))
def test_view_names_the_path(tmp_path, monkeypatch, isa):
    """-pic_view names the copy that runs: AVX2 by default exactly where build and processor have it."""
    monkeypatch.setenv("PICGAS_ISA", isa)
    res = run(SMALL + ["-pic_view", "-pic_output", tmp_path / "out.h5"], cwd=tmp_path)
    want = "baseline" if isa == "baseline" or not avx2_expected() else "avx2"
    assert pass_isa(res.stdout) == [want], "PICGAS_ISA=%r: -pic_view says %s, expected %s" % (
        isa, pass_isa(res.stdout), want)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_avx2_and_baseline_agree(tmp_path, monkeypatch, name):
    """The AVX2 and the baseline particle pass give the same output bit for bit."""
    if not avx2_expected():
        pytest.skip("this build or this processor has no AVX2 copy of the particle pass")
    out = {}
    for isa in ("avx2", "baseline"):
        monkeypatch.setenv("PICGAS_ISA", isa)
        (tmp_path / isa).mkdir()
        out[isa] = oh.run_config(None, CASES[name], tmp_path / isa,
                                 runner=lambda args, ranks, cwd: run(args + ["-pic_view"], ranks=ranks, cwd=cwd).stdout)
    a, b = out["avx2"], out["baseline"]
    assert a["datasets"], "no datasets in the output of %s" % name
    for section in ("datasets", "attrs", "summary"):
        assert sorted(a[section]) == sorted(b[section]), "%s: the %s differ in their keys" % (name, section)
    diffs = oh.compare(a, b)
    assert not diffs, "%s: the baseline particle pass differs from the AVX2 one:\n  %s" % (name, "\n  ".join(diffs))


ERRORS = [
    # (PICGAS_ISA, ranks, fragments of the error line); avx2 only where it is missing
    ("foo", 1, ["PICGAS_ISA=foo", "allowed: auto, avx2, baseline"]),
    ("AVX2", 1, ["PICGAS_ISA=AVX2", "allowed: auto, avx2, baseline"]),
    ("baseline ", 2, ["PICGAS_ISA=baseline ", "allowed: auto, avx2, baseline"]),
    ("avx2", 1, ["PICGAS_ISA=avx2", "allowed here: auto, baseline"]),
]


@pytest.mark.parametrize("isa, ranks, fragments", [pytest.param(*e, id=e[0].strip() + "-%d" % e[1],
                                                              marks=[] if e[0] in ("foo", "avx2") else SLOW) for e in ERRORS])
def test_bad_isa(tmp_path, monkeypatch, isa, ranks, fragments):
    """A PICGAS_ISA the build cannot run stops the run at set-up: one error line, nothing left."""
    if isa == "avx2" and avx2_expected():
        pytest.skip("this build and processor have the AVX2 copy")
    monkeypatch.setenv("PICGAS_ISA", isa)
    res = run(SMALL + ["-pic_output", tmp_path / "out.h5"], ranks=ranks, cwd=tmp_path, check=False)
    assert res.returncode != 0, "PICGAS_ISA=%r was accepted" % isa
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("picgas: error:")]
    assert len(lines) == 1, "expected one 'picgas: error:' line on stderr, got:\n%s" % res.stderr
    for frag in fragments:
        assert frag in lines[0], "%r not in %r" % (frag, lines[0])
    assert "PETSC ERROR" not in res.stderr and res.summary is None
    assert not list(tmp_path.iterdir()), "left behind: %s" % list(tmp_path.iterdir())
