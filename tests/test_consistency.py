"""The individual scheme's geometric consistency: the particles' own volumes V_k = m_k/rho_k against
the space they fill, the density update that keeps them so (-pic_density_update jacobian), and the
cell pressure and energy rules built on them (-pic_pressure_average, -pic_energy_exchange).

- jacobian advances rho_k by 1/(1 + tau v'(x_k)), the Jacobian of the particle's own move. With
  linear interpolation it is volume bit for bit; with the quadratic kernel it is the discrete
  Jacobian of the move that the particles really made (checked against their spacing before and
  after one step), where volume is not.
- On the blast wave at 400 x 100 the total particle volume stays within 1e-4 of the domain's
  length with jacobian (measured 6.7e-5 linear, 7e-6 quadratic), where exp drifts by 8e-3.
- The diagnostic (summary, output attributes) is recomputed here from the particles and faces.
- The cell pressure is the chosen average of the particle pressures, recomputed from the
  particles (the output's cell state is the deposit of the particles written with it).
- The energy exchange relax (the default) is the volume exchange where the viscosity does not
  work, and where it does moves energy between the particles of a cell toward one pressure (one
  step against volume from the same state); it is the most accurate rule on the blast wave.
- Every combination conserves mass exactly and energy to round-off, and gives the same answer on
  1, 2 and 3 ranks.
"""
import re

import numpy as np
import pytest

from conftest import BUILD_DIR, ranks_agree, run, run_and_load, slow_except, slow_except_ids

SOD = ["-pic_scene", "sod", "-pic_scheme", "individual", "-pic_da_grid_x", 100, "-pic_ppc", 20]
BLAST = ["-pic_scene", "blastwave", "-pic_scheme", "individual", "-pic_da_grid_x", 400, "-pic_ppc", 100]
HOST = BUILD_DIR / "bin" / "picgas-test-plugins"
CONSISTENT = ["-pic_density_update", "jacobian", "-pic_pressure_average", "volume", "-pic_energy_exchange", "volume"]
RELAX = CONSISTENT[:-1] + ["relax"]  # the default rules


def cells_of(x, faces):
    return np.clip(np.searchsorted(faces, x, side="right") - 1, 0, len(faces) - 2)


@pytest.mark.slow
def test_jacobian_is_volume_with_linear_interpolation(tmp_path):
    """For linear interpolation v' is the cell's div u: the same factor, the same bits."""
    _, a = run_and_load(SOD + ["-pic_density_update", "volume"], tmp_path, name="volume.h5")
    _, b = run_and_load(SOD + ["-pic_density_update", "jacobian"], tmp_path, name="jacobian.h5")
    for group in ("grid", "particles"):
        for k, v in getattr(a, group).items():
            assert np.array_equal(v, getattr(b, group)[k]), (group, k)
    assert b.attrs["density_update"] == "jacobian" and a.attrs["density_update"] == "volume"


@pytest.mark.parametrize("update,bound,move", slow_except_ids([("jacobian", "jacobian", 1e-9, "average"),
                                                               ("jacobian-new-velocity", "jacobian", 1e-9, "new"),
                                                               ("volume", "volume", None, "average")], "jacobian"))
