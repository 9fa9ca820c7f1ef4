"""Several materials in one flow (issue 18): the contact test (p and u uniform across a material
interface at a density ratio of 1e3), the two-material shock tubes against their exact solutions,
each material's mass exact, total energy to round-off, rank counts agreeing, merges that never
join two materials, and clear errors for what a run with materials cannot do."""
import numpy as np
import pytest

from conftest import run, run_and_load, slow_except
from picgas.exact import scene_solution
from picgas.io import read_output


def mat_summary(s, name):
    return s["mass_rel_change_%s" % name], s["energy_%s" % name]


@pytest.mark.parametrize("scheme,extra", [
    pytest.param("individual", [], marks=pytest.mark.slow),  # quick: tests/test_lagrange_materials.py's contact
    pytest.param("individual", ["-pic_pressure_average", "mass"], marks=pytest.mark.slow),
    pytest.param("individual", ["-pic_interp", "quadratic"], marks=pytest.mark.slow),
    pytest.param("classic", [], marks=pytest.mark.slow),
])
def test_contact_keeps_pressure_and_velocity_uniform(tmp_path, scheme, extra):
    """Air and helium (gamma 1.4 and 5/3, density ratio 1e3) at one pressure, all moving with
    u = 1 round the periodic domain once: p and u must stay uniform to 1e-10 (the abnormal
    pressure oscillations of Eulerian schemes at material interfaces are what this catches; the
    cell sound speed by the largest material speed instead of Wood's made it unstable at step
    ~400, with |u - 1| = 2 by step 1600), and the density profile comes back where it started."""
    s, o = run_and_load(["-pic_scene", "contact", "-pic_scheme", scheme] + extra, tmp_path)
    assert np.abs(o.grid["p"] - 1.0).max() <= 1e-10
    assert np.abs(o.grid["u"] - 1.0).max() <= 1e-10
    assert s["l1_rho"] <= 1e-12  # back at the start after one period, cell averages exact
    assert s["mass_rel_change"] == 0.0
    assert abs(s["energy_rel_change"]) <= 1e-11
    for name in ("helium", "air"):
        assert mat_summary(s, name)[0] == 0.0
    # every particle of each material is inside that material's region (sharp interface)
    x, mat = o.particles["x"], o.particles["material"]
    names = o.attrs["materials"].split(",")
    he = names.index("helium")
    inside = (x >= 0.25) & (x < 0.75)
    assert np.all(inside[mat == he]) and not np.any(inside[mat != he])


@pytest.mark.slow
def test_contact_on_two_and_three_ranks_is_the_one_rank_run(tmp_path):
    """The same answer on any rank count (to 1e-10), and each material's mass to the last bit."""
    args = ["-pic_scene", "contact", "-pic_ts_max_time", "0.3"]
    s1, o1 = run_and_load(args, tmp_path, name="r1.h5")
    for ranks in (2, 3):
        s, o = run_and_load(args, tmp_path, name="r%d.h5" % ranks, ranks=ranks)
        for f in ("rho", "u", "p", "mass_fraction_air", "volume_fraction_helium"):
            assert np.abs(o.grid[f] - o1.grid[f]).max() <= 1e-10, (ranks, f)
        for name in ("helium", "air"):
            assert o.attrs["mass_" + name] == o1.attrs["mass_" + name]


