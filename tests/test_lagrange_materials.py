"""The Lagrangian scheme with several materials (issue 18): one material per zone, each zone's
pressure by its own stiffened gas. A Lagrangian scheme keeps a material contact exactly (the
interface is a zone face moving with the gas), so it is the reference of the PIC schemes'
materials: the contact scene, the two-material shock tubes against their exact solutions, each
material's mass exact and the energy to round-off, 1 and 2 ranks alike, restarts, the open ends,
the checkpoint's /checkpoint/zone_material checked, single-material runs unchanged; and the
scene helium_slab, a Mach 1.22 shock through a helium slab, where the individual scheme at 400
cells x 100 particles must hold p and u across both interfaces within 2 % of a converged
lagrange run (the target of the issue)."""
import math
import sys

import h5py
import numpy as np
import pytest

from conftest import BINARY, SLOW, SOURCE_DIR, run, run_and_load, slow_except
from picgas.io import read_output
from test_checkpoint import assert_identical_files, same_summary
from test_errors import _checksum, check_failed_cleanly  # the checkpoint checksum (src/checkpoint.c)

sys.path.insert(0, str(SOURCE_DIR / "scripts"))
import output_hashes as oh  # noqa: E402

LAG = ["-pic_scheme", "lagrange"]


def zones(path):
    with h5py.File(str(path), "r") as f:
        return {k: f["zones"][k][...] for k in f["zones"]}


def names_of(o):
    return o.attrs["materials"].split(",")


def mass_change(s, name):
    return s["mass_rel_change_%s" % name]


def interfaces(z):
    """The zone faces where the material changes: the interfaces, exactly (a zone is of one
    material for ever)."""
    return z["xface"][np.nonzero(np.diff(z["material"]))[0]]


# --- the contact, rank counts -------------------------------------------------------------


def test_contact_keeps_pressure_and_velocity_uniform(tmp_path):
    """Air and helium (gamma 1.4 and 5/3, density ratio 1e3) at one pressure moving with u = 1
    once round the periodic domain: a Lagrangian zone of one material keeps its own EOS, so p and
    u stay uniform (to 1e-10, at every step: the history's extrema; measured 6e-13 in p, 3e-12 in
    u) and every zone comes back to where it started with its material."""
    s, _ = run_and_load(["-pic_scene", "contact", "-pic_history"] + LAG, tmp_path)
    o, z = read_output(tmp_path / "out.h5"), zones(tmp_path / "out.h5")
    for p in (o.grid["p"], z["p"], o.history["p_min"], o.history["p_max"]):
        assert np.abs(p - 1.0).max() <= 1e-10
    for u in (o.grid["u"], z["u"], z["v"], o.history["u_min"], o.history["u_max"]):
        assert np.abs(u - 1.0).max() <= 1e-10
    assert s["l1_rho"] <= 1e-10
    assert s["mass_rel_change"] == 0.0 and abs(s["energy_rel_change"]) <= 1e-12
    names = names_of(o)
    for name in names:
        assert mass_change(s, name) == 0.0
    x = np.mod(z["x"], 1.0)
    he = names.index("helium")
    assert np.array_equal(z["material"] == he, (x >= 0.25) & (x < 0.75))
    assert set(np.unique(z["material"])) == {0.0, 1.0}
    # the masses of the output are the zones': helium 1e-3 x 0.5, air 0.5
    assert o.attrs["mass_helium"] == pytest.approx(5e-4, rel=1e-14)
    assert o.attrs["mass_air"] == pytest.approx(0.5, rel=1e-14)
    for q in ("mass", "volume"):
        f = o.grid["%s_fraction_helium" % q] + o.grid["%s_fraction_air" % q]
        assert np.abs(f - 1.0).max() <= 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("scene,extra", [("contact", ["-pic_ts_max_time", 0.3]), ("water_air", [])])