def test_quadratic_density_factor_is_the_jacobian_of_the_move(tmp_path, update, bound, move):
    """One step of the quadratic kernel: the particle's density ratio rho^0/rho^1 equals the ratio
    of its neighbours' spacing after and before the move (the discrete Jacobian, exact to
    rounding for the parabola x + tau v(x) of the particle's cell, whose centred difference over
    equally spaced neighbours is its derivative at the middle one) with jacobian; volume's cell
    factor misses it by the variation of v' along the cell (measured: 1e-12 against 0.08). The
    move is only C0 across faces, so triples that straddle a face are left out."""
    args = SOD + ["-pic_interp", "quadratic", "-pic_density_update", update, "-pic_da_grid_x", 50, "-pic_ppc", 400,
                  "-pic_move_velocity", move]
    _, o0 = run_and_load(args + ["-pic_ts_max_steps", 0], tmp_path, name="s0.h5")
    _, o1 = run_and_load(args + ["-pic_ts_max_steps", 1], tmp_path, name="s1.h5")
    i0, i1 = np.argsort(o0.particles["x"]), np.argsort(o1.particles["x"])
    x0, x1 = o0.particles["x"][i0], o1.particles["x"][i1]
    r0, r1 = o0.particles["rho"][i0], o1.particles["rho"][i1]
    assert np.array_equal(o0.particles["m"][i0], o1.particles["m"][i1])  # the same particles, in order
    c = cells_of(x0, o0.grid["faces"])
    inside = (c[2:] == c[1:-1]) & (c[:-2] == c[1:-1])
    jac = (x1[2:] - x1[:-2]) / (x0[2:] - x0[:-2])
    ratio = r0[1:-1] / r1[1:-1]
    moved = inside & (np.abs(jac - 1) > 1e-9)  # where the gas is compressed or expanded
    assert moved.sum() > 100
    err = np.abs(ratio - jac)[moved].max()
    if bound:
        assert err < bound, err
    else:
        assert err > 1e-3, err


@pytest.mark.parametrize("interp", slow_except(["linear", "quadratic"]))
def test_particle_volume_fills_the_domain(tmp_path, interp):
    s, o = run_and_load(BLAST + ["-pic_density_update", "jacobian", "-pic_interp", interp], tmp_path)
    assert abs(s["particle_volume_rel"]) < 1e-4, s["particle_volume_rel"]
    assert abs(o.attrs["particle_volume"] - 1.0) < 1e-4 and o.attrs["gas_length"] == 1.0
    assert s["volume_mismatch_mean"] < 0.03 and s["volume_mismatch_max"] < 0.1


@pytest.mark.slow
def test_exp_drifts_from_the_domain(tmp_path):
    """The paper's exp(-tau div u) lags behind the compression: its particles claim more volume
    than there is (the test above would catch that)."""
    s, _ = run_and_load(BLAST + ["-pic_density_update", "exp"], tmp_path)
    assert s["particle_volume_rel"] > 1e-3, s["particle_volume_rel"]


@pytest.mark.parametrize("ranks", slow_except([1, 2], 2))
def test_volume_diagnostic_recomputed_from_the_particles(tmp_path, ranks):
    s, o = run_and_load(SOD + CONSISTENT + ["-pic_interp", "quadratic", "-pic_grid", "stretched", "-pic_grid_stretch", 1.01],
                        tmp_path, ranks=ranks)
    p, faces = o.particles, o.grid["faces"]
    V = p["m"] / p["rho"]
    c = cells_of(p["x"], faces)
    cellV = np.bincount(c, weights=V, minlength=len(faces) - 1)
    h = np.diff(faces)
    full = cellV > 0
    mis = np.abs(cellV[full] / h[full] - 1)
    assert o.attrs["particle_volume"] == pytest.approx(V.sum(), rel=1e-13)
    assert o.attrs["gas_length"] == pytest.approx(h[full].sum(), rel=1e-13)
    assert o.attrs["volume_mismatch_mean"] == pytest.approx(mis.mean(), rel=1e-10)
    assert o.attrs["volume_mismatch_max"] == pytest.approx(mis.max(), rel=1e-10)
    assert s["volume_mismatch_max"] == pytest.approx(mis.max(), rel=1e-3)  # printed with 4 digits
    assert o.attrs["pressure_average"] == "volume"


@pytest.mark.parametrize("avg,eos", slow_except_ids([("mass", "mass", "ideal"), ("volume", "volume", "ideal"),
                                                     ("volume-stiffened", "volume", "stiffened")], "volume"))