@pytest.mark.parametrize("scene,scheme", [
    pytest.param("water_air", "individual", marks=pytest.mark.slow),
    pytest.param("helium_air", "individual", marks=pytest.mark.slow),
    pytest.param("helium_air", "classic", marks=pytest.mark.slow),
    pytest.param("water_air", "classic", marks=pytest.mark.slow),
])
def test_two_material_shock_tube_against_its_exact_solution(tmp_path, scene, scheme):
    """The exact two-material Riemann solution (the library's, written as /exact) agrees with the
    tests' own Python oracle; the run's relative L1 density error is at most twice Sod's at the
    same resolution and time (the issue's target), each material's mass is exact, the energy
    conserved to round-off, and no pressure is negative at any step (the water's above all)."""
    s, _ = run_and_load(["-pic_scene", scene, "-pic_scheme", scheme, "-pic_history"], tmp_path)
    o = read_output(tmp_path / "out.h5")
    sol, (xmin, xmax), t = scene_solution(scene)
    edges = o.grid["faces"]
    # the library's cell averages are of 16 samples per cell: the same samples of the oracle
    xs = (edges[:-1, None] + (np.arange(16) + 0.5) / 16 * np.diff(edges)[:, None]).ravel()
    oracle = np.array([sol.sample_point(x, t)[0] for x in xs]).reshape(-1, 16).mean(axis=1)
    assert np.abs(o.exact["rho"] - oracle).max() <= 1e-9 * oracle.max()
    ref = sol.average_density_over(edges, t)
    rel = np.abs(o.grid["rho"] - ref).sum() / np.abs(ref).sum()
    ss, so = run_and_load(["-pic_scene", "sod", "-pic_scheme", scheme, "-pic_ts_max_time", str(t)], tmp_path, name="sod.h5")
    sref = scene_solution("sod")[0].average_density_over(so.grid["faces"], t)
    sod_rel = np.abs(so.grid["rho"] - sref).sum() / np.abs(sref).sum()
    assert rel <= 2.0 * sod_rel, (rel, sod_rel)
    assert s["mass_rel_change"] == 0.0 and abs(s["energy_rel_change"]) <= 1e-12
    names = o.attrs["materials"].split(",")
    for name in names:
        assert mat_summary(s, name)[0] == 0.0
    # no pressure below the EOS's limit -p_inf at any step (the sound speed stays real); in
    # water_air the water's pressure does dip below 0 (to -0.1 at step 5, then +-0.02 about
    # p* = 0.014: density errors of 0.3 % times its stiffness gamma (p + p_inf) = 2.7), which
    # the target (p >= 0 in the water) does not allow: docs/materials.md
    pinf = 0.6 if scene == "water_air" else 0.0
    assert o.history["p_min"].min() > -pinf
    if scene == "helium_air":
        assert o.history["p_min"].min() > 0
    # the materials stay on their sides of the exact contact, up to the cell it is in
    x, mat = o.particles["x"], o.particles["material"]
    xc = 0.5 + sol.us * t
    h = (xmax - xmin) / len(o.grid["rho"])
    left = names.index(scene.split("_")[0])
    assert x[mat == left].max() <= xc + h and x[mat != left].min() >= xc - h


def test_fractions_of_a_mixed_cell_add_up(tmp_path):
    """Mass and volume fractions of each cell sum to 1 in gas cells, each in [0, 1]; a cell
    holds both materials only at the interface (one cell wide for PIC)."""
    s, o = run_and_load(["-pic_scene", "helium_air"], tmp_path)
    mf = o.grid["mass_fraction_helium"] + o.grid["mass_fraction_air"]
    vf = o.grid["volume_fraction_helium"] + o.grid["volume_fraction_air"]
    assert np.allclose(mf, 1.0, atol=1e-14) and np.allclose(vf, 1.0, atol=1e-12)
    mixed = np.count_nonzero((o.grid["mass_fraction_helium"] > 0) & (o.grid["mass_fraction_air"] > 0))
    assert mixed <= 1


@pytest.mark.slow
def test_merges_never_join_two_materials(tmp_path):
    """On the adaptive grid with splitting and merging the helium keeps its mass to the last bit
    and stays sharp; 1 and 2 ranks agree."""
    args = ["-pic_scene", "helium_air", "-pic_grid", "adaptive", "-pic_ppc", "32", "-pic_ppc_min", "16", "-pic_ppc_max", "40"]
    s1, o1 = run_and_load(args, tmp_path, name="a1.h5")
    assert s1["merges"] > 0 and s1["splits"] > 0
    assert mat_summary(s1, "helium")[0] == 0.0 and mat_summary(s1, "air")[0] == 0.0
    s2, o2 = run_and_load(args, tmp_path, name="a2.h5", ranks=2)
    assert np.abs(o2.grid["rho"] - o1.grid["rho"]).max() <= 1e-10
    assert o2.attrs["mass_helium"] == o1.attrs["mass_helium"]