def test_one_and_two_ranks_agree(tmp_path, scene, extra):
    """The same zones and cells on 1 and 2 ranks (to 1e-10; the scheme repeats the neighbour's
    node update bit for bit, measured identical), each material's mass to the last bit."""
    args = ["-pic_scene", scene] + LAG + extra
    s1, o1 = run_and_load(args, tmp_path, name="r1.h5")
    s2, o2 = run_and_load(args, tmp_path, name="r2.h5", ranks=2)
    z1, z2 = zones(tmp_path / "r1.h5"), zones(tmp_path / "r2.h5")
    assert set(z1) == set(z2) and "material" in z1
    for k in z1:
        assert np.abs(z1[k] - z2[k]).max() <= 1e-10 * max(1.0, np.abs(z1[k]).max()), k
    for k in o1.grid:
        assert np.abs(o1.grid[k] - o2.grid[k]).max() <= 1e-10 * max(1.0, np.abs(o1.grid[k]).max()), k
    for name in names_of(o1):
        assert o1.attrs["mass_" + name] == o2.attrs["mass_" + name]
        assert s1["energy_" + name] == pytest.approx(s2["energy_" + name], rel=1e-12)


# --- the two-material shock tubes against their exact solutions ------------------------------

# measured relative L1 density errors (vs /exact) at 200 and 800 cells, and the orders:
#   helium_air 4.66e-3, 1.11e-3 (order 1.03); water_air 2.91e-3, 7.32e-4 (order 1.00)
@pytest.mark.slow
@pytest.mark.parametrize("scene", ["helium_air", "water_air"])
def test_two_material_shock_tube_converges(tmp_path, scene):
    """The L1 density error against the exact two-material Riemann solution (the output's
    /exact) falls from 200 to 800 cells at order >= 0.6; each material's mass is exact, the energy
    conserved to round-off, the interface (a zone face) is within a cell of the exact contact,
    and no pressure at any step is below -p_inf (the stiffened gas's limit: the sound speed
    stays real; the water's p >= 0 is test_water_pressure_stays_positive)."""
    errs = {}
    for n in (200, 800):
        s, _ = run_and_load(["-pic_scene", scene, "-pic_da_grid_x", n, "-pic_history"] + LAG, tmp_path, name="n%d.h5" % n)
        o = read_output(tmp_path / ("n%d.h5" % n))
        z = zones(tmp_path / ("n%d.h5" % n))
        errs[n] = np.abs(o.grid["rho"] - o.exact["rho"]).sum() / np.abs(o.exact["rho"]).sum()
        assert s["mass_rel_change"] == 0.0 and abs(s["energy_rel_change"]) <= 1e-12
        names = names_of(o)
        for name in names:
            assert mass_change(s, name) == 0.0
        # the zones of the left material are those left of the one interface
        left = names.index(scene.split("_")[0])
        (xi,) = interfaces(z)
        assert np.all((z["material"] == left) == (z["x"] < xi))
        from picgas.exact import scene_solution
        sol, _, t = scene_solution(scene)
        assert abs(xi - (0.5 + sol.us * t)) <= 1.0 / n
        pinf = 0.6 if scene == "water_air" else 0.0
        assert o.history["p_min"].min() > -pinf
        if scene == "helium_air":
            assert o.history["p_min"].min() > 0
    order = math.log(errs[200] / errs[800]) / math.log(4.0)
    assert order >= 0.6, (errs, order)


@pytest.mark.xfail(strict=True, reason="measured: the history's p_min is -0.0864 at step 13 (the water zone at the interface "
                   "over-expands at start-up, its own p -0.133), the same at 200, 400, 800, 1600 cells, with "
                   "-pic_lagrange_predictor 0 (-0.119), more viscosity (-0.081) or CFL 0.2 (-0.091); it travels with the "
                   "rarefaction's tail (p -0.012 at t = 0.15 with 200 cells, gone with 800); exact p* = 0.0142")
def test_water_pressure_stays_positive(tmp_path):
    """The issue's target for water_air: no negative pressure in the water at any step (the
    history's p_min, over the remapped cells: the air's p is 1e-4 and above). The PIC schemes miss
    it too (test_materials.py: -0.1 at step 5)."""
    run_and_load(["-pic_scene", "water_air", "-pic_history"] + LAG, tmp_path)
    o = read_output(tmp_path / "out.h5")
    assert o.history["p_min"].min() >= 0


