"""The study driver (study/study.py) in its --quick mode: it runs every study at tiny sizes and
writes its CSV files, plots and report; checked here: the files, the sweep's rows, finite and
positive errors that fall with the particle count (or are flagged in the report), orders in a
sane range, energy conservation, the paper's Table 1 in the report, and the study's own remap
against picgas's -pic_reference errors."""
import csv
import math
import json
import os
import shutil
import subprocess
import sys
import time

import pytest

from conftest import BINARY, MPI_ENV, SOURCE_DIR

STUDY = SOURCE_DIR / "study" / "study.py"
TIMEOUT = 300  # --quick takes about a minute on the project's 2-core machine

CSVS = ["timing", "reference_convergence", "sweep_fixed_grid", "sweep_refined", "orders_fixed_grid", "orders_refined",
        "error_vs_time_blast", "error_vs_time_sod", "time_to_error_blast", "time_to_error_sod", "monotonicity",
        "energy", "quad_vs_linear", "cfl_check", "runs", "volume_consistency_fixed_grid", "volume_consistency_refined",
        "pressure_tv"]
PNGS = ["reference_convergence", "fig2_error_vs_ppc_fixed_grid", "fig2_error_vs_ppc_refined", "fig1_profiles_refined",
        "fig1_profiles_fixed_grid", "error_vs_time_blast", "error_vs_time_sod"]
CONFIGS = {("classic", "linear"), ("classic", "quadratic"), ("individual", "linear"), ("individual", "quadratic")}
PAPER = ("individual+paper", "linear")  # the paper's individual scheme, in both readings


def configs(reading):
    return CONFIGS | {PAPER}
READINGS = {"fixed_grid": "fixed-grid", "refined": "refined"}


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    env = dict(os.environ)
    env.update(MPI_ENV)
    t0 = time.time()
    p = subprocess.run([sys.executable, str(STUDY), "--quick", "--out", str(out), "--picgas", str(BINARY)],
                       env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True, timeout=TIMEOUT)
    assert p.returncode == 0, "study.py --quick failed (%d):\n%s" % (p.returncode, p.stdout[-4000:])
    return out, p.stdout, time.time() - t0


def read(out, name):
    with open(out / (name + ".csv")) as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_files_exist(study):
    out, log, _ = study
    for name in [c + ".csv" for c in CSVS] + [p + ".png" for p in PNGS] + ["report.md"]:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, "missing or empty: %s" % name
    assert "left" in log and "elapsed" in log  # the progress lines with the estimate of the time left


@pytest.mark.slow
def test_sweep_rows_and_errors(study):
    out, _, _ = study
    report = (out / "report.md").read_text()
    for tag, reading in READINGS.items():
        rows = read(out, "sweep_" + tag)
        got = {(r["scheme"], r["interp"], int(r["k"])) for r in rows}
        cfgs = configs(reading)
        assert len(rows) == 6 * len(cfgs) and got == {(s, i, k) for s, i in cfgs for k in range(1, 7)}, got
        for r in rows:
            e = float(r["l1_rho"])
            assert math.isfinite(e) and e > 0, r
            assert int(r["ppc"]) == 25 * 2 ** (int(r["k"]) - 1)
        if reading == "fixed-grid":
            assert {int(r["cells"]) for r in rows} == {100}
        else:
            assert [int(r["cells"]) for r in rows if (r["scheme"], r["interp"]) == ("classic", "linear")] == [10 * 2 ** k for k in range(6)]
        for s, i in cfgs:
            e = [float(r["l1_rho"]) for r in sorted(rows, key=lambda r: int(r["k"])) if (r["scheme"], r["interp"]) == (s, i)]
            assert e[-1] < e[0] or "FLAG: %s %s, %s" % (s, i, reading) in report, (s, i, reading, e)


@pytest.mark.slow
def test_other_errors_finite_positive(study):
    out, _, _ = study
    for name in ("error_vs_time_blast", "error_vs_time_sod"):
        rows = read(out, name)
        assert rows
        for r in rows:
            assert math.isfinite(float(r["l1_rho"])) and float(r["l1_rho"]) > 0 and float(r["wall_s"]) > 0, r
    rows = read(out, "reference_convergence")
    assert len(rows) >= 3
    for r in rows:
        for k, v in r.items():
            if k.startswith("l1_"):
                assert math.isfinite(float(v)) and float(v) > 0, r


@pytest.mark.slow
def test_orders_sane(study):
    out, _, _ = study
    allk = []
    for tag in READINGS:
        rows = read(out, "orders_" + tag)
        assert len(rows) == 5 * len(configs(READINGS[tag]))
        a = [float(r["alpha_k"]) for r in rows]
        assert all(-0.5 < x < 2.5 for x in a), (tag, a)
        allk += a
    assert sum(allk) / len(allk) > 0
    refined = [float(r["alpha_k"]) for r in read(out, "orders_refined")]
    assert sum(refined) / len(refined) > 0.1  # refining the grid converges, even at these sizes


@pytest.mark.slow
def test_energy_conserved(study):
    out, _, _ = study
    rows = read(out, "energy")
    assert {r["configuration"] for r in rows} >= {"%s %s" % c for c in CONFIGS | {PAPER}} | {"lagrange"}
    for r in rows:
        assert float(r["max_abs_energy_rel_change"]) < 1e-11, r
        assert float(r["max_abs_mass_rel_change"]) == 0.0, r
    for tag in READINGS:
        for r in read(out, "sweep_" + tag):
            assert abs(float(r["energy_rel_change"])) < 1e-11, r