def test_cell_pressure_is_the_chosen_average(tmp_path, avg, eos):
    pinf = 0.5 if eos == "stiffened" else 0.0
    extra = ["-pic_eos", "stiffened", "-pic_eos_pinf", pinf] if eos == "stiffened" else []
    _, o = run_and_load(SOD + ["-pic_pressure_average", avg, "-pic_density_update", "jacobian"] + extra, tmp_path)
    p, faces, g = o.particles, o.grid["faces"], o.attrs["gamma"]
    c = cells_of(p["x"], faces)
    n = len(faces) - 1
    pk = (g - 1) * p["rho"] * p["e"] - g * pinf
    if avg == "mass":
        w = p["m"]
    else:
        w = p["m"] / p["rho"]
    P = np.bincount(c, weights=w * pk, minlength=n) / np.bincount(c, weights=w, minlength=n)
    np.testing.assert_allclose(o.grid["p"], P, rtol=1e-11, atol=1e-13 * (1 + pinf))
    # and the two rules differ where particles of one cell differ
    other = np.bincount(c, weights=(p["m"] if avg == "volume" else p["m"] / p["rho"]) * pk, minlength=n) / \
        np.bincount(c, weights=(p["m"] if avg == "volume" else p["m"] / p["rho"]), minlength=n)
    assert np.abs(other - o.grid["p"]).max() > 1e-6


@pytest.mark.parametrize("rules,interp", slow_except([("volume", "linear"), ("volume", "quadratic"), ("relax", "linear"),
                                                      ("relax", "quadratic")], ("relax", "quadratic"), unpack=True))
def test_consistent_rules_conserve(tmp_path, rules, interp):
    s, _ = run_and_load(BLAST + {"volume": CONSISTENT, "relax": RELAX}[rules] + ["-pic_interp", interp, "-pic_da_grid_x", 200,
                                                                              "-pic_ppc", 50], tmp_path)
    assert s["mass_rel_change"] == 0
    assert abs(s["energy_rel_change"]) < 1e-12, s["energy_rel_change"]


@pytest.mark.slow  # three rank counts (quick: tests/test_parallel.py)
@pytest.mark.parametrize("rules,interp", [("volume", "linear"), ("volume", "quadratic"), ("relax", "linear"),
                                          ("relax", "quadratic")])
def test_consistent_rules_same_on_any_rank_count(tmp_path, rules, interp):
    ranks_agree(SOD + {"volume": CONSISTENT, "relax": RELAX}[rules] + ["-pic_interp", interp], tmp_path, (1, 2, 3), rtol=1e-12)


@pytest.mark.slow
def test_relax_is_volume_without_viscosity(tmp_path):
    """relax acts only where the artificial viscosity works: without it, the volume exchange bit for bit."""
    base = SOD + ["-pic_visc_type", "none", "-pic_interp", "quadratic", "-pic_ts_max_time", 0.1]
    _, a = run_and_load(base + CONSISTENT, tmp_path, name="volume.h5")
    _, b = run_and_load(base + RELAX, tmp_path, name="relax.h5")
    for group in ("grid", "particles"):
        for k, v in getattr(a, group).items():
            assert np.array_equal(v, getattr(b, group)[k]), (group, k)
    assert b.attrs["energy_exchange"] == "relax"