def test_water_pressure_after_start_up(tmp_path):
    """What holds in water_air: at 800 cells the water's zones have p >= 0 at t = 0.15 (the
    start-up dip has left with the rarefaction), and the zones' pressures are each their own
    material's EOS: p = (gamma - 1) rho e - gamma pinf with the water's (4.4, 0.6), the air's
    (1.4, 0)."""
    run_and_load(["-pic_scene", "water_air", "-pic_da_grid_x", 800] + LAG, tmp_path)
    z = zones(tmp_path / "out.h5")
    o = read_output(tmp_path / "out.h5")
    water = z["material"] == names_of(o).index("water")
    g = np.where(water, 4.4, 1.4)
    pinf = np.where(water, 0.6, 0.0)
    assert np.abs(z["p"] - ((g - 1) * z["rho"] * z["e"] - g * pinf)).max() <= 1e-12
    assert z["p"][water].min() >= 0


# --- open ends --------------------------------------------------------------------------------


@pytest.mark.slow
def test_open_ends_take_the_materials(tmp_path):
    """helium_air with an inflow end on the left (the helium's state moving in at u = 0.2) and
    an outflow end on the right: the inflow gas is helium, converted by helium's EOS (p = 1 and
    u = 0.2 exactly in the cells it fills; the one gas of -pic_gamma 1.4 would give p = 1.67),
    each material's mass is exact, the energy balance (with the work through the ends) to
    round-off. Then with the helium at rest (inflow = its initial state) the right end lets the
    air's shock out: at t = 0.35 (the shock left at 0.27) the solution is still the exact one of
    the infinite tube (measured relative L1 of rho 4.1e-3; with walls, the shock reflected: 2.6e-2)."""
    s, _ = run_and_load(["-pic_scene", "helium_air", "-pic_bc_left", "inflow", "-pic_inflow_left", "1,0.2,1",
                         "-pic_bc_right", "outflow"] + LAG, tmp_path, name="in.h5")
    o = read_output(tmp_path / "in.h5")
    z = zones(tmp_path / "in.h5")
    xl = 2 * z["x"][0] - z["xface"][0]  # the left end node: the inflow gas fills [0, xl]
    inflow = o.grid["faces"][1:] <= xl
    assert np.count_nonzero(inflow) >= 2
    assert np.abs(o.grid["p"][inflow] - 1.0).max() <= 1e-12
    assert np.abs(o.grid["u"][inflow] - 0.2).max() <= 1e-12
    assert np.all(o.grid["mass_fraction_helium"][inflow] == 1.0)
    assert s["energy_in"] > 0 and abs(s["energy_rel_change"]) <= 1e-12
    for name in names_of(o):
        assert mass_change(s, name) == 0.0
    s, _ = run_and_load(["-pic_scene", "helium_air", "-pic_bc_left", "inflow", "-pic_inflow_left", "1,0,1",
                         "-pic_bc_right", "outflow", "-pic_ts_max_time", 0.35] + LAG, tmp_path, name="out.h5")
    o = read_output(tmp_path / "out.h5")
    rel = np.abs(o.grid["rho"] - o.exact["rho"]).sum() / np.abs(o.exact["rho"]).sum()
    assert rel <= 5e-3, rel


def test_view_says_each_zone_is_one_material(tmp_path):
    p = run(["-pic_scene", "water_air", "-pic_view", "-pic_ts_max_steps", 1, "-pic_output", "o.h5"] + LAG, cwd=tmp_path)
    assert "2 materials, a mixed cell's pressure the volume average of its zones' (each zone one material)" in p.stdout
    assert "material 0 water: stiffened gas, gamma 4.4, p_inf 0.6" in p.stdout
    assert "each zone of one material, the scene's at its centre at t = 0" in p.stdout
    assert "mass_rel_change_water=0.000e+00" in p.stdout


# --- checkpoints --------------------------------------------------------------------------------

WATER = ["-pic_scene", "water_air"] + LAG


