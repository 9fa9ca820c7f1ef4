"""The installed library driven from Python: petsc4py initializes PETSc and sets the options, the
C API of libpicgas (from a fresh install prefix) is called through ctypes in the same process.

This checks what a host language binding relies on: the library does not initialize PETSc
itself and never exits the process (an error is a PetscErrorCode returned to the caller, after
which the object is still usable), options set with petsc4py reach the object under its prefix,
and the results read back through the API and through PICWriteHDF5() + petsc4py Vec.load are
the command-line run's, bit for bit.
"""
import json
import os
import subprocess
import sys

import numpy as np

from conftest import MPI_ENV, petsc_load_grid, run_and_load

SCRIPT = r'''
import ctypes, json, sys
import numpy as np
import petsc4py
petsc4py.init(sys.argv[:1])
from petsc4py import PETSc

lib = ctypes.CDLL(sys.argv[1])
c_void_p, c_double, c_int, byref = ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.byref
for name, args in {"PICCreate": [c_void_p, c_void_p], "PICSetOptionsPrefix": [c_void_p, ctypes.c_char_p],
                   "PICSetFromOptions": [c_void_p], "PICSetCFL": [c_void_p, c_double],
                   "PICSetSchemeType": [c_void_p, ctypes.c_char_p], "PICSetUp": [c_void_p],
                   "PICSolve": [c_void_p], "PICGetTime": [c_void_p, c_void_p, c_void_p],
                   "PICGetTotals": [c_void_p, c_void_p, c_void_p], "PICGetInitialTotals": [c_void_p, c_void_p, c_void_p],
                   "PICGetCellField": [c_void_p, ctypes.c_char_p, c_void_p], "PICWriteHDF5": [c_void_p, ctypes.c_char_p],
                   "PICDestroy": [c_void_p], "PICGetSchemeType": [c_void_p, c_void_p],
                   "VecGetLocalSize": [c_void_p, c_void_p], "VecGetArrayRead": [c_void_p, c_void_p],
                   "VecRestoreArrayRead": [c_void_p, c_void_p], "VecDestroy": [c_void_p],
                   "PetscErrorMessage": [c_int, c_void_p, c_void_p]}.items():
    getattr(lib, name).argtypes = args
    getattr(lib, name).restype = c_int

assert PETSc.Sys.isInitialized()
comm = c_void_p.in_dll(lib, "PETSC_COMM_WORLD")   # PETSc's, set up by petsc4py
opts = PETSc.Options()
for k, v in json.loads(sys.argv[3]).items():
    opts["py_" + k] = v
out = {}
pic = c_void_p()
assert lib.PICCreate(comm, byref(pic)) == 0 and pic.value
assert lib.PICSetOptionsPrefix(pic, b"py_") == 0
assert lib.PICSetFromOptions(pic) == 0
# errors come back as codes (with PETSc's message of the last error); the object stays usable
def message(code):
    text, specific = ctypes.c_char_p(), ctypes.c_char_p()
    assert lib.PetscErrorMessage(code, byref(text), byref(specific)) == 0
    return (specific.value or b"").decode()
out["err_cfl"] = lib.PICSetCFL(pic, 2.0)
out["msg_cfl"] = message(out["err_cfl"])
out["err_scheme"] = lib.PICSetSchemeType(pic, b"bogus")
out["msg_scheme"] = message(out["err_scheme"])
name = ctypes.c_char_p()
assert lib.PICGetSchemeType(pic, byref(name)) == 0
out["scheme"] = name.value.decode()
assert lib.PICSolve(pic) == 0
t, steps = c_double(), c_int()
assert lib.PICGetTime(pic, byref(t), byref(steps)) == 0
m, e, m0, e0 = c_double(), c_double(), c_double(), c_double()
assert lib.PICGetTotals(pic, byref(m), byref(e)) == 0 and lib.PICGetInitialTotals(pic, byref(m0), byref(e0)) == 0
out.update(time=t.value, steps=steps.value, mass=m.value, mass0=m0.value, energy=e.value, energy0=e0.value)
vec, n, arr = c_void_p(), c_int(), ctypes.POINTER(c_double)()
assert lib.PICGetCellField(pic, b"rho", byref(vec)) == 0
assert lib.VecGetLocalSize(vec, byref(n)) == 0 and lib.VecGetArrayRead(vec, byref(arr)) == 0
out["rho"] = np.ctypeslib.as_array(arr, shape=(n.value,)).tolist()
assert lib.VecRestoreArrayRead(vec, byref(arr)) == 0 and lib.VecDestroy(byref(vec)) == 0
out["err_field"] = lib.PICGetCellField(pic, b"nonsense", byref(vec))
assert lib.PICWriteHDF5(pic, sys.argv[2].encode()) == 0
assert lib.PICDestroy(byref(pic)) == 0 and not pic.value
print("RESULT " + json.dumps(out))
'''

OPTS = {"pic_scene": "sod", "pic_da_grid_x": "60", "pic_ppc": "10", "pic_scheme": "classic"}


def test_the_library_driven_through_petsc4py_and_ctypes(install_prefix, tmp_path):
    script = tmp_path / "drive.py"
    script.write_text(SCRIPT)
    lib = install_prefix / "lib" / "libpicgas.so"
    env = dict(os.environ)
    env.update(MPI_ENV)
    p = subprocess.run([sys.executable, str(script), str(lib), str(tmp_path / "py.h5"), json.dumps(OPTS)], cwd=str(tmp_path),
                       env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
    assert p.returncode == 0, p.stdout + p.stderr
    out = json.loads([ln for ln in p.stdout.splitlines() if ln.startswith("RESULT ")][0][7:])
    # PETSC_ERR_ARG_OUTOFRANGE, PETSC_ERR_ARG_UNKNOWN_TYPE: returned, reported, the process lives
    assert out["err_cfl"] == 63 and out["err_scheme"] == 86 and out["err_field"] == 86
    assert "need 0 < cfl < 1" in out["msg_cfl"]
    assert "unknown scheme 'bogus' for -py_pic_scheme: choose one of classic, individual, lagrange" in out["msg_scheme"]
    assert out["scheme"] == "classic"  # the failed settings changed nothing
    assert out["time"] == 0.2 and out["mass"] == out["mass0"]
    assert abs(out["energy"] - out["energy0"]) <= 1e-13 * out["energy0"]
    # the same as the command-line run of the same options, through the API and through HDF5
    s, cli = run_and_load(sum([["-" + k, v] for k, v in OPTS.items()], []), tmp_path, name="cli.h5")
    assert out["steps"] == s["steps"]
    assert np.array_equal(np.array(out["rho"]), cli.grid["rho"])
    a, b = petsc_load_grid(tmp_path / "py.h5"), petsc_load_grid(tmp_path / "cli.h5")
    for k in a:
        assert np.array_equal(a[k], b[k]), k