@pytest.mark.slow
def test_relax_moves_energy_toward_one_pressure(tmp_path):
    """One step of relax against volume from the same state (step 1 is the same for both: the
    viscosity starts at step 2, when the gas has velocities): per source cell the particles' energy
    is the same sum, and rho_k e_k (rho_k of the particle before the step, so that the density
    update drops out) is pulled toward the cell's volume mean by one factor 1 - theta_i in [0, 1],
    below 1 in the compressed cells and 1 elsewhere. Quadratic interpolation, so that the first
    step gives the particles of a cell different densities."""
    base = SOD + ["-pic_interp", "quadratic", "-pic_da_grid_x", 50, "-pic_ppc", 40]
    _, o1 = run_and_load(base + RELAX + ["-pic_ts_max_steps", 1], tmp_path, name="s1.h5")
    _, ov = run_and_load(base + CONSISTENT + ["-pic_ts_max_steps", 2], tmp_path, name="volume.h5")
    _, orl = run_and_load(base + RELAX + ["-pic_ts_max_steps", 2], tmp_path, name="relax.h5")
    i1, iv, ir = (np.argsort(o.particles["x"], kind="stable") for o in (o1, ov, orl))
    assert np.array_equal(ov.particles["x"][iv], orl.particles["x"][ir])  # the same move
    assert np.array_equal(ov.particles["rho"][iv], orl.particles["rho"][ir])
    m, r1 = o1.particles["m"][i1], o1.particles["rho"][i1]
    c = cells_of(o1.particles["x"][i1], o1.grid["faces"])  # the source cells of step 2
    ev, er = ov.particles["e"][iv], orl.particles["e"][ir]
    keep = []
    for cell in np.unique(c):
        sel = c == cell
        V = m[sel] / r1[sel]
        np.testing.assert_allclose((m[sel] * er[sel]).sum(), (m[sel] * ev[sel]).sum(), rtol=1e-12)
        yv, yr = r1[sel] * ev[sel], r1[sel] * er[sel]
        dv, dr = yv - (V * yv).sum() / V.sum(), yr - (V * yr).sum() / V.sum()
        if np.abs(dv).max() < 1e-9 * np.abs(yv).max():
            continue  # the particles of the cell are alike: no factor to see
        k = (dr * dv).sum() / (dv * dv).sum()
        assert np.abs(dr - k * dv).max() <= 1e-8 * np.abs(yv).max(), cell
        keep.append(k)
    keep = np.array(keep)
    assert keep.size >= 5 and (keep >= -1e-12).all() and (keep <= 1 + 1e-12).all(), keep
    assert (keep < 0.99).any() and (np.abs(keep - 1) < 1e-9).any(), keep


@pytest.mark.slow
def test_relax_is_the_most_accurate_on_the_blast_wave(tmp_path):
    """L1 density error of the blast wave at 200 cells x 100 against the lagrange scheme at 1600
    cells, measured: relax 0.0926, volume 0.1238, classic 0.1267 (the refined sweep and its
    reasons: docs/method.md); bound: relax below 0.85 times either"""
    ref = tmp_path / "ref.h5"
    run(["-pic_scene", "blastwave", "-pic_scheme", "lagrange", "-pic_da_grid_x", 1600, "-pic_output", ref], cwd=tmp_path)
    base = ["-pic_scene", "blastwave", "-pic_da_grid_x", 200, "-pic_ppc", 100, "-pic_reference", ref]
    e = {name: run_and_load(base + args, tmp_path, name=name + ".h5")[0]["l1_rho"]
         for name, args in (("relax", ["-pic_scheme", "individual"] + RELAX), ("volume", ["-pic_scheme", "individual"] + CONSISTENT),
                            ("classic", ["-pic_scheme", "classic"]))}
    assert e["relax"] < 0.85 * e["volume"] and e["relax"] < 0.85 * e["classic"], e


@pytest.mark.slow
def test_registered_kernel_derivative_gives_the_builtin_jacobian(tmp_path):
    """quadratic_faces (tests/c/plugins.c) with its derivative reproduces the built-in quadratic
    kernel's jacobian update on a stretched grid (to round-off: the two evaluate the same
    parabolas differently)."""
    base = SOD + ["-pic_density_update", "jacobian", "-pic_grid", "stretched", "-pic_grid_stretch", 1.01]
    s1, o1 = run_and_load(base + ["-pic_interp", "quadratic_faces"], tmp_path, name="plug.h5", binary=HOST)
    s2, o2 = run_and_load(base + ["-pic_interp", "quadratic"], tmp_path, name="builtin.h5", binary=HOST)
    assert s1["steps"] == s2["steps"]
    np.testing.assert_allclose(np.sort(o1.particles["rho"]), np.sort(o2.particles["rho"]), rtol=1e-9)
    assert abs(s1["particle_volume_rel"] - s2["particle_volume_rel"]) < 1e-9