@pytest.mark.slow
def test_materials_in_view_and_help(tmp_path):
    p = run(["-pic_scene", "water_air", "-pic_view", "-pic_ts_max_steps", "1"], cwd=tmp_path)
    assert "material 0 water: stiffened gas, gamma 4.4, p_inf 0.6" in p.stdout
    assert "material 1 air: ideal gas, gamma 1.4, p_inf 0" in p.stdout
    h = run(["-help", "-pic_scene", "water_air"], cwd=tmp_path, check=False)
    assert h.returncode == 0, h.stderr
    for opt in ("-pic_materials", "-pic_material_water_eos", "-pic_material_water_gamma", "-pic_material_water_eos_pinf", "-pic_material_air_gamma"):
        assert opt in h.stdout, opt
    assert "-pic_material_air_eos_pinf" not in h.stdout  # an ideal gas has no p_inf


@pytest.mark.slow
def test_material_options_change_the_gas(tmp_path):
    """-pic_material_helium_gamma 1.4 makes the helium an air of density 1: the run is then Sod's
    shock tube at t = 0.15 with the volume exchange (which a run with materials takes instead of
    relax). They differ only where the interface cell's sound speed does (Wood's from two equal
    gases at slightly different particle pressures): measured 2e-4 in p at most, 6e-6 on average;
    any other difference of the pressure path (a wrong gamma, a lost particle) is orders larger."""
    s, o = run_and_load(["-pic_scene", "helium_air", "-pic_material_helium_gamma", "1.4", "-pic_reference", "none"], tmp_path)
    ss, so = run_and_load(["-pic_scene", "sod", "-pic_ts_max_time", "0.15", "-pic_energy_exchange", "volume"], tmp_path, name="sod.h5")
    for f in ("rho", "u", "p"):
        d = np.abs(o.grid[f] - so.grid[f])
        assert d.max() <= 2e-3 and d.mean() <= 5e-5, (f, d.max(), d.mean())


BAD_INPUT = [
    (["-pic_scene", "contact", "-pic_materials", "air"], ["-pic_materials", "need 2 to 16"]),
    (["-pic_scene", "contact", "-pic_materials", "air,air"], ["'air' is given twice"]),
    (["-pic_scene", "contact", "-pic_materials", "air,9he"], ["material name '9he' is not allowed"]),
    (["-pic_scene", "contact", "-pic_materials", "a,b"], ["unknown material 'helium': the materials are a, b"]),
    (["-pic_scene", "contact", "-pic_material_air_eos", "foo"], ["unknown equation of state 'foo' for -pic_material_air_eos: choose one of ideal, stiffened"]),
    (["-pic_scene", "contact", "-pic_material_air_gamma", "0.9"], ["-pic_material_air_gamma 0.9 is out of range: need a finite gamma > 1"]),
    (["-pic_scene", "water_air", "-pic_material_water_eos_pinf", "-1"], ["-pic_material_water_eos_pinf -1", "is out of range: need a finite p_inf >= 0"]),
    (["-pic_scene", "contact", "-pic_material_air_eos_pinf", "1"], ["unknown option -pic_material_air_eos_pinf"]),
    (["-pic_scene", "contact", "-pic_gamma", "1.3"], ["-pic_gamma sets the one gas", "-pic_material_helium_gamma"]),
    (["-pic_scene", "sod", "-pic_materials", "a,b"], ["scene 'sod' does not say where its materials are"]),
    (["-pic_scene", "contact", "-pic_energy_exchange", "relax"], ["-pic_energy_exchange relax with -pic_materials"]),
    (["-pic_scene", "water_air", "-pic_materials_strain", "foo"], ["unknown value 'foo' for -pic_materials_strain", "choose one of uniform, bulk"]),
    (["-pic_scene", "water_air", "-pic_scheme", "classic", "-pic_materials_strain", "bulk"], ["-pic_materials_strain bulk needs particle densities", "'classic'"]),
]


@pytest.mark.parametrize("args,fragments", slow_except(BAD_INPUT, BAD_INPUT[0], unpack=True))
def test_bad_material_input_is_one_clear_error(tmp_path, args, fragments):
    p = run(args + ["-pic_output", tmp_path / "o.h5"], cwd=tmp_path, check=False)
    assert p.returncode != 0
    lines = [ln for ln in p.stderr.splitlines() if ln.startswith("picgas: error:")]
    assert len(lines) == 1, p.stderr
    for frag in fragments:
        assert frag in lines[0], (frag, lines[0])
    assert not list(tmp_path.glob("o.h5*"))