@pytest.mark.slow
def test_report_has_the_paper_table(study):
    out, _, _ = study
    report = (out / "report.md").read_text()
    for v in ("0.92", "0.93", "0.87", "0.91", "0.89"):
        assert v in report
    for section in ("Which reading reproduces Table 1", "Figure 1 analogue", "L1 error against run time: blastwave",
                    "L1 error against run time: sod", "conclusions, checked", "Exact settings"):
        assert section in report, section
    for png in PNGS:
        assert "(%s.png)" % png in report, png


@pytest.mark.slow
def test_volume_consistency_and_pressure_tv(study):
    """the individual schemes' particle-volume consistency (output attributes) in every sweep run
    that has it, none for classic; the pressure TV at ppc0 for classic, individual, individual+paper"""
    out, _, _ = study
    report = (out / "report.md").read_text()
    for tag in READINGS:
        rows = read(out, "volume_consistency_" + tag)
        got = {(r["scheme"], r["interp"], int(r["k"])) for r in rows}
        want = {(s, i, k) for s, i in configs(READINGS[tag]) if s != "classic" for k in range(1, 7)}
        assert got == want, (tag, got ^ want)
        for r in rows:
            assert abs(float(r["particle_volume_over_gas_length_minus_1"])) < 1.0, r
            assert 0 <= float(r["volume_mismatch_mean"]) <= float(r["volume_mismatch_max"]), r
    tv = read(out, "pressure_tv")
    assert {(r["scheme"], int(r["k"])) for r in tv} == {(s, k) for s in ("classic", "individual", "individual+paper")
                                                        for k in range(1, 7)}
    assert all(float(r["tv_p_0.3_0.55"]) > 0 for r in tv), tv
    assert "Particle-volume consistency" in report and "Pressure noise on the fixed grid at 25 ppc" in report


@pytest.mark.slow
def test_paper_variant_runs_its_rules(study):
    """individual+paper runs name every rule of the paper's scheme; the output records them"""
    sys.path.insert(0, str(SOURCE_DIR / "study"))
    import analysis
    import study as S
    out, _, _ = study
    _, run = S.family(S.QUICK, "blastwave", "fixed-grid", *PAPER)[0]
    attrs = analysis.read_grid(run.h5(out / "runs"))["attrs"]
    assert (attrs["scheme"], attrs["density_update"], attrs["pressure_average"]) == ("individual", "exp", "mass"), attrs
    assert "-pic_energy_exchange mass" in attrs["options"], attrs


def test_scheme_variants():
    """The quick subset's check of the variant names (nothing runs): individual+paper is the
    individual scheme with every rule of the paper's named; an unknown variant is refused."""
    sys.path.insert(0, str(SOURCE_DIR / "study"))
    import picrun
    opts = picrun.Run("blastwave", "individual+paper", 10).options()
    i = opts.index("-pic_scheme")
    assert opts[i:i + 8] == ["-pic_scheme", "individual", "-pic_density_update", "exp", "-pic_pressure_average", "mass",
                             "-pic_energy_exchange", "mass"], opts
    assert "-pic_density_update" not in picrun.Run("blastwave", "individual", 10).options()
    for bad in ("individual+volume", "classic+paper", "individual+"):
        with pytest.raises(ValueError, match="unknown scheme variant"):
            picrun.Run("blastwave", bad, 10)


@pytest.mark.slow
def test_remap_matches_picgas(study):
    """the study's own remap (reference convergence, monotonicity) gives picgas's l1_rho"""
    sys.path.insert(0, str(SOURCE_DIR / "study"))
    import analysis
    import study as S
    out, _, _ = study
    runs = out / "runs"
    ref = S.blast_reference(S.QUICK)
    for _, run in S.family(S.QUICK, "blastwave", "refined", "classic", "linear")[1:4]:
        g = analysis.read_grid(run.h5(runs))
        mine = analysis.l1(g, analysis.remap(analysis.read_grid(ref.h5(runs)), run.cells))
        theirs = json.loads(run.json(runs).read_text())["summary"]["l1_rho"]
        assert abs(mine - theirs) <= 1e-6 * theirs, (run.cells, mine, theirs)


@pytest.mark.slow
def test_resume_uses_the_cache(study, tmp_path):
    """a second invocation (here into a copy of the cache) finds every run there and does none"""
    out, _, _ = study
    shutil.copytree(out / "runs", tmp_path / "runs")
    env = dict(os.environ)
    env.update(MPI_ENV)
    p = subprocess.run([sys.executable, str(STUDY), "--quick", "--out", str(tmp_path), "--picgas", str(BINARY), "sweep-fixed-grid"],
                       env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stdout
    assert "0 runs done now" in p.stdout, p.stdout
    assert (tmp_path / "sweep_fixed_grid.csv").stat().st_size > 0


def test_unknown_study_is_refused(tmp_path):
    """The quick subset's check of the driver (it runs nothing): an unknown study name stops it
    with exit status 2, naming the name and the studies there are, before it creates the output
    folder."""
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, str(STUDY), "--quick", "--out", str(out), "--picgas", str(BINARY), "sweep-fixed"],
                       stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
    assert p.returncode == 2, p.stdout
    assert "unknown study sweep-fixed" in p.stdout and "sweep-fixed-grid" in p.stdout and "conclusions" in p.stdout, p.stdout
    assert not out.exists()