def error_of(res):
    lines = [ln for ln in res.stderr.splitlines() if "error:" in ln or ("[0]PETSC ERROR:" in ln and "----" not in ln)]
    return " ".join(lines)


CLEAR_ERRORS = [
    ("no-derivative", ["-pic_density_update", "jacobian", "-pic_interp", "cell_average"],
     r"-pic_density_update jacobian needs the derivative of the velocity that moves the particles, and the registered "
     r"interpolation -pic_interp cell_average has none", HOST),
    ("general-eos", ["-pic_pressure_average", "volume", "-pic_eos", "stiffened_arrays"],
     r"-pic_pressure_average volume needs a stiffened-gas equation of state", HOST),
    ("exchange-without-volume-average", ["-pic_energy_exchange", "volume", "-pic_pressure_average", "mass"],
     r"-pic_energy_exchange volume shares a cell's energy by the particle volumes.*it needs -pic_pressure_average volume", None),
    ("relax-without-volume-average", ["-pic_energy_exchange", "relax", "-pic_pressure_average", "mass"],
     r"-pic_energy_exchange relax shares a cell's energy by the particle volumes.*it needs -pic_pressure_average volume", None),
    ("bad-average", ["-pic_pressure_average", "median"],
     r"unknown value 'median' for -pic_pressure_average: choose one of mass, volume", None),
    ("bad-exchange", ["-pic_energy_exchange", "heat"],
     r"unknown value 'heat' for -pic_energy_exchange: choose one of mass, volume, relax", None),
    ("bad-update", ["-pic_density_update", "jacobians"],
     r"unknown density update 'jacobians' for -pic_density_update: choose one of exp, volume, jacobian", None),
]


@pytest.mark.parametrize("args,message,binary", slow_except_ids(CLEAR_ERRORS, "no-derivative"))
def test_clear_errors(tmp_path, args, message, binary):
    res = run(SOD + args + ["-pic_output", tmp_path / "o.h5"], cwd=tmp_path, check=False, binary=binary)
    assert res.returncode != 0 and "steps=" not in res.stdout
    assert re.search(message, error_of(res)), res.stderr[-2000:]
    assert not list(tmp_path.glob("o.h5*"))


@pytest.mark.parametrize("scheme,rule,value,has", [
    ("classic", "-pic_density_update", "exp", "one density per cell"),
    ("classic", "-pic_energy_exchange", "mass", "one density per cell"),
    ("lagrange", "-pic_pressure_average", "mass", "no particles"),
])
def test_rules_refused_where_they_would_be_ignored(tmp_path, scheme, rule, value, has):
    """The individual scheme's rules named with a scheme that has no particle densities would be
    ignored: an error naming the rule and the scheme, non-zero exit, no output."""
    res = run(SOD + ["-pic_scheme", scheme, rule, value, "-pic_output", tmp_path / "o.h5"], cwd=tmp_path, check=False)
    assert res.returncode != 0 and "steps=" not in res.stdout
    assert re.search(r"%s is a rule of the individual scheme.*scheme '%s' has %s" % (rule, scheme, has), error_of(res)), res.stderr[-2000:]
    assert not list(tmp_path.glob("o.h5*"))


def test_view_reports_the_rules_and_volumes(tmp_path):
    res = run(SOD + CONSISTENT + ["-pic_view", "-pic_ts_max_steps", 3, "-pic_output", tmp_path / "o.h5"], cwd=tmp_path)
    assert "(jacobian); cell pressure the volume average of the particles' (sum V_k p_k / sum V_k" in res.stdout
    assert "energy increment shared in proportion to the particle volumes" in res.stdout
    m = re.search(r"particle volumes m_k/rho_k: total (\S+) for a gas length (\S+) \(relative (\S+)\)", res.stdout)
    assert m and float(m.group(2)) == 1.0 and abs(float(m.group(1)) - 1.0) < 1e-12  # at the start: exact
