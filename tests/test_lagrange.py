"""The staggered Lagrangian scheme (-pic_scheme lagrange), the reference of the paper's study:
no particles, zones move with the nodes, the same artificial viscosity, a predictor-corrector
pressure, total energy exact; output /zones/* plus the conservative remap to /grid/*."""
import numpy as np
import pytest

from conftest import ranks_agree, rel_change, run, run_and_load, slow_except


@pytest.mark.slow
def test_sod_converges_at_order_one(tmp_path):
    """Measured l1_rho 5.63e-3, 2.90e-3, 1.41e-3 at 100, 200, 400 cells (order 0.95, 1.04);
    the issue asks for at least 0.8."""
    errs = []
    for n in (100, 200, 400):
        s, _ = run_and_load(["-pic_scheme", "lagrange", "-pic_scene", "sod", "-pic_da_grid_x", n], tmp_path, name="s%d.h5" % n)
        errs.append(s["l1_rho"])
    orders = [np.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert min(orders) >= 0.8, (errs, orders)


@pytest.mark.parametrize("scene", slow_except(["sod", "blastwave"], "sod"))
def test_conservation_with_walls(scene, tmp_path):
    s, out = run_and_load(["-pic_scheme", "lagrange", "-pic_scene", scene], tmp_path)
    assert s["mass_rel_change"] == 0.0
    assert abs(s["energy_rel_change"]) < 1e-12
    assert out.attrs["mass_final"] == out.attrs["mass_initial"]
    assert out.particles == {}  # no swarm for this scheme


@pytest.mark.slow
@pytest.mark.parametrize("scene", ["toro1", "toro3"])
def test_open_ends_balance(scene, tmp_path):
    s = run(["-pic_scheme", "lagrange", "-pic_scene", scene], cwd=tmp_path).summary
    assert abs(s["mass_rel_change"]) < 1e-12 and abs(s["energy_rel_change"]) < 1e-12
    assert s["l1_rho"] < 0.05


@pytest.mark.slow
def test_zones_layout_and_remap(tmp_path):
    """/zones has the zone data; the remapped grid mass equals the zone mass (the remap is
    conservative) and both equal the initial mass."""
    import h5py
    _, out = run_and_load(["-pic_scheme", "lagrange", "-pic_scene", "sod", "-pic_da_grid_x", 100], tmp_path)
    with h5py.File(str(tmp_path / "out.h5"), "r") as f:
        z = {k: f["zones"][k][...] for k in f["zones"]}
    assert {"x", "xface", "m", "rho", "u", "v", "e", "p"} <= set(z)
    assert all(v.size == 100 for v in z.values())
    assert np.all(np.diff(z["xface"]) > 0)  # zones stay ordered and untangled
    h = 1.0 / 100
    assert rel_change(np.sum(out.grid["rho"]) * h, out.attrs["mass_initial"]) < 1e-12
    assert rel_change(np.sum(z["m"]), out.attrs["mass_initial"]) < 1e-14


@pytest.mark.slow
def test_ranks_agree(tmp_path):
    ranks_agree(["-pic_scheme", "lagrange", "-pic_scene", "blastwave", "-pic_da_grid_x", 200], tmp_path, (1, 2, 3),
                rtol=1e-12)


def test_vacuum_is_refused(tmp_path):
    res = run(["-pic_scheme", "lagrange", "-pic_scene", "vacuum"], cwd=tmp_path, check=False)
    assert res.returncode != 0
    assert "picgas: error:" in res.stderr and "lagrange" in res.stderr
    assert "PETSC ERROR" not in res.stderr