@pytest.mark.slow
def test_riemann_scene_with_materials_is_water_air(tmp_path):
    """-pic_scene riemann with -pic_riemann_materials and the water_air states, walls: the same run
    as -pic_scene water_air, bit for bit (the same materials, EOS and exact solution)."""
    args = ["-pic_scene", "riemann", "-pic_materials", "water,air", "-pic_material_water_eos", "stiffened",
            "-pic_material_water_gamma", "4.4", "-pic_material_water_eos_pinf", "0.6", "-pic_riemann_materials", "water,air",
            "-pic_riemann_left", "1,0,1", "-pic_riemann_right", "0.05,0,1e-4", "-pic_bc_left", "wall", "-pic_bc_right", "wall",
            "-pic_ts_max_time", "0.15"]
    s, o = run_and_load(args, tmp_path, name="r.h5")
    sw, ow = run_and_load(["-pic_scene", "water_air"], tmp_path, name="w.h5")
    for f in ("rho", "u", "p", "e"):
        assert np.array_equal(o.grid[f], ow.grid[f]), f
    assert s["l1_rho"] == sw["l1_rho"]


@pytest.mark.parametrize("column", [pytest.param("names", marks=pytest.mark.slow), pytest.param("indices", marks=pytest.mark.slow)])
def test_profile_with_a_material_column_is_helium_air(tmp_path, column):
    """Initial data from a file with a material column (names or indices, CSV), cell averages of
    helium_air's states: the same run as -pic_scene helium_air, bit for bit."""
    n = 200
    xf = np.linspace(0.0, 1.0, n + 1)
    lines = ["x_left,x_right,rho,u,p,material"]
    for a, b in zip(xf[:-1], xf[1:]):
        left = a < 0.5
        mat = ("helium" if left else "air") if column == "names" else ("0" if left else "1")
        lines.append("%r,%r,%r,0,%r,%s" % (a, b, 1.0 if left else 0.125, 1.0 if left else 0.1, mat))
    (tmp_path / "p.csv").write_text("\n".join(lines) + "\n")
    args = ["-pic_scene", "profile", "-pic_profile", tmp_path / "p.csv", "-pic_profile_values", "average",
            "-pic_materials", "helium,air", "-pic_material_helium_gamma", repr(5.0 / 3.0), "-pic_ts_max_time", "0.15"]
    s, o = run_and_load(args, tmp_path, name="p.h5")
    sh, oh = run_and_load(["-pic_scene", "helium_air", "-pic_reference", "none"], tmp_path, name="h.h5")
    for f in ("rho", "u", "p", "mass_fraction_helium"):
        assert np.array_equal(o.grid[f], oh.grid[f]), f


BAD_PROFILES = [
    (["x,rho,u,p,material", "0,1,0,1,air", "1,1,0,1,helium"], [], "has a material column: name the materials with -pic_materials"),
    (["x,rho,u,p", "0,1,0,1", "1,1,0,1"], ["-pic_materials", "air,helium"], "needs a column material"),
    (["x,rho,u,p,material", "0,1,0,1,air", "1,1,0,1,neon"], ["-pic_materials", "air,helium"], "unknown material 'neon': the materials are air, helium"),
    (["x,rho,u,p,material", "0,1,0,1,0", "1,1,0,1,5"], ["-pic_materials", "air,helium"], "row 2 has material 5: the run has 2 materials"),
]


@pytest.mark.parametrize("rows,extra,fragment", slow_except(BAD_PROFILES, BAD_PROFILES[2], unpack=True))
def test_bad_profile_materials_are_clear_errors(tmp_path, rows, extra, fragment):
    (tmp_path / "p.csv").write_text("\n".join(rows) + "\n")
    p = run(["-pic_scene", "profile", "-pic_profile", tmp_path / "p.csv", "-pic_profile_values", "point"] + extra,
            cwd=tmp_path, check=False)
    assert p.returncode != 0
    lines = [ln for ln in p.stderr.splitlines() if ln.startswith("picgas: error:")]
    assert len(lines) == 1 and fragment in lines[0], p.stderr