@pytest.mark.slow
def test_restart_is_the_uninterrupted_run(tmp_path):
    """Checkpoint at step 200 of water_air (1 rank), restarted on 1 rank: the final file and
    summary are the uninterrupted run's bit for bit (zones, their materials, cells, fractions,
    masses); restarted on 2 ranks: the same to 1e-10 and each material's mass to the last bit."""
    s_full, _ = run_and_load(WATER, tmp_path, name="full.h5")
    ck = tmp_path / "ck.h5"
    run(WATER + ["-pic_checkpoint_interval", 100, "-pic_checkpoint_file", ck, "-pic_ts_max_steps", 250, "-pic_output",
                 tmp_path / "part.h5"], cwd=tmp_path)
    with h5py.File(str(ck), "r") as f:
        assert f.attrs["step"] == 200
        zm = f["checkpoint/zone_material"]
        assert zm.shape == (200,) and sorted(np.unique(zm[...])) == [0.0, 1.0]
        assert zm.attrs["materials"].decode() == "water:stiffened:4.4000000000000004:0.59999999999999998,air:ideal:1.3999999999999999:0"
    for ranks in (1, 2):
        out = tmp_path / ("rest%d.h5" % ranks)
        res = run(["-pic_restart", ck, "-pic_ts_max_steps", 100000, "-pic_output", out, "-pic_checkpoint_file",
                   tmp_path / ("ck-r%d.h5" % ranks)], ranks=ranks, cwd=tmp_path)
        assert res.summary["restart_step"] == 200
        if ranks == 1:
            same_summary(res.summary, s_full)
            assert_identical_files(out, tmp_path / "full.h5")
        else:
            full, rest = read_output(tmp_path / "full.h5"), read_output(out)
            zf, zr = zones(tmp_path / "full.h5"), zones(out)
            for k in zf:
                assert np.abs(zf[k] - zr[k]).max() <= 1e-10, k
            for k in full.grid:
                assert np.abs(full.grid[k] - rest.grid[k]).max() <= 1e-10, k
            for name in ("water", "air"):
                assert rest.attrs["mass_" + name] == full.attrs["mass_" + name]
                assert res.summary["mass_rel_change_" + name] == 0.0


@pytest.fixture(scope="module")
def water_checkpoint(tmp_path_factory):
    d = tmp_path_factory.mktemp("ck")
    run(WATER + ["-pic_checkpoint_interval", 50, "-pic_checkpoint_file", "ck.h5", "-pic_ts_max_steps", 50,
                 "-pic_output", "out.h5"], cwd=d)
    return d / "ck.h5"


def _zone_material(change, fix_checksum=True):
    def make(f):
        ds = f["checkpoint/zone_material"]
        v = ds[...]
        change(v)
        ds[...] = v
        if fix_checksum:
            ds.attrs["checksum"] = np.bytes_(_checksum(v, "/checkpoint/zone_material"))
    return make


def _missing(f):
    del f["checkpoint/zone_material"]


def _other_materials(f):
    f["checkpoint/zone_material"].attrs["materials"] = np.bytes_("water:stiffened:4.4:0.5,air:ideal:1.3999999999999999:0")


DAMAGED = [
    ("not-whole", _zone_material(lambda v: v.__setitem__(5, 0.5)),
     ["is damaged", "/checkpoint/zone_material[5] = 0.5 is not a whole number"]),
    ("out-of-range", _zone_material(lambda v: v.__setitem__(3, 2.0)),
     ["is damaged", "/checkpoint/zone_material[3] = 2 is out of range (need >= 0 and <= 1)"]),
    ("nan", _zone_material(lambda v: v.__setitem__(7, np.nan)), ["is damaged", "/checkpoint/zone_material[7] = nan"]),
    ("bit-rot", _zone_material(lambda v: v.__setitem__(150, 0.0), fix_checksum=False),
     ["is corrupted", "checksum of dataset /checkpoint/zone_material"]),
    ("missing", _missing, ["is damaged", "no dataset /checkpoint/zone_material"]),
    ("other-materials", _other_materials, ["was written with the materials water:stiffened:4.4:0.5", "give the checkpoint's materials"]),
]


@pytest.mark.parametrize("make,fragments", [pytest.param(m, f, id=i, marks=SLOW) for i, m, f in DAMAGED])
def test_damaged_zone_material_is_refused(tmp_path, water_checkpoint, make, fragments):
    """A damaged /checkpoint/zone_material: one error line naming -pic_restart and the dataset,
    non-zero exit, nothing written."""
    bad = tmp_path / "ck.h5"
    bad.write_bytes(water_checkpoint.read_bytes())
    with h5py.File(str(bad), "r+") as f:
        make(f)
    res = run(["-pic_restart", "ck.h5", "-pic_output", "out.h5", "-pic_checkpoint_file", "new-ck.h5"], cwd=tmp_path,
              check=False)
    check_failed_cleanly(res, ["-pic_restart 'ck.h5'"] + fragments)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ck.h5"]