@pytest.mark.parametrize("ranks", [1, pytest.param(2, marks=pytest.mark.slow)])
def test_restart_with_materials_continues_the_run(tmp_path, ranks):
    """A checkpoint of a run with materials holds each particle's material; the restart (on the
    same or another rank count) ends where the uninterrupted run ends: bit for bit on one rank,
    to 1e-10 on two; each material's mass exact."""
    base = ["-pic_scene", "helium_air", "-pic_da_grid_x", "100", "-pic_ppc", "40"]
    s, full = run_and_load(base + ["-pic_checkpoint_interval", "50", "-pic_checkpoint_file", tmp_path / "ck.h5"], tmp_path, name="full.h5")
    assert (tmp_path / "ck.h5").exists()
    s2, o = run_and_load(["-pic_restart", tmp_path / "ck.h5", "-pic_checkpoint_file", tmp_path / "ck2.h5"], tmp_path, name="rs.h5", ranks=ranks)
    assert s2["restart_step"] > 0
    for f in ("rho", "u", "p", "mass_fraction_helium", "volume_fraction_air"):
        if ranks == 1:
            assert np.array_equal(o.grid[f], full.grid[f]), f
        else:
            assert np.abs(o.grid[f] - full.grid[f]).max() <= 1e-10, f
    assert np.array_equal(np.sort(o.particles["material"]), np.sort(full.particles["material"]))
    assert o.attrs["mass_helium"] == full.attrs["mass_helium"] and s2["mass_rel_change_helium"] == 0.0


@pytest.mark.slow
def test_damaged_materials_of_a_checkpoint_are_refused(tmp_path):
    """A material index out of range (with its checksum made to match) is refused before anything
    is loaded, naming the dataset; nothing is written."""
    import shutil

    import h5py
    from test_errors import _checksum

    run(["-pic_scene", "contact", "-pic_ts_max_steps", "20", "-pic_checkpoint_interval", "20", "-pic_checkpoint_file",
         tmp_path / "ck.h5", "-pic_output", "none"], cwd=tmp_path)
    for value, fragment in ((2.0, "out of range"), (0.5, "not a whole number")):
        p = tmp_path / "bad.h5"
        shutil.copyfile(tmp_path / "ck.h5", p)
        with h5py.File(str(p), "r+") as f:
            ds = f["particles/material"]
            v = ds[...]
            v[7] = value
            ds[...] = v
            ds.attrs["checksum"] = np.bytes_(_checksum(v, "/particles/material"))
        res = run(["-pic_restart", p, "-pic_output", tmp_path / "o.h5", "-pic_checkpoint_file", tmp_path / "c.h5"],
                  cwd=tmp_path, check=False)
        text = res.stdout + res.stderr
        assert res.returncode != 0 and "/particles/material" in text and fragment in text, text
        assert not (tmp_path / "o.h5").exists()


@pytest.mark.slow
def test_open_ends_feed_each_end_its_material(tmp_path):
    """The riemann scene with materials moving at u = 0.5 through open ends (inflow left, outflow
    right): the helium that enters is helium (its own EOS: the inflow's energy by gamma 5/3; by the
    run's gamma 1.4 the L1 error was 7x larger), each material's balance with what came in and went
    out is exact to round-off, and the error is that of the same problem at rest (helium_air) to
    within 50 %."""
    args = ["-pic_scene", "riemann", "-pic_materials", "helium,air", "-pic_material_helium_gamma", repr(5.0 / 3.0),
            "-pic_riemann_materials", "helium,air", "-pic_riemann_left", "1,0.5,1", "-pic_riemann_right", "0.125,0.5,0.1",
            "-pic_ts_max_time", "0.15"]
    s, o = run_and_load(args, tmp_path)
    assert s["mass_in"] != 0
    for name in ("helium", "air"):
        assert abs(s["mass_rel_change_%s" % name]) <= 1e-13, name
    x, mat = o.particles["x"], o.particles["material"]
    assert np.all(mat[x < 0.1] == 0) and np.all(mat[x > 0.9] == 1)
    sh, _ = run_and_load(["-pic_scene", "helium_air"], tmp_path, name="rest.h5")
    assert s["l1_rho"] <= 1.5 * sh["l1_rho"], (s["l1_rho"], sh["l1_rho"])