# --- one gas: unchanged -------------------------------------------------------------------------

LAGRANGE_CONFIGS = [n for n in oh.CONFIGS if "lagrange" in n]


@pytest.mark.parametrize("name", slow_except(LAGRANGE_CONFIGS, "sod-lagrange"))
def test_single_material_lagrange_unchanged(tmp_path, name):
    """The lagrange configurations of scripts/output_hashes.py hash as stored (the
    single-material path is the one of before, bit for bit), and their outputs and checkpoints
    hold nothing of the materials."""
    ref = oh.load_reference(SOURCE_DIR / "tests" / "data" / "output_hashes.json")["configs"][name]
    new = oh.run_config(BINARY, oh.CONFIGS[name], tmp_path, runner=lambda a, r, c: run(a, ranks=r, cwd=c).stdout)
    assert not oh.compare(ref, new)


def test_single_material_files_have_no_materials(tmp_path):
    run(["-pic_scene", "sod", "-pic_da_grid_x", 50, "-pic_checkpoint_interval", 20, "-pic_checkpoint_file", "ck.h5",
         "-pic_output", "out.h5"] + LAG, cwd=tmp_path)
    with h5py.File(str(tmp_path / "ck.h5"), "r") as f:
        assert sorted(f["checkpoint"]) == ["faces", "zones"]
    with h5py.File(str(tmp_path / "out.h5"), "r") as f:
        assert "material" not in f["zones"] and "materials" not in f.attrs
        assert not [k for k in f["grid"] if "fraction" in k]


# --- helium_slab: the individual scheme against a converged lagrange run ------------------------

SLAB = ["-pic_scene", "helium_slab"]


@pytest.fixture(scope="module")
def slab(tmp_path_factory):
    """The lagrange runs of helium_slab at 400, 800 and 3200 cells (the reference): {n: path},
    and their summaries as slab["summary"][n]."""
    d = tmp_path_factory.mktemp("slab")
    out = {"summary": {}}
    for n in (400, 800, 3200):
        out["summary"][n], _ = run_and_load(SLAB + LAG + ["-pic_da_grid_x", n], d, name="lag%d.h5" % n)
        out[n] = d / ("lag%d.h5" % n)
    return out


def windows(ref_path, h=1.0 / 400):
    """The four windows "across the interfaces": the interfaces a, b are the reference's zone
    faces where the material changes; each window starts 2 cells of the 400-cell grid (d = 2 h)
    from its interface and stays inside one plateau of the wave diagram (src/scenes/heliumslab.c:
    at t = 0.22 the wall's fan is left of 0.39, a at 0.454, the reflected shock at 0.574, b at
    0.822, the transmitted shock at 0.896): air [a - 0.05, a - d], helium [a + d, a + 0.07],
    helium [b - 0.15, b - d], air [b + d, b + 0.05]."""
    a, b = interfaces(zones(ref_path))
    d = 2 * h
    return {"air left of a": (a - 0.05, a - d), "helium right of a": (a + d, a + 0.07),
            "helium left of b": (b - 0.15, b - d), "air right of b": (b + d, b + 0.05)}


def window_values(o, lo, hi, field):
    x = o.grid["x"]
    return o.grid[field][(x >= lo) & (x <= hi)]


def plateau_errors(path, ref_path):
    """{(window, field): the largest |v - v_ref| / v_ref over the run's cells in the window}, v_ref
    the reference's plateau value (its mean over the window)."""
    o, ref = read_output(path), read_output(ref_path)
    err = {}
    for w, (lo, hi) in windows(ref_path).items():
        for f in ("p", "u"):
            r = window_values(ref, lo, hi, f).mean()
            err[(w, f)] = np.abs(window_values(o, lo, hi, f) - r).max() / abs(r)
    return err