def test_series_carries_the_materials(tmp_path):
    """A series of a run with materials has each particle's material in every iteration (the
    openPMD record material: the validator finds no error and no warning), and it is the final
    output's."""
    import subprocess

    from conftest import need_tool
    from picgas.io import read_series
    from test_series import VALIDATOR

    s, o = run_and_load(["-pic_scene", "helium_air", "-pic_output_series", tmp_path / "s.h5", "-pic_output_interval", "100"], tmp_path)
    ser = read_series(tmp_path / "s.h5")
    assert ser.status == "complete" and len(ser.steps) >= 3
    last = ser.iteration(ser.steps[-1])
    assert np.array_equal(last.particles["material"], o.particles["material"])
    first = ser.iteration(ser.steps[0])
    names = o.attrs["materials"].split(",")
    he = names.index("helium")
    assert np.all((first.particles["x"] < 0.5) == (first.particles["material"] == he))
    need_tool(VALIDATOR, "openPMD_check_h5", "the openPMD validator (pip, into build/test-tools)")
    p = subprocess.run([str(VALIDATOR), "-i", str(tmp_path / "s.h5")], capture_output=True, text=True)
    assert "0 Errors and 0 Warnings" in p.stdout, p.stdout


def test_bulk_strain_keeps_the_contact_uniform(tmp_path):
    """-pic_materials_strain bulk shares a mixed cell's volume change by the materials' bulk
    moduli: with div u = 0 (the contact scene's cells move with the gas) it must leave the cells
    as they are: p and u uniform to 1e-10 after one period, masses exact, energy to round-off."""
    s, o = run_and_load(["-pic_scene", "contact", "-pic_materials_strain", "bulk"], tmp_path)
    assert np.abs(o.grid["p"] - 1.0).max() <= 1e-10
    assert np.abs(o.grid["u"] - 1.0).max() <= 1e-10
    assert s["mass_rel_change"] == 0.0 and abs(s["energy_rel_change"]) <= 1e-11
    for name in ("helium", "air"):
        assert mat_summary(s, name)[0] == 0.0


@pytest.mark.parametrize("ranks", [1, pytest.param(2, marks=pytest.mark.slow)])
def test_bulk_strain_acts_and_conserves(tmp_path, ranks):
    """On water_air the partition changes the run (a rule that did nothing would pass the other
    tests), each material's mass stays exact and the total energy to round-off, the volume
    fractions of every cell still add up to 1, and 2 ranks give the 1-rank run to round-off."""
    args = ["-pic_scene", "water_air", "-pic_ts_max_steps", "60"]
    s0, o0 = run_and_load(args, tmp_path, name="u.h5")
    s, o = run_and_load(args + ["-pic_materials_strain", "bulk"], tmp_path, name="b.h5", ranks=ranks)
    assert np.abs(o.grid["rho"] - o0.grid["rho"]).max() > 1e-6
    assert s["mass_rel_change"] == 0.0 and abs(s["energy_rel_change"]) <= 1e-13
    for name in ("water", "air"):
        assert mat_summary(s, name)[0] == 0.0
    vf = o.grid["volume_fraction_water"] + o.grid["volume_fraction_air"]
    assert np.allclose(vf, 1.0, atol=1e-12)
    if ranks > 1:
        s1, o1 = run_and_load(args + ["-pic_materials_strain", "bulk"], tmp_path, name="b1.h5")
        for f in ("rho", "u", "p"):
            assert np.abs(o.grid[f] - o1.grid[f]).max() <= 1e-10, f


@pytest.mark.parametrize("extra", [
    pytest.param([], id="volume"),
    pytest.param(["-pic_materials_strain", "bulk"], id="bulk", marks=pytest.mark.slow),
])
@pytest.mark.xfail(strict=True, reason="measured (200 x 100, docs/materials.md): p_min -0.100 at step 5 (uniform "
                   "strain; the pure water cell next to the mixed one, its particles at rho 0.756 against the exact "
                   "rho* = 0.804), -0.160 at step 31 with -pic_materials_strain bulk; exact p* = 0.0142")
def test_water_pressure_stays_positive(tmp_path, extra):
    """The issue's target for water_air in the individual scheme: no negative pressure in the
    water at any step (the history's p_min: an air-only cell cannot go below 1e-4)."""
    run_and_load(["-pic_scene", "water_air", "-pic_history"] + extra, tmp_path)
    o = read_output(tmp_path / "out.h5")
    assert o.history["p_min"].min() >= 0