@pytest.mark.slow
def test_helium_slab_reference_is_converged(slab):
    """The lagrange reference: 400 and 3200 cells agree (L1 of rho, the 3200-cell cells averaged
    to 400, measured 2.9e-3, against 6.4e-3 of the individual scheme at 400 cells; 800 cells
    1.4e-3: first order, so the 3200-cell run is ~4e-4 from the limit); its windows are plateaus
    (spread below 2e-4 relative) at the wave diagram's values (1.3004, 0.5624) and (1.4488,
    0.3223); the interfaces where the diagram has them; each material's mass exact."""
    ref = read_output(slab[3200])
    l1 = {}
    for n in (400, 800):
        rho = read_output(slab[n]).grid["rho"]
        l1[n] = np.abs(rho - ref.grid["rho"].reshape(n, -1).mean(axis=1)).sum() / n
    assert l1[400] <= 3.5e-3 and l1[800] <= 0.55 * l1[400], l1
    a, b = interfaces(zones(slab[3200]))
    assert abs(a - 0.4542) <= 1e-3 and abs(b - 0.8223) <= 1e-3, (a, b)
    diagram = {"air left of a": (1.3004, 0.5624), "helium right of a": (1.3004, 0.5624),
               "helium left of b": (1.4488, 0.3223), "air right of b": (1.4488, 0.3223)}
    for w, (lo, hi) in windows(slab[3200]).items():
        for f, want in zip(("p", "u"), diagram[w]):
            v = window_values(ref, lo, hi, f)
            assert (v.max() - v.min()) / v.mean() <= 2e-4, (w, f)
            assert abs(v.mean() - want) <= 2e-4 * want, (w, f, v.mean())
    s = slab["summary"][3200]
    assert s["mass_rel_change_helium"] == 0.0 and s["mass_rel_change_air"] == 0.0
    assert abs(s["energy_rel_change"]) <= 1e-12
    # helium 0.138 x 0.45, air the rest (the shocked air 1.37636 x 0.3, the air at rest 1 x 0.25)
    assert ref.attrs["mass_helium"] == pytest.approx(0.138 * 0.45, rel=1e-12)
    assert ref.attrs["mass_air"] == pytest.approx(1.3763639726280747 * 0.3 + 0.25, rel=1e-12)


# measured largest relative deviation over the windows, at 400 cells x 100 particles:
#   individual, -pic_pressure_average mass:   p 1.01 % (air left of a), u 1.43 % (helium left of b)
#   individual, -pic_pressure_average volume: p 1.14 % (air left of a), u 1.14 % (helium left of b)
#   classic:                                  p 1.15 %, u 3.34 % (helium left of b, at x = 0.689)
# (the plateau means are within 0.11 % for all three; lagrange at 400 cells: 0.02 %, 0.08 %)
@pytest.mark.slow  # with the slab fixture (lagrange at 400 and 3200 cells): several seconds
@pytest.mark.parametrize("scheme", [
    pytest.param(["individual", "-pic_pressure_average", "mass"], id="individual-mass"),
    pytest.param(["individual", "-pic_pressure_average", "volume"], id="individual-volume"),
    pytest.param(["classic"], id="classic", marks=pytest.mark.xfail(
        strict=True, reason="measured: u 3.34 % off in the helium left of b (x = 0.689), p 1.15 %: the classic "
                            "scheme's cell-density noise in the light gas; the target is the individual scheme's")),
])
def test_helium_slab_pic_within_2_percent_of_the_reference(tmp_path, slab, scheme):
    """The target of the issue: after the shock has passed the slab (t = 0.22), the individual
    scheme at 400 cells x 100 particles per cell has p and u across the two interfaces within 2 %
    of the lagrange reference at 3200 cells: in every cell of the four windows of windows() (both
    sides of both interfaces, from 2 cells off each interface), |v - v_ref| <= 0.02 v_ref, v_ref
    the reference's plateau value. -pic_reference gives the L1 errors against the reference."""
    s, _ = run_and_load(SLAB + ["-pic_scheme"] + scheme + ["-pic_reference", slab[3200]], tmp_path)
    assert s["l1_rho"] <= 1e-2
    err = plateau_errors(tmp_path / "out.h5", slab[3200])
    worst = max(err, key=err.get)
    assert err[worst] <= 0.02, (worst, err[worst], err)
